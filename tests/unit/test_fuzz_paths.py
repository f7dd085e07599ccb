"""Fuzz tests of the paths issue 20's outside campaign found weak: distributed
tables, powered-flight options on the command line, and the matrix-free
flexible margin against the dense one.

Examples are few and small by default so that the suite stays fast; set
LVLIB_FUZZ_EXAMPLES (e.g. 500) for a campaign.  In CI the examples are the
same every run (tests/conftest.py).
"""

import io
import json
import os
import shutil
import warnings
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from strategies import (
    distributed_tables,
    lifting_vehicle,
    stability_flags,
    write_distributed,
)

import lvlib
from lvlib.cli import main
from lvlib.stability.classical import ClassicalTrim

N = int(os.environ.get("LVLIB_FUZZ_EXAMPLES", "0"))


def fuzz(default: int):
    return settings(
        max_examples=N or default,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err), warnings.catch_warnings():
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


def check_outcome(rc, out, err):
    """Exit 0 with finite numbers (warnings only on stderr), or exit 2 with
    one line 'lvlib: error: ...'; never a traceback or an internal error."""
    assert "Traceback" not in err and "internal error" not in err, err
    if rc == 0:
        assert out
        if out.lstrip().startswith("{"):
            json.loads(out, parse_constant=pytest.fail)  # no NaN, no Infinity
        else:
            assert "nan" not in out.lower().split() and " inf" not in out
        for line in err.splitlines():
            assert line.startswith("lvlib: warning: "), line
    else:
        assert rc == 2, (rc, err)
        assert out == ""
        assert err.startswith("lvlib: error: ") and err.count("\n") == 1, err


# -- distributed tables ---------------------------------------------------------


def _vehicle(t):
    return lvlib.DistributedVehicle(
        "fuzz",
        t["x"],
        t["mass_per_length"],
        t["ei"],
        dcna_s_dx=t["dcna_s_dx"],
        joint_x=t["joint_x"],
        joint_kappa=t["joint_kappa"],
    )


def _unresolvable(t) -> bool:
    """A joint within the split 2e-10 L of a row (or another joint) but not at
    it: what the lumped meshes cannot resolve."""
    L = t["x"][-1] - t["x"][0]
    for j, xj in enumerate(t["joint_x"]):
        others = np.concatenate([t["x"], np.delete(t["joint_x"], j)])
        d = np.abs(others - xj)
        if np.any((d > 0) & (d <= 2e-10 * L)):
            return True
    return False


@fuzz(25)
@given(distributed_tables())
def test_distributed_tables_lump_exactly(t):
    """Any table of 2 to 3000 rows: either a joint the meshes cannot resolve
    is refused naming joints.csv (and only then), or the vehicle is built and
    its lumped meshes carry the exact integrals of the linear distributions:
    total mass = trapezoid(mu, x), total lift = trapezoid(c, x) (steps are
    zero-length segments) and first moment int x mu dx, on a coarse and a
    doubled mesh alike."""
    if _unresolvable(t):
        with pytest.raises(lvlib.VehicleDataError, match=r"joints\.csv, row \d+"):
            _vehicle(t)
        return
    dv = _vehicle(t)
    mass = np.trapezoid(t["mass_per_length"], t["x"])
    lift = np.trapezoid(t["dcna_s_dx"], t["x"])
    for n in (30, 60):
        v = dv.lumped(n)
        assert np.all(np.diff(v.x) > 0)
        assert v.mass.sum() == pytest.approx(mass, rel=1e-12)
        assert v.cna_s.sum() == pytest.approx(lift, rel=1e-12)
        # first moment: sum m_i x_i = int mu sum x_i phi_i dx = int x mu dx
        # exactly (the hats interpolate x exactly), by Simpson per segment
        # (exact for the quadratic x mu); the split of a joint's node moves
        # its two halves by 1e-10 L, which is all the difference may be
        x0, x1 = t["x"][:-1], t["x"][1:]
        m0, m1 = t["mass_per_length"][:-1], t["mass_per_length"][1:]
        moment = np.sum((x1 - x0) / 6 * (x0 * (2 * m0 + m1) + x1 * (m0 + 2 * m1)))
        assert v.x_cg == pytest.approx(moment / mass, rel=1e-9, abs=1e-9 * dv.length)


@fuzz(8)
@given(distributed_tables(max_rows=200, small=20))
def test_distributed_tables_through_the_command_line(tmp_path_factory, t):
    """`lvlib modes` and `lvlib stability` on a folder of such a table: a
    result with finite numbers or one clear line, and never a message naming
    the lumped mesh's files (stations.csv, stiffness.csv) instead of the
    vehicle's."""
    d = tmp_path_factory.mktemp("dist")
    try:
        write_distributed(d, t, "[flight]\ndynamic_pressure_Pa = 1e4\n")
        for cmd in ("modes", "stability"):
            rc, out, err = run([cmd, d, "--json"])
            check_outcome(rc, out, err)
            assert "stations.csv" not in err and "stiffness.csv" not in err
            if _unresolvable(t):
                assert rc == 2 and "joints.csv" in err
    finally:
        shutil.rmtree(d)


