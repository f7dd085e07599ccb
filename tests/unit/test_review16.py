"""Defects an outside review of issue 16's layering found (2026-12-24): each
test failed on the code before its fix.

* a thrust above what the lumped mesh resolves, or above the critical thrust
  at the flight q, gave q/q_div = 0.013, "pass", with no word;
* a flexible margin past divergence was printed as a plain number;
* a mis-shaped ``multiplied_lift`` gave numpy's matmul message.
"""

import warnings

import numpy as np
import pytest

import lvlib
from lvlib.cli import main
from lvlib.model import refine_stations


@pytest.fixture(scope="module")
def ram():
    return lvlib.load_vehicle(lvlib.data_path("ram3"))


def messages(record):
    return [str(w.message) for w in record]


def test_thrust_beyond_what_the_mesh_resolves_is_said(ram):
    """RAM III's 32 stations resolve compressions up to the Euler load of the
    weakest segment, pi^2 EI / h^2 = 4.73e6 N; at a thrust of 6.2e6 N the
    string stiffness buckles single segments.  Refining four times raises
    that load 16 times (h / 4) and the warning goes."""
    with pytest.warns(lvlib.AccuracyWarning, match=r"exceeds what its 32 stations"):
        lvlib.flight_stability(ram, thrust=6.2e6)
    fine = refine_stations(ram, 4)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        lvlib.flight_stability(fine, thrust=6.2e6)
    assert not any("stations resolve" in m for m in messages(w))


def test_thrust_above_the_critical_thrust_at_q_is_said(ram):
    """At the flight q the vehicle diverges at a thrust of 3.44e6 N (the
    critical thrust, a root of the same pencil in T); at 6.2e6 N the smallest
    positive q root is 29.7 MPa, q/q_div = 0.013, which would read as safe.
    The warning says the flight condition lies past a divergence; at 2e5 N
    (below the critical thrust) nothing is said."""
    fine = refine_stations(ram, 4)
    with pytest.warns(UserWarning, match=r"is above the critical thrust") as w:
        fs = lvlib.flight_stability(fine, thrust=6.2e6)
    assert fs.critical_thrust_N < 6.2e6 and fs.q_over_q_div < 0.5
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        fs = lvlib.flight_stability(fine, thrust=2e5)
    assert not any("critical thrust" in m for m in messages(w))
    assert 2e5 < fs.critical_thrust_N


def test_margin_past_divergence_is_marked(ram, capsys):
    """Above q_div (801 kPa) the flexible margin is the continuation of an
    unstable trim: at 2 MPa it is 2.27 m, larger than the rigid 1.27 m.  The
    text output says so; at the flight q it does not."""
    assert (
        main(
            [str(lvlib.data_path("ram3")), "stability", "--q", "2e6"][1:2]
            + [str(lvlib.data_path("ram3")), "--q", "2e6"]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "past divergence" in out
    folder = str(lvlib.data_path("ram3"))
    assert main(["stability", folder, "--q", "2e6"]) == 0
    out = capsys.readouterr().out
    assert "past divergence" in out
    assert main(["stability", folder]) == 0
    assert "past divergence" not in capsys.readouterr().out


def test_multiplied_lift_of_the_wrong_shape(ram):
    with pytest.raises(ValueError, match=r"one C_N_alpha S .* per station .*\(32,\)"):
        lvlib.flight_stability(ram, multiplied_lift=[1.0])
    assert np.shape(ram.cna_s) == (32,)


def test_drag_does_not_cost_digits_with_the_mesh():
    """The review perturbed the NASA deck's masses by 1e-14 and saw the
    powered-flight q_div move by 1e-6 at 50,001 stations (9e-8 at 7,999).
    The cause was the pencil's q part formed as the difference of two
    assemblies: the drag's string stiffness, per unit q, subtracted from the
    thrust's, lost eps T / (q d) of its digits.  Assembled directly, the
    same perturbation moves q_div by about 1e-12 at 2,002 stations, as a
    problem of condition ~100 should."""
    from dataclasses import replace

    nasa = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    v = nasa.lumped(counts=nasa.segment_counts(2000))
    rng = np.random.default_rng(1)
    base = lvlib.flight_stability(v, q=None).q_div_Pa
    for _ in range(2):
        m = v.mass * (1 + 1e-14 * rng.standard_normal(v.mass.size))
        q = lvlib.flight_stability(replace(v, mass=m), q=None).q_div_Pa
        assert abs(q / base - 1) < 1e-11


@pytest.mark.parametrize("k", [1e-6, 1e6, 1e12])
def test_powered_flight_answers_do_not_depend_on_the_units(ram, k):
    """EI, q and T times k, joint flexibilities divided by k: the same
    problem in other units (forces times k, the masses and lengths kept), so
    q_div scales by k and the margin does not change.  The margin moved by
    8e-8 at k = 1e6 and 3.5e-3 at 1e9 before the q part was assembled
    directly (the difference of two assemblies lost eps T k / (q C))."""
    from dataclasses import replace

    T = 1e6
    base = lvlib.flight_stability(ram, thrust=T)
    v = replace(
        ram,
        ei=ram.ei * k,
        joint_kappa=ram.joint_kappa / k,
        dynamic_pressure=ram.dynamic_pressure * k,
    )
    r = lvlib.flight_stability(v, thrust=T * k)
    assert r.q_div_Pa == pytest.approx(k * base.q_div_Pa, rel=1e-12)
    assert r.static_margin_flexible_m == pytest.approx(
        base.static_margin_flexible_m, rel=1e-10
    )


def test_a_spread_joint_outside_the_vehicle_is_quoted_as_typed(tmp_path):
    """The message named a column x that joints.csv does not have and mixed
    metres with the file's inches ("joint at 4.04495 m is outside the vehicle
    (0. in to 103. in)"); it names x_aft and x_fwd, in inches as typed."""
    import shutil

    d = tmp_path / "v"
    shutil.copytree(lvlib.data_path("lar12004_sample"), d)
    text = "x_aft_in,x_fwd_in,kappa_rad_per_inlb\n158.5,160,1e-5\n"
    (d / "joints.csv").write_text(text)
    with pytest.raises(lvlib.VehicleDataError) as e:
        lvlib.load_vehicle(d)
    msg = str(e.value)
    assert "columns x_aft and x_fwd" in msg and "from 158.5 in to 160 in" in msg
    assert "outside the vehicle (0. in to 103. in)" in msg and " m " not in msg
