r"""Axial loads on the free-free beam: the geometric ("string") stiffness of
the axial station loads, and the bending modes of a vehicle accelerated by a
tail thrust (the follower-force problem).

:class:`BeamMatrices` holds the dense deflection influence coefficients and
mass properties of one lumped vehicle; the string stiffness of the axial
loads is :func:`lvlib.structure.beam.string_stiffness`, which the
powered-flight stability problem (:mod:`lvlib.stability.flight`, sparse) uses
too.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from .._numerics import is_real
from ..model import Vehicle
from ..model.limit import continuous, stations_for_modes
from .beam import string_stiffness
from .influence import influence_coefficients
from .modes import free_free_modes, normalise_columns

__all__ = ["BeamMatrices", "ModesUnderThrust", "modes_under_thrust"]


@dataclass(frozen=True)
class ModesUnderThrust:
    """Free-free bending modes under thrust.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        Circular frequencies [rad/s], ascending by real part; complex when the
        follower thrust makes a pair of modes coalesce (flutter: a pair
        a - b i, a + b i, in that order: one of them grows as exp(b t)),
        or imaginary when omega^2 < 0 (divergence).  A distributed
        vehicle's continuous limit extrapolates the real and imaginary parts
        separately.
    deflection : ndarray, shape (n, p)
        Mode shapes z at the stations, max |z| = 1 [m], with the sign rule
        of :func:`lvlib.free_free_modes`: the forward end (station p-1)
        positive, or the largest entry where the forward end is zero to
        round-off (:func:`lvlib.structure.modes.normalise_columns`).  Complex
        where omega is: turned so that its largest entry is real, with the
        sign that makes the forward end's real part positive (for a real
        shape, the rule above).
    thrust : float
        Thrust [N].
    error_estimate : dict or None
        For a distributed vehicle's continuous limit: ``omega_rad_s`` (absolute
        errors), ``observed_order``, ``n_stations``, ``rtol``, ``converged``;
        None for a lumped vehicle.  At zero thrust, that of
        :func:`lvlib.free_free_modes`.
    x : ndarray, shape (p,), or None
        The stations of ``deflection`` [m] (for a distributed vehicle, those
        of the finest mesh solved).
    slope : ndarray, shape (n, p), or None
        Section rotation at the stations [rad], theta_0 + (psi G)_r (+ the
        rotation of the inertia couples of the stations with a pitch
        inertia) with G the transverse station loads (inertia and the
        lateral components of the axial loads), at the amplitude of
        ``deflection``.
    moment : ndarray, shape (n, p), or None
        Bending moment M_s = sum_{r>s} G_r (x_r - x_s) [N m] at the same
        amplitude: the moment of everything forward of the station, the axial
        loads' lateral offsets included; zero at both free ends.
    """

    omega: np.ndarray
    deflection: np.ndarray
    thrust: float
    error_estimate: dict | None = None
    x: np.ndarray | None = None
    slope: np.ndarray | None = None
    moment: np.ndarray | None = None


class BeamMatrices:
    """Dense matrices of one lumped vehicle for the vibration under thrust:
    the deflection influence coefficients sigma and the mass properties."""

    def __init__(self, vehicle: Vehicle, joints: bool = True) -> None:
        if not joints and vehicle.joint_x.size:
            vehicle = replace(
                vehicle, joint_x=np.zeros(0), joint_kappa=np.zeros(0), joint_labels=None
            )
        self.vehicle = vehicle
        ic = influence_coefficients(vehicle)
        self.ic = ic
        self.x = ic.x
        self.p = self.x.size
        self.m = vehicle.mass
        self.M = self.m.sum()
        self.sigma = ic.sigma()

    def couples(self):
        """The stations Q with a pitch inertia, their J [kg m^2], and D[:, Q]
        [m/(N m)], E[Q, Q] [rad/(N m)]: deflection and section rotation per
        unit couple (:meth:`InfluenceCoefficients.couple_dot`)."""
        J = self.vehicle.pitch_inertia
        Q = np.zeros(0, int) if J is None else np.flatnonzero(J > 0)
        unit = np.zeros((self.p, Q.size))
        unit[Q, np.arange(Q.size)] = 1.0
        D, E = self.ic.couple_dot(unit)
        return Q, (J[Q] if Q.size else np.zeros(0)), D, E[Q]

    def string(self, p_load: np.ndarray) -> np.ndarray:
        """K with g = K z for the axial station loads p (compression > 0),
        dense (:func:`lvlib.structure.beam.string_stiffness`)."""
        return string_stiffness(self.x, p_load).toarray()


@continuous(
    refined={"omega": "omega_rad_s"},
    what="frequencies under thrust",
    base="fine",
    min_stations=stations_for_modes,
)
def modes_under_thrust(
    vehicle: Vehicle, thrust: float, n_modes: int = 3, *, joints: bool = True
) -> ModesUnderThrust:
    """Free-free bending modes of a vehicle accelerated by a tail thrust.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle (q = 0: no aerodynamic load, no drag).
    thrust : float
        Thrust at the tail along the tail's axis [N] (compression of the body
        from the axial inertia).  At exactly 0 the result is that of
        :func:`lvlib.free_free_modes` (its frequencies, shapes, slopes and
        moments, its accuracy contract, AccuracyWarnings and error estimate).
    n_modes : int
        Number of elastic modes (<= p - 2).
    joints : bool
        False removes the joints.
    rtol : float, optional
        Distributed vehicles only: the relative tolerance of the continuous
        limit (default 1e-8); the result's ``error_estimate`` states what was
        reached (:func:`lvlib.model.limit.continuous`).
    n_stations : int, optional
        Distributed vehicles only: solve the lumped vehicle of about this many
        stations instead (no extrapolation, no error estimate).

    Returns
    -------
    ModesUnderThrust
        Frequencies [rad/s] (complex where modes have coalesced; a warning
        says so) and mode shapes at the stations, normalised as those of
        :func:`lvlib.free_free_modes` (max |z| = 1, the forward end positive).

    Warns
    -----
    AccuracyWarning
        At zero thrust, where :func:`lvlib.free_free_modes` warns.

    Notes
    -----
    A vehicle with pitch inertias carries the inertia couples omega^2 J_r
    psi_r as unknowns too.  With a shear stiffness the axial loads shear
    the beam in Engesser's reading: their lateral components at the
    displaced stations are transverse station loads (the string stiffness),
    so the section is sheared by the force normal to the deformed axis,
    V + P w'; the thrust acts along the tail section's axis (its rotation
    psi_0, the frame's attitude).  Both are checked against the transfer-
    matrix reference posed the same way (tests/unit/test_timoshenko.py);
    the other readings (V normal to the undeformed axis, a thrust along the
    centreline's slope) differ at O(T / kGA).

    Under thrust the problem is a dense nonsymmetric eigenproblem,
    eig(A^-1 B) in the mass-weighted loads G / sqrt(m), without an error
    estimate of its own; as T -> 0 it agrees with :func:`lvlib.free_free_modes`
    to about 1e-13 on the data folders and with one ram3 station up to 1e12
    times heavier (tests/unit/test_thrust_t0.py).  At zero thrust the problem
    is the symmetric free-free one, and :func:`lvlib.free_free_modes` answers
    it, with its accuracy contract, fallbacks and AccuracyWarnings (one
    free-free solver).
    """
    T = float(thrust)
    p = vehicle.n_stations
    if not 1 <= n_modes <= p - 2:
        raise ValueError(f"n_modes must be in 1 ... {p - 2} (got {n_modes})")
    if T == 0.0:
        return _free_free(vehicle, n_modes, joints)
    mod = BeamMatrices(vehicle, joints=joints)
    x, m = mod.x, mod.m
    K = mod.string(T * m / mod.M)
    # stations with a pitch inertia J: their inertia couples C = omega^2 J psi
    # are unknowns too (the rows C - J b = omega^2 J (D^T G + E C) on them,
    # b = omega^2 theta_0), deflecting the beam by D C (D: deflection per
    # unit couple, E: rotation per unit couple) and entering the moment
    # balance sum x G + sum C = 0
    Q, J, D, E = mod.couples()
    q = Q.size
    n = p + q + 2
    A = np.zeros((n, n))
    B = np.zeros((n, n))
    ia, ib = p + q, p + q + 1
    A[:p, :p] = np.eye(p) - K @ mod.sigma
    A[:p, ia] = -m
    A[:p, ib] = -m * x
    A[ia, :p] = 1.0
    A[ib, :p] = x
    B[:p, :p] = m[:, None] * mod.sigma
    if q:
        c = slice(p, p + q)
        A[:p, c] = -K @ D
        B[:p, c] = m[:, None] * D
        A[c, c] = np.eye(q)
        A[c, ib] = -J
        B[c, :p] = J[:, None] * D.T
        B[c, c] = J[:, None] * E
        A[ib, c] = 1.0
    # solved in the mass-weighted unknowns G / sqrt(m) (C / sqrt(J)), the rows
    # divided alike (a diagonal similarity, which leaves the eigenvalues be):
    # the loads G = omega^2 m z span the stations' mass contrast, and eig's
    # error, eps times the largest, swamped the light stations' loads (ram3
    # with one station 1e8 times heavier: 6.3e-8 in frequency, 5.6e-6 at
    # 1e10, 5.6e-4 at 1e12); weighted, m sigma becomes the symmetric
    # M^1/2 sigma M^1/2 of the free-free modes and the error stays below
    # 1e-13 up to 1e12 (tests/unit/test_thrust_t0.py)
    w = np.concatenate([np.sqrt(m), np.sqrt(J), [1.0, 1.0]])
    A = A / w[:, None] * w[None, :]
    B = B / w[:, None] * w[None, :]
    mu, vec = np.linalg.eig(np.linalg.solve(A, B))  # mu = 1 / omega^2
    order = np.argsort(-np.abs(mu))[:n_modes]
    mu, vec = mu[order], vec[:, order] * w[:, None]
    om2 = 1.0 / mu
    real = is_real(om2)  # a round-off imaginary part of omega^2 is not flutter
    if not real.all() or np.any(om2.real <= 0):
        warnings.warn(
            f"{vehicle.name}: under a thrust of {T:g} N some of the first "
            f"{n_modes} modes are not real oscillations (complex or negative "
            "omega^2: flutter or divergence of the follower-force problem)",
            stacklevel=3,
        )
        om2 = om2.astype(complex)
        # a real omega^2 is real: its root is real, or + i b for omega^2 < 0
        # (not a sign that round-off picks)
        om2[real] = om2[real].real
        omega = np.sqrt(om2)
    else:
        om2 = om2.real
        omega = np.sqrt(om2)
        vec = vec.real
    # ascending real part; a coalesced pair a -/+ b i in that order (stable, so
    # that each mesh of a continuous limit lists the pair alike)
    order = np.lexsort((omega.imag, omega.real))
    omega, vec, om2 = omega[order], vec[:, order], om2[order]
    # deflection: z = z0 + theta0 x + sigma G (+ D C)
    G = vec[:p]
    theta0 = vec[ib] / om2
    z0 = (vec[ia] - theta0 * T / mod.M) / om2
    Cq = vec[p : p + q]
    Cfull = np.zeros((p, G.shape[1]), dtype=G.dtype)
    Cfull[Q] = Cq

    # G: the net transverse station loads on the beam clamped at station 0
    # (inertia and the lateral components of the axial loads); the section
    # rotation is theta0 + psi G (+ E C) and the bending moment the moment of
    # the loads (and couples) forward of the station, as for the free-free
    # modes
    def loads(g, cpl):  # deflection and section rotation of loads, couples
        if not q:
            return mod.sigma @ g, mod.ic.psi_dot(g)
        return mod.ic.loads_dot(g, cpl)

    zg, rg = loads(G.real, Cfull.real)
    if np.iscomplexobj(G):
        zi, ri = loads(G.imag, Cfull.imag)
        zg, rg = zg + 1j * zi, rg + 1j * ri
    z = z0[None, :] + x[:, None] * theta0[None, :] + zg
    slope = theta0[None, :] + rg
    moment = _moments(x, G, Cfull if q else None)
    # the free-free modes' sign rule (max |z| = 1, forward end positive; a
    # complex shape's phase makes that entry real and positive)
    scale = normalise_columns(z)
    slope, moment = (a * scale[None, :] for a in (slope, moment))
    return ModesUnderThrust(
        omega=omega,
        deflection=z.T,
        thrust=T,
        x=mod.vehicle.x.copy(),
        slope=slope.T,
        moment=moment.T,
    )


def _free_free(vehicle: Vehicle, n_modes: int, joints: bool) -> ModesUnderThrust:
    """The modes at zero thrust: :func:`lvlib.free_free_modes` of the lumped
    vehicle (without its joints for ``joints=False``), with its warnings."""
    if not joints and vehicle.joint_x.size:
        vehicle = replace(
            vehicle, joint_x=np.zeros(0), joint_kappa=np.zeros(0), joint_labels=None
        )
    md = free_free_modes(vehicle, n_modes)
    return ModesUnderThrust(
        omega=np.array(md.omega),
        deflection=np.array(md.deflection),
        thrust=0.0,
        x=np.array(md.x),
        slope=np.array(md.slope),
        moment=np.array(md.moment),
    )


def _moments(x: np.ndarray, G: np.ndarray, C: np.ndarray | None = None) -> np.ndarray:
    """M_s = sum_{r>s} G_r (x_r - x_s) (+ C_r) for loads G (and couples C) of
    shape (p, k) that carry no net force or moment, summed from the nearer
    free end: the loads are in equilibrium, so the aft sum -sum_{r<=s} [G_r
    (x_r - x_s) + C_r] is the same moment, and at each station the sum with
    the smaller bound sum |G||dx| is taken (exactly zero at both free ends
    without couples, as the free-free modes')."""
    xg = x[:, None] * G
    tot, tot_x = np.cumsum(G, axis=0), np.cumsum(xg, axis=0)
    aft = x[:, None] * tot - tot_x  # sum over r <= s of G_r (x_s - x_r)
    fwd = (tot_x[-1] - tot_x) - x[:, None] * (tot[-1] - tot)  # over r > s
    if C is not None:
        tc = np.cumsum(C, axis=0)
        aft = aft - tc
        fwd = fwd + (tc[-1] - tc)
    a = np.abs(G)
    ca, cax = np.cumsum(a, axis=0), np.cumsum(x[:, None] * a, axis=0)
    bound_aft = x[:, None] * ca - cax
    bound_fwd = (cax[-1] - cax) - x[:, None] * (ca[-1] - ca)
    return np.where(bound_aft < bound_fwd, aft, fwd)
