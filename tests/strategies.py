"""Random valid vehicles for property-based tests (hypothesis) and seeded checks,
reading which modes an AccuracyWarning names, and the refined RAM III with drag
of the large powered-flight tests."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

import lvlib
from lvlib import Vehicle
from lvlib.model import refine_stations


def random_vehicle(
    rng: np.random.Generator,
    p: int | None = None,
    interpolation: str | None = None,
    n_joints: int | None = None,
    aero: bool = True,
    x0: float = 0.0,
) -> Vehicle:
    """A random but physically sensible vehicle (lengths ~10 m, EI ~1e6-1e7).

    Joints sit at random positions, one of them exactly at a station when
    there are two or more, so the 'station at a joint belongs aft' rule is
    exercised.  With ``aero`` the tail panel carries most of the lift, so the
    rigid vehicle is statically stable.
    """
    p = int(rng.integers(4, 16)) if p is None else p
    interpolation = interpolation or str(rng.choice(["step", "linear"]))
    n_joints = int(rng.integers(0, 4)) if n_joints is None else n_joints
    L = rng.uniform(5.0, 15.0)
    gaps = rng.uniform(0.3, 1.0, p - 1)
    x = x0 + np.concatenate([[0.0], np.cumsum(gaps)]) * L / gaps.sum()
    mass = rng.uniform(20.0, 200.0, p)
    k = int(rng.integers(1, 6))
    ei_x = np.sort(rng.uniform(x[0], x[-1], k))
    ei_x[0] = x[0]
    if interpolation == "linear":
        ei_x = np.append(ei_x, x[-1])
        if k >= 3:  # a jump: two rows at one x
            ei_x = np.insert(ei_x, 2, ei_x[2])
    ei = rng.uniform(1e6, 1e7, ei_x.size)
    jx = rng.uniform(x[0], x[-1], n_joints)
    if n_joints >= 2:
        jx[1] = x[int(rng.integers(1, p - 1))]
    kappa = rng.uniform(1e-8, 1e-6, n_joints)
    cna = None
    if aero:
        cna = np.zeros(p)
        cna[0] = rng.uniform(1.0, 3.0)
        cna[-1] = rng.uniform(0.1, 0.5)  # nose
        mid = rng.integers(1, p - 1, 2)
        cna[mid] += rng.uniform(-0.1, 0.3, 2)  # flare / boattail
    return Vehicle(
        "random",
        x,
        mass,
        ei_x,
        ei,
        interpolation,
        joint_x=jx,
        joint_kappa=kappa,
        cna_s=cna,
    )


@st.composite
def vehicles(draw, aero: bool = True) -> Vehicle:
    """Hypothesis strategy: a random vehicle from a drawn seed and shape."""
    seed = draw(st.integers(0, 2**32 - 1))
    p = draw(st.integers(4, 14))
    interp = draw(st.sampled_from(["step", "linear"]))
    nj = draw(st.integers(0, 3))
    return random_vehicle(np.random.default_rng(seed), p, interp, nj, aero=aero)


def flagged_modes(record) -> set[int]:
    """0-based modes named by the AccuracyWarnings in ``record`` (a list from
    ``warnings.catch_warnings(record=True)``); the sparse path's residual-check
    fallback names none."""
    from lvlib import AccuracyWarning

    out = set()
    for w in record:
        if "residual check" in str(w.message):
            continue  # the sparse path fell back to the dense one, checked too
        if issubclass(w.category, AccuracyWarning) and "modes " in str(w.message):
            text = str(w.message).split("modes ")[1].split(" of")[0]
            if " to " in text:
                a, b = (int(t) for t in text.split(" to "))
                out |= set(range(a - 1, b))
            else:
                out |= {int(t) - 1 for t in text.split(", ")}
    return out


# -- distributed tables (issue 20) ------------------------------------------------

#: How a joint sits relative to the nearest table row, as a fraction of the
#: length: exactly at it, "near" (inside the split 2e-10 L the lumped meshes
#: cannot resolve: refused, naming joints.csv), or resolvable.
JOINT_OFFSETS = (0.0, 3e-13, 1e-11, 1.5e-10, 3e-10, 1e-8, 1e-5, 1e-2)


@st.composite
def distributed_tables(draw, max_rows: int = 3000, small: int = 60) -> dict:
    """Hypothesis strategy: the columns of a distributed vehicle's
    properties.csv and joints.csv, in SI, as a dict of arrays.

    Row counts run from 2 to ``max_rows``; most examples are small (at most
    ``small`` rows; hypothesis also shrinks towards few rows), a few large.
    Rows are irregularly spaced over about 1 to 20 m with steps (a repeated x,
    the two sides of a step, never three rows at one x), mass per length
    > 0 (a pointed nose: 0 at the last row, sometimes), EI over up to 3
    decades, a lift per length with most of it near the tail, and 0 to 3
    joints at, near or away from rows (:data:`JOINT_OFFSETS`).

    Keys: ``x``, ``mass_per_length``, ``ei``, ``dcna_s_dx`` (arrays, one per
    row), ``joint_x``, ``joint_kappa`` and ``joint_offset`` (the drawn offset
    of each joint from its row, over the length).
    """
    k = draw(st.one_of(st.integers(2, small), st.integers(2, max_rows)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    length = float(rng.uniform(1.0, 20.0))
    n_steps = draw(st.integers(0, min(3, max(0, k - 2) // 2)))
    distinct = k - n_steps
    gaps = rng.uniform(0.2, 1.0, distinct - 1)
    x = np.concatenate([[0.0], np.cumsum(gaps)]) * length / gaps.sum()
    x[-1] = length
    # steps: repeat interior rows (each at most once, so never three at one x)
    if n_steps and distinct > 2:
        where = rng.choice(
            np.arange(1, distinct - 1), size=min(n_steps, distinct - 2), replace=False
        )
        x = np.sort(np.concatenate([x, x[where]]))
    k = x.size
    mu = rng.uniform(20.0, 400.0, k)
    if k > 2 and draw(st.booleans()):
        mu[-1] = 0.0  # a pointed nose
    ei = 10.0 ** rng.uniform(6.0, 9.0, k) if draw(st.booleans()) else np.full(k, 1e7)
    c = np.where(x <= 0.1 * length, 1.0, 0.01) * rng.uniform(0.5, 1.5, k)
    nj = draw(st.integers(0, 3)) if k >= 3 else 0
    rows = rng.integers(1, k - 1, nj) if nj else np.zeros(0, int)
    offsets = np.array([draw(st.sampled_from(JOINT_OFFSETS)) for _ in range(nj)])
    sign = rng.choice([-1.0, 1.0], nj)
    jx = x[rows] + sign * offsets * length if nj else np.zeros(0)
    jx = np.clip(jx, 0.0, length)
    return dict(
        x=x,
        mass_per_length=mu,
        ei=ei,
        dcna_s_dx=c,
        joint_x=jx,
        joint_kappa=rng.uniform(1e-9, 1e-7, nj),
        joint_offset=offsets,
    )


def write_distributed(folder, table: dict, flight: str = "") -> None:
    """Write a :func:`distributed_tables` example as a vehicle folder (SI
    headers, every number as repr so it reads back exactly)."""
    from pathlib import Path

    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    cols = ("x", "mass_per_length", "ei", "dcna_s_dx")
    lines = ["x_m,mass_per_length_kg_per_m,ei_Nm2,dcna_s_dx_m2_per_m"]
    lines += [
        ",".join(repr(float(table[c][i])) for c in cols) for i in range(table["x"].size)
    ]
    (d / "properties.csv").write_text("\n".join(lines) + "\n")
    if table["joint_x"].size:
        jl = ["x_m,kappa_rad_per_Nm"]
        jl += [
            f"{a!r},{b!r}"
            for a, b in zip(
                table["joint_x"].tolist(), table["joint_kappa"].tolist(), strict=True
            )
        ]
        (d / "joints.csv").write_text("\n".join(jl) + "\n")
    (d / "vehicle.toml").write_text(
        'name = "fuzz"\n[source]\nkind = "verification"\n[model]\n'
        'kind = "distributed"\n' + flight
    )


# -- powered-flight command lines (issue 20) ---------------------------------------

#: Numbers for the command's numeric options: ordinary, zero, negative,
#: tiny, huge and exponent-form values.
_NUMBERS = st.one_of(
    st.floats(-1e6, 1e7, allow_nan=False),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-3, 1e-3, 1e200, -1e200, 5e-324, 1.7e308]),
)


@st.composite
def stability_flags(draw, cna_s0: bool = True) -> list[str]:
    """Hypothesis strategy: the options of one ``lvlib stability`` call, any
    combination of --thrust, --no-drag, --no-crossflow, --speed,
    --no-body-moment, --no-joints, --q, --cna-s0, --lift-multiplier-range
    and --json, with values from ordinary to absurd (a negative thrust,
    zero or huge speeds and q, a reversed or empty multiplier range), each
    written as a separate argument or in the ``--opt=value`` form (without
    --cna-s0 when ``cna_s0`` is False: a distributed vehicle refuses it)."""
    groups: list[list[str]] = []

    def value(opt: str, v: float) -> None:
        text = draw(st.sampled_from([repr(v), f"{v:g}", f"{v:e}"]))
        if draw(st.booleans()):
            groups.append([f"{opt}={text}"])
        else:
            groups.append([opt, text])

    for opt in ("--thrust", "--speed", "--q") + (("--cna-s0",) if cna_s0 else ()):
        if draw(st.booleans()):
            value(opt, draw(_NUMBERS))
    for flag in ("--no-drag", "--no-crossflow", "--no-body-moment", "--no-joints"):
        if draw(st.booleans()):
            groups.append([flag])
    if draw(st.booleans()):
        lo = draw(st.one_of(st.floats(-2.0, 15.0, allow_nan=False), _NUMBERS))
        hi = draw(st.one_of(st.floats(-2.0, 15.0, allow_nan=False), _NUMBERS))
        groups.append(["--lift-multiplier-range", repr(lo), repr(hi)])
    if draw(st.booleans()):
        groups.append(["--json"])
    order = draw(st.permutations(range(len(groups))))  # options in any order
    return [a for i in order for a in groups[i]]


# -- vehicles with many lifting stations (the matrix-free margin) ------------------


def lifting_vehicle(rng: np.random.Generator, p: int) -> Vehicle:
    """A vehicle whose every station lifts (so p > 300 takes the matrix-free
    margin): as issue 20's reproducer, C = 10**uniform(-4, -1) with a tail
    panel C_0 = 1, a linear EI rising 1e7 -> 1e8 N m^2 (or falling), random
    spacing and masses, and 0 to 2 moderately soft joints."""
    L = rng.uniform(5.0, 15.0)
    gaps = rng.uniform(0.3, 1.0, p - 1)
    x = np.concatenate([[0.0], np.cumsum(gaps)]) * L / gaps.sum()
    mass = rng.uniform(1.0, 10.0, p)
    ei = np.array([1e7, 1e8])[:: int(rng.choice([-1, 1]))]
    c = 10.0 ** rng.uniform(-4.0, -1.0, p)
    c[0] = 1.0
    nj = int(rng.integers(0, 3))
    return Vehicle(
        "lifting",
        x,
        mass,
        np.array([x[0], x[-1]]),
        ei,
        "linear",
        joint_x=rng.uniform(x[0], x[-1], nj),
        joint_kappa=rng.uniform(1e-9, 1e-7, nj),
        cna_s=c,
    )


def refined_ram3_with_drag(factor: int, couple: bool) -> Vehicle:
    """RAM III refined ``factor`` times, with a drag C_D S = 0.002 m x
    C_N_alpha S + 1e-4 m^2 per station, a base drag of 0.3 m^2 and, with
    ``couple``, a body couple s = 0.05 m x C_N_alpha S."""
    v = refine_stations(lvlib.load_vehicle(lvlib.data_path("ram3")), factor)
    v = replace(v, cd_s=0.002 * v.cna_s + 1e-4, base_cd_s=0.3)
    if couple:
        v = replace(v, cma_s=0.05 * v.cna_s)
    return v
