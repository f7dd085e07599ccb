"""lvlib.trajectory: the rocket along a stored flight, against hand numbers.

The rocket (written by tests/ork_writer.py): a filled conical polystyrene
nose (L_n = 0.15 m, R = 24.5 mm, 1050 kg/m^3), one cardboard body tube
(0.85 m, wall 1 mm, 680 kg/m^3) that is also the motor mount, three balsa
trapezoidal fins (root 80 mm, tip 40 mm, span 60 mm, sweep 40 mm, 3 mm,
170 kg/m^3) flush with the aft end, and a 29 x 124 mm motor flush with it.

Its masses and CG by hand (closed forms; x from the nose tip):

    nose   m_n = rho pi R^2 L_n / 3                    at 3 L_n / 4
    tube   m_t = rho pi (R^2 - (R - t)^2) 0.85         at 0.15 + 0.425
    fins   m_f = rho t 3 (c_r + c_t) s / 2 = 5.508 g   at 0.92 + x_c,
           x_c = (sw (c_r + 2 c_t) + c_r^2 + c_r c_t + c_t^2) / (3 (c_r + c_t))
               = 0.0176 / 0.36 = 48.89 mm (planform centroid)
    motor  m_m(t) from "Motor mass", uniform         at 1.0 - 0.062

Its Barrowman CP by hand (Mach below 0.5 throughout: quarter-MAC fin CP):

    nose   C_N_alpha S = 2 pi R^2 at 2 L_n / 3 = 0.1 m
    fins   C_N_alpha S = (3/2) (1 + R/(s + R)) 2 pi s^2 /
                         (1 + sqrt(1 + (1 - M^2) (s^2 / (A cos G))^2)),
           A = 3.6e-3 m^2, cos G = s / hypot(sw + c_t/2 - c_r/2, s) (mid-chord),
           at 0.92 + x_LE,MAC + MAC/4, MAC = (2/3)(c_r + c_t - c_r c_t/(c_r + c_t))
           = 62.22 mm, x_LE,MAC = sw (c_r + 2 c_t) / (3 (c_r + c_t)) = 17.78 mm

The stored "Mass", "CG location", "CP location" and "Stability margin
calibers" columns of the fixture hold exactly these hand values, as
OpenRocket's MassCalculation and BarrowmanCalculator would store them for the
same geometry at alpha = 0 (OpenRocket itself is not run here): so the
cross-check of lvlib against the stored columns is a check against the hand
computation, and its difference is round-off.  Against a file saved by
OpenRocket the same comparison (AlongFlight.stored, the report's table)
would show OpenRocket's motor model (its own mass and CG of the motor where
lvlib spreads the motor mass uniformly) and its body-lift term at the flown
angle of attack.
"""

from __future__ import annotations

import math
import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lvlib
from lvlib import VehicleDataError
from lvlib.flutter import GAMMA_AIR
from lvlib.io.ork import read_ork, to_distributed
from lvlib.model import lumped_uniform
from lvlib.trajectory import along_flight, fin_planforms
from lvlib.verification import fem_free_free_modes

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import ork_writer as w  # noqa: E402

PI = math.pi
R, TW = 0.0245, 0.001
M_NOSE = 1050 * PI * R * R * 0.15 / 3
M_TUBE = 680 * PI * (R * R - (R - TW) ** 2) * 0.85
M_FINS = 170 * 0.003 * 3 * 0.5 * (0.08 + 0.04) * 0.06
X_FINS = 0.92 + 0.0176 / 0.36
M_DRY = M_NOSE + M_TUBE + M_FINS
X_DRY = (M_NOSE * 0.1125 + M_TUBE * 0.575 + M_FINS * X_FINS) / M_DRY
X_MOTOR = 1.0 - 0.062
D_REF = 2 * R


def hand_cp(mach):
    """The rocket's Barrowman CP from the nose tip by hand (docstring)."""
    s, A = 0.06, 3.6e-3
    cos_g = s / math.hypot(0.04 + 0.02 - 0.04, s)
    fin = (
        1.5
        * (1 + R / (s + R))
        * 2
        * PI
        * s
        * s
        / (1 + np.sqrt(1 + (1 - mach**2) * (s * s / (A * cos_g)) ** 2))
    )
    mac = 2 / 3 * (0.12 - 0.08 * 0.04 / 0.12)
    x_fin = 0.92 + 0.04 * 0.16 / 0.36 + mac / 4
    nose = 2 * PI * R * R
    return (nose * 0.1 + fin * x_fin) / (nose + fin)


