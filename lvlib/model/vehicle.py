"""The lumped vehicle model (:class:`Vehicle`) and its validation.

Everything inside :class:`Vehicle` is SI; the folder format and its units are
read by :mod:`lvlib.io`.
"""

from __future__ import annotations

import contextlib
import math
import re
from dataclasses import KW_ONLY, dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

from ..errors import VehicleDataError
from .messages import (
    SIGN_RULES,
    TYPED,
    as_typed,
    fmt,
    quote,
    rename_columns,
    typed_position,
)

__all__ = [
    "FLIGHT_FLEXIBILITY_MAX",
    "INTERPOLATIONS",
    "SOURCE_KINDS",
    "SPEED_RANGE",
    "Vehicle",
    "VehicleBase",
    "beam_variant",
    "check_flight_scales",
    "crossflow_factor",
    "validate_joints",
]

#: Allowed values of ``[source] kind``.
SOURCE_KINDS = ("transcribed", "reconstructed", "representative", "verification")
#: Allowed values of ``[stiffness] interpolation``.
INTERPOLATIONS = ("step", "linear")
#: Largest flexibility coefficient scale L^2 (int dx/EI + sum kappa) [m/N] the
#: powered-flight problem, assembled in SI units, is given (see
#: :func:`check_flight_scales`).
FLIGHT_FLEXIBILITY_MAX = 1e140
#: Flight speeds [m/s] whose 1/U^2 (the crossflow's factor) double precision
#: holds with room to spare.
SPEED_RANGE = (1e-150, 1e150)
#: The fields of a :class:`Vehicle` that each file of its folder gives
#: (:func:`lvlib.load_vehicle`).
FILE_FIELDS = {
    "stations.csv": (
        "x",
        "mass",
        "cna_s",
        "station_labels",
        "cd_s",
        "cma_s",
        "diameter",
        "pitch_inertia",
    ),
    "stiffness.csv": ("ei_x", "ei", "kga"),
    "joints.csv": ("joint_x", "joint_kappa", "joint_labels"),
    "vehicle.toml": (
        "interpolation",
        "dynamic_pressure",
        "mach",
        "max_diameter",
        "thrust",
        "speed",
        "base_cd_s",
        "crossflow",
        "body_moment",
    ),
}
# A message's place in a file of a vehicle changed after loading (its
# _where), after "vehicle NAME "
_CHANGED = (
    r", changed after loading from (?P<file>.*?"
    r"(?P<fname>stations\.csv|stiffness\.csv|joints\.csv|vehicle\.toml))"
    r"(?:, row (?P<row>\d+))?(?:, column (?P<col>\w+))?"
)
# a file's column -> the Vehicle's field
_FIELD = {
    "stiffness.csv": {"x": "ei_x"},
    "joints.csv": {"x": "joint_x", "kappa": "joint_kappa"},
}


@dataclass(frozen=True, eq=False, kw_only=True)
class VehicleBase:
    """The fields that lumped and distributed vehicles share (keyword-only).

    Attributes
    ----------
    joint_x : ndarray, shape (J,)
        Elastic joint positions c_u [m].
    joint_kappa : ndarray, shape (J,)
        Joint rotational flexibility kappa_u [rad/(N m)], >= 0.
    joint_labels : tuple of str or None
        Optional joint names (the ``label`` column of joints.csv).
    description : str
        Free text.
    source : dict
        ``kind``, ``reference``, ``notes`` from ``[source]``.
    dynamic_pressure : float or None
        Flight dynamic pressure q [Pa] at the analysed point.
    mach : float or None
        Flight Mach number at the analysed point.
    max_diameter : float or None
        Maximum body diameter D_max [m].
    path : Path or None
        Folder the vehicle was loaded from.
    thrust : float or None
        Thrust T at the tail along the tail's axis [N], >= 0.
    speed : float or None
        Flight speed U [m/s], > 0 (for the pitch-rate crossflow).
    base_cd_s : float or None
        Base drag C_D S at the tail [m^2], >= 0.
    crossflow : bool
        Include the crossflow of the pitch rate in a steady pull-up.
    body_moment : bool
        Include the distributed aerodynamic couple.
    """

    joint_x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_kappa: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_labels: tuple[str, ...] | None = None
    description: str = ""
    source: dict = field(default_factory=dict)
    dynamic_pressure: float | None = None
    mach: float | None = None
    max_diameter: float | None = None
    path: Path | None = None
    thrust: float | None = None
    speed: float | None = None
    base_cd_s: float | None = None
    crossflow: bool = False
    body_moment: bool = False

    @property
    def length(self) -> float:
        """Distance from the first station (or row) to the last [m]."""
        return float(self.x[-1] - self.x[0])

    def _where(self, fname: str) -> str:
        return str(self.path / fname) if self.path is not None else fname


