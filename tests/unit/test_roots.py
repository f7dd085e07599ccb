"""One driver for the roots of every trim pencil (lvlib.stability.roots).

The classical problem and the powered-flight problem are one pencil; the
classical condensation and the sparse LU are two constructions of the same
condensed operator -B_R A^-1 P_R^T, whose eigenvalues mu are 1/q of the
roots.  These tests hold the driver to roots known by construction, and the
two constructions to one spectrum.
"""

import warnings
from dataclasses import replace

import numpy as np
import pytest

import lvlib
from lvlib._numerics import REAL_TOL, ZERO_TOL
from lvlib.model import refine_stations
from lvlib.stability import classical, flight, roots
from lvlib.stability.roots import (
    Condensed,
    below,
    find_root,
    smallest_positive,
    smallest_positive_roots,
)


def similar(mu, seed=0):
    """A nonsymmetric matrix with eigenvalues ``mu`` (a real pair a +/- bi
    given as the two conjugates): V diag(mu) V^-1 made real by the 2 x 2 real
    block [[a, b], [-b, a]] for each pair."""
    rng = np.random.default_rng(seed)
    n = len(mu)
    D = np.zeros((n, n))
    i = 0
    mu = list(mu)
    while i < n:
        z = mu[i]
        if abs(np.imag(z)) > 0:
            a, b = z.real, abs(z.imag)
            D[i : i + 2, i : i + 2] = [[a, b], [-b, a]]
            i += 2
        else:
            D[i, i] = z.real
            i += 1
    V = np.eye(n) + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n)
    return V @ D @ np.linalg.inv(V)


def dense(K):
    return Condensed(K.shape[0], matrix=lambda: K.copy(), matvec=lambda y: K @ y)


def test_smallest_positive_root_among_real_ones():
    """mu = 4, 2, -3, 1 +/- 1i: the real positive mu are 4 and 2, so the
    smallest positive root is t = 1/4; the complex pair is not a root."""
    K = similar([4.0, 2.0, -3.0, 1 + 1j, 1 - 1j] + [0.0] * 35)
    r = find_root(dense(K))
    assert r.value == pytest.approx(0.25, rel=1e-12)
    # every root up to 1 / (ZERO_TOL * max |mu|) was examined
    assert r.searched == pytest.approx(1 / (ZERO_TOL * 4.0), rel=1e-12)
    # below(0.2) admits none: 1/4 and 1/2 are above it
    assert find_root(dense(K), below(0.2), 0.2).value is None


def test_round_off_eigenvalues_are_no_roots():
    """A positive mu at 1e-11 of the largest is zero to the rule (a root
    1e11 times the smallest, no answer); a real mu with a round-off
    imaginary part (1e-9 relative) is real; one with 1e-6 is not."""
    tiny = similar([-1.0, 1e-11] + [0.0] * 40)
    assert find_root(dense(tiny)).value is None
    mu = np.array([-1.0, 0.5 + 0.5e-9j, 0.25 + 0.25e-6j])
    assert smallest_positive_roots(mu) == pytest.approx(2.0)
    assert 1e-9 < REAL_TOL < 1e-6
    stacked = np.array([[-1.0, 2.0, 0.5], [-1.0, -2.0, 1e-12]])
    out = smallest_positive_roots(stacked)
    assert out[0] == pytest.approx(0.5) and np.isnan(out[1])


def test_dense_and_arnoldi_agree(monkeypatch):
    """An operator of 400 rows with eigenvalues 1/k^2 (k = 1 ... 400) of
    alternating sign and a complex pair on top: the smallest positive root
    is t = 1 (mu = 1) on both paths."""
    k = np.arange(1, 399)
    mu = list(np.where(k % 2 == 1, 1.0, -1.0) / k**2) + [1.5 + 0.5j, 1.5 - 0.5j]
    K = similar(mu, seed=1)
    assert not roots.dense_path(K.shape[0])
    arnoldi = find_root(dense(K)).value
    monkeypatch.setattr(roots, "DENSE_MAX", 1000)
    assert roots.dense_path(K.shape[0])
    lapack = find_root(dense(K)).value
    assert arnoldi == pytest.approx(1.0, rel=1e-10)
    assert lapack == pytest.approx(1.0, rel=1e-10)


