"""The divergence pencil factored at the flight q (a shift) from
``flight.MARGIN_GMRES_MIN`` stations, and below them where the shifted search
costs no more (``flight._flight_pencil``, with the critical loads' pencils
on the same LU), and the shift-inverted root search.

With the LU of N(sigma) = N0 + sigma N1, the roots t of det(N0 + t N1) = 0
are t = sigma + 1/mu over the eigenvalues mu of -N(sigma)^-1 N1 (condensed to
the load rows): (N0 + t N1) v = 0 <=> (N0 + sigma N1) v = -(t - sigma) N1 v.
ARPACK's eigenvalues of largest |mu| are the roots nearest sigma, every one
within R = 1/min |mu| of it; the disk of radius R about sigma holds the real
interval |t| <= R - sigma, so only roots inside it may be chosen (a smaller
positive root outside the disk may not have been computed).  These tests hold

* the search to roots known by construction (an operator with a prescribed
  spectrum, shifted and unshifted): roots nearest sigma complex or negative,
  and a cluster about sigma that hides the wanted root between 0 and sigma
  (the search must start over unshifted, or warn);
* the shifted pencil to the unshifted one (another operator, another LU) and
  its flexible margin (a rank-2 change of N(q)'s LU) to the margin system's
  own direct solve (LAPACK's banded LU in station order), to 1e-10, on RAM
  III refined to about 2000 stations with thrust, drag, base drag, the
  pitch-rate crossflow (every reading of the axial loads) and the body
  couple, below and beyond q_div;
* a singular N(sigma) (sigma a root): the pencil is not shifted.
"""

import warnings
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse
from strategies import lifting_vehicle, refined_ram3_with_drag

import lvlib
from lvlib.stability import flight
from lvlib.stability.roots import Condensed, below, find_root, smallest_positive
from lvlib.structure.beam import SparseBeam

SPEED = 600.0  # m/s
TERMS = dict(thrust=2e5, drag=True, crossflow=True, speed=SPEED)


def _block(mu):
    """A real block-diagonal matrix with eigenvalues ``mu`` (a complex pair
    given once, as a + bi: the block [[a, b], [-b, a]])."""
    n = sum(2 if np.imag(z) else 1 for z in mu)
    K = np.zeros((n, n))
    i = 0
    for z in mu:
        if np.imag(z):
            a, b = z.real, z.imag
            K[i : i + 2, i : i + 2] = [[a, b], [-b, a]]
            i += 2
        else:
            K[i, i] = z.real
            i += 1
    return K


def _ops(roots, sigma, tail):
    """The condensed operators of a pencil with the given finite roots
    (complex ones once, as a + bi) plus ``tail`` real roots spread over
    [1e3, 1e6] (so that both operators have more than DENSE_MAX rows and go
    to ARPACK): the unshifted one (eigenvalues 1/t) and the one shifted to
    sigma (1/(t - sigma)), with a counter of how often the unshifted one is
    asked for."""
    roots = list(roots) + list(np.geomspace(1e3, 1e6, tail))
    K0 = _block([1.0 / t for t in roots])
    Ks = _block([1.0 / (t - sigma) for t in roots])
    calls = []

    def unshifted():
        calls.append(1)
        return Condensed(K0.shape[0], matvec=lambda y: K0 @ y)

    shifted = Condensed(
        Ks.shape[0], matvec=lambda y: Ks @ y, shift=sigma, unshifted=unshifted
    )
    return shifted, unshifted, calls


def test_roots_nearest_the_shift_complex_or_negative():
    """sigma = 10; the roots nearest it are 10 +/- 0.5i, 9.5 +/- 2i and -1
    (not wanted: complex or negative), the smallest positive root is 14.
    The shifted search finds 14, certified (every root with |t| up to R -
    sigma was computed), without starting over; the unshifted agrees."""
    sigma = 10.0
    shifted, unshifted, calls = _ops(
        [10 + 0.5j, 9.5 + 2j, -1.0, 14.0, 40.0, -60.0], sigma, 400
    )
    r = find_root(shifted)
    assert r.value == pytest.approx(14.0, rel=1e-12)
    assert r.searched >= 14.0
    assert calls == []
    assert find_root(unshifted()).value == pytest.approx(14.0, rel=1e-12)


