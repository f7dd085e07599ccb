r"""The finite-element cross-checks of the influence-coefficient method.

Free-free modes, the clamped influence coefficients, divergence and the
generalised static margin from the finite-element model of
:mod:`lvlib.structure.fe_model` (its mesh, elements and factored assembly,
derived there).  Nothing here uses :mod:`lvlib.structure.influence`,
:mod:`lvlib.structure.modes` or the classical trim problem: agreement of the
two formulations to round-off tests both.

Static aeroelastic trim (divergence)
------------------------------------
The station loads are :math:`F_r = m_r a - q C_r (b - \theta_r)`
(:math:`a = u\dot\gamma` the normal acceleration, :math:`b = v/u` the rigid
angle of attack, :math:`\theta_r` the structural slope at station :math:`r`),
and the deformation is measured relative to station 0 (its node's
:math:`w` and :math:`\theta^-` clamped).  With the station-force map
:math:`\mathbf P`,

.. math::

    \mathbf K\mathbf u = \mathbf P \mathbf F, \qquad
    \sum_{r \ge 0} F_r = 0, \qquad \sum_{r \ge 0} (x_r - x_{cg}) F_r = 0

(:math:`\mathbf K\mathbf u` in the factored form above).  Writing
:math:`\beta = q b` as the unknown instead of :math:`b` (the same solutions
for :math:`q \ne 0`) makes this a generalized eigenproblem
:math:`\mathbf A \mathbf z = q \mathbf B \mathbf z`, :math:`\mathbf z =
(\mathbf u, \mathbf s, a, \beta)`, whose :math:`\mathbf A` is non-singular
whenever :math:`\bar C \ne 0` and :math:`x_{cg} \ne x_{cp}` (with :math:`b`
itself the :math:`b`-column of :math:`\mathbf A` would vanish and give a
spurious :math:`q = 0`).  :math:`\mathbf B` is non-zero only in the
:math:`p - 1` station-slope columns :math:`c`, so :math:`\mathbf z = q\,
\mathbf A^{-1}\mathbf B\mathbf z` and :math:`\mu = 1/q` are the eigenvalues of
the small matrix :math:`\mathbf E = (\mathbf A^{-1}\mathbf B)_{cc}`; the
infinite eigenvalues of the pencil drop out exactly (QZ on the whole pencil,
``scipy.linalg.eig(A, B)``, loses up to 1e-5 to them).  :math:`q_{div}` is
the smallest positive real finite :math:`q`, i.e. the largest positive real
:math:`\mu`.

Shear deformation
-----------------
With ``Vehicle.kga`` the elements are Timoshenko's
(:mod:`lvlib.structure.fe_model`): the nodal deflections include the shear
deflection and the rotation DOFs are the section rotations :math:`\psi`.
The aerodynamic angle of attack follows the centreline,
:math:`\theta_r = w'_r = \psi_r + \gamma_r`, with the shear strain at a
station the mean over its share of the length (:func:`shear_slope_matrix`,
the convention of :mod:`lvlib.structure.influence`); :math:`\gamma_r` is linear in the
station loads, which are the equilibrium rows of the factored form, so
:math:`\boldsymbol\theta = \mathbf L\mathbf z` is a linear map of the
unknowns and the trim problem reads :math:`\mathbf A\mathbf z =
q\mathbf D\boldsymbol\theta`: :math:`\mu = 1/q` are the eigenvalues of the
p x p matrix :math:`\mathbf L\mathbf A^{-1}\mathbf D`.  Station 0's
centreline slope is no longer zero (the shear strain just forward of the
tail), so it enters the balance equations.  Rotary inertia does not enter
the static problems (no pitch acceleration of the sections in steady trim;
the margin's pitch relief keeps the translational inertia only).  Without
``kga`` the equations and their floating-point operations are those above.

Generalised static margin
-------------------------
For a unit rigid angle of attack :math:`b = 1` the aerodynamic loads
:math:`q C_r \alpha_r`, :math:`\alpha_r = 1 - \theta_r`, on the deformed
vehicle are balanced by inertia relief in normal and pitch acceleration,
:math:`F_r = m_r (a + (x_r - x_{cg})\ddot\vartheta) - q C_r \alpha_r`, with
the same two balance equations; this linear system gives
:math:`x_{sm} = x_{cg} - \sum x_r C_r \alpha_r / \sum C_r \alpha_r`.  The
solution space of the homogeneous problem (with :math:`b` free) is
one-dimensional, so :math:`x_{sm}` does not depend on which axis :math:`b` is
measured from.  At :math:`q = q_{div}` the trim solution, which has
:math:`\ddot\vartheta = 0`, solves this system, so :math:`x_{sm} = 0` there.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import AccuracyWarning, VehicleDataError
from ..model import Vehicle
from ..structure.fe_model import (
    assemble,
    equilibrate,
)

__all__ = [
    "FEMStaticMargin",
    "fem_divergence",
    "fem_influence_coefficients",
    "fem_static_margin",
    "shear_slope_matrix",
]


@dataclass(frozen=True, eq=False)
class FEMStaticMargin:
    """Static margins of the finite-element model.

    Attributes
    ----------
    q : float
        Dynamic pressure [Pa].
    rigid : float
        Rigid static margin x_cg - x_cp [m].
    flexible : float
        Generalised (flexible) static margin at ``q`` [m].
    alpha : ndarray, shape (p,)
        Local angle of attack per unit rigid angle of attack, 1 - theta_r [-].
    """

    q: float
    rigid: float
    flexible: float
    alpha: np.ndarray


def shear_slope_matrix(vehicle: Vehicle) -> np.ndarray | None:
    r"""Centreline slope from shear at each station per unit station load.

    For the beam clamped at station 0 under a unit load at station
    :math:`n \ge 1` the transverse force is :math:`V = 1` aft of
    :math:`x_n` and 0 forward of it, so the shear strain
    :math:`\gamma = V / kGA` jumps at the loaded station.  The slope there
    is the mean over the station's share of the length (half-way to each
    neighbour, :math:`l^-_r = h_{r-1}/2` aft and :math:`l^+_r = h_r/2`
    forward of it),

    .. math::

        G_{r,n} = \frac{l^-_r}{l^-_r + l^+_r}\,\frac{V(x_r^-)}{kGA(x_r^-)}
                  + \frac{l^+_r}{l^-_r + l^+_r}\,\frac{V(x_r^+)}{kGA(x_r^+)},
        \qquad V(x_r^-) = [n \ge r],\; V(x_r^+) = [n > r],

    each side with its own side's kGA.  The tail's share lies forward of
    it (:math:`l^-_0 = 0`: for self-equilibrated loads :math:`V(x_0^+) =
    \sum_{n \ge 1} F_n` exactly as in the free vehicle), so
    :math:`G_{0,n} = 1 / kGA(x_0^+)`; the nose's lies aft of it; column 0
    is zero.  The
    centreline slope is :math:`w'_r = \psi_r + \sum_n G_{r,n} F_n`.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (SI units).

    Returns
    -------
    ndarray, shape (p, p), or None
        G [rad/N]; None without ``kga`` (no shear deformation).
    """
    if vehicle.kga is None:
        return None
    aft, fwd = assemble(vehicle).kga_sides
    p = vehicle.n_stations
    h = np.diff(vehicle.x)
    la, lf = np.append(0.0, h), np.append(h, 0.0)  # twice the share's parts
    r, n = np.arange(p)[:, None], np.arange(p)[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        g_aft = np.where((n >= r) & (r >= 1), 1.0 / aft[:, None], 0.0)
        g_fwd = np.where(n > r, 1.0 / fwd[:, None], 0.0)
    G = (la / (la + lf))[:, None] * g_aft + (lf / (la + lf))[:, None] * g_fwd
    G[:, 0] = 0.0
    return G


def _slope_map(
    S: np.ndarray, w: np.ndarray, th: np.ndarray, G: np.ndarray, extra: int
) -> np.ndarray:
    """The centreline slopes t = L z of the clamped factored form (p, nf +
    extra): the section rotation psi_r (zero at station 0) plus G F, with
    the station loads F_n = (S z)_{w_n} read from the equilibrium rows."""
    nf = S.shape[0]
    Lmap = np.zeros((w.size, nf + extra))
    Lmap[:, :nf] = G[:, 1:] @ S[w[1:]]
    Lmap[np.arange(1, w.size), th[1:]] += 1.0
    return Lmap


def _clamped(vehicle: Vehicle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense factored-form matrix of the beam clamped at station 0.

    Returns (S, w, th): the matrix [[0, T^T], [T, -f]] without the clamped
    DOFs (station 0's w and aft slope), whose rows for the nodal DOFs read
    (T^T s)_i = F_i (equilibrium; F the nodal loads) and whose rows for the
    forces read T u - f s = 0 (compatibility), so that S z = (F, 0) is
    K u = F; and, per station, the index of its deflection and slope in z
    (-1 for station 0's).
    """
    model = assemble(vehicle)
    clamp = np.array([model.w_st[0], model.th_st[0]])
    free = np.setdiff1d(np.arange(model.n_unknowns), clamp)
    index = np.full(model.n_unknowns, -1)
    index[free] = np.arange(free.size)
    S = model.saddle().toarray()[np.ix_(free, free)]
    return S, index[model.w_st], index[model.th_st]