def history(with_pressure=False):
    """A made-up but consistent flight: 60 N for 1.5 s, then a coast to apogee
    and the fall; density from an exponential atmosphere."""
    t = np.linspace(0.0, 12.0, 121)
    vz = np.where(t < 1.5, 70.0 * t, 105.0 - 11.0 * (t - 1.5))
    alt = np.concatenate([[0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * np.diff(t))])
    rho = 1.225 * np.exp(-alt / 8500.0)
    mm = np.where(t < 1.5, 0.1 - 0.04 * t, 0.04)
    mass = M_DRY + mm
    cg = (M_DRY * X_DRY + mm * X_MOTOR) / mass
    cols = {
        "Time": t,
        "Altitude": alt,
        "Total velocity": np.abs(vz),
        "Mach number": np.abs(vz) / 340.0,
        "Air density": rho,
        "Thrust": np.where(t < 1.5, 60.0, 0.0),
        "Motor mass": mm,
        "Mass": mass,
        "CG location": cg,
        "CP location": hand_cp(np.abs(vz) / 340.0),
        "Stability margin calibers": (hand_cp(np.abs(vz) / 340.0) - cg) / D_REF,
    }
    if with_pressure:
        cols["Air pressure"] = 101325.0 * np.exp(-alt / 8500.0)
    return cols


def rocket_file(tmp_path, cols=None, fin_material=("Balsa", 170.0), name="s.ork"):
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0, shape="conical", filled=True),
                w.bodytube(
                    0.85,
                    R,
                    TW,
                    motors=[("cfg-1", "F50", 0.029, 0.124)],
                    children=[
                        w.trapezoid_fins(
                            3, 0.08, 0.04, 0.06, 0.04, 0.003, material=fin_material
                        )
                    ],
                ),
            )
        ),
        [w.simulation("Flight", history() if cols is None else cols)],
    )
    return w.write_ork(tmp_path / name, xml)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    r = read_ork(rocket_file(tmp_path_factory.mktemp("traj")))
    calls = []
    a = along_flight(
        r, n_times=12, n_stations=80, progress=lambda i, n: calls.append((i, n))
    )
    return r, a, calls


def test_default_grid_runs_from_first_motion_to_apogee(run):
    """Apogee of the history is where vz = 105 - 11 (t - 1.5) changes sign,
    at t = 11.045..., on the 0.1 s rows: 11.0 s; the first moving row 0.1 s.
    The progress callback is called once per time."""
    r, a, calls = run
    assert a.t[0] == pytest.approx(0.1) and a.t[-1] == pytest.approx(11.0)
    assert a.t.size == 12 and calls[-1] == (12, 12) and len(calls) == 12


def test_mass_and_cg_against_the_stored_columns(run):
    """lvlib's total mass and CG at each time equal the fixture's stored
    "Mass" and "CG location" (the hand values of the module docstring) to
    round-off at the stored rows (between rows both are interpolated
    linearly in time, and the CG, a ratio, is not linear in t: 2e-5 relative
    here at t = 1.09 s); the dry mass and CG likewise."""
    r, _, _ = run
    assert r.dry_mass == pytest.approx(M_DRY, rel=1e-9)
    assert r.dry_cg == pytest.approx(X_DRY, rel=1e-9)
    a = along_flight(r, times=r.flight().time[1:40:5], n_stations=40, mesh_check=False)
    np.testing.assert_allclose(a.mass, a.stored["mass"], rtol=1e-9)
    np.testing.assert_allclose(a.x_cg, a.stored["x_cg"], rtol=1e-9)


def test_cp_and_margin_against_the_stored_columns(run):
    """lvlib's rigid CP and margin at each time equal the fixture's stored
    "CP location" and "Stability margin calibers" (Barrowman by hand, the
    module docstring) to 1e-9 at the stored rows.  (OpenRocket's own stored
    CP would also hold its body-lift term, quadratic in the angle of attack:
    zero at alpha = 0, which is what lvlib's linear model keeps.)"""
    r, _, _ = run
    a = along_flight(r, times=r.flight().time[1:100:9], n_stations=40, mesh_check=False)
    np.testing.assert_allclose(a.x_cp_rigid, a.stored["x_cp"], rtol=1e-9)
    np.testing.assert_allclose(
        a.static_margin_rigid, a.stored["stability_margin"], rtol=1e-7
    )


