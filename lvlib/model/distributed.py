r"""Distributed-property vehicles: properties per unit length, and their limit.

NASA's decks (LAR-12004's, for instance) give a vehicle as distributions at
stations: mass per unit length :math:`\mu(x)`, flexural stiffness EI(x), the
lift slope per unit length :math:`c(x) = d(C_{N_\alpha} S)/dx`, the drag per
unit length :math:`d(C_D S)/dx`, the diameter D(x) and the per-station
multipliers K1 (on c) and K2 (on EI).  Every distribution varies linearly
between rows; a repeated x is a step, the two rows being its aft and forward
sides.  :class:`DistributedVehicle` holds such a vehicle (SI);
:meth:`DistributedVehicle.lumped` turns it into a discrete-mass
:class:`~lvlib.Vehicle` that the existing solvers take.

Lumping (consistent with the linear distributions, exact integrals).  Every
table row, joint and ``n``-dependent subdivision point is a node x_i; with the
hat functions :math:`\phi_i` of the nodes,

.. math::

    m_i = \int \mu\,\phi_i\,dx, \qquad
    (C_{N_\alpha} S)_i = \int K_1 c\,\phi_i\,dx, \qquad
    (C_D S)_i = \int \frac{d(C_D S)}{dx}\phi_i\,dx, \qquad
    (C_{m} S)_i = \int s\,\phi_i\,dx,\quad s = \tfrac14 D D' c,

each exact (the integrands are polynomials on every element); EI becomes a
``linear`` stiffness table with the rows of the distribution (times K2), so
the stiffness integrals are exact; joints stay point joints.  The slope
jumps at a joint, so a node there is split into two stations 1e-10 L aft and
forward of it carrying the aft and forward halves of its hat (one station
would put the forward half's lift at the aft slope, an O(h) error in q_div).
What remains is the lumping of the loads to the nodes, an O(h^2) error:
frequencies, q_div and the flexible margin of the lumped vehicle converge to
the continuous ones as h^2 (h the element length; measured orders 2.00 +/-
0.02 on the LAR-12004 sample against an independent shooting solution, in
``tests/validation/test_distributed.py``).

The Timoshenko columns (issue 18) follow the same two rules.  The shear
stiffness kappa G A becomes the ``kga`` column of that same ``linear`` table,
on the same rows, *without* K2: K2 is the decks' multiplier on the flexural
stiffness EI only, and kappa G A is taken as typed.  Each station's own pitch
inertia about its centre is the hat integral of the pitch inertia per unit
length rho_I, exactly as the mass is lumped,

.. math::

    J_i = \int \rho_I\,\phi_i\,dx,

so that sum J_i is the exact integral of rho_I (a station's inertia is about
its own centre: the m d^2 of the mass it carries about the vehicle's centre
of gravity is in m_i and x_i already, not in J_i).  A node split at a joint gives
each of its two stations its half of J_i, as of its mass.

The continuous limit (:mod:`lvlib.model.limit`): :func:`refine` evaluates a
quantity on successively doubled meshes, extrapolates (Richardson, with the
observed order) and stops when the estimated error is below ``rtol``;
:func:`free_free_modes`, :func:`divergence`, :func:`static_margin` and
:func:`assess` use it and
return the library's result types with the extrapolated scalars and an
``error_estimate``.

Conventions inside the effective distributions: the lift per unit length is
``K1 c`` and the stiffness ``K2 EI``, each interpolated linearly between the
products at the rows (as a trapezoidal program integrates them); the body
couple uses ``c`` without K1 and D' within each segment only (a step in D
carries no concentrated couple: the decks write D = 0 where the term is not
wanted).
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import KW_ONLY, dataclass, field, replace

import numpy as np

from ..errors import VehicleDataError
from .messages import SIGN_RULES, as_typed, typed_position
from .vehicle import Vehicle, VehicleBase, validate_joints

__all__ = [
    "DistributedVehicle",
    "lumped_uniform",
    "point_joints",
    "scale_lift",
    "spread_joint",
]

#: Half-gap between the two stations of a node at a joint, over the length.
_JOINT_GAP = 1e-10
#: The per-row columns of properties.csv besides x (their fields here).
PROPERTY_COLUMNS = (
    "mass_per_length",
    "ei",
    "dcna_s_dx",
    "dcd_s_dx",
    "diameter",
    "k1",
    "k2",
    "kga",
    "rotary_inertia",
)
#: A file of a lumped mesh named in a message (the mesh has no folder).
_MESH_FILE = re.compile(
    r"(?<![\w/\\.])(?P<file>stations|stiffness|joints)\.csv"
    r"(?:, row (?P<row>\d+))?(?:, column (?P<col>\w+))?"
)
_MESH_TOML = re.compile(r"(?<![\w/\\.])vehicle\.toml")
#: A mesh station's quantity -> the distribution it is lumped from.
_FROM_MESH = {
    "mass": "mass_per_length",
    "cna_s": "dcna_s_dx",
    "cd_s": "dcd_s_dx",
    "cma_s": "diameter",
    "diameter": "diameter",
    "pitch_inertia": "rotary_inertia",
    "x": "x",
}
#: Three-point Gauss-Legendre rule on [0, 1] (exact for cubics).
_G3_T = 0.5 + 0.5 * np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_G3_W = np.array([5.0, 8.0, 5.0]) / 18.0


def _frozen(v) -> np.ndarray:
    a = np.array(v, dtype=float, copy=True).reshape(-1)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class DistributedVehicle(VehicleBase):
    """A launch vehicle given by distributions per unit length, in SI units.

    Rows are ordered from the tail (x = x[0]) to the nose (x = x[-1]); every
    distribution varies linearly between rows; two rows at the same x are the
    aft and forward sides of a step.

    Attributes
    ----------
    name : str
        Short name of the vehicle.
    x : ndarray, shape (k,)
        Row positions [m], non-decreasing; each x at most twice.
    mass_per_length : ndarray, shape (k,)
        Mass per unit length mu [kg/m], >= 0 (zero at a pointed nose).
    ei : ndarray, shape (k,)
        Flexural stiffness EI [N m^2], > 0.
    dcna_s_dx : ndarray, shape (k,) or None
        Lift slope per unit length c = d(C_N_alpha S)/dx [m^2/(rad m)].
    dcd_s_dx : ndarray, shape (k,) or None
        Drag per unit length d(C_D S)/dx [m^2/m], >= 0.
    diameter : ndarray, shape (k,) or None
        Body diameter D [m], >= 0 (for the couple s = D D' c / 4).
    k1, k2 : ndarray, shape (k,)
        Multipliers on c and on EI at every row (default 1).
    joint_x, joint_kappa : ndarray, shape (J,)
        Point joints: positions [m] and flexibilities [rad/(N m)].
    joint_labels : tuple of str or None
        Optional joint names.
    description, source, dynamic_pressure, mach, max_diameter, path
        As for :class:`~lvlib.Vehicle`.
    thrust, speed, base_cd_s, crossflow, body_moment
        The extended flight fields, as for :class:`~lvlib.Vehicle`.
    kga : ndarray, shape (k,) or None
        Shear stiffness kappa G A [N], > 0, linear between rows (the ``kga``
        column).  None: kappa G A infinite (no shear deformation).
    rotary_inertia : ndarray, shape (k,) or None
        Pitch inertia per unit length rho I [kg m^2/m], >= 0, linear between
        rows (the ``rotary_inertia`` column).  None: no rotary inertia.
    """

    name: str
    x: np.ndarray
    mass_per_length: np.ndarray
    ei: np.ndarray
    dcna_s_dx: np.ndarray | None = None
    dcd_s_dx: np.ndarray | None = None
    diameter: np.ndarray | None = None
    k1: np.ndarray | None = None
    k2: np.ndarray | None = None
    _: KW_ONLY
    headers: dict | None = field(default=None, repr=False)
    joint_segments: np.ndarray | None = None
    kga: np.ndarray | None = None
    rotary_inertia: np.ndarray | None = None

    def __post_init__(self) -> None:
        k = np.asarray(self.x).size
        for name in ("k1", "k2"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.ones(k))
        for name in ("x", "mass_per_length", "ei", "k1", "k2", "joint_x"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "joint_kappa", _frozen(self.joint_kappa))
        for name in ("dcna_s_dx", "dcd_s_dx", "diameter", "kga", "rotary_inertia"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _frozen(getattr(self, name)))
        if self.joint_segments is not None:
            seg = np.array(self.joint_segments, dtype=float).reshape(-1, 2)
            seg.flags.writeable = False
            object.__setattr__(self, "joint_segments", seg)
        _validate(self)

    # -- joints spread over a segment ----------------------------------------
    @property
    def spread(self) -> np.ndarray:
        """True for each joint whose flexibility is spread over a segment
        (``joint_segments``), False for a point joint."""
        if self.joint_segments is None:
            return np.zeros(self.joint_x.size, dtype=bool)
        return ~np.isnan(self.joint_segments).any(axis=1)

    @functools.cached_property
    def _as_lumped_joints(self) -> DistributedVehicle:
        """The vehicle the lumped meshes see: each joint spread over a segment
        [a, b] replaced by the equivalent EI of :func:`spread_joint` (its
        flexibility added to the segment's, as LAR-12004 reads its decks);
        point joints as they are."""
        v = replace(self, joint_segments=None)
        for j in np.flatnonzero(self.spread)[::-1]:
            a, b = self.joint_segments[j]
            v = spread_joint(v, int(j), (float(a), float(b)))
        return v

    def without_joints(self) -> DistributedVehicle:
        """The vehicle with every joint rigid (point or spread)."""
        return replace(
            self,
            joint_x=np.zeros(0),
            joint_kappa=np.zeros(0),
            joint_labels=None,
            joint_segments=None,
        )

    # -- derived quantities -------------------------------------------------
    @property
    def n_stations(self) -> int:
        """Number of rows of the table (the deck's stations)."""
        return self.x.size

    @property
    def breakpoints(self) -> np.ndarray:
        """Distinct row positions and joint positions, sorted [m] (of the
        vehicle with its spread joints as equivalent EI, which is lumped)."""
        if self.spread.any():
            return self._as_lumped_joints.breakpoints
        return np.unique(np.concatenate([self.x, self.joint_x]))

    @property
    def total_mass(self) -> float:
        """Total mass, the exact integral of mu [kg]."""
        return float(self.lumped(0).mass.sum())

    @property
    def x_cg(self) -> float:
        """Centre of gravity, exact [m]."""
        v = self.lumped(0)
        return float(v.mass @ v.x / v.mass.sum())

    def __repr__(self) -> str:
        return (
            f"DistributedVehicle({self.name!r}, rows={self.x.size}, "
            f"L={self.length:.4g} m, joints={self.joint_x.size})"
        )

    def mesh_message(self, message: str, mesh: Vehicle) -> str:
        """A message about one of the lumped meshes, in this vehicle's files.

        The lumped solvers name ``stations.csv`` (a mesh station), the
        ``stiffness.csv`` of the mesh (whose rows are this table's rows) and
        ``joints.csv`` (the same joints), without a folder; a distributed
        vehicle has ``properties.csv`` and ``joints.csv``.  Each reference is
        rewritten: a mesh station becomes its position and the table rows
        around it, with the column of the distribution it was lumped from
        (mass -> mass per length, cna_s -> dcna_s_dx ...), a stiffness row
        the same row of properties.csv, and every file gets the folder.

        Parameters
        ----------
        message : str
            The lumped solver's message.
        mesh : Vehicle
            The mesh it is about (one of :meth:`lumped`'s vehicles).

        Returns
        -------
        str
            The message naming properties.csv / joints.csv, their rows and
            their columns as typed (the values it quotes stay the mesh's, SI).
        """

        def header(fname: str, q: str) -> str:
            return ((self.headers or {}).get(fname) or {}).get(q, q)

        def station(m: re.Match) -> str:
            q = _FROM_MESH.get(m["col"] or "", m["col"])
            col = f", column {header('properties.csv', q)}" if q else ""
            where = self._where("properties.csv")
            if m["row"] is None:
                return f"{where}{col}"
            xs = float(mesh.x[min(int(m["row"]), mesh.x.size) - 1])
            k = int(np.searchsorted(self.x, xs, side="right"))
            if k >= 1 and self.x[k - 1] == xs:
                rows = f"row {k}"
            elif k == 0:
                rows = "row 1"
            elif k >= self.x.size:
                rows = f"row {self.x.size}"
            else:
                rows = f"between rows {k} and {k + 1}"
            return (
                f"{where}, {rows} (x = {xs:.6g} m, station {m['row']} of the "
                f"{mesh.n_stations}-station lumped mesh){col}"
            )

        def other(m: re.Match) -> str:
            fname = "properties.csv" if m["file"] == "stiffness" else m["file"] + ".csv"
            out = self._where(fname)
            if m["row"] is not None:
                out += f", row {m['row']}"
            if m["col"] is not None:
                out += f", column {header(fname, m['col'])}"
            return out

        message = message.replace("stations.csv, stiffness.csv", "stations.csv")
        message = _MESH_FILE.sub(
            lambda m: station(m) if m["file"] == "stations" else other(m), message
        )
        return _MESH_TOML.sub(lambda m: self._where("vehicle.toml"), message)

    # -- lumping ------------------------------------------------------------
    def segment_counts(self, n: int) -> np.ndarray:
        """Elements per segment between breakpoints for about ``n`` stations.

        Each segment gets max(1, round((n - 1) * length / L)) elements, so an
        ``n`` at or below the number of breakpoints (0 included) gives the
        coarsest mesh, one element per segment.

        Raises
        ------
        ValueError
            If ``n`` is not an integer >= 0 (a bool is not an integer).
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"stations must be an integer >= 0 (got {n!r})")
        b = self.breakpoints
        h = np.diff(b)
        return np.maximum(1, np.rint((n - 1) * h / (b[-1] - b[0]))).astype(int)

    def lumped(self, n: int = 200, *, counts: np.ndarray | None = None) -> Vehicle:
        """The discrete-mass vehicle with about ``n`` stations.

        A joint spread over a segment (``joint_segments``) is lumped as the
        segment's equivalent EI (:func:`spread_joint`); a point joint stays a
        point joint.

        Parameters
        ----------
        n : int, optional
            Target number of stations (default 200).  Every breakpoint (row
            position, joint) is a station; the segments between them are
            divided uniformly, in proportion to their lengths, so the result
            has at least as many stations as breakpoints.
        counts : array of int, optional
            Elements per segment (overrides ``n``; see :meth:`segment_counts`).

        A node at a joint becomes two stations, 1e-10 L either side of it,
        with the aft and forward halves of its hat (see the module).

        Returns
        -------
        Vehicle
            Masses, C_N_alpha S (times K1), C_D S, the couple integral
            C_m S and the pitch inertias (from rho_I) lumped as the exact
            integrals of the linear distributions times each node's hat
            function; EI (times K2) and kappa G A (not times K2: K2 is the
            multiplier on EI only) as a ``linear`` stiffness table on the
            rows (exact, steps as repeated x); the joints, the diameter at
            the nodes (at a step the larger side) and the flight fields
            carried over.

        Raises
        ------
        VehicleDataError
            If a node would get no mass (mu zero on both sides of it).
        """
        if self.spread.any():
            return self._as_lumped_joints.lumped(n, counts=counts)
        b = self.breakpoints
        if counts is None:
            counts = self.segment_counts(n)
        counts = np.asarray(counts, dtype=int)
        if self.joint_x.size:
            # no element shorter than four of a joint's half-gaps: finer, the
            # station next to a joint's split node fell between its two
            # halves (a joint 3e-10 L from a row, its segment divided 8 times
            # on the fourth mesh, gave 'stations.csv, row 81: stations must be
            # strictly increasing').  Such a segment is at most a few 1e-10 L
            # long, so its lumping error (h^2) is nil however it is divided.
            most = np.floor(np.diff(b) / (4 * _JOINT_GAP * self.length))
            counts = np.minimum(counts, np.maximum(most, 1).astype(int))
        nodes = np.concatenate(
            [np.linspace(b[i], b[i + 1], c + 1)[:-1] for i, c in enumerate(counts)]
            + [b[-1:]]
        )
        a, e = nodes[:-1], nodes[1:]
        h = e - a
        # table segment holding each element (found at its midpoint)
        xs = self.x
        seg = np.clip(np.searchsorted(xs, 0.5 * (a + e), side="right") - 1, 0, None)
        # A node at a joint is split into two stations _JOINT_GAP * L either
        # side of it, carrying the aft and the forward half of its hat: the
        # slope jumps at the joint, and one station there would see only the
        # aft slope under the forward half's lift (an O(h) error).
        inner = np.zeros(nodes.size, bool)
        inner[1:-1] = np.isin(nodes[1:-1], self.joint_x)
        aft = np.arange(nodes.size) + np.cumsum(inner) - inner  # station index
        fwd = aft + inner
        p = int(fwd[-1]) + 1
        gap = _JOINT_GAP * self.length
        x = np.empty(p)
        x[aft] = nodes - gap * inner
        x[fwd] = nodes + gap * inner

        def ends(v):
            return _ends(v, xs, seg, a, e)

        pa, pb = np.zeros(a.size), np.ones(a.size)  # each piece is an element

        def hat(va, vb):
            down, up = _hat_parts(va, vb, h, pa, pb)
            out = np.zeros(p)
            np.add.at(out, fwd[:-1], down)
            np.add.at(out, aft[1:], up)
            return out

        mass = hat(*ends(self.mass_per_length))
        bad = np.flatnonzero(mass <= 0)
        if bad.size:
            raise VehicleDataError(
                f"{self._where('properties.csv')}: no mass near x = "
                f"{x[bad[0]]:g} m (the mass per length is zero on both sides)"
            )
        cna_s = cd_s = cma_s = diameter = pitch_inertia = None
        if self.rotary_inertia is not None:
            pitch_inertia = hat(*ends(self.rotary_inertia))
        if self.dcna_s_dx is not None:
            cna_s = hat(*ends(self.k1 * self.dcna_s_dx))
        if self.dcd_s_dx is not None:
            cd_s = hat(*ends(self.dcd_s_dx))
        if self.diameter is not None:
            da, db = ends(self.diameter)
            diameter = np.zeros(p)
            np.maximum.at(diameter, fwd[:-1], da)
            np.maximum.at(diameter, aft[1:], db)
            if self.dcna_s_dx is not None:
                ca, cb = ends(self.dcna_s_dx)
                dprime = (db - da) / h
                left, right = np.zeros(a.size), np.zeros(a.size)
                for t, w in zip(_G3_T, _G3_W, strict=True):
                    s = 0.25 * (da + t * (db - da)) * dprime * (ca + t * (cb - ca))
                    left += w * h * s * (1 - t)
                    right += w * h * s * t
                cma_s = np.zeros(p)
                np.add.at(cma_s, fwd[:-1], left)
                np.add.at(cma_s, aft[1:], right)
        return _lumped_vehicle(
            self,
            x,
            mass,
            cna_s=cna_s,
            pitch_inertia=pitch_inertia,
            cd_s=cd_s,
            cma_s=cma_s,
            diameter=diameter,
        )


def _ends(v, xs, seg, a, b):
    """The values at a and b of v, linear on the table segments ``seg`` of
    the rows ``xs`` (a and b within them)."""
    x0, x1 = xs[seg], xs[seg + 1]
    t = (v[seg + 1] - v[seg]) / (x1 - x0)
    return v[seg] + t * (a - x0), v[seg] + t * (b - x0)


def _hat_parts(fa, fb, h, pa, pb):
    """The integrals over pieces of length h of f (1 - phi) and f phi, with f
    linear from fa to fb and a hat phi linear from pa to pb (exact: Simpson
    on the quadratic).  The one lumping of a distribution onto stations: an
    element of :meth:`DistributedVehicle.lumped` is one piece with pa = 0,
    pb = 1 (the products by 0 and 1 are exact); :func:`lumped_uniform`'s
    pieces lie between its nodes and the table rows."""
    A, B = 2 * fa + fb, fa + 2 * fb
    return h * ((1 - pa) * A + (1 - pb) * B) / 6, h * (pa * A + pb * B) / 6


def lumped_uniform(dv: DistributedVehicle, n: int = 120) -> Vehicle:
    """A lumped vehicle of ``n`` equally spaced stations, whatever the tables.

    Each station's mass and C_N_alpha S are the exact integrals of the
    piecewise-linear mass per length and lift per length times the station's
    hat function (so the sums and first moments, hence the mass, the CG,
    the total lift and its CP, are exact); EI is the distributed vehicle's own
    table (every row kept, steps as repeated x, linear between rows); the
    joints stay where they are (between stations; a station that would fall
    within 1e-9 L of a joint is moved aft of it by that much, so that it
    belongs to the aft side, as :class:`~lvlib.model.Vehicle` defines); the
    diameter is interpolated at the stations and the flight fields are
    carried over; kappa G A rides on EI's rows and each station's pitch
    inertia is the hat integral of rho_I, as the mass (issue 18).  Unlike
    :meth:`DistributedVehicle.lumped` the stations are not the
    tables' breakpoints; the lumped method then converges more slowly where
    a property jumps inside an element (see
    :attr:`lvlib.trajectory.AlongFlight.mesh_check`).

    Parameters
    ----------
    dv : DistributedVehicle
        The vehicle (tail coordinates, as lvlib measures).
    n : int
        Stations (>= 4).

    Returns
    -------
    Vehicle
        The lumped vehicle.

    Raises
    ------
    VehicleDataError
        If a station gets no mass (a gap of more than two elements with no
        mass per length).
    """
    if n < 4:
        raise ValueError(f"n must be >= 4 stations (got {n})")
    if dv.body_moment or dv.dcd_s_dx is not None:
        raise ValueError(
            "lumped_uniform carries no body couple and no drag distribution; "
            "use DistributedVehicle.lumped for such a vehicle"
        )
    x = dv.x
    L = float(x[-1] - x[0])
    # the steps of EI and of the lift (few: tube ends, couplers, fins) are
    # stations when they are fewer than a third of n; mass steps never are
    steps = np.flatnonzero(
        (np.diff(x) == 0)
        & (
            (np.diff(dv.ei) != 0)
            | (np.diff(dv.dcna_s_dx) != 0 if dv.dcna_s_dx is not None else False)
        )
    )
    fixed = np.unique(np.concatenate([x[[0, -1]], x[steps]]))
    if fixed.size - 2 > n // 3:
        fixed = x[[0, -1]]
    # equally spaced free nodes, none within 1e-6 L of a fixed one, as many
    # as make n stations in all
    # (free nodes too close to a fixed one are dropped, so the count is
    # adjusted both ways; the closest count not below n is kept)
    free, best = n - fixed.size, None
    for _ in range(16):
        cand = np.linspace(x[0], x[-1], max(free, 0) + 2)[1:-1]
        gap = np.min(np.abs(cand[:, None] - fixed[None, :]), axis=1)
        nodes = np.union1d(fixed, cand[gap > 1e-6 * L])
        if nodes.size >= n and (best is None or nodes.size < best.size):
            best = nodes
        if nodes.size == n:
            break
        free += n - nodes.size
    nodes = nodes if best is None else best
    extra = nodes.size - n
    if extra > 0:  # drop the free nodes nearest a fixed one (any nodes are exact)
        is_free = ~np.isin(nodes, fixed)
        gap = np.min(np.abs(nodes[:, None] - fixed[None, :]), axis=1)
        gap[~is_free] = np.inf
        nodes = np.delete(nodes, np.argsort(gap)[:extra])
    n = nodes.size
    for c in dv.joint_x:
        near = np.abs(nodes - c) < 1e-9 * L
        nodes[near] = c - 1e-9 * L
    nodes[0], nodes[-1] = x[0], x[-1]
    g = np.union1d(nodes, x)
    a, b = g[:-1], g[1:]
    keep = b > a
    a, b = a[keep], b[keep]
    mid = 0.5 * (a + b)
    seg = np.clip(np.searchsorted(x, mid, side="right") - 1, 0, x.size - 2)
    el = np.clip(np.searchsorted(nodes, mid, side="right") - 1, 0, n - 2)
    na, nb = nodes[el], nodes[el + 1]
    pa, pb = (a - na) / (nb - na), (b - na) / (nb - na)  # hat of node el + 1
    h = b - a

    def hat(v):
        down, up = _hat_parts(*_ends(v, x, seg, a, b), h, pa, pb)
        out = np.zeros(n)
        np.add.at(out, el + 1, up)
        np.add.at(out, el, down)
        return out

    mass = hat(dv.mass_per_length)
    bad = np.flatnonzero(mass <= 0)
    if bad.size:
        raise VehicleDataError(
            f"{dv.name}: no mass near x = {nodes[bad[0]]:g} m on a mesh of {n} "
            "stations (use more stations)"
        )
    cna_s = None if dv.dcna_s_dx is None else hat(dv.k1 * dv.dcna_s_dx)
    pitch = None if dv.rotary_inertia is None else hat(dv.rotary_inertia)
    dia = None
    if dv.diameter is not None:
        dia = np.interp(nodes, x, dv.diameter)
    return _lumped_vehicle(
        dv, nodes, mass, cna_s=cna_s, pitch_inertia=pitch, diameter=dia
    )


def _lumped_vehicle(dv: DistributedVehicle, x, mass, **stations) -> Vehicle:
    """The lumped Vehicle at stations x with the given station fields, and
    every field of ``dv`` that lumping carries over unchanged: EI (times K2)
    and kappa G A as a linear table on the rows, the joints, the flight
    data."""
    return Vehicle(
        name=dv.name,
        x=x,
        mass=mass,
        ei_x=dv.x,
        ei=dv.k2 * dv.ei,
        interpolation="linear",
        joint_x=dv.joint_x,
        joint_kappa=dv.joint_kappa,
        kga=dv.kga,
        joint_labels=dv.joint_labels,
        description=dv.description,
        source=dict(dv.source),
        dynamic_pressure=dv.dynamic_pressure,
        mach=dv.mach,
        max_diameter=dv.max_diameter,
        thrust=dv.thrust,
        speed=dv.speed,
        base_cd_s=dv.base_cd_s,
        crossflow=dv.crossflow,
        body_moment=dv.body_moment,
        **stations,
    )


def _validate(v: DistributedVehicle) -> None:
    """Check a distributed vehicle; messages name properties.csv, row, column."""
    pf = v._where("properties.csv")
    k = v.x.size
    if k < 2:
        raise VehicleDataError(f"{pf}: at least 2 rows are needed (got {k})")
    for name in (
        "mass_per_length",
        "ei",
        "dcna_s_dx",
        "dcd_s_dx",
        "diameter",
        "kga",
        "rotary_inertia",
    ):
        a = getattr(v, name)
        if a is not None and a.size != k:
            raise VehicleDataError(f"{pf}: {a.size} {name} values for {k} rows")
    for name in ("k1", "k2"):
        if getattr(v, name).size != k:
            raise VehicleDataError(f"{pf}: {getattr(v, name).size} {name} values")
    P = "properties.csv"
    at = typed_position
    for name in ("x", *PROPERTY_COLUMNS):
        rule = SIGN_RULES.get(name)  # x and dC_N_alpha S/dx have none
        a = getattr(v, name)
        if a is None:
            continue
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise VehicleDataError(
                f"{pf}, row {bad[0] + 1}, column {name}: value is not finite"
            )
        if rule is not None:
            bad = np.flatnonzero(~rule.test(a))
            if bad.size:
                raise VehicleDataError(
                    f"{pf}, row {bad[0] + 1}, column {name}: must be {rule.relation} "
                    f"(got {as_typed(P, name, bad[0], a[bad[0]])})"
                )
    d = np.diff(v.x)
    bad = np.flatnonzero(d < 0)
    if bad.size:
        raise VehicleDataError(
            f"{pf}, row {bad[0] + 2}, column x: x must be non-decreasing "
            f"({at(P, bad[0] + 1, v.x[bad[0] + 1])} after {at(P, bad[0], v.x[bad[0]])})"
        )
    bad = np.flatnonzero((d[:-1] == 0) & (d[1:] == 0))
    if bad.size:
        raise VehicleDataError(
            f"{pf}, row {bad[0] + 3}, column x: x = {at(P, bad[0], v.x[bad[0]])} "
            "appears three "
            "times; a step has two rows (its aft and forward sides)"
        )
    if not v.length > 0:
        raise VehicleDataError(f"{pf}, column x: the vehicle has no length")
    with np.errstate(over="ignore", divide="ignore"):
        bad = np.flatnonzero(~np.isfinite(1.0 / (v.k2 * v.ei)))
    if bad.size:
        raise VehicleDataError(
            f"{pf}, row {bad[0] + 1}, column ei: "
            f"EI = {as_typed(P, 'ei', bad[0], v.ei[bad[0]])} is too small "
            "for double precision"
        )
    _validate_joint_segments(v)  # a spread joint is named by its segment
    validate_joints(v, "properties.csv")
    _validate_joint_gaps(v)
    mu = v.mass_per_length
    if not np.sum(np.diff(v.x) * (mu[1:] + mu[:-1])) > 0:
        raise VehicleDataError(f"{pf}, column mass_per_length: the total mass is 0")


def _validate_joint_segments(v: DistributedVehicle) -> None:
    """A joint spread over a segment: aft end < forward end, inside the
    vehicle, joint_x at its middle."""
    seg = v.joint_segments
    if seg is None:
        return
    where = v._where("joints.csv")
    if seg.shape != (v.joint_x.size, 2):
        raise VehicleDataError(
            f"{where}: joint_segments must give (aft, forward) for each of the "
            f"{v.joint_x.size} joints (got shape {seg.shape})"
        )
    J, P = "joints.csv", "properties.csv"
    for j in np.flatnonzero(v.spread):
        a, b = seg[j]
        if not (v.x[0] <= a < b <= v.x[-1]):
            seg_ = (
                f"the segment from {typed_position(J, j, a, 'x_aft')} to "
                f"{typed_position(J, j, b, 'x_fwd')}"
            )
            why = (
                "must have x_aft < x_fwd"
                if not a < b
                else f"is outside the vehicle ({typed_position(P, 0, v.x[0])} to "
                f"{typed_position(P, -1, v.x[-1])})"
            )
            raise VehicleDataError(
                f"{where}, row {j + 1}, columns x_aft and x_fwd: {seg_} {why}"
            )
        if abs(v.joint_x[j] - 0.5 * (a + b)) > 1e-12 * v.length:
            raise VehicleDataError(
                f"{where}, row {j + 1}: a joint spread over [{a:g}, {b:g}] m is "
                f"placed at its middle, not at x = {v.joint_x[j]:g} m"
            )


def _validate_joint_gaps(v: DistributedVehicle) -> None:
    """A joint the lumped meshes can resolve: at a table row or another joint,
    or more than twice the split of its node (_JOINT_GAP L each side) away.

    Closer, the two stations that carry the joint's node would not lie in
    order with the neighbouring row's (a joint 5e-10 m forward of a row of a
    10 m beam was refused as 'stations.csv, row 11: stations must be strictly
    increasing', naming a file the vehicle does not have).
    """
    gap = 2 * _JOINT_GAP * v.length
    point = ~v.spread  # a spread joint is no point the meshes must resolve
    for j, xj in enumerate(v.joint_x):
        if not point[j]:
            continue
        others = np.concatenate([v.x, np.delete(v.joint_x, j)])
        d = np.abs(others - xj)
        near = np.flatnonzero((d > 0) & (d <= gap))
        if near.size:
            k = int(near[0])
            what = (
                f"{v._where('properties.csv')} row {k + 1} (x = {float(v.x[k])!r} m)"
                if k < v.x.size
                else "another joint"
            )
            raise VehicleDataError(
                f"{v._where('joints.csv')}, row {j + 1}, column x: the joint is "
                f"{d[k]:.3g} m from {what}, closer than {gap:.3g} m (2e-10 of the "
                "length), which the lumped model cannot resolve: put it at that "
                "position or farther from it"
            )


def scale_lift(
    dv: DistributedVehicle, factor: float, x_range: tuple[float, float]
) -> DistributedVehicle:
    """The vehicle with its lift multiplier K1 scaled on a range of x.

    Parameters
    ----------
    dv : DistributedVehicle
        The vehicle.
    factor : float
        Multiplier on K1 over the range (>= 0).
    x_range : (float, float)
        [x_lo, x_hi] [m]; both must be row positions of the table.  Where one
        is not already a step its row is doubled, so that the factor starts
        and ends sharply there (inside the range: the forward row at x_lo,
        the aft row at x_hi).

    Returns
    -------
    DistributedVehicle
        The same vehicle with K1 times ``factor`` on [x_lo, x_hi].
    """
    x_lo, x_hi = (float(v) for v in x_range)
    if not x_lo < x_hi:
        raise ValueError(
            "the lift multiplier range of a distributed vehicle needs "
            f"XMIN < XMAX (got {x_lo:g} and {x_hi:g} m)"
        )
    names = PROPERTY_COLUMNS
    cols = {n: getattr(dv, n) for n in names if getattr(dv, n) is not None}
    x = dv.x
    for xe in (x_lo, x_hi):
        rows = np.flatnonzero(x == xe)
        if rows.size == 0:
            xs = np.unique(x)
            shown = ", ".join(f"{r:g}" for r in xs[:8]) + (
                ", ..." if xs.size > 8 else ""
            )
            raise ValueError(
                f"the lift multiplier range's end {xe:g} m is not a row position "
                f"of {dv._where('properties.csv')} (its rows are at {shown} m): "
                "the multiplier starts and ends at rows of the table"
            )
        if rows.size == 1 and 0 < rows[0] < x.size - 1:
            cols = {n: np.insert(v, rows[0], v[rows[0]]) for n, v in cols.items()}
            x = np.insert(x, rows[0], xe)
    inside = (x >= x_lo) & (x <= x_hi)
    first, last = np.flatnonzero(x == x_lo), np.flatnonzero(x == x_hi)
    if first.size == 2:
        inside[first[0]] = False
    if last.size == 2:
        inside[last[1]] = False
    cols["k1"] = np.where(inside, cols["k1"] * float(factor), cols["k1"])
    return replace(dv, x=x, **cols)


def point_joints(dv: DistributedVehicle) -> DistributedVehicle:
    """The point-joint reading of a vehicle whose joints are spread over
    segments: each such joint's flexibility at the middle of its segment.

    Under a uniform moment both readings turn the segment's ends by the
    same angle; they differ in where along the segment the joint's rotation
    happens (at one point, or spread evenly), and, when EI varies inside the
    segment, in the program's use of one constant EI_eq there.  How much a
    result moves grows with the joint's flexibility against the segment's own,
    kappa against int_a^b dx/EI (``tests/unit/test_joint_readings.py``
    measures it on the NASA sample deck).
    """
    return replace(dv, joint_segments=None)


def spread_joint(
    dv: DistributedVehicle, joint: int = 0, segment: tuple[float, float] | None = None
) -> DistributedVehicle:
    """The other reading of a point joint: an equivalent EI over a segment.

    LAR-12004 replaces a joint of flexibility kappa over the segment
    [a, b] by the constant EI_eq = (b - a) / (kappa + int_a^b dx/EI), which
    gives the segment the same end-to-end rotation under a uniform moment.
    This builds that reading from a vehicle storing the point joint.

    Parameters
    ----------
    dv : DistributedVehicle
        The vehicle with the joint as a point joint.
    joint : int, optional
        Index of the joint in ``dv.joint_x`` (default 0).
    segment : (float, float), optional
        The segment [a, b] [m]; default: the joint's own segment if it is
        spread over one (``joint_segments``), else the table segment of
        nonzero length holding the joint (the rows on either side of it).

    Returns
    -------
    DistributedVehicle
        The joint removed; K2 EI replaced by EI_eq on (a, b) with steps at
        a and b (K2 = 1 there); every other property unchanged (kappa G A
        and rho_I too: the joint is a hinge of the section, a bending
        flexibility, and leaves the shear stiffness and the inertia as they
        are).
    """
    c, kappa = float(dv.joint_x[joint]), float(dv.joint_kappa[joint])
    xs = dv.x
    if segment is None and dv.spread[joint]:
        segment = tuple(map(float, dv.joint_segments[joint]))
    if segment is None:
        i = int(np.searchsorted(xs, c, side="right")) - 1
        i = min(i, xs.size - 2)
        while xs[i + 1] == xs[i]:
            i -= 1
        segment = (float(xs[i]), float(xs[i + 1]))
    a, b = segment
    if not (xs[0] <= a < b <= xs[-1]):
        raise ValueError(f"segment {segment} is not inside the vehicle")
    # rows: the table with rows added at a and b (both sides), in order
    cols = {
        n: getattr(dv, n)
        for n in (
            "mass_per_length",
            "dcna_s_dx",
            "dcd_s_dx",
            "diameter",
            "k1",
            "kga",
            "rotary_inertia",
        )
        if getattr(dv, n) is not None
    }
    stiff = dv.k2 * dv.ei

    def side(v, xq, right):
        # value just aft (right=False) or just forward (right=True) of xq
        j = int(np.searchsorted(xs, xq, side="right" if right else "left"))
        if right:
            j = j - 1
            if j == xs.size - 1:
                return float(v[j])
            return float(v[j] + (v[j + 1] - v[j]) * (xq - xs[j]) / (xs[j + 1] - xs[j]))
        if j == 0 or xs[j] == xq:
            return float(v[j])
        return float(
            v[j - 1] + (v[j] - v[j - 1]) * (xq - xs[j - 1]) / (xs[j] - xs[j - 1])
        )

    inside = np.flatnonzero((xs > a) & (xs < b))
    # flexibility of the segment, exact for linear EI
    pts = np.concatenate([[a], xs[inside], [b]])
    vals = np.concatenate(
        [[side(stiff, a, True)], stiff[inside], [side(stiff, b, False)]]
    )
    flex = 0.0
    for x0, x1, e0, e1 in zip(pts[:-1], pts[1:], vals[:-1], vals[1:], strict=True):
        h = x1 - x0
        flex += h / e0 if e0 == e1 else h * math.log(e1 / e0) / (e1 - e0)
    ei_eq = (b - a) / (kappa + flex)
    aft = np.flatnonzero(xs < a)
    fwd = np.flatnonzero(xs > b)
    new_x = np.concatenate([xs[aft], [a, a], xs[inside], [b, b], xs[fwd]])
    out = {}
    for n, v in list(cols.items()) + [("stiff", stiff)]:
        mid = np.full(inside.size, ei_eq) if n == "stiff" else v[inside]
        fa, fb = (ei_eq, ei_eq) if n == "stiff" else (side(v, a, 1), side(v, b, 0))
        out[n] = np.concatenate(
            [v[aft], [side(v, a, False), fa], mid, [fb, side(v, b, True)], v[fwd]]
        )
    others = [j for j in range(dv.joint_x.size) if j != joint]
    labels = dv.joint_labels
    return replace(
        dv,
        x=new_x,
        ei=out.pop("stiff"),
        k2=np.ones(new_x.size),
        **out,
        joint_x=dv.joint_x[others],
        joint_kappa=dv.joint_kappa[others],
        joint_labels=None if labels is None else tuple(labels[j] for j in others),
        joint_segments=None
        if dv.joint_segments is None or not others
        else dv.joint_segments[others],
    )
