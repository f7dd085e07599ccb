"""Random valid vehicles for property-based tests (hypothesis) and seeded checks,
and reading which modes an AccuracyWarning names."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from lvlib import Vehicle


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
