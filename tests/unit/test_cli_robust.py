"""Command-line robustness (issue 10): on every failure stderr is exactly one
line (no traceback, no numpy warning), solver errors name the vehicle folder,
negative option values parse, output survives closed pipes and ASCII
terminals, and the output never holds NaN or infinity."""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg

from lvlib import cli
from lvlib.cli import _join_negative_values, build_parser, main

ROOT = Path(__file__).resolve().parents[2]
FILES = ("vehicle.toml", "stations.csv", "stiffness.csv", "joints.csv")


def copy(tmp_path, name="ram3"):
    d = tmp_path / name
    d.mkdir()
    for f in FILES:
        if (ROOT / "data" / name / f).exists():
            shutil.copy(ROOT / "data" / name / f, d / f)
    return d


def run(*args, env=None, **kw):
    """``python -m lvlib`` in its own process, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "lvlib", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
        **kw,
    )


def one_line(err):
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and "Warning" not in err, err
    return err.rstrip("\n")


# -- B7: output ----------------------------------------------------------------


def test_closed_pipe_ends_quietly():
    """B7: `lvlib modes DIR | head -c1` ended in BrokenPipeError.  Here the
    pipe is closed before lvlib writes, so the write fails every time: exit
    status 141 (128 + SIGPIPE, as a shell reports for a tool killed by the
    closed pipe) and nothing on stderr."""
    r_fd, w_fd = os.pipe()
    os.close(r_fd)
    try:
        r = subprocess.run(
            [sys.executable, "-m", "lvlib", "modes", "data/uniform_beam", "--json"],
            stdout=w_fd,
            stderr=subprocess.PIPE,
            text=True,
            cwd=ROOT,
        )
    finally:
        os.close(w_fd)
    assert r.returncode == cli.EXIT_BROKEN_PIPE and r.stderr == ""


@pytest.mark.skipif(shutil.which("head") is None, reason="no head command")
def test_pipe_into_head_prints_no_error():
    """The issue's own reproducer, through a real shell pipeline."""
    r = subprocess.run(
        f"{sys.executable} -m lvlib modes data/uniform_beam --json --modes 39"
        " | head -c1",
        shell=True,
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.stdout == "{" and r.stderr == ""


def test_non_ascii_name_on_an_ascii_terminal(tmp_path):
    """B7: a non-ASCII vehicle name under PYTHONIOENCODING=ascii ended in
    UnicodeEncodeError; it prints with a backslash escape instead."""
    d = copy(tmp_path)
    text = (d / "vehicle.toml").read_text()
    (d / "vehicle.toml").write_text(text.replace('name = "ram3"', 'name = "Rakete Ü"'))
    r = run("modes", d, env={"PYTHONIOENCODING": "ascii"})
    assert r.returncode == 0 and r.stderr == ""
    assert r.stdout.startswith("Rakete \\xdc: free-free modes")


def test_non_ascii_name_json_on_an_ascii_stream(tmp_path, monkeypatch):
    """In process, with stdout an ASCII stream that refuses other characters."""
    import io

    d = copy(tmp_path)
    text = (d / "vehicle.toml").read_text()
    (d / "vehicle.toml").write_text(text.replace('name = "ram3"', 'name = "Rakete Ü"'))
    buf = io.BytesIO()
    stream = io.TextIOWrapper(buf, encoding="ascii", errors="strict")
    monkeypatch.setattr(sys, "stdout", stream)
    assert main(["modes", str(d), "--json"]) == 0
    assert json.loads(buf.getvalue())["vehicle"] == "Rakete Ü"
    buf.seek(0)
    buf.truncate()
    assert main(["modes", str(d)]) == 0
    assert buf.getvalue().startswith(b"Rakete \\xdc: free-free modes")


def test_non_ascii_path_in_an_error_on_an_ascii_terminal(tmp_path):
    d = tmp_path / "Fahrzeug_Ü"
    d.mkdir()
    r = run("modes", d, env={"PYTHONIOENCODING": "ascii"})
    assert r.returncode == 2
    assert one_line(r.stderr).endswith("Fahrzeug_\\xdc/vehicle.toml: file not found")


# -- C1 / C2: numerics failures and warnings ------------------------------------


def test_solver_failure_with_numpy_warnings_is_one_line_naming_the_folder(
    tmp_path, capsys
):
    """C1/C2: ram3 with the 10.48 m joint's kappa = 1e308 printed numpy
    RuntimeWarnings and then a message naming no file.  Now stderr is one
    error line naming the vehicle folder, exit 2 (or, should the solvers
    learn to solve it, a result with at most `lvlib: warning:` lines)."""
    d = copy(tmp_path)
    text = (d / "joints.csv").read_text()
    (d / "joints.csv").write_text(text.replace("10.48,2.716244362e-07", "10.48,1e308"))

    def check(status, err):
        if status == 0:
            assert all(ln.startswith("lvlib: warning: ") for ln in err.splitlines())
            return
        err = one_line(err)
        assert status == 2 and err.startswith(f"lvlib: error: {d}"), err

    r = run("stability", d)  # as the user ran it: real stderr of a process
    check(r.returncode, r.stderr)
    status = main(["modes", str(d)])
    check(status, capsys.readouterr().err)


ERRORS = [
    np.linalg.LinAlgError("Singular matrix"),
    ValueError("array must not contain infs or NaNs"),
    FloatingPointError("overflow encountered in multiply"),
    scipy.sparse.linalg.ArpackError(-9999),
    RuntimeError("not rigid-body modes"),
    MemoryError(),
]


@pytest.mark.parametrize("exc", ERRORS, ids=lambda e: type(e).__name__)
def test_solver_errors_name_the_folder(tmp_path, monkeypatch, capsys, exc):
    """C2: any error escaping the solvers becomes `lvlib: error: <folder>: ...`
    with exit status 2, even when numpy warned first (C1)."""
    d = copy(tmp_path)

    def failing(*args, **kwargs):
        np.float64(1e308) * 10  # a numpy overflow warning, as in the issue
        warnings.warn("invalid value encountered", RuntimeWarning, stacklevel=1)
        raise exc

    monkeypatch.setattr(cli, "free_free_modes", failing)
    assert main(["modes", str(d)]) == 2
    err = one_line(capsys.readouterr().err)
    assert err.startswith(f"lvlib: error: {d}: "), err
    if isinstance(exc, MemoryError):
        assert err.endswith("out of memory: the problem is too large for this machine")


def test_message_that_names_the_folder_is_not_prefixed_twice(
    tmp_path, monkeypatch, capsys
):
    d = copy(tmp_path)

    def failing(*args, **kwargs):
        raise ValueError(f"{d / 'joints.csv'}: not positive definite")

    monkeypatch.setattr(cli, "free_free_modes", failing)
    assert main(["modes", str(d)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"lvlib: error: {d / 'joints.csv'}: not positive definite"
    )


def test_unexpected_exception_is_an_internal_error_line(tmp_path, monkeypatch, capsys):
    d = copy(tmp_path)

    def broken(*args, **kwargs):
        raise KeyError("omega")

    monkeypatch.setattr(cli, "free_free_modes", broken)
    assert main(["modes", str(d)]) == cli.EXIT_INTERNAL_ERROR
    assert (
        one_line(capsys.readouterr().err) == "lvlib: internal error: KeyError: 'omega'"
    )


def test_lvlib_warnings_are_one_line_each(tmp_path, monkeypatch, capsys):
    """A UserWarning (how lvlib says a result is not trustworthy) reaches the
    user as one `lvlib: warning:` line, once, whitespace collapsed; numpy
    floating-point warnings do not appear; the result is still printed."""
    d = copy(tmp_path)
    real = cli.free_free_modes

    class AccuracyWarning(UserWarning):
        pass

    def warning(*args, **kwargs):
        np.float64(1e308) * 10
        for _ in range(2):
            warnings.warn(
                "mode 3: slope\nnot trustworthy", AccuracyWarning, stacklevel=1
            )
        warnings.warn("numpy internals", RuntimeWarning, stacklevel=1)
        return real(*args, **kwargs)

    monkeypatch.setattr(cli, "free_free_modes", warning)
    assert main(["modes", str(d)]) == 0
    out, err = capsys.readouterr()
    assert err == "lvlib: warning: mode 3: slope not trustworthy\n"
    assert "omega [rad/s]" in out


# -- A8: never NaN or infinity in the output ------------------------------------


class _NaNModes:
    def __init__(self, md):
        self._md = md

    def __getattr__(self, name):
        value = getattr(self._md, name)
        return value * np.nan if name == "omega" else value


@pytest.mark.parametrize("as_json", [True, False])
def test_non_finite_result_is_an_error_not_nan(tmp_path, monkeypatch, capsys, as_json):
    """A8: a station mass of 1e308 gave NaN inside the --json output (invalid
    JSON) and 'nan m' in the table.  Whatever the solvers return, the CLI
    never prints NaN or Infinity: a non-finite result is one error line
    naming the vehicle folder, exit 2."""
    d = copy(tmp_path)
    real = cli.free_free_modes
    monkeypatch.setattr(
        cli, "free_free_modes", lambda *a, **k: _NaNModes(real(*a, **k))
    )
    assert main(["modes", str(d)] + (["--json"] if as_json else [])) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert one_line(err).startswith(f"lvlib: error: {d}: a result is not finite")


@pytest.mark.parametrize(
    "args",
    [
        ["stability", "{d}", "--cna-s0", "1e308"],
        ["stability", "{d}", "--q", "1e300"],
        ["modes", "{d}"],
    ],
)
def test_huge_inputs_give_valid_json_or_one_line(tmp_path, capsys, args):
    """The issue's A8 reproducers: valid JSON with finite numbers, or one
    error line naming the folder; never NaN or Infinity in the output."""
    d = copy(tmp_path)
    if args[0] == "modes":
        text = (d / "stations.csv").read_text().splitlines()
        i = next(i for i, ln in enumerate(text) if ln[:1].isdigit())
        x, _, *rest = text[i].split(",")
        text[i] = ",".join([x, "1e308", *rest])
        (d / "stations.csv").write_text("\n".join(text) + "\n")
    status = main([a.format(d=d) for a in args] + ["--json"])
    out, err = capsys.readouterr()
    if status == 0:
        json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    else:
        assert status == 2 and out == ""
        assert one_line(err).startswith(f"lvlib: error: {d}")


# -- C5: negative option values ---------------------------------------------------


@pytest.mark.parametrize("value", ["-1e-3", "-1E-3", "-.5e0", "-0.5", "-0.001"])
def test_negative_cna_s0_parses(tmp_path, capsys, value):
    """C5: `--cna-s0 -1e-3` gave "expected one argument" (argparse took it
    for an option); all forms of a negative number now parse, as the next
    argument, with `=`, and with an abbreviated option name."""
    d = copy(tmp_path)
    outs = []
    for args in (["--cna-s0", value], [f"--cna-s0={value}"], ["--cna", value]):
        assert main(["stability", str(d), "--json", *args]) == 0
        out = json.loads(capsys.readouterr().out)
        outs.append(out)
        assert out["cna_s0_m2"] == float(value)
    assert outs[0] == outs[1] == outs[2]


@pytest.mark.parametrize("args", [["--q", "-1e3"], ["--q=-1e3"], ["--q", "-1000"]])
def test_negative_q_parses_then_is_refused(tmp_path, capsys, args):
    d = copy(tmp_path)
    assert main(["stability", str(d), *args]) == 2
    err = one_line(capsys.readouterr().err)
    assert "--q must be >= 0 Pa (got -1000.0)" in err


def test_negative_infinity_is_not_a_finite_number(tmp_path, capsys):
    d = copy(tmp_path)
    assert main(["stability", str(d), "--q", "-inf"]) == 2
    assert "not a finite number: '-inf'" in one_line(capsys.readouterr().err)


def test_join_negative_values_only_touches_value_options():
    parser = build_parser()
    j = _join_negative_values
    assert j(parser, ["stability", "d", "--q", "-1e3", "--json"]) == [
        "stability",
        "d",
        "--q=-1e3",
        "--json",
    ]
    assert j(parser, ["modes", "d", "--json", "-1e3"]) == [
        "modes",
        "d",
        "--json",
        "-1e3",
    ]
    assert j(parser, ["stability", "--", "--q", "-1e3"]) == [
        "stability",
        "--",
        "--q",
        "-1e3",
    ]
    assert j(parser, ["stability", "d", "--q", "-x"]) == ["stability", "d", "--q", "-x"]


# -- B4: no permission ------------------------------------------------------------


def _as_nobody():
    """Command prefix running as user nobody, or None where that is impossible."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        return None
    probe = subprocess.run(
        ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", "true"],
        capture_output=True,
    )
    return (
        ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
        if (probe.returncode == 0)
        else None
    )


def test_folder_without_search_permission_real():
    """B4: `chmod 600 DIR` as a non-root user gave a PermissionError traceback
    from Path.is_file().  Run for real (as nobody when the tests run as root;
    skipped where neither works; test_loader_robust.py covers it with
    monkeypatched OS calls)."""
    prefix = _as_nobody()
    if prefix is None:
        pytest.skip("cannot run as an unprivileged user here")
    base = Path(tempfile.mkdtemp(prefix="lvlib_perm_"))
    try:
        base.chmod(0o755)
        d = copy(base)
        d.chmod(0o600)
        r = subprocess.run(
            [*prefix, sys.executable, "-m", "lvlib", "modes", str(d)],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        if r.returncode != 2 and "No module named" in r.stderr:
            pytest.skip("the unprivileged user cannot import lvlib here")
        assert r.returncode == 2, r.stderr
        assert one_line(r.stderr) == (
            f"lvlib: error: {d / 'vehicle.toml'}: cannot access "
            "(permission denied: the folder is not searchable)"
        )
    finally:
        d.chmod(0o755)
        shutil.rmtree(base)


# -- messages stay short ------------------------------------------------------------


def test_huge_header_error_is_short(tmp_path, capsys):
    """C6/B1 through the CLI: a 10 MB header is one short line."""
    d = copy(tmp_path)
    text = (d / "stations.csv").read_text()
    (d / "stations.csv").write_text(text.replace("x_m,", "x" * 10_000_000 + ",", 1))
    assert main(["modes", str(d)]) == 2
    err = one_line(capsys.readouterr().err)
    assert len(err) < 300 and "header row: the line has" in err


# -- mutation test through the command line -----------------------------------------


@pytest.mark.parametrize("name", ["uniform_beam", "three_stage", "ram3"])
def test_mutated_folder_through_the_cli(name, tmp_path_factory):
    """The loader's mutation test (test_loader_robust.py) run through main():
    for `modes --json` and `stability --json`, exit 0 with valid JSON and
    finite numbers (and on stderr nothing but one-line warnings), or exit 2
    with exactly one line on stderr.  (A local campaign of 900 mutations x 2
    commands found no other outcome.)"""
    import io
    from contextlib import redirect_stderr, redirect_stdout

    from hypothesis import HealthCheck, given, settings
    from test_loader_robust import mutation, write

    counter = iter(range(10**9))

    @settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck))
    @given(mutation(name))
    def check(mut):
        d = tmp_path_factory.getbasetemp() / f"climut_{name}_{next(counter)}"
        write(d, name, *mut)
        try:
            for cmd in ("modes", "stability"):
                out, err = io.StringIO(), io.StringIO()
                with redirect_stdout(out), redirect_stderr(err):
                    status = main([cmd, str(d), "--json"])
                if status == 0:
                    json.loads(out.getvalue(), parse_constant=pytest.fail)
                    # an accuracy shortfall is one warning line each (issue
                    # 16, rule 4): a mutated vehicle far stiffer than its lift
                    # says its round-off; nothing else reaches stderr
                    for line in err.getvalue().splitlines():
                        assert line.startswith("lvlib: warning: "), line
                else:
                    assert status == 2 and out.getvalue() == ""
                    one_line(err.getvalue())
        finally:
            shutil.rmtree(d)

    check()