def fem_influence_coefficients(vehicle: Vehicle) -> tuple[np.ndarray, np.ndarray]:
    """Deflection and slope influence coefficients from the finite elements.

    The beam is clamped at station 0 (deflection and aft-side slope zero);
    unit loads at each station give the nodal solution.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (SI units).

    Returns
    -------
    sigma : ndarray, shape (p, p)
        Deflection at station r per unit load at station n [m/N] (with
        ``kga``: bending plus shear).
    rho : ndarray, shape (p, p)
        Slope at station r per unit load at station n [rad/N].  With ``kga``
        the centreline slope psi_r + G_rn (:func:`shear_slope_matrix`), whose
        row 0 is not zero: the shear strain just forward of the clamp.
    """
    S, w, th = _clamped(vehicle)
    p = vehicle.n_stations
    rhs = np.zeros((S.shape[0], p - 1))
    rhs[w[1:], np.arange(p - 1)] = 1.0
    r, c = equilibrate(S)
    U = c[:, None] * _solve(r[:, None] * S * c[None, :], r[:, None] * rhs)
    sigma = np.zeros((p, p))
    rho = np.zeros((p, p))
    sigma[1:, 1:] = U[w[1:]]
    rho[1:, 1:] = U[th[1:]]
    G = shear_slope_matrix(vehicle)
    if G is not None:  # the centreline slope: psi plus the shear strain
        rho = rho + G
    return sigma, rho


