"""The command line's whole output for every data folder, against outputs captured
before the layering refactor (tests/golden/capture.sh).

Code that moves between modules must not change what a user sees: text, stderr
and exit status stay byte-identical, and JSON identical in its keys, strings
and flags. JSON numbers are printed to full double precision, whose last digits
move with any change of the arithmetic that is round-off itself (ARPACK's
eigenvalues instead of LAPACK's for the same root, a factorisation in another
order: at most 3e-13 in a value and 1.14e-5 of an error estimate of the NASA
deck's stability output, 2026-12-24), and with the machine: on the BLAS's
thread count (LAPACK's blocked eigensolvers sum in another order: 7e-16
relative in q_div between 1 and 2 threads) and on the CPU, whose kernels
OpenBLAS picks at run time (on an AMD EPYC against the machine the goldens were
captured on: 9e-15 in a critical tail force, 2e-13 of a bending-moment curve's
largest value, but 1.1e-12 in one of its entries near a zero crossing, 2.9e-6
in an error estimate). So a number is compared to REL (1e-11) of itself, and a
list of numbers (a mode shape, a moment curve) to REL of its largest magnitude:
a curve's small entries are differences of large ones and carry the large ones'
round-off. An error estimate (``error_estimate``, ``flight_error_estimate``) is
itself a difference of two extrapolated values R_k - R_{k-1}: round-off of
about 100 eps |R| in each moves it by 2e-14 |R|, which for the estimates of the
contract (1e-10 |R| and up) is at most 2e-4 of the estimate, so it is compared
to ESTIMATE_REL (1e-3) of itself, or FLOOR_REL (1e-12) of the value it
estimates (where that value is in the output under the same key): the estimate
of an exact quantity (a pitch inertia, 1.8e-15 of 11 kg m^2) is round-off
itself. Modelling changes move numbers by far more than either tolerance. A
deliberate change of output (a new accuracy line, say) is made by rerunning the
capture script in the same commit, so the diff of tests/golden/cli/ shows
exactly what changed.
"""

import contextlib
import io
import json
import math
import warnings
from pathlib import Path

import pytest

from lvlib.cli import main

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden" / "cli"
CASES = sorted(p.name.removesuffix(".rc") for p in GOLDEN.glob("*.rc"))
#: A case's command token -> the command's arguments (capture.sh): every data
#: folder's ``modes`` and ``stability``, and the modes under thrust of one.
COMMANDS = {
    "modes": ["modes"],
    "stability": ["stability"],
    "modes-thrust-5e6": ["modes", "--thrust", "5e6"],
    "modes-thrust-12e6": ["modes", "--thrust", "12e6"],
}
REL = 1e-11
ESTIMATE_REL = 1e-3
FLOOR_REL = 1e-12