@dataclass(frozen=True, eq=False)
class Vehicle(VehicleBase):
    """A launch vehicle as a discrete-mass beam, in SI units.

    Stations are numbered 0 ... p-1 from the aft end (tail, fins) forward;
    the vehicle flies toward +x.  Influence coefficients are taken for the
    beam clamped at station 0.

    Attributes
    ----------
    name : str
        Short name of the vehicle.
    x : ndarray, shape (p,)
        Station positions [m], strictly increasing.
    mass : ndarray, shape (p,)
        Lumped station masses [kg], all > 0.
    ei_x : ndarray, shape (k,)
        Positions of the stiffness table rows [m].
    ei : ndarray, shape (k,)
        Flexural stiffness EI at ``ei_x`` [N m^2], all > 0.
    interpolation : {"step", "linear"}
        ``"step"``: row i's EI holds from ``ei_x[i]`` up to ``ei_x[i+1]``
        (the last row to the forward end).  ``"linear"``: EI varies linearly
        between rows; two rows at the same x make a jump.
    joint_x : ndarray, shape (J,)
        Elastic joint positions c_u [m].  A station exactly at a joint
        belongs to the aft side.
    joint_kappa : ndarray, shape (J,)
        Joint rotational flexibility kappa_u [rad/(N m)], >= 0.
    cna_s : ndarray, shape (p,) or None
        Aerodynamic coefficient (C_N_alpha S)_r [m^2/rad]; ``cna_s[0]`` is the
        tail panel (fins plus aft body).  May be negative (boattails).
    station_labels : tuple of str or None
        Optional names from the ``label`` column (for figures and tables).
    joint_labels, description, source, dynamic_pressure, mach, max_diameter, path
        As for :class:`VehicleBase` (the fields both kinds share).
    cd_s : ndarray, shape (p,) or None
        Axial drag coefficient (C_D S)_r of each station [m^2] (extended
        model: loads the body axially; no transverse component).
    cma_s : ndarray, shape (p,) or None
        Integral over each station's share of the body-couple coefficient
        s = D D' dC_N_alpha S/dx / 4 [m^3/rad]; the station's couple is
        q cma_s alpha, nose-up (the sense of a positive slope).
    diameter : ndarray, shape (p,) or None
        Body diameter at each station [m].
    thrust, speed, base_cd_s, crossflow, body_moment
        The extended flight fields, as for :class:`VehicleBase` (the body
        couple is ``cma_s``).
    kga : ndarray, shape (k,) or None
        Shear stiffness kappa G A at ``ei_x`` [N], all > 0, with EI's
        interpolation (the ``kga`` column of stiffness.csv).  None: no shear
        deformation (kappa G A infinite), the Euler-Bernoulli beam.
    pitch_inertia : ndarray, shape (p,) or None
        Each station's own pitch inertia about its centre [kg m^2], >= 0
        (the ``pitch_inertia`` column of stations.csv).  None: no rotary
        inertia.
    loaded : dict or None
        What each file of the folder gave (set by :func:`lvlib.load_vehicle`,
        carried by ``dataclasses.replace``; None for a vehicle built in
        code).  Error messages name a file, its row and its column only while
        the fields from that file still hold what was read; for a vehicle
        changed after loading they name the vehicle, the file it was changed
        from, and the station (x = ... m) or array element and the field.
    """

    name: str
    x: np.ndarray
    mass: np.ndarray
    ei_x: np.ndarray
    ei: np.ndarray
    interpolation: Literal["step", "linear"] = "step"
    _: KW_ONLY
    cna_s: np.ndarray | None = None
    station_labels: tuple[str, ...] | None = None
    # extended model (issue 9); None/False leaves today's vehicles unchanged
    cd_s: np.ndarray | None = None
    cma_s: np.ndarray | None = None
    diameter: np.ndarray | None = None
    # Timoshenko beam (issue 18); None leaves the Euler-Bernoulli beam
    kga: np.ndarray | None = None
    pitch_inertia: np.ndarray | None = None
    #: The fields as read from the folder's files (set while
    #: :func:`lvlib.load_vehicle` builds the vehicle; ``dataclasses.replace``
    #: carries it): messages name a file, its rows and columns only while
    #: the fields from that file still hold what was read.
    loaded: dict | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        read = {  # the arrays read from the files, kept as they are
            n: a for f in FILE_FIELDS for n, a in (self.loaded or {}).get(f, {}).items()
        }

        def arr(v):
            if v is read.get(name) and isinstance(v, np.ndarray):
                if v.ndim == 1 and v.dtype == float and not v.flags.writeable:
                    return v  # the (read-only) array read from the file
            a = np.array(v, dtype=float, copy=True).reshape(-1)
            a.flags.writeable = False
            return a

        for name in ("x", "mass", "ei_x", "ei", "joint_x", "joint_kappa"):
            object.__setattr__(self, name, arr(getattr(self, name)))
        if self.cna_s is not None:
            name = "cna_s"
            object.__setattr__(self, "cna_s", arr(self.cna_s))
        for name in ("cd_s", "cma_s", "diameter", "kga", "pitch_inertia"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, arr(getattr(self, name)))
        typed = TYPED.get()
        if self.loaded is None and self.path is not None and typed:
            # built by load_vehicle: keep what each file gave, and its headers
            loaded = {
                f: {n: getattr(self, n) for n in FILE_FIELDS[f]} for f in FILE_FIELDS
            }
            loaded["headers"] = {
                f: {q: h for q, (h, _) in cols.items()} for f, cols in typed.items()
            }
            object.__setattr__(self, "loaded", loaded)
        # the files whose fields no longer hold what was read (immutable)
        changed = {f for f in FILE_FIELDS if not self._as_loaded(f, FILE_FIELDS[f])}
        object.__setattr__(self, "_changed", frozenset(changed))
        with self._honest_errors():
            _validate(self)
            _validate_extended(self)
            _validate_timoshenko(self)

    @contextlib.contextmanager
    def _honest_errors(self):
        """Within it, a VehicleDataError is raised again as :meth:`_honest`
        says it of this vehicle (its validation, and every lumped solver:
        :func:`lvlib.model.continuous`, :func:`lvlib.assess`)."""
        try:
            yield
        except VehicleDataError as e:
            honest = self._honest(e)
            if honest is e:
                raise
            raise honest from None

    def _where(self, fname: str) -> str:
        """The file a message names; for a vehicle changed after loading
        (a field from ``fname`` no longer holds what was read), the vehicle,
        changed after loading from that file (:meth:`_honest` then says
        which station or element, and which field)."""
        where = super()._where(fname)
        if self._as_loaded(fname):
            return where
        return f"vehicle {self.name}, changed after loading from {where}"

    def _as_loaded(self, fname: str, names: tuple[str, ...] | None = None) -> bool:
        """False if one of the fields ``names`` (default: all) that ``fname``
        gave differs from what was read; True for a vehicle built in code."""
        read = (self.loaded or {}).get(fname)
        if self.path is None or read is None:
            return True
        if names is None:
            return fname not in self._changed
        for name in names:
            if name not in read:  # not a field this file gave
                return False
            a, b = getattr(self, name), read[name]
            if a is b:
                continue
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if a is None or b is None or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    def _honest(self, error: VehicleDataError) -> VehicleDataError:
        """``error`` with each "row R, column C" of a file this vehicle was
        changed after loading from said honestly: where the column's values
        and the rows' positions are still the file's, the file, row and
        column as typed; else station k (x = ... m) and the field, or the
        field's element (``ei[k]``, ``joint_kappa[k]``), whose value was
        never in the file.  A column a solver names by its quantity ("column
        cna_s:") of a file whose values are still the vehicle's is named as
        typed there ("column cna_s_m2:").  ``error`` itself where nothing
        changes."""
        headers = (self.loaded or {}).get("headers", {})

        def place(m: re.Match) -> str:
            fname, row, col = m["fname"], m["row"], m["col"]
            name = _FIELD.get(fname, {}).get(col, col) if col else None
            x_name = {"stations.csv": "x", "stiffness.csv": "ei_x"}.get(
                fname, "joint_x"
            )
            if name and self._as_loaded(fname, (name, x_name)):
                row_ = f", row {row}" if row else ""
                typed = headers.get(fname, {}).get(col, col)
                return f"{m['file']}{row_}, column {typed}"
            out = f"vehicle {self.name}, changed after loading from {m['file']}"
            if row is not None:
                k = int(row) - 1
                xs = getattr(self, x_name)
                at = f" ({x_name} = {fmt(xs[k])} m)" if 0 <= k < xs.size else ""
                if fname == "stations.csv":
                    out += f", station {k}{at}"
                else:
                    return f"{out}, {name or 'row'}[{k}]{at}"
            return out + (f", {name}" if name else "")

        changed = re.compile(f"vehicle {re.escape(self.name)}{_CHANGED}")
        message = changed.sub(place, str(error))
        # a file's column named by the quantity (a solver's message) is named
        # as typed where the file's values are still the vehicle's
        unchanged = {f: h for f, h in headers.items() if self._as_loaded(f)}
        message = rename_columns(message, unchanged)
        return error if message == str(error) else VehicleDataError(message)

    # -- derived quantities -------------------------------------------------
    @property
    def n_stations(self) -> int:
        """Number of stations p."""
        return self.x.size

    @property
    def total_mass(self) -> float:
        """Total mass M [kg]."""
        return float(self.mass.sum())

    @property
    def x_cg(self) -> float:
        """Centre of gravity [m], in the coordinates of ``x``."""
        return float(self.mass @ self.x / self.mass.sum())

    @property
    def radius_of_gyration(self) -> float:
        """Radius of gyration about the centre of gravity [m]."""
        d = self.x - self.x_cg
        return float(np.sqrt(self.mass @ d**2 / self.mass.sum()))

    # -- variants -----------------------------------------------------------
    def with_cna_s0(self, cna_s0: float) -> Vehicle:
        """Copy with the tail-panel coefficient C_0 replaced.

        Parameters
        ----------
        cna_s0 : float
            New (C_N_alpha S)_0 of station 0 [m^2/rad].

        Returns
        -------
        Vehicle
            The same vehicle with ``cna_s[0] = cna_s0``.
        """
        if self.cna_s is None:
            raise VehicleDataError(f"{self._where('stations.csv')}: no cna_s column")
        c = self.cna_s.copy()
        c[0] = float(cna_s0)
        return replace(self, cna_s=c)

    def shifted(self, dx: float) -> Vehicle:
        """Copy with every position moved by ``dx`` (a change of origin).

        Parameters
        ----------
        dx : float
            Shift of stations, stiffness rows and joints [m].

        Returns
        -------
        Vehicle
            The same physical vehicle in shifted coordinates; no result of
            the solvers may change except positions such as x_cg and x_cp.
        """
        return replace(
            self, x=self.x + dx, ei_x=self.ei_x + dx, joint_x=self.joint_x + dx
        )

    def __repr__(self) -> str:
        return (
            f"Vehicle({self.name!r}, p={self.n_stations}, L={self.length:.4g} m, "
            f"M={self.total_mass:.4g} kg, joints={self.joint_x.size})"
        )


