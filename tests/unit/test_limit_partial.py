"""Each component refined by itself (model.limit.refine with ``partial``,
and the continuous limit's ``partial`` solve of flight_stability): a
component whose estimate meets rtol stops there, the others go on, and the
settled one is not computed again.

The synthetic quantities have a known limit: Q(h) = Q0 + c h^2 + d h^3 with
h the mesh's station spacing (1 / stations), so each component converges at
its own pace (the h^3 term spoils Richardson's exactness by its own size).
The reference for every component is the same refinement of that component
alone: the partial refinement must give its value, error estimate, order and
convergence flag to the bit (the arithmetic is elementwise)."""

import warnings

import numpy as np
import pytest

import lvlib
from lvlib.model.limit import refine
from lvlib.stability import flight

DV = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))

Q0 = np.array([3.0, -2.0, 7.0, 1.0])
C2 = np.array([0.1, 5.0, 40.0, 3.0])
D3 = np.array([0.0, 20.0, 900.0, 3e4])


def _h(v) -> float:
    return 1.0 / (v.n_stations - 1)


def _q(v):
    h = _h(v)
    return Q0 + C2 * h**2 + D3 * h**3


def _alone(i, rtol, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        return refine(DV, lambda v: _q(v)[i], rtol=rtol, **kw)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_partial_refinement_is_each_component_refined_alone(rtol):
    asked = []

    def q(v, wanted):
        asked.append(None if wanted is None else wanted.copy())
        out = _q(v)
        if wanted is not None:
            out[~wanted] = np.nan  # not computed: must not matter
        return out

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        r = refine(DV, q, rtol=rtol, partial=True)
    alone = [_alone(i, rtol) for i in range(Q0.size)]
    for i, a in enumerate(alone):
        assert r.value[i] == a.value[0], i
        assert r.error_estimate[i] == a.error_estimate[0], i
        assert r.observed_order[i] == a.observed_order[0], i
    assert r.converged == all(a.converged for a in alone)
    assert r.n_stations == max(a.n_stations for a in alone)
    # a component is asked for on exactly the meshes its own refinement used
    for i, a in enumerate(alone):
        used = sum(1 for w in asked if w is None or w[i])
        assert used == len(a.levels), i
    assert len({a.n_stations for a in alone}) > 1  # they did settle apart
    # and the estimates hold (the true error within twice them, docs/accuracy.md)
    assert np.all(np.abs(r.value - Q0) <= 2 * r.error_estimate)


def test_partial_refinement_of_a_complex_quantity():
    """A complex component settles when both its parts have; its parts are
    those of its own refinement."""

    def q(v, wanted=None):
        h = _h(v)
        out = np.array([2.0 - 1.0j + (1 + 3j) * h**2 + 5j * h**3, 5.0 + 1e2 * h**3])
        if wanted is not None:
            out[~wanted] = np.nan
        return out

    r = refine(DV, q, rtol=1e-7, partial=True)
    for i in range(2):
        a = refine(DV, lambda v, i=i: q(v)[i] + 0j, rtol=1e-7)
        assert r.value[i] == a.value[0]
        assert r.error_estimate[i] == a.error_estimate[0]
    assert np.iscomplexobj(r.value)


def test_an_unsettled_component_warns_and_the_others_keep_their_values():
    """One component never meets rtol = 1e-14 within n_max: the warning
    says so, it carries the best extrapolation, and the others are what
    their own refinements give."""
    with pytest.warns(lvlib.AccuracyWarning, match="did not reach rtol"):
        r = refine(
            DV,
            lambda v, w=None: _q(v)[:2] + [0, 1e-3 * np.sin(v.n_stations)],
            rtol=1e-7,
            partial=True,
            n_max=600,
        )
    assert not r.converged
    a = _alone(0, 1e-7, n_max=600)
    assert a.converged and r.value[0] == a.value[0]
    assert r.error_estimate[0] == a.error_estimate[0]


def test_each_flight_field_is_its_own_refinement():
    """flight_stability of the NASA deck: every refined field is the
    refinement of that field alone (model.refine over the same meshes,
    the lumped solver given the limit's lift multiplier share, none), to the
    bit, with its error estimate."""
    full = lvlib.flight_stability(DV)
    est = full.error_estimate
    for f in (
        "q_div_Pa",
        "static_margin_flexible_m",
        "short_period_rad_s",
        "critical_thrust_N",
        "critical_tail_axial_force_N",
    ):

        def field(v, f=f):
            none = np.zeros(v.n_stations)
            return getattr(lvlib.flight_stability(v, multiplied_lift=none), f)

        a = refine(DV, field, rtol=est["rtol"])
        assert getattr(full, f) == a.value[0], f
        assert est[f] == a.error_estimate[0], f
        assert est["observed_order"][f] == a.observed_order[0], f


def test_the_finest_mesh_solves_only_what_has_not_settled(monkeypatch):
    """On the NASA deck the critical thrust alone needs a fifth mesh (545
    stations): that mesh solves it only, and the critical tail force's
    searched bound is that of the finest mesh that solved it (273
    stations), as its value is."""
    calls = []
    real = flight._flight_stability

    def spy(v, fields, **kw):
        calls.append((v.n_stations, fields))
        return real(v, fields, **kw)

    monkeypatch.setattr(flight, "_flight_stability", spy)
    r = lvlib.flight_stability(DV)
    full = [n for n, f in calls if f is None]
    part = [(n, f) for n, f in calls if f is not None]
    assert part == [(r.error_estimate["n_stations"], frozenset({"critical_thrust_N"}))]
    assert max(full) < part[0][0]
    monkeypatch.undo()
    at = DV.lumped(counts=DV.segment_counts(30) * 8)
    assert at.n_stations == max(full)
    ref = lvlib.flight_stability(at, multiplied_lift=np.zeros(at.n_stations))
    assert (
        r.critical_tail_axial_force_searched_N
        == ref.critical_tail_axial_force_searched_N
    )
    fine = DV.lumped(counts=DV.segment_counts(30) * 16)
    ref = lvlib.flight_stability(fine, multiplied_lift=np.zeros(fine.n_stations))
    assert r.critical_thrust_searched_N == ref.critical_thrust_searched_N


def test_an_absent_critical_load_keeps_its_searched_bound():
    """Thrust 0: the tail's axial force is 0 (no base drag in the deck), so
    the critical tail force is None with a searched bound of 0 N on every
    lumped mesh; the continuous limit says the same (review finding: the
    bound came back None once the finest mesh solved the critical thrust
    only)."""
    r = lvlib.flight_stability(DV, thrust=0.0)
    assert r.critical_tail_axial_force_N is None
    assert r.critical_tail_axial_force_searched_N == 0.0
    assert r.critical_thrust_N is not None


def test_a_critical_load_beyond_the_first_meshes_reach_starts_the_refinement_finer():
    """The NASA deck with EI x 0.25 at twice its flight q: the lumped meshes
    of 35, 69 and 137 stations find no critical thrust up to their reach
    (27, 66 and 167 kN, the compression they resolve), the 273-station mesh
    finds 325 kN.  The limit starts from a mesh that finds it (doubling the
    first, as for a load found four times finer), so the critical thrust
    is the refinement of that field from there, with its estimate (review
    finding: it was None, with no bound; before the per-field refinement it
    was the 545-station mesh's unextrapolated value)."""
    from dataclasses import replace

    soft = replace(DV, ei=DV.ei * 0.25, name="soft")
    q = 2 * DV.dynamic_pressure
    r = lvlib.flight_stability(soft, q=q)
    est = r.error_estimate
    assert est["converged"] and r.critical_thrust_N is not None
    c0 = soft.segment_counts(30)
    assert soft.lumped(counts=c0 * 4).n_stations < est["n_stations"]

    def field(v):
        none = np.zeros(v.n_stations)
        return lvlib.flight_stability(v, q=q, multiplied_lift=none).critical_thrust_N

    first = None
    for k in (1, 2, 4, 8):
        if field(soft.lumped(counts=c0 * k)) is not None:
            first = c0 * k
            break
    # (the cap of the refinement: 8 times its first mesh, or N_MAX)
    cap = max(2100, 8 * soft.lumped(counts=first).n_stations)
    a = refine(soft, field, rtol=est["rtol"], counts=first, n_max=cap)
    assert r.critical_thrust_N == a.value[0]
    assert est["critical_thrust_N"] == a.error_estimate[0]


def test_a_discarded_refinement_says_nothing():
    """EI x 0.1 at three times the flight q: the refinement from the
    35-station mesh finds a critical thrust beyond its reach on a finer mesh
    and starts again from it, converging there.  The discarded refinement
    had warned that it did not reach rtol, and under an "error" filter the
    call had raised (review finding); it stops where the load appears."""
    from dataclasses import replace

    dv = replace(DV, ei=DV.ei * 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", lvlib.AccuracyWarning)
        r = lvlib.flight_stability(dv, q=3 * DV.dynamic_pressure)
    assert r.error_estimate["converged"] and r.critical_thrust_N is not None


def test_a_critical_load_found_within_the_first_meshs_reach_is_refined():
    """The deck's nose (x > 2.55 m) 5 % softer, at 0.01 times its q: the
    35-station mesh resolves loads up to 104,480 N, and its own critical
    thrust, 104,743 N, is above that, so it reports none; every mesh from 69
    stations finds it, below that reach.  The limit is the refinement of the
    field from the 69-station mesh, to the bit (review finding: it had
    raised a VehicleDataError, "at the edge of existing")."""
    from dataclasses import replace

    ei = DV.ei.copy()
    ei[DV.x > 2.55] *= 0.95
    dv = replace(DV, ei=ei, name="nose_soft")
    q = 0.01 * DV.dynamic_pressure
    r = lvlib.flight_stability(dv, q=q)

    def field(v):
        none = np.zeros(v.n_stations)
        return lvlib.flight_stability(v, q=q, multiplied_lift=none).critical_thrust_N

    c0 = dv.segment_counts(30)
    assert field(dv.lumped(counts=c0)) is None
    a = refine(dv, field, rtol=r.error_estimate["rtol"], counts=2 * c0)
    assert r.critical_thrust_N == a.value[0]
    assert r.error_estimate["critical_thrust_N"] == a.error_estimate[0]