def test_a_negative_root_between_does_not_hide_the_wanted_one():
    """Roots -2, 3 and 5, sigma = 4 (past the smallest positive root 3, as
    a flight q beyond q_div): the wanted root lies between 0 and sigma and is
    found from the shifted operator."""
    shifted, _, calls = _ops([-2.0, 3.0, 5.0, 9.0], 4.0, 400)
    r = find_root(shifted)
    assert r.value == pytest.approx(3.0, rel=1e-12)
    assert calls == []


def test_a_cluster_about_the_shift_starts_over_unshifted():
    """sigma = 100 with 40 roots within 5 of it: the 16 nearest (the most a
    shifted search asks for) reach no farther than 100 +/- 5, so the smallest
    positive root 1 (between 0 and sigma) is not certified: the search starts
    over unshifted and finds it.  Without an unshifted operator to fall back
    on, it warns and reports none, never a root of the cluster as the
    smallest."""
    cluster = list(np.linspace(95.0, 105.0, 40))
    shifted, _, calls = _ops([1.0] + cluster, 100.0, 300)
    r = find_root(shifted)
    assert calls == [1]
    assert r.value == pytest.approx(1.0, rel=1e-12)
    alone = replace(shifted, unshifted=None)
    with pytest.warns(lvlib.AccuracyWarning, match="cannot be excluded"):
        r = find_root(alone)
    assert r.value is None
    assert r.searched < 1.0  # nothing at or above the true root was claimed


def test_an_unconverged_probe_goes_on_with_the_full_search(monkeypatch):
    """The shifted search's first ARPACK call (the probe: a small basis, few
    restarts) may stop short (ArpackNoConvergence); the search then goes on
    with ARNOLDI_K eigenvalues, never reporting what the probe did not
    settle.  With a basis of 9 and one restart, 30 roots packed within 1 % of
    one another (1 to 1.01, sigma = 0.5) cannot converge in the probe; the
    16 nearest sigma then lie within R = 0.506 of it, which certifies only
    |t| <= R - sigma = 0.006, so the search starts over unshifted and finds
    the smallest, 1."""
    from lvlib.stability import roots

    raised = []
    arnoldi = roots._arnoldi

    def spy(*a, **k):
        try:
            return arnoldi(*a, **k)
        except roots.scipy.sparse.linalg.ArpackNoConvergence:
            raised.append(a[1])
            raise

    monkeypatch.setattr(roots, "_arnoldi", spy)
    monkeypatch.setattr(roots, "ARNOLDI_SHIFT_PROBE", (4, 9, 1))
    shifted, unshifted, calls = _ops(list(np.linspace(1.0, 1.01, 30)), 0.5, 400)
    r = find_root(shifted)
    assert raised == [4]
    assert calls == [1]
    assert r.value == pytest.approx(1.0, rel=1e-12)
    assert find_root(unshifted()).value == pytest.approx(1.0, rel=1e-12)


def _unshifted(monkeypatch):
    """flight_stability with the divergence pencil never shifted."""
    monkeypatch.setattr(
        flight,
        "_divergence_pencil",
        lambda beam, N0, N1, q: flight._Equilibrated(N0, N1),
    )


def _shifts(monkeypatch, maker: str = "_divergence_pencil"):
    """Record the shift of every divergence pencil flight_stability makes
    with ``flight.<maker>``: ``_divergence_pencil`` (from MARGIN_GMRES_MIN
    stations), or ``_flight_pencil`` (every size: below, its own rule)."""
    shifts = []
    make = getattr(flight, maker)

    def spy(*a):
        pencil = make(*a)
        shifts.append(pencil.shift)
        return pencil

    monkeypatch.setattr(flight, maker, spy)
    return shifts