def _validate(v: Vehicle) -> None:
    """Check a vehicle's arrays; raise VehicleDataError naming file/row/column."""
    st, sf = v._where("stations.csv"), v._where("stiffness.csv")
    at = typed_position

    p = v.x.size
    if p < 3:
        raise VehicleDataError(f"{st}: at least 3 stations are needed (got {p})")
    if v.mass.size != p:
        raise VehicleDataError(f"{st}: {v.mass.size} masses for {p} stations")
    for arr_, fname, col in (
        (v.x, st, "x"),
        (v.mass, st, "mass"),
        (v.ei_x, sf, "x"),
        (v.ei, sf, "ei"),
    ):
        bad = np.flatnonzero(~np.isfinite(arr_))
        if bad.size:
            raise VehicleDataError(
                f"{fname}, row {bad[0] + 1}, column {col}: value is not finite"
            )
    if v.station_labels is not None and len(v.station_labels) != p:
        raise VehicleDataError(f"{st}: {len(v.station_labels)} labels for {p} rows")
    if v.cna_s is not None:
        if v.cna_s.size != p:
            raise VehicleDataError(
                f"{st}: {v.cna_s.size} cna_s values for {p} stations"
            )
        bad = np.flatnonzero(~np.isfinite(v.cna_s))
        if bad.size:
            raise VehicleDataError(
                f"{st}, row {bad[0] + 1}, column cna_s: value is not finite"
            )
    bad = np.flatnonzero(np.diff(v.x) <= 0)
    if bad.size:
        i = bad[0] + 1
        raise VehicleDataError(
            f"{st}, row {i + 1}, column x: stations must be strictly increasing "
            f"({at('stations.csv', i, v.x[i])} after "
            f"{at('stations.csv', i - 1, v.x[i - 1])})"
        )
    with np.errstate(over="ignore"):
        total_mass = v.mass.sum()
    if not np.isfinite(total_mass):
        raise VehicleDataError(f"{st}, column mass: the total mass overflows")
    bad = np.flatnonzero(~SIGN_RULES["mass"].test(v.mass))
    if bad.size:
        raise VehicleDataError(
            f"{st}, row {bad[0] + 1}, column mass: {SIGN_RULES['mass'].message} "
            f"(got {fmt(v.mass[bad[0]])})"
        )
    if v.interpolation not in INTERPOLATIONS:
        raise VehicleDataError(
            f"{v._where('vehicle.toml')}: [stiffness] interpolation must be one of "
            f"{', '.join(INTERPOLATIONS)} (got {quote(v.interpolation)})"
        )
    if v.ei.size != v.ei_x.size or v.ei.size == 0:
        raise VehicleDataError(f"{sf}: the stiffness table needs x and EI rows")
    bad = np.flatnonzero(~SIGN_RULES["ei"].test(v.ei))
    if bad.size:
        raise VehicleDataError(
            f"{sf}, row {bad[0] + 1}, column ei: {SIGN_RULES['ei'].message} "
            f"(got {fmt(v.ei[bad[0]])})"
        )
    _check_compliance(v, v.ei, "ei", "EI")
    d = np.diff(v.ei_x)
    bad = np.flatnonzero(d <= 0 if v.interpolation == "step" else d < 0)
    if bad.size:
        i = bad[0] + 1
        what = "strictly increasing" if v.interpolation == "step" else "non-decreasing"
        raise VehicleDataError(
            f"{sf}, row {i + 1}, column x: x must be {what} "
            f"({at('stiffness.csv', i, v.ei_x[i])} after "
            f"{at('stiffness.csv', i - 1, v.ei_x[i - 1])})"
        )
    if v.ei_x[0] > v.x[0]:
        raise VehicleDataError(
            f"{sf}, row 1, column x: the stiffness table starts at "
            f"{at('stiffness.csv', 0, v.ei_x[0])}, aft of the first station "
            f"({at('stations.csv', 0, v.x[0])}); it must cover every station"
        )
    if v.interpolation == "linear" and v.ei_x[-1] < v.x[-1]:
        raise VehicleDataError(
            f"{sf}, row {v.ei_x.size}, column x: the stiffness table ends at "
            f"{at('stiffness.csv', -1, v.ei_x[-1])}, aft of the last station "
            f"({at('stations.csv', -1, v.x[-1])}); it must cover every station"
        )
    validate_joints(v, "stations.csv")
    for name, key in (
        ("dynamic_pressure", "dynamic_pressure_Pa"),
        ("mach", "mach"),
        ("max_diameter", "max_diameter_m"),
    ):
        val = getattr(v, name)
        if val is not None and not (math.isfinite(val) and val > 0):
            raise VehicleDataError(
                f"{v._where('vehicle.toml')}: [flight] {key} must be a number > 0 "
                f"(got {quote(val)})"
            )


