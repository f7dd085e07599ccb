r"""Static aeroelastic stability: divergence, stability index, static margins.

Quasi-steady trim of a flexible vehicle.  At station r the transverse force is

.. math::

    F_r = m_r u\dot\gamma - q C_r \alpha_r, \qquad
    \alpha_r = \frac{v}{u} - \Big(\frac{dy}{dx}\Big)_r, \qquad
    \Big(\frac{dy}{dx}\Big)_r = \sum_n \rho_{r,n} F_n,

with :math:`C_r = (C_{N_\alpha} S)_r`.  Zero net force and moment fix the
normal acceleration :math:`u\dot\gamma` and the rigid angle of attack
:math:`v/u`; eliminating them leaves, over stations 1 ... p-1,

.. math::

    \frac{1}{q} F = E\, \mathrm{diag}(C)\, \rho\, F, \qquad
    E = I + \frac{m}{M}\, w_1^T + \frac{C}{\bar C}\, w_2^T,\quad
    w_1 = \frac{x_{cp} - x}{x_{cg} - x_{cp}},\quad
    w_2 = \frac{x - x_{cg}}{x_{cg} - x_{cp}},

with :math:`\bar C = \sum_r C_r`, :math:`x_{cp} = \sum_r x_r C_r / \bar C`
(station 0 included).  The largest positive real eigenvalue :math:`\lambda`
gives the divergence dynamic pressure :math:`q_{div} = 1/\lambda`; with none
the vehicle does not diverge.

The flexible (generalised) static margin is
:math:`x_{sm} = x_{cg} - \sum x_r C_r \alpha_r / \sum C_r \alpha_r` for the
vehicle deformed at q under the loads of a unit rigid angle of attack,
balanced by inertia relief in translation and pitch:

.. math::

    F = \Pi^T q\, \mathrm{diag}(C) (\rho F - 1), \qquad
    \Pi^T = I - M R (R^T M R)^{-1} R^T, \quad R = [1, x - x_{cg}] .

It equals the rigid margin :math:`x_{cg} - x_{cp}` at q = 0 and vanishes at
:math:`q = q_{div}`.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from .._numerics import (
    GMRES_ACCEPT,
    GMRES_PASSES,
    GMRES_RTOL,
    NEUTRAL_TOL,
    RCOND_MIN,
    ROUNDOFF_MEASURED,
    check_lift,
    check_q,
    roundoff,
)
from ..accuracy import STABILITY_RTOL
from ..errors import AccuracyWarning, VehicleDataError
from ..model import DistributedVehicle, Vehicle
from ..model.limit import continuous
from ..structure import influence_coefficients, rigid_body_basis
from .roots import (
    DIVERGENCE_BEYOND,
    Condensed,
    dense_path,
    find_root,
    smallest_positive_roots,
)

__all__ = [
    "Divergence",
    "StaticMargin",
    "assess",
    "divergence",
    "static_margin",
    "STABILITY_INDEX_LIMIT",
    "LENGTH_FRACTION",
]

#: The paper's criterion on the stability index: q / q_div <= 1/2.
STABILITY_INDEX_LIMIT = 0.5
#: The paper's criterion on the rigid margin: x_sm,rig >= L / 15 (and >= D_max).
LENGTH_FRACTION = 1.0 / 15.0


@dataclass(frozen=True)
class Divergence:
    """Divergence of a vehicle.

    Attributes
    ----------
    q_div : float or None
        Divergence dynamic pressure [Pa]; None when the vehicle does not
        diverge (no positive real eigenvalue).
    q : float or None
        Flight dynamic pressure the stability index refers to [Pa].
    cna_s0 : float
        Tail-panel coefficient C_0 used [m^2/rad].
    rigid_static_margin : float
        x_cg - x_cp of the rigid vehicle [m].  When it is not positive the
        rigid vehicle is statically unstable and q/q_div says nothing about
        its safety: see :attr:`statically_stable`.
    error_estimate : dict or None
        For a distributed vehicle's continuous limit, the estimated error of
        ``q_div`` and how it was obtained (see :func:`lvlib.model.limit.continuous`).
    """

    q_div: float | None
    q: float | None
    cna_s0: float
    rigid_static_margin: float
    error_estimate: dict | None = None

    @property
    def statically_stable(self) -> bool:
        """True when the rigid vehicle is statically stable (x_cp aft of x_cg)."""
        return bool(self.rigid_static_margin > 0)

    @property
    def diverges(self) -> bool:
        """True when a finite divergence dynamic pressure exists."""
        return self.q_div is not None

    @property
    def stability_index(self) -> float | None:
        """q / q_div; 0 when the vehicle does not diverge, None without q."""
        if self.q is None:
            return None
        return 0.0 if self.q_div is None else self.q / self.q_div

    @property
    def meets_criterion(self) -> bool | None:
        """The paper's criterion q / q_div <= 1/2 (None without q).

        The criterion presumes a statically stable rigid vehicle: for one
        that is not (:attr:`statically_stable` False) this is False whatever
        q / q_div is, since a small or zero index there means nothing.
        """
        s = self.stability_index
        if s is None:
            return None
        return bool(self.statically_stable and s <= STABILITY_INDEX_LIMIT)


@dataclass(frozen=True)
class StaticMargin:
    """Static margins of a vehicle at a dynamic pressure.

    Attributes
    ----------
    rigid : float
        Rigid static margin x_cg - x_cp [m] (positive: centre of pressure
        aft of the centre of gravity, statically stable).
    flexible : float
        Generalised static margin of the deformed vehicle at ``q`` [m].
    q : float
        Dynamic pressure of the flexible margin [Pa].
    x_cg : float
        Centre of gravity [m], in the vehicle's coordinates.
    x_cp : float
        Rigid centre of pressure [m].
    length : float
        Vehicle length L [m].
    max_diameter : float or None
        Maximum diameter D_max [m], if the vehicle states one.
    cna_s0 : float
        Tail-panel coefficient C_0 used [m^2/rad].
    error_estimate : dict or None
        For a distributed vehicle's continuous limit, the estimated error of
        ``flexible`` and how it was obtained (see :func:`lvlib.model.limit.continuous`).
    """

    rigid: float
    flexible: float
    q: float
    x_cg: float
    x_cp: float
    length: float
    max_diameter: float | None
    cna_s0: float
    error_estimate: dict | None = None

    @property
    def length_criterion(self) -> float:
        """L / 15 [m]."""
        return self.length * LENGTH_FRACTION

    @property
    def meets_length_criterion(self) -> bool:
        """x_sm,rig >= L / 15."""
        return bool(self.rigid >= self.length_criterion)

    @property
    def meets_diameter_criterion(self) -> bool | None:
        """x_sm,rig >= D_max (None when D_max is unknown)."""
        if self.max_diameter is None:
            return None
        return bool(self.rigid >= self.max_diameter)


# -- the shared core -------------------------------------------------------------

# Paths.  Both problems act only on the stations that carry lift (C_r != 0):
# the nonzero eigenvalues of E diag(C) rho are those of the n_c x n_c matrix
# diag(C_S) (rho E)_SS (swap the factors of diag(C) = P^T diag(C_S) P), and
# the margin's unknown diag(C)(rho F - 1) vanishes off S.  Up to
# lvlib.stability.roots.DENSE_MAX lifting stations the small matrices are
# formed and solved by LAPACK; beyond, they are applied matrix-free in
# O(p (J + 1)) (Arnoldi for the eigenvalues, GMRES for the margin), so no
# p x p matrix is ever formed.
# the dense cross-check over all stations is refused above this many bytes
_DENSE_FULL_MAX_BYTES = 2 * 1024**3


def shear_rows(ic, S: np.ndarray) -> np.ndarray:
    """The shear strain's part of the centreline slope, rows S, relative to
    the tail's: rho^s[S, :] - rho^s[0, :] (lvlib.structure.influence), zero in
    row 0 (when S[0] = 0) and in column 0.

    Parameters
    ----------
    ic : InfluenceCoefficients
        With ``shear`` given.
    S : ndarray of int
        The rows (stations).

    Returns
    -------
    ndarray, shape (S.size, p)
        [rad/N].
    """
    _, ga, gf = ic.shear
    n = np.arange(ic.x.size)
    return (
        np.where((n >= S[:, None]) & (S[:, None] > 0), ga[S, None], 0.0)
        + np.where(n > S[:, None], gf[S, None], 0.0)
        - gf[0] * (n > 0)
    )


class ClassicalTrim:
    """The classical trim problem of one vehicle: q_div and the flexible margin
    for any C_0 and q, with the per-vehicle quantities that do not depend on
    them computed once."""

    def __init__(self, vehicle: Vehicle) -> None:
        if vehicle.cna_s is None:
            raise VehicleDataError(
                f"{vehicle._where('stations.csv')}: the aeroelastic solvers need a "
                "C_N_alpha S column (cna_s_m2)"
            )
        self.vehicle = vehicle
        self.ic = influence_coefficients(vehicle)
        self.x = self.ic.x  # relative to station 0
        self.m = vehicle.mass
        self.M = float(self.m.sum())
        self.x_cg = float(self.m @ self.x) / self.M
        # the lifting stations S (C_r != 0)
        lift = vehicle.cna_s != 0
        lift[0] = True  # C_0 may be overridden
        self.S = lift.nonzero()[0]

    # C-independent quantities, formed when a path first needs them (an ClassicalTrim
    # lives for one call or one sweep of one immutable vehicle)
    @functools.cached_property
    def R(self) -> np.ndarray:
        """Rigid-body modes [1, x - x_cg], shape (p, 2) (flexible margin)."""
        return rigid_body_basis(self.x, self.m)[0]

    @functools.cached_property
    def W(self) -> np.ndarray:
        """M R (R^T M R)^-1, shape (p, 2) (flexible margin)."""
        return rigid_body_basis(self.x, self.m)[1]

    # With shear deformation the centreline slope at the tail (station 0)
    # is not the clamp's: rho[0, n] = f_0 for n > 0 (the shear strain just
    # forward of the tail, lvlib.structure.influence).  The condensation
    # below eliminates the tail attitude through alpha_0 = theta_0, so it
    # takes the slopes relative to the tail's centreline, rho - 1 rho[0, :]:
    # the same problem, the rigid rotation theta_0 absorbing rho[0, :] F
    # (q_div and the margin, a ratio of the angle distribution, do not
    # change).
    def rho_dot(self, f: np.ndarray) -> np.ndarray:
        """(rho - 1 rho[0, :]) @ f: the slope relative to the tail's."""
        out = self.ic.rho_dot(f)
        return out - out[:1] if self.ic.shear is not None else out

    def rho_full(self) -> np.ndarray:
        """rho - 1 rho[0, :] as a dense p x p matrix (cross-checks)."""
        rho = self.ic.rho()
        return rho - rho[:1] if self.ic.shear is not None else rho

    @functools.cached_property
    def rho_m(self) -> np.ndarray:
        """rho @ (m / M) (matrix-free divergence)."""
        return self.rho_dot(self.m / self.M)

    @functools.cached_property
    def rho_W(self) -> np.ndarray:
        """rho @ W (matrix-free flexible margin)."""
        return self.rho_dot(self.W)

    @functools.cached_property
    def rho_rows(self) -> np.ndarray:
        """rho[S, :] from the closed forms of lvlib.structure.influence (dense paths).

        The flexure part nu[r, n] is x_n eta_r - mu_r for r <= n and
        x_n eta_n - mu_n for r > n: x_n eta_k - mu_k with k = min(r, n).
        Row and column 0 come out zero (the clamp): eta_0 = mu_0 = 0, and no
        joint lies aft of station 0.
        """
        ic, x, S = self.ic, self.x, self.S
        k = np.minimum.outer(S, np.arange(x.size))
        r = x * ic.eta[k] - ic.mu[k]
        if ic.joint_c.size:
            arms = np.maximum(x[:, None] - ic.joint_c, 0.0)  # (p, J)
            r += ((x[S, None] > ic.joint_c) * ic.joint_kappa) @ arms.T
        if ic.shear is not None:
            r += shear_rows(ic, S)
        return r

    # -- checks ------------------------------------------------------------------
    def _where(self, c0: float | None) -> str:
        where = f"{self.vehicle._where('stations.csv')}, column cna_s"
        return where if c0 is None else where + f" with C_0 = {c0:g}"

    def coefficients(self, cna_s0: float | None) -> np.ndarray:
        """C_r with C_0 replaced.

        The total must be positive, and not zero up to round-off: relative to
        sum |C_r| (lift on the vehicle, so that x_cp and the sign of the
        margin mean what they say); x_cp must not sit on x_cg (neutral
        stability) up to round-off relative to the length.
        """
        c = self.vehicle.cna_s.copy()
        c0 = None
        if cna_s0 is not None:
            c0 = float(cna_s0)
            if not np.isfinite(c0):
                raise ValueError(f"cna_s0 must be a finite number (got {cna_s0!r})")
            c[0] = c0
        check_lift(c, self.x, self._where(c0))
        return c

    def check_not_neutral(self, c: np.ndarray) -> float:
        """The rigid margin x_cg - x_cp [m]; refuse x_cp = x_cg up to round-off
        relative to the length."""
        arm = self.x_cg - self.x_cp(c)
        if abs(arm) <= NEUTRAL_TOL * self.x[-1]:
            c0 = None if c[0] == self.vehicle.cna_s[0] else c[0]
            raise ValueError(
                f"{self._where(c0)}: centre of pressure at the centre of gravity "
                f"(x_cg - x_cp = {arm:.3g} m, neutral rigid stability); divergence "
                "is undefined"
            )
        return arm

    def x_cp(self, c: np.ndarray) -> float:
        return float(self.x @ c) / float(c.sum())

    def rho_operator(self):
        """f -> rho @ f for one load vector in O(p (J + 1)), with the joint
        arms formed once (InfluenceCoefficients.rho_dot, specialised to the
        many products of an Arnoldi or GMRES iteration)."""
        ic, x = self.ic, self.x
        B = x * ic.eta - ic.mu
        d = x[:, None] - ic.joint_c[None, :]
        arms = np.where(d > 0, d, 0.0)  # (p, J)
        fwd = (d > 0) * ic.joint_kappa  # kappa_j where x_r > c_j
        armsT = np.ascontiguousarray(arms.T)

        def apply(f: np.ndarray) -> np.ndarray:
            t0 = np.cumsum(f[::-1])[::-1]  # sum over n >= r of f_n
            t1 = np.cumsum((x * f)[::-1])[::-1]  # ... of x_n f_n
            out = ic.eta * t1 - ic.mu * t0
            out[1:] += np.cumsum(B * f)[:-1]  # sum over n < r of B_n f_n
            if arms.shape[1]:
                out += fwd @ (armsT @ f)
            if ic.shear is not None:
                out += ic.shear_slope_dot(t0)
                out -= out[0]  # relative to the tail
            return out

        return apply

    # -- divergence ----------------------------------------------------------------
    def trim_vectors(self, c: np.ndarray):
        """w1, w2 and C / Cbar of E (station 0 set to zero: E acts on 1 ... p-1)."""
        x = self.x
        x_cp = self.x_cp(c)
        arm = self.x_cg - x_cp
        w1 = (x_cp - x) / arm
        w2 = (x - self.x_cg) / arm
        cn = c / c.sum()
        w1[0] = w2[0] = cn[0] = 0.0
        return w1, w2, cn

    def condensed(self, c: np.ndarray) -> Condensed:
        """The divergence operator diag(C_S) (rho E)_SS over the lifting
        stations S >= 1, as :class:`lvlib.stability.roots.Condensed`: its
        eigenvalues are 1/q of the roots of the trim pencil (the classical
        problem's closed-form condensation; module docstring)."""
        arm = self.x_cg - self.x_cp(c)
        S = self.S[1:]
        cS = c[S]
        says = dict(
            what=f"the divergence operator of {self.vehicle.name}",
            beyond=DIVERGENCE_BEYOND,
        )
        if not cS.any():  # no lift off the clamp: the operator is zero
            return Condensed(0, **says)
        if dense_path(S.size):
            K = []  # formed once, for the eigenvalues, the products and the norm

            def matrix():
                if not K:
                    K.append(self._trim_matrix(c, arm))
                return K[0]

            def matvec(y):  # (roots.ARNOLDI_FIRST: ARPACK on the formed matrix)
                return matrix() @ y

            def norm():  # ||K||_inf
                return float(np.abs(matrix()).sum(axis=1).max())

            return Condensed(S.size, matrix=matrix, matvec=matvec, norm=norm, **says)
        matvec = self._trim_matvec(c)

        def norm():  # ||K||_inf by the action on the ones (exact for K >= 0)
            return float(np.abs(matvec(np.ones(S.size))).max())

        return Condensed(S.size, matvec=matvec, norm=norm, **says)

    def _trim_matrix(self, c: np.ndarray, arm: float) -> np.ndarray:
        """E diag(C) rho -> diag(C_S) (rho E)_SS: rho_SS plus the two rank-one
        terms (rho m / M) w1^T and (rho C / Cbar) w2^T."""
        S = self.S[1:]
        xS = self.x[S]
        rows = self.rho_rows[1:]  # rho[S, :]
        with np.errstate(all="ignore"):
            w1 = (self.x_cg - arm - xS) / arm  # (x_cp - x) / (x_cg - x_cp)
            w2 = (xS - self.x_cg) / arm
            u1 = rows @ self.m / self.M
            u2 = rows @ c / c.sum()
            K = rows[:, S] + u1[:, None] * w1 + u2[:, None] * w2
            K *= c[S, None]
        if not np.isfinite(K).all():
            raise ValueError(self._overflow(c, "the divergence matrix"))
        return K

    def _trim_matvec(self, c: np.ndarray):
        """The divergence operator applied to a vector in O(p (J + 1))."""
        S = self.S[1:]
        p = self.x.size
        cS = c[S]
        w1, w2, _ = self.trim_vectors(c)
        rho_m = self.rho_m
        rho_c = self.rho_dot(c / c.sum() * (np.arange(p) > 0))
        rho = self.rho_operator()
        if not np.isfinite(cS).all() or not np.isfinite(rho_c).all():
            raise ValueError(self._overflow(c, "the divergence operator"))

        def matvec(v):
            u = np.zeros(p)
            u[S] = v
            return cS * (rho(u)[S] + rho_m[S] * (w1 @ u) + rho_c[S] * (w2 @ u))

        return matvec

    def q_div(self, c: np.ndarray) -> float | None:
        """Divergence dynamic pressure [Pa]: the smallest positive root of the
        trim pencil, 1 / the largest positive real eigenvalue of
        :meth:`condensed` (:func:`lvlib.stability.roots.find_root`)."""
        self.check_not_neutral(c)
        try:
            return find_root(self.condensed(c), stacklevel=4).value
        except np.linalg.LinAlgError as e:
            raise ValueError(f"{self._where(c[0])}: {e}") from None

    # -- flexible margin -----------------------------------------------------------
    def flexible_margin(self, c: np.ndarray, q: float) -> float:
        r"""Generalised static margin, relative coordinates [m].

        With g = diag(C) (rho F - 1) (zero where C_r = 0) the loads are
        F = q Pi^T g and the margin system reads, on the lifting stations S,

            (I - q diag(C_S) [rho_SS - (rho W)_S R_S^T]) g_S = -C_S,

        after which alpha_S = -g_S / C_S and x_sm = x_cg - x_S.g_S / sum g_S.
        """
        if q == 0:
            return self.x_cg - self.x_cp(c)
        S = self.S
        R_S = self.R[S]
        cS = c[S]
        with np.errstate(all="ignore"):
            if dense_path(S.size):
                rows = self.rho_rows
                K = rows[:, S] - (rows @ self.W) @ R_S.T
                K *= -q * cS[:, None]
                growth = np.abs(K).sum(axis=1).max()  # || q C G ||_inf
                K[np.diag_indices_from(K)] += 1.0
                if not np.isfinite(K).all():
                    raise ValueError(self._overflow(c, "the flexible-margin matrix", q))
                g = self._solve_margin(K, -cS, c, q)
            else:
                g, growth = self._margin_gmres(c, q, S, self.rho_W[S], R_S, cS)
            total = g.sum()
            xm = self.x_cg - (self.x[S] @ g) / total
        if not np.isfinite(xm):
            raise ValueError(self._overflow(c, "the flexible margin", q))
        est = roundoff(growth)
        if est > STABILITY_RTOL:
            # a lumped mesh of a distributed vehicle has no stations.csv
            where = self._where(c[0]) if self.vehicle.path else self.vehicle.name
            warnings.warn(
                f"{where}: the flexible margin at q = {q:g} Pa is "
                + (
                    f"computed to about {est:.0e} relative only"
                    if growth <= ROUNDOFF_MEASURED
                    else "of unestimated accuracy"
                )
                + f": q C_N_alpha S rho is {growth:.1e} (a vehicle very stiff "
                "against its lift, or q far above it), and round-off grows with "
                f"it (lvlib's estimate holds up to {ROUNDOFF_MEASURED:.0e})",
                AccuracyWarning,
                stacklevel=3,
            )
        return float(xm)

    def _solve_margin(self, K, b, c, q) -> np.ndarray:
        """Solve K g = b with rows equilibrated; refuse an ill-conditioned K."""
        scale = 1.0 / np.abs(K).max(axis=1)
        K *= scale[:, None]
        with warnings.catch_warnings():
            warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
            try:
                lu = scipy.linalg.lu_factor(K, check_finite=False)
            except (np.linalg.LinAlgError, scipy.linalg.LinAlgWarning):
                raise VehicleDataError(self._singular(c, q, 0.0)) from None
        rcond, _ = scipy.linalg.lapack.dgecon(lu[0], np.abs(K).sum(axis=0).max())
        if not rcond > RCOND_MIN:
            raise VehicleDataError(self._singular(c, q, rcond))
        return scipy.linalg.lu_solve(lu, scale * b, check_finite=False)

    def _margin_gmres(self, c, q, S, rho_W, R_S, cS) -> np.ndarray:
        p = self.x.size
        rho = self.rho_operator()
        qc = q * cS
        if not np.isfinite(qc).all():
            raise ValueError(self._overflow(c, "the flexible-margin system", q))

        def matvec(g):
            g = np.asarray(g).reshape(-1)
            u = np.zeros(p)
            u[S] = g
            return g - qc * (rho(u)[S] - rho_W @ (R_S.T @ g))

        n = S.size
        op = scipy.sparse.linalg.LinearOperator((n, n), matvec, dtype=float)
        g = None
        for _ in range(GMRES_PASSES):
            # restarted from the last pass's solution: a pass can stall short
            # of GMRES_ACCEPT (1.1e-10 at q/q_div = 0.5 on a 301-station
            # lifting vehicle, refused as singular), the next reaches it (5.6e-11)
            g, _ = scipy.sparse.linalg.gmres(
                op,
                -cS,
                x0=g,
                rtol=GMRES_RTOL,
                atol=0.0,
                restart=min(n, 200),
                maxiter=20,
            )
            res = np.linalg.norm(matvec(g) + cS) / np.linalg.norm(cS)
            if res <= GMRES_ACCEPT:
                break
        # || q C G ||_inf estimated by its action on the ones (exact for a
        # nonnegative C G; the round-off warning's size, not a bound)
        ones = np.ones(n)
        growth = float(np.abs(matvec(ones) - ones).max())
        # Judged by the true residual, recomputed: GMRES's own info != 0 only
        # says it stopped short of its (very strict) rtol, which refused
        # well-conditioned systems whose residual was 4e-13 (issue 20)
        if not res <= GMRES_ACCEPT:
            raise VehicleDataError(
                f"{self._where(c[0])}: the flexible-margin system at q = {q:g} Pa "
                f"did not converge (GMRES relative residual {res:.1e}): the "
                "system is singular or ill-conditioned there (q/q_div = "
                f"{self._index(c, q)})"
            )
        return g, growth

    def _overflow(self, c, what: str, q: float | None = None) -> str:
        at = "" if q is None else f" at q = {q:g} Pa"
        return (
            f"{self._where(c[0])}: {what}{at} is not finite: q C_N_alpha S or the "
            "influence coefficients overflow floating point (C_0 = "
            f"{c[0]:g} m^2/rad, max |C| = {np.abs(c).max():g} m^2/rad)"
        )

    def _singular(self, c, q: float, rcond: float) -> str:
        return (
            f"{self._where(c[0])}: the flexible-margin system at q = {q:g} Pa is "
            f"singular or ill-conditioned (reciprocal condition number {rcond:.1e}):"
            f" the flexible margin cannot be trusted there ({self._suspects()}; "
            f"q/q_div = {self._index(c, q)})"
        )

    def _suspects(self) -> str:
        """What makes a margin system ill-conditioned, naming its files."""
        v = self.vehicle
        lift = f"C_N_alpha S contrast in {v._where('stations.csv')}"
        if not v.joint_kappa.size:
            return lift
        j = int(np.argmax(v.joint_kappa))
        return (
            f"a nearly hinged joint in {v._where('joints.csv')} (the softest: "
            f"x = {v.joint_x[j]:g} m, kappa = {v.joint_kappa[j]:.3g} rad/(N m)), "
            f"or {lift}"
        )

    def _index(self, c, q: float) -> str:
        try:
            qd = self.q_div(c)
        except ValueError:
            return "unknown"
        return "0 (no divergence)" if qd is None else f"{q / qd:.4g}"

    # -- the original formulation over all stations (cross-check, small p) ----------
    def _check_dense(self) -> None:
        p = self.x.size
        if 3 * 8 * p * p > _DENSE_FULL_MAX_BYTES:
            raise MemoryError(
                f"{self.vehicle.name}: the dense cross-check at p = {p} stations "
                f"needs {3 * 8 * p * p / 1024**3:.1f} GiB"
            )

    def q_div_dense(self, c: np.ndarray) -> float | None:
        """q_div from the full (p-1) x (p-1) matrix E diag(C) rho (cross-check)."""
        self._check_dense()
        x, m = self.x, self.m
        x_cp = self.x_cp(c)
        arm = self.x_cg - x_cp
        w1 = (x_cp - x) / arm
        w2 = (x - self.x_cg) / arm
        s = slice(1, None)
        E = (
            np.eye(x.size - 1)
            + np.outer(m[s] / self.M, w1[s])
            + np.outer(c[s] / c.sum(), w2[s])
        )
        A = E @ (c[s, None] * self.rho_full()[s, s])
        q = smallest_positive_roots(np.linalg.eigvals(A))
        return None if np.isnan(q) else float(q)

    def flexible_margin_dense(self, c: np.ndarray, q: float) -> float:
        """Flexible margin from the full p x p system (cross-check)."""
        self._check_dense()
        p = self.x.size
        rho = self.rho_full()
        R, W = rigid_body_basis(self.x, self.m)
        PiT = np.eye(p) - W @ R.T
        lhs = np.eye(p) - q * PiT @ (c[:, None] * rho)
        F = np.linalg.solve(lhs, -q * (PiT @ c))
        alpha = 1.0 - rho @ F
        ca = c * alpha
        return self.x_cg - (self.x @ ca) / ca.sum()


