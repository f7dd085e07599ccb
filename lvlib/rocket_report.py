"""``lvlib report``: one self-contained HTML page (and a JSON object) about a
rocket read from OpenRocket (``.ork``) or a vehicle folder.

The page holds the vehicle's property plots (mass per length, EI, the lift
distribution, the joints), the first free-free mode shapes, and, for an
``.ork`` with a stored flight, the along-flight curves of
:func:`lvlib.trajectory.along_flight` (q and thrust, q/q_div against the
criterion 1/2, flexible against rigid static margin, the fin-flutter margin,
the bending frequencies) with the tables behind them, the cross-check of
lvlib's mass, CG and margin against the values OpenRocket stored, and every
assumption the reader made.  Figures are PNGs embedded as base64 ``data:``
URIs, each with alt text; the page loads nothing from anywhere (no script, no
font, no style sheet outside it) and works offline.

The JSON object (:func:`rocket_summary`, :func:`vehicle_summary`) has exactly
the keys of issue 19: ``vehicle``, ``mass_kg``, ``length_m``,
``x_cg_from_nose_m``, ``x_cp_rigid_from_nose_m``, ``omega_rad_s`` and
``flight``, a list of objects with ``t_s``, ``mach``, ``q_Pa``, ``thrust_N``,
``mass_kg``, ``x_cg_from_nose_m``, ``x_cp_rigid_from_nose_m``,
``static_margin_rigid_calibers``, ``static_margin_flexible_calibers``,
``q_over_q_div`` (null where the rocket does not diverge), ``omega_rad_s`` and
``flutter_margin`` (flutter speed over flight speed; null without fins or at
zero speed), and, an addition, ``mesh_check``: the accuracy of the lumped mesh
(:func:`mesh_check_summary`; null for a lumped vehicle folder, whose stations
are the model itself).  Positions are measured from the nose tip (for a
vehicle folder: from its forwardmost station).  The top-level numbers of an
``.ork`` are the rocket at lift-off (dry mass plus the motor mass at the
first stored time; the CP at Mach 0; the frequencies without thrust);
without a stored flight, the dry rocket and an empty ``flight``.

matplotlib is imported here only (through :mod:`lvlib.plotting`'s Axes), when
a page is drawn; the rest of the command line never loads it.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import plotting
from .errors import AccuracyWarning, VehicleDataError
from .io import load_vehicle
from .io.ork import OrkRocket, read_ork, to_distributed
from .model import DistributedVehicle, Vehicle, lumped_uniform
from .stability.evaluate import evaluate
from .structure import free_free_modes
from .trajectory import (
    MESH_TOLERANCE,
    N_STATIONS,
    N_TIMES,
    AlongFlight,
    along_flight,
    coarse_mesh_message,
    percent,
    relative_change,
)

__all__ = [
    "FLIGHT_KEYS",
    "MESH_CHECK_FLIGHT_KEYS",
    "MESH_CHECK_KEYS",
    "SUMMARY_KEYS",
    "build_report",
    "mesh_check_summary",
    "summary_json",
    "rocket_html",
    "rocket_summary",
    "vehicle_html",
    "vehicle_summary",
]

#: The keys of the JSON object, in order.
SUMMARY_KEYS = (
    "vehicle",
    "mass_kg",
    "length_m",
    "x_cg_from_nose_m",
    "x_cp_rigid_from_nose_m",
    "omega_rad_s",
    "flight",
    "mesh_check",
)
#: The keys of ``mesh_check``, in order.
MESH_CHECK_KEYS = (
    "n_stations",
    "n_stations_fine",
    "tolerance",
    "omega_rad_s",
    "flight",
)
#: The keys of ``mesh_check["flight"]``, in order.
MESH_CHECK_FLIGHT_KEYS = (
    "t_s",
    "omega_rad_s",
    "q_over_q_div",
    "static_margin_flexible_calibers",
)
#: The keys of each entry of ``flight``, in order.
FLIGHT_KEYS = (
    "t_s",
    "mach",
    "q_Pa",
    "thrust_N",
    "mass_kg",
    "x_cg_from_nose_m",
    "x_cp_rigid_from_nose_m",
    "static_margin_rigid_calibers",
    "static_margin_flexible_calibers",
    "q_over_q_div",
    "omega_rad_s",
    "flutter_margin",
)

N_MODES_SHOWN = 3


def _num(v) -> float | None:
    """A finite float, or None (JSON null)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _nums(a) -> list:
    return [_num(v) for v in np.asarray(a, dtype=float).ravel()]


# -- the accuracy of the mesh -----------------------------------------------------