def validate_joints(v, rows_file: str) -> None:
    """Check the joint table of ``v`` (a Vehicle or a DistributedVehicle):
    x and kappa both given and finite, each joint inside the vehicle (whose
    ends are quoted from ``rows_file``, as typed), kappa >= 0 and one label
    per joint."""
    jf, J = v._where("joints.csv"), "joints.csv"
    if v.joint_x.size != v.joint_kappa.size:
        raise VehicleDataError(f"{jf}: joints need both x and kappa")
    for arr_, col in ((v.joint_x, "x"), (v.joint_kappa, "kappa")):
        bad = np.flatnonzero(~np.isfinite(arr_))
        if bad.size:
            raise VehicleDataError(
                f"{jf}, row {bad[0] + 1}, column {col}: value is not finite"
            )
    at = typed_position
    bad = np.flatnonzero((v.joint_x < v.x[0]) | (v.joint_x > v.x[-1]))
    if bad.size:
        # the vehicle's extent comes from rows_file: say so when it was
        # changed after loading (the joint itself is still the file's)
        changed = rows_file in getattr(v, "_changed", ())
        extent = f"; {v._where(rows_file)}" if changed else ""
        raise VehicleDataError(
            f"{jf}, row {bad[0] + 1}, column x: joint at "
            f"{at(J, bad[0], v.joint_x[bad[0]])} is outside the vehicle "
            f"({at(rows_file, 0, v.x[0])} to {at(rows_file, -1, v.x[-1])}{extent})"
        )
    bad = np.flatnonzero(~SIGN_RULES["kappa"].test(v.joint_kappa))
    if bad.size:
        raise VehicleDataError(
            f"{jf}, row {bad[0] + 1}, column kappa: {SIGN_RULES['kappa'].message} "
            f"(got {as_typed(J, 'kappa', bad[0], v.joint_kappa[bad[0]])})"
        )
    n = v.joint_x.size
    if v.joint_labels is not None and len(v.joint_labels) != n:
        raise VehicleDataError(f"{jf}: {len(v.joint_labels)} labels for {n} rows")