NO_TAIL_PANEL = (
    "a distributed vehicle has no tail-panel station: change the dcna_s_dx or "
    "k1 column of properties.csv instead"
)


@continuous(
    refined={"q_div": "q_div_Pa"},
    what="divergence dynamic pressure",
    lumped_only={"cna_s0": NO_TAIL_PANEL},
    finish=lambda r, dv, args: {"cna_s0": math.nan},
)
def divergence(
    vehicle: Vehicle, cna_s0: float | None = None, q: float | None = None
) -> Divergence:
    """Divergence dynamic pressure and stability index of a vehicle.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle; needs C_N_alpha S per station (or per unit length).
    cna_s0 : float, optional
        Tail-panel coefficient C_0 [m^2/rad] replacing ``vehicle.cna_s[0]``
        (lumped vehicles only).
    q : float, optional
        Flight dynamic pressure [Pa] for the stability index; defaults to the
        vehicle's ``[flight] dynamic_pressure_Pa`` (None if it has none).
    rtol : float, optional
        Distributed vehicles only: the relative tolerance of the continuous
        limit (default 1e-8); the result's ``error_estimate`` states what was
        reached (:func:`lvlib.model.limit.continuous`).
    n_stations : int, optional
        Distributed vehicles only: solve the lumped vehicle of about this many
        stations instead (no extrapolation, no error estimate).

    Returns
    -------
    Divergence
        ``q_div`` [Pa] or None when the vehicle does not diverge, and the
        stability index q/q_div when a flight dynamic pressure is known.
    """
    q = check_q(vehicle.dynamic_pressure if q is None else q)
    return _divergence(ClassicalTrim(vehicle), cna_s0, q)


