"""Discretisations and modified copies of a lumped vehicle.

* :func:`refine_stations` subdivides a vehicle's stations (for convergence
  studies of the discrete model);
* :func:`stiffness_segments` counts the segments of the stiffness table, and
  :func:`scale_stiffness` scales EI segment by segment (one variant of a design
  study, as a Vehicle);
* :func:`nondimensional` is the vehicle in units of its length, total mass
  and a reference stiffness (the one change of units the solvers use).

(A distributed vehicle is discretised by :meth:`DistributedVehicle.lumped`,
or on equally spaced stations by :func:`lvlib.model.lumped_uniform`.)
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import ArrayLike

from ..errors import VehicleDataError
from .vehicle import Vehicle

__all__ = [
    "Nondimensional",
    "nondimensional",
    "ordered",
    "refine_stations",
    "scale_stiffness",
    "stiffness_segments",
]


@dataclasses.dataclass(frozen=True)
class Nondimensional:
    """A vehicle in units of length L (station 0 to p-1, station 0 at 0),
    total mass M and stiffness EI_ref (the geometric mean of its smallest
    and largest EI), so that no intermediate of the solvers overflows for
    any finite data.

    Attributes
    ----------
    vehicle : Vehicle
        The scaled vehicle: x / L, m / M, EI / EI_ref, kappa EI_ref / L, and
        where given kappa G A L^2 / EI_ref and the pitch inertias J / (M L^2).
    length : float
        L [m].
    mass : float
        M [kg].
    ei_ref : float
        EI_ref [N m^2].
    """

    vehicle: Vehicle
    length: float
    mass: float
    ei_ref: float

    @property
    def omega_factor(self) -> float:
        """sqrt(EI_ref / (M L^3)) [rad/s]: nondimensional omega to rad/s."""
        return float(
            np.exp(
                0.5 * (np.log(self.ei_ref) - np.log(self.mass))
                - 1.5 * np.log(self.length)
            )
        )


def ordered(s: np.ndarray) -> np.ndarray:
    """Positions ``s`` (scaled from strictly increasing ones) made strictly
    increasing again where the scaling rounded neighbours to one value.

    Two stations an ulp apart (6.659447001387365 and 6.659447001387366 m,
    issue 20) can round to one nondimensional position x / L.  Each such
    position is moved to the next float above its aft neighbour (the last
    one, which must stay at the end, moves its neighbours down instead): a
    change of one ulp of the length, far below what any result can resolve,
    and the two stations stay two masses at (nearly) one place.

    Parameters
    ----------
    s : ndarray, shape (p,)
        Nondimensional positions, non-decreasing.

    Returns
    -------
    ndarray, shape (p,)
        ``s`` itself when already strictly increasing, else a corrected copy.
    """
    s = np.asarray(s, dtype=float)
    bad = np.flatnonzero(np.diff(s) <= 0)
    if not bad.size:
        return s
    s = s.copy()
    for i in range(int(bad[0]) + 1, s.size - 1):
        if s[i] <= s[i - 1]:
            s[i] = np.nextafter(s[i - 1], np.inf)
    for i in range(s.size - 2, 0, -1):  # keep the last position at the end
        if s[i] < s[i + 1]:
            break
        s[i] = np.nextafter(s[i + 1], -np.inf)
    return s


def nondimensional(vehicle: Vehicle) -> Nondimensional:
    """The vehicle in units L = 1, M = 1, EI_ref = 1 (:class:`Nondimensional`).

    Stations (and a step table's rows) that the scaling rounds to one
    position are kept strictly increasing by :func:`ordered`.

    The shear stiffness is a force, scaled by EI_ref / L^2, and a pitch
    inertia by M L^2 (the Timoshenko columns, issue 18; None stays None).

    Raises
    ------
    VehicleDataError
        If a joint's kappa EI_ref / L overflows double precision (naming
        joints.csv and the row), or a kappa G A L^2 / EI_ref leaves it
        (naming stiffness.csv, the row and column kga).
    """
    x0, L, M = vehicle.x[0], vehicle.length, vehicle.total_mass
    ei_ref = float(np.sqrt(vehicle.ei.min()) * np.sqrt(vehicle.ei.max()))
    with np.errstate(over="ignore"):
        kappa = vehicle.joint_kappa * (ei_ref / L)
    bad = np.flatnonzero(~np.isfinite(kappa))
    if bad.size:
        raise VehicleDataError(
            f"{vehicle._where('joints.csv')}, row {bad[0] + 1}, column kappa: "
            f"kappa = {vehicle.joint_kappa[bad[0]]:g} rad/(N m) is too large for "
            "double precision (kappa EI / L overflows)"
        )
    kga = None
    if vehicle.kga is not None:
        with np.errstate(over="ignore", under="ignore", divide="ignore"):
            kga = vehicle.kga * (L / ei_ref) * L
            # where the products leave double precision on the way, by logs
            lost = ~np.isfinite(kga) | (kga <= 0)
            kga[lost] = np.exp(
                np.log(vehicle.kga[lost]) + 2 * np.log(L) - np.log(ei_ref)
            )
        bad = np.flatnonzero(~np.isfinite(kga) | (kga <= 0))
        if bad.size:
            raise VehicleDataError(
                f"{vehicle._where('stiffness.csv')}, row {bad[0] + 1}, column kga: "
                f"kappa G A = {vehicle.kga[bad[0]]:g} N against EI / L^2 = "
                f"{ei_ref / L**2:g} N is outside double precision (the ratio "
                "kappa G A L^2 / EI over- or underflows); check the units"
            )
    pitch = None
    if vehicle.pitch_inertia is not None:
        pitch = vehicle.pitch_inertia / M / L**2
    ei_x = (vehicle.ei_x - x0) / L
    scaled = Vehicle(
        vehicle.name,
        ordered((vehicle.x - x0) / L),  # two stations an ulp apart stay two
        vehicle.mass / M,
        ordered(ei_x) if vehicle.interpolation == "step" else ei_x,
        vehicle.ei / ei_ref,
        vehicle.interpolation,
        joint_x=(vehicle.joint_x - x0) / L,
        joint_kappa=kappa,
        kga=kga,
        pitch_inertia=pitch,
    )
    return Nondimensional(scaled, float(L), float(M), ei_ref)


def refine_stations(vehicle: Vehicle, n: int) -> Vehicle:
    r"""The vehicle with every station interval split into ``n`` equal parts.

    Each lumped station r is read as a uniform distribution of its mass and
    its C_N_alpha S over its tributary length, from the midpoint towards its
    aft neighbour to the midpoint towards its forward one (station 0 from
    x_0, station p-1 to x_{p-1}).  The refined stations lie at the old ones
    and at ``n - 1`` equally spaced points between each pair; each takes the
    integral of those distributions over its own tributary length.  Totals
    of mass and C_N_alpha S are kept exactly; as n grows the refined model
    tends to the continuous vehicle with piecewise constant line densities.
    The other per-station integrals, C_D S, the couple integral C_m S and
    the stations' own pitch inertias J_r, are redistributed the same way:
    J_r is read as a uniform pitch inertia per unit length J_r / l_r over
    station r's tributary length l_r, and each refined station takes the
    integral of that over its own share, so sum J is kept exactly and the
    refined J converge to that piecewise constant rho_I (not to the
    inertia of a station's mass spread over its share, which is in the
    masses already).  The diameter is interpolated linearly at the new
    stations.  EI, kappa G A and the joints are unchanged (they do not
    depend on the stations).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle to refine.
    n : int
        Subdivisions per station interval (1 returns an equal vehicle);
        the refined vehicle has n (p - 1) + 1 stations.

    Returns
    -------
    Vehicle
        The refined vehicle (no station labels; same EI, joints, flight data).
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be a positive integer (got {n})")
    x = vehicle.x
    edges = np.concatenate([[x[0]], (x[:-1] + x[1:]) / 2, [x[-1]]])
    t = np.arange(n) / n
    xn = np.append((x[:-1, None] + np.outer(np.diff(x), t)).ravel(), x[-1])
    tributary = np.concatenate([[xn[0]], (xn[:-1] + xn[1:]) / 2, [xn[-1]]])

    def lump(values: np.ndarray) -> np.ndarray:
        cumulative = np.concatenate([[0.0], np.cumsum(values)])
        return np.diff(np.interp(tributary, edges, cumulative))

    if n == 1:
        return dataclasses.replace(
            vehicle, x=x.copy(), mass=vehicle.mass.copy(), station_labels=None
        )
    per_station = {
        name: lump(getattr(vehicle, name))
        for name in ("cna_s", "cd_s", "cma_s", "pitch_inertia")
        if getattr(vehicle, name) is not None
    }
    if vehicle.diameter is not None:
        per_station["diameter"] = np.interp(xn, x, vehicle.diameter)
    return dataclasses.replace(
        vehicle,
        name=f"{vehicle.name} (x{n})",
        x=xn,
        mass=lump(vehicle.mass),
        station_labels=None,
        **per_station,
    )


