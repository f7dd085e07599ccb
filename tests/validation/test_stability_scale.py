"""Stability at scale: the reduced and matrix-free paths against the full
formulation, the finite-element one, and refinement invariants.

The full formulation (``ClassicalTrim.q_div_dense``: eigenvalues of the (p-1) x (p-1)
matrix E diag(C) rho; ``flexible_margin_dense``: the p x p margin system) is
the method written out in method.md; the finite-element formulation of
lvlib.verification shares no code with either.
"""

import dataclasses
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from strategies import random_vehicle

import lvlib
import lvlib.stability.roots as roots
from lvlib import divergence, static_margin
from lvlib.model import refine_stations
from lvlib.stability.classical import ClassicalTrim
from lvlib.verification import fem_divergence, fem_static_margin

DATA = Path(__file__).parents[2] / "data"


def ram3():
    return lvlib.load_vehicle(DATA / "ram3")


def three_stage_aero():
    """three_stage with a tail panel, a flare at the first interface and a
    nose (the data set has no C_N_alpha S): a statically stable vehicle."""
    v = lvlib.load_vehicle(DATA / "three_stage")
    c = np.zeros(v.n_stations)
    c[0], c[-1] = 3.0, 0.5
    c[v.n_stations // 3] = 0.4
    return dataclasses.replace(v, cna_s=c)


def uniform_beam_aero():
    v = lvlib.load_vehicle(DATA / "uniform_beam")
    c = np.full(v.n_stations, 0.05)
    c[0] = 2.0
    return dataclasses.replace(v, cna_s=c)


def all_paths(v, c0, q, monkeypatch):
    """(q_div, margin) from the full matrices, the reduced dense path and the
    matrix-free path (forced by roots.DENSE_MAX = 0)."""
    a = ClassicalTrim(v)
    c = a.coefficients(c0)
    full = a.q_div_dense(c), a.flexible_margin_dense(c, q)
    reduced = a.q_div(c), a.flexible_margin(c, q)
    with monkeypatch.context() as mp:
        mp.setattr(roots, "DENSE_MAX", 0)
        b = ClassicalTrim(v)
        free = b.q_div(c), b.flexible_margin(c, q)
    return full, reduced, free


def assert_agree(full, reduced, free, margin_scale):
    for got in (reduced, free):
        if full[0] is None:
            assert got[0] is None
        else:
            assert got[0] == pytest.approx(full[0], rel=1e-9)
        assert abs(got[1] - full[1]) <= 1e-9 * margin_scale


@pytest.mark.parametrize("c0", [None, 0.85, 0.3, 3.0])
@pytest.mark.parametrize("n", [1, 4])
def test_ram3_paths_agree(c0, n, monkeypatch):
    """ram3 (rigid margin positive and, at C_0 = 0.3, negative) as given and
    refined: the three paths agree to 1e-9 on q_div and the margin."""
    v = refine_stations(ram3(), n)
    q = v.dynamic_pressure
    full, reduced, free = all_paths(v, c0, q, monkeypatch)
    assert full[0] is not None
    assert_agree(full, reduced, free, v.length)


@pytest.mark.parametrize("make", [three_stage_aero, uniform_beam_aero])
@pytest.mark.parametrize("c0", [None, 0.2, 8.0])
def test_other_data_sets_paths_agree(make, c0, monkeypatch):
    v = make()
    a = ClassicalTrim(v)
    qd = a.q_div_dense(a.coefficients(c0))
    q = 0.4 * qd if qd else 1e5
    full, reduced, free = all_paths(v, c0, q, monkeypatch)
    assert_agree(full, reduced, free, v.length)


@pytest.mark.parametrize("seed", range(8))
def test_random_vehicles_paths_agree(seed, monkeypatch):
    """Random vehicles, refined so that more than 40 stations lift (the
    matrix-free path's range), C_0 from statically unstable to stable."""
    rng = np.random.default_rng(seed)
    v = refine_stations(random_vehicle(rng, int(rng.integers(5, 12))), 14)
    c0 = float(rng.uniform(-0.5, 3.0))
    a = ClassicalTrim(v)
    try:
        c = a.coefficients(c0)
    except lvlib.VehicleDataError:
        pytest.skip("this C_0 leaves no positive total lift")
    qd = a.q_div_dense(c)
    q = 0.5 * qd if qd else 2e4
    full, reduced, free = all_paths(v, c0, q, monkeypatch)
    assert_agree(full, reduced, free, v.length)


def hinge(c0, n):
    """Two practically rigid bodies on a hinge (tests/unit/test_aeroelastic.py),
    refined: with C_0 = 0.8 it is statically unstable and does not diverge."""
    v = lvlib.Vehicle(
        "hinge",
        np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0]),
        np.array([80.0, 120.0, 60.0, 90.0, 70.0, 40.0]),
        [0.0],
        [1e15],
        "step",
        joint_x=[4.0],
        joint_kappa=[2e-6],
        cna_s=np.array([c0, 0.0, 0.25, 0.4, 0.0, 0.6]),
    )
    return refine_stations(v, n)