def test_rigid_margin_is_barrowman_cp_minus_cg(run):
    """Rigid margin (x_cp - x_cg)/d with x_cp the Barrowman sum at the Mach
    number of each time; q = rho V^2 / 2 of the stored columns."""
    r, a, _ = run
    fl = r.flight()
    for i, t in enumerate(a.t):
        m = fl.at("mach", t)
        assert a.x_cp_rigid[i] == pytest.approx(r.barrowman(m).x_cp_total, rel=1e-12)
        q = 0.5 * fl.at("air_density", t) * fl.at("velocity", t) ** 2
        assert a.q[i] == pytest.approx(q, rel=1e-12)
    np.testing.assert_allclose(
        a.static_margin_rigid, (a.x_cp_rigid - a.x_cg) / D_REF, rtol=1e-7
    )


def test_flexible_margin_and_divergence(run):
    """At q -> 0 the flexible margin is the rigid one; q/q_div is q over
    q_div; the flexible margin differs from the rigid one by less than the
    fraction q/q_div would suggest for a vehicle far from divergence (both
    small here: a hobby rocket)."""
    r, a, _ = run
    i0 = int(np.argmin(a.q))
    assert a.q[i0] < 20.0
    assert a.static_margin_flexible[i0] == pytest.approx(
        a.static_margin_rigid[i0], abs=1e-3
    )
    ok = np.isfinite(a.q_div)
    assert ok.any()
    np.testing.assert_allclose(a.q_over_q_div[ok], a.q[ok] / a.q_div[ok], rtol=1e-12)
    assert np.nanmax(a.q_over_q_div) < 0.5


def test_frequencies_without_thrust_are_the_free_free_modes(run):
    """In the coast (thrust 0) the frequencies along the flight are the
    free-free bending frequencies of the same 80-station lumped vehicle.
    along_flight gets them from modes_under_thrust, which at T = 0 is
    structure.modes' flexibility eigenproblem (influence coefficients); the
    answer here comes from the finite-element model instead
    (lvlib.verification.fem_free_free_modes: beam elements, static
    condensation, nothing of the influence coefficients), an independent
    formulation of the same discrete problem, so the two agree to round-off
    (1e-8 relative: the accuracy contract of the frequencies)."""
    r, a, _ = run
    i = int(np.flatnonzero(a.thrust == 0)[0])
    dv = to_distributed(r, time=float(a.t[i]))
    fem = fem_free_free_modes(lumped_uniform(dv, 80), 3)
    np.testing.assert_allclose(a.omega[i], fem.omega, rtol=1e-8)


def test_along_flight_against_the_continuous_limit(run):
    """At the time of highest q (a coast time: no thrust), along_flight's
    q_div, flexible margin and three frequencies against lvlib.divergence,
    lvlib.static_margin and lvlib.free_free_modes of the distributed vehicle
    of that moment (to_distributed(rocket, time=t)) in their continuous
    limit: Richardson extrapolation over meshes through the tables'
    breakpoints (DistributedVehicle.lumped), another mesh family than
    along_flight's one uniform mesh, each with its own error estimate.

    The tolerance is the stated mesh error, not tuned: the lumped method
    converges as h^2, so the error of the 80-station answer is about 4/3 of
    the change under a doubled mesh that along_flight states (mesh_check, at
    this very time), plus the continuous limit's estimated error; both are
    asymptotic estimates, not bounds (README, Accuracy: the true error is up
    to twice the estimate), hence the factor 2.  Measured: q_div 2.1e-4 off
    (tolerance 4.5e-4), the margin 3.5e-6 (8.3e-6), omega_3 4.1e-3 (7.9e-3);
    q_div 50 % high (a mutation of trajectory.py) fails here.
    """
    r, a, _ = run
    k = int(np.argmax(a.q))
    mc = a.mesh_check
    assert mc["t_s"] == a.t[k] and a.thrust[k] == 0.0 and a.q[k] > 1e3
    dv = to_distributed(r, time=float(a.t[k]))

    def tol(change, estimate, value):
        return 2.0 * (4.0 / 3.0 * change + abs(estimate / value))

    div = lvlib.divergence(dv)
    err = abs(a.q_div[k] - div.q_div) / div.q_div
    assert err <= tol(mc["q_div"], div.error_estimate["q_div_Pa"], div.q_div)
    sm = lvlib.static_margin(dv, q=float(a.q[k]))
    flexible = a.static_margin_flexible[k] * a.reference_diameter  # [m]
    err = abs(flexible - sm.flexible) / abs(sm.flexible)
    est = sm.error_estimate["flexible_m"]
    assert err <= tol(mc["flexible_margin"], est, sm.flexible)
    # the report quotes q/q_div: q over the independent q_div, to the same
    assert a.q_over_q_div[k] == pytest.approx(
        a.q[k] / div.q_div, rel=tol(mc["q_over_q_div"], 0.0, 1.0)
    )
    with warnings.catch_warnings():  # its rtol of 1e-8 is not the point here
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        md = lvlib.free_free_modes(dv, 3)
    for j in range(3):
        err = abs(a.omega[k, j] - md.omega[j]) / md.omega[j]
        est = md.error_estimate["omega_rad_s"][j]
        assert err <= tol(mc["omega"][j], est, md.omega[j]), j