def mesh_check_summary(
    n_stations: int,
    n_stations_fine: int,
    omega: list | None,
    flight: dict | None = None,
) -> dict:
    """The ``mesh_check`` object of the report's JSON.

    Every change is :func:`lvlib.trajectory.relative_change`: |coarse - fine|
    / |fine| between the mesh solved and the doubled one (dimensionless); the
    coarse mesh's own error is about 4/3 of it (h^2 convergence).  A change
    over ``tolerance`` (:data:`lvlib.accuracy.MESH_TOLERANCE`, 2e-3; why:
    :mod:`lvlib.trajectory`, "Accuracy") comes with an AccuracyWarning that
    quotes it.

    Parameters
    ----------
    n_stations, n_stations_fine : int
        Stations of the mesh solved and of the doubled one.
    omega : list of float or None
        Change of each top-level frequency ``omega_rad_s`` (the rocket at
        lift-off, or the folder's vehicle); None if not checked.
    flight : dict, optional
        At one entry of ``flight`` (an ``.ork``: the time of highest q, the
        :attr:`lvlib.trajectory.AlongFlight.mesh_check`; a folder: its one
        entry, ``t_s`` None): ``t_s`` and the changes of ``omega_rad_s``
        (a list), ``q_over_q_div`` and ``static_margin_flexible_calibers``.

    Returns
    -------
    dict
        The keys :data:`MESH_CHECK_KEYS`; ``flight`` the keys
        :data:`MESH_CHECK_FLIGHT_KEYS` or None.  A change is null where the
        quantity exists on neither mesh, or on one only (the warning says
        which).
    """

    def nums(v):
        return None if v is None else [_num(x) for x in v]

    f = None
    if flight is not None:
        f = {
            "t_s": _num(flight.get("t_s")),
            "omega_rad_s": nums(flight.get("omega_rad_s")),
            "q_over_q_div": _num(flight.get("q_over_q_div")),
            "static_margin_flexible_calibers": _num(
                flight.get("static_margin_flexible_calibers")
            ),
        }
    return {
        "n_stations": int(n_stations),
        "n_stations_fine": int(n_stations_fine),
        "tolerance": MESH_TOLERANCE,
        "omega_rad_s": nums(omega),
        "flight": f,
    }


def _along_check(along: AlongFlight | None) -> dict | None:
    """The flight part of mesh_check from an AlongFlight's own check."""
    mc = None if along is None else along.mesh_check
    if not mc:
        return None
    return {
        "t_s": mc["t_s"],
        "omega_rad_s": mc["omega"],
        "q_over_q_div": mc["q_over_q_div"],
        "static_margin_flexible_calibers": mc["flexible_margin"],
    }


def _liftoff_message(source: str, check: dict | None) -> str | None:
    """The warning when the doubled mesh moves the lift-off frequencies by
    more than the tolerance (None otherwise)."""
    if check is None:
        return None
    return coarse_mesh_message(
        source,
        {"the bending frequencies": check["omega"]},
        check["n_stations"],
        check["n_stations_fine"],
        " at lift-off",
    )


def _folder_message(source: str, mc: dict | None, raw: dict | None) -> str | None:
    if mc is None or raw is None:
        return None
    return coarse_mesh_message(
        source,
        {
            "the bending frequencies": raw["omega"],
            "q/q_div": raw.get("q_over_q_div"),
            "the flexible margin": raw.get("flexible"),
        },
        mc["n_stations"],
        mc["n_stations_fine"],
    )


def _upto(changes) -> str:
    """'up to 0.094 %' for a list of changes (None: not compared)."""
    known = [c for c in (changes or []) if c is not None]
    return "n/a" if not known else f"up to {percent(max(known))}"


def _pct(change) -> str:
    return "n/a" if change is None else percent(change)


# -- the rocket ------------------------------------------------------------------


def _liftoff(rocket: OrkRocket, simulation: int | str | None = None):
    """The vehicle at lift-off (first stored time) or the dry design."""
    if rocket.flights:
        fl = rocket.flight(simulation)
        if fl.motor_mass is not None:
            t0 = float(fl.time[0])
            return to_distributed(rocket, motor_mass=fl.at("motor_mass", t0), mach=0.0)
    return to_distributed(rocket, mach=0.0)


