"""Shear deformation and rotary inertia (issue 18) in the influence
coefficients, the free-free modes and the static problems, against the exact
uniform Timoshenko beam (tests/reference/timoshenko.py, which imports no
lvlib solver), closed forms and invariants."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg

import lvlib
from lvlib.model import beam_variant
from lvlib.stability.classical import ClassicalTrim
from lvlib.structure import influence_coefficients
from tests.reference.timoshenko import uniform_free_free


def uniform(p: int, g: float = 0.0, r: float = 0.0) -> lvlib.Vehicle:
    """The uniform beam EI = mu = L = 1 lumped at p equally spaced stations
    (end stations carry half a share); kGA = 1/g, each station's pitch
    inertia r times its share of the length (rho_I = r)."""
    x = np.linspace(0.0, 1.0, p)
    share = np.full(p, x[1])
    share[[0, -1]] /= 2
    kw = {}
    if g:
        kw["kga"] = np.array([1.0 / g])
    if r:
        kw["pitch_inertia"] = r * share
    return lvlib.Vehicle("uniform", x, share, np.zeros(1), np.ones(1), "step", **kw)


CASES = [  # (L / r_g, E / kappa G, shear, rotary)
    (10.0, 3.2, True, True),
    (20.0, 2.6, True, True),
    (50.0, 3.2, True, True),
    (10.0, 3.2, True, False),
    (10.0, 3.2, False, True),
]


@pytest.mark.parametrize(("slender", "e_kg", "shear", "rotary"), CASES)
def test_uniform_free_free_beam_against_the_exact_roots(slender, e_kg, shear, rotary):
    """r = (r_g/L)^2, g = E/(kappa G) r.  The lumped model converges at
    order 2 (observed over p = 101, 201, 401) and its Richardson value
    (4 w_401 - w_201) / 3 matches the exact roots b_n (omega = b_n for
    EI = mu = L = 1) of the frequency equation to 1e-7; the shear-only and
    rotary-only variants against the same equation with the other term
    removed."""
    r = 1.0 / slender**2 if rotary else 0.0
    g = e_kg / slender**2 if shear else 0.0
    exact = uniform_free_free(3, r=r, g=g)
    om = {p: lvlib.free_free_modes(uniform(p, g, r), 3).omega for p in (101, 201, 401)}
    order = np.log2((om[101] - om[201]) / (om[201] - om[401]))
    assert np.all(np.abs(order - 2.0) < 0.05)
    rich = (4.0 * om[401] - om[201]) / 3.0
    assert np.abs(rich / exact - 1.0).max() < 1e-7
    # and the effect is there: Euler-Bernoulli is far off
    eb = uniform_free_free(3, r=0.0, g=0.0)
    assert np.all(np.abs(eb / exact - 1.0) > 1e-3)


def test_the_limits_are_the_euler_bernoulli_beam():
    """kGA -> infinity and J -> 0 perturb omega^2 by O(g b^2) and O(r b^2):
    with g = r = 1e-13 the lumped modes equal Euler-Bernoulli's to 1e-9
    (b_3^2 g ~ 1.5e-9 at most, and the difference is far below it)."""
    p = 60
    eb = lvlib.free_free_modes(uniform(p), 3)
    for g, r in ((1e-13, 0.0), (0.0, 1e-13), (1e-13, 1e-13)):
        m = lvlib.free_free_modes(uniform(p, g, r), 3)
        assert np.abs(m.omega / eb.omega - 1).max() < 1e-9
        assert np.abs(m.deflection - eb.deflection).max() < 1e-8
        assert np.abs(m.moment - eb.moment).max() < 1e-8 * np.abs(eb.moment).max()


def test_beam_variant_gives_the_four_models():
    """beam_variant drops each column; the rotary-only and shear-only models
    lie between Euler-Bernoulli and Timoshenko (both effects lower every
    frequency)."""
    v = uniform(80, 3.2 / 100, 1 / 100)
    om = {
        (s, ri): lvlib.free_free_modes(
            beam_variant(v, shear=s, rotary_inertia=ri), 3
        ).omega
        for s in (False, True)
        for ri in (False, True)
    }
    assert np.all(om[True, True] < om[True, False])
    assert np.all(om[True, True] < om[False, True])
    assert np.all(om[True, False] < om[False, False])
    assert np.all(om[False, True] < om[False, False])
    assert beam_variant(v, shear=False).kga is None
    assert beam_variant(v, rotary_inertia=False).pitch_inertia is None


def test_modes_are_orthogonal_in_the_metric_with_pitch_inertia():
    """A non-uniform vehicle with joints, shear and pitch inertias: the modes
    are orthogonal in sum m y_i y_j + sum J psi_i psi_j (the kinetic energy's
    metric), carry no net inertia force or moment (couples included), and
    the moment vanishes at the nose and is minus the tail's own inertia
    couple just forward of the tail; the shear per mode and the moments
    obey the clamped beam's recurrence."""
    base = lvlib.load_vehicle(lvlib.data_path("three_stage"))
    rng = np.random.default_rng(3)
    ei = base.ei
    v = replace(
        base,
        kga=ei / (0.05 * base.length) ** 2 * rng.uniform(0.5, 2.0, ei.size),
        pitch_inertia=base.mass * (0.03 * base.length) ** 2,
    )
    m = lvlib.free_free_modes(v, 4)
    w2 = m.omega**2
    G = (m.deflection * v.mass) @ m.deflection.T + (
        m.slope * v.pitch_inertia
    ) @ m.slope.T
    off = G - np.diag(np.diag(G))
    assert np.abs(off).max() < 1e-8 * np.diag(G).min()
    assert np.allclose(np.diag(G), m.generalized_mass, rtol=1e-12)
    x = v.x - v.x_cg
    F = w2[:, None] * v.mass * m.deflection
    C = w2[:, None] * v.pitch_inertia * m.slope
    scale = np.abs(F).sum(axis=1) * v.length
    assert np.all(np.abs(F.sum(axis=1)) < 1e-9 * np.abs(F).sum(axis=1))
    assert np.all(np.abs(F @ x + C.sum(axis=1)) < 1e-9 * scale)
    # the moment just forward of the tail is all but the tail's own couple
    assert np.all(np.abs(m.moment[:, 0] + C[:, 0]) < 1e-9 * scale)
    assert np.all(np.abs(m.moment[:, -1]) < 1e-9 * scale)
    # the shear per mode: V_s = sum_{r>s} F_r, and the moment steps by the
    # segment's shear times its length plus the couple at its forward end,
    # M_s - M_{s+1} = h_s V_s + C_{s+1} (the recurrence of the clamped beam)
    h = np.diff(v.x)
    step = m.moment[:, :-1] - m.moment[:, 1:]
    assert np.allclose(
        step, h * m.shear[:, :-1] + C[:, 1:], rtol=0, atol=1e-9 * scale[:, None]
    )
    assert np.allclose(m.shear[:, 0], -F[:, 0], rtol=1e-9)
    assert np.all(m.shear[:, -1] == 0)


