"""Loading vehicle folders: ``vehicle.toml`` and its tables, for both kinds.

A vehicle folder holds

* ``vehicle.toml``: name, description, ``[source]``, ``[stiffness]``, an
  optional ``[flight]`` table and ``[model] kind`` (``lumped``, the default,
  or ``distributed``);
* a lumped vehicle: ``stations.csv`` (station position, mass and optionally
  C_N_alpha S, the extended-model columns and each station's own pitch
  inertia), ``stiffness.csv`` (the flexural stiffness table EI(x), optionally
  the shear stiffness kappa G A on the same rows) and optionally
  ``joints.csv`` (elastic joints, position and rotational flexibility);
* a distributed vehicle: ``properties.csv`` (distributions per unit length,
  linear between rows, optionally kappa G A and rho I) and optionally
  ``joints.csv``.

This is the one place where units are handled (with :mod:`lvlib.io.units`);
everything in the model is SI.
"""

from __future__ import annotations

import math
import os
import stat
import tomllib
from pathlib import Path

import numpy as np

from ..errors import VehicleDataError
from ..model.distributed import DistributedVehicle
from ..model.messages import TYPED, quote, rename_columns
from ..model.vehicle import INTERPOLATIONS, SOURCE_KINDS, SPEED_RANGE, Vehicle
from .tables import number, os_reason, read_csv, read_text
from .units import FT, IN, LBF

#: Extended [flight] keys (issue 9): key -> (Vehicle field, factor to SI);
#: factor None marks a true/false switch.
FLIGHT_EXTENDED: dict[str, tuple[str, float | None]] = {
    "dynamic_pressure_psi": ("dynamic_pressure", LBF / IN**2),
    "thrust_N": ("thrust", 1.0),
    "thrust_lbf": ("thrust", LBF),
    "speed_m_s": ("speed", 1.0),
    "speed_ft_s": ("speed", FT),
    "speed_in_s": ("speed", IN),
    "base_drag_cd_s_m2": ("base_cd_s", 1.0),
    "base_drag_cd_s_in2": ("base_cd_s", IN**2),
    "crossflow": ("crossflow", None),
    "body_moment": ("body_moment", None),
}
#: Allowed values of ``[model] kind``.
MODEL_KINDS = ("lumped", "distributed")


def flight_extended(flight: dict, where: str) -> dict:
    """The extended [flight] keys as Vehicle keyword arguments, in SI.

    ``dynamic_pressure_psi`` is an alternative to ``dynamic_pressure_Pa``
    (giving both is an error); each other quantity may be given in one unit.
    """
    out: dict = {}
    given: dict[str, str] = {}
    if "dynamic_pressure_Pa" in flight:
        given["dynamic_pressure"] = "dynamic_pressure_Pa"
    for key, (name, factor) in FLIGHT_EXTENDED.items():
        if key not in flight:
            continue
        if name in given:
            raise VehicleDataError(
                f"{where}: {name} is given twice ({given[name]} and {key})"
            )
        given[name] = key
        val = flight[key]
        if factor is None:
            if not isinstance(val, bool):
                raise VehicleDataError(
                    f"{where}: {key} must be true or false (got {val!r})"
                )
            out[name] = val
            continue
        num = number(flight, key, where)
        strict = name in ("speed", "dynamic_pressure")
        if not math.isfinite(num) or num < 0 or (strict and num == 0):
            rel = ">" if strict else ">="
            raise VehicleDataError(
                f"{where}: {key} must be a number {rel} 0 (got {val!r})"
            )
        out[name] = num * factor
        lo, hi = SPEED_RANGE
        if name == "speed" and not lo <= out[name] <= hi:
            raise VehicleDataError(
                f"{where} {key} = {quote(val)} is out of range: the pitch-rate "
                f"crossflow's 1/U^2 needs {lo:g} <= U <= {hi:g} m/s"
            )
    return out


