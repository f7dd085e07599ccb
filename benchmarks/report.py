"""``lvlib report`` at scale (issue 19): a large .ork, a 1,000-point flight,
100 evaluated times.

The design (written by tests/ork_writer.py into a temporary folder): a nose
cone and eight body tubes joined by couplers, each tube holding 40 inner
components (centering rings, bulkheads, mass components), a motor mount with
its motor and three fins at the tail: about 340 components.  Its stored
flight has 1,001 points.  Timed, side by side in this process:

* ``read_ork`` of the file;
* ``along_flight`` on 100 times (lumped mesh of 120 stations, the default of
  ``lvlib report``), and the whole ``build_report`` (the HTML page with its
  figures);
* one ``evaluate()`` + ``modes_under_thrust`` at one time on the same mesh,
  the unit the ratio is given in (what one time of the grid costs at least),
  and the same on the mesh of ``DistributedVehicle.lumped`` (every breakpoint
  of the tables a station: about 750 here), which ``along_flight`` avoids
  (:func:`lvlib.model.lumped_uniform`).

The issue's target: reading plus evaluating on 100 times under 10 s on the
2-core machine.  BLAS threads matter a great deal for the small dense
matrices here (on a shared 2-core machine a multithreaded OpenBLAS was about
40 times slower per eigenproblem than one thread, in this session): the
script prints ``OPENBLAS_NUM_THREADS``; run it both ways to see.

    .venv/bin/python benchmarks/report.py [--rounds 1]
    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/report.py

Not a test; nothing here is run by pytest.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import ork_writer as w  # noqa: E402

from lvlib.io.ork import read_ork, to_distributed  # noqa: E402
from lvlib.model import lumped_uniform  # noqa: E402
from lvlib.rocket_report import build_report  # noqa: E402
from lvlib.stability.evaluate import evaluate  # noqa: E402
from lvlib.structure import modes_under_thrust  # noqa: E402
from lvlib.trajectory import along_flight  # noqa: E402

R, TW = 0.0545, 0.0015


def big_design(path: Path, n_tubes: int = 8, per_tube: int = 40) -> Path:
    """Write the benchmark's design and flight; return the file."""
    tubes = []
    L = 0.5
    for k in range(n_tubes):
        kids = []
        for j in range(per_tube):
            pos = ("top", 0.02 + j * (L - 0.04) / per_tube)
            if j % 4 == 0:
                kids.append(w.centeringring(0.004, R - TW, 0.02, position=pos))
            elif j % 4 == 1:
                kids.append(w.bulkhead(0.003, R - TW, position=pos))
            else:
                kids.append(w.masscomponent(0.005 + 0.001 * j, 0.01, position=pos))
        if k < n_tubes - 1:
            kids.append(w.coupler(0.1, R - TW, TW, position=("bottom", 0.05)))
        else:
            kids.append(
                w.innertube(
                    0.3,
                    0.0195,
                    0.001,
                    position=("bottom", 0.0),
                    motors=[("cfg-1", "J350", 0.038, 0.25)],
                )
            )
            kids.append(w.trapezoid_fins(3, 0.15, 0.07, 0.11, 0.08, 0.004))
        tubes.append(w.bodytube(L, R, TW, name=f"Tube {k}", children=kids))
    nose = w.nosecone(0.45, R, 0.002, shape="ogive")
    t = np.linspace(0.0, 20.0, 1001)
    burn = t < 2.0
    vz = np.where(burn, 120.0 * t, 240.0 - 11.5 * (t - 2.0))
    alt = np.concatenate([[0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * np.diff(t))])
    cols = {
        "Time": t,
        "Altitude": alt,
        "Total velocity": np.abs(vz),
        "Mach number": np.abs(vz) / 340.0,
        "Air density": 1.225 * np.exp(-alt / 8500.0),
        "Thrust": np.where(burn, 350.0, 0.0),
        "Motor mass": np.where(burn, 0.6 - 0.15 * t, 0.3),
    }
    xml = w.document(
        w.rocket(w.stage(nose, *tubes)), [w.simulation("Benchmark flight", cols)]
    )
    return w.write_ork(path, xml)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--times", type=int, default=100)
    ap.add_argument("--stations", type=int, default=120)
    args = ap.parse_args()
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "(unset)")
    print(f"OPENBLAS_NUM_THREADS={threads}, {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as d:
        path = big_design(Path(d) / "big.ork")
        r = read_ork(path)
        fl = r.flight()
        print(
            f"design: {len(r.components)} components, {len(r.joints)} joints, "
            f"flight of {fl.time.size} points, file {path.stat().st_size} bytes"
        )
        dv = to_distributed(r, time=1.0)
        v = lumped_uniform(dv, args.stations)
        vb = dv.lumped(args.stations)

        def one(v=v):
            evaluate(v, q=v.dynamic_pressure, thrust=v.thrust)
            modes_under_thrust(v, v.thrust, 3)

        cases = {
            "read_ork": lambda: read_ork(path),
            "one time (evaluate + modes)": one,
            f"one time, {vb.n_stations} breakpoint stations": lambda: one(vb),
            f"along_flight ({args.times} times)": lambda: along_flight(
                r, n_times=args.times, n_stations=args.stations
            ),
            f"build_report ({args.times} times, HTML)": lambda: build_report(
                path, n_times=args.times, n_stations=args.stations
            ),
        }
        times = {k: [] for k in cases}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for _ in range(args.rounds):
                for k, f in cases.items():
                    t0 = time.perf_counter()
                    f()
                    times[k].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    unit = med["one time (evaluate + modes)"]
    print(
        f"stations of the lumped mesh: {v.n_stations} (uniform; "
        f"DistributedVehicle.lumped would use {vb.n_stations}: every breakpoint)"
    )
    for k, m in med.items():
        print(f"{k:>36}: {m:7.3f} s  = {m / unit:7.1f} x one time")
    total = med["read_ork"] + med[f"along_flight ({args.times} times)"]
    print(f"read + {args.times} times: {total:.2f} s (target < 10 s)")


if __name__ == "__main__":
    main()