def test_slopes_from_equilibrium_are_the_eigenvector_rotations():
    """The section rotations of the stations with a pitch inertia are
    unknowns of the eigenproblem; the reported slopes are integrated from the
    moments of the inertia loads and couples.  The two agree to round-off
    (a missing couple term, found this way, made them differ by 3e-3)."""
    from lvlib.structure import modes as M

    base = lvlib.load_vehicle(lvlib.data_path("three_stage"))
    v = replace(
        base,
        kga=base.ei / (0.05 * base.length) ** 2,
        pitch_inertia=base.mass * (0.03 * base.length) ** 2,
    )
    sc = M._scaled(v)
    J = sc.vehicle.pitch_inertia
    om, y, slope, moment, _, _ = M._rotary_modes(v, sc, 4, "eigh")
    # the eigenvector's rotations, recovered from the same modes: the
    # couple-rotation block applied to the inertia loads
    F = y * sc.m[:, None] * om**2
    C = slope * J[:, None] * om**2
    _, rot_c = sc.ic.couple_dot(C)
    psi = sc.ic.psi_dot(F) + rot_c  # clamped at station 0
    psi += slope[:1] - psi[:1]  # the rigid rotation
    assert np.abs(psi - slope).max() < 1e-10 * np.abs(slope).max()