def _validate_extended(v: Vehicle) -> None:
    """Check the optional extended-model fields (issue 9)."""
    st = v._where("stations.csv")
    p = v.x.size
    for name in ("cd_s", "cma_s", "diameter"):
        a = getattr(v, name)
        if a is None:
            continue
        if a.size != p:
            raise VehicleDataError(f"{st}: {a.size} {name} values for {p} stations")
        rule = SIGN_RULES.get(name)  # cma_s has none (a couple of either sense)
        bad = np.flatnonzero(
            ~np.isfinite(a) | (~rule.test(a) if rule is not None else False)
        )
        if bad.size:
            what = "must be finite" + ("" if rule is None else f" and {rule.relation}")
            raise VehicleDataError(
                f"{st}, row {bad[0] + 1}, column {name}: {name} {what} "
                f"(got {a[bad[0]]:g})"
            )
    toml = v._where("vehicle.toml")
    for name, key, low, strict in (
        ("thrust", "thrust_N", 0.0, False),
        ("speed", "speed_m_s", 0.0, True),
        ("base_cd_s", "base_drag_cd_s_m2", 0.0, False),
    ):
        val = getattr(v, name)
        if val is None:
            continue
        ok = (
            not isinstance(val, bool)
            and isinstance(val, (int, float, np.floating, np.integer))
            and math.isfinite(val)
            and (val > low if strict else val >= low)
        )
        if not ok:
            rel = ">" if strict else ">="
            raise VehicleDataError(
                f"{toml}: [flight] {key} must be a number {rel} 0 (got {val!r})"
            )
        object.__setattr__(v, name, float(val))
    for name in ("crossflow", "body_moment"):
        if not isinstance(getattr(v, name), (bool, np.bool_)):
            raise VehicleDataError(
                f"{toml}: [flight] {name} must be true or false "
                f"(got {getattr(v, name)!r})"
            )
        object.__setattr__(v, name, bool(getattr(v, name)))


