r"""Stability along a flight: a rocket read from OpenRocket, time by time.

:func:`along_flight` takes an :class:`~lvlib.io.ork.OrkRocket` and one of its
stored flight histories and, at each time of a grid, builds the vehicle of
that moment and asks lvlib's solvers about it:

* the vehicle: the dry mass per length of the design plus the motor's mass at
  t (the history's "Motor mass", spread uniformly over the motor,
  :meth:`~lvlib.io.ork.OrkRocket.motor_pieces`), EI and the joints of the
  design, and the Barrowman lift distribution at the Mach number of t
  (:func:`~lvlib.io.ork.to_distributed`); q = rho V^2 / 2, the thrust and the
  speed from the history;
* the answers: the rigid centre of pressure (Barrowman sums) and the centre of
  gravity (from the nose tip), the first bending frequencies under the
  current thrust (:func:`~lvlib.structure.thrust.modes_under_thrust`), q_div
  and q/q_div, the rigid and flexible static margins in calibers and the
  critical thrust (:func:`~lvlib.stability.evaluate.evaluate`, with the
  thrust on: the powered-flight problem of NASA LAR-12004), and the fin
  flutter margin (:mod:`lvlib.flutter`, NACA TN 4197's boundary as the hobby
  community uses it).

Accuracy.  The distributed vehicle is solved on one lumped mesh of
``n_stations`` equally spaced stations (default :data:`N_STATIONS`;
:func:`lvlib.model.lumped_uniform`), not in the continuous limit, to bound the cost of a
hundred evaluations.  The mesh ignores the tables' breakpoints on purpose: a
design of a few hundred components has as many breakpoints (every ring and
bulkhead is a narrow block), and :meth:`DistributedVehicle.lumped
<lvlib.model.DistributedVehicle.lumped>`, which makes every breakpoint a
station, would solve 750 stations where 120 are enough.  The masses and the
lift are the exact integrals of the tables times each node's hat function,
so the total mass, CG, C_N_alpha S and rigid CP are exact on any mesh; EI
keeps every row of its table.  The result states the mesh and, at the
time of highest q, how much the answers move when the mesh is doubled
(:attr:`AlongFlight.mesh_check`): the lumped method converges as h^2, so the
error of the coarse mesh is about 4/3 of that change.  When the doubled mesh
moves a reported number (a bending frequency, q/q_div, the flexible margin)
by more than :data:`lvlib.accuracy.MESH_TOLERANCE` (2e-3 relative), :func:`along_flight`
warns (:class:`~lvlib.errors.AccuracyWarning`, naming each number and its
change).  Why 2e-3: the coarse mesh's error is then about 4/3 x 2e-3 =
2.7e-3 or more, and the numbers no longer hold the three significant digits
that ``lvlib report`` quotes in its summary (a half unit of the third digit
is 5e-4 to 5e-3 of the number; q/q_div is judged against 1/2 and the margins
in calibers to hundredths, which three digits cover); the page's 4-digit
tables may be off by a few units in their last digit.  Measured on the
default mesh of 120 stations: the book's student rocket moves by 9.4e-4 at
most (its second mode, at lift-off; 8.8e-4 at the highest q of a 5-time
grid), the distributed data folders by 1.0e-3 at most
(data/lar12004_sample's third mode): a factor of 2 inside the tolerance; 60
stations move the student rocket by 4.5e-3 and warn.

Times.  By default the grid runs from the first time with a positive speed to
apogee (the highest stored altitude): the rocket flies nose first there, and
after apogee (recovery, tail first or under a parachute) a static margin has
no meaning.  ``times=`` gives any grid inside the history.

Limits: the vehicle is the whole design at every time; stage separation is
not modelled (a multistage design is evaluated as the full stack, and the
notes say so), and the motor mass of the history is spread over the motors of
the flight's configuration.

Sign conventions and coordinates: positions from the nose tip aft (as
OpenRocket); margins (x_cp - x_cg) / d_ref > 0 stable, d_ref OpenRocket's
reference diameter.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ._numerics import is_real
from .accuracy import MESH_TOLERANCE
from .errors import AccuracyWarning, VehicleDataError
from .flutter import GAMMA_AIR, FinPlanform, flutter_margin
from .io.ork import FlightHistory, OrkRocket, to_distributed
from .model import lumped_uniform
from .stability.evaluate import evaluate
from .structure import modes_under_thrust

__all__ = [
    "MESH_TOLERANCE",
    "N_MODES",
    "N_STATIONS",
    "N_TIMES",
    "AlongFlight",
    "along_flight",
    "coarse_mesh_message",
    "fin_planforms",
    "percent",
    "relative_change",
]

#: Default stations of the lumped mesh at each time.
N_STATIONS = 120
#: Default number of times on the grid from launch to apogee.
N_TIMES = 40
#: Default number of elastic modes.
N_MODES = 3

_FINS = ("trapezoidfinset", "ellipticalfinset", "freeformfinset")


@dataclass(frozen=True)
class AlongFlight:
    """Stability of a rocket along a stored flight (SI; x from the nose tip).

    Every array has one entry per time (``omega`` one row); NaN where a
    quantity does not exist at that time (no divergence, no critical thrust,
    no fins, zero speed).

    Attributes
    ----------
    vehicle, source, simulation : str
        Rocket name, the file read, the simulation's name.
    t : ndarray
        Times [s].
    mach, q, speed, thrust, mass : ndarray
        Mach number, dynamic pressure [Pa], speed [m/s], thrust [N], total
        mass [kg] (dry + motor).
    x_cg, x_cp_rigid : ndarray
        Centre of gravity and rigid Barrowman centre of pressure from the nose
        tip [m].
    omega : ndarray, shape (n_times, n_modes)
        First elastic bending frequencies under the current thrust [rad/s]
        (NaN where a mode is not a real oscillation).
    q_div, q_over_q_div : ndarray
        Divergence dynamic pressure [Pa] and q / q_div (NaN: no divergence).
    static_margin_rigid, static_margin_flexible : ndarray
        (x_cp - x_cg) / d_ref of the rigid and of the elastic rocket at q,
        with the thrust's axial load [calibers].
    critical_thrust, critical_thrust_margin : ndarray
        Smallest thrust that makes the rocket diverge at q [N] (NaN: none),
        and its ratio to the thrust (inf: none up to
        ``critical_thrust_searched``; NaN: no thrust).
    critical_thrust_searched : ndarray
        Where there is no critical thrust, the thrust up to which every root
        was examined [N] (:class:`~lvlib.stability.flight.FlightStability`).
    flutter_speed, flutter_margin : ndarray
        Fin flutter speed [m/s] and its ratio to the flight speed, the
        smallest over the fin sets (NaN: no fins or zero speed).
    reference_diameter, length : float
        d_ref and body length [m].
    n_stations : int
        Stations of the lumped mesh actually solved.
    mesh_check : dict
        At the time of highest q (``t_s``), the mesh (``n_stations``) and the
        doubled one (``n_stations_fine``): the relative change
        :func:`relative_change` of the first frequency (``omega_1``), of each
        frequency (``omega``, a list), of the flexible margin
        (``flexible_margin``), of q_div (``q_div``) and of q/q_div
        (``q_over_q_div``) when the mesh is doubled, and ``tolerance``
        (:data:`MESH_TOLERANCE`); empty if not checked.
    stored : dict of ndarray
        OpenRocket's own values at the same times, where the history stores
        them (NaN elsewhere): ``mass`` [kg], ``x_cg`` and ``x_cp`` [m from the
        nose tip], ``stability_margin`` [calibers], for the cross-check.
    fins : tuple of FinPlanform
        The fin sets the flutter margin used.
    notes : tuple of str
        What was assumed.
    """

    vehicle: str
    source: str
    simulation: str
    t: np.ndarray
    mach: np.ndarray
    q: np.ndarray
    speed: np.ndarray
    thrust: np.ndarray
    mass: np.ndarray
    x_cg: np.ndarray
    x_cp_rigid: np.ndarray
    omega: np.ndarray
    q_div: np.ndarray
    q_over_q_div: np.ndarray
    static_margin_rigid: np.ndarray
    static_margin_flexible: np.ndarray
    critical_thrust: np.ndarray
    critical_thrust_margin: np.ndarray
    critical_thrust_searched: np.ndarray
    flutter_speed: np.ndarray
    flutter_margin: np.ndarray
    reference_diameter: float
    length: float
    n_stations: int
    mesh_check: dict = field(default_factory=dict)
    stored: dict = field(default_factory=dict)
    fins: tuple = ()
    notes: tuple = ()


def fin_planforms(rocket: OrkRocket) -> list[FinPlanform]:
    """The fin sets of a design as flutter planforms.

    Parameters
    ----------
    rocket : OrkRocket
        The design.

    Returns
    -------
    list of FinPlanform
        One per fin set (trapezoids exact; other shapes the trapezoid of the
        same root chord, span and area).

    Raises
    ------
    VehicleDataError
        If a fin set's material has no shear modulus in lvlib's table (name
        the material in ``read_ork(..., materials=...)``).
    """
    out = []
    for c in rocket.components:
        if c.kind not in _FINS:
            continue
        g = c.geometry
        G = None if c.material is None else c.material.shear_modulus
        if G is None:
            name = "no material" if c.material is None else repr(c.material.name)
            raise VehicleDataError(
                f"{rocket.source}: {c.path}: the fin's material ({name}) has no "
                "shear modulus in lvlib's table (materials.toml); give it with "
                "read_ork(..., materials={name: {'E_Pa': ..., 'G_Pa': ...}})"
            )
        out.append(
            FinPlanform.equivalent_trapezoid(
                g["root_chord"],
                g["span"],
                g["area"],
                g["thickness"],
                G,
                name=c.path,
                trapezoid=c.kind == "trapezoidfinset",
            )
        )
    return out


def relative_change(coarse: ArrayLike, fine: ArrayLike) -> float | None:
    """The largest relative change |coarse - fine| / |fine| of a quantity.

    Parameters
    ----------
    coarse, fine : array_like
        The quantity on a mesh and on the doubled mesh (any unit, the same).

    Returns
    -------
    float or None
        The change (dimensionless); None where the quantity exists on neither
        mesh (NaN on both: no divergence, not a real mode), ``inf`` where it
        exists on one mesh only.
    """
    a, b = np.asarray(coarse, float), np.asarray(fine, float)
    fa, fb = np.isfinite(a), np.isfinite(b)
    if not (fa.any() or fb.any()):
        return None
    if not (np.array_equal(fa, fb) and fa.all()):
        return math.inf
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


def percent(change: float) -> str:
    """A relative change as the warnings quote it: "0.45 %", "25 %", "106 %"
    (two significant digits, whole percents from 100 %)."""
    p = 100.0 * change
    return f"{p:.2g} %" if p < 99.5 else f"{p:.0f} %"


def coarse_mesh_message(
    source: str,
    changes: dict,
    n_stations: int,
    n_stations_fine: int,
    where: str = "",
    tolerance: float = MESH_TOLERANCE,
) -> str | None:
    """The one-line warning for a mesh too coarse for the numbers reported.

    Parameters
    ----------
    source : str
        What was solved (a file or folder), named first.
    changes : dict
        Label of a reported number -> its relative change under the doubled
        mesh (:func:`relative_change`), a float, None, or a list of them (one
        per mode: the worst is quoted, with its mode number).
    n_stations, n_stations_fine : int
        The mesh and the doubled one.
    where : str
        Where the numbers were checked (e.g. " at t = 3.41 s, highest q").
    tolerance : float
        Largest relative change that passes (default :data:`MESH_TOLERANCE`).

    Returns
    -------
    str or None
        The message, each number over ``tolerance`` with its change in
        percent (:func:`percent`); None when every change is within
        ``tolerance``.
    """
    parts = []
    for label, v in changes.items():
        vals = list(v) if isinstance(v, list | tuple) else [v]
        known = [(x, i) for i, x in enumerate(vals, start=1) if x is not None]
        if not known:
            continue
        worst, mode = max(known)
        if not worst > tolerance:
            continue
        if math.isinf(worst):
            parts.append(f"{label} (exists on one mesh only)")
        elif len(vals) > 1:
            parts.append(f"{label} by up to {percent(worst)} (mode {mode})")
        else:
            parts.append(f"{label} by {percent(worst)}")
    if not parts:
        return None
    moved = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return (
        f"{source}: the lumped mesh of {n_stations} stations is too coarse"
        f"{where}: the doubled mesh ({n_stations_fine} stations) moves {moved} "
        f"(tolerance {percent(tolerance)}); give more stations "
        "(n_stations=, lvlib report --stations N)"
    )


def _default_times(fl: FlightHistory, n: int) -> np.ndarray:
    t = fl.time
    v = fl.velocity
    start = t[0]
    if v is not None:
        moving = np.flatnonzero(np.nan_to_num(v) > 0)
        if moving.size:
            start = t[moving[0]]
    end = t[-1]
    if fl.altitude is not None and np.isfinite(fl.altitude).any():
        end = t[int(np.nanargmax(fl.altitude))]
    if not end > start:
        end = t[-1]
    return np.linspace(start, end, n)


def _pressure(fl: FlightHistory, t: float, q: float, mach: float) -> float:
    for name, p in fl.columns.items():
        if " ".join(name.split()).casefold() == "air pressure":
            ok = np.isfinite(p)
            if ok.any():
                return float(np.interp(t, fl.time[ok], p[ok]))
    # a perfect gas: p M^2 = 2 q / gamma
    return 2.0 * q / (GAMMA_AIR * mach * mach) if mach > 0 and q > 0 else math.nan


def _one(rocket, fl, t, n_stations, n_modes):
    dv = to_distributed(rocket, time=float(t), flight=fl)
    q = dv.dynamic_pressure or 0.0
    thrust = dv.thrust or 0.0
    mach = dv.mach or 0.0
    v = lumped_uniform(dv, n_stations)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rep = evaluate(v, q=q, thrust=thrust)
        mt = modes_under_thrust(v, thrust, n_modes)
    om = np.asarray(mt.omega)
    omega = np.where(is_real(om), om.real.astype(float), math.nan)
    fs = rep.flight
    crit = (
        math.nan if fs is None or fs.critical_thrust_N is None else fs.critical_thrust_N
    )
    searched = fs.critical_thrust_searched_N if fs is not None else None
    qd = rep.divergence.q_div
    return {
        "q": q,
        "thrust": thrust,
        "mach": mach,
        "speed": dv.speed or 0.0,
        "mass": float(dv.total_mass),
        "x_cg": float(rocket.length - dv.x_cg),
        "x_cp_rigid": rocket.barrowman(mach).x_cp_total,
        "omega": omega,
        "q_div": math.nan if qd is None else float(qd),
        "rigid_m": float(rep.margin.rigid),
        "flexible_m": math.nan if rep.margin.flexible is None else rep.margin.flexible,
        "critical_thrust": crit,
        "critical_thrust_searched": math.nan if searched is None else searched,
        "n": v.n_stations,
        "warnings": [
            (w.category, str(w.message))
            for w in caught
            if issubclass(w.category, UserWarning)
        ],
    }


def along_flight(
    rocket: OrkRocket,
    flight: FlightHistory | int | str | None = None,
    *,
    times: ArrayLike | None = None,
    n_times: int = N_TIMES,
    n_stations: int = N_STATIONS,
    n_modes: int = N_MODES,
    mesh_check: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> AlongFlight:
    """Frequencies, divergence, margins and fin flutter along a stored flight.

    Parameters
    ----------
    rocket : OrkRocket
        The design (:func:`lvlib.io.ork.read_ork`).
    flight : FlightHistory, int or str, optional
        The flight (default the file's first stored one).
    times : array_like, optional
        Times [s] (inside the history).  Default: ``n_times`` evenly spaced
        from the first time with a positive speed to apogee.
    n_times : int
        Number of default times.
    n_stations : int
        Stations of the lumped mesh at each time (see the module).
    n_modes : int
        Elastic modes reported.
    mesh_check : bool
        Solve the time of highest q again on the doubled mesh and report the
        change (default True; the result's ``mesh_check``).
    progress : callable, optional
        Called as ``progress(i, n)`` after each time.

    Returns
    -------
    AlongFlight
        One entry per time.

    Raises
    ------
    VehicleDataError
        If the history lacks a column needed (motor mass, Mach number, air
        density and speed), a time lies outside it, or a fin material has no
        shear modulus.

    Warns
    -----
    AccuracyWarning
        When the doubled mesh moves a frequency, q/q_div or the flexible
        margin at the time of highest q by more than :data:`MESH_TOLERANCE`
        (the message quotes each change, as ``mesh_check`` holds it).
    """
    fl = flight if isinstance(flight, FlightHistory) else rocket.flight(flight)
    for name in ("motor_mass", "mach", "velocity", "air_density"):
        if getattr(fl, name) is None:
            label = name.replace("_", " ")
            raise VehicleDataError(
                f"{fl.path}: the flight data have no {label} column (needed to "
                "build the rocket along the flight)"
            )
    if times is None:
        if n_times < 1:
            raise ValueError(f"n_times must be >= 1 (got {n_times})")
        ts = _default_times(fl, n_times)
    else:
        ts = np.atleast_1d(np.asarray(times, dtype=float))
        lo, hi = fl.time[0], fl.time[-1]
        bad = ts[~((ts >= lo) & (ts <= hi))]
        if bad.size:
            raise VehicleDataError(
                f"{fl.path}: time {bad[0]:g} s lies outside the flight data "
                f"({lo:g} to {hi:g} s)"
            )
    fins = fin_planforms(rocket)
    rows = []
    for i, t in enumerate(ts):
        rows.append(_one(rocket, fl, t, n_stations, n_modes))
        if progress is not None:
            progress(i + 1, ts.size)
    col = {
        k: np.array([r[k] for r in rows], dtype=float)
        for k in rows[0]
        if k not in ("n", "warnings")
    }
    dref = rocket.reference_diameter
    q = col["q"]
    with np.errstate(divide="ignore", invalid="ignore"):
        qq = np.where(np.isfinite(col["q_div"]), q / col["q_div"], math.nan)
        # none up to the searched thrust: the margin is at least searched / T;
        # reported as inf (the searched thrust is in critical_thrust_searched)
        none = np.isnan(col["critical_thrust"]) & np.isfinite(
            col["critical_thrust_searched"]
        )
        ct_margin = np.where(
            col["thrust"] > 0,
            np.where(none, math.inf, col["critical_thrust"] / col["thrust"]),
            math.nan,
        )
    fm = np.full(ts.size, math.nan)
    for fin in fins:
        p = np.array(
            [
                _pressure(fl, t, qi, m)
                for t, qi, m in zip(ts, q, col["mach"], strict=True)
            ]
        )
        ok = np.isfinite(p) & (p > 0) & (col["mach"] > 0)
        m = np.full(ts.size, math.nan)
        m[ok] = flutter_margin(fin, p[ok], col["mach"][ok])
        fm = np.fmin(fm, m)
    check = {}
    mesh_note = None
    if mesh_check and ts.size:
        k = int(np.argmax(q))
        fine = _one(rocket, fl, ts[k], 2 * n_stations, n_modes)
        coarse = rows[k]
        rel = relative_change
        omega = [rel(a, b) for a, b in zip(coarse["omega"], fine["omega"], strict=True)]
        qk = coarse["q"]
        check = {
            "t_s": float(ts[k]),
            "n_stations": coarse["n"],
            "n_stations_fine": fine["n"],
            "omega_1": omega[0] if omega else None,
            "flexible_margin": rel(coarse["flexible_m"], fine["flexible_m"]),
            "q_div": rel(coarse["q_div"], fine["q_div"]),
            "omega": omega,
            "q_over_q_div": rel(qk / coarse["q_div"], qk / fine["q_div"]),
            "tolerance": MESH_TOLERANCE,
        }
        mesh_note = coarse_mesh_message(
            rocket.source,
            {
                "the bending frequencies": omega,
                "q/q_div": check["q_over_q_div"],
                "the flexible margin": check["flexible_margin"],
            },
            coarse["n"],
            fine["n"],
            f" at t = {ts[k]:.3g} s (highest q)",
        )
        if mesh_note is not None:
            warnings.warn(mesh_note, AccuracyWarning, stacklevel=2)
    stored = {}
    for name in ("mass", "x_cg", "x_cp", "stability_margin"):
        v = getattr(fl, name)
        ok = np.zeros(0, bool) if v is None else np.isfinite(v)
        stored[name] = (
            np.interp(ts, fl.time[ok], v[ok])
            if v is not None and ok.any()
            else np.full(ts.size, math.nan)
        )
    # the solvers' warnings, once each with the number of times they concern
    seen: dict = {}
    for r in rows:
        for key in dict.fromkeys(r["warnings"]):
            seen[key] = seen.get(key, 0) + 1
    warned = []
    for (category, message), count in seen.items():
        text = f"{message} (at {count} of {ts.size} times)"
        warnings.warn(text, category, stacklevel=2)
        warned.append(f"warning: {text}")
    notes = [
        f"lumped mesh of {rows[0]['n']} stations at each time (no continuous "
        "limit); see mesh_check",
        "motor mass spread uniformly over the motor (the file has no grain geometry)",
    ]
    notes += [
        f"{f.name}: not a trapezoid; flutter uses the trapezoid of the same root "
        "chord, span and area"
        for f in fins
        if f.equivalent
    ]
    if len({c.stage for c in rocket.components}) > 1:
        notes.append(
            "multistage design: evaluated as the whole stack at every time "
            "(stage separation is not modelled)"
        )
    notes += warned
    if mesh_note is not None:
        notes.append(f"warning: {mesh_note}")
    return AlongFlight(
        vehicle=rocket.name,
        source=rocket.source,
        simulation=fl.simulation,
        t=ts,
        mach=col["mach"],
        q=q,
        speed=col["speed"],
        thrust=col["thrust"],
        mass=col["mass"],
        x_cg=col["x_cg"],
        x_cp_rigid=col["x_cp_rigid"],
        omega=np.array([r["omega"] for r in rows]),
        q_div=col["q_div"],
        q_over_q_div=qq,
        static_margin_rigid=col["rigid_m"] / dref,
        static_margin_flexible=col["flexible_m"] / dref,
        critical_thrust=col["critical_thrust"],
        critical_thrust_margin=ct_margin,
        critical_thrust_searched=col["critical_thrust_searched"],
        flutter_speed=fm * col["speed"],
        flutter_margin=fm,
        reference_diameter=dref,
        length=rocket.length,
        n_stations=int(rows[0]["n"]),
        mesh_check=check,
        stored=stored,
        fins=tuple(fins),
        notes=tuple(notes),
    )
