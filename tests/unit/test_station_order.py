"""SuperLU's LU of the divergence pencil in station order from
``flight.LU_STATION_ORDER_MIN`` stations, with a one-column panel from
``flight.LU_PANEL_MIN`` rows.

``flight._station_columns`` orders the unknowns station by station from the
nose (COLAMD's order for these pencils, computed without COLAMD), and
``flight._PermutedLU`` factors the pencil in that order.  The answer it must
give is that of another factorisation: SuperLU's LU in COLAMD's order with
SuperLU's default panel, its solves refined by two steps of iterative
refinement on the equilibrated matrix (so that neither factor's round-off
decides).  On RAM III refined to about 2000 stations, with thrust, with and
without shear deformation and the body couple, with and without drag and
the pitch-rate crossflow, and to about 20,000 without the drag, the shifted
pencil's q_div must agree with it to 1e-10 (the order first tried, the
couple second at its station, was 9e-9 off at 20,000 with shear and couple:
the case that caught it).  With the drag at 20,000 stations no unrefined
factor holds 1e-10: COLAMD's own is 2e-11 to 1.8e-10 from the refined
solve's and the station order's 1.6e-11 to 3.8e-10, within the drag's
round-off (4 eps p^2, benchmarks/README.md); not asserted there.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse.linalg
from strategies import refined_ram3_with_drag

import lvlib
from lvlib.stability import flight
from lvlib.stability.roots import smallest_positive
from lvlib.structure.beam import SparseBeam


class _Refined:
    """An LU's solves with two steps of iterative refinement on S."""

    def __init__(self, S, lu):
        self.S, self.lu = S, lu

    def solve(self, b):
        x = self.lu.solve(b)
        for _ in range(2):
            x = x + self.lu.solve(b - self.S @ x)
        return x


def _case(factor, shear, couple, drag):
    v = refined_ram3_with_drag(factor, couple)
    if shear:
        v = replace(v, kga=50.0 * v.ei)
    beam = SparseBeam(v)
    T, d, _, _ = flight.resolve_terms(v, thrust=2e5, drag=drag)
    lam = 1.0 / 600.0**2 if drag else 0.0  # the crossflow with the drag
    t = flight._Terms(C=v.cna_s, s=v.cma_s if couple else None, d=d, T=T, lam=lam)
    return v, beam, t


@pytest.mark.parametrize("couples", [False, True])
def test_station_columns_order_every_unknown_once(couples):
    """A permutation of the layout's unknowns, station by station from the
    nose, the closure unknowns last."""
    v, beam, _ = _case(2, False, couples, False)
    lay = flight._Layout(beam, couples)
    cols = flight._station_columns(beam, couples)
    assert np.array_equal(np.sort(cols), np.arange(lay.n))
    assert list(cols[-2:]) == [lay.n - 2, lay.n - 1]
    p = beam.p
    station = np.empty(lay.n, dtype=int)
    station[:p] = np.arange(p)
    if couples:
        station[p : 2 * p] = np.arange(p)
    b0, k, st = lay.beam, np.arange(p - 1), np.arange(p)
    station[b0 + beam.V(k)] = k
    station[b0 + beam.Mo(k)] = k
    station[b0 + beam.slope(st)] = st
    station[b0 + beam.deflection(st)] = st
    assert (np.diff(station[cols[:-2]]) <= 0).all()  # nose to tail


CASES = [
    (factor, shear, couple, drag)
    for factor in (64, 640)
    for shear in (False, True)
    for couple in (False, True)
    for drag in (False, True)
    if factor == 64 or not drag
]


@pytest.mark.parametrize("q", [0.0, 0.5 * 7.4e5])  # 0: not shifted; q_div / 2
@pytest.mark.parametrize("factor, shear, couple, drag", CASES)
def test_station_ordered_lu_agrees_with_refined_colamd(factor, shear, couple, drag, q):
    v, beam, t = _case(factor, shear, couple, drag)
    assert beam.p >= flight.LU_STATION_ORDER_MIN
    N0, N1 = flight._pencil_parts(beam, t)
    pencil = flight._divergence_pencil(beam, N0, N1, q)
    assert pencil.shift == q
    assert isinstance(pencil.lu, flight._PermutedLU)
    new = flight._roots(N0, N1, smallest_positive, pencil=pencil).value
    ref = flight._Equilibrated(N0, N1, shift=q)
    ref._lu = _Refined(ref.S, scipy.sparse.linalg.splu(ref.S, permc_spec="COLAMD"))
    old = flight._roots(N0, N1, smallest_positive, pencil=ref).value
    assert new == pytest.approx(old, rel=1e-10)
    # and the solves themselves: S x = b to round-off relative to |S| |x|
    # (S is equilibrated), as tests/unit/test_banded_lu.py holds the banded LU
    b = np.random.default_rng(1).standard_normal(pencil.S.shape[0])
    x = pencil.lu.solve(b)
    res = np.abs(pencil.S @ x - b)
    assert (res <= 1e-12 * (abs(pencil.S) @ np.abs(x)).max()).all()


def test_flight_stability_is_the_same_with_colamd(monkeypatch):
    """All of flight_stability at about 2000 stations (every pencil: the
    shifted divergence pencil in station order, the others with COLAMD and
    the one-column panel) against COLAMD with SuperLU's default panel
    everywhere, to 1e-10."""
    v = refined_ram3_with_drag(64, couple=True)
    terms = dict(thrust=2e5, crossflow=True, speed=600.0, body_moment=True)
    fields = (
        "q_div_Pa",
        "static_margin_flexible_m",
        "critical_thrust_N",
        "critical_tail_axial_force_N",
        "lift_multiplier_div",
    )
    new = lvlib.flight_stability(v, **terms)
    monkeypatch.setattr(flight, "LU_STATION_ORDER_MIN", math.inf)
    monkeypatch.setattr(flight, "LU_PANEL_MIN", math.inf)
    old = lvlib.flight_stability(v, **terms)
    for f in fields:
        a, b = getattr(new, f), getattr(old, f)
        assert (a is None) == (b is None), f
        if a is not None:
            assert a == pytest.approx(b, rel=1e-10), f
