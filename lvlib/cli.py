"""Command line: ``lvlib modes DIR``, ``lvlib stability DIR`` and
``lvlib report ROCKET.ork|DIR``.

Bad input (vehicle data, arguments) prints one line on stderr and exits with
status 2; no traceback.  A failure of the numerics on the given vehicle
(singular or non-finite matrices, no convergence, out of memory, a result that
is not finite) is one line naming the vehicle folder, status 2.  Anything else
is a bug: one line ``lvlib: internal error: ...``, status 1.  Warnings that say
a result is not trustworthy (``UserWarning`` subclasses, SciPy's
``LinAlgWarning``) are printed as one line each, ``lvlib: warning: ...``, after
a successful run; other warnings (numpy's floating-point RuntimeWarnings) are
never printed (a non-finite result is an error instead).

Options that take a number accept negative values written as the next
argument (``--q -1e3``): argparse would take ``-1e3`` for an option, so such a
pair is rewritten to the documented ``--q=-1e3`` form before parsing.

Output that cannot be written is handled like a Unix tool: a closed pipe
(``lvlib modes DIR | head -c1``) ends quietly with status 141, and characters
the terminal's encoding lacks are printed as backslash escapes.

Threads: the command runs its linear algebra on one BLAS thread
(:data:`CLI_BLAS_THREADS`) unless ``OPENBLAS_NUM_THREADS`` or
``OMP_NUM_THREADS`` is set, which it then leaves to OpenBLAS.  Its matrices
are small to moderate (dense blocks of typically a few hundred rows, sparse LU
factors and matrix-free products beyond), where OpenBLAS's threads gain little
and, on a shared machine, compete with every other process:
``lvlib stability data/lar12004_sample --no-joints`` took 2.8 s of CPU on one
thread and 9.9 s on two (2 cores, load average 1.8).  numpy is imported
before any code of the command runs (``lvlib``'s ``__init__``), so the
environment variables cannot be set from here; the thread count is set at
run time in every OpenBLAS loaded (numpy's and SciPy's), and restored when
:func:`main` returns.  Elsewhere (another BLAS, no ``/proc``) nothing is
changed.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import math
import os
import re
import sys
import warnings
from collections.abc import Sequence

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from . import __version__, report
from .errors import VehicleDataError
from .io import load_vehicle
from .model import DistributedVehicle, Vehicle, beam_variant, point_joints
from .stability.evaluate import evaluate
from .stability.flight import AXIAL_MODELS
from .structure import free_free_modes, modes_under_thrust

#: BLAS threads of the command line (see the module docstring).
CLI_BLAS_THREADS = 1
#: Environment variables that, when set, leave the thread count to OpenBLAS.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")
_NO_SHEAR = (
    "leave out the shear deformation (the file's kga column): the Euler-Bernoulli beam"
)
_POINT_JOINTS = (
    "read a joint that joints.csv spreads over a segment (x_aft, x_fwd) as a "
    "point joint at the segment's middle"
)

EXIT_BAD_INPUT = 2
EXIT_INTERNAL_ERROR = 1
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for `... | head`
_MAX_MESSAGE = 1000  # characters in the one line of a message

# The numerics cannot deliver on this vehicle: a clear line naming its folder.
_SOLVER_ERRORS = (
    ValueError,
    ArithmeticError,  # FloatingPointError, OverflowError, ZeroDivisionError
    np.linalg.LinAlgError,
    scipy.sparse.linalg.ArpackError,
    RuntimeError,
    MemoryError,
)
# Warnings shown to the user (one line each); others (numpy internals) are not.
_SHOWN_WARNINGS = (UserWarning, scipy.linalg.LinAlgWarning)


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not argparse's usage dump
        raise _UsageError(f"lvlib: error: {message} (see {self.prog} --help)")

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # a negative number in exponent form (-1e-3) is a value, not an option,
        # also after an option of two values (--lift-multiplier-range); lvlib
        # has no option that looks like a number
        self._negative_number_matcher = _NEGATIVE_NUMBER


def _positive_int(s: str) -> int:
    try:
        n = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {s!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1: {n}")
    return n


def _number(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {s!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"not a finite number: {s!r}")
    return v


def _modes(v: Vehicle, args: argparse.Namespace) -> str:
    # a lumped vehicle has p - 2 elastic modes; a distributed one is solved on
    # meshes of at least 30 stations, whatever its number of table rows
    default = min(3, v.n_stations - 2) if isinstance(v, Vehicle) else 3
    if args.thrust is not None:  # the follower-force problem (never the file's)
        if args.thrust < 0:
            raise ValueError(f"--thrust must be >= 0 N (got {args.thrust:g})")
        mt = modes_under_thrust(v, args.thrust, args.modes or default)
        if args.json:
            return report.thrust_modes_json(v, mt)
        return report.thrust_modes_text(v, mt)
    md = free_free_modes(v, args.modes or default)
    return report.modes_json(v, md) if args.json else report.modes_text(v, md)


def _axial_model(args: argparse.Namespace) -> None:
    """``args.model`` from ``--model`` or ``--lar12004`` (argparse refuses
    both); the default pull-up."""
    if args.lar12004:
        args.model = "lar12004"
    elif args.model is None:
        args.model = "pull-up"


def _flight_flags(args: argparse.Namespace) -> bool:
    """True when a flag of the extended model was given."""
    return (
        args.thrust is not None
        or args.no_drag
        or args.no_crossflow
        or args.speed is not None
        or args.no_body_moment
        or args.no_joints
        or args.lift_multiplier_range is not None
        or args.model != "pull-up"
    )


def _stability(v: Vehicle, args: argparse.Namespace) -> str:
    if args.q is not None and args.q < 0:
        raise ValueError(f"--q must be >= 0 Pa (got {args.q})")
    if args.speed is not None and not args.speed > 0:
        raise ValueError(f"--speed must be > 0 m/s (got {args.speed})")
    q = args.q if args.q is not None else v.dynamic_pressure
    rep = evaluate(
        v,
        q=q,
        cna_s0=args.cna_s0,
        thrust=args.thrust,
        drag=not args.no_drag,
        crossflow=False if args.no_crossflow else None,
        body_moment=False if args.no_body_moment else None,
        joints=not args.no_joints,
        speed=args.speed,
        lift_multiplier_range=args.lift_multiplier_range,
        model=args.model,
    )
    if args.json:
        return report.stability_json(v, rep, q)
    return report.stability_text(v, rep, q, flight_flags=_flight_flags(args))


def _progress(i: int, n: int) -> None:
    """Progress of ``lvlib report`` on stderr: a line per quarter of the times
    (one updated line on a terminal)."""
    tty = getattr(sys.stderr, "isatty", lambda: False)()
    if tty:
        end = "\n" if i == n else ""
        try:
            sys.stderr.write(f"\rlvlib: report: time {i} of {n}{end}")
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
    elif i == n or i % max(1, n // 4) == 0:
        _say(f"lvlib: report: time {i} of {n}")


def _report(args: argparse.Namespace) -> str:
    from . import rocket_report  # matplotlib only when a page is drawn

    page = not args.json or args.output is not None
    summary, html = rocket_report.build_report(
        args.vehicle,
        n_times=args.times,
        n_stations=args.stations,
        progress=_progress,
        html_page=page,
        simulation=(
            int(args.simulation)
            if args.simulation is not None and args.simulation.isdigit()
            else args.simulation
        ),
    )
    written = None
    if html is not None:
        out = args.output
        if out is None:
            from pathlib import Path

            stem = Path(args.vehicle).resolve().name.removesuffix(".ork") or "vehicle"
            out = f"{stem}-report.html"
        try:
            with open(out, "w", encoding="utf-8") as f:
                f.write(html)
        except OSError as e:
            raise VehicleDataError(
                f"{out}: cannot write the report ({e.strerror})"
            ) from None
        written = out
    if args.json:
        return rocket_report.summary_json(summary)
    return f"lvlib: wrote {written}"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``lvlib`` command."""
    parser = _Parser(
        prog="lvlib",
        description="Free-free vibration and static aeroelastic stability of "
        "launch vehicles (discrete-mass influence-coefficient method).",
    )
    parser.add_argument("--version", action="version", version=f"lvlib {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pm = sub.add_parser("modes", help="natural frequencies and mode shapes")
    pm.add_argument("vehicle", metavar="DIR", help="vehicle folder")
    pm.add_argument(
        "--modes",
        type=_positive_int,
        default=None,
        metavar="N",
        help="number of elastic modes (default 3, or p-2 if fewer)",
    )
    pm.add_argument(
        "--thrust",
        type=_number,
        default=None,
        metavar="N",
        help="modes under a tail thrust T [N] >= 0 along the tail's axis (the "
        "follower-force problem; complex frequencies past its flutter load are "
        "printed as such); without it modes ignores the file's [flight] "
        "thrust, which only 'stability' uses",
    )
    pm.add_argument("--point-joints", action="store_true", help=_POINT_JOINTS)
    pm.add_argument("--no-shear", action="store_true", help=_NO_SHEAR)
    pm.add_argument(
        "--no-rotary-inertia",
        action="store_true",
        help="leave out the pitch inertia of the sections (the file's "
        "pitch_inertia or rotary_inertia column)",
    )
    pm.add_argument("--json", action="store_true", help="print one JSON object")
    pm.set_defaults(run=_modes)
    ps = sub.add_parser("stability", help="divergence and static margins")
    ps.add_argument("vehicle", metavar="DIR", help="vehicle folder")
    ps.add_argument(
        "--cna-s0",
        type=_number,
        default=None,
        metavar="C",
        help="tail-panel C_N_alpha S_0 [m^2/rad] (default: the file's)",
    )
    ps.add_argument(
        "--q",
        type=_number,
        default=None,
        metavar="PA",
        help="flight dynamic pressure [Pa] (default: the file's [flight])",
    )
    ps.add_argument(
        "--thrust",
        type=_number,
        default=None,
        metavar="N",
        help="thrust at the tail [N] (default: the file's; 0 switches it off)",
    )
    ps.add_argument(
        "--no-drag", action="store_true", help="leave out the axial drag loads"
    )
    ps.add_argument(
        "--no-crossflow",
        action="store_true",
        help="leave out the pitch-rate crossflow of the pull-up",
    )
    ps.add_argument(
        "--speed",
        type=_number,
        default=None,
        metavar="M_PER_S",
        help="flight speed U [m/s] for the crossflow (default: the file's)",
    )
    ps.add_argument(
        "--no-body-moment",
        action="store_true",
        help="leave out the distributed aerodynamic couple s",
    )
    ps.add_argument("--no-joints", action="store_true", help="make every joint rigid")
    ps.add_argument("--point-joints", action="store_true", help=_POINT_JOINTS)
    ps.add_argument("--no-shear", action="store_true", help=_NO_SHEAR)
    ps.add_argument(
        "--lift-multiplier-range",
        type=_number,
        nargs=2,
        default=None,
        metavar=("XMIN", "XMAX"),
        help="x range [m] of the stations whose lift K1 multiplies "
        "(default: the tail panel, station 0)",
    )
    # --model and --lar12004 exclude each other: giving both is one line,
    # exit 2 (not the last one silently winning); _axial_model resolves them
    axial = ps.add_mutually_exclusive_group()
    axial.add_argument(
        "--model",
        choices=AXIAL_MODELS,
        default=None,
        help="where the axial loads point in the pull-up (with the crossflow): "
        "pull-up (derived, the default), lar12004 (NASA's program), cg (all "
        "along the centre of gravity's velocity)",
    )
    axial.add_argument(
        "--lar12004",
        action="store_true",
        help="NASA LAR-12004's equations (the same as --model lar12004; not "
        "with --model)",
    )
    ps.add_argument("--json", action="store_true", help="print one JSON object")
    ps.set_defaults(run=_stability)
    pr = sub.add_parser(
        "report",
        help="one HTML page: properties, modes and stability along the flight",
    )
    pr.add_argument(
        "vehicle", metavar="ROCKET.ork|DIR", help="OpenRocket file or vehicle folder"
    )
    pr.add_argument(
        "--output",
        "-o",
        default=None,
        metavar="FILE",
        help="HTML file to write (default NAME-report.html here; with --json "
        "only when given)",
    )
    # None: not given (an option that means nothing for the input is an
    # error, never silently ignored; build_report applies the defaults)
    pr.add_argument(
        "--times",
        type=_positive_int,
        default=None,
        metavar="N",
        help="times evaluated from launch to apogee (default 40; an .ork with "
        "a stored simulation only)",
    )
    pr.add_argument(
        "--stations",
        type=_positive_int,
        default=None,
        metavar="N",
        help="stations of the lumped mesh at each time (default 120; not for "
        "a lumped vehicle folder, whose stations are the model)",
    )
    pr.add_argument(
        "--simulation",
        default=None,
        metavar="NAME|N",
        help="stored simulation of an .ork, by name or by 0-based index (0 is "
        "the first, the default)",
    )
    pr.add_argument(
        "--json", action="store_true", help="print one JSON object (see the README)"
    )
    pr.set_defaults(run=None)
    return parser


class _NotFinite(Exception):
    pass


def _reject_constant(name: str) -> float:
    raise _NotFinite(name)


_NON_FINITE_TEXT = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf)(?![A-Za-z_])")


