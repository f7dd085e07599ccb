"""Text and JSON of lvlib's results, as the command line prints them.

Solvers return data; this module only formats it.  Every result that comes
from a continuous limit states its estimated error.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ._numerics import is_real
from .model import Vehicle
from .stability import STABILITY_INDEX_LIMIT, FlightStability
from .stability.evaluate import StabilityReport
from .structure import Modes, ModesUnderThrust

__all__ = [
    "modes_json",
    "modes_text",
    "stability_json",
    "stability_text",
    "thrust_modes_json",
    "thrust_modes_text",
]


def _finite(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def _mark(ok: bool | None) -> str:
    return "n/a" if ok is None else ("pass" if ok else "FAIL")


def _or_none(v: float | None, fmt: str, unit: str, none: str = "none") -> str:
    return none if v is None else f"{v:{fmt}} {unit}"


def _plain(v):
    """A result's dict as JSON values: arrays as lists, numpy scalars as
    Python ones, a non-finite number (an estimate that could not be made) as
    None."""
    if isinstance(v, dict):
        return {k: _plain(u) for k, u in v.items()}
    if isinstance(v, np.ndarray):
        return [_plain(u) for u in v.tolist()]
    if isinstance(v, list | tuple):
        return [_plain(u) for u in v]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def modes_json(vehicle, md: Modes) -> str:
    """One JSON object: stations [m], frequencies, shapes, slopes, moments,
    and ``error_estimate``: a distributed vehicle's continuous-limit estimate
    as the solver states it (``omega_rad_s``: estimated absolute error of
    each frequency [rad/s]; ``observed_order``, ``n_stations`` of the finest
    mesh, ``rtol``, ``converged``; a value that could not be estimated is
    null), null for a lumped vehicle (its stations are the model: no mesh),
    as in :func:`thrust_modes_json` and :func:`stability_json`."""
    err = md.error_estimate
    return json.dumps(
        {
            "vehicle": vehicle.name,
            "x_m": md.x.tolist(),
            "omega_rad_s": md.omega.tolist(),
            "frequency_hz": md.frequency_hz.tolist(),
            "deflection": md.deflection.tolist(),
            "slope": md.slope.tolist(),
            "moment_Nm": md.moment.tolist(),
            "error_estimate": None if err is None else _plain(err),
        }
    )


def modes_text(vehicle, md: Modes) -> str:
    """A table of the frequencies, with the continuous limit's accuracy."""
    if md.error_estimate is None:
        what = f"{vehicle.n_stations} stations, {vehicle.joint_x.size} joints"
    else:  # a distributed vehicle: its rows are not the stations solved
        what = (
            f"{vehicle.n_stations} table rows, {vehicle.joint_x.size} joints; "
            f"continuous limit, meshes up to {md.error_estimate['n_stations']} "
            "stations"
        )
    what += _beam_model(vehicle)
    lines = [
        f"{vehicle.name}: free-free modes ({what})",
        f"{'mode':>4}  {'omega [rad/s]':>14}  {'f [Hz]':>10}",
    ]
    for i, (w, f) in enumerate(zip(md.omega, md.frequency_hz, strict=True), start=1):
        lines.append(f"{i:>4}  {w:>14.4f}  {f:>10.4f}")
    if md.error_estimate is not None:  # a distributed vehicle's continuous limit
        err = max(md.error_estimate["omega_rad_s"] / md.omega)
        if math.isfinite(err):
            # an asymptotic estimate, not a bound (docs/accuracy.md)
            lines.append(f"continuous limit, estimated relative error {err:.1e}")
        else:
            lines.append(_not_extrapolated(md.error_estimate))
    return "\n".join(lines)


def _beam_model(vehicle) -> str:
    """'; with shear deformation and rotary inertia' (or either) when the
    vehicle's data carry them, else '' (the Euler-Bernoulli beam)."""
    inertia = getattr(vehicle, "pitch_inertia", None)
    if inertia is None:
        inertia = getattr(vehicle, "rotary_inertia", None)
    effects = [
        name
        for name, on in (
            ("shear deformation", getattr(vehicle, "kga", None) is not None),
            ("rotary inertia", inertia is not None and bool((inertia > 0).any())),
        )
        if on
    ]
    return "; with " + " and ".join(effects) if effects else ""


def _thrust_states(mt: ModesUnderThrust) -> tuple[list[int], list[int]]:
    """Modes (1-based) that flutter (complex omega: a coalesced pair) and that
    diverge (omega^2 < 0: omega imaginary)."""
    w = np.asarray(mt.omega)
    flutter, diverge = [], []
    for i, wi in enumerate(np.atleast_1d(w), start=1):
        if is_real(wi):
            continue
        (diverge if is_real(1j * wi) else flutter).append(i)
    return flutter, diverge