# -- powered-flight options on the command line -----------------------------------


@pytest.fixture(scope="module")
def flight_folders(tmp_path_factory):
    """ram3 as it is, and with every powered-flight term on in its file
    (thrust 2e4 N, crossflow at 1200 m/s, base drag)."""
    ram = lvlib.data_path("ram3")
    on = tmp_path_factory.mktemp("ram3_flight") / "ram3"
    shutil.copytree(ram, on)
    toml = (on / "vehicle.toml").read_text()
    extra = "thrust_N = 20000\ncrossflow = true\nspeed_m_s = 1200\n"
    extra += "base_drag_cd_s_m2 = 0.05\n"
    (on / "vehicle.toml").write_text(toml.replace("[flight]", "[flight]\n" + extra))
    return [ram, on]


@fuzz(40)
@given(which=st.integers(0, 1), flags=stability_flags())
def test_stability_flags_in_any_combination(flight_folders, which, flags):
    """Every combination of the powered-flight options, with ordinary to
    absurd values: exit 0 with finite numbers, or exit 2 with one line
    'lvlib: error: ...'; never a traceback."""
    rc, out, err = run(["stability", flight_folders[which], *flags])
    check_outcome(rc, out, err)


@pytest.fixture(scope="module")
def distributed_folder(tmp_path_factory):
    """A 6-row distributed vehicle (10 m, 100 to 60 kg/m, EI 1e8 to 2e7 N
    m^2, lift on the first metre and a little at the nose, one joint) with
    thrust, drag and the crossflow on in its file."""
    d = tmp_path_factory.mktemp("dist_flight") / "dv"
    d.mkdir()
    (d / "properties.csv").write_text(
        "x_m,mass_per_length_kg_per_m,ei_Nm2,dcna_s_dx_m2_per_m,dcd_s_dx_m2_per_m\n"
        "0,100,1e8,1.0,0.01\n1,100,1e8,1.0,0.01\n1,90,8e7,0,0\n"
        "6,80,5e7,0,0\n9,60,2e7,0.02,0.001\n10,60,2e7,0.05,0.001\n"
    )
    (d / "joints.csv").write_text("x_m,kappa_rad_per_Nm\n6,2e-8\n")
    (d / "vehicle.toml").write_text(
        'name = "dv"\n[source]\nkind = "verification"\n[model]\n'
        'kind = "distributed"\n[flight]\ndynamic_pressure_Pa = 3e4\n'
        "thrust_N = 5000\ncrossflow = true\nspeed_m_s = 600\n"
    )
    return d


@fuzz(4)
@given(flags=stability_flags(cna_s0=False))
def test_stability_flags_on_a_distributed_vehicle(distributed_folder, flags):
    """The same on a distributed vehicle (the continuous limit of the
    powered-flight pencils; --cna-s0, one clear error there, left out)."""
    rc, out, err = run(["stability", distributed_folder, *flags])
    check_outcome(rc, out, err)
    assert "stations.csv" not in err and "stiffness.csv" not in err


# -- the matrix-free flexible margin against the dense one -----------------------

#: The stated agreement of the two paths (README: "agree to 1e-9").
MARGIN_RTOL = 1e-9
#: q ranges up to this many times q_s = EI_min / (sum|C| L^2) (the dynamic
#: pressure at which the lift's elastic twist is of order one).  The margin
#: system's terms are then up to q / q_s times its solution, and both
#: formulations round to about eps q / q_s: the agreement asked is
#: MARGIN_RTOL or 100 eps q / q_s, whichever is larger (1e-9 up to q = 4.5e4
#: q_s).  Beyond 1e8 the contract is missed unflagged: see
#: test_margin_paths_on_a_vehicle_that_barely_diverges.
Q_OVER_QS_MAX = 1e8
#: Below this many times q_s the matrix-free margin must answer; above, it may
#: refuse the system as ill-conditioned (one clear error, never a number
#: outside the contract).
Q_OVER_QS_ANSWER = 1e6


def _agreement(q_over_qs: float) -> float:
    return max(MARGIN_RTOL, 100 * np.finfo(float).eps * q_over_qs)


def _margins(v, f):
    """(lifting-station margin or the VehicleDataError refusing it,
    full-system margin, q / q_s) at q = f min(q_div, Q_OVER_QS_MAX q_s), or
    None for a vehicle that is not statically stable."""
    trim = ClassicalTrim(v)
    c = trim.coefficients(None)
    if not trim.x_cg - trim.x_cp(c) > 1e-3 * v.length:
        return None
    q_s = float(v.ei.min()) / (np.abs(c).sum() * v.length**2)
    q_div = trim.q_div(c)
    q = f * min(np.inf if q_div is None else q_div, Q_OVER_QS_MAX * q_s)
    try:
        got = trim.flexible_margin(c, q)
    except lvlib.VehicleDataError as e:
        got = e
    return got, trim.flexible_margin_dense(c, q), q / q_s