def _model_kind(meta: dict, toml_path: Path) -> str:
    """``[model] kind``: "lumped" (default) or "distributed"."""
    model = meta.get("model", {})
    if not isinstance(model, dict):
        raise VehicleDataError(f"{toml_path}: [model] must be a table")
    kind = model.get("kind", "lumped")
    if kind not in MODEL_KINDS:
        raise VehicleDataError(
            f"{toml_path}: [model] kind must be one of {', '.join(MODEL_KINDS)} "
            f"(got {kind!r})"
        )
    return kind


#: The keys vehicle.toml may hold, per table ("" is the top level).
_TOML_KEYS = {
    "": ("name", "description", "source", "stiffness", "flight", "model"),
    "source": ("kind", "reference", "notes"),
    "stiffness": ("interpolation",),
    "flight": ("dynamic_pressure_Pa", "mach", "max_diameter_m")
    + tuple(FLIGHT_EXTENDED),
    "model": ("kind",),
}


def _check_keys(meta: dict, toml_path: Path) -> None:
    """Reject unknown keys: a misspelt one would otherwise be silently unused."""
    for table, allowed in _TOML_KEYS.items():
        section = meta.get(table, {}) if table else meta
        if not isinstance(section, dict):
            continue  # reported where the table is read
        for key in section:
            if key not in allowed:
                where = f"[{table}] " if table else ""
                raise VehicleDataError(
                    f"{toml_path}: unknown key {where}{quote(key)} "
                    f"(expected one of {', '.join(allowed)})"
                )


def _read_meta(folder: Path) -> tuple[dict, Path]:
    """The folder's vehicle.toml, parsed strictly, with no unknown key."""
    try:
        is_dir = stat.S_ISDIR(os.stat(folder).st_mode)
    except (FileNotFoundError, NotADirectoryError):
        is_dir = False
    except (OSError, ValueError) as e:  # ValueError: a NUL byte in the path
        reason = os_reason(e) if isinstance(e, OSError) else "invalid path"
        raise VehicleDataError(f"{folder}: cannot access ({reason})") from None
    if not is_dir:
        raise VehicleDataError(f"{folder}: not a vehicle folder (no such directory)")
    toml_path = folder / "vehicle.toml"
    toml_text = read_text(toml_path)
    try:
        meta = tomllib.loads(toml_text)
    except tomllib.TOMLDecodeError as e:
        raise VehicleDataError(f"{toml_path}: malformed TOML ({e})") from None
    except (ValueError, OverflowError):  # int("1" + 5000 * "0") hits Python's limit
        raise VehicleDataError(
            f"{toml_path}: malformed TOML (a number has too many digits)"
        ) from None
    except RecursionError:
        raise VehicleDataError(
            f"{toml_path}: malformed TOML (arrays or tables nested too deeply)"
        ) from None
    _check_keys(meta, toml_path)
    return meta, toml_path


def _identity(meta: dict, toml_path: Path) -> tuple[str, str, dict]:
    """name, description and the [source] table (both kinds of vehicle)."""
    name = meta.get("name")
    if not isinstance(name, str) or not name:
        raise VehicleDataError(f"{toml_path}: 'name' (a string) is required")
    description = meta.get("description", "")
    if not isinstance(description, str):
        raise VehicleDataError(f"{toml_path}: 'description' must be a string")
    source = meta.get("source")
    if not isinstance(source, dict):
        raise VehicleDataError(f"{toml_path}: a [source] table is required")
    kind = source.get("kind")
    if kind not in SOURCE_KINDS:
        raise VehicleDataError(
            f"{toml_path}: [source] kind must be one of {', '.join(SOURCE_KINDS)} "
            f"(got {quote(kind)})"
        )
    return name, description, source


def _flight_table(meta: dict, toml_path: Path) -> tuple:
    """[flight]: q [Pa], Mach, D_max [m] and the extended keys in SI."""
    flight = meta.get("flight", {})
    if not isinstance(flight, dict):
        raise VehicleDataError(f"{toml_path}: [flight] must be a table")
    where = f"{toml_path}: [flight]"
    q = number(flight, "dynamic_pressure_Pa", where)
    mach = number(flight, "mach", where)
    dmax = number(flight, "max_diameter_m", where)
    extended = flight_extended(flight, where)
    return extended.pop("dynamic_pressure", q), mach, dmax, extended