def _divergence(
    aero: ClassicalTrim, cna_s0: float | None, q: float | None
) -> Divergence:
    c = aero.coefficients(cna_s0)
    return Divergence(
        q_div=aero.q_div(c),
        q=q,
        cna_s0=float(c[0]),
        rigid_static_margin=float(aero.x_cg - aero.x_cp(c)),
    )


@continuous(
    refined={"flexible": "flexible_m"},
    what="flexible static margin",
    lumped_only={"cna_s0": NO_TAIL_PANEL},
    exact=lambda args: args.get("q", 0.0) == 0,
    finish=lambda r, dv, args: {"cna_s0": math.nan, "length": dv.length},
)
def static_margin(
    vehicle: Vehicle, q: float = 0.0, cna_s0: float | None = None
) -> StaticMargin:
    """Rigid and flexible (generalised) static margin of a vehicle.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle; needs C_N_alpha S per station (or per unit length).
    q : float, optional
        Dynamic pressure of the flexible margin [Pa] (default 0: the flexible
        margin equals the rigid one).  The margin vanishes at q = q_div; above
        it the number is the continuation of the trimmed solution, which is
        no longer a stable trim (it changes sign through a pole and can
        exceed the rigid margin): judge a vehicle by q / q_div first.
    cna_s0 : float, optional
        Tail-panel coefficient C_0 [m^2/rad] replacing ``vehicle.cna_s[0]``
        (lumped vehicles only).
    rtol : float, optional
        Distributed vehicles only: the relative tolerance of the continuous
        limit (default 1e-8); the result's ``error_estimate`` states what was
        reached (:func:`lvlib.model.limit.continuous`).
    n_stations : int, optional
        Distributed vehicles only: solve the lumped vehicle of about this many
        stations instead (no extrapolation, no error estimate).

    Returns
    -------
    StaticMargin
        Rigid and flexible margins, x_cg, x_cp, length [m] and the paper's
        criteria (x_sm,rig >= L/15, x_sm,rig >= D_max).
    """
    return _static_margin(ClassicalTrim(vehicle), check_q(q), cna_s0)