def test_cantilever_deflection_and_slope_with_shear():
    """Clamped at station 0, a tip force F at x = L on a uniform beam:
    deflection F L^3 / (3 EI) + F L / kGA (bending plus the shear strain F /
    kGA over the length), section rotation F L^2 / (2 EI), and the centreline
    slope at a station the rotation F (L x - x^2/2) / EI plus the shear strain
    averaged over the station's share of the length (half-way to each
    neighbour): F / kGA at every station, the tip's share lying aft of it
    and the tail's forward of it."""
    EI, kGA, L, F = 3.0e6, 2.0e7, 4.0, 1.0
    x = np.linspace(0.0, L, 9)
    v = lvlib.Vehicle(
        "c", x, np.ones(9), np.zeros(1), np.array([EI]), "step", kga=np.array([kGA])
    )
    ic = influence_coefficients(v)
    f = np.zeros(9)
    f[-1] = F
    defl, slope, psi = ic.sigma() @ f, ic.rho() @ f, ic.psi() @ f
    bend = F * (L * x**2 / 2 - x**3 / 6) / EI
    assert np.allclose(defl, bend + F * x / kGA, rtol=1e-13, atol=0)
    rot = F * (L * x - x**2 / 2) / EI
    assert np.allclose(psi, rot, rtol=1e-13, atol=0)
    # the mean strain over each station's share: F / kGA everywhere (the
    # tail's share lies forward of it, the loaded nose's aft of it)
    strain = np.full(9, F / kGA)
    assert np.allclose(slope, rot + strain, rtol=1e-13, atol=0)
    # the products agree with the matrices
    rng = np.random.default_rng(0).standard_normal((9, 2))
    assert np.allclose(ic.sigma_dot(rng), ic.sigma() @ rng, rtol=1e-13, atol=1e-20)
    assert np.allclose(ic.rho_dot(rng), ic.rho() @ rng, rtol=1e-13, atol=1e-20)


def _trim_q_div(v: lvlib.Vehicle) -> float:
    """q_div from the trim problem over every station, written out here:
    loads F_r = q C_r alpha_r - m_r a, alpha = theta_0 + rho F (the centreline
    slope), sum F = 0, sum x F = 0: a generalized eigenproblem in q."""
    ic = influence_coefficients(v)
    p, C, m = v.n_stations, v.cna_s, v.mass
    A0, A1 = np.zeros((p + 2, p + 2)), np.zeros((p + 2, p + 2))
    A0[:p, :p] = np.eye(p)
    A0[:p, p + 1] = m
    A1[:p, :p] = C[:, None] * ic.rho()
    A1[:p, p] = C
    A0[p, :p], A0[p + 1, :p] = 1.0, ic.x
    q = scipy.linalg.eigvals(A0, A1)
    q = q[np.isfinite(q)]
    q = q[np.abs(q.imag) <= 1e-9 * np.abs(q)].real
    return float(q[q > 0].min())


def test_divergence_with_shear_three_ways(sparse_pencil):
    """RAM III with a shear stiffness: the classical condensation (slopes
    relative to the tail's centreline), the powered-flight pencil with its
    terms off and the full trim eigenproblem above give one q_div to 1e-9,
    lower than Euler-Bernoulli's (shear only adds flexibility)."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    v = replace(ram, kga=np.linspace(1e7, 3e7, ram.ei.size))
    ref = _trim_q_div(v)
    qd = lvlib.divergence(v).q_div
    fs = lvlib.flight_stability(v)
    assert qd == pytest.approx(ref, rel=1e-9)
    assert fs.q_div_Pa == pytest.approx(ref, rel=1e-9)
    assert qd < lvlib.divergence(ram).q_div
    t = ClassicalTrim(v)
    c = t.coefficients(None)
    assert t.q_div_dense(c) == pytest.approx(ref, rel=1e-9)


def test_flexible_margin_with_shear_two_ways(sparse_pencil):
    """The classical margin and the pencil's (terms off) at one q, and the
    classical dense cross-check, agree with shear; rotary inertia does not
    enter the static problems (same margin with and without it)."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    v = replace(ram, kga=np.linspace(1e7, 3e7, ram.ei.size))
    q = 3.0e5
    sm = lvlib.static_margin(v, q).flexible
    fs = lvlib.flight_stability(replace(v, dynamic_pressure=q))
    assert fs.static_margin_flexible_m == pytest.approx(sm, rel=1e-9)
    t = ClassicalTrim(v)
    assert t.flexible_margin_dense(t.coefficients(None), q) == pytest.approx(
        sm, rel=1e-9
    )
    w = replace(v, pitch_inertia=ram.mass * 0.1)
    assert lvlib.static_margin(w, q).flexible == sm
    assert lvlib.divergence(w).q_div == lvlib.divergence(v).q_div


