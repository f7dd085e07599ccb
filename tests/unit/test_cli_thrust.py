"""``lvlib modes DIR --thrust N``: the free-free modes of a vehicle accelerated
by a tail follower thrust, on the command line (in-process, ``main([...])``).

What is checked, and against what:

* ``--thrust 0`` is the free-free problem: the frequencies of
  :func:`lvlib.free_free_modes` (a different formulation: the symmetric
  rigid-body projection of method.md, not the bordered follower-force pencil).
* The uniform beam of ``data/uniform_beam`` (L = 10 m, EI = 1e7 N m^2,
  mu = 100 kg/m, 41 stations) below and above its flutter thrust.  The
  independent reference (tests/reference/timoshenko.py, a transfer-matrix
  solver importing nothing from lvlib) gives the continuous beam's first two
  frequencies at T = 50 EI/L^2 = 5e6 N and its flutter thrust T_f = 109.69
  EI/L^2 = 1.0969e7 N (computed by the reference; see
  tests/validation/test_follower_thrust.py).  The 41-station lumped model
  is within its O(h^2) lumping error of the former (h = L/40: about 0.2 %
  in mode 1, 0.7 % in mode 2 at T = 0, README of the folder), and it is
  real at 100 EI/L^2 and complex at 120 EI/L^2, both well away from T_f.
* Past flutter the coalesced pair is printed as ``complex: a +/- b i``: the
  two modes are complex conjugates (equal real parts, equal |imaginary|
  parts), with a warning line on stdout and the solver's warning on stderr.
* A distributed vehicle: the continuous limit with its error estimate, also
  where omega^2 < 0 (an imaginary frequency: its imaginary part is
  extrapolated, not dropped), checked against a Richardson extrapolation of
  two lumped meshes done here.
* ``[flight] thrust_N`` of vehicle.toml does not reach ``modes`` unless
  ``--thrust`` is given; bad values are one line, exit status 2.
"""

import json
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

import lvlib
from lvlib.cli import main

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from reference import timoshenko as tim  # noqa: E402

UNIFORM = ROOT / "data" / "uniform_beam"
EI, MU, L = 1e7, 100.0, 10.0  # data/uniform_beam (its README)
T_UNIT = EI / L**2  # [N]


def cli(capsys, *args):
    """(exit status, stdout, stderr) of ``lvlib ARGS`` run in-process."""
    try:
        rc = main([str(a) for a in args])
    except SystemExit as e:  # argparse's --help
        rc = e.code
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_zero_thrust_is_the_free_free_problem(capsys):
    rc, out, err = cli(capsys, "modes", UNIFORM, "--thrust", "0", "--json")
    assert rc == 0 and err == ""
    got = json.loads(out)
    md = lvlib.free_free_modes(lvlib.load_vehicle(UNIFORM), 3)
    np.testing.assert_allclose(got["omega_rad_s"], md.omega, rtol=1e-9)
    assert got["thrust_N"] == 0.0 and not got["flutter"]
    assert got["omega_imag_rad_s"] == [0.0, 0.0, 0.0]
    # the mode shapes, slopes and moments agree too, up to sign and scale
    for k, a in enumerate(got["deflection"]):
        f = 1.0 / np.abs(md.deflection[k]).max()
        s = np.sign(np.dot(a, md.deflection[k]))
        np.testing.assert_allclose(a, s * f * md.deflection[k], atol=1e-9)
        for key, ref in (("slope", md.slope[k]), ("moment_Nm", md.moment[k])):
            big = np.abs(ref).max() * f
            np.testing.assert_allclose(got[key][k], s * f * ref, atol=1e-9 * big)
    # every key of `modes --json`, and the new ones beside them
    plain = json.loads(_run_json(capsys, "modes", UNIFORM))
    assert set(plain) < set(got)
    assert set(got) - set(plain) == {
        "thrust_N",
        "omega_imag_rad_s",
        "deflection_imag",
        "slope_imag",
        "moment_imag_Nm",
        "complex_mode",
        "flutter",
        "divergence",
    }
    # both state the continuous limit's accuracy under the same key
    assert "error_estimate" in plain