@pytest.mark.parametrize("model", flight.AXIAL_MODELS)
@pytest.mark.parametrize("couple", [False, True])
@pytest.mark.parametrize("q_fraction", [0.3, 0.85, 1.5])
def test_shifted_pencil_agrees_with_the_unshifted_and_the_direct_margin(
    model, couple, q_fraction, monkeypatch
):
    """q_div from the pencil factored at q against the pencil factored at 0,
    and the flexible margin (from N(q)'s LU below MARGIN_GMRES_INDEX q_div;
    beyond q_div the direct solve) against the direct solve, to 1e-10."""
    v = refined_ram3_with_drag(64, couple)
    assert v.n_stations >= flight.MARGIN_GMRES_MIN
    terms = dict(body_moment=couple, model=model, **TERMS)
    with monkeypatch.context() as m:
        _unshifted(m)
        q_div = lvlib.flight_stability(v, **terms).q_div_Pa
        q = q_fraction * q_div
        old = lvlib.flight_stability(v, q=q, **terms)
    with monkeypatch.context() as m:
        m.setattr(flight, "_margin_gmres", lambda *a, **k: None)
        direct = lvlib.flight_stability(v, q=q, **terms)
    with monkeypatch.context() as m:
        shifts = _shifts(m)
        new = lvlib.flight_stability(v, q=q, **terms)
    assert shifts == [q]
    assert new.q_div_Pa == pytest.approx(old.q_div_Pa, rel=1e-10)
    assert new.q_div_Pa == pytest.approx(q_div, rel=1e-10)
    assert new.static_margin_flexible_m == pytest.approx(
        direct.static_margin_flexible_m, rel=1e-10
    )
    assert new.static_margin_flexible_m == pytest.approx(
        old.static_margin_flexible_m, rel=1e-10
    )


def test_the_rank2_margin_falls_back_to_the_direct_solve(monkeypatch):
    """With no refinement step allowed the rank-2 solve cannot show that
    its margin has settled: it declines and the direct solve answers, to the
    bit."""
    v = refined_ram3_with_drag(64, couple=True)
    terms = dict(body_moment=True, **TERMS)
    q = 0.5 * lvlib.flight_stability(v, **terms).q_div_Pa
    with monkeypatch.context() as m:
        m.setattr(flight, "_margin_gmres", lambda *a, **k: None)
        direct = lvlib.flight_stability(v, q=q, **terms)
    used = []
    gmres = flight._margin_gmres

    def spy(*a, **k):
        out = gmres(*a, **k)
        used.append(out is not None)
        return out

    monkeypatch.setattr(flight, "_margin_gmres", spy)
    monkeypatch.setattr(flight, "MARGIN_REFINE_STEPS", 0)
    new = lvlib.flight_stability(v, q=q, **terms)
    assert used == [False]
    assert new.static_margin_flexible_m == direct.static_margin_flexible_m


def test_small_vehicles_are_shifted_at_the_flight_q(monkeypatch):
    """Below MARGIN_GMRES_MIN stations (the golden outputs' sizes) the pencil
    is factored at the flight q whatever the size of its condensed operator
    (LAPACK's eigenvalues below ARNOLDI_SHIFT_FIRST rows, ARPACK's probe
    first up to DENSE_MAX, ARPACK's beyond), and at 0 without a flight q."""
    shifts = _shifts(monkeypatch, "_flight_pencil")
    few = refined_ram3_with_drag(1, couple=False)  # 32 rows
    between = refined_ram3_with_drag(4, couple=True)  # 177 rows
    many = refined_ram3_with_drag(16, couple=True)  # 693 rows
    assert many.n_stations < flight.MARGIN_GMRES_MIN
    for v in (few, between, many):
        lvlib.flight_stability(v, body_moment=v.cma_s is not None, **TERMS)
    lvlib.flight_stability(few, q=0.0, **TERMS)
    q = few.dynamic_pressure
    assert shifts == [q, q, q, 0.0]


