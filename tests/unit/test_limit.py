"""The one continuous-limit wrapper (lvlib.model.limit.continuous): how a
solver of lumped vehicles takes a distributed one."""

import inspect

import numpy as np
import pytest

import lvlib


@pytest.fixture(scope="module")
def nasa():
    return lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))


@pytest.fixture(scope="module")
def ram():
    return lvlib.load_vehicle(lvlib.data_path("ram3"))


def test_every_front_door_has_the_same_two_extra_arguments():
    for f in (
        lvlib.free_free_modes,
        lvlib.divergence,
        lvlib.static_margin,
        lvlib.flight_stability,
        lvlib.modes_under_thrust,
        lvlib.assess,
    ):
        params = inspect.signature(f).parameters
        assert params["rtol"].kind is inspect.Parameter.KEYWORD_ONLY, f
        assert params["n_stations"].default is None, f


def test_n_stations_is_one_mesh_of_the_same_solver(nasa):
    """n_stations solves dv.lumped at dv.segment_counts(n): the same numbers as
    the lumped solver on that vehicle, with no error estimate."""
    md = lvlib.free_free_modes(nasa, 3, n_stations=60)
    ref = lvlib.free_free_modes(nasa.lumped(counts=nasa.segment_counts(60)), 3)
    assert np.array_equal(md.omega, ref.omega) and md.error_estimate is None
    d = lvlib.divergence(nasa, n_stations=60)
    assert np.isnan(d.cna_s0)  # no tail-panel station in the limit


def test_lumped_vehicles_refuse_the_limit_arguments(ram):
    with pytest.raises(ValueError, match="rtol applies to distributed vehicles"):
        lvlib.divergence(ram, rtol=1e-6)
    with pytest.raises(ValueError, match="n_stations applies to distributed"):
        lvlib.free_free_modes(ram, n_stations=40)
    with pytest.raises(TypeError, match="takes a Vehicle or a DistributedVehicle"):
        lvlib.free_free_modes("data/ram3")


def test_modes_under_thrust_reach_the_continuous_limit(nasa):
    """At zero thrust the follower-force problem is the free-free one: both
    limits agree within their stated errors (it used one default mesh before,
    silently)."""
    a = lvlib.modes_under_thrust(nasa, 0.0, 2, rtol=1e-8)
    b = lvlib.free_free_modes(nasa, 2)
    tol = a.error_estimate["omega_rad_s"] + b.error_estimate["omega_rad_s"]
    assert np.all(np.abs(a.omega - b.omega) <= 10 * tol + 1e-9 * b.omega)
    assert a.error_estimate["converged"]


def test_each_mesh_is_lumped_once_per_refinement(monkeypatch):
    """The continuous limit lumps each mesh it uses once (the refinement,
    its first-mesh and reach checks share the meshes), and no mesh finer
    than the finest it solves: the NASA deck's divergence and flight
    stability, every lumping counted by its elements per segment."""
    from lvlib.model.distributed import DistributedVehicle

    dv = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    real = DistributedVehicle.lumped
    seen = []

    def counted(self, n=200, *, counts=None):
        v = real(self, n, counts=counts)
        if self is dv:
            seen.append(v.n_stations)
        return v

    monkeypatch.setattr(DistributedVehicle, "lumped", counted)
    for solve in (lvlib.divergence, lvlib.flight_stability):
        seen.clear()
        r = solve(dv)
        assert len(seen) == len(set(seen)), (solve.__name__, seen)
        assert max(seen) <= r.error_estimate["n_stations"], (solve.__name__, seen)