def test_below_flutter_against_the_continuous_reference(capsys):
    """At T = 50 EI/L^2 the first two frequencies fall (mode 1 by about a
    third, tests/validation/test_follower_thrust.py) and the lumped beam is
    within its lumping error of the continuous reference."""
    t = 50.0
    rc, out, err = cli(capsys, "modes", UNIFORM, "--thrust", t * T_UNIT, "--json")
    assert rc == 0 and err == ""
    got = np.array(json.loads(out)["omega_rad_s"])
    beam = tim.Beam(length=L, ei=EI, mu=MU)
    ref = tim.frequencies(
        beam,
        2,
        axial=lambda x: t * T_UNIT * (1 - x / L),
        tail_follower=t * T_UNIT,
        steps=80,
    )
    np.testing.assert_allclose(got[:2], ref, rtol=1e-2)
    assert np.all(np.abs(got[:2] / ref - 1) > 1e-5)  # a lumped answer, not a copy
    free = lvlib.free_free_modes(lvlib.load_vehicle(UNIFORM), 3).omega
    assert got[0] < 0.7 * free[0] and got[1] < free[1]
    rc, text, _ = cli(capsys, "modes", UNIFORM, "--thrust", t * T_UNIT)
    assert "tail thrust of 5e+06 N" in text and "complex" not in text
    assert f"{got[0]:.4f}" in text and "warning" not in text


def test_past_flutter_is_complex_and_said_so(capsys):
    rc, out, err = cli(capsys, "modes", UNIFORM, "--thrust", 100 * T_UNIT)
    assert rc == 0 and "complex" not in out and err == ""  # below T_f: real
    rc, out, err = cli(capsys, "modes", UNIFORM, "--thrust", 120 * T_UNIT)
    assert rc == 0
    rows = out.splitlines()
    assert rows[2].split()[:2] == ["1", "complex:"]
    assert rows[3].split()[:2] == ["2", "complex:"]
    assert "complex" not in rows[4]  # mode 3 is still a real oscillation
    assert rows[2].split()[2:] == rows[3].split()[2:]  # one conjugate pair
    assert any(
        r.startswith("warning: modes 1 and 2 have coalesced")
        and "past its follower-thrust flutter load" in r
        for r in rows
    )
    assert err.startswith("lvlib: warning: ") and "flutter" in err
    assert err.count("\n") == 1
    rc, out, _ = cli(capsys, "modes", UNIFORM, "--thrust", 120 * T_UNIT, "--json")
    got = json.loads(out)
    assert got["flutter"] and not got["divergence"]
    assert got["complex_mode"] == [True, True, False]
    w = np.array(got["omega_rad_s"]) + 1j * np.array(got["omega_imag_rad_s"])
    assert w[0].real == pytest.approx(w[1].real, rel=1e-10)
    assert w[0].imag == pytest.approx(w[1].imag, rel=1e-10) and w[0].imag > 0
    # the printed value is the JSON's
    assert f"{w[0].real:.4f} +/- {w[0].imag:.4f} i rad/s" in rows[2]
    # every key of `modes --json` that the follower problem gives, unchanged
    plain = json.loads(_run_json(capsys, "modes", UNIFORM))
    for key in ("vehicle", "x_m"):
        assert got[key] == plain[key]
    z = np.array(got["deflection"]) + 1j * np.array(got["deflection_imag"])
    np.testing.assert_allclose(np.abs(z).max(axis=1), 1.0, rtol=1e-12)
    assert np.abs(z[0].imag).max() > 1e-3  # a complex shape, both parts given


def _run_json(capsys, *args):
    rc, out, _ = cli(capsys, *args, "--json")
    assert rc == 0
    return out