@pytest.mark.parametrize("model", flight.AXIAL_MODELS)
@pytest.mark.parametrize(
    "factor, couple", [(1, False), (2, True), (4, True), (16, True)]
)
def test_small_shifted_pencils_agree_with_the_unshifted(
    model, factor, couple, monkeypatch
):
    """Below MARGIN_GMRES_MIN stations, factored at the flight q (q_div from
    the shifted search, the margin a rank-2 change of N(q)'s LU, and the
    critical thrust's and tail force's pencils shifted to the flight
    condition with that LU, flight._Reshifted: LAPACK's eigenvalues at 32
    stations, ARPACK's probe at 63 and 125, ARPACK's at 497) against every
    pencil factored by
    itself: the same roots and margins to 1e-12 and the same searched
    bounds."""
    v = refined_ram3_with_drag(factor, couple)
    terms = dict(body_moment=couple, model=model, **TERMS)
    with monkeypatch.context() as m:
        m.setattr(
            flight, "_flight_pencil", lambda b, N0, N1, q: flight._Equilibrated(N0, N1)
        )
        old = lvlib.flight_stability(v, **terms)
    answered = []
    reshifted = flight._reshifted_roots

    def spy(*a):
        root = reshifted(*a)
        answered.append(root is not None)
        return root

    with monkeypatch.context() as m:
        shifts = _shifts(m, "_flight_pencil")
        m.setattr(flight, "_reshifted_roots", spy)
        new = lvlib.flight_stability(v, **terms)
    assert shifts == [v.dynamic_pressure]
    assert answered == [True, True]  # the critical thrust and tail force
    for f in (
        "q_div_Pa",
        "static_margin_flexible_m",
        "critical_thrust_N",
        "critical_tail_axial_force_N",
    ):
        assert getattr(new, f) == pytest.approx(getattr(old, f), rel=1e-12), f
    assert new.critical_thrust_searched_N == old.critical_thrust_searched_N
    assert (
        new.critical_tail_axial_force_searched_N
        == old.critical_tail_axial_force_searched_N
    )


def test_a_singular_shifted_pencil_is_not_shifted():
    """N0 = I, N1 = -diag(1/t_i), t_i = 2 (i + 1)^2 (a beam's spacing), and
    sigma = t_0 = 2: N(sigma) is exactly singular (its equilibrated entry
    1/2 - 2 x 1/4 = 0), so the pencil falls back to its LU at 0, whose
    smallest positive root is t_0.  At sigma = 1 it is shifted, and finds
    the same root."""
    n = 2000
    t = 2.0 * np.arange(1, n + 1) ** 2.0
    N0 = scipy.sparse.identity(n, format="csc")
    N1 = scipy.sparse.diags_array(-1.0 / t, format="csc")
    beam = SimpleNamespace(p=n)
    pencil = flight._divergence_pencil(beam, N0, N1, 2.0)
    assert pencil.shift == 0.0
    r = flight._roots(N0, N1, smallest_positive, pencil=pencil)
    assert r.value == pytest.approx(2.0, rel=1e-12)
    shifted = flight._divergence_pencil(beam, N0, N1, 1.0)  # regular at 1
    assert shifted.shift == 1.0
    r = flight._roots(N0, N1, smallest_positive, pencil=shifted)
    assert r.value == pytest.approx(2.0, rel=1e-12)


def test_an_unconverged_shifted_search_starts_over_unshifted(monkeypatch):
    """A very stiff fuzz vehicle (tests/strategies.py's lifting_vehicle, seed
    6, p = 1100: q_div = 2.46e11 Pa) at q = 0.95 q_div: the shifted
    eigenvalues cluster, and ARPACK's k = 8 call did not converge in its
    default 11,000 restarts (12 s, then ArpackNoConvergence out of
    flight_stability).  Bounded by ARNOLDI_SHIFT_MAXITER, the search starts
    over unshifted, as the docstring of find_root promises: the same q_div
    and margin as the pencil never shifted."""
    rng = np.random.default_rng(6)
    v = lifting_vehicle(rng, 1100)
    kw = dict(thrust=float(rng.uniform(0, 5e4)), drag=False, speed=300.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)  # round-off note
        q = 0.95 * lvlib.flight_stability(v, **kw).q_div_Pa  # no q: not shifted
        assert v.n_stations >= flight.MARGIN_GMRES_MIN
        shifted = lvlib.flight_stability(v, q=q, **kw)
        _unshifted(monkeypatch)
        plain = lvlib.flight_stability(v, q=q, **kw)
    assert shifted.q_div_Pa == pytest.approx(plain.q_div_Pa, rel=1e-10)
    assert shifted.static_margin_flexible_m == pytest.approx(
        plain.static_margin_flexible_m, rel=1e-9
    )