def load_vehicle(path: str | Path) -> Vehicle | DistributedVehicle:
    """Load a vehicle folder.

    Parameters
    ----------
    path : str or Path
        Folder holding ``vehicle.toml``, ``stations.csv``, ``stiffness.csv``
        and optionally ``joints.csv``.

    Returns
    -------
    Vehicle or DistributedVehicle
        The vehicle in SI units: a :class:`lvlib.DistributedVehicle`
        when ``vehicle.toml`` declares ``[model] kind = "distributed"`` (the
        folder then holds ``properties.csv`` instead of ``stations.csv`` and
        ``stiffness.csv``), else a :class:`Vehicle`.

    Raises
    ------
    VehicleDataError
        For any bad input; the message names the file and, where there is
        one, the row and column.
    """
    folder = Path(path)
    meta, toml_path = _read_meta(folder)
    name, description, source = _identity(meta, toml_path)
    if _model_kind(meta, toml_path) == "distributed":
        return load_distributed(folder, meta)
    stiffness = meta.get("stiffness", {})
    if not isinstance(stiffness, dict):
        raise VehicleDataError(f"{toml_path}: [stiffness] must be a table")
    interpolation = stiffness.get("interpolation")
    if interpolation not in INTERPOLATIONS:
        raise VehicleDataError(
            f"{toml_path}: [stiffness] interpolation must be one of "
            f"{', '.join(INTERPOLATIONS)} (got {quote(interpolation)})"
        )
    q, mach, dmax, extended = _flight_table(meta, toml_path)

    stations = read_csv(folder / "stations.csv")
    stiff = read_csv(folder / "stiffness.csv")
    joints = read_csv(folder / "joints.csv", required=False)
    joint_x, _ = _joint_positions(joints, folder / "joints.csv", False)
    headers = {"stations.csv": stations["_headers"], "stiffness.csv": stiff["_headers"]}
    typed = {"stations.csv": stations["_typed"], "stiffness.csv": stiff["_typed"]}
    if joints is not None:
        headers["joints.csv"] = joints["_headers"]
        typed["joints.csv"] = joints["_typed"]
    token = TYPED.set(typed)
    try:
        return Vehicle(
            name=name,
            x=stations["x"],
            mass=stations["mass"],
            ei_x=stiff["x"],
            ei=stiff["ei"],
            interpolation=interpolation,
            joint_x=joint_x,
            joint_kappa=joints["kappa"] if joints else np.zeros(0),
            cna_s=stations.get("cna_s"),
            station_labels=stations.get("label"),
            joint_labels=joints.get("label") if joints else None,
            description=str(description),
            source=dict(source),
            dynamic_pressure=q,
            mach=mach,
            max_diameter=dmax,
            path=folder,
            cd_s=stations.get("cd_s"),
            cma_s=stations.get("cma_s"),
            diameter=stations.get("diameter"),
            kga=stiff.get("kga"),
            pitch_inertia=stations.get("pitch_inertia"),
            **extended,
        )
    except VehicleDataError as e:
        raise VehicleDataError(rename_columns(str(e), headers)) from None
    finally:
        TYPED.reset(token)


