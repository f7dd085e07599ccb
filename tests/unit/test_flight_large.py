"""The flexible margin from ``flight.MARGIN_GMRES_MIN`` stations by GMRES on
the divergence pencil's LU, against the margin system's own direct solve.

The margin system at q is the divergence pencil N0 + q N1 with its two
closure columns replaced (``flight._margin_gmres``): the same equations as
the system ``flight._margin_system`` assembles and factors by itself (LAPACK's
banded LU in station order), solved by a different method (a Krylov solve
preconditioned with SuperLU's LU of N0, then one step of iterative
refinement).  So the two must give one margin: on RAM III refined to about
2000 stations, with thrust, drag, base drag, the pitch-rate crossflow (every
reading of the axial loads) and the body couple, to 1e-10 relative.  Where
GMRES is not to be trusted (q near q_div, or not converged) the direct solve
must be what answers.  Below ``flight.MARGIN_GMRES_MIN`` stations (where the
golden CLI outputs live) the divergence pencil is factored at the flight q
where its root search costs no more so (``flight._flight_pencil``): there the
margin is the rank-2 change of N(q)'s LU, and elsewhere the direct solve's.
"""

from dataclasses import replace

import pytest
from strategies import refined_ram3_with_drag

import lvlib
from lvlib.stability import flight

SPEED = 600.0  # m/s


def _margins(v, q_fraction, monkeypatch, **terms):
    """The flexible margin at q = q_fraction q_div as lvlib computes it, how
    many GMRES solves answered, and the margin with the direct solve only."""
    q_div = lvlib.flight_stability(v, **terms).q_div_Pa
    q = q_fraction * q_div
    used = []
    gmres = flight._margin_gmres

    def spy(*a, **k):
        out = gmres(*a, **k)
        used.append(out is not None)
        return out

    with monkeypatch.context() as m:
        m.setattr(flight, "_margin_gmres", spy)
        new = lvlib.flight_stability(v, q=q, **terms)
    with monkeypatch.context() as m:
        m.setattr(flight, "_margin_gmres", lambda *a, **k: None)
        direct = lvlib.flight_stability(v, q=q, **terms)
    assert new.q_div_Pa == direct.q_div_Pa  # the same pencil, the same root
    return new.static_margin_flexible_m, used, direct.static_margin_flexible_m


TERMS = dict(thrust=2e5, drag=True, crossflow=True, speed=SPEED)


@pytest.mark.parametrize("model", flight.AXIAL_MODELS)
@pytest.mark.parametrize("couple", [False, True])
@pytest.mark.parametrize("q_fraction", [0.1, 0.5, 0.85])
def test_gmres_margin_agrees_with_the_direct_solve(
    model, couple, q_fraction, monkeypatch
):
    v = refined_ram3_with_drag(64, couple)
    assert v.n_stations >= flight.MARGIN_GMRES_MIN
    new, used, direct = _margins(
        v, q_fraction, monkeypatch, body_moment=couple, model=model, **TERMS
    )
    assert used == [True]  # GMRES answered
    assert new == pytest.approx(direct, rel=1e-10)


def test_gmres_margin_agrees_at_20000_stations(monkeypatch):
    v = refined_ram3_with_drag(640, couple=True)
    new, used, direct = _margins(v, 0.5, monkeypatch, body_moment=True, **TERMS)
    assert used == [True]
    assert new == pytest.approx(direct, rel=1e-10)


def test_gmres_margin_agrees_with_shear_deformation(monkeypatch):
    """The same with kappa G A = 50 m^-2 x EI on every stiffness row (the
    centreline slope then takes the shear strain: other angle-of-attack
    columns in the load rows)."""
    v = refined_ram3_with_drag(64, couple=True)
    v = replace(v, kga=50.0 * v.ei)
    new, used, direct = _margins(v, 0.5, monkeypatch, body_moment=True, **TERMS)
    assert used == [True]
    assert new == pytest.approx(direct, rel=1e-10)


def test_near_q_div_the_direct_solve_answers(monkeypatch):
    """At q/q_div = 0.999 (above MARGIN_GMRES_INDEX) GMRES is not tried: the
    margin is the direct solve's, to the bit, and small and positive (it
    vanishes at q_div)."""
    v = refined_ram3_with_drag(64, couple=False)
    new, used, direct = _margins(v, 0.999, monkeypatch, **TERMS)
    assert 0.999 > flight.MARGIN_GMRES_INDEX
    assert used == []
    assert new == direct
    rigid = lvlib.flight_stability(v, **TERMS).static_margin_rigid_m
    assert 0 < new < 0.01 * rigid


def test_an_unconverged_gmres_falls_back_to_the_direct_solve(monkeypatch):
    """With one solve allowed, GMRES cannot reach GMRES_ACCEPT: it declines
    (None) and the direct solve answers, to the bit.  (GMRES serves the
    pencil factored at 0: with its LU at the flight q the margin is a rank-2
    change solved directly, tests/unit/test_flight_shift.py.)"""
    v = refined_ram3_with_drag(64, couple=True)
    monkeypatch.setattr(
        flight, "_divergence_pencil", lambda b, N0, N1, q: flight._Equilibrated(N0, N1)
    )
    monkeypatch.setattr(flight, "MARGIN_GMRES_MAXITER", 1)
    new, used, direct = _margins(v, 0.5, monkeypatch, body_moment=True, **TERMS)
    assert used == [False]
    assert new == direct


@pytest.mark.parametrize("factor, couple", [(1, False), (4, True), (16, True)])
def test_small_shifted_vehicles_take_the_rank2_margin(factor, couple, monkeypatch):
    """Below MARGIN_GMRES_MIN stations, where the divergence pencil is
    factored at the flight q (a condensed operator of 32, 177 and 693 rows
    here: LAPACK's, ARPACK's probe, ARPACK's roots), the margin is the
    rank-2 change of N(q)'s LU, and agrees with the direct solve (SuperLU's,
    and LAPACK's banded LU beyond BANDED_MIN) to 1e-12."""
    v = refined_ram3_with_drag(factor, couple)
    assert v.n_stations < flight.MARGIN_GMRES_MIN
    new, used, direct = _margins(v, 0.5, monkeypatch, body_moment=couple, **TERMS)
    assert used == [True]
    assert new == pytest.approx(direct, rel=1e-12)


def test_small_unshifted_vehicles_keep_the_direct_solve(monkeypatch):
    """Below MARGIN_GMRES_MIN stations, where the divergence pencil is
    factored at 0 (as where N(q) is singular), the margin is the direct
    solve's: GMRES is not tried."""
    v = refined_ram3_with_drag(4, couple=True)
    monkeypatch.setattr(
        flight, "_flight_pencil", lambda b, N0, N1, q: flight._Equilibrated(N0, N1)
    )
    new, used, direct = _margins(v, 0.5, monkeypatch, body_moment=True, **TERMS)
    assert used == []
    assert new == direct