def _cna_s(vehicle: Vehicle, cna_s0: float | None) -> np.ndarray:
    if cna_s0 is not None:
        vehicle = vehicle.with_cna_s0(cna_s0)
    if vehicle.cna_s is None:
        raise VehicleDataError(f"{vehicle.name}: no cna_s (C_N_alpha S) data")
    return np.asarray(vehicle.cna_s)


def fem_divergence(vehicle: Vehicle, cna_s0: float | None = None) -> float | None:
    """Static aeroelastic divergence dynamic pressure by finite elements.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle, with ``cna_s`` (SI units).
    cna_s0 : float, optional
        Replace the tail-panel coefficient C_0 [m^2/rad].

    Returns
    -------
    float or None
        q_div [Pa], the smallest positive real finite eigenvalue q of the trim
        problem A z = q B z (see the module docstring); None if there is none
        (the vehicle does not diverge).  Eigenvalues 1/q below 1e-12 of the
        largest |1/q| count as infinite q.
    """
    C = _cna_s(vehicle, cna_s0)
    S, w, th = _clamped(vehicle)
    m = vehicle.mass
    xr = vehicle.x - vehicle.x_cg
    nf = S.shape[0]
    ia, ib = nf, nf + 1  # columns of a and beta = q b
    G = shear_slope_matrix(vehicle)
    if G is not None:
        return _divergence_shear(S, w, th, G, m, xr, C)
    s = slice(1, None)  # stations with free DOFs (0 is clamped)
    cols = th[s]  # the columns of theta_1 ... theta_{p-1}, the only ones of B
    A = np.zeros((nf + 2, nf + 2))
    Bc = np.zeros((nf + 2, cols.size))  # B[:, cols]
    A[:nf, :nf] = S
    # K u - P (m a - C beta) = q P C theta  (the equilibrium rows of S)
    A[w[s], ia] = -m[s]
    A[w[s], ib] = C[s]
    Bc[w[s], np.arange(cols.size)] = C[s]
    # sum F = 0 and sum (x - x_cg) F = 0, station 0 included (theta_0 = 0)
    A[nf, ia], A[nf, ib] = m.sum(), -C.sum()
    A[nf + 1, ia], A[nf + 1, ib] = m @ xr, -(C @ xr)
    Bc[nf] = -C[s]
    Bc[nf + 1] = -C[s] * xr[s]
    # A z = q B z  =>  z = q A^-1 B[:, cols] z[cols]: mu = 1/q are the
    # eigenvalues of E = (A^-1 B[:, cols])[cols]; the infinite q drop out.
    r, c = equilibrate(A)
    X = c[:, None] * _solve(r[:, None] * A * c[None, :], r[:, None] * Bc)
    mu = scipy.linalg.eigvals(X[cols])
    return _largest_real(mu)


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A x = b for the equilibrated finite-element systems; LAPACK's warning of
    an ill-conditioned A becomes an AccuracyWarning that says what it means
    for the cross-check (its answer may have lost every digit the reciprocal
    condition number does not leave)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", scipy.linalg.LinAlgWarning)
        x = scipy.linalg.solve(A, b)
    for w in caught:
        if issubclass(w.category, scipy.linalg.LinAlgWarning):
            number = r"rcond\s*=\s*(\d[\d.]*(?:[eE][+-]?\d+)?)"
            found = re.search(number, str(w.message))
            rcond = float(found.group(1)) if found else math.nan
            warnings.warn(
                "the finite-element cross-check's system is ill-conditioned "
                f"(reciprocal condition number {rcond:.1e}): its answer is not "
                f"guaranteed beyond eps / rcond = {np.finfo(float).eps / rcond:.0e} "
                "relative",
                AccuracyWarning,
                stacklevel=3,
            )
        else:  # pragma: no cover (nothing else is expected)
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return x