@fuzz(6)
@given(seed=st.integers(0, 2**32 - 1), p=st.integers(301, 520), f=st.floats(0, 0.9))
# found by a local run: one GMRES pass stalled at a residual of 1.1e-10 and the
# margin was refused as 'singular' at q/q_div = 0.5 (now a second pass, 5.6e-11)
@example(seed=473, p=301, f=0.5)
def test_matrix_free_margin_agrees_with_the_dense_one(seed, p, f):
    """More than 300 lifting stations take GMRES (matrix-free); the dense
    cross-check forms and solves the full p x p system (I - q Pi^T C rho) F =
    -q Pi^T C.  At q = f min(q_div, 1e8 q_s) (f <= 0.9, so at most ten times
    worse conditioned than at q = 0) the two margins agree to MARGIN_RTOL of
    the margin, or of L / 1000 where the margin itself is near zero."""
    v = lifting_vehicle(np.random.default_rng(seed), p)
    got = _margins(v, f)
    assume(got is not None)
    free, dense, q_over_qs = got
    if isinstance(free, lvlib.VehicleDataError):
        # a refusal names the system and is allowed only where it is
        # ill-conditioned (its terms 1e6 times its solution)
        assert q_over_qs > Q_OVER_QS_ANSWER, str(free)
        assert "flexible-margin system" in str(free)
        return
    rel = _agreement(q_over_qs)
    assert free == pytest.approx(dense, rel=rel, abs=rel * 1e-3 * v.length)


@fuzz(10)
@given(seed=st.integers(0, 2**32 - 1), p=st.integers(4, 60), f=st.floats(0, 0.9))
def test_small_dense_margin_agrees_with_the_full_system(seed, p, f):
    """Below 300 lifting stations the margin is solved on the lifting
    stations only (a dense system of that size); the full p x p system is the
    independent formulation.  Same agreement as the matrix-free path."""
    v = lifting_vehicle(np.random.default_rng(seed), p)
    got = _margins(v, f)
    assume(got is not None)
    small, dense, q_over_qs = got
    assert not isinstance(small, Exception), str(small)
    rel = _agreement(q_over_qs)
    assert small == pytest.approx(dense, rel=rel, abs=rel * 1e-3 * v.length)


def test_margin_paths_on_a_vehicle_that_barely_diverges():
    """lifting_vehicle(default_rng(69744823), 46): q_div = 1.6e15 Pa, 5.8e9
    times q_s; at q = q_div / 2 the lifting-station margin (0.828174447 m) and
    the full system's (0.828174672 m) differ by 2.7e-7, and q_div and
    q_div_dense by 3e-6: beyond the 1e-9 between the paths
    (lvlib.accuracy.STABILITY_RTOL), so each must come with an
    AccuracyWarning, whose estimate (100 eps q ||q-part||, the fuzz tests'
    law) covers the disagreement.  (Found by the fuzz test; a strict xfail
    until the solvers flagged it.)"""
    v = lifting_vehicle(np.random.default_rng(69744823), 46)
    trim = ClassicalTrim(v)
    c = trim.coefficients(None)
    eps = np.finfo(float).eps
    with pytest.warns(lvlib.AccuracyWarning, match="round-off limits the root"):
        q_div = trim.q_div(c)
    K = trim.condensed(c).matrix()
    est = 100 * eps * q_div * np.abs(K).sum(axis=1).max()
    assert 1e-9 < abs(q_div / trim.q_div_dense(c) - 1) <= est
    q = q_div / 2
    with pytest.warns(lvlib.AccuracyWarning, match=r"computed to about (\S+) rel"):
        margin = trim.flexible_margin(c, q)
    S = trim.S
    G = trim.rho_rows[:, S] - (trim.rho_rows @ trim.W) @ trim.R[S].T
    est = 100 * eps * q * np.abs(c[S, None] * G).sum(axis=1).max()
    assert 1e-9 < abs(margin / trim.flexible_margin_dense(c, q) - 1) <= est


def test_batch_study_flags_the_same_vehicle():
    """batch_study's stacked kernels solve the same condensation and say the
    same: one AccuracyWarning naming the samples; the values are the single
    calls' to the stated round-off (7e-6: numpy's stacked eigvals and the
    single call's dgeev differ by 1e-9 here, against 1e-12 on RAM III)."""
    v = lifting_vehicle(np.random.default_rng(69744823), 46)
    trim = ClassicalTrim(v)
    with pytest.warns(lvlib.AccuracyWarning):
        q_div = trim.q_div(trim.coefficients(None))
    v = replace(v, dynamic_pressure=q_div / 2)
    with pytest.warns(lvlib.AccuracyWarning, match=r"2 samples have q_div or flex"):
        df = lvlib.batch_study(v, cna_s0=[v.cna_s[0]] * 2, n_modes=0)
    assert df["q_div_Pa"][0] == pytest.approx(q_div, rel=7e-6)


def test_no_round_off_warning_on_the_paper_vehicle():
    """RAM III at its flight q and near q_div: q ||q C rho|| is of order one,
    round-off is far below 1e-9, and nothing is said."""
    import warnings

    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", lvlib.AccuracyWarning)
        d, _ = lvlib.assess(ram)
        lvlib.static_margin(ram, 0.99 * d.q_div)
        lvlib.flight_stability(ram, thrust=2e5)
