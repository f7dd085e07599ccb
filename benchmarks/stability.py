"""Stability and batch benchmarks of lvlib (called by benchmarks/run.py).

* stability at scale: ``lvlib.assess`` (q_div and the flexible margin) on the
  refined RAM III (``lvlib.model.refine_stations``) at p = 4000 and 100,007
  stations, time and peak memory in fresh subprocesses; agreement of the
  matrix-free path with the dense ones where both run;
* paper-scale calls: ``lvlib.divergence`` against one bare
  ``numpy.linalg.eigvals`` of the full (p-1) x (p-1) trim matrix's size, side
  by side;
* batched design studies: ``lvlib.batch_study`` on 10^5 variants against
  the stacked LAPACK calls it makes, on the very matrices it builds (recorded
  by wrapping numpy.linalg during one extra run), side by side.

Not a test; nothing here is run by pytest.
"""

from __future__ import annotations

import contextlib
import resource
import time
import tracemalloc
from pathlib import Path

import numpy as np

import lvlib
import lvlib.stability.roots as roots
from lvlib import batch_study
from lvlib.model import refine_stations
from lvlib.stability.classical import ClassicalTrim

RAM3_INTERVALS = 31  # station intervals of data/ram3
P_STAB = (4000, 100_007)  # refined RAM III: n = 129 and 3226 subdivisions
P_PAPER = (22, 31, 40)
N_BATCH = 100_000
BATCH_ROUNDS = 5  # interleaved rounds of the batched studies (a few s each)


DATA = Path(__file__).resolve().parent.parent / "data"
REPEAT = 200  # calls per timed sample at paper scale (microseconds each)


def ram3() -> lvlib.Vehicle:
    return lvlib.load_vehicle(DATA / "ram3")


def refined_ram3(p: int) -> lvlib.Vehicle:
    n = (p - 1) // RAM3_INTERVALS
    v = refine_stations(ram3(), n)
    assert v.n_stations == p, (p, v.n_stations)
    return v


def stability_child(p: int, status_kb, reset_hwm) -> dict:
    """In a fresh process: time and peak memory of one assess() at p stations."""
    v = refined_ram3(p)
    reset = reset_hwm()
    rss0 = status_kb("VmRSS")
    t0 = time.perf_counter()
    d, sm = lvlib.assess(v)
    dt = time.perf_counter() - t0
    hwm = status_kb("VmHWM")
    tracemalloc.start()
    lvlib.assess(v)
    traced = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {
        "time": dt,
        "peak_mb": (hwm if reset else resource.getrusage(0).ru_maxrss) / 1024,
        "delta_mb": (hwm - rss0) / 1024,
        "traced_mb": traced / 2**20,
        "q_div": d.q_div,
        "flexible": sm.flexible,
    }


def agreement(log) -> dict:
    """q_div and margin: matrix-free against the dense paths (refined RAM III)."""
    out = {}
    for p in (32, 249, 993):
        v = refined_ram3(p)
        a = ClassicalTrim(v)
        c = a.coefficients(None)
        q = v.dynamic_pressure
        full = a.q_div_dense(c), a.flexible_margin_dense(c, q)
        reduced = a.q_div(c), a.flexible_margin(c, q)
        old = roots.DENSE_MAX
        roots.DENSE_MAX = 0
        try:
            b = ClassicalTrim(v)
            free = b.q_div(c), b.flexible_margin(c, q)
        finally:
            roots.DENSE_MAX = old
        out[p] = {
            "q_div_free_vs_full": abs(free[0] / full[0] - 1),
            "q_div_reduced_vs_full": abs(reduced[0] / full[0] - 1),
            "margin_free_vs_full": abs(free[1] / full[1] - 1),
            "margin_reduced_vs_full": abs(reduced[1] / full[1] - 1),
        }
        log(f"  p = {p}: " + ", ".join(f"{k} {x:.1e}" for k, x in out[p].items()))
    return out


def paper_scale(interleave, log, bench_vehicle) -> dict:
    """divergence() against one bare eigvals of the full formulation's size
    ((p-1) x (p-1)), REPEAT calls per timed sample: ram3 (p = 32) and the
    benchmark vehicle with lift (bench_vehicle(p, aero=True))."""
    out = {}
    rng = np.random.default_rng(0)
    vehicles = [bench_vehicle(22, aero=True), ram3(), bench_vehicle(40, aero=True)]
    for v in vehicles:
        p = v.n_stations
        a = rng.standard_normal((p - 1, p - 1))

        def lv(v=v):
            for _ in range(REPEAT):
                lvlib.divergence(v)

        def bare(a=a):
            for _ in range(REPEAT):
                np.linalg.eigvals(a)

        times = interleave({"lvlib.divergence": lv, "bare eigvals": bare}, 15)
        times = {k: [t / REPEAT for t in ts] for k, ts in times.items()}
        out[v.name] = {"p": p, "times": times, "lifting": int(ClassicalTrim(v).S.size)}
        r = np.median(times["lvlib.divergence"]) / np.median(times["bare eigvals"])
        log(f"  {v.name} (p = {p}): divergence / bare eigvals ({p - 1}) = {r:.2f}")
    return out


@contextlib.contextmanager
def recording():
    """Record the arrays passed to numpy.linalg.eigvalsh / eigvals / inv."""
    rec: dict[str, list[np.ndarray]] = {}
    names = ("eigvalsh", "eigvals", "inv")
    orig = {k: getattr(np.linalg, k) for k in names}

    def wrap(k):
        def f(a, *args, **kw):
            rec.setdefault(k, []).append(np.array(a))
            return orig[k](a, *args, **kw)

        return f

    for k in names:
        setattr(np.linalg, k, wrap(k))
    try:
        yield rec
    finally:
        for k, f in orig.items():
            setattr(np.linalg, k, f)


def batched(interleave, log) -> dict:
    """batch_study on N_BATCH variants against its own stacked LAPACK calls."""
    rng = np.random.default_rng(0)
    ts = lvlib.load_vehicle(DATA / "three_stage")
    r3 = ram3()
    studies = {
        "three_stage, 3 modes": (ts, dict(n_modes=3)),
        "ram3, q_div and margins": (r3, dict(n_modes=0)),
    }
    out = {}
    for label, (v, kw) in studies.items():
        kf = rng.lognormal(0.0, 0.3, (N_BATCH, v.joint_x.size))
        with recording() as rec:
            batch_study(v, kappa_factor=kf, **kw)

        def floor(rec=rec):
            for k, mats in rec.items():
                f = getattr(np.linalg, k)
                for m in mats:
                    f(m)

        cases = {
            "batch_study": lambda v=v, kf=kf, kw=kw: batch_study(
                v, kappa_factor=kf, **kw
            ),
            "stacked LAPACK floor": floor,
        }
        if v is r3:  # the floor: eigvals of the full 31 x 31 matrices
            full = rng.standard_normal((N_BATCH // 10, 31, 31))
            cases["eigvals of N full 31 x 31 matrices"] = lambda f=full: [
                np.linalg.eigvals(f) for _ in range(10)
            ]
        times = interleave(cases, BATCH_ROUNDS, warmup=False)
        shapes = {k: (len(mats), mats[0].shape) for k, mats in rec.items()}
        out[label] = {"times": times, "shapes": shapes}
        r = np.median(times["batch_study"]) / np.median(times["stacked LAPACK floor"])
        log(f"  {label}: N = {N_BATCH}: batch_study / floor = {r:.2f}  {shapes}")
    return out
