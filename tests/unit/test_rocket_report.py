"""``lvlib report``: the JSON object's keys and physics, the HTML page's
self-containment and alt text, and the command line's contract (one line,
exit 2 on bad input; progress on stderr).

The rocket is the one of tests/unit/test_trajectory.py (its masses by hand
in that module's docstring).
"""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from lvlib import AccuracyWarning, cli, free_free_modes, load_vehicle
from lvlib.io.ork import read_ork
from lvlib.model import Vehicle
from lvlib.rocket_report import (
    FLIGHT_KEYS,
    MESH_CHECK_FLIGHT_KEYS,
    MESH_CHECK_KEYS,
    SUMMARY_KEYS,
    build_report,
)
from lvlib.trajectory import MESH_TOLERANCE, percent

sys.path.insert(0, str(Path(__file__).resolve().parent))
import test_trajectory as tt  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
import ork_writer as w  # noqa: E402  (on the path through test_trajectory)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    path = tt.rocket_file(tmp_path_factory.mktemp("rep"))
    summary, page = build_report(path, n_times=6, n_stations=60)
    return path, summary, page


def test_json_keys_are_exactly_the_issues(built):
    """Issue 19 lists the keys of the object and of each flight entry; the
    accuracy of the mesh (``mesh_check``) is an addition at the end."""
    _, s, _ = built
    assert tuple(s) == SUMMARY_KEYS
    assert SUMMARY_KEYS == (
        "vehicle",
        "mass_kg",
        "length_m",
        "x_cg_from_nose_m",
        "x_cp_rigid_from_nose_m",
        "omega_rad_s",
        "flight",
        "mesh_check",
    )
    assert tuple(s["mesh_check"]) == MESH_CHECK_KEYS
    assert tuple(s["mesh_check"]["flight"]) == MESH_CHECK_FLIGHT_KEYS
    assert len(s["flight"]) == 6
    for f in s["flight"]:
        assert tuple(f) == FLIGHT_KEYS
    assert "q_over_q_div" in FLIGHT_KEYS and "flutter_margin" in FLIGHT_KEYS
    json.dumps(s, allow_nan=False)  # no NaN anywhere: null instead


def test_json_numbers_at_lift_off(built):
    """At lift-off: mass = dry + the motor mass at t = 0 (0.1 kg), the CG
    from the nose tip by hand (test_trajectory's docstring), the rigid CP the
    Barrowman sum at Mach 0, the length 1.0 m."""
    path, s, _ = built
    m0 = tt.M_DRY + 0.1
    assert s["mass_kg"] == pytest.approx(m0, rel=1e-9)
    x = (tt.M_DRY * tt.X_DRY + 0.1 * tt.X_MOTOR) / m0
    assert s["x_cg_from_nose_m"] == pytest.approx(x, rel=1e-9)
    assert s["x_cp_rigid_from_nose_m"] == pytest.approx(
        read_ork(path).barrowman(0.0).x_cp_total, rel=1e-12
    )
    assert s["length_m"] == pytest.approx(1.0)
    om = s["omega_rad_s"]
    assert len(om) == 3 and om[0] > 0 and np.all(np.diff(om) > 0)


def test_json_flight_entries(built):
    """Each entry: rigid margin = (x_cp - x_cg) / d_ref; q/q_div < 1/2 for a
    hobby rocket; flutter margin present (the rocket has fins)."""
    _, s, _ = built
    for f in s["flight"]:
        sm = (f["x_cp_rigid_from_nose_m"] - f["x_cg_from_nose_m"]) / tt.D_REF
        assert f["static_margin_rigid_calibers"] == pytest.approx(sm, rel=1e-7)
        assert f["q_over_q_div"] is None or 0 <= f["q_over_q_div"] < 0.5
        assert f["flutter_margin"] > 1 and len(f["omega_rad_s"]) == 3


def test_no_fins_no_flutter_and_no_flight_no_entries(tmp_path):
    """Without fins the flutter margin is null; without stored flight data
    the flight list is empty and the mass is the dry mass."""
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, tt.R, 0, shape="conical", filled=True),
                w.bodytube(0.85, tt.R, tt.TW, motors=[("cfg-1", "F", 0.029, 0.124)]),
            )
        ),
        [w.simulation("Flight", tt.history())],
    )
    s, _ = build_report(
        w.write_ork(tmp_path / "nofin.ork", xml), n_times=2, html_page=False
    )
    assert all(f["flutter_margin"] is None for f in s["flight"])
    xml = w.document(
        w.rocket(w.stage(w.nosecone(0.15, tt.R, 0.002), w.bodytube(0.85, tt.R, tt.TW)))
    )
    s, page = build_report(w.write_ork(tmp_path / "nosim.ork", xml))
    assert s["flight"] == [] and "stores no simulation data" in page
    assert s["mass_kg"] == pytest.approx(read_ork(tmp_path / "nosim.ork").dry_mass)