def test_batch_study_takes_the_shear_stiffness():
    """batch_study's stacked kernels (a separate assembly of sigma and rho)
    with kGA: frequencies, q_div and margins equal the single calls on each
    variant (the joint flexibilities doubled in the second sample); the
    sweep over C_0 likewise."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    v = replace(ram, kga=np.linspace(1e7, 3e7, ram.ei.size))
    J = v.joint_x.size
    df = lvlib.batch_study(
        v, kappa_factor=np.array([[1.0] * J, [2.0] * J]), n_modes=3, stability=True
    )
    for i, f in enumerate((1.0, 2.0)):
        w = replace(v, joint_kappa=f * v.joint_kappa)
        om = lvlib.free_free_modes(w, 3).omega
        got = df.loc[i, ["omega_1_rad_s", "omega_2_rad_s", "omega_3_rad_s"]]
        assert np.allclose(got.to_numpy(float), om, rtol=1e-9)
        assert df.loc[i, "q_div_Pa"] == pytest.approx(lvlib.divergence(w).q_div, 1e-9)
        assert df.loc[i, "static_margin_flexible_m"] == pytest.approx(
            lvlib.static_margin(w, v.dynamic_pressure).flexible, rel=1e-9
        )
    sw = lvlib.sweep_cna_s0(v, [1.0, 1.59])
    assert sw.loc[0, "q_div_Pa"] == pytest.approx(
        lvlib.divergence(v.with_cna_s0(1.0)).q_div, rel=1e-9
    )


def test_batch_study_takes_the_pitch_inertias():
    """batch_study's stacked modes with pitch inertias (its own assembly of
    the block flexibility of translations and rotations, with the joints as
    a low-rank part) on data/three_stage_timoshenko: joint, mass and EI
    variants give the single calls' frequencies to 1e-12."""
    from lvlib.model import scale_stiffness, stiffness_segments

    v = lvlib.load_vehicle(lvlib.data_path("three_stage_timoshenko"))
    rng = np.random.default_rng(0)
    kf = rng.lognormal(0.0, 0.5, (3, v.joint_x.size))
    mf = rng.uniform(0.8, 1.2, (3, v.n_stations))
    ef = rng.uniform(0.7, 1.3, (3, stiffness_segments(v)))
    cols = ["omega_1_rad_s", "omega_2_rad_s", "omega_3_rad_s"]
    df = lvlib.batch_study(v, kappa_factor=kf, mass_factor=mf, n_modes=3)
    de = lvlib.batch_study(v, ei_factor=ef, n_modes=3)
    for i in range(3):
        w = replace(v, joint_kappa=v.joint_kappa * kf[i], mass=v.mass * mf[i])
        got = df.loc[i, cols].to_numpy(float)
        assert np.allclose(got, lvlib.free_free_modes(w, 3).omega, rtol=1e-12)
        got = de.loc[i, cols].to_numpy(float)
        want = lvlib.free_free_modes(scale_stiffness(v, ef[i]), 3).omega
        assert np.allclose(got, want, rtol=1e-12)


