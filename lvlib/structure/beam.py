r"""The beam clamped at station 0 as sparse relations, and the geometric
stiffness of axial loads.

The influence coefficients of :mod:`lvlib.structure.influence` are the
solution of a two-point problem: the shear and bending moment of the station
loads forward of a section, integrated twice against 1/EI from the clamp.
Written as the recurrences they come from, they are sparse.  With station
loads :math:`G_n` (transverse, +z) and couples :math:`c_n` (nose-up), the
shear :math:`V_k` and the moment :math:`M_k` just forward of station k,

.. math::

    V_k = V_{k+1} + G_{k+1}, \qquad
    M_k = M_{k+1} + h_k V_k + c_{k+1}, \qquad V_{p-1} = M_{p-1} = 0,

(:math:`h_k = x_{k+1} - x_k`), give the moment :math:`M(x) = M_k - u V_k`
at :math:`x = x_k + u` in segment k.  The slope and deflection at the
stations follow from :math:`z'' = M / EI` and the joints' rotations
:math:`\kappa_j M(c_j)`:

.. math::

    z'_{k+1} &= z'_k + M_k I_{0,k} - V_k I_{1,k}
        + \sum_{j \in k} \kappa_j (M_k - u_j V_k), \\
    z_{k+1} &= z_k + h_k z'_k + M_k (h_k I_{0,k} - I_{1,k})
        - V_k (h_k I_{1,k} - I_{2,k})
        + \sum_{j \in k} \kappa_j (M_k - u_j V_k)(h_k - u_j),

with :math:`z_0 = z'_0 = 0` (the clamp), the local integrals
:math:`I_{i,k} = \int_0^{h_k} u^i / EI\,du` (exact for the vehicle's EI
representation, from :func:`lvlib.structure.influence.integrals`) and
:math:`u_j = c_j - x_k` for the joints j with :math:`x_k \le c_j < x_{k+1}`
(a joint at a station belongs to the segment forward of it, as in the
influence coefficients).  The result is :math:`z = \sigma G + \rho^T c` and
:math:`z' = \rho G + H c` (:mod:`lvlib.stability.flight`) without a p x p
matrix: 4p - 2 unknowns and rows with at most six entries each.

With shear deformation (``kga``) the deflection gains the shear strain
:math:`V / \kappa G A` of each segment, :math:`V_k s_k` with
:math:`s_k = \int_{x_k}^{x_{k+1}} dx / \kappa G A`, and :math:`z'` stays the
rotation of the sections; the slope of the centreline at station r, which
the angle of attack follows, is :math:`z'_r + a_r V_{r-1} + f_r V_r`
(:meth:`SparseBeam.centreline`; the weights of the station's share of the
length aft and forward of it, as in :mod:`lvlib.structure.influence`).

The string stiffness of axial station loads (compression :math:`P_k` of
segment k) is the tridiagonal :math:`K` with :math:`g = K z` the transverse
loads of the axial loads at the displaced stations (its derivation is in
:mod:`lvlib.stability.flight`).
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import scipy.sparse

from ..model import Vehicle
from .influence import influence_coefficients, integrals, vehicle_shear

__all__ = ["SLIVER", "SparseBeam", "string_coefficients", "string_stiffness"]

#: Segments shorter than this fraction of the length carry no P-delta: a sliver
#: segment (two stations either side of a joint, h ~ 1e-8 L) carries
#: P (z_{k+1} - z_k) ~ P h z', negligible, and P / h would cost digits.
SLIVER = 1e-6


def string_coefficients(x: np.ndarray, p_load: np.ndarray) -> np.ndarray:
    """The segment coefficients k_k = P_k / h_k of the string matrix [N/m].

    Parameters
    ----------
    x : ndarray, shape (p,)
        Station positions [m], increasing.
    p_load : ndarray, shape (p,)
        Axial station loads p_n [N] (along -x).

    Returns
    -------
    ndarray, shape (p - 1,)
        P_k / h_k per segment, 0 on a sliver segment (:data:`SLIVER`): the
        string matrix :func:`string_stiffness` is K_{k,k+1} = K_{k+1,k} =
        -k_k, K_{nn} = k_{n-1} + k_n.
    """
    h = np.diff(x)
    P = np.cumsum(p_load[::-1])[::-1][1:]  # P_k, k < p - 1
    sliver = h <= SLIVER * (x[-1] - x[0])
    return np.where(sliver, 0.0, P / np.where(sliver, 1.0, h))


def string_stiffness(x: np.ndarray, p_load: np.ndarray) -> scipy.sparse.csr_array:
    """K with g = K z for axial station loads ``p_load`` [N] (compression > 0).

    Parameters
    ----------
    x : ndarray, shape (p,)
        Station positions [m], increasing.
    p_load : ndarray, shape (p,)
        Axial station loads p_n [N] (along -x); the compression of segment k
        is P_k = sum_{n>k} p_n.

    Returns
    -------
    scipy.sparse.csr_array, shape (p, p)
        The symmetric tridiagonal string matrix [N/m]; its rows sum to zero.
    """
    k = string_coefficients(x, p_load)
    p = x.size
    i = np.arange(p - 1)
    rows = np.concatenate([i, i + 1, i, i + 1])
    cols = np.concatenate([i, i + 1, i + 1, i])
    vals = np.concatenate([k, k, -k, -k])
    return scipy.sparse.csr_array((vals, (rows, cols)), shape=(p, p))


class SparseBeam:
    """The beam clamped at station 0 of one lumped vehicle, as sparse relations.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    joints : bool
        False removes the joints (rigid joints).

    Attributes
    ----------
    x : ndarray
        Stations relative to station 0 [m].
    m, M : ndarray, float
        Station masses and the total [kg].
    x_cg, dx, I_cg
        Centre of gravity [m] (relative), x - x_cg [m], pitch inertia about
        it [kg m^2] (point masses).
    n_unknowns : int
        4p - 2: the shears V (p - 1), moments M (p - 1), slopes z' (p) and
        deflections z (p), in that order.
    """

    def __init__(self, vehicle: Vehicle, joints: bool = True) -> None:
        if not joints and vehicle.joint_x.size:
            vehicle = replace(
                vehicle, joint_x=np.zeros(0), joint_kappa=np.zeros(0), joint_labels=None
            )
        self.vehicle = vehicle
        ic = influence_coefficients(vehicle)  # validates the joints and integrals
        x = ic.x
        self.x = x
        self.p = p = x.size
        self.m = vehicle.mass
        self.M = float(self.m.sum())
        self.x_cg = float(self.m @ x) / self.M
        self.dx = x - self.x_cg
        self.I_cg = float(self.m @ self.dx**2)
        self.h = h = np.diff(x)
        x0 = vehicle.x[0]
        grid, J0, J1, J2 = integrals(
            x,
            vehicle.ei_x - x0,
            vehicle.ei,
            vehicle.interpolation,
            lambda: vehicle._where("stiffness.csv"),
        )[1]
        # local integrals per station segment: int_0^h u^i / EI du
        start = np.searchsorted(grid, x[:-1])
        seg = np.searchsorted(start, np.arange(grid.size - 1), side="right") - 1
        d = grid[:-1] - x[seg]
        with np.errstate(over="ignore", invalid="ignore"):
            I0 = np.add.reduceat(J0, start)
            I1 = np.add.reduceat(d * J0 + J1, start)
            I2 = np.add.reduceat(d * d * J0 + 2 * d * J1 + J2, start)
        # the segment coefficients of the slope and deflection recurrences
        a_M, a_V = I0.copy(), I1.copy()  # z' increment: a_M M_k - a_V V_k
        b_M, b_V = h * I0 - I1, h * I1 - I2  # z increment beyond h z'_k
        c, kap = ic.joint_c, ic.joint_kappa
        if c.size:
            k = np.clip(np.searchsorted(x, c, side="right") - 1, 0, p - 2)
            inside = (c >= 0) & (c < x[-1])
            k, c, kap = k[inside], c[inside], kap[inside]
            u = c - x[k]
            np.add.at(a_M, k, kap)
            np.add.at(a_V, k, kap * u)
            np.add.at(b_M, k, kap * (h[k] - u))
            np.add.at(b_V, k, kap * u * (h[k] - u))
        self.shear = vehicle_shear(vehicle)
        s_k = None
        if self.shear is not None:  # z increment + s_k V_k
            s_k = np.diff(self.shear[0])
            b_V = b_V - s_k
        self._coef = (a_M, a_V, b_M, b_V)
        self.n_unknowns = 4 * p - 2
        # the Euler load of the weakest segment, pinned at its stations
        # (EI of a segment: h / int 1/EI, its harmonic mean)
        with np.errstate(divide="ignore", over="ignore"):
            euler = np.pi**2 / (I0 * h)
            if s_k is not None:  # shear lowers it: P_E / (1 + P_E / kGA)
                euler = euler / (1.0 + euler * s_k / h)
            self.axial_resolution = float(np.min(euler))

    # axial_resolution: the compression [N] above which the lumped model
    # resolves no buckling shape: pi^2 EI / h^2 of its weakest segment (a
    # shape that buckles one segment needs a wavelength of two; the lumped
    # stations cannot represent it, and the discrete string stiffness then
    # gives roots that grow as 1/h^2 with the mesh).

    # positions of the beam unknowns within the block (offset added by callers)
    def V(self, k):
        return k

    def Mo(self, k):
        return self.p - 1 + k

    def slope(self, r):
        """Index of z'_r in the block."""
        return 2 * (self.p - 1) + r

    def deflection(self, r):
        """Index of z_r in the block."""
        return 3 * self.p - 2 + r

    @functools.lru_cache(maxsize=4)  # noqa: B019 (one vehicle, few layouts)
    def relations(self, base: int, G: int, c: int | None):
        """The 4p - 2 beam rows, as COO triplets (rows, cols, values).

        Rows and unknowns of the block start at ``base``; the station loads
        G_n are the unknowns ``G + n`` and the couples ``c + n`` (None: no
        couples).
        """
        p = self.p
        a_M, a_V, b_M, b_V = self._coef
        k = np.arange(p - 1)
        r, col, val = [], [], []

        def put(rows, cols, vals):
            rows = np.asarray(rows)
            r.append(rows)
            col.append(np.broadcast_to(cols, rows.shape))
            val.append(np.broadcast_to(np.asarray(vals, dtype=float), rows.shape))

        # shear rows: V_k - V_{k+1} - G_{k+1} = 0 (V_{p-1} = 0)
        rv = base + self.V(k)
        put(rv, base + self.V(k), 1.0)
        put(rv[:-1], base + self.V(k[1:]), -1.0)
        put(rv, G + k + 1, -1.0)
        # moment rows: M_k - M_{k+1} - h_k V_k - c_{k+1} = 0 (M_{p-1} = 0)
        rm = base + self.Mo(k)
        put(rm, base + self.Mo(k), 1.0)
        put(rm[:-1], base + self.Mo(k[1:]), -1.0)
        put(rm, base + self.V(k), -self.h)
        if c is not None:
            put(rm, c + k + 1, -1.0)
        # slope rows: z'_0 = 0; z'_{k+1} - z'_k - a_M M_k + a_V V_k = 0
        rs = base + self.slope(np.arange(p))
        put(rs, base + self.slope(np.arange(p)), 1.0)
        put(rs[1:], base + self.slope(k), -1.0)
        put(rs[1:], base + self.Mo(k), -a_M)
        put(rs[1:], base + self.V(k), a_V)
        # deflection rows: z_0 = 0; z_{k+1} - z_k - h z'_k - b_M M_k + b_V V_k = 0
        rd = base + self.deflection(np.arange(p))
        put(rd, base + self.deflection(np.arange(p)), 1.0)
        put(rd[1:], base + self.deflection(k), -1.0)
        put(rd[1:], base + self.slope(k), -self.h)
        put(rd[1:], base + self.Mo(k), -b_M)
        put(rd[1:], base + self.V(k), b_V)
        return np.concatenate(r), np.concatenate(col), np.concatenate(val)

    def centreline(self, base: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The slope of the centreline at every station as COO triplets
        (station, unknown, weight): z'_r, plus, with shear, the shear strain
        over the station's share, a_r V_{r-1} + f_r V_r (none aft of the tail
        or forward of the nose).  Unknowns of the block start at ``base``."""
        p = self.p
        st = np.arange(p)
        rows, cols, vals = [st], [base + self.slope(st)], [np.ones(p)]
        if self.shear is not None:
            _, ga, gf = self.shear
            k = np.arange(p - 1)
            rows += [k + 1, k]
            cols += [base + self.V(k), base + self.V(k)]
            vals += [ga[1:], gf[:-1]]
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)

    def string(self, p_load: np.ndarray) -> scipy.sparse.csr_array:
        """:func:`string_stiffness` at this vehicle's stations."""
        return string_stiffness(self.x, p_load)

    def string_coefficients(self, p_load: np.ndarray) -> np.ndarray:
        """:func:`string_coefficients` at this vehicle's stations [N/m]."""
        return string_coefficients(self.x, p_load)