def _static_margin(aero: ClassicalTrim, q: float, cna_s0: float | None) -> StaticMargin:
    vehicle = aero.vehicle
    c = aero.coefficients(cna_s0)
    x0 = vehicle.x[0]
    x_cp = aero.x_cp(c)
    return StaticMargin(
        rigid=float(aero.x_cg - x_cp),
        flexible=float(aero.flexible_margin(c, q)),
        q=q,
        x_cg=float(aero.x_cg + x0),
        x_cp=float(x_cp + x0),
        length=vehicle.length,
        max_diameter=vehicle.max_diameter,
        cna_s0=float(c[0]),
    )


def assess(
    vehicle: Vehicle | DistributedVehicle,
    q: float | None = None,
    cna_s0: float | None = None,
    *,
    rtol: float | None = None,
    n_stations: int | None = None,
) -> tuple[Divergence, StaticMargin]:
    """Divergence and static margins at one flight condition, computed once.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle; needs C_N_alpha S per station (or per unit length).
    q : float, optional
        Flight dynamic pressure [Pa]; defaults to the vehicle's.  Without one
        the flexible margin is evaluated at q = 0 (where it is the rigid one).
    cna_s0 : float, optional
        Tail-panel coefficient C_0 [m^2/rad] replacing ``vehicle.cna_s[0]``
        (lumped vehicles only).
    rtol, n_stations : optional
        For a distributed vehicle, as for :func:`divergence`: the tolerance of
        the continuous limit, or one lumped mesh of about ``n_stations``.

    Returns
    -------
    (Divergence, StaticMargin)
        As :func:`divergence` and :func:`static_margin` would return them
        (for a lumped vehicle from one set of influence coefficients).
    """
    q = check_q(vehicle.dynamic_pressure if q is None else q)
    if isinstance(vehicle, Vehicle) and rtol is None and n_stations is None:
        with vehicle._honest_errors():  # as divergence and static_margin say them
            aero = ClassicalTrim(vehicle)  # one set of influence coefficients for both
            return _divergence(aero, cna_s0, q), _static_margin(aero, q or 0.0, cna_s0)
    kw = dict(rtol=rtol, n_stations=n_stations)
    return (
        divergence(vehicle, cna_s0, q, **kw),
        static_margin(vehicle, q or 0.0, cna_s0, **kw),
    )