def test_page_is_self_contained_with_alt_text(built):
    """No URL leaves the page (no http(s), no protocol-relative //, no
    script); every image is an embedded PNG with descriptive alt text; the
    expected figures are there (3 properties, modes, 5 along-flight)."""
    _, _, page = built
    assert page.startswith("<!DOCTYPE html>")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page)
    assert "<script" not in page and "@import" not in page and "url(" not in page
    imgs = re.findall(r'<img src="data:image/png;base64,([^"]+)" alt="([^"]*)">', page)
    assert len(imgs) == page.count("<img") == 9
    for data, alt in imgs:
        assert base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(alt) >= 20
    assert "lvlib against OpenRocket" in page  # the stored Mass and CG columns


def test_vehicle_folder(tmp_path):
    """`lvlib report DIR` for RAM III: positions from the forwardmost station
    (L - x), one flight entry at the folder's q (Mach 4), margins in calibers
    of the folder's max diameter."""
    s, page = build_report(ROOT / "data" / "ram3")
    assert tuple(s) == SUMMARY_KEYS and len(s["flight"]) == 1
    f = s["flight"][0]
    assert tuple(f) == FLIGHT_KEYS and f["t_s"] is None and f["mach"] == 4.0
    sm = (f["x_cp_rigid_from_nose_m"] - f["x_cg_from_nose_m"]) / 0.79
    assert f["static_margin_rigid_calibers"] == pytest.approx(sm, rel=1e-9)
    assert page.count("<img") == 2


def run_cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "lvlib", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env={"PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "1"},
    )