def load_distributed(
    folder: str | Path, meta: dict | None = None
) -> DistributedVehicle:
    """Load a distributed-property vehicle folder.

    Called by :func:`lvlib.load_vehicle` for folders whose ``vehicle.toml``
    declares ``[model] kind = "distributed"``.

    Parameters
    ----------
    folder : str or Path
        Folder holding ``vehicle.toml``, ``properties.csv`` and optionally
        ``joints.csv``.
    meta : dict, optional
        The parsed ``vehicle.toml`` (read from the folder when not given).

    Returns
    -------
    DistributedVehicle
        The vehicle in SI units.

    Raises
    ------
    VehicleDataError
        For bad input, naming the file and, where there is one, row and column.
    """
    folder = Path(folder)
    if meta is None:
        meta, toml_path = _read_meta(folder)
    else:
        toml_path = folder / "vehicle.toml"
    name, description, source = _identity(meta, toml_path)
    if "stiffness" in meta:
        raise VehicleDataError(
            f"{toml_path}: [stiffness] does not apply to a distributed vehicle "
            "(EI varies linearly between the rows of properties.csv)"
        )
    q, mach, dmax, extended = _flight_table(meta, toml_path)
    where = f"{toml_path}: [flight]"
    scalars = dict(dynamic_pressure=q, mach=mach, max_diameter=dmax)
    for key, val in scalars.items():
        if val is not None and not (math.isfinite(val) and val > 0):
            raise VehicleDataError(f"{where} {key} must be a number > 0 (got {val!r})")
    for f in folder.iterdir():
        if f.name in ("stations.csv", "stiffness.csv"):
            raise VehicleDataError(
                f"{f}: a distributed vehicle is given by properties.csv only "
                '(remove this file or declare [model] kind = "lumped")'
            )
    props = read_csv(folder / "properties.csv")
    joints = read_csv(folder / "joints.csv", required=False)
    joint_x, segments = _joint_positions(joints, folder / "joints.csv", True)
    headers = {"properties.csv": props["_headers"]}
    typed = {"properties.csv": props["_typed"]}
    if joints is not None:
        headers["joints.csv"] = joints["_headers"]
        typed["joints.csv"] = joints["_typed"]
    token = TYPED.set(typed)  # messages quote values as typed
    try:
        return DistributedVehicle(
            name=name,
            x=props["x"],
            mass_per_length=props["mass_per_length"],
            ei=props["ei"],
            dcna_s_dx=props.get("dcna_s_dx"),
            dcd_s_dx=props.get("dcd_s_dx"),
            diameter=props.get("diameter"),
            k1=props.get("k1"),
            k2=props.get("k2"),
            kga=props.get("kga"),
            rotary_inertia=props.get("rotary_inertia"),
            joint_x=joint_x,
            joint_kappa=joints["kappa"] if joints else np.zeros(0),
            joint_labels=joints.get("label") if joints else None,
            joint_segments=segments,
            description=description,
            source=dict(source),
            path=folder,
            **scalars,
            **extended,
            headers=headers,
        )
    except VehicleDataError as e:
        raise VehicleDataError(rename_columns(str(e), headers)) from None
    finally:
        TYPED.reset(token)


def _joint_positions(joints, path: Path, distributed: bool):
    """Joint positions [m] from joints.csv, and for a distributed vehicle the
    segments [aft, forward] of joints spread over one (None if none).

    A row gives a point joint by ``x``, or (distributed vehicles only) a joint
    whose flexibility is spread over a segment by ``x_aft`` and ``x_fwd``, as
    the NASA decks define their joints; one kind per file.
    """
    if joints is None:
        return np.zeros(0), None
    has = {q for q in ("x", "x_aft", "x_fwd") if q in joints}
    if has == {"x"}:
        return joints["x"], None
    names = "x_m, x_in or x_ft"
    if not has:
        raise VehicleDataError(
            f"{path}: missing column x ({names}), or x_aft and x_fwd for a joint "
            "spread over a segment"
        )
    if not distributed:
        raise VehicleDataError(
            f"{path}: columns x_aft and x_fwd (a joint spread over a segment) are "
            "for distributed vehicles (properties.csv); a lumped vehicle's joint "
            f"is at a point: give x ({names})"
        )
    if "x" in has:
        raise VehicleDataError(
            f"{path}: give x (point joints) or x_aft and x_fwd (joints spread "
            "over a segment), not both"
        )
    if has != {"x_aft", "x_fwd"}:
        missing = ({"x_aft", "x_fwd"} - has).pop()
        raise VehicleDataError(
            f"{path}: column {missing} is missing (x_aft needs "
            "x_fwd and the other way round)"
        )
    seg = np.column_stack([joints["x_aft"], joints["x_fwd"]])
    return seg.mean(axis=1), seg