def rocket_summary(
    rocket: OrkRocket,
    along: AlongFlight | None,
    modes,
    liftoff_check: dict | None = None,
) -> dict:
    """The JSON object of ``lvlib report ROCKET.ork --json``.

    Parameters
    ----------
    rocket : OrkRocket
        The design.
    along : AlongFlight or None
        Its stability along the stored flight (None without one).
    modes : Modes
        Free-free modes of the rocket at lift-off.
    liftoff_check : dict, optional
        The doubled-mesh check of ``modes``: ``n_stations``,
        ``n_stations_fine`` and ``omega`` (the relative change of each
        frequency), as :func:`build_report` makes it.  Without it the
        ``mesh_check`` holds the flight's check only (``omega_rad_s`` null),
        or is null when there is none.

    Returns
    -------
    dict
        The keys :data:`SUMMARY_KEYS` (SI; x from the nose tip).
    """
    dv = _liftoff(rocket, None if along is None else along.simulation)
    flight = []
    if along is not None:
        for i, t in enumerate(along.t):
            row = (
                float(t),
                along.mach[i],
                along.q[i],
                along.thrust[i],
                along.mass[i],
                along.x_cg[i],
                along.x_cp_rigid[i],
                along.static_margin_rigid[i],
                along.static_margin_flexible[i],
                along.q_over_q_div[i],
            )
            entry = dict(zip(FLIGHT_KEYS[:10], map(_num, row), strict=True))
            entry["omega_rad_s"] = _nums(along.omega[i])
            entry["flutter_margin"] = _num(along.flutter_margin[i])
            flight.append(entry)
    return {
        "vehicle": rocket.name,
        "mass_kg": _num(dv.total_mass),
        "length_m": _num(rocket.length),
        "x_cg_from_nose_m": _num(rocket.length - dv.x_cg),
        "x_cp_rigid_from_nose_m": _num(rocket.barrowman(0.0).x_cp_total),
        "omega_rad_s": _nums(modes.omega),
        "flight": flight,
        "mesh_check": _rocket_mesh_check(along, liftoff_check),
    }


def _rocket_mesh_check(along, liftoff_check) -> dict | None:
    fl = _along_check(along)
    if liftoff_check is not None:
        n, nf = liftoff_check["n_stations"], liftoff_check["n_stations_fine"]
        return mesh_check_summary(n, nf, liftoff_check["omega"], fl)
    if fl is None:
        return None
    mc = along.mesh_check
    return mesh_check_summary(mc["n_stations"], mc["n_stations_fine"], None, fl)


def vehicle_summary(vehicle, modes, rep, mesh_check: dict | None = None) -> dict:
    """The JSON object of ``lvlib report DIR --json`` (a vehicle folder).

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle.
    modes : Modes
        Its free-free modes.
    rep : StabilityReport or None
        :func:`lvlib.stability.evaluate.evaluate` at the folder's flight
        condition (None when the folder has no q or no lift).
    mesh_check : dict, optional
        The ``mesh_check`` object (:func:`mesh_check_summary`) of a
        distributed vehicle solved on a lumped mesh; None (null) for a lumped
        vehicle.

    Returns
    -------
    dict
        The keys :data:`SUMMARY_KEYS`; ``flight`` holds one entry (``t_s``
        null) at the folder's flight condition, or none.  Positions from the
        forwardmost station; margins in calibers of ``max_diameter`` (null
        without one).
    """
    nose = float(vehicle.x[-1])
    d = vehicle.max_diameter
    flight = []
    x_cp = None
    if rep is not None:
        sm = rep.margin
        x_cp = nose - sm.x_cp
        qq = rep.divergence.q_div
        q = rep.divergence.q
        flight.append(
            {
                "t_s": None,
                "mach": _num(vehicle.mach),
                "q_Pa": _num(q),
                "thrust_N": _num(vehicle.thrust or 0.0),
                "mass_kg": _num(vehicle.total_mass),
                "x_cg_from_nose_m": _num(nose - sm.x_cg),
                "x_cp_rigid_from_nose_m": _num(x_cp),
                "static_margin_rigid_calibers": _num(sm.rigid / d) if d else None,
                "static_margin_flexible_calibers": (
                    _num(sm.flexible / d) if d and sm.flexible is not None else None
                ),
                "q_over_q_div": _num(q / qq) if qq and q is not None else None,
                "omega_rad_s": _nums(modes.omega),
                "flutter_margin": None,
            }
        )
    return {
        "vehicle": vehicle.name,
        "mass_kg": _num(vehicle.total_mass),
        "length_m": _num(vehicle.length),
        "x_cg_from_nose_m": _num(nose - vehicle.x_cg),
        "x_cp_rigid_from_nose_m": _num(x_cp),
        "omega_rad_s": _nums(modes.omega),
        "flight": flight,
        "mesh_check": mesh_check,
    }


# -- the page --------------------------------------------------------------------

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;
 margin:0 auto;max-width:60rem;padding:1rem;color:#111;background:#fff;
 line-height:1.45}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2rem;
 border-bottom:1px solid #bbb}