@pytest.mark.parametrize("factor", [1, 16])
def test_a_reshifted_search_that_finds_no_root_is_not_taken(factor):
    """Searched below the critical thrust, the critical thrust's pencil shifted
    to the flight thrust with N(q)'s LU finds no root; its bound (how far
    about the shift it looked, on ARPACK's path) is not the unshifted
    search's, so flight._reshifted_roots declines (None) on ARPACK's path, and
    on LAPACK's gives the unshifted search's answer; with the limit above
    the root, the root, to 1e-12."""
    v = refined_ram3_with_drag(factor, couple=True)
    mod = SparseBeam(v)
    T, d, _, _ = flight.resolve_terms(v, thrust=TERMS["thrust"])
    lam = lvlib.model.vehicle.crossflow_factor(v, SPEED, True)
    t = flight._Terms(C=v.cna_s, s=v.cma_s, d=d, T=T, lam=lam)
    q = v.dynamic_pressure
    N0, N1 = flight._pencil_parts(mod, t)
    pencil = flight._flight_pencil(mod, N0, N1, q)
    assert pencil.shift == q
    A = flight._pencil(mod, replace(t, T=0.0), q)
    B = flight._pencil_part(mod, replace(t, T=0.0), q, flight._direction(t, T=1.0))
    root = flight._roots(A, B, below(np.inf), np.inf, False)
    nl = 2 * mod.p
    for limit in (0.5 * root.value, 2.0 * root.value):
        old = flight._roots(A, B, below(limit), limit, False)
        new = flight._reshifted_roots(A, B, T, pencil, nl, below(limit), limit)
        if new is None:
            assert factor == 16 and old.value is None
            continue
        assert new.searched == old.searched
        if old.value is None:
            assert new.value is None
        else:
            assert new.value == pytest.approx(old.value, rel=1e-12)