def _listed(modes: list[int]) -> str:
    words = [str(i) for i in modes]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def thrust_modes_text(vehicle, mt: ModesUnderThrust) -> str:
    """The frequencies under a tail follower thrust, as a table.

    A complex frequency (two modes coalesced: flutter) is printed as
    ``complex: a +/- b i rad/s``, an imaginary one (omega^2 < 0: static
    divergence) as ``imaginary: +/- b i rad/s``, each with a warning line
    that says the vehicle is past its follower-thrust stability limit.
    """
    if mt.error_estimate is None:
        what = f"{vehicle.n_stations} stations, {vehicle.joint_x.size} joints"
    else:
        what = (
            f"{vehicle.n_stations} table rows, {vehicle.joint_x.size} joints; "
            f"continuous limit, meshes up to {mt.error_estimate['n_stations']} "
            "stations"
        )
    what += _beam_model(vehicle)
    lines = [
        f"{vehicle.name}: free-free modes under a tail thrust of {mt.thrust:g} N "
        f"(follower force along the tail's axis; {what})",
        f"{'mode':>4}  {'omega [rad/s]':>14}  {'f [Hz]':>10}",
    ]
    two_pi = 2.0 * math.pi
    for i, w in enumerate(np.atleast_1d(mt.omega), start=1):
        a, b = float(np.real(w)), abs(float(np.imag(w)))
        if is_real(w):
            lines.append(f"{i:>4}  {a:>14.4f}  {a / two_pi:>10.4f}")
        elif is_real(1j * w):
            lines.append(
                f"{i:>4}  imaginary: +/- {b:.4f} i rad/s (omega^2 < 0: divergence)"
            )
        else:
            lines.append(
                f"{i:>4}  complex: {a:.4f} +/- {b:.4f} i rad/s "
                f"({a / two_pi:.4f} +/- {b / two_pi:.4f} i Hz)"
            )
    if mt.error_estimate is not None:
        scale = np.abs(np.atleast_1d(mt.omega))
        err = max(np.asarray(mt.error_estimate["omega_rad_s"]) / scale)
        if math.isfinite(err):
            line = f"continuous limit, estimated relative error {err:.1e}"
            if not mt.error_estimate["converged"]:
                line += f" (rtol {mt.error_estimate['rtol']:g} not reached)"
            lines.append(line)
        else:
            lines.append(_not_extrapolated(mt.error_estimate))
    flutter, diverge = _thrust_states(mt)
    if flutter:
        rate = max(abs(float(np.imag(mt.omega[i - 1]))) for i in flutter)
        lines.append(
            f"warning: modes {_listed(flutter)} have coalesced (complex "
            f"frequencies): under {mt.thrust:g} N the vehicle is past its "
            "follower-thrust flutter load, and their motion grows as exp(b t), "
            f"b = {rate:.4g} 1/s"
        )
    if diverge:
        lines.append(
            f"warning: mode{'s' if len(diverge) > 1 else ''} {_listed(diverge)} "
            f"{'have' if len(diverge) > 1 else 'has'} omega^2 < 0: under "
            f"{mt.thrust:g} N the vehicle is past its follower-thrust divergence "
            "load (the deflection grows without oscillating)"
        )
    return "\n".join(lines)


def thrust_modes_json(vehicle, mt: ModesUnderThrust) -> str:
    """One JSON object: the keys of :func:`modes_json` (``vehicle``, ``x_m``,
    ``omega_rad_s``, ``frequency_hz``, ``deflection``, ``slope``,
    ``moment_Nm``: real parts) and ``thrust_N`` [N], ``omega_imag_rad_s``
    (imaginary parts, >= 0 [rad/s]: +/- b), ``deflection_imag``,
    ``slope_imag``, ``moment_imag_Nm`` (zero for a real mode),
    ``complex_mode`` (per mode), ``flutter`` and ``divergence`` (bools: some
    mode coalesced, some omega^2 < 0), ``error_estimate`` (a distributed
    vehicle's continuous limit, else null)."""
    w = np.atleast_1d(np.asarray(mt.omega))
    z = np.asarray(mt.deflection)
    flutter, diverge = _thrust_states(mt)
    err = mt.error_estimate

    def plain(v):
        if isinstance(v, dict):
            return {k: plain(u) for k, u in v.items()}
        if isinstance(v, np.ndarray):
            return v.tolist()
        if isinstance(v, np.generic):
            return v.item()
        return v

    x = mt.x if mt.x is not None else vehicle.x

    def imag(a):
        a = np.asarray(a)
        return (a.imag if np.iscomplexobj(a) else 0.0 * a).tolist()

    return json.dumps(
        {
            "vehicle": vehicle.name,
            "x_m": np.asarray(x).tolist(),
            "omega_rad_s": w.real.tolist(),
            "frequency_hz": (w.real / (2.0 * math.pi)).tolist(),
            "deflection": z.real.tolist(),
            "slope": np.real(mt.slope).tolist(),
            "moment_Nm": np.real(mt.moment).tolist(),
            "thrust_N": float(mt.thrust),
            "omega_imag_rad_s": np.abs(w.imag).tolist(),
            "deflection_imag": imag(z),
            "slope_imag": imag(mt.slope),
            "moment_imag_Nm": imag(mt.moment),
            "complex_mode": (w.imag != 0).tolist(),
            "flutter": bool(flutter),
            "divergence": bool(diverge),
            "error_estimate": None if err is None else plain(err),
        }
    )