@pytest.mark.parametrize("c0", [0.8, 0.5])
def test_non_diverging_vehicle_on_every_path(c0, monkeypatch):
    v = hinge(c0, 40)
    assert static_margin(v).rigid < 0
    full, reduced, free = all_paths(v, None, 1e4, monkeypatch)
    assert full[0] is None and reduced[0] is None and free[0] is None
    assert_agree(full, reduced, free, v.length)


def test_matrix_free_against_finite_elements(monkeypatch):
    """Refined ram3 (p = 311) on the matrix-free path against lvlib.verification."""
    v = refine_stations(ram3(), 10)
    monkeypatch.setattr(roots, "DENSE_MAX", 0)
    q = v.dynamic_pressure
    d, sm = lvlib.assess(v)
    assert d.q_div == pytest.approx(fem_divergence(v), rel=1e-8)
    assert sm.flexible == pytest.approx(fem_static_margin(v, q).flexible, rel=1e-8)


def test_refinement_keeps_totals_and_n1_is_identity():
    v = ram3()
    r = refine_stations(v, 7)
    assert r.n_stations == 7 * (v.n_stations - 1) + 1
    assert r.total_mass == pytest.approx(v.total_mass, rel=1e-13)
    assert r.cna_s.sum() == pytest.approx(v.cna_s.sum(), rel=1e-13)
    assert r.x[0] == v.x[0] and r.x[-1] == v.x[-1]
    assert np.all(np.isin(v.x, r.x))  # the old stations are kept
    same = refine_stations(v, 1)
    assert divergence(same).q_div == divergence(v).q_div
    with pytest.raises(ValueError, match="positive integer"):
        refine_stations(v, 0)


def test_ram3_converges_under_refinement():
    """q_div of the refined RAM III converges: successive differences shrink
    (n = 16, 32, 64, 128)."""
    v = ram3()
    q = [divergence(refine_stations(v, n)).q_div for n in (16, 32, 64, 128)]
    d = np.abs(np.diff(q))
    assert d[2] < d[1] < d[0]


def test_one_hundred_thousand_stations_in_bounded_memory():
    """B5: p = 100,007 (refined RAM III) allocates nothing of size p^2: the
    traced peak stays under 200 MB (a p x p matrix would be 80 GB)."""
    v = refine_stations(ram3(), 3226)
    assert v.n_stations == 100_007
    tracemalloc.start()
    try:
        d, sm = lvlib.assess(v)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200e6
    # the refined model's q_div is that of the paper-scale one to 1 %
    assert d.q_div == pytest.approx(divergence(ram3()).q_div, rel=1e-2)
    assert np.isfinite(sm.flexible) and sm.flexible > 0


def test_dense_cross_check_refuses_what_cannot_fit():
    v = refine_stations(ram3(), 3226)
    a = ClassicalTrim(v)
    with pytest.raises(MemoryError, match="GiB"):
        a.q_div_dense(a.coefficients(None))