def _validate_timoshenko(v: Vehicle) -> None:
    """Check the optional shear stiffness and pitch inertias (issue 18)."""
    for a, fname, col, n in (
        (v.kga, "stiffness.csv", "kga", v.ei.size),
        (v.pitch_inertia, "stations.csv", "pitch_inertia", v.x.size),
    ):
        if a is None:
            continue
        rule, what = SIGN_RULES[col].test, SIGN_RULES[col].relation
        where = v._where(fname)
        if a.size != n:
            raise VehicleDataError(f"{where}: {a.size} {col} values for {n} rows")
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise VehicleDataError(
                f"{where}, row {bad[0] + 1}, column {col}: value is not finite"
            )
        bad = np.flatnonzero(~rule(a))
        if bad.size:
            raise VehicleDataError(
                f"{where}, row {bad[0] + 1}, column {col}: {col} must be {what} "
                f"(got {as_typed(fname, col, bad[0], a[bad[0]])})"
            )
    if v.kga is not None:
        _check_compliance(v, v.kga, "kga", "kGA")


def _check_compliance(v: Vehicle, a: np.ndarray, col: str, name: str) -> None:
    """Refuse a stiffness column whose compliance 1/a overflows (naming
    stiffness.csv, the row and the column, the value as typed)."""
    with np.errstate(over="ignore", divide="ignore"):
        bad = np.flatnonzero(~np.isfinite(1.0 / a))
    if bad.size:
        raise VehicleDataError(
            f"{v._where('stiffness.csv')}, row {bad[0] + 1}, column {col}: "
            f"{name} = {as_typed('stiffness.csv', col, bad[0], a[bad[0]])} is too "
            f"small for double precision (its flexibility 1/{name} overflows)"
        )


