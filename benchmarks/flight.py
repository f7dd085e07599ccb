"""Powered flight against the classical problem, side by side (issue 16).

The target: ``lvlib.flight_stability`` on ``data/lar12004_sample`` with all of
its terms, to its default accuracy, within 3 times the classical
``lvlib.divergence`` + ``lvlib.static_margin`` of the same vehicle to the same
accuracy.  Both run in this process, interleaved, several rounds; the ratio of
medians and of minima is printed.

With ``--large``: RAM III refined to p = 96,876 stations, with a thrust of
2e5 N: powered-flight q_div and flexible margin (and all of
``flight_stability``) against the classical ``lvlib.assess`` of the same
vehicle, side by side over the rounds, and the process's peak memory (target:
within 5 times the classical, under 1 GB).  q_div + margin runs five
times per round: as lvlib does it (the divergence pencil factored at the
flight q, ``flight._divergence_pencil``, its roots shift-inverted and the
margin a rank-2 change of its LU, ``flight._margin_gmres``); the same with
SuperLU's COLAMD ordering and default panel (``flight.LU_PANEL_MIN`` and
``flight.LU_STATION_ORDER_MIN`` set to inf: the code before 2026-12-24
10:00 UTC); with the pencil factored at 0 (the margin by GMRES
preconditioned with that LU: the code before 07:00 UTC); with the margin's
own direct solve (LAPACK's banded LU beyond ``flight.BANDED_MIN``
stations); and that with SuperLU for every system (``flight.BANDED_MIN =
inf``, the switch kept for this comparison).  The five margins are printed.

With ``--baseline DIR``: also ``flight_stability`` of the lvlib package in
DIR (a checkout of another commit, e.g. ``git worktree add /tmp/base main``),
imported as ``lvlib_baseline`` from a copy, in the same rounds: before and
after side by side in one run.

    .venv/bin/python benchmarks/flight.py [--rounds 3] [--large] [--baseline DIR]

Not a test; nothing here is run by pytest.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import lvlib


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--large", action="store_true")
    ap.add_argument("--baseline", metavar="DIR", default=None)
    args = ap.parse_args()
    if args.large:
        large(args.rounds)
        return
    path = lvlib.data_path("lar12004_sample")
    dv = lvlib.load_vehicle(path)
    q = dv.dynamic_pressure
    rtol = 1e-6  # flight_stability's default; the classical solvers to the same

    def classical():
        lvlib.divergence(dv, rtol=rtol)
        lvlib.static_margin(dv, q, rtol=rtol)

    def flight():
        lvlib.flight_stability(dv)

    cases = [("classical", classical), ("flight", flight)]
    if args.baseline is not None:
        base = _baseline(args.baseline)
        dvb = base.load_vehicle(path)
        cases.append(("baseline", lambda: base.flight_stability(dvb)))
    times = {name: [] for name, _ in cases}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        for _ in range(args.rounds):
            for name, f in cases:
                t = time.perf_counter()
                f()
                times[name].append(time.perf_counter() - t)
    med = {k: statistics.median(v) for k, v in times.items()}
    low = {k: min(v) for k, v in times.items()}
    print(f"rounds: {args.rounds}")
    for k in times:
        print(f"{k:>10}: median {med[k]:.3f} s, min {low[k]:.3f} s")
    print(
        f"flight / classical: {med['flight'] / med['classical']:.2f} (medians), "
        f"{low['flight'] / low['classical']:.2f} (minima); target <= 3"
    )
    if args.baseline is not None:
        print(
            f"baseline flight / classical: "
            f"{med['baseline'] / med['classical']:.2f} (medians), "
            f"{low['baseline'] / low['classical']:.2f} (minima); flight / "
            f"baseline {med['flight'] / med['baseline']:.2f} (medians), "
            f"{low['flight'] / low['baseline']:.2f} (minima)"
        )


def _baseline(checkout: str):
    """The lvlib package of another checkout, copied into a temporary folder
    as ``lvlib_baseline`` (its imports within the package are relative) and
    imported beside this one."""
    import importlib
    import shutil
    import sys
    import tempfile
    from pathlib import Path

    src = Path(checkout) / "lvlib"
    if not (src / "__init__.py").is_file():
        raise SystemExit(f"--baseline: no lvlib package in {checkout}")
    tmp = Path(tempfile.mkdtemp(prefix="lvlib_baseline_"))
    shutil.copytree(src, tmp / "lvlib_baseline")
    sys.path.insert(0, str(tmp))
    return importlib.import_module("lvlib_baseline")


def large(rounds: int) -> None:
    import math
    import resource

    from lvlib.model import refine_stations
    from lvlib.stability import flight
    from lvlib.stability.roots import smallest_positive
    from lvlib.structure.beam import SparseBeam

    v = refine_stations(lvlib.load_vehicle(lvlib.data_path("ram3")), 3125)
    q = v.dynamic_pressure
    banded_min = flight.BANDED_MIN
    superlu = flight.LU_PANEL_MIN, flight.LU_STATION_ORDER_MIN

    splits = {}

    def pencil_only(name, shared, lu_min=banded_min, shift=True, lu=superlu):
        # what the target counts: q_div and the flexible margin with the terms,
        # as flight_stability does them (shared: the margin from the divergence
        # pencil's LU, at the flight q with ``shift`` (a rank-2 change), else
        # at 0 (GMRES); not shared: by its own direct solve, as before), with
        # perf_counter splits
        def run():
            flight.BANDED_MIN = lu_min
            flight.LU_PANEL_MIN, flight.LU_STATION_ORDER_MIN = lu
            try:
                at = [time.perf_counter()]
                beam = SparseBeam(v)
                T, d, _, _ = flight.resolve_terms(v, thrust=2e5)
                t = flight._Terms(C=v.cna_s, s=None, d=d, T=T, lam=0.0)
                n0, n1 = flight._pencil_parts(beam, t)
                at.append(time.perf_counter())
                if shift:
                    pencil = flight._divergence_pencil(beam, n0, n1, q)
                else:
                    pencil = flight._Equilibrated(n0, n1)
                at.append(time.perf_counter())
                _ = pencil.lu
                at.append(time.perf_counter())
                q_div = flight._roots(n0, n1, smallest_positive, pencil=pencil).value
                at.append(time.perf_counter())
                if shared:
                    out.append(flight._flexible_margin(beam, t, q, pencil, q_div))
                else:
                    out.append(flight._flexible_margin(beam, t, q))
                at.append(time.perf_counter())
                splits.setdefault(name, []).append(
                    [b - a for a, b in zip(at[:-1], at[1:], strict=True)]
                )
            finally:
                flight.BANDED_MIN = banded_min
                flight.LU_PANEL_MIN, flight.LU_STATION_ORDER_MIN = superlu

        return run

    out = []
    cases = (
        ("classical assess", lambda: lvlib.assess(v)),
        ("flight q_div + margin", pencil_only("LU at q", True)),
        (
            "  COLAMD, default panel",
            pencil_only("COLAMD", True, lu=(math.inf, math.inf)),
        ),
        ("  LU at 0, GMRES margin", pencil_only("LU at 0", True, shift=False)),
        ("  direct margin (banded)", pencil_only("banded", False, shift=False)),
        (
            "  direct, SuperLU only",
            pencil_only("SuperLU", False, math.inf, shift=False),
        ),
        ("flight_stability (all)", lambda: lvlib.flight_stability(v, thrust=2e5)),
    )
    t = {name: [] for name, _ in cases}
    for _ in range(rounds):
        for name, f in cases:
            t0 = time.perf_counter()
            f()
            t[name].append(time.perf_counter() - t0)
    med = {k: statistics.median(x) for k, x in t.items()}
    for name in t:
        print(f"{name:>24}: median {med[name]:.2f} s, min {min(t[name]):.2f} s")
    for name, rows in splits.items():
        m = [statistics.median(x) for x in zip(*rows, strict=True)]
        print(
            f"{name:>24}: medians of SparseBeam + assembly {m[0]:.3f} s, "
            f"equilibration (+ LU of N(q)) {m[1]:.3f}, LU {m[2]:.3f}, roots "
            f"{m[3]:.3f}, margin {m[4]:.3f}"
        )
    c = med["classical assess"]
    m = out[:5]
    print(
        f"flexible margin: {m[0]!r} (LU at q, rank 2), {m[1]!r} (the same, COLAMD "
        f"and SuperLU's default panel), {m[2]!r} (LU at 0, GMRES), {m[3]!r} "
        f"(banded), {m[4]!r} (SuperLU): "
        + ", ".join(f"{abs(x / m[3] - 1):.1e}" for x in (m[0], m[1], m[2], m[4]))
        + " from the banded"
    )
    print(
        f"p = {v.n_stations}, {rounds} rounds, ratios of medians: q_div + margin "
        f"/ classical {med['flight q_div + margin'] / c:.1f} (COLAMD, default "
        f"panel {med['  COLAMD, default panel'] / c:.1f}, LU at 0 "
        f"{med['  LU at 0, GMRES margin'] / c:.1f}, direct margin "
        f"{med['  direct margin (banded)'] / c:.1f}, SuperLU only "
        f"{med['  direct, SuperLU only'] / c:.1f}), everything / classical "
        f"{med['flight_stability (all)'] / c:.1f} (target <= 5); peak RSS "
        f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB "
        "(target < 1 GB)"
    )


if __name__ == "__main__":
    main()