def test_file_thrust_is_not_used_by_modes(tmp_path, capsys):
    """A [flight] thrust_N past flutter in vehicle.toml: ``modes`` is the
    free-free problem all the same; only ``--thrust`` asks for thrust."""
    d = tmp_path / "beam"
    shutil.copytree(UNIFORM, d)
    toml = d / "vehicle.toml"
    assert "[flight]" not in toml.read_text()
    toml.write_text(toml.read_text() + f"\n[flight]\nthrust_N = {120 * T_UNIT}\n")
    assert lvlib.load_vehicle(d).thrust == 120 * T_UNIT
    rc, out, err = cli(capsys, "modes", d)
    rc0, out0, err0 = cli(capsys, "modes", UNIFORM)
    assert (rc, out, err) == (rc0, out0, err0)
    rc, out, _ = cli(capsys, "modes", d, "--thrust", 120 * T_UNIT)
    assert "complex" in out
    rc, out, _ = cli(capsys, "modes", "--help")
    assert rc == 0 and "--thrust" in " ".join(out.split())
    assert "without it modes ignores the file's [flight] thrust" in " ".join(
        out.split()
    )


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--thrust"], "expected one argument"),
        (["--thrust", "-1"], "--thrust must be >= 0 N (got -1)"),
        (["--thrust", "-1e6"], "--thrust must be >= 0 N (got -1e+06)"),
        (["--thrust", "ten"], "not a number"),
        (["--thrust", "nan"], "not a finite number"),
        (["--thrust", "inf"], "not a finite number"),
    ],
)
def test_bad_thrust_is_one_line_exit_2(capsys, args, needle):
    rc, out, err = cli(capsys, "modes", UNIFORM, *args)
    assert rc == 2 and out == ""
    assert err.startswith("lvlib: error: ") and err.count("\n") == 1
    assert needle in err and "Traceback" not in err


def test_stability_keeps_its_own_thrust(capsys):
    """--thrust of ``modes`` is the modes parser's own: ``stability`` keeps its
    option (the same name, the powered-flight problem)."""
    rc, out, _ = cli(capsys, "stability", "--help")
    assert rc == 0 and "--thrust" in out


def test_distributed_vehicle_continuous_limit(capsys):
    """data/lar12004_sample is a distributed vehicle: the frequencies under
    thrust are its continuous limit (model.limit.continuous), printed with
    the estimated error.  At 1e6 N its first mode has omega^2 < 0 (the joint
    lets the follower thrust buckle it statically; Mladenov & Sugiyama, J.
    Sound Vib. 199 (1997) 1-15, find divergence as well as flutter for a
    jointed free-free beam under end thrust, depending on the joint's
    rigidity: their abstract, the only part read): the imaginary frequency
    is extrapolated like a real one (checked here against a Richardson step
    of our own from two lumped meshes, order 2), never dropped to 0."""
    d = ROOT / "data" / "lar12004_sample"
    dv = lvlib.load_vehicle(d)
    rc, out, err = cli(capsys, "modes", d, "--thrust", "1e5")
    assert rc == 0 and err == ""
    assert "continuous limit, estimated relative error" in out
    rc, out, err = cli(capsys, "modes", d, "--thrust", "1e6", "--json")
    got = json.loads(out)
    assert got["divergence"] and not got["flutter"]
    assert got["omega_rad_s"][0] == 0.0 and got["omega_imag_rad_s"][0] > 0
    assert got["error_estimate"]["converged"]
    assert "not real oscillations" in err
    c = dv.segment_counts(300)  # a mesh and its halving (every element split)
    with pytest.warns(UserWarning, match="not real oscillations"):
        w = [
            lvlib.modes_under_thrust(dv.lumped(counts=k), 1e6, 3).omega
            for k in (c, 2 * c)
        ]
    rich = w[1] + (w[1] - w[0]) / 3.0
    assert rich[0].real == 0 and rich[0].imag > 0
    np.testing.assert_allclose(got["omega_imag_rad_s"][0], rich[0].imag, rtol=1e-5)
    np.testing.assert_allclose(got["omega_rad_s"][1:], rich[1:].real, rtol=1e-5)
    rc, text, _ = cli(capsys, "modes", d, "--thrust", "1e6")
    assert f"imaginary: +/- {got['omega_imag_rad_s'][0]:.4f} i rad/s" in text
    assert "past its follower-thrust divergence load" in text
    assert math.isfinite(float(text.split("estimated relative error ")[1].split()[0]))