def beam_variant(vehicle, *, shear: bool = True, rotary_inertia: bool = True):
    """The same vehicle with shear deformation or rotary inertia switched off.

    The four beam models of a Timoshenko study (Euler-Bernoulli, rotary
    inertia only, shear only, both) come from one vehicle this way; every
    solver then sees the chosen model.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle.
    shear : bool, optional
        Keep the shear stiffness kappa G A (default True).  False drops it:
        kappa G A infinite.
    rotary_inertia : bool, optional
        Keep the pitch inertia of the sections (default True).  False drops
        it.

    Returns
    -------
    Vehicle or DistributedVehicle
        The same kind of vehicle; ``vehicle`` itself when nothing changes.
    """
    inertia = "pitch_inertia" if isinstance(vehicle, Vehicle) else "rotary_inertia"
    drop = {}
    if not shear and getattr(vehicle, "kga", None) is not None:
        drop["kga"] = None
    if not rotary_inertia and getattr(vehicle, inertia, None) is not None:
        drop[inertia] = None
    return replace(vehicle, **drop) if drop else vehicle


def crossflow_factor(v: Vehicle, speed: float | None, given: bool) -> float:
    """The crossflow's 1/U^2 [s^2/m^2] for a flight speed U [m/s], refusing a
    speed it cannot be formed of in double precision (issue 20: 1e-300 m/s
    gave 'float division by zero', 1e200 m/s 'Numerical result out of
    range').

    Parameters
    ----------
    v : Vehicle
        The vehicle (for the file name in messages).
    speed : float or None
        The flight speed U [m/s].
    given : bool
        True when ``speed`` came from the caller (the ``speed`` argument,
        ``--speed``), False when from the file's ``[flight]`` table.

    Returns
    -------
    float
        1/U^2, finite and > 0.

    Raises
    ------
    VehicleDataError
        Naming ``vehicle.toml, [flight] crossflow`` (no speed), or the speed's
        source and the range of U whose 1/U^2 double precision holds.
    """
    if speed is None or not (math.isfinite(speed) and speed > 0):
        raise VehicleDataError(
            f"{v._where('vehicle.toml')}, [flight] crossflow: the pitch-rate "
            "crossflow needs a flight speed > 0 m/s (give [flight] speed_m_s "
            "or --speed, or switch the crossflow off)"
        )
    u = float(speed)
    lo, hi = SPEED_RANGE
    if not lo <= u <= hi:
        key = (
            "the speed argument (--speed)"
            if given
            else f"{v._where('vehicle.toml')}, [flight] speed_m_s"
        )
        raise VehicleDataError(
            f"{key} = {fmt(u)} m/s is out of range for the pitch-rate "
            f"crossflow: its factor 1/U^2 is outside double precision (U must "
            f"lie between {lo:g} and {hi:g} m/s; or switch the crossflow off)"
        )
    return 1.0 / (u * u)