def _largest_real(mu: np.ndarray) -> float | None:
    """1 / the largest positive real eigenvalue mu = 1/q (None if none)."""
    big = np.abs(mu).max()
    real = np.abs(mu.imag) <= 1e-9 * np.abs(mu)
    ok = real & (mu.real > 1e-12 * big)
    if not ok.any():
        return None
    return float(1.0 / mu.real[ok].max())


def _divergence_shear(S, w, th, G, m, xr, C) -> float | None:
    """fem_divergence with shear: the loads see the centreline slopes
    t = L z (:func:`_slope_map`, station 0 included), so A z = q D t and
    mu = 1/q are the eigenvalues of L A^-1 D (p x p)."""
    nf = S.shape[0]
    ia, ib = nf, nf + 1
    p = m.size
    s = slice(1, None)
    A = np.zeros((nf + 2, nf + 2))
    D = np.zeros((nf + 2, p))
    A[:nf, :nf] = S
    A[w[s], ia] = -m[s]
    A[w[s], ib] = C[s]
    D[w[s], np.arange(1, p)] = C[s]
    A[nf, ia], A[nf, ib] = m.sum(), -C.sum()
    A[nf + 1, ia], A[nf + 1, ib] = m @ xr, -(C @ xr)
    D[nf] = -C
    D[nf + 1] = -C * xr
    Lmap = _slope_map(S, w, th, G, 2)
    r, c = equilibrate(A)
    X = c[:, None] * _solve(r[:, None] * A * c[None, :], r[:, None] * D)
    return _largest_real(scipy.linalg.eigvals(Lmap @ X))


def fem_static_margin(
    vehicle: Vehicle, q: float, cna_s0: float | None = None
) -> FEMStaticMargin:
    """Rigid and generalised (flexible) static margins by finite elements.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle, with ``cna_s`` (SI units).
    q : float
        Dynamic pressure [Pa].
    cna_s0 : float, optional
        Replace the tail-panel coefficient C_0 [m^2/rad].

    Returns
    -------
    FEMStaticMargin
        ``rigid`` = x_cg - x_cp [m] and ``flexible`` = x_cg - sum x C alpha /
        sum C alpha [m] for the vehicle deformed under a unit rigid angle of
        attack, balanced by normal and pitch inertia relief.
    """
    q = float(q)
    if not (np.isfinite(q) and q >= 0):
        raise ValueError(f"q must be a finite dynamic pressure >= 0 Pa (got {q!r})")
    C = _cna_s(vehicle, cna_s0)
    S, w, th = _clamped(vehicle)
    m = vehicle.mass
    x = vehicle.x
    x_cg = vehicle.x_cg
    xr = x - x_cg
    nf = S.shape[0]
    ia, it = nf, nf + 1  # normal and pitch acceleration
    s = slice(1, None)
    # F_r = m_r (a + xr_r thdd) - q C_r (1 - theta_r); unknowns (u, a, thdd)
    A = np.zeros((nf + 2, nf + 2))
    rhs = np.zeros(nf + 2)
    A[:nf, :nf] = S
    G = shear_slope_matrix(vehicle)
    if G is None:
        A[w[s], th[s]] -= q * C[s]
    else:  # the loads see the centreline slope t = L z (station 0 included)
        Lmap = _slope_map(S, w, th, G, 2)
        A[w[s]] -= q * C[s, None] * Lmap[s]
    A[w[s], ia] = -m[s]
    A[w[s], it] = -m[s] * xr[s]
    rhs[w[s]] = -q * C[s]
    A[nf, ia], A[nf, it] = m.sum(), m @ xr
    if G is None:
        A[nf, th[s]] = q * C[s]
    else:
        A[nf] += q * (C @ Lmap)
    rhs[nf] = q * C.sum()
    A[nf + 1, ia], A[nf + 1, it] = m @ xr, m @ xr**2
    if G is None:
        A[nf + 1, th[s]] = q * C[s] * xr[s]
    else:
        A[nf + 1] += q * ((C * xr) @ Lmap)
    rhs[nf + 1] = q * (C @ xr)
    r, c = equilibrate(A)
    z = c * _solve(r[:, None] * A * c[None, :], r * rhs)
    theta = np.zeros_like(x)
    if G is None:
        theta[1:] = z[th[s]]
    else:
        theta = Lmap @ z
    alpha = 1.0 - theta
    rigid = -(C @ xr) / C.sum()
    flexible = -((C * alpha) @ xr) / (C @ alpha)
    return FEMStaticMargin(
        q=float(q), rigid=float(rigid), flexible=float(flexible), alpha=alpha
    )