def _check_finite(out: str, vehicle: Vehicle, as_json: bool) -> None:
    """Refuse output holding NaN or infinity (never invalid JSON, never "nan m")."""
    if as_json:
        try:
            json.loads(out, parse_constant=_reject_constant)
        except _NotFinite:
            pass
        else:
            return
    elif not _NON_FINITE_TEXT.search(out.replace(vehicle.name, "")):
        return
    raise FloatingPointError(
        "a result is not finite (NaN or infinity): the input is beyond what "
        "double precision can compute"
    )


def _value_options(parser: argparse.ArgumentParser) -> list[str]:
    """Long option strings, in the parser and its subparsers, that take a value."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                found += _value_options(sub)
        elif action.nargs in (None, 1):
            found += [o for o in action.option_strings if o.startswith("--")]
    return found


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _join_negative_values(
    parser: argparse.ArgumentParser, argv: Sequence[str]
) -> list[str]:
    """Rewrite ``--opt -1e-3`` as ``--opt=-1e-3`` for options taking a value.

    argparse takes a token starting with ``-`` for an option unless it looks
    like a simple negative number (``-1``, ``-.5``), so ``--q -1e3`` would be
    "expected one argument".  The ``--opt=value`` form is argparse's own
    documented syntax for such values.  Options may be abbreviated as
    argparse allows; nothing after ``--`` is touched.
    """
    options = _value_options(parser)
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            return out + list(argv[i:])
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if (
            tok.startswith("--")
            and "=" not in tok
            and any(o.startswith(tok) for o in options)
            and nxt is not None
            and nxt.startswith("-")
            and _is_number(nxt)
        ):
            out.append(f"{tok}={nxt}")
            i += 2
        else:
            out.append(tok)
            i += 1
    return out


def _one_line(msg: str) -> str:
    """Whitespace (any line break included) collapsed, length capped."""
    msg = " ".join(msg.split())
    return msg if len(msg) <= _MAX_MESSAGE else msg[: _MAX_MESSAGE - 3] + "..."


def _write(stream, text: str) -> None:
    """Write a line; characters the stream cannot encode become escapes."""
    enc = getattr(stream, "encoding", None) or "utf-8"
    try:
        text = text.encode(enc, "backslashreplace").decode(enc)
    except LookupError:
        text = text.encode("ascii", "backslashreplace").decode("ascii")
    stream.write(text + "\n")
    stream.flush()


def _silence_stdout() -> None:
    """After a broken pipe: point stdout at devnull so exit does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # not a real file (e.g. captured in tests)
        pass