def test_critical_thrust_margin_only_under_thrust(run):
    """The critical-thrust margin exists while the motor burns (t < 1.5 s)
    and is far above 1 for a hobby rocket; NaN in the coast."""
    r, a, _ = run
    burn = a.thrust > 0
    assert burn.any() and (~burn).any()
    assert np.all(np.isnan(a.critical_thrust_margin[~burn]))
    assert np.all(a.critical_thrust_margin[burn] > 1.0)


def test_flutter_margin_q_form(run):
    """Without a stored pressure the flutter margin is sqrt(gamma G K/(2 q))
    (lvlib.flutter): margin^2 q is the constant gamma G K / 2 of the fin."""
    r, a, _ = run
    (f,) = fin_planforms(r)
    ok = a.q > 0
    np.testing.assert_allclose(
        a.flutter_margin[ok] ** 2 * a.q[ok],
        GAMMA_AIR * f.shear_modulus * f.parameter / 2,
        rtol=1e-12,
    )
    np.testing.assert_allclose(a.flutter_speed, a.flutter_margin * a.speed)


def test_flutter_margin_with_stored_pressure(tmp_path):
    """With an "Air pressure" column the margin is M_f(p) / M at the stored
    pressure; M_f = sqrt(K G / p)."""
    r = read_ork(rocket_file(tmp_path, history(with_pressure=True)))
    a = along_flight(r, times=[0.5, 3.0], n_stations=60, mesh_check=False)
    (f,) = fin_planforms(r)
    fl = r.flight()
    p = np.interp(a.t, fl.time, fl.columns["Air pressure"])
    np.testing.assert_allclose(
        a.flutter_margin, np.sqrt(f.parameter * f.shear_modulus / p) / a.mach
    )


def test_mesh_check_and_stated_mesh(run):
    """The mesh is stated, and the answers at highest q move by less than
    1e-3 (relative) when it is doubled (h^2 convergence of the lumped
    method)."""
    r, a, _ = run
    mc = a.mesh_check
    assert mc["n_stations"] == a.n_stations and mc["n_stations_fine"] > a.n_stations
    assert mc["omega_1"] < 1e-3 and mc["flexible_margin"] < 1e-3
    assert a.t[int(np.argmax(a.q))] == pytest.approx(mc["t_s"])


def test_bad_input(tmp_path):
    """No motor-mass column, a time outside the history, a fin material with
    no shear modulus: one clear VehicleDataError each, naming the file."""
    cols = history()
    del cols["Motor mass"]
    r = read_ork(rocket_file(tmp_path, cols, name="nomotor.ork"))
    with pytest.raises(VehicleDataError, match=r"nomotor\.ork.*no motor mass column"):
        along_flight(r)
    r = read_ork(rocket_file(tmp_path))
    with pytest.raises(VehicleDataError, match=r"s\.ork.*time 99 s lies outside"):
        along_flight(r, times=[1.0, 99.0])
    r = read_ork(rocket_file(tmp_path, fin_material=("Mystery", 300.0), name="m.ork"))
    with pytest.raises(VehicleDataError, match=r"m\.ork.*'Mystery'.*shear modulus"):
        along_flight(r)


