"""The command line: output, JSON keys, and exit status 2 with one line on
stderr for every class of bad input (never a traceback)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_loader import BAD, TOML, make

from lvlib import divergence, free_free_modes, load_vehicle, static_margin
from lvlib.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(*args):
    """Run ``python -m lvlib`` as a user would, in a separate process."""
    return subprocess.run(
        [sys.executable, "-m", "lvlib", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )


def test_modes_table_and_json(tmp_path):
    d = make(tmp_path)
    r = run("modes", d, "--modes", 2)
    assert r.returncode == 0 and r.stderr == ""
    assert "omega [rad/s]" in r.stdout
    md = free_free_modes(load_vehicle(d), 2)
    assert f"{md.omega[0]:.4f}" in r.stdout
    r = run("modes", d, "--modes", 2, "--json")
    out = json.loads(r.stdout)
    assert set(out) == {
        "vehicle",
        "x_m",
        "omega_rad_s",
        "frequency_hz",
        "deflection",
        "slope",
        "moment_Nm",
        "error_estimate",
    }
    np.testing.assert_allclose(out["omega_rad_s"], md.omega, rtol=1e-15)
    assert len(out["deflection"]) == 2 and len(out["moment_Nm"][0]) == 4
    # a lumped vehicle: its stations are the model, no continuous limit
    assert md.error_estimate is None and out["error_estimate"] is None


def test_modes_json_states_the_continuous_limits_error():
    """A distributed vehicle's `modes --json` carries the continuous limit's
    error estimate, the one the text output prints ("estimated relative
    error" = max of error / omega) and `modes --thrust --json` carries:
    equal to the solver's own, key by key."""
    d = ROOT / "data" / "upper_stage"
    md = free_free_modes(load_vehicle(d), 3)
    assert md.error_estimate is not None
    r = run("modes", d, "--json")
    assert r.returncode == 0, r.stderr
    est = json.loads(r.stdout)["error_estimate"]
    assert set(est) == set(md.error_estimate)
    np.testing.assert_allclose(
        est["omega_rad_s"], md.error_estimate["omega_rad_s"], rtol=1e-6
    )
    assert est["n_stations"] == md.error_estimate["n_stations"]
    assert est["converged"] is bool(md.error_estimate["converged"])
    text = run("modes", d).stdout.splitlines()[-1]
    worst = max(np.asarray(est["omega_rad_s"]) / np.asarray(md.omega))
    assert text == f"continuous limit, estimated relative error {worst:.1e}"


def test_stability_json(tmp_path):
    d = make(tmp_path)
    v = load_vehicle(d)
    out = json.loads(run("stability", d, "--json", "--cna-s0", 2.5).stdout)
    for key in (
        "q_div_Pa",
        "q_Pa",
        "q_over_q_div",
        "static_margin_rigid_m",
        "static_margin_flexible_m",
        "x_cg_m",
        "x_cp_m",
        "length_m",
    ):
        assert key in out
    div = divergence(v, cna_s0=2.5)
    sm = static_margin(v, v.dynamic_pressure, cna_s0=2.5)
    assert out["q_Pa"] == v.dynamic_pressure
    assert out["q_div_Pa"] == pytest.approx(div.q_div, rel=1e-14)
    assert out["q_over_q_div"] == pytest.approx(v.dynamic_pressure / div.q_div)
    assert out["static_margin_flexible_m"] == pytest.approx(sm.flexible)
    assert out["length_m"] == 6.0


def test_stability_q_option_and_no_flight_q(tmp_path):
    d = make(tmp_path, {"vehicle.toml": TOML.replace("dynamic_pressure_Pa", "#")})
    out = json.loads(run("stability", d, "--json").stdout)
    assert out["q_Pa"] is None and out["q_over_q_div"] is None
    assert out["static_margin_flexible_m"] is None
    out = json.loads(run("stability", d, "--json", "--q", 1000).stdout)
    assert out["q_Pa"] == 1000.0 and out["q_over_q_div"] > 0
    text = run("stability", d, "--q", 1000).stdout
    assert "stability index q/q_div" in text and "rigid static margin" in text


def test_does_not_diverge_json(tmp_path):
    st = "x_m,mass_kg,cna_s_m2\n0,50,2\n2,80,0\n4,80,0\n6,60,0\n"
    d = make(tmp_path, {"stations.csv": st})
    out = json.loads(run("stability", d, "--json").stdout)
    assert out["q_div_Pa"] is None and out["q_over_q_div"] == 0
    assert "does not diverge" in run("stability", d).stdout


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_data_exit_2_one_line(tmp_path, case, capsys):
    """In-process for speed: main() returns 2 and prints one line naming the
    file; the subprocess tests below show the same holds for the real command."""
    files, pattern = BAD[case]
    d = make(tmp_path, files)
    assert main(["stability", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("lvlib: error: ")
    assert re.search(pattern, err), err


@pytest.mark.parametrize(
    "args, needle",
    [
        (["modes", "{d}", "--modes", "99"], "n_modes must be between 1 and p-2"),
        (["modes", "{d}", "--modes", "zero"], "not an integer"),
        (["stability", "{d}", "--q", "-5"], "--q must be >= 0"),
        (["stability", "{d}", "--cna-s0", "nan"], "not a finite number"),
        (["stability", "{d}", "--cna-s0", "-5"], "total C_N_alpha S must be > 0"),
        (["stability"], "required"),
        (["fly", "{d}"], "invalid choice"),
        (["modes", "{tmp}/missing"], "not a vehicle folder"),
    ],
)
def test_bad_arguments_subprocess(tmp_path, args, needle):
    d = make(tmp_path)
    r = run(*[a.format(d=d, tmp=tmp_path) for a in args])
    assert r.returncode == 2
    assert r.stdout == "" and r.stderr.count("\n") == 1, r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr


def test_bad_data_subprocess(tmp_path):
    d = make(tmp_path, {"stations.csv": "x_m,mass_kg\n0,1\n1,-1\n2,1\n"})
    r = run("modes", d)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().endswith("row 2, column mass_kg: mass must be > 0 (got -1)")
    assert str(d / "stations.csv") in r.stderr


def test_unstable_vehicle_warning(tmp_path):
    d = make(tmp_path)
    out = json.loads(run("stability", d, "--json", "--cna-s0", 0.1).stdout)
    assert out["statically_stable"] is False and out["static_margin_rigid_m"] < 0
    assert "statically unstable" in run("stability", d, "--cna-s0", 0.1).stdout


def test_modes_default_fits_a_small_vehicle(tmp_path):
    """Three stations have one elastic mode; the default asks for min(3, p-2)."""
    d = make(tmp_path, {"stations.csv": "x_m,mass_kg\n0,50\n2,80\n4,80\n"})
    r = run("modes", d, "--json")
    assert r.returncode == 0, r.stderr
    assert len(json.loads(r.stdout)["omega_rad_s"]) == 1


@pytest.mark.parametrize(
    "args",
    [
        ["--lar12004", "--model", "cg"],
        ["--model", "cg", "--lar12004"],
        ["--model", "lar12004", "--lar12004"],
    ],
)
def test_lar12004_and_model_together_are_one_error(args, capsys):
    """--lar12004 is --model lar12004: giving both (in either order, even
    agreeing) is one line 'lvlib: error: argument ...: not allowed with
    argument ...', exit 2, nothing on stdout (it was the last one silently
    winning)."""
    assert main(["stability", str(ROOT / "data" / "ram3"), *args]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith("lvlib: error: argument --")
    assert "not allowed with argument" in err


def test_lar12004_flag_is_the_lar12004_model(capsys):
    """Alone, --lar12004 gives exactly --model lar12004's answer, and it is
    not the default pull-up model's (data/lar12004_sample: with its
    crossflow the axial loads' direction moves q_div by about 1 %)."""
    d = str(ROOT / "data" / "lar12004_sample")
    got = {}
    for key, args in (
        ("flag", ["--lar12004"]),
        ("model", ["--model", "lar12004"]),
        ("default", []),
    ):
        assert main(["stability", d, "--json", *args]) == 0
        got[key] = json.loads(capsys.readouterr().out)
    assert got["flag"] == got["model"]
    assert got["flag"]["q_div_Pa"] != pytest.approx(
        got["default"]["q_div_Pa"], rel=1e-3
    )