def _say(msg: str) -> None:
    """One line on stderr (never raising: stderr may be closed too)."""
    try:
        _write(sys.stderr, _one_line(msg))
    except (BrokenPipeError, ValueError):
        pass


def _fail(msg: str, status: int = EXIT_BAD_INPUT) -> int:
    _say(msg)
    return status


def _named(folder: str | None, e: BaseException) -> str:
    """The message of a solver error, naming the vehicle folder once."""
    msg = str(e)
    if isinstance(e, MemoryError):
        msg = "out of memory: the problem is too large for this machine"
    msg = msg or type(e).__name__
    return msg if folder is None or str(folder) in msg else f"{folder}: {msg}"


def _openblas() -> list[tuple[str, object, object]]:
    """(path, set_num_threads, get_num_threads) of every OpenBLAS loaded in
    this process (numpy's and SciPy's wheels each bundle one), found in
    /proc/self/maps; empty where there is none or no /proc."""
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as f:
            paths = sorted(
                {
                    line.split()[-1]
                    for line in f
                    if "openblas" in line.lower() and ".so" in line.split()[-1]
                }
            )
    except OSError:
        return []
    found = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)  # already loaded: the same handle
        except OSError:
            continue
        for prefix in ("scipy_openblas", "openblas"):
            for suffix in ("64_", ""):
                set_ = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                if set_ is not None and get is not None:
                    set_.argtypes, get.restype = [ctypes.c_int], ctypes.c_int
                    found.append((path, set_, get))
                    break
            else:
                continue
            break
    return found