def test_cli_writes_the_page_and_json(built, tmp_path):
    """`lvlib report R.ork` writes R-report.html in the current folder and
    says so; `--json` prints the object; progress lines go to stderr."""
    path, _, _ = built
    r = run_cli("report", str(path), "--times", "4", "--stations", "40", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / f"{Path(path).stem}-report.html"
    assert r.stdout.strip() == f"lvlib: wrote {out.name}" and out.is_file()
    assert "lvlib: report: time 4 of 4" in r.stderr
    r = run_cli("report", str(path), "--json", "--times", "2", cwd=tmp_path)
    assert r.returncode == 0
    assert len(json.loads(r.stdout)["flight"]) == 2


@pytest.mark.parametrize(
    ("content", "expect"),
    [
        (None, "cannot be read"),
        ("garbage", "not well-formed XML"),
        ('<?xml version="1.0"?><openrocket><rocket/></openrocket>', "bad.ork"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys, content, expect):
    """A missing file, not XML, a rocket without a body: one line starting
    'lvlib: error:' naming the file, exit status 2, nothing on stdout."""
    p = tmp_path / "bad.ork"
    if content is not None:
        p.write_text(content)
    assert cli.main(["report", str(p)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith("lvlib: error:") and "bad.ork" in err and expect in err


def test_cli_simulation_choice_and_folder(tmp_path, capsys):
    """--simulation picks a stored simulation by name or index (the lift-off
    mass is that simulation's: 0.1 kg of motor in one, 0.2 kg in the other);
    an unknown name is one line, exit 2; a vehicle folder prints its JSON."""
    a, b = tt.history(), tt.history()
    b["Motor mass"] = 2 * b["Motor mass"]
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, tt.R, 0, shape="conical", filled=True),
                w.bodytube(0.85, tt.R, tt.TW, motors=[("cfg-1", "F", 0.029, 0.124)]),
            )
        ),
        [w.simulation("light", a), w.simulation("heavy", b)],
    )
    p = w.write_ork(tmp_path / "two.ork", xml)
    dry = read_ork(p).dry_mass
    for choice, motor in (("heavy", 0.2), ("1", 0.2), ("light", 0.1)):
        argv = ["report", str(p), "--json", "--times", "2", "--simulation", choice]
        assert cli.main(argv) == 0
        s = json.loads(capsys.readouterr().out)
        assert s["mass_kg"] == pytest.approx(dry + motor, rel=1e-9)
    assert cli.main(["report", str(p), "--json", "--simulation", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("lvlib: error:") and "no simulation named 'nope'" in err
    assert cli.main(["report", str(ROOT / "data" / "ram3"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["vehicle"] == "ram3"


# -- the accuracy of the mesh (review finding F2) ----------------------------------


def quoted(message: str, label: str) -> str:
    """The change the warning quotes for label, e.g. '23 %' of 'the bending
    frequencies by up to 23 % (mode 2)'."""
    m = re.search(re.escape(label) + r" by (?:up to )?([0-9.]+ %)", message)
    assert m, (label, message)
    return m.group(1)


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(a - b) / np.abs(b)


def test_coarse_mesh_warns_and_states_the_change(built):
    """At 6 stations the doubled mesh moves the frequencies by tens of
    percent: the report warns (AccuracyWarning) at lift-off and at the time
    of highest q, each message quoting the JSON's mesh_check change (two
    significant digits, trajectory.percent); and mesh_check's changes are the
    changes between two reports, on 6 and on 12 stations (h and h/2: what
    "the doubled mesh" means), computed here from the two JSON objects."""
    path, _, _ = built
    with pytest.warns(AccuracyWarning) as caught:
        s6, _ = build_report(path, n_times=4, n_stations=6, html_page=False)
    msgs = [str(w.message) for w in caught if w.category is AccuracyWarning]
    lift = [m for m in msgs if "at lift-off" in m]
    high = [m for m in msgs if "(highest q)" in m]
    assert len(lift) == 1 and len(high) == 1
    mc = s6["mesh_check"]
    assert mc["n_stations"] == 6 and mc["n_stations_fine"] == 12
    assert mc["tolerance"] == MESH_TOLERANCE
    worst = max(mc["omega_rad_s"])
    assert worst > MESH_TOLERANCE
    assert quoted(lift[0], "the bending frequencies") == percent(worst)
    f = mc["flight"]
    assert quoted(high[0], "the bending frequencies") == percent(max(f["omega_rad_s"]))
    assert quoted(high[0], "q/q_div") == percent(f["q_over_q_div"])
    # the flexible margin is named only if it moved by more than the tolerance
    if f["static_margin_flexible_calibers"] > MESH_TOLERANCE:
        got = quoted(high[0], "the flexible margin")
        assert got == percent(f["static_margin_flexible_calibers"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        s12, _ = build_report(path, n_times=4, n_stations=12, html_page=False)
    np.testing.assert_allclose(
        mc["omega_rad_s"], rel(s6["omega_rad_s"], s12["omega_rad_s"]), rtol=1e-9
    )
    k = next(i for i, e in enumerate(s6["flight"]) if e["t_s"] == f["t_s"])
    a, b = s6["flight"][k], s12["flight"][k]
    np.testing.assert_allclose(
        f["omega_rad_s"], rel(a["omega_rad_s"], b["omega_rad_s"]), rtol=1e-9
    )
    assert f["q_over_q_div"] == pytest.approx(
        rel(a["q_over_q_div"], b["q_over_q_div"]), rel=1e-9
    )
    key = "static_margin_flexible_calibers"
    assert f[key] == pytest.approx(rel(a[key], b[key]), rel=1e-6)


def test_default_mesh_does_not_warn_on_the_books_rocket():
    """book/student_rocket.ork on the default mesh (120 stations): no
    AccuracyWarning, every change under a doubled mesh within the tolerance
    (measured: 9.4e-4 at most, its second mode at lift-off)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        s, _ = build_report(
            ROOT / "book" / "student_rocket.ork", n_times=5, html_page=False
        )
    mc = s["mesh_check"]
    assert mc["n_stations"] == 120 and mc["n_stations_fine"] == 240
    f = mc["flight"]
    changes = mc["omega_rad_s"] + f["omega_rad_s"]
    changes += [f["q_over_q_div"], f["static_margin_flexible_calibers"]]
    assert all(c is not None and c <= MESH_TOLERANCE for c in changes)


@pytest.mark.parametrize(
    "name", sorted(p.name for p in (ROOT / "data").iterdir() if p.is_dir())
)
def test_data_folders_state_their_mesh_and_do_not_warn(name):
    """Every data folder on the default mesh: no AccuracyWarning.  A lumped
    folder's stations are the model (mesh_check null); a distributed one is
    solved on v.lumped(120) and states the doubled mesh's changes, and its
    frequencies agree with lvlib.free_free_modes' continuous limit (the
    numbers `lvlib modes` prints) to the error that change implies: 4/3 of
    it (h^2 convergence), times 2 for an asymptotic estimate (README,
    Accuracy), plus the continuous limit's own estimate."""
    d = ROOT / "data" / name
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        s, page = build_report(d)
    v = load_vehicle(d)
    mc = s["mesh_check"]
    if isinstance(v, Vehicle):
        assert mc is None and "the folder's stations are the model" in page
        return
    assert mc["n_stations"] == v.lumped(120).n_stations
    assert mc["n_stations_fine"] == v.lumped(240).n_stations
    assert "Accuracy: the folder's tables" in page
    assert max(mc["omega_rad_s"]) <= MESH_TOLERANCE
    if mc["flight"] is not None:
        f = mc["flight"]
        assert f["q_over_q_div"] <= MESH_TOLERANCE
        assert f["static_margin_flexible_calibers"] <= MESH_TOLERANCE
    md = free_free_modes(v, 3)
    pairs = zip(s["omega_rad_s"], mc["omega_rad_s"], strict=True)
    for j, (omega, change) in enumerate(pairs):
        est = md.error_estimate["omega_rad_s"][j] / md.omega[j]
        err = abs(omega - md.omega[j]) / md.omega[j]
        assert err <= 2 * (4 / 3 * change + est), j


def test_coarse_folder_mesh_warns_and_the_page_says_so():
    """data/upper_stage on 6 stations (its tables put 7): the doubled mesh
    moves its frequencies by up to 23 %; the warning quotes mesh_check's
    largest change and the page carries the warning."""
    d = ROOT / "data" / "upper_stage"
    with pytest.warns(AccuracyWarning, match="too coarse") as caught:
        s, page = build_report(d, n_stations=6)
    (msg,) = [str(w.message) for w in caught if w.category is AccuracyWarning]
    mc = s["mesh_check"]
    assert msg.startswith(f"{d}: the lumped mesh of {mc['n_stations']} stations")
    assert quoted(msg, "the bending frequencies") == percent(max(mc["omega_rad_s"]))
    assert "<strong>Warning:</strong>" in page and "too coarse" in page


def test_cli_coarse_mesh_warning_is_one_line_each(built, capsys):
    """On the command line each AccuracyWarning is one stderr line
    'lvlib: warning: ...', exit status 0, the JSON on stdout."""
    path, _, _ = built
    argv = ["report", str(path), "--json", "--times", "2", "--stations", "6"]
    assert cli.main(argv) == 0
    out, err = capsys.readouterr()
    coarse = [ln for ln in err.splitlines() if "is too coarse" in ln]
    assert len(coarse) == 2  # at lift-off and at the highest q
    assert all(ln.startswith("lvlib: warning: ") for ln in coarse)
    assert json.loads(out)["mesh_check"]["n_stations"] == 6


# -- options that mean nothing for the input (review finding F6) -------------------


@pytest.mark.parametrize(
    ("folder", "args", "first_words"),
    [
        ("ram3", ["--stations", "5"], "--stations (n_stations) means nothing"),
        ("ram3", ["--times", "3"], "--times (n_times) means nothing"),
        ("upper_stage", ["--times", "3"], "--times (n_times) means nothing"),
        ("upper_stage", ["--simulation", "0"], "--simulation means nothing"),
    ],
)
def test_cli_report_folder_refuses_meaningless_options(
    folder, args, first_words, capsys
):
    """`lvlib report DIR` has no flight history: --times and --simulation are
    one line 'lvlib: error: DIR: --option means nothing ...', exit 2; so is
    --stations for a lumped folder (its stations are the model), while a
    distributed folder takes it (test_coarse_folder_mesh_warns...)."""
    d = ROOT / "data" / folder
    assert cli.main(["report", str(d), "--json", *args]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith(f"lvlib: error: {d}: {first_words}")


def test_cli_report_ork_without_simulation_refuses_flight_options(tmp_path, capsys):
    """An .ork that stores no simulation: --simulation and --times are one
    line, exit 2 (nothing silently dropped)."""
    xml = w.document(
        w.rocket(w.stage(w.nosecone(0.15, tt.R, 0.002), w.bodytube(0.85, tt.R, tt.TW)))
    )
    p = w.write_ork(tmp_path / "nosim.ork", xml)
    for args, words in (
        (["--simulation", "0"], "--simulation"),
        (["--times", "3"], "--times"),
    ):
        assert cli.main(["report", str(p), "--json", *args]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"lvlib: error: {p}: {words}") and err.count("\n") == 1


def test_cli_report_help_says_the_simulation_index_is_0_based(capsys):
    """--simulation N counts from 0 (the first stored simulation), and
    --help says so."""
    with pytest.raises(SystemExit):
        cli.main(["report", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "by 0-based index (0 is the first, the default)" in out