def _not_extrapolated(err: dict) -> str:
    return (
        f"continuous limit not extrapolated: values on {err['n_stations']} "
        "stations, error unknown (too few meshes below the station limit)"
    )


def _flight_lines(fs: FlightStability) -> list[str]:
    lo, hi = fs.lift_multiplier_range_m
    at = "without q" if fs.q_Pa is None else "at q"
    err = fs.error_estimate or {}

    def pm(name: str, fmt: str, unit: str) -> str:
        """A continuous limit's estimated error, as ' (estimated error e unit)'."""
        e = err.get(name)
        if e is None or getattr(fs, name) is None or not math.isfinite(e):
            return ""
        return f" (estimated error {e:{fmt}}{' ' + unit if unit else ''})"

    def critical(name: str) -> str:
        v = getattr(fs, name)
        if v is not None:
            return f"{v:.1f} N" + pm(name, ".2g", "N")
        searched = getattr(fs, name.removesuffix("_N") + "_searched_N")
        return "none" if searched is None else f"none up to {searched:.3g} N"

    return [
        f"  rigid margin with couple and drag    {fs.static_margin_rigid_m:.4f} m",
        f"  pitch inertia about x_cg I_cg        {fs.pitch_inertia_kgm2:.4f} kg m^2",
        "  rigid short period omega_sp          "
        + _or_none(fs.short_period_rad_s, ".4f", "rad/s", "n/a")
        + pm("short_period_rad_s", ".2g", "rad/s"),
        f"  lift multiplier at divergence {at:<7}"
        + _or_none(fs.lift_multiplier_div, ".4f", "", "n/a").rstrip()
        + pm("lift_multiplier_div", ".2g", "")
        + (
            f"   (stations {lo:.4f} ... {hi:.4f} m)"
            if fs.lift_multiplier_div is not None or hi > lo
            else "   (give --lift-multiplier-range XMIN XMAX)"
        ),
        "  generalized static margin X_GSM      "
        + _or_none(fs.generalized_static_margin_m, ".4f", "m", "n/a")
        + pm("generalized_static_margin_m", ".2g", "m"),
        "  critical thrust at q                 " + critical("critical_thrust_N"),
        "  critical tail axial force at q       "
        + critical("critical_tail_axial_force_N"),
    ] + (
        [f"  axial loads in the pull-up           {_READINGS[fs.terms['model']]}"]
        if fs.terms["crossflow"] and (fs.terms["drag"] or fs.terms["thrust"])
        else []
    )


_READINGS = {
    "pull-up": "drag along each station's relative wind (--model pull-up)",
    "lar12004": "along the tail's velocity (LAR-12004's reading)",
    "cg": "along the centre of gravity's velocity (--model cg)",
}


def _accuracy_line(rep: StabilityReport) -> str | None:
    err = rep.error_estimate
    if err is None:
        return None
    parts = []  # asymptotic estimates, not bounds (docs/accuracy.md)
    if err["q_div_Pa"] is not None:
        parts.append(f"q_div {err['q_div_Pa']:.2g} Pa")
    if err["flexible_m"] is not None:
        parts.append(f"flexible margin {err['flexible_m']:.2g} m")
    if not parts:
        return None
    if not all(
        math.isfinite(e) for e in (err["q_div_Pa"], err["flexible_m"]) if e is not None
    ):
        return "  " + _not_extrapolated(err)
    line = "  continuous limit, estimated errors: " + ", ".join(parts)
    if not err["converged"]:
        line += f" (rtol {err['rtol']:g} not reached)"
    return line