def test_arnoldi_first_gives_lapacks_root_and_bound(monkeypatch):
    """From ARNOLDI_FIRST rows up to DENSE_MAX, ARPACK is asked first.  On
    an operator of 200 rows with eigenvalues 1/k^2 of alternating sign (the
    smallest positive root t = 1, mu = 1, the largest |mu| = 1.5 of a
    complex pair) it answers alone (LAPACK is not called), and its root
    and searched bound, 1/(ZERO_TOL * 1.58), are LAPACK's.  Where its
    eigenvalues hold no wanted root (below(0.5): t = 1 is beyond), LAPACK
    decides, with its own bound."""
    k = np.arange(1, 199)
    mu = list(np.where(k % 2 == 1, 1.0, -1.0) / k**2) + [1.5 + 0.5j, 1.5 - 0.5j]
    K = similar(mu, seed=2)
    n = K.shape[0]
    assert roots.ARNOLDI_FIRST <= n and roots.dense_path(n)
    lapack = roots._dense_eigenvalues  # the reference: every eigenvalue
    monkeypatch.setattr(roots, "ARNOLDI_FIRST", 10**9)
    ref = find_root(dense(K))
    ref_none = find_root(dense(K), below(0.5), 0.5)
    monkeypatch.undo()

    calls = []

    def counted(op):
        calls.append(op.size)
        return lapack(op)

    monkeypatch.setattr(roots, "_dense_eigenvalues", counted)
    got = find_root(dense(K))
    assert calls == []  # ARPACK answered alone
    assert got.value == pytest.approx(1.0, rel=1e-10)
    assert got.value == pytest.approx(ref.value, rel=1e-12)
    assert got.searched == pytest.approx(1 / (ZERO_TOL * abs(1.5 + 0.5j)), rel=1e-10)
    assert got.searched == pytest.approx(ref.searched, rel=1e-12)
    none = find_root(dense(K), below(0.5), 0.5)
    assert calls == [n]  # no wanted root among ARPACK's: LAPACK decided
    assert none == ref_none and none.value is None


def test_arnoldi_first_on_the_nasa_deck_meshes(monkeypatch):
    """The NASA deck lumped at 137 stations: the classical q_div (an
    operator of 133 rows, ARPACK first) and the powered-flight roots (q_div,
    critical thrust and tail force: shift-inverted operators of 137 to 182
    rows, ARPACK's probe first) are LAPACK's to 1e-12, with the same
    searched bounds (LAPACK's everywhere: ARNOLDI_FIRST and
    ARNOLDI_SHIFT_FIRST out of reach)."""
    from lvlib.stability import flight

    v = lvlib.load_vehicle(lvlib.data_path("lar12004_sample")).lumped(137)
    sizes, probed = [], []
    real, probe = roots._arnoldi_first, roots._probe

    def spy(op, *a, **k):
        sizes.append(op.size)
        return real(op, *a, **k)

    def probe_spy(op, *a, **k):  # (shifted_probe's, and find_root's)
        found, far = probe(op, *a, **k)
        probed.append((op.size, found is not None and not far))
        return found, far

    monkeypatch.setattr(roots, "_arnoldi_first", spy)
    monkeypatch.setattr(roots, "_probe", probe_spy)
    fast = lvlib.flight_stability(v), lvlib.divergence(v)
    assert sizes == [133]  # the classical search asked ARPACK first
    assert len(probed) == 3  # q_div, critical thrust, tail force: answered
    assert all(n >= roots.ARNOLDI_SHIFT_FIRST and ok for n, ok in probed)
    monkeypatch.setattr(roots, "ARNOLDI_FIRST", 10**9)
    for m in (roots, flight):
        monkeypatch.setattr(m, "ARNOLDI_SHIFT_FIRST", 10**9)
    ref = lvlib.flight_stability(v), lvlib.divergence(v)
    assert len(probed) == 3  # (LAPACK alone this time)
    for f in (
        "q_div_Pa",
        "static_margin_flexible_m",
        "critical_thrust_N",
        "critical_tail_axial_force_N",
        "critical_thrust_searched_N",
        "critical_tail_axial_force_searched_N",
    ):
        assert getattr(fast[0], f) == pytest.approx(getattr(ref[0], f), rel=1e-12), f
    assert fast[1].q_div == pytest.approx(ref[1].q_div, rel=1e-12)