def test_uniform_mesh_is_exact_in_sums_and_converges(run):
    """lumped_uniform: the station masses and C_N_alpha S are hat-function
    integrals, so the total mass, CG, total lift and CP equal the distributed
    vehicle's exactly on any mesh (here 37 stations); the frequencies
    converge to the continuous limit of the distributed vehicle (lvlib's
    Richardson-extrapolated solver on its own breakpoint meshes, an
    independent discretisation) as the mesh is refined, the error falling
    by about 4 per doubling (h^2; 0.12 % for the second mode at 120
    stations)."""
    r, a, _ = run
    dv = to_distributed(r, time=1.0)
    v = lumped_uniform(dv, 37)
    assert v.n_stations == 37
    assert v.total_mass == pytest.approx(dv.total_mass, rel=1e-12)
    assert v.x_cg == pytest.approx(dv.x_cg, rel=1e-12)
    c = dv.lumped(0).cna_s
    assert v.cna_s.sum() == pytest.approx(c.sum(), rel=1e-12)
    assert v.cna_s @ v.x / v.cna_s.sum() == pytest.approx(
        c @ dv.lumped(0).x / c.sum(), rel=1e-10
    )
    exact = lvlib.free_free_modes(dv, 2, rtol=1e-7).omega
    err = [
        np.max(
            np.abs(lvlib.free_free_modes(lumped_uniform(dv, n), 2).omega / exact - 1)
        )
        for n in (60, 120, 240)
    ]
    assert err[2] < err[1] < err[0] and err[1] < 2e-3
    assert err[0] / err[1] > 3 and err[1] / err[2] > 3


def test_uniform_nodes_on_the_rows_are_the_breakpoint_lumping():
    """One lumping of a distribution onto stations: when lumped_uniform's
    equally spaced nodes fall on the table rows (a vehicle tabulated every
    L / 10, no joints), its pieces are DistributedVehicle.lumped's elements,
    and the two give the same masses, lift and pitch inertias to round-off
    (each the exact hat integral of the linear mass per length, Simpson on
    the quadratic)."""
    from lvlib.model import DistributedVehicle

    x = np.linspace(0.0, 2.0, 11)
    dv = DistributedVehicle(
        name="rows",
        x=x,
        mass_per_length=3.0 + np.sin(x),
        ei=1e5 * (1.0 + x),
        dcna_s_dx=0.1 * np.cos(x) ** 2,
        rotary_inertia=0.01 + 0.001 * x,
    )
    u = lumped_uniform(dv, 11)
    b = dv.lumped(counts=np.ones(10, dtype=int))
    assert np.array_equal(u.x, b.x)
    for f in ("mass", "cna_s", "pitch_inertia"):
        assert getattr(u, f) == pytest.approx(getattr(b, f), rel=1e-14, abs=0), f
    # the flight data are carried over alike (the base drag was dropped once)
    w = lumped_uniform(replace(dv, base_cd_s=0.02, thrust=50.0), 11)
    assert w.base_cd_s == 0.02 and w.thrust == 50.0


def test_solver_warnings_reach_the_caller_once(tmp_path):
    """A thrust far beyond the rocket's critical follower thrust makes the
    modes under thrust complex (the follower-force problem's flutter): the
    frequencies there are NaN, not numbers, and the solver's warning is
    passed on once, saying at how many of the times it arose, and kept in
    the notes."""
    cols = history()
    cols["Thrust"] = np.where(cols["Time"] < 1.5, 3e6, 0.0)
    r = read_ork(rocket_file(tmp_path, cols, name="hot.ork"))
    with pytest.warns(UserWarning, match=r"not real oscillations.*\(at 3 of 6 times\)"):
        a = along_flight(r, times=[0.2, 0.7, 1.2, 2.0, 4.0, 6.0], n_stations=40)
    assert np.isnan(a.omega[:3]).any(axis=1).all()
    assert np.isfinite(a.omega[3:]).all()
    assert any("not real oscillations" in n for n in a.notes)


@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(n=st.integers(4, 400), t=st.floats(0.0, 11.0))
def test_uniform_mesh_keeps_mass_and_cg_on_any_mesh(run, n, t):
    """Property: at any time and on any number of stations, lumped_uniform's
    total mass, CG and total lift equal the distributed vehicle's exactly
    (hat functions sum to 1 and reproduce x), every station has mass, and
    the mesh has the stations asked for (two more at most, when the grid has
    to step around a fixed station)."""
    r, _, _ = run
    dv = to_distributed(r, time=t)
    v = lumped_uniform(dv, n)
    assert n <= v.n_stations <= n + 2 and np.all(v.mass > 0)
    assert v.total_mass == pytest.approx(dv.total_mass, rel=1e-12)
    assert v.x_cg == pytest.approx(dv.x_cg, rel=1e-11)
    assert v.cna_s.sum() == pytest.approx(dv.lumped(0).cna_s.sum(), rel=1e-12)