def same(
    a, b, rel: float = REL, path: str = "", floor=None, curve: bool = True
) -> list[str]:
    """Where the JSON values a and b differ (numbers to a relative rel; a list
    of numbers, where ``curve``, to rel of its largest magnitude; an error
    estimate, each by itself, to rel or to an absolute ``floor``: FLOOR_REL
    of the value it estimates, where the document has that value under the
    same key)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return [f"{path}: keys {sorted(a)} != {sorted(b)}"]
        out = []
        for k in a:
            if k.endswith("error_estimate") and isinstance(b[k], dict):
                for e in a[k]:
                    if e not in b[k]:
                        break
                    out += same(
                        a[k][e],
                        b[k][e],
                        ESTIMATE_REL,
                        f"{path}.{k}.{e}",
                        _floor(b.get(e)),
                        curve=False,
                    )
                else:
                    if a[k].keys() == b[k].keys():
                        continue
                out += same(a[k], b[k], ESTIMATE_REL, f"{path}.{k}", curve=False)
            else:
                out += same(a[k], b[k], rel, f"{path}.{k}", floor, curve)
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: lengths {len(a)} != {len(b)}"]
        if curve and b and all(_number(x) for x in a + b):
            # a curve: to rel of its largest magnitude
            scale = max(abs(y) for y in b)
            low = floor if isinstance(floor, list) else [floor] * len(b)
            return [
                f"{path}[{i}]: {x!r} != {y!r}"
                for i, (x, y, f) in enumerate(zip(a, b, low, strict=True))
                if not abs(x - y) <= max(rel * scale, f or 0.0)
            ]
        low = floor if isinstance(floor, list) else [floor] * len(b)
        return [
            d
            for i, (x, y, f) in enumerate(zip(a, b, low, strict=True))
            for d in same(x, y, rel, f"{path}[{i}]", f, curve)
        ]
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, int | float):
        return [] if type(a) is type(b) and a == b else [f"{path}: {a!r} != {b!r}"]
    if not isinstance(b, int | float):
        return [f"{path}: {a!r} != {b!r}"]
    if not (math.isclose(a, b, rel_tol=rel) or abs(a - b) <= (floor or 0.0)):
        return [f"{path}: {a!r} != {b!r}"]
    return []


def _floor(value):
    """FLOOR_REL of a value (or of each entry of a list of them); None where
    the value is not a number."""
    if isinstance(value, list):
        return [_floor(v) for v in value]
    return FLOOR_REL * abs(value) if _number(value) else None


def _number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def test_same_compares_numbers_to_a_tolerance_and_the_rest_exactly():
    assert not same({"a": [1.0, "x"], "b": True}, {"a": [1.0 + 1e-15, "x"], "b": True})
    assert same({"a": 1.0}, {"a": 1.0 + 1e-9})
    assert same({"a": True}, {"a": 1})
    assert same({"a": 1.0}, {"b": 1.0})
    assert not same({"error_estimate": {"q": 1.0}}, {"error_estimate": {"q": 1 + 1e-4}})
    assert same({"error_estimate": {"q": 1.0}}, {"error_estimate": {"q": 1 + 1e-2}})
    # a curve to its largest magnitude: an entry near zero may move more
    assert not same({"m": [1e4, 1.0]}, {"m": [1e4, 1.0 + 1e-8]})
    assert same({"m": [1e4, 1.0]}, {"m": [1e4, 1.0 + 1e-6]})
    assert same({"m": [True, 1.0]}, {"m": [1, 1.0]})  # not a curve: exactly
    # an estimate that is round-off: to FLOOR_REL of the value it estimates
    est = {"I": 11.0, "error_estimate": {"I": 1.8e-15}}
    assert not same(est, {"I": 11.0, "error_estimate": {"I": 3.6e-15}})
    assert same(est, {"I": 11.0, "error_estimate": {"I": 3.6e-11}})
    # each estimate of a list by itself, not to its list's largest
    assert same(
        {"w": [1.0, 2.0], "error_estimate": {"w": [1e-3, 1e-9]}},
        {"w": [1.0, 2.0], "error_estimate": {"w": [1e-3, 1.1e-9]}},
    )
    assert not same(
        {"w": [1.0, 2.0], "error_estimate": {"w": [0.0, 1e-14]}},
        {"w": [1.0, 2.0], "error_estimate": {"w": [1e-13, 1e-14]}},
    )


def test_every_data_folder_is_captured():
    vehicles = {p.name for p in (ROOT / "data").iterdir() if p.is_dir()}
    captured = {c.split(".")[0] for c in CASES}
    assert captured == vehicles
    every = [c for c in CASES if c.split(".")[1] in ("modes", "stability")]
    assert len(every) == 4 * len(vehicles)
    assert {c.split(".")[1] for c in CASES} == set(COMMANDS)


@pytest.mark.parametrize("case", CASES)
def test_cli_output_unchanged(case, monkeypatch):
    vehicle, command, fmt = case.split(".")
    cmd, *options = COMMANDS[command]
    argv = [cmd, f"data/{vehicle}", *options] + (["--json"] if fmt == "json" else [])
    monkeypatch.chdir(ROOT)
    out, err = io.StringIO(), io.StringIO()
    with (
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(),
    ):
        try:
            rc = main(argv)
        except SystemExit as e:  # argparse and the error policy exit
            rc = e.code
    assert (rc or 0) == int((GOLDEN / f"{case}.rc").read_text())
    want = (GOLDEN / case).read_text()
    if fmt == "json" and want.strip():
        diff = same(json.loads(out.getvalue()), json.loads(want))
        assert not diff, "\n".join(diff)
    else:
        assert out.getvalue() == want
    assert err.getvalue() == (GOLDEN / f"{case}.err").read_text()