def stiffness_segments(vehicle: Vehicle) -> int:
    """Number of stiffness segments an EI factor applies to.

    ``"step"``: one per table row (row i holds from ``ei_x[i]`` to the next
    row).  ``"linear"``: one per pair of consecutive rows (segment i runs
    from row i to row i+1; at a jump, two rows at one x, it has zero length
    and its factor has no effect).
    """
    return vehicle.ei.size if vehicle.interpolation == "step" else vehicle.ei.size - 1


def scale_stiffness(vehicle: Vehicle, factors: ArrayLike) -> Vehicle:
    """The vehicle with EI multiplied by one factor per stiffness segment.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    factors : array_like, shape (n_segments,)
        Positive factors on EI, one per segment (see :func:`stiffness_segments`).

    Returns
    -------
    Vehicle
        For ``"linear"`` interpolation the table gets two rows at every
        interior breakpoint (a jump where neighbouring factors differ).  The
        shear stiffness kappa G A, on the same rows, is not scaled (the
        factors are on EI only, as NASA's K2); it gets the same rows.
    """
    f = np.asarray(factors, dtype=float).reshape(-1)
    if f.size != stiffness_segments(vehicle) or not np.all(f > 0):
        raise ValueError(
            f"need {stiffness_segments(vehicle)} positive EI factors (got {f})"
        )
    if vehicle.interpolation == "step":
        return dataclasses.replace(vehicle, ei=vehicle.ei * f)
    tx, ei = vehicle.ei_x, vehicle.ei
    keep = np.flatnonzero(tx[1:] > tx[:-1])  # zero-length segments drop out
    ei_x = np.stack([tx[keep], tx[keep + 1]], axis=1).ravel()
    new = np.stack([ei[keep] * f[keep], ei[keep + 1] * f[keep]], axis=1).ravel()
    kga = vehicle.kga
    if kga is not None:
        kga = np.stack([kga[keep], kga[keep + 1]], axis=1).ravel()
    return dataclasses.replace(vehicle, ei_x=ei_x, ei=new, kga=kga)