def check_flight_scales(v: Vehicle, joints: bool = True) -> None:
    """Refuse a structure whose powered-flight problem overflows double
    precision.

    The powered-flight pencils are assembled in SI units, from flexibility
    coefficients of about F L^2 [m/N], F = int dx/EI + sum kappa the
    structure's rotation per unit moment (the integral exact for the table's
    interpolation, everything in logarithms).  Their products overflow once
    F L^2 passes about 1e150 m/N: every EI of RAM III times 1e-160 (F L^2 =
    3e157) gave numpy's 'Array must not contain infs or NaNs', times 1e-150
    (3e147) still answered (issue 20: EI times 1e-200 and kappa times 1e200,
    while lvlib.assess, nondimensional, answers).  Above
    ``FLIGHT_FLEXIBILITY_MAX`` (1e140 m/N, a margin of 1e8 below that) the
    data are refused, naming what makes the structure so flexible.

    Parameters
    ----------
    v : Vehicle
        The lumped vehicle.
    joints : bool, optional
        Whether the joints are elastic (False: rigid, their kappa not counted).

    Raises
    ------
    VehicleDataError
        Naming the stiffness row with the largest share of int dx/EI, or the
        softest joint when the joints dominate, and the size of F L^2.
    """
    L = v.length
    log_seg, rows = _log10_compliance(v)
    i = int(rows[np.argmax(log_seg)]) if log_seg.size else 0
    log_beam = _log10_sum(log_seg)
    kappa = v.joint_kappa if joints else np.zeros(0)
    j = int(np.argmax(kappa)) if kappa.size and kappa.max() > 0 else None
    with np.errstate(divide="ignore"):
        log_joint = _log10_sum(np.log10(kappa))
    log_f = _log10_sum(np.array([log_beam, log_joint])) + 2 * math.log10(L)
    if log_f <= math.log10(FLIGHT_FLEXIBILITY_MAX):
        return
    if log_beam >= log_joint:
        soft = (
            f"{v._where('stiffness.csv')}, row {i + 1}, column ei "
            f"(EI = {fmt(v.ei[i])} N m^2)"
        )
    else:
        soft = (
            f"{v._where('joints.csv')}, row {j + 1}, column kappa "
            f"(kappa = {fmt(kappa[j])} rad/(N m))"
        )
    e = math.floor(log_f)
    raise VehicleDataError(
        f"{soft}: the structure is so flexible that its flexibility "
        f"coefficients, L^2 (int dx/EI + sum kappa) = {10 ** (log_f - e):.1f}e{e} "
        f"m/N, are beyond what the powered-flight problem (assembled in SI "
        f"units) holds in double precision (at most "
        f"1e{math.log10(FLIGHT_FLEXIBILITY_MAX):.0f} m/N); check the units of EI "
        "and kappa"
    )


def _log10_sum(logs: np.ndarray) -> float:
    """log10 of the sum of 10**logs, without overflow (-inf for no terms)."""
    logs = np.asarray(logs, dtype=float)
    if not logs.size or not np.isfinite(logs).any():
        return -math.inf
    top = float(logs.max())
    return top + math.log10(float(np.sum(10.0 ** (logs - top))))


def _log10_compliance(v: Vehicle) -> tuple[np.ndarray, np.ndarray]:
    """log10 of each stiffness-table segment's int dx/EI [rad/(N m)] over the
    stations' span (exact: h / EI for a step table, h ln(e0/e1) / (e0 - e1)
    for a linear one), by logarithms so that nothing overflows, and the row
    of each segment's smaller EI."""
    tx = np.clip(v.ei_x, v.x[0], v.x[-1])
    if v.interpolation == "step":
        h = np.diff(np.append(tx, v.x[-1]))
        keep = h > 0
        with np.errstate(divide="ignore"):
            out = np.log10(h[keep]) - np.log10(v.ei[keep])
        return out, np.flatnonzero(keep)
    h = np.diff(tx)
    keep = np.flatnonzero(h > 0)
    e0, e1 = v.ei[keep], v.ei[keep + 1]
    l0, l1 = np.log(e0), np.log(e1)
    big = np.maximum(e0, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # int_0^h dx / (e0 + (e1 - e0) x / h) = h (ln e0 - ln e1) / (e0 - e1);
        # 1/e0 where the two are (nearly) equal; divided through by the larger
        # EI so that e0 - e1 cannot overflow
        ratio = np.abs(l0 - l1) / np.abs(e0 / big - e1 / big)
        same = ~np.isfinite(ratio) | (np.abs(l0 - l1) < 1e-8)
        log_int = np.where(
            same, -np.log10(e0), np.log10(np.where(same, 1.0, ratio)) - np.log10(big)
        )
    rows = np.where(e0 <= e1, keep, keep + 1)
    return np.log10(h[keep]) + log_int, rows