def test_arnoldi_shortfall_is_an_accuracy_warning():
    """No positive root among eigenvalues that decay too slowly to settle
    the question within ARNOLDI_K_MAX: an AccuracyWarning, and the searched
    bound says how far the roots were examined."""
    n = 2000
    mu = -1.0 / np.arange(1, n + 1)  # all negative, slowly decaying
    op = Condensed(n, matvec=lambda y: mu * y, what="a test operator")
    with pytest.warns(lvlib.AccuracyWarning, match="a test operator"):
        r = find_root(op)
    assert r.value is None and np.isfinite(r.searched)
    assert r.searched < 1 / (ZERO_TOL * 1.0)


def spectra(monkeypatch, v, **kw):
    """The condensed divergence operators of flight_stability's two paths,
    recorded where they reach find_root: the classical closed form, and the
    sparse pencil (CLASSICAL_CLOSED_FORM off; shift-inverted at the flight
    q, flight._flight_pencil, its eigenvalues 1/(t - q) mapped back to 1/t)."""
    seen = []

    def record(module):
        real = module.find_root

        def spy(op, *a, **k):
            if op.size:
                mu = np.linalg.eigvals(op.matrix())
                seen.append(mu / (1.0 + op.shift * mu))
            return real(op, *a, **k)

        monkeypatch.setattr(module, "find_root", spy)

    record(classical)
    lvlib.flight_stability(v, **kw)
    closed = seen[0]
    seen.clear()
    record(flight)
    monkeypatch.setattr(flight, "CLASSICAL_CLOSED_FORM", False)
    lvlib.flight_stability(v, **kw)
    return closed, seen[0]  # the q pencil is the first root asked for


def nonzero_sorted(mu):
    mu = mu[np.abs(mu) > 1e-10 * np.abs(mu).max()]
    return mu[np.lexsort((mu.imag, mu.real))]


@pytest.mark.parametrize("refine, shear", [(1, False), (4, False), (1, True)])
def test_two_constructions_one_spectrum(monkeypatch, refine, shear):
    """With every powered-flight term off the classical condensation
    diag(C_S) (rho E)_SS and the sparse pencil's -B_R A^-1 P_R^T have the same
    nonzero eigenvalues (they are one operator up to a similarity and zero
    rows: the pencil's load rows off the lifting stations carry no q term),
    not only the same largest one: RAM III (four joints), refined, and with
    a shear stiffness."""
    v = refine_stations(lvlib.load_vehicle(lvlib.data_path("ram3")), refine)
    if shear:
        v = replace(v, kga=np.linspace(1e7, 3e7, v.ei.size))
    closed, sparse = spectra(monkeypatch, v, thrust=0.0, drag=False)
    a, b = nonzero_sorted(closed), nonzero_sorted(sparse)
    assert a.size == b.size
    scale = np.abs(a).max()
    assert np.abs(a - b).max() <= 1e-9 * scale