def blas_threads() -> dict[str, int]:
    """Threads of every OpenBLAS loaded in this process, by library path.

    Returns
    -------
    dict of str to int
        Library path -> its thread count; empty when no OpenBLAS is found.
    """
    return {path: int(get()) for path, _, get in _openblas()}


def _set_blas_threads(n: int | dict[str, int]) -> None:
    for path, set_, _ in _openblas():
        k = n.get(path) if isinstance(n, dict) else n
        if k:
            set_(int(k))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    BLAS runs on :data:`CLI_BLAS_THREADS` thread(s) while the command runs,
    unless ``OPENBLAS_NUM_THREADS`` or ``OMP_NUM_THREADS`` is set.
    """
    if any(os.environ.get(k) for k in THREAD_VARIABLES):
        return _main(argv)
    before = blas_threads()
    _set_blas_threads(CLI_BLAS_THREADS)
    try:
        return _main(argv)
    finally:
        _set_blas_threads(before)


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    folder = None
    # Warnings are recorded, not printed: numpy's error state is left alone, so
    # a solver that turns floating-point warnings into errors still can.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        try:
            args = parser.parse_args(_join_negative_values(parser, argv))
            folder = args.vehicle
            if args.command == "stability":
                _axial_model(args)
            if args.command == "report":
                out = _report(args)
            else:
                vehicle = load_vehicle(args.vehicle)
                if getattr(args, "point_joints", False) and isinstance(
                    vehicle, DistributedVehicle
                ):
                    vehicle = point_joints(vehicle)
                vehicle = beam_variant(
                    vehicle,
                    shear=not getattr(args, "no_shear", False),
                    rotary_inertia=not getattr(args, "no_rotary_inertia", False),
                )
                out = args.run(vehicle, args)
                _check_finite(out, vehicle, getattr(args, "json", False))
        except _UsageError as e:
            return _fail(str(e))
        except VehicleDataError as e:
            return _fail(f"lvlib: error: {e}")
        except _SOLVER_ERRORS as e:
            return _fail(f"lvlib: error: {_named(folder, e)}")
        except KeyboardInterrupt:
            return _fail("lvlib: interrupted", 130)
        except Exception as e:  # a bug: still one line, never a traceback
            return _fail(
                f"lvlib: internal error: {type(e).__name__}: {e}", EXIT_INTERNAL_ERROR
            )
    shown = dict.fromkeys(
        _one_line(str(w.message))
        for w in caught
        if issubclass(w.category, _SHOWN_WARNINGS)
    )
    for msg in shown:
        _say(f"lvlib: warning: {msg}")
    try:
        _write(sys.stdout, out)
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