def stability_json(vehicle, rep: StabilityReport, q: float | None) -> str:
    """One JSON object with the classical and the powered-flight results."""
    div, sm, fs = rep.divergence, rep.margin, rep.flight
    flexible = sm.flexible if q is not None else None

    def flight(name):
        return getattr(fs, name)

    return json.dumps(
        {
            "vehicle": vehicle.name,
            "cna_s0_m2": _finite(div.cna_s0),
            "q_div_Pa": div.q_div,
            "q_Pa": q,
            "q_over_q_div": div.stability_index,
            "static_margin_rigid_m": sm.rigid,
            "static_margin_flexible_m": _finite(flexible),
            "x_cg_m": sm.x_cg,
            "x_cp_m": sm.x_cp,
            "length_m": sm.length,
            "max_diameter_m": sm.max_diameter,
            "statically_stable": div.statically_stable,
            "criteria": {
                "q_over_q_div_le_half": div.meets_criterion,
                "rigid_margin_ge_L_over_15": sm.meets_length_criterion,
                "rigid_margin_ge_max_diameter": sm.meets_diameter_criterion,
            },
            "critical_thrust_N": flight("critical_thrust_N"),
            "critical_tail_axial_force_N": flight("critical_tail_axial_force_N"),
            "lift_multiplier_div": flight("lift_multiplier_div"),
            "lift_multiplier_range_m": list(fs.lift_multiplier_range_m),
            "static_margin_rigid_all_terms_m": flight("static_margin_rigid_m"),
            "pitch_inertia_kgm2": flight("pitch_inertia_kgm2"),
            "short_period_rad_s": flight("short_period_rad_s"),
            "generalized_static_margin_m": flight("generalized_static_margin_m"),
            "critical_thrust_searched_N": flight("critical_thrust_searched_N"),
            "critical_tail_axial_force_searched_N": flight(
                "critical_tail_axial_force_searched_N"
            ),
            "flight_terms": flight("terms"),
            "error_estimate": rep.error_estimate,
            "flight_error_estimate": flight("error_estimate"),
        }
    )


def stability_text(
    vehicle, rep: StabilityReport, q: float | None, *, flight_flags: bool = False
) -> str:
    """The stability report as text; ``flight_flags``: a powered-flight option
    was given (then LAR-12004's quantities are printed even when no term is
    on)."""
    div, sm, fs = rep.divergence, rep.margin, rep.flight
    flexible = sm.flexible if q is not None else None
    qdiv = "does not diverge" if div.q_div is None else f"{div.q_div:.1f} Pa"
    at = (
        f"C_N_alpha S_0 = {div.cna_s0:.4f} m^2/rad"
        if math.isfinite(div.cna_s0)
        else "its distributed lift (continuous limit)"
    )
    lines = [
        f"{vehicle.name}: static aeroelastic stability at {at}",
        f"  divergence dynamic pressure q_div    {qdiv}",
    ]
    if getattr(vehicle, "kga", None) is not None:
        lines.insert(
            1,
            "  beam with shear deformation (kGA); rotary inertia does not "
            "enter static trim",
        )
    if q is None:
        lines.append("  flight dynamic pressure q            not given (use --q)")
    else:
        lines += [
            f"  flight dynamic pressure q            {q:.1f} Pa",
            f"  stability index q/q_div              {div.stability_index:.4f}"
            f"   (<= {STABILITY_INDEX_LIMIT:g}: {_mark(div.meets_criterion)})",
        ]
    lines += [
        f"  centre of gravity x_cg               {sm.x_cg:.4f} m",
        f"  centre of pressure x_cp (rigid)      {sm.x_cp:.4f} m",
        f"  rigid static margin x_cg - x_cp      {sm.rigid:.4f} m"
        f"   (>= L/15 = {sm.length_criterion:.4f} m: "
        f"{_mark(sm.meets_length_criterion)})",
    ]
    if sm.max_diameter is not None:
        lines.append(
            f"{'':39}(>= D_max = {sm.max_diameter:.4f} m: "
            f"{_mark(sm.meets_diameter_criterion)})"
        )
    if flexible is not None:
        past = div.q_div is not None and q is not None and q >= div.q_div
        lines.append(
            f"  flexible static margin at q          {flexible:.4f} m"
            + ("   (q >= q_div: past divergence, no stable trim)" if past else "")
        )
    accuracy = _accuracy_line(rep)
    if accuracy is not None:
        lines.append(accuracy)
    if not div.statically_stable:
        lines.append(
            "  warning: the rigid vehicle is statically unstable (x_cp forward of "
            "x_cg); q/q_div does not make it safe"
        )
    if rep.extended or flight_flags or not isinstance(vehicle, Vehicle):
        # (for lumped vehicles without flags the text stays as it was)
        lines += _flight_lines(fs)
    return "\n".join(lines)