@pytest.mark.parametrize("eps", [-3e-12, 0.0, 3e-12, -1e-6])
def test_critical_loads_near_the_zero_thrust_divergence(monkeypatch, eps):
    """RAM III (p = 32, thrust 2e5 N, drag and crossflow) at q within 3e-12
    of its q_div at zero thrust: the critical thrust and tail force are
    roots within ZERO_TOL x the limit of 0, where the unshifted search's
    searched bound is |t|_min / ZERO_TOL, below the limit.  The shifted
    search on N(q)'s LU had reported the limit there (4.7e6 against 2.2e5 N,
    review finding); it now leaves such a case to the unshifted search, so
    the four results are the unshifted search's (with its own LU) exactly,
    and at 1e-6 below, where the shifted answer is taken, to 1e-8."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    terms = dict(drag=True, crossflow=True, speed=600.0)
    q0 = lvlib.flight_stability(ram, q=1.0, thrust=0.0, **terms).q_div_Pa
    fields = (
        "critical_thrust_N",
        "critical_thrust_searched_N",
        "critical_tail_axial_force_N",
        "critical_tail_axial_force_searched_N",
    )

    def run():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = lvlib.flight_stability(ram, q=q0 * (1 + eps), thrust=2e5, **terms)
        return [getattr(r, f) for f in fields]

    got = run()
    monkeypatch.setattr(flight, "_reshifted_roots", lambda *a, **k: None)
    want = run()
    for f, a, b in zip(fields, got, want, strict=True):
        if b is None:
            assert a is None, f
        else:
            assert a == pytest.approx(b, rel=1e-8 if eps == -1e-6 else 0.0), f


@pytest.mark.parametrize("factor", [1, 4, 16])  # 45, 177, 693 rows
@pytest.mark.parametrize("ratio", [1e5, 1e7, 1e8])
def test_q_div_does_not_depend_on_the_flight_q(factor, ratio):
    """q_div is a property of the vehicle and its thrust, not of the flight
    q at which the pencil is factored: RAM III with a thrust of 2e5 N (no
    drag, so the axial loads do not grow with q) at q = 1e5 to 1e8 q_div
    gives q_div to 1e-12, without a warning.  (The shifted search had
    formed t = sigma + 1/mu at sigma 1e8 times t: 2.3e-3 off at 32 stations,
    silently; now such a root is searched unshifted, roots._certified.)"""
    v = refined_ram3_with_drag(factor, couple=True)
    terms = dict(body_moment=True, thrust=2e5, drag=False)
    ref = lvlib.flight_stability(v, **terms).q_div_Pa
    with warnings.catch_warnings():
        warnings.simplefilter("error", lvlib.AccuracyWarning)
        far = lvlib.flight_stability(v, q=ratio * ref, **terms).q_div_Pa
    assert far == pytest.approx(ref, rel=1e-12)


def _each_by_itself(v, **kw):
    """flight_stability with every pencil factored by itself, at 0."""
    with pytest.MonkeyPatch.context() as m:
        m.setattr(flight, "_reshifted_roots", lambda *a, **k: None)
        m.setattr(
            flight, "_flight_pencil", lambda b, N0, N1, q: flight._Equilibrated(N0, N1)
        )
        return lvlib.flight_stability(v, **kw)


def _even_vehicle(name: str, p: int, ei: float, nose_lift: float) -> lvlib.Vehicle:
    """p equal stations of 50 kg over 10 m, a constant EI [N m^2], and a
    C_N_alpha S of 0.02 m^2 per station, 1.0 at the tail and ``nose_lift``
    at the nose."""
    c = np.full(p, 0.02)
    c[0], c[-1] = 1.0, nose_lift
    x = np.linspace(0.0, 10.0, p)
    ends = np.array([0.0, 10.0])
    return lvlib.Vehicle(
        name, x, np.full(p, 50.0), ends, np.full(2, ei), "linear", cna_s=c
    )


def test_a_start_vector_the_operator_annihilates():
    """61 equal stations: ARPACK's start vector of ones is a uniform load,
    which the rigid-body acceleration balances, so the condensed operator
    maps it to 0 and ARPACK stops with its error -9 (review finding: a
    traceback out of the shifted probe).  It starts again from another
    vector, and the answers are the unshifted searches'."""
    v = _even_vehicle("uniform", 61, ei=3e6, nose_lift=0.3)
    kw = dict(q=1e4, thrust=0.0, drag=False, crossflow=True, speed=500.0)
    new, old = lvlib.flight_stability(v, **kw), _each_by_itself(v, **kw)
    for f in ("q_div_Pa", "critical_thrust_N", "critical_tail_axial_force_N"):
        assert getattr(new, f) == pytest.approx(getattr(old, f), rel=1e-9), f


@pytest.mark.parametrize("q", [1.0, 1e3])
def test_a_neutral_vehicle_has_the_same_divergence_shifted_or_not(q):
    """A symmetric vehicle (equal masses and EI, equal end lifts, crossflow)
    is neutrally stable: its roots nearest 0 are round-off, about 1e-13 Pa
    (whether one of them is real and positive is round-off's choice too, so
    flight q of that size are not compared), and a root of 2e9 Pa is "at
    infinity" for the unshifted search (1/t below ZERO_TOL of the largest
    1/t).  The shifted search applies that rule too (review finding: at
    these q it had reported q_div = 2.1e9 Pa where the unshifted said
    none)."""
    v = _even_vehicle("sym", 24, ei=16405.23, nose_lift=1.0)
    kw = dict(q=q, thrust=0.0, drag=False, crossflow=True, speed=739.6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        new, old = lvlib.flight_stability(v, **kw), _each_by_itself(v, **kw)
    assert (new.q_div_Pa is None) == (old.q_div_Pa is None)
    if old.q_div_Pa is not None:
        assert new.q_div_Pa == pytest.approx(old.q_div_Pa, rel=1e-9)
