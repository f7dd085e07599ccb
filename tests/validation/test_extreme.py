"""Extreme data: mass contrast, EI contrast, nearly hinged joints, tiny and
huge scales (issue 10, items A4-A8 and B2).

The independent answer is the same discrete model (step EI, joints) solved in
60-digit decimal arithmetic (tests/reference/decimal_modes.py): the influence
coefficients from their closed forms, H = M^1/2 Pi sigma Pi^T M^1/2 by exact
products, its eigenpairs by cyclic Jacobi rotations, slopes theta_0 + rho F
and moments sum F (x - x_s) summed directly.  At 60 digits none of the
cancellations that limit double precision matter, so the reference is exact
to far below the contract.  The library's dense (eigh), Lanczos and sparse
finite-element paths must agree with it within the accuracy contract of
:func:`lvlib.free_free_modes`, or say so with an AccuracyWarning naming the
mode.
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from reference.decimal_modes import reference_modes
from strategies import flagged_modes

import lvlib
from lvlib import AccuracyWarning, Vehicle, VehicleDataError, free_free_modes

DATA = Path(__file__).resolve().parents[2] / "data"
FREQ_RTOL, SHAPE_RTOL = 1e-8, 1e-6  # the contract (lvlib.structure.modes)


def beam(p=12, L=10.0, ei=1e7, mpl=100.0) -> Vehicle:
    """Uniform beam, p equal stations, half masses at the ends."""
    x = np.linspace(0.0, L, p)
    m = np.full(p, mpl * L / (p - 1))
    m[[0, -1]] /= 2
    return Vehicle("beam", x, m, [0.0], [ei], "step")


def nose_mass(f):
    v = beam()
    m = v.mass.copy()
    m[-1] *= f
    return replace(v, mass=m)


CASES = {
    "nose mass x1e6": nose_mass(1e6),
    "nose mass x1e8": nose_mass(1e8),
    "nose mass x1e10": nose_mass(1e10),
    "EI segment 1e8 softer": replace(
        beam(), ei_x=[0.0, 40 / 11, 50 / 11], ei=[1e7, 1e-1, 1e7]
    ),
    "joint kappa EI/L = 1e6": replace(beam(), joint_x=[4.5], joint_kappa=[1.0]),
    "joint kappa EI/L = 1e14": replace(beam(), joint_x=[4.5], joint_kappa=[1e8]),
    "tiny scale": beam(ei=1e-150, mpl=1e-150, L=1e-100),
    "huge scale": beam(ei=1e150, mpl=1e100, L=1e50),
}


@pytest.fixture(scope="module")
def references():
    return {name: reference_modes(v, 4) for name, v in CASES.items()}


def _check(md, ref, flagged, name):
    omega, y, slope, mom = ref
    for k in range(omega.size):
        if k in flagged:
            continue
        assert md.omega[k] == pytest.approx(omega[k], rel=FREQ_RTOL), (name, k)
        for got, want in ((md.deflection, y), (md.slope, slope), (md.moment, mom)):
            err = np.abs(got[k] - want[k]).max() / np.abs(want[k]).max()
            assert err < SHAPE_RTOL, (name, k, err)


_flagged = flagged_modes  # 0-based modes an AccuracyWarning names


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("solver", ["eigh", "lanczos"])
def test_dense_paths_within_contract(name, solver, references):
    """Every mode is within the contract of the 60-digit answer, or an
    AccuracyWarning names it (the contract's escape hatch, never silent)."""
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(CASES[name], 4, eigensolver=solver)
    flagged = _flagged(rec)
    if solver == "eigh":  # the stiffness fallback must deliver these cases
        assert not flagged, (name, [str(w.message) for w in rec])
    _check(md, references[name], flagged, name)


@pytest.mark.parametrize("name", list(CASES))
def test_sparse_path_within_contract(name, references):
    """The finite-element path (method="sparse") agrees with the 60-digit
    answer within the contract, or falls back with an AccuracyWarning."""
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(CASES[name], 4, method="sparse")
    _check(md, references[name], _flagged(rec), name)


@pytest.mark.parametrize("name", list(CASES))
def test_invariants(name):
    """Zero net force and moment of the inertia loads (sum m y = 0, sum m x y
    = 0), zero moment at both free ends, mass orthogonality."""
    v = CASES[name]
    md = free_free_modes(v, 4)
    m, x = v.mass, v.x - v.x[0]
    y = md.deflection
    # the contract bounds the deflection error by SHAPE_RTOL max |y| = 1e-6
    assert np.all(np.abs(y @ m) <= SHAPE_RTOL * m.sum())
    assert np.all(np.abs(y @ (m * x)) <= SHAPE_RTOL * (m @ x))
    mmax = np.abs(md.moment).max(axis=1)
    assert np.all(np.abs(md.moment[:, [0, -1]]) <= 1e-12 * mmax[:, None])
    g = (y * m) @ y.T
    off = np.abs(g - np.diag(np.diag(g))) / m.sum()
    assert off.max() < 2 * SHAPE_RTOL


# -- regressions of the reproducers -------------------------------------


def three_stage(kappa_nose):
    v = lvlib.load_vehicle(DATA / "three_stage")
    kap = v.joint_kappa.copy()
    kap[-1] = kappa_nose  # the 22.2 m ogive / nose cap joint
    return replace(v, joint_kappa=kap)


@pytest.mark.parametrize("kappa", [1e8, 1e14, 1e20])
def test_three_stage_nearly_hinged_joint(kappa):
    """A4: the dense default agrees with the stiffness form (sparse finite
    elements, its own shift for the near-mechanism) and with Lanczos; for
    kappa = 1e14 the 60-digit answer of the issue is 1.43e-7, 16.1432,
    47.5850 rad/s."""
    v = three_stage(kappa)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        a = free_free_modes(v, 3)
    flagged = _flagged(rec)
    assert not flagged  # the stiffness fallback delivers every mode
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        b = free_free_modes(v, 3, method="sparse")
    ok = [k for k in range(3) if k not in flagged]
    np.testing.assert_allclose(a.omega[ok], b.omega[ok], rtol=FREQ_RTOL)
    for name in ("deflection", "slope", "moment"):
        ref = getattr(b, name)[ok]
        err = np.abs(getattr(a, name)[ok] - ref).max(axis=1) / np.abs(ref).max(axis=1)
        assert np.all(err < SHAPE_RTOL), (name, err)
    if kappa == 1e14:
        np.testing.assert_allclose(a.omega[1:], [16.1432, 47.5850], atol=6e-5)
        assert a.omega[0] == pytest.approx(1.43e-7, rel=5e-3)


def test_all_modes_upper_modes_from_the_stiffness_form():
    """A6: all p-2 modes of a fine uniform beam.  The flexibility form loses
    eps lambda_1 / lambda_k on mode k (4e-5 on the top modes at p = 1000),
    so the flagged upper modes come from the stiffness form eigh(K_c, M) of
    the finite-element model, which loses eps lambda_max(K) / omega_k^2
    instead.  Independent check: the frequencies of the upper modes equal
    those of eigh(K_c, M) computed here directly (accurate there), the
    lower ones those of the shift-invert finite-element solver, and all
    modes together are mass-orthogonal and free of net force and moment;
    no AccuracyWarning."""
    import scipy.linalg

    from lvlib.structure.fe_model import condensed_stiffness
    from lvlib.verification import fem_free_free_modes

    v = beam(300)
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        md = free_free_modes(v, 298)
    sq = np.sqrt(v.mass)
    lam = scipy.linalg.eigh(
        condensed_stiffness(v) / np.outer(sq, sq), eigvals_only=True
    )
    # the spectrum is split between the two forms: no gap, no duplicate
    assert md.omega.size == 298 and np.all(np.diff(md.omega) > 0)
    np.testing.assert_allclose(md.omega[10:], np.sqrt(lam[12:]), rtol=FREQ_RTOL)
    upper = slice(150, None)
    np.testing.assert_allclose(md.omega[upper], np.sqrt(lam[2:])[upper], rtol=1e-10)
    lower = fem_free_free_modes(v, 10).omega
    np.testing.assert_allclose(md.omega[:10], lower, rtol=FREQ_RTOL)
    y, m, x = md.deflection, v.mass, v.x
    g = (y * m) @ y.T
    off = np.abs(g - np.diag(np.diag(g))) / np.sqrt(np.outer(np.diag(g), np.diag(g)))
    assert off.max() < 1e-8
    assert np.all(np.abs(y @ m) <= SHAPE_RTOL * m.sum())
    assert np.all(np.abs(y @ (m * x)) <= SHAPE_RTOL * (m @ x))


def test_huge_station_mass_is_an_error_not_nan():
    """A8: a station mass of 1e308 (finite) next to 12.5 kg ones: the
    nondimensional solve has no overflow, but a mass contrast of 1e306
    leaves no correct digit, so the answer is a VehicleDataError naming the
    station (not NaN, not a number with a warning).  A contrast of 1e4 at the
    same scale (every mass times 1e300) is solved, and omega scales as
    1/sqrt(m) exactly."""
    v = beam()
    m = v.mass.copy()
    m[5] = 1e308
    with pytest.raises(VehicleDataError, match=r"stations.csv, row 6, column mass"):
        free_free_modes(replace(v, mass=m), 3)
    m = v.mass * 1e300
    m[5] *= 1e4
    big = free_free_modes(replace(v, mass=m), 3)
    ref = free_free_modes(replace(v, mass=m / 1e300), 3)
    np.testing.assert_allclose(big.omega * 1e150, ref.omega, rtol=1e-12)
    for a in (big.deflection, big.slope, big.moment, big.generalized_mass):
        assert np.isfinite(a).all()


def test_linear_ei_with_huge_ratio():
    """B2: EI linear from 1e7 to 1e-10 over the beam: no IndexError; the
    integrals are the closed form (log ratio) and the modes satisfy the
    invariants."""
    v = Vehicle("lin", [0, 5, 10], [100, 100, 100], [0, 10], [1e7, 1e-10], "linear")
    eta = lvlib.stiffness_integrals(v)[0]
    # int_0^10 dx / EI(x), EI = e0 + (e1 - e0) x / 10: 10 ln(e1/e0) / (e1 - e0)
    assert eta[-1] == pytest.approx(10 * np.log(1e-17) / (1e-10 - 1e7), rel=1e-13)
    md = free_free_modes(v, 1)
    assert np.isfinite(md.omega).all() and md.omega[0] > 0
    y = md.deflection[0]
    assert abs(y @ v.mass) <= 1e-12 * v.mass.sum()
    assert abs(y @ (v.mass * v.x)) <= 1e-12 * (v.mass @ v.x)


def test_tiny_ei_scales_exactly():
    """B2/A8: EI = 1e-308 is valid; omega scales as sqrt(EI) exactly."""
    a = free_free_modes(beam(ei=1e-308), 3)
    b = free_free_modes(beam(ei=1e-8), 3)
    np.testing.assert_allclose(a.omega * 1e150, b.omega, rtol=1e-12)


def test_overflowing_kappa_names_the_file():
    """B2: kappa = 1e308 overflows the joint coefficients: VehicleDataError
    naming joints.csv and the row."""
    v = replace(beam(), joint_x=[5.0], joint_kappa=[1e308])
    with pytest.raises(VehicleDataError, match=r"joints.csv, row 1, column kappa"):
        free_free_modes(v, 3)


@pytest.mark.parametrize(
    "v",
    [
        replace(beam(200), ei_x=[0.0, 10.0], ei=[1e7, 1e19], interpolation="linear"),
        replace(beam(400), joint_x=[3.0], joint_kappa=[1e8]),
        beam(300, ei=1e-160),
        beam(300, mpl=1e-110),
    ],
    ids=["linear EI 1e7-1e19", "kappa 1e8 p 400", "EI 1e-160", "mass 1e-110"],
)
def test_sparse_reproducers(v):
    """A7/B6: method="sparse" agrees with the dense method (Lanczos or eigh,
    the influence formulation) or falls back to it with an AccuracyWarning;
    never a wrong number or an ArpackError."""
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        a = free_free_modes(v, 3, method="sparse")
    b = free_free_modes(v, 3)
    np.testing.assert_allclose(a.omega, b.omega, rtol=FREQ_RTOL)


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_ei_spread_beyond_double_precision_names_the_row(method):
    """B2: EI rows of 1e308 and 1e-308, each valid: the integrals stay
    finite in nondimensional units, but an EI ratio of 1e616 leaves the
    upper modes no correct digit and the stiffness form cannot be factored:
    a VehicleDataError naming stiffness.csv and the soft row, never a
    traceback (the sparse path first says it falls back)."""
    v = Vehicle("t", np.linspace(0, 10, 5), np.ones(5), [0, 5], [1e308, 1e-308], "step")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        with pytest.raises(VehicleDataError, match=r"stiffness.csv, row 2, column ei"):
            free_free_modes(v, 3, method=method)


def _hermite_reference(p: int, n_low: int = 30):
    """Modes of the uniform beam ``beam(p)`` (nondimensional: L, M, EI = 1)
    from its finite-element model, independently of lvlib.structure.modes.

    With stations at the nodes, the Hermite element of length h (constant
    EI, exact for nodal loads, so the same discrete model as the influence
    coefficients) gives, per node, rotational equilibrium with no applied
    couple: theta_{i-1} + 4 theta_i + theta_{i+1} = 3 (w_{i+1} - w_{i-1}) / h
    inside, 2 theta_0 + theta_1 = 3 (w_1 - w_0) / h and theta_{p-2} + 2
    theta_{p-1} = 3 (w_{p-1} - w_{p-2}) / h at the ends: K_tt theta = -K_tw w,
    a diagonally dominant system (well-conditioned for any mode).  The
    condensed stiffness is K_c = K_ww - K_wt K_tt^-1 K_tw.  The moment at the
    aft end of element (i, i+1) is EI w''(x_i) = (6 (w_{i+1} - w_i) / h -
    4 theta_i - 2 theta_{i+1}) / h.  Deflections: modes 1 to n_low from the
    shift-invert finite-element solver (accurate for the low modes), the
    others from eigh(K_c, M) (accurate for the upper ones).  Returns omega^2,
    y, slope, moment (modes as rows, max |y| = 1, last entry positive)."""
    import scipy.linalg

    from lvlib.structure import sparse_free_free_modes

    h = 1.0 / (p - 1)
    m = np.full(p, h)
    m[[0, -1]] /= 2
    Ktt = (
        np.diag(np.full(p, 4.0))
        + np.diag(np.ones(p - 1), 1)
        + np.diag(np.ones(p - 1), -1)
    )
    Ktt[0, 0] = Ktt[-1, -1] = 2.0
    Ktt *= 2.0 / h
    Ktw = np.zeros((p, p))  # rotational rows times w: -6 (w_{i+1} - w_{i-1}) / h^2
    i = np.arange(p - 1)
    Ktw[i, i + 1] -= 6.0 / h**2
    Ktw[i + 1, i] += 6.0 / h**2
    Ktw[i, i] += 6.0 / h**2
    Ktw[i + 1, i + 1] -= 6.0 / h**2
    Kww = np.zeros((p, p))
    for a, b in ((i, i), (i + 1, i + 1)):
        Kww[a, b] += 12.0 / h**3
    Kww[i, i + 1] -= 12.0 / h**3
    Kww[i + 1, i] -= 12.0 / h**3
    X = scipy.linalg.solve(Ktt, Ktw)  # theta = -X w
    Kc = Kww - Ktw.T @ X
    sq = np.sqrt(m)
    lam, z = scipy.linalg.eigh(0.5 * (Kc + Kc.T) / np.outer(sq, sq))
    lam, y = lam[2:], (z / sq[:, None])[:, 2:].T
    low = sparse_free_free_modes(beam(p), n_low)
    y[:n_low] = low.deflection
    y /= np.abs(y).max(axis=1)[:, None] * np.sign(y[:, -1])[:, None]
    theta = -y @ X.T
    mom = (6.0 * np.diff(y, axis=1) / h - 4.0 * theta[:, :-1] - 2.0 * theta[:, 1:]) / h
    mom = np.concatenate([mom, np.zeros((p - 2, 1))], axis=1)
    lam[:n_low] = (low.omega / np.sqrt(1e7 / (1000.0 * 10.0**3))) ** 2
    return lam, y, theta, mom, low


def test_all_modes_slopes_against_finite_element_rotations():
    """All p - 2 modes of a uniform beam with p = 1000: the slopes (and
    deflections, moments) of every mode agree with the finite-element
    model's own nodal rotations (see ``_hermite_reference``) within the
    contract, 1e-6 of the mode's largest value, or an AccuracyWarning names
    the mode.  Slopes computed by integrating the inertia loads at the
    mode's frequency amplify a low mode j's part of the eigenvector error by
    (omega_k / omega_j)^2, which for the upper modes (from the stiffness
    form) gave 4e-6 while the estimate said 1e-9 (never silent)."""
    p = 1000
    lam, y, theta, mom, low = _hermite_reference(p)
    # the two references agree where both are accurate (modes 20 to 30)
    lam_d, y_d, _, _, _ = _hermite_reference(p, n_low=1)
    assert np.abs(y_d[19:30] - y[19:30]).max() < 1e-8
    v = beam(p)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(v, p - 2)
    flagged = _flagged(rec)
    L = 10.0  # beam(p)'s length [m]
    ok = np.array([k not in flagged for k in range(p - 2)])
    assert ok.sum() >= (p - 2) // 2  # most modes are delivered
    # nondimensional units (L, M, EI = 1): slope times L, moment over EI / L^2
    got = {"deflection": md.deflection, "slope": md.slope * L, "moment": md.moment}
    got["moment"] = got["moment"] / (1e7 / L**2)
    want = {"deflection": y, "slope": theta, "moment": mom}
    for name in got:
        g, w = got[name][ok], want[name][ok]
        err = np.abs(g - w).max(axis=1) / np.abs(w).max(axis=1)
        worst = int(np.argmax(err))
        assert err[worst] < SHAPE_RTOL, (name, np.flatnonzero(ok)[worst] + 1, err.max())


def test_moment_error_bound_bounds_the_perturbation():
    """The bound _moments returns for load errors |dF| <= Fb holds: the
    moment sums are linear, so perturbing F by +-Fb (random signs) changes
    every moment by at most the bound (it once had the wrong sign at the
    aft end, so no moment error was propagated at all)."""
    from lvlib.structure.modes import _moments

    rng = np.random.default_rng(1)
    p = 60
    x = np.sort(rng.uniform(0.0, 1.0, p))
    F = rng.standard_normal((p, 3))
    F -= np.outer(np.ones(p), F.mean(axis=0))  # zero net force
    Fb = 1e-3 * np.abs(rng.standard_normal((p, 3)))
    M, bound = _moments(x, F, Fb)
    assert np.all(bound >= 0.0)
    for _ in range(20):
        dF = Fb * rng.choice([-1.0, 1.0], size=F.shape)
        Md, _ = _moments(x, F + dF, Fb)
        inner = slice(1, -1)  # both free ends are set to exactly zero
        assert np.all(np.abs(Md - M)[inner] <= bound[inner] * (1 + 1e-12) + 1e-15)


def test_split_spectrum_with_joints_and_ei_steps():
    """All modes of a vehicle with three joints between stations and linear
    EI with steps (p = 150: the split between the flexibility and the
    stiffness forms, whose slopes and moments come from the finite-element
    recovery).  Independent checks, mode by mode:

    * moments: equilibrium, M_s = sum_{r > s} omega^2 m_r y_r (x_r - x_s)
      from the returned frequency and deflections, to 1e-6 of max |M| (the
      loads' sum amplifies a lower mode's share of the shape error by at most
      (omega_k / omega_1)^2 ~ 1e7 times eps ~ 2e-9 here);
    * the first 20 modes against the dense finite-element solver
      (shift-invert, accurate for the lower modes): frequencies to 1e-8,
      slopes to 1e-6 of their largest value;
    * no AccuracyWarning."""
    from lvlib.verification import fem_free_free_modes

    p = 150
    x = np.linspace(0.0, 20.0, p)
    h = np.full(p, 20.0 / (p - 1))
    h[[0, -1]] *= 0.5
    density = np.select([x < 8.0, x < 14.0, x < 18.0], [600.0, 350.0, 200.0], 120.0)
    v = Vehicle(
        "split",
        x,
        density * (1.0 + 0.1 * np.sin(0.7 * x)) * h,
        [0.0, 8.0, 8.0, 14.0, 14.0, 18.0, 18.0, 20.0],
        [4e7, 3e7, 1.5e7, 1.2e7, 6e6, 5e6, 2e6, 1e6],
        "linear",
        joint_x=[8.03, 14.07, 18.01],
        joint_kappa=[2e-8, 3e-8, 5e-8],
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        md = free_free_modes(v, p - 2)
    F = md.omega[:, None] ** 2 * v.mass[None, :] * md.deflection  # (k, p)
    arm = np.maximum(x[None, :] - x[:, None], 0.0)  # (s, r): x_r - x_s if r > s
    M = F @ arm.T
    err = np.abs(M - md.moment).max(axis=1) / np.abs(md.moment).max(axis=1)
    assert err.max() < SHAPE_RTOL, (int(np.argmax(err)) + 1, err.max())
    ref = fem_free_free_modes(v, 20)
    np.testing.assert_allclose(md.omega[:20], ref.omega, rtol=FREQ_RTOL)
    sign = np.sign(np.sum(ref.deflection * md.deflection[:20], axis=1))
    ds = np.abs(md.slope[:20] - sign[:, None] * ref.slope).max(axis=1)
    assert np.all(ds < SHAPE_RTOL * np.abs(md.slope[:20]).max(axis=1))


@pytest.mark.parametrize("k", [20, 40, 60, 100])
def test_subsets_of_modes_are_right_or_flagged(k):
    """The first k modes of a uniform beam with p = 400 (the dense
    flexibility form below p/8 modes, the split above) against the
    finite-element reference (``_hermite_reference``): every mode's
    deflection, slope and moment is within the contract, 1e-6 of its largest
    value, or an AccuracyWarning names it.  The dense assembly of H rounds
    relative to the norm of M^1/2 sigma M^1/2 (the clamped beam's), about 40
    times H's largest eigenvalue here; with the estimate relative to the
    largest assembled term instead, slopes of modes 30 to 56 were up to
    4e-5 off without a word."""
    p = 400
    lam, y, theta, mom, low = _hermite_reference(p)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(beam(p), k)
    flagged = _flagged(rec)
    L = 10.0  # beam(p)'s length [m]; nondimensional slope and moment
    got = {"deflection": md.deflection, "slope": md.slope * L}
    got["moment"] = md.moment / (1e7 / L**2)
    want = {"deflection": y[:k], "slope": theta[:k], "moment": mom[:k]}
    for name in got:
        err = np.abs(got[name] - want[name]).max(axis=1)
        err /= np.abs(want[name]).max(axis=1)
        silent = [i + 1 for i in np.flatnonzero(err > SHAPE_RTOL) if i not in flagged]
        assert not silent, (name, silent, err.max())


def _beam_with_joint(p: int, kappa_ei_over_l: float, at: float) -> Vehicle:
    """beam(p) with one joint at ``at`` L of flexibility kappa = the given
    multiple of L / EI."""
    v = beam(p)
    return replace(v, joint_x=[at * 10.0], joint_kappa=[kappa_ei_over_l * 10.0 / 1e7])


@pytest.mark.parametrize("p", [30, 60])
@pytest.mark.parametrize("kappa", [36.0, 1000.0])
@pytest.mark.parametrize("at", [0.55, 0.79])
def test_slopes_through_a_soft_joint_are_right_or_flagged(p, kappa, at):
    """The first p/2 modes of a uniform beam with one soft joint (the
    flexibility form alone, p < 100) against the finite-element model of
    lvlib.verification (an independent formulation, accurate for these lower modes:
    it agrees with 40-digit solutions to about 1e-9 in slope): every mode's
    slope within 1e-6 of its largest value, or named by an AccuracyWarning.

    Before the shapes were projected onto the elastic modes, the computed
    eigenvector's stray rigid part (about eps h / lambda_k) put a net force
    into the inertia loads; its moment does not cancel, and the joint's
    rotation kappa M(c) carried it into the slopes: up to 6e-5 off, no
    warning, with the shapes right to 3e-10."""
    from lvlib.verification import fem_free_free_modes

    v = _beam_with_joint(p, kappa, at)
    k = p // 2
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(v, k)
    flagged = _flagged(rec)
    ref = fem_free_free_modes(v, k)
    sign = np.sign(np.sum(md.deflection * ref.deflection, axis=1))
    err = np.abs(md.slope - sign[:, None] * ref.slope).max(axis=1)
    err /= np.abs(ref.slope).max(axis=1)
    silent = [i + 1 for i in np.flatnonzero(err > SHAPE_RTOL) if i not in flagged]
    assert not silent, (silent, err.max())


@pytest.mark.parametrize(
    "vehicle",
    [
        _beam_with_joint(40, 1000.0, 0.55),
        _beam_with_joint(200, 36.0, 0.55),  # the split between the two forms
        lvlib.load_vehicle(DATA / "three_stage"),
        lvlib.load_vehicle(DATA / "ram3"),
    ],
    ids=["beam-40-soft-joint", "beam-200-split", "three_stage", "ram3"],
)
def test_elastic_modes_carry_no_net_inertia_load(vehicle):
    """Every elastic mode is M-orthogonal to the rigid ones: the inertia
    loads omega^2 m y have no net force, sum m y = 0, and no net moment
    about the centre of gravity, sum m y (x - x_cg) = 0.  Checked for all
    p - 2 modes to 1e-12 of sum m |y| (and of sum m |y| |x - x_cg|): the
    rounding of the projection, where the unprojected eigenvectors stray
    by up to eps h / lambda_k (2e-9 on the beam's upper modes)."""
    p = vehicle.n_stations
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        md = free_free_modes(vehicle, p - 2)
    m = vehicle.mass
    d = vehicle.x - (m @ vehicle.x) / m.sum()
    my = md.deflection * m[None, :]
    force = np.abs(my.sum(axis=1)) / np.abs(my).sum(axis=1)
    moment = np.abs(my @ d) / (np.abs(my) @ np.abs(d))
    assert force.max() < 1e-12, force.max()
    assert moment.max() < 1e-12, moment.max()


def _irregular_vehicle(seed: int) -> Vehicle:
    """A random vehicle harder than tests/strategies.py's: 8 to 60 stations
    spaced irregularly (gaps 0.05 to 1 times each other), station masses and
    EI rows spread over up to 3 decades (step or linear EI), up to 4 joints
    of kappa EI_ref / L between 1e-3 and 1e3."""
    rng = np.random.default_rng(seed)
    p = int(rng.integers(8, 61))
    length = rng.uniform(5.0, 30.0)
    gaps = rng.uniform(0.05, 1.0, p - 1)
    x = np.concatenate([[0.0], np.cumsum(gaps)]) * length / gaps.sum()
    x[-1] = length  # the linear EI table ends there exactly
    mass = rng.uniform(10.0, 100.0) * 10.0 ** rng.uniform(0.0, rng.uniform(0, 3), p)
    interpolation = str(rng.choice(["step", "linear"]))
    ei_x = np.sort(rng.uniform(0.0, length, int(rng.integers(1, 8))))
    ei_x[0] = 0.0
    if interpolation == "linear":
        ei_x = np.append(ei_x, length)
    ei = 1e6 * 10.0 ** rng.uniform(0.0, rng.uniform(0, 3), ei_x.size)
    n_joints = int(rng.integers(0, 5))
    ei_ref = np.sqrt(ei.min() * ei.max())
    return Vehicle(
        f"irregular-{seed}",
        x,
        mass,
        ei_x,
        ei,
        interpolation,
        joint_x=rng.uniform(0.0, length, n_joints),
        joint_kappa=10.0 ** rng.uniform(-3.0, 3.0, n_joints) * length / ei_ref,
    )


@pytest.mark.parametrize("seed", range(24))
def test_irregular_vehicles_lower_modes_right_or_flagged(seed):
    """All p - 2 modes of irregular random vehicles; the lower half against
    the finite-element model (lvlib.verification, independent, accurate there: within
    1e-9 in slope of 40-digit solutions on such vehicles): frequency within
    1e-8, deflection and slope within 1e-6 of their largest value, or the
    mode named by an AccuracyWarning.  (A random campaign of this kind found
    the unprojected shapes' slope errors, up to 5e-4 with a soft joint.)"""
    from lvlib.verification import fem_free_free_modes

    v = _irregular_vehicle(seed)
    p = v.n_stations
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(v, p - 2)
    flagged = _flagged(rec)
    k = (p - 2) // 2
    ref = fem_free_free_modes(v, k)
    sign = np.sign(np.sum(md.deflection[:k] * ref.deflection, axis=1))
    e_omega = np.abs(md.omega[:k] / ref.omega - 1.0)
    e_y = np.abs(md.deflection[:k] - sign[:, None] * ref.deflection).max(axis=1)
    e_s = np.abs(md.slope[:k] - sign[:, None] * ref.slope).max(axis=1)
    e_s /= np.abs(ref.slope).max(axis=1)
    miss = (e_omega > FREQ_RTOL) | (e_y > SHAPE_RTOL) | (e_s > SHAPE_RTOL)
    silent = [i + 1 for i in np.flatnonzero(miss) if i not in flagged]
    assert not silent, (silent, e_omega.max(), e_y.max(), e_s.max())


def test_heavy_stations_all_modes_right_or_flagged():
    """All 12 modes of a 14-station vehicle with two stations 1e4 times
    heavier than the lightest and three joints, against the 60-digit
    solution: within the contract or named by an AccuracyWarning.

    The upper modes come from the shift-inverted stiffness form.  Its full
    modes were formed by one more solve with K - sigma M, which multiplies a
    lower mode's share of an upper mode's error by the ratio of their shifted
    eigenvalues, and their moments from the inertia loads at omega_k, which
    multiplies it by (omega_k / omega_j)^2 again; together with the
    eigenvectors' stray rigid part, the top mode's moments were 2e-4 off
    (and mode 4's slopes 1e-5), unflagged.  (Found by
    tests/reference/modes_campaign.py, vehicle extreme-96, rounded here.)"""
    v = Vehicle(
        "heavy stations",
        [0, 0.521, 0.699, 1.427, 1.595, 2.062, 2.587, 3.266, 3.404, 3.479, 4.091]
        + [4.552, 4.963, 5.725],
        [2410, 711000, 524, 5020, 155, 16100, 2100, 69.6, 23.0, 543000, 18600]
        + [35.7, 23000, 782],
        [0, 2.30, 3.08, 4.05],
        [6.52e7, 5.72e7, 2.85e8, 1.67e7],
        "step",
        joint_x=[4.07, 1.11, 2.54],
        joint_kappa=[2.43e-3, 4.41e-6, 4.59e-6],
    )
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        md = free_free_modes(v, 12)
    _check(md, reference_modes(v, 12), _flagged(rec), v.name)


@pytest.mark.parametrize("p", [40, 120])
def test_stiffness_row_an_ulp_from_a_station(p):
    """A beam whose EI steps (1e4 softer between two stations) sit one ulp
    forward of their stations, against the same beam with the steps exactly
    at the stations (the models differ by 1e-15 of the length, far below the
    contract): every mode agrees within the contract or is named by an
    AccuracyWarning.  The ulp-long finite element makes the assembled
    stiffness terms 1e23 times the condensed ones; with the stiffness form's
    estimate relative to the condensed terms only, the upper fallback (p =
    40) returned a spurious mode 37 at 4000 times its frequency, unflagged
    (and on an irregular random vehicle of 101 stations the split left
    modes 7 to 16 1e-2 off); p = 120 checks the split path on this beam."""
    x = np.linspace(0.0, 10.0, p)
    m = np.full(p, 1000.0 / (p - 1))
    m[[0, -1]] /= 2
    a, b = x[p // 3], x[p // 3 + 1]
    exact = Vehicle("exact", x, m, [0.0, a, b], [1e7, 1e3, 1e7], "step")
    shifted = replace(exact, ei_x=[0.0, np.nextafter(a, 11.0), np.nextafter(b, 11.0)])
    want = free_free_modes(exact, p - 2)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        got = free_free_modes(shifted, p - 2)
    flagged = _flagged(rec)
    sign = np.sign(np.sum(got.deflection * want.deflection, axis=1))[:, None]
    e_omega = np.abs(got.omega / want.omega - 1.0)
    e = [
        np.abs(g - sign * w).max(axis=1) / np.abs(w).max(axis=1)
        for g, w in (
            (got.deflection, want.deflection),
            (got.slope, want.slope),
            (got.moment, want.moment),
        )
    ]
    miss = (e_omega > FREQ_RTOL) | (np.maximum.reduce(e) > SHAPE_RTOL)
    silent = [i + 1 for i in np.flatnonzero(miss) if i not in flagged]
    assert not silent, (silent, e_omega.max())