def test_the_finite_element_cross_check_is_the_same_discrete_model():
    """The finite-element model (lvlib.structure.fe_model: exact Timoshenko
    elements between the stations, masses and pitch inertias on the nodes,
    joints as springs) and the influence-coefficient method are two
    formulations of one lumped vehicle: on data/three_stage_timoshenko
    (joints, shear, pitch inertias) their frequencies agree to 1e-12, their
    shapes, slopes and moments to 1e-10; the sparse path (method='sparse',
    the finite elements again, with the moments summed here with the
    couples) likewise.  Divergence and the margin of RAM III with shear
    against the finite-element statics to 1e-12."""
    from lvlib.structure.fe_model import fem_free_free_modes
    from lvlib.verification import fem_divergence, fem_static_margin

    v = lvlib.load_vehicle(lvlib.data_path("three_stage_timoshenko"))
    assert v.kga is not None and v.pitch_inertia is not None
    a = lvlib.free_free_modes(v, 5)
    b = fem_free_free_modes(v, 5)
    assert np.abs(a.omega / b.omega - 1).max() < 1e-12
    for name in ("deflection", "slope"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.abs(x - y).max() < 1e-10 * np.abs(x).max()
    s = lvlib.free_free_modes(v, 5, method="sparse")
    for name in ("omega", "deflection", "slope", "moment"):
        x, y = getattr(a, name), getattr(s, name)
        assert np.abs(x - y).max() < 1e-10 * np.abs(x).max()
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    w = replace(ram, kga=np.linspace(1e7, 3e7, ram.ei.size))
    assert lvlib.divergence(w).q_div == pytest.approx(fem_divergence(w), rel=1e-12)
    assert lvlib.static_margin(w, 3e5).flexible == pytest.approx(
        fem_static_margin(w, q=3e5).flexible, rel=1e-12
    )


@pytest.mark.parametrize("spread", [0.0, 3.0, 6.0, 9.0])
def test_rotary_modes_keep_their_contract_or_say_so(spread):
    """Masses and pitch inertias spread over exp(+-spread) and joints softened
    up to exp(spread): where no AccuracyWarning is given, the frequencies
    agree with the independent finite-element model to the contract
    (FREQUENCY_RTOL, with the model's own round-off) and the slopes to
    SHAPE_RTOL; a mode beyond it is named in a warning (this path has no
    stiffness-form fallback)."""
    import warnings

    from lvlib.accuracy import FREQUENCY_RTOL, SHAPE_RTOL
    from lvlib.structure.fe_model import fem_free_free_modes

    base = lvlib.load_vehicle(lvlib.data_path("three_stage_timoshenko"))
    rng = np.random.default_rng(0)
    p = base.n_stations
    v = replace(
        base,
        mass=base.mass * np.exp(rng.uniform(-1, 1, p) * spread),
        pitch_inertia=base.pitch_inertia * np.exp(rng.uniform(-1, 1, p) * spread),
        joint_kappa=base.joint_kappa
        * np.exp(spread * rng.uniform(0, 1, base.joint_kappa.size)),
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = lvlib.free_free_modes(v, 6)
    import re

    ok = np.ones(6, bool)
    for w in caught:  # "modes 5 to 6 of 6 are not accurate ..." or "3, 5"
        assert issubclass(w.category, lvlib.AccuracyWarning)
        names = re.search(r"modes ([\d, to]+) of 6", str(w.message)).group(1)
        for part in names.split(", "):
            lo, _, hi = part.partition(" to ")
            ok[int(lo) - 1 : int(hi or lo)] = False
    b = fem_free_free_modes(v, 6)
    assert np.all(np.abs(a.omega / b.omega - 1)[ok] < FREQUENCY_RTOL)
    err = np.abs(a.slope - b.slope).max(axis=1) / np.abs(b.slope).max(axis=1)
    assert np.all(err[ok] < SHAPE_RTOL)


@pytest.mark.parametrize("thrust", [15.0, 30.0])
def test_modes_under_thrust_with_shear_and_rotary_inertia(thrust):
    """The follower-thrust modes of the uniform free-free Timoshenko beam
    (EI = mu = L = 1, r = 0.004, g = 0.0128, thrust T in EI/L^2, compression
    T (1 - x)) against the transfer-matrix reference.  The lumped model is
    Engesser's reading of shear under an axial load (the section is sheared
    by the force normal to the deformed axis, V + P w': the string loads of
    the axial forces are transverse station loads, and the shear they carry
    strains the beam) with the thrust along the tail's section (psi(0), the
    frame's attitude); the reference posed so agrees to 1e-7 after one
    Richardson step.  Rotary inertia alone (no convention involved) agrees
    with the reference's default reading likewise.  The other readings
    differ at O(T g): the test also shows that they are not what lvlib
    solves."""
    from lvlib.structure.thrust import modes_under_thrust
    from tests.reference import timoshenko as tim

    r, g = 0.004, 0.0128

    def lumped(g_, r_):
        om = {
            p: modes_under_thrust(uniform(p, g_, r_), thrust, 2).omega.real
            for p in (101, 201, 401)
        }
        return (4 * om[401] - om[201]) / 3

    def ref(**kw):
        return tim.frequencies(
            tim.Beam(length=1.0, ei=1.0, mu=1.0, **kw),
            2,
            axial=lambda x: thrust * (1 - x),
            tail_follower=thrust,
            steps=200,
            **({"follower_axis": "section"} if "kga" in kw else {}),
        )

    both = ref(kga=1 / g, rho_i=r, shear_force="engesser")
    assert np.abs(lumped(g, r) / both - 1).max() < 1e-7
    assert np.abs(lumped(0.0, r) / ref(rho_i=r) - 1).max() < 1e-7
    if thrust:
        other = tim.frequencies(
            tim.Beam(length=1.0, ei=1.0, mu=1.0, kga=1 / g, rho_i=r),
            2,
            axial=lambda x: thrust * (1 - x),
            tail_follower=thrust,
            steps=200,
        )
        assert np.abs(other / both - 1).max() > 1e-3


def test_static_problems_with_shear_converge_at_second_order():
    """A uniform beam (EI = mu = L = 1, kGA = 100) with a distributed lift
    (12 e^(-x/0.08) + 4 e^(-(1-x)/0.1) per unit length, lumped with the
    masses' shares): q_div and the flexible margin at half of it converge
    at order 2 over p = 51 ... 801 (the slope at a station is the mean
    over its share of the length; the plain mean of the two sides would
    misplace the end stations' shares by O(h) and give order 1), as
    without shear.  The pencil agrees with the classical path throughout."""
    ps = (51, 101, 201, 401, 801)

    def vehicle(p, g):
        v = uniform(p, g)
        return replace(
            v, cna_s=v.mass * (12 * np.exp(-v.x / 0.08) + 4 * np.exp(-(1 - v.x) / 0.1))
        )

    for g in (0.0, 0.01):
        q = np.array([lvlib.divergence(vehicle(p, g)).q_div for p in ps])
        order = np.log2(-np.diff(q)[:-1] / -np.diff(q)[1:])
        assert np.all(np.abs(order - 2) < 0.05)
        m = np.array(
            [lvlib.static_margin(vehicle(p, g), 0.5 * q[-1]).flexible for p in ps]
        )
        order = np.log2(np.diff(m)[:-1] / np.diff(m)[1:])
        assert np.all(np.abs(order - 2) < 0.05)
        fs = lvlib.flight_stability(vehicle(201, g))
        assert fs.q_div_Pa == pytest.approx(q[2], rel=1e-10)


def test_command_line_switches(capsys):
    """lvlib modes --no-shear / --no-rotary-inertia solve the variant that
    beam_variant makes (the JSON frequencies equal the API's), the header
    names the effects kept, and stability takes --no-shear only (an unknown
    flag is one line, exit 2)."""
    import json

    from lvlib.cli import main

    folder = str(lvlib.data_path("three_stage_timoshenko"))
    v = lvlib.load_vehicle(folder)
    for flags, kw in (
        ([], {}),
        (["--no-shear"], {"shear": False}),
        (["--no-rotary-inertia"], {"rotary_inertia": False}),
        (
            ["--no-shear", "--no-rotary-inertia"],
            {"shear": False, "rotary_inertia": False},
        ),
    ):
        assert main(["modes", folder, "--json", *flags]) == 0
        got = json.loads(capsys.readouterr().out)["omega_rad_s"]
        want = lvlib.free_free_modes(beam_variant(v, **kw), 3).omega
        assert np.allclose(got, want, rtol=1e-13)
        assert main(["modes", folder, *flags]) == 0
        head = capsys.readouterr().out.splitlines()[0]
        assert ("shear deformation" in head) == kw.get("shear", True)
        assert ("rotary inertia" in head) == kw.get("rotary_inertia", True)
    assert main(["stability", str(lvlib.data_path("ram3")), "--no-rotary-inertia"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("lvlib: error:")