figure{margin:1rem 0;display:inline-block;max-width:100%;vertical-align:top}
figure img{max-width:100%;height:auto;background:#fff}
figcaption{font-size:.95rem;color:#333}
table{border-collapse:collapse;font-size:.9rem;margin:.5rem 0;display:block;
 overflow-x:auto;max-width:100%}
th,td{border:1px solid #bbb;padding:.2rem .45rem;text-align:right}
th{background:#eee}td.l,th.l{text-align:left}
.note{color:#333;font-size:.95rem}
p,li{overflow-wrap:break-word}
"""


def _figure_png(draw: Callable, size=(6.0, 3.4)) -> str:
    """Draw with ``draw(fig)`` into a new Figure; the PNG as base64."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110, layout="constrained")
    draw(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", facecolor="white")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _fig(n: int, draw: Callable, alt: str, caption: str, size=(6.0, 3.4)) -> str:
    data = _figure_png(draw, size)
    return (
        f'<figure id="fig-{n}"><img src="data:image/png;base64,{data}" '
        f'alt="{html.escape(alt)}"><figcaption>Figure {n}. '
        f"{html.escape(caption)}</figcaption></figure>"
    )


def _table(header, rows, left=1) -> str:
    def cell(tag, v, i):
        cls = ' class="l"' if i < left else ""
        if isinstance(v, float):
            v = "" if not math.isfinite(v) else f"{v:.4g}"
        elif v is None:
            v = ""
        return f"<{tag}{cls}>{html.escape(str(v))}</{tag}>"

    h = "".join(cell("th", v, i) for i, v in enumerate(header))
    body = "".join(
        "<tr>" + "".join(cell("td", v, i) for i, v in enumerate(r)) + "</tr>"
        for r in rows
    )
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _page(title: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>"
        f"<body>{body}</body></html>\n"
    )


def _minmax(a) -> str:
    a = np.asarray(a, float)
    a = a[np.isfinite(a)]
    return "none" if not a.size else f"{a.min():.3g} to {a.max():.3g}"


def rocket_html(
    rocket: OrkRocket,
    along: AlongFlight | None,
    modes,
    liftoff_check: dict | None = None,
) -> str:
    """The report page of a rocket read from an ``.ork`` file.

    Parameters
    ----------
    rocket : OrkRocket
        The design.
    along : AlongFlight or None
        Its stability along the stored flight (None without one).
    modes : Modes
        Free-free modes at lift-off.
    liftoff_check : dict, optional
        The doubled-mesh check of ``modes`` (:func:`rocket_summary`).

    Returns
    -------
    str
        One self-contained HTML document.
    """
    s = rocket_summary(rocket, along, modes, liftoff_check)
    e = html.escape
    parts = [
        f"<h1>{e(rocket.name)}: how it bends, and its stability along the flight</h1>",
        f'<p class="note">Read from <code>{e(rocket.source)}</code> by lvlib '
        "(lvlib.io.ork). Positions are measured from the nose tip. Static "
        "margins are (x_cp &minus; x_cg) / d_ref in calibers, d_ref = "
        f"{rocket.reference_diameter * 1e3:.1f} mm (OpenRocket's reference "
        "diameter).</p>",
        "<h2>The rocket at lift-off</h2>",
        _table(
            ["quantity", "value"],
            [
                ["mass [kg]", s["mass_kg"]],
                ["dry mass (no motor) [kg]", rocket.dry_mass],
                ["length [m]", s["length_m"]],
                ["CG from the nose tip [m]", s["x_cg_from_nose_m"]],
                [
                    "rigid CP at Mach 0 from the nose tip [m]",
                    s["x_cp_rigid_from_nose_m"],
                ],
                [
                    "rigid static margin at Mach 0 [calibers]",
                    (s["x_cp_rigid_from_nose_m"] - s["x_cg_from_nose_m"])
                    / rocket.reference_diameter,
                ],
            ]
            + [
                [f"bending mode {i + 1} [Hz]", f]
                for i, f in enumerate(modes.frequency_hz)
            ],
        ),
    ]
    if liftoff_check is not None:
        mc = s["mesh_check"]
        parts.append(
            f"<p>Accuracy: the frequencies are those of a lumped mesh of "
            f"{mc['n_stations']} stations; the doubled mesh "
            f"({mc['n_stations_fine']} stations) moves them by "
            f"{_upto(liftoff_check['omega'])} (tolerance "
            f"{_pct(MESH_TOLERANCE)}).</p>"
        )
        msg = _liftoff_message(rocket.source, liftoff_check)
        if msg is not None:
            parts.append(f"<p><strong>Warning:</strong> {e(msg)}</p>")
    n = 0

    def nxt():
        nonlocal n
        n += 1
        return n

    parts.append("<h2>Properties along the body</h2>")
    for q, alt, cap in (
        (
            "mass",
            f"Dry mass per length of {rocket.name} against distance from the "
            "nose tip, joints as dotted lines",
            "Dry mass per length (the motor is added along the flight), point "
            "masses as narrow blocks; dotted: the elastic joints.",
        ),
        (
            "ei",
            f"Bending stiffness EI of {rocket.name} on a log scale against "
            "distance from the nose tip",
            "Bending stiffness EI of the tube walls (couplers in parallel over "
            "their overlap), from lvlib's material table.",
        ),
        (
            "lift",
            f"Barrowman lift distribution of {rocket.name} along its length: "
            "nose and fins",
            "Barrowman normal-force slope per length at Mach 0: nose and "
            "transitions 2 dA/dx, fins with body interference over their root.",
        ),
    ):
        parts.append(
            _fig(
                nxt(),
                lambda fig, q=q: plotting.plot_rocket_property(
                    fig.subplots(), rocket, q
                ),
                alt,
                cap,
            )
        )
    if rocket.joints:
        parts.append(
            _table(
                ["joint", "x [m]", "kappa [rad/(N m)]", "spanned by", "default"],
                [
                    [j.label, j.x, j.kappa, j.spanned_by, "yes" if j.default else "no"]
                    for j in rocket.joints
                ],
            )
        )
    else:
        parts.append("<p>No elastic joints (one continuous body tube).</p>")
    parts.append("<h2>Free-free bending modes at lift-off</h2>")
    parts.append(
        _fig(
            nxt(),
            lambda fig: plotting.plot_rocket_modes(
                fig.subplots(), modes, rocket.length, N_MODES_SHOWN
            ),
            f"First {N_MODES_SHOWN} free-free bending mode shapes of {rocket.name} "
            "against distance from the nose tip",
            "The first bending mode shapes of the free rocket at lift-off "
            "(no thrust), normalised to a largest deflection of 1.",
        )
    )
    if along is None:
        parts.append(
            "<h2>Along the flight</h2><p>The file stores no simulation data: run "
            "a simulation in OpenRocket and save the design with it to see the "
            "rocket along its flight.</p>"
        )
    else:
        parts += _along_sections(rocket, along, nxt)
    parts.append("<h2>What lvlib assumed</h2><ul>")
    for note in tuple(rocket.notes) + (() if along is None else along.notes):
        parts.append(f"<li>{e(note)}</li>")
    if any(j.default for j in rocket.joints):
        parts.append(
            "<li>Joints: lvlib's default flexibility kappa = D / (EI)_tube (as "
            "flexible as one diameter of tube), an assumption, not a "
            "measurement; calibrate it with a ring-down test of the rocket and "
            "give it with read_ork(..., joint_kappa=...).</li>"
        )
    mats = sorted(
        {
            (c.material.name, c.material.source)
            for c in rocket.components
            if c.material is not None and c.material.source
        }
    )
    for name, src in mats:
        parts.append(f"<li>Moduli of {e(name)}: {e(src)}.</li>")
    parts.append(
        "<li>Barrowman aerodynamics as OpenRocket implements them (slender "
        "body; the body terms ignore Mach).</li><li>Fin flutter: NACA TN 4197's "
        "boundary in the hobby-community form (lvlib.flutter); a screening "
        "number for thin flat isotropic fins, not a flutter analysis.</li></ul>"
    )
    return _page(f"lvlib report: {rocket.name}", "".join(parts))


def _along_sections(rocket: OrkRocket, a: AlongFlight, nxt) -> list:
    e = html.escape
    out = [
        "<h2>Along the flight</h2>",
        f"<p>Simulation <q>{e(a.simulation)}</q>: {a.t.size} times from "
        f"{a.t[0]:.3g} s to {a.t[-1]:.3g} s; at each, the rocket with the motor "
        f"mass of that time, solved on a lumped mesh of {a.n_stations} "
        "stations.</p>",
    ]
    mc = a.mesh_check
    if mc:

        def pct(v):
            return "n/a" if v is None else f"{100 * v:.2g} %"

        out.append(
            f"<p>Accuracy: at t = {mc['t_s']:.3g} s (highest q) the doubled mesh "
            f"({mc['n_stations_fine']} stations) moves the first frequency by "
            f"{pct(mc['omega_1'])}, the flexible margin by "
            f"{pct(mc['flexible_margin'])} and q_div by {pct(mc['q_div'])} "
            f"(tolerance {_pct(MESH_TOLERANCE)} for any reported number; "
            "the warnings, if any, are listed under what lvlib assumed).</p>"
        )
    k = int(np.nanargmax(a.q))
    fm = a.flutter_margin
    out.append(
        "<p>In short: q up to "
        f"{a.q[k] / 1e3:.3g} kPa (t = {a.t[k]:.3g} s); q/q_div at most "
        f"{_minmax(a.q_over_q_div).split(' to ')[-1]} (criterion 1/2); "
        f"rigid margin {_minmax(a.static_margin_rigid)} calibers, flexible "
        f"{_minmax(a.static_margin_flexible)}; fin flutter margin "
        f"{_minmax(fm).split(' to ')[0]} at its lowest; first bending "
        f"frequency {_minmax(a.omega[:, 0] / (2 * np.pi))} Hz.</p>"
    )
    name = rocket.name
    for q, alt, cap in (
        (
            "q",
            f"Dynamic pressure and thrust of {name} against time",
            "Dynamic pressure q = rho V^2 / 2 and thrust from the stored flight.",
        ),
        (
            "q_over_q_div",
            f"Stability index q over q_div of {name} against time, with the "
            "criterion one half",
            "Static aeroelastic stability index q/q_div (divergence at 1; the "
            "design criterion is 1/2).",
        ),
        (
            "margin",
            f"Rigid and flexible static margins of {name} in calibers against time",
            "Rigid and flexible static margins: the bending of the body under "
            "its own lift moves the centre of pressure.",
        ),
        (
            "flutter",
            f"Fin flutter margin of {name}, flutter speed over flight speed, "
            "against time on a log scale",
            "Fin flutter margin V_f / V (NACA TN 4197 boundary); below 1 the "
            "fins would flutter.",
        ),
        (
            "frequency",
            f"First bending frequencies of {name} under the current thrust "
            "against time",
            "Bending frequencies under the current thrust and mass: they rise "
            "as the propellant burns.",
        ),
    ):
        if q == "flutter" and not np.isfinite(fm).any():
            out.append("<p>No fins: no flutter margin.</p>")
            continue
        out.append(
            _fig(
                nxt(),
                lambda fig, q=q: plotting.plot_along_flight(fig.subplots(), a, q),
                alt,
                cap,
            )
        )
    step = max(1, a.t.size // 12)
    idx = sorted(set(range(0, a.t.size, step)) | {k, a.t.size - 1})
    out.append("<h3>The numbers</h3>")
    out.append(
        _table(
            [
                "t [s]",
                "Mach",
                "q [Pa]",
                "thrust [N]",
                "mass [kg]",
                "x_cg [m]",
                "x_cp [m]",
                "rigid [cal]",
                "flexible [cal]",
                "q/q_div",
                "crit. thrust / T",
                "f1 [Hz]",
                "flutter V_f/V",
            ],
            [
                [
                    a.t[i],
                    a.mach[i],
                    a.q[i],
                    a.thrust[i],
                    a.mass[i],
                    a.x_cg[i],
                    a.x_cp_rigid[i],
                    a.static_margin_rigid[i],
                    a.static_margin_flexible[i],
                    a.q_over_q_div[i],
                    a.critical_thrust_margin[i],
                    a.omega[i, 0] / (2 * np.pi),
                    a.flutter_margin[i],
                ]
                for i in idx
            ],
            left=0,
        )
    )
    st = a.stored
    if any(np.isfinite(v).any() for v in st.values()):
        out.append("<h3>lvlib against OpenRocket's stored values</h3>")
        d_ref = a.reference_diameter
        rows = []
        for i in idx:
            rows.append(
                [
                    a.t[i],
                    a.mass[i],
                    st["mass"][i],
                    a.x_cg[i],
                    st["x_cg"][i],
                    a.x_cp_rigid[i],
                    st["x_cp"][i],
                    a.static_margin_rigid[i],
                    st["stability_margin"][i],
                ]
            )
        out.append(
            _table(
                [
                    "t [s]",
                    "mass lvlib",
                    "mass OR",
                    "x_cg lvlib",
                    "x_cg OR",
                    "x_cp lvlib",
                    "x_cp OR",
                    "margin lvlib",
                    "margin OR",
                ],
                rows,
                left=0,
            )
        )
        out.append(
            '<p class="note">Expected differences: OpenRocket adds the motor '
            "with its own mass model and CG (lvlib spreads the motor mass "
            "uniformly over the motor); OpenRocket's CP includes the body-lift "
            "term (quadratic in the angle of attack, zero at alpha = 0 and left "
            f"out by lvlib) and its margin uses d_ref = {d_ref * 1e3:.1f} mm as "
            "lvlib does.</p>"
        )
    return out


# -- a vehicle folder -------------------------------------------------------------


def vehicle_html(
    vehicle, modes, rep, mesh_check: dict | None = None, message: str | None = None
) -> str:
    """The report page of a vehicle folder (no flight history: one condition).

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle.
    modes : Modes
        Its free-free modes.
    rep : StabilityReport or None
        Its stability at the folder's flight condition.
    mesh_check : dict, optional
        The doubled-mesh check of a distributed vehicle
        (:func:`mesh_check_summary`).
    message : str, optional
        The warning when that check misses its tolerance.

    Returns
    -------
    str
        One self-contained HTML document.
    """
    s = vehicle_summary(vehicle, modes, rep, mesh_check)
    e = html.escape
    lumped = vehicle if isinstance(vehicle, Vehicle) else vehicle.lumped(N_STATIONS)
    rows = [
        ["mass [kg]", s["mass_kg"]],
        ["length [m]", s["length_m"]],
        ["CG from the forwardmost station [m]", s["x_cg_from_nose_m"]],
        ["rigid CP from the forwardmost station [m]", s["x_cp_rigid_from_nose_m"]],
    ] + [[f"bending mode {i + 1} [Hz]", f] for i, f in enumerate(modes.frequency_hz)]
    if s["flight"]:
        f = s["flight"][0]
        rows += [
            ["flight q [Pa]", f["q_Pa"]],
            ["q/q_div", f["q_over_q_div"]],
            ["rigid margin [calibers]", f["static_margin_rigid_calibers"]],
            ["flexible margin [calibers]", f["static_margin_flexible_calibers"]],
        ]
    L = float(vehicle.x[-1])
    parts = [
        f"<h1>{e(vehicle.name)}: modes and stability</h1>",
        f'<p class="note">{e(vehicle.description)}</p>',
        "<h2>Summary</h2>",
        _table(["quantity", "value"], rows),
        _folder_accuracy(vehicle, mesh_check, message),
        "<h2>The vehicle</h2>",
        _fig(
            1,
            lambda fig: plotting.plot_vehicle(fig.subplots(), lumped, numbers=False),
            f"Discrete-mass model of {vehicle.name}: stations as dots sized by "
            "mass, stiffness EI on a log axis, joints in blue",
            "Stations (dot area proportional to mass), EI(x) and the joints "
            "(x from the aft end, as the vehicle folder measures it).",
            size=(6.4, 3.6),
        ),
        "<h2>Free-free bending modes</h2>",
        _fig(
            2,
            lambda fig: plotting.plot_rocket_modes(
                fig.subplots(), modes, L, N_MODES_SHOWN
            ),
            f"First {N_MODES_SHOWN} free-free bending mode shapes of "
            f"{vehicle.name} against distance from the forwardmost station",
            "The first bending mode shapes, normalised to a largest deflection of 1.",
        ),
    ]
    if rep is None:
        parts.append(
            "<p>The folder gives no flight dynamic pressure or no lift: no "
            "stability numbers.</p>"
        )
    return _page(f"lvlib report: {vehicle.name}", "".join(parts))


def _folder_accuracy(vehicle, mc: dict | None, message: str | None) -> str:
    if mc is None:
        return (
            "<p>Accuracy: the folder's stations are the model (a lumped "
            "vehicle): no mesh to refine; the numbers are those of "
            "<code>lvlib modes</code> and <code>lvlib stability</code>, to "
            "their accuracy contract (README, Accuracy).</p>"
        )
    f = mc["flight"] or {}
    text = (
        f"<p>Accuracy: the folder's tables are solved on a lumped mesh of "
        f"{mc['n_stations']} stations; the doubled mesh "
        f"({mc['n_stations_fine']} stations) moves the frequencies by "
        f"{_upto(mc['omega_rad_s'])}"
    )
    if f:
        text += (
            f", q/q_div by {_pct(f['q_over_q_div'])} and the flexible margin "
            f"by {_pct(f['static_margin_flexible_calibers'])}"
        )
    text += f" (tolerance {_pct(MESH_TOLERANCE)}).</p>"
    if message is not None:
        text += f"<p><strong>Warning:</strong> {html.escape(message)}</p>"
    return text


# -- the command's work -----------------------------------------------------------


def build_report(
    path: str | Path,
    *,
    n_times: int | None = None,
    n_stations: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    html_page: bool = True,
    simulation: int | str | None = None,
) -> tuple[dict, str | None]:
    """Read an ``.ork`` file or a vehicle folder and make its report.

    Parameters
    ----------
    path : str or Path
        An OpenRocket file (``.ork``, or its XML plain or gzipped) or a vehicle
        folder.
    n_times : int, optional
        Times on the flight grid (launch to apogee; default
        :data:`lvlib.trajectory.N_TIMES`).  An ``.ork`` with a stored
        simulation only.
    n_stations : int, optional
        Stations of the lumped mesh at each time (default
        :data:`lvlib.trajectory.N_STATIONS`).  Not for a lumped vehicle
        folder, whose stations are the model.
    progress : callable, optional
        ``progress(i, n)`` after each time of the flight.
    html_page : bool
        Draw the HTML page (False: the JSON object only, no matplotlib).
    simulation : int or str, optional
        Which stored simulation of an ``.ork`` (0-based index or name;
        default the first, 0).

    Returns
    -------
    (dict, str or None)
        The JSON object and the HTML page (None if not drawn).

    Raises
    ------
    VehicleDataError
        Bad input, one line naming the file and element; an option given
        that means nothing for the input (``n_times`` or ``simulation`` for a
        vehicle folder or an ``.ork`` without a stored simulation,
        ``n_stations`` for a lumped vehicle folder): nothing is silently
        ignored.

    Warns
    -----
    AccuracyWarning
        When the doubled mesh moves a reported number by more than
        :data:`lvlib.accuracy.MESH_TOLERANCE` (the JSON's ``mesh_check``
        holds each change the message quotes).
    """
    p = Path(path)
    if p.is_dir():
        _meaningless(
            p, "a vehicle folder (it stores no flight history)", n_times, simulation
        )
        return _folder_report(p, n_stations, html_page)
    rocket = read_ork(p)
    if not rocket.flights:
        _meaningless(p, "this file (it stores no simulation data)", n_times, simulation)
    n_times = N_TIMES if n_times is None else n_times
    n_stations = N_STATIONS if n_stations is None else n_stations
    dv0 = _liftoff(rocket, simulation)
    lumped0 = lumped_uniform(dv0, n_stations)
    modes = free_free_modes(lumped0, N_MODES_SHOWN)
    fine0 = lumped_uniform(dv0, 2 * n_stations)
    fine_modes = free_free_modes(fine0, N_MODES_SHOWN)
    liftoff_check = {
        "n_stations": lumped0.n_stations,
        "n_stations_fine": fine0.n_stations,
        "omega": [
            relative_change(a, b)
            for a, b in zip(modes.omega, fine_modes.omega, strict=True)
        ],
    }
    msg = _liftoff_message(rocket.source, liftoff_check)
    if msg is not None:
        warnings.warn(msg, AccuracyWarning, stacklevel=2)
    along = None
    if rocket.flights:
        along = along_flight(
            rocket,
            rocket.flight(simulation),
            n_times=n_times,
            n_stations=n_stations,
            progress=progress,
        )
    summ = rocket_summary(rocket, along, modes, liftoff_check)
    page = rocket_html(rocket, along, modes, liftoff_check) if html_page else None
    return summ, page


def _meaningless(p: Path, what: str, n_times, simulation) -> None:
    for given, name in ((n_times, "--times (n_times)"), (simulation, "--simulation")):
        if given is not None:
            raise VehicleDataError(f"{p}: {name} means nothing for {what}")


def _folder_report(p: Path, n_stations: int | None, html_page: bool):
    """build_report for a vehicle folder: a lumped vehicle as it is, a
    distributed one on ``v.lumped(n_stations)`` with the doubled-mesh check."""
    v = load_vehicle(p)
    if isinstance(v, Vehicle) and n_stations is not None:
        raise VehicleDataError(
            f"{p}: --stations (n_stations) means nothing for a lumped vehicle "
            "folder (its stations are the model)"
        )
    n_stations = N_STATIONS if n_stations is None else n_stations

    def solve(lumped):
        modes = free_free_modes(lumped, N_MODES_SHOWN)
        rep = None
        if v.dynamic_pressure is not None and _has_lift(v):
            rep = evaluate(lumped, q=v.dynamic_pressure)
        return modes, rep

    if isinstance(v, Vehicle):
        modes, rep = solve(v)
        summ = vehicle_summary(v, modes, rep)
        return summ, (vehicle_html(v, modes, rep) if html_page else None)
    coarse, fine = v.lumped(n_stations), v.lumped(2 * n_stations)
    modes, rep = solve(coarse)
    fine_modes, fine_rep = solve(fine)
    raw = {
        "omega": [
            relative_change(a, b)
            for a, b in zip(modes.omega, fine_modes.omega, strict=True)
        ]
    }
    flight = None
    if rep is not None:
        q = v.dynamic_pressure

        def index(r):
            qd = r.divergence.q_div
            return math.nan if not qd else q / qd

        def flexible(r):
            return math.nan if r.margin.flexible is None else r.margin.flexible

        raw["q_over_q_div"] = relative_change(index(rep), index(fine_rep))
        raw["flexible"] = relative_change(flexible(rep), flexible(fine_rep))
        flight = {
            "t_s": None,
            "omega_rad_s": raw["omega"],
            "q_over_q_div": raw["q_over_q_div"],
            "static_margin_flexible_calibers": raw["flexible"],
        }
    mc = mesh_check_summary(coarse.n_stations, fine.n_stations, raw["omega"], flight)
    msg = _folder_message(str(p), mc, raw)
    if msg is not None:
        warnings.warn(msg, AccuracyWarning, stacklevel=3)
    summ = vehicle_summary(v, modes, rep, mc)
    return summ, (vehicle_html(v, modes, rep, mc, msg) if html_page else None)


def _has_lift(v) -> bool:
    if isinstance(v, DistributedVehicle):
        return v.dcna_s_dx is not None and bool(np.any(v.dcna_s_dx != 0))
    return v.cna_s is not None and bool(np.any(v.cna_s != 0))


def summary_json(summary: dict) -> str:
    """The JSON text of a summary (NaN never written: they are null)."""
    return json.dumps(summary, indent=1, allow_nan=False)