def test_the_classical_problem_is_the_pencil_with_its_terms_off():
    """flight_stability with every term off and lvlib.assess are one
    computation: equal to the bit (and the sparse pencil agrees to 1e-9,
    tests/unit/test_sparse_beam.py)."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    fs = lvlib.flight_stability(ram, thrust=0.0)
    d, m = lvlib.assess(ram)
    assert fs.q_div_Pa == d.q_div
    assert fs.static_margin_flexible_m == m.flexible
    assert smallest_positive(np.array([-1.0, 3.0, 2.0])) == 2


@pytest.mark.parametrize("n", [40, 150, 400])  # LAPACK, the probe, ARPACK
def test_a_shift_far_above_the_root_searches_unshifted(n):
    """Roots t_i = i^2 (i = 1..n) shift-inverted at sigma = 1e9: mu_i =
    1/(t_i - sigma), so t = sigma + 1/mu loses |t - sigma| / |t| = 1e9 times
    the round-off of mu, about 1e-7 of t = 1 (the flight q 1e7 times q_div
    took RAM III's q_div 1e-5 off, silently).  With the unshifted operator
    at hand the search starts over on it and finds t = 1 to 1e-14; without
    it, an AccuracyWarning: LAPACK's root with its round-off named, or
    ARPACK's search unsettled (its roots nearest the shift do not reach
    back to 1)."""
    t = np.arange(1, n + 1, dtype=float) ** 2
    sigma = 1e9
    Ks, K0 = similar(1.0 / (t - sigma), seed=3), similar(1.0 / t, seed=4)
    unshifted = dense(K0)
    op = replace(dense(Ks), shift=sigma, unshifted=lambda: unshifted)
    r = find_root(op)
    assert r.value == pytest.approx(1.0, rel=1e-13)
    assert roots.shifted_probe(op, smallest_positive) is None
    alone = replace(dense(Ks), shift=sigma)
    if roots.dense_path(n):  # LAPACK's every root: t = 1, with the warning
        with pytest.warns(lvlib.AccuracyWarning, match="round-off limits"):
            r = find_root(alone)
        assert r.value == pytest.approx(1.0, rel=1e-5)
    else:  # ARPACK's roots nearest the shift cannot reach back to t = 1
        with pytest.warns(lvlib.AccuracyWarning, match="cannot be excluded"):
            r = find_root(alone)
        assert r.value is None


@pytest.mark.parametrize("n", [40, 150])  # LAPACK, the probe
def test_a_root_much_nearer_the_shift_sends_the_search_unshifted(n):
    """Roots 1 (the wanted one), sigma + 1e-6 and i^2 + 10 (i = 1..n-2),
    shift-inverted at sigma = 50: the root by the shift dominates, mu =
    1e6, and every eigenvalue carries about eps 1e6 of round-off, which
    t = 1 takes times (t - sigma)^2 = 2401 (review finding: a flight
    thrust 9 times a vehicle's critical thrust put its critical thrust
    2.4e-5 off, silently).  That growth, max |mu| (t - sigma)^2 / |t| =
    2.4e9, is past the round-off law's reach of STABILITY_RTOL, so the
    search starts over unshifted and finds t = 1 to 1e-13."""
    sigma = 50.0
    t = np.concatenate([[1.0, sigma + 1e-6], np.arange(1, n - 1) ** 2.0 + 10.0])
    Ks, K0 = similar(1.0 / (t - sigma), seed=5), similar(1.0 / t, seed=6)
    called = []

    def unshifted():
        called.append(True)
        return dense(K0)

    op = replace(dense(Ks), shift=sigma, unshifted=unshifted)
    r = find_root(op)
    assert called == [True]
    assert r.value == pytest.approx(1.0, rel=1e-13)


def test_a_round_off_root_nearest_zero_does_not_decide_what_is_zero():
    """Roots 1e-12, 1 and i^2 + 10, shifted at 1000: the root 1e-12 comes
    out of t = sigma + 1/mu as round-off (about eps max |mu| sigma^2, here
    -6.8e-13), and the rule for "zero" (a root beyond 1/ZERO_TOL times the
    one nearest 0 is at infinity) had dropped the wanted root on it, with no
    warning (review finding).  That nearest root is held to the round-off
    law too: the search goes unshifted and finds 1e-12."""
    n, sigma = 40, 1e3
    t = np.concatenate([[1e-12, 1.0], np.arange(1, n - 1) ** 2.0 + 10.0])
    K0, Ks = similar(1.0 / t, seed=3), similar(1.0 / (t - sigma), seed=4)
    near = sigma + 1.0 / roots._dense_eigenvalues(dense(Ks))
    assert min(near, key=abs).real < 0  # the round-off the test is about
    op = replace(dense(Ks), shift=sigma, unshifted=lambda: dense(K0))
    assert find_root(op).value == pytest.approx(1e-12, rel=1e-6)


def test_the_probe_says_nothing_of_a_root_it_does_not_return():
    """shifted_probe without an unshifted operator, on a root whose
    round-off growth is past the law (a root 1e-6 from the shift, the wanted
    one at 1 with sigma = 50, the others from 200 up): None, and no
    AccuracyWarning about a root it did not give (review finding)."""
    sigma, n = 50.0, 150
    t = np.concatenate([[1.0, sigma + 1e-6], 200.0 * 10 ** (np.arange(n - 2) / 5.0)])
    op = replace(dense(similar(1.0 / (t - sigma), seed=5)), shift=sigma)
    found, far = roots._probe(op, smallest_positive, np.inf, 3)
    assert far  # the probe certified t = 1, past the round-off law
    with warnings.catch_warnings():
        warnings.simplefilter("error", lvlib.AccuracyWarning)
        assert roots.shifted_probe(op, smallest_positive) is None
