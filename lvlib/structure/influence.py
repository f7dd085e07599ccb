r"""Influence coefficients of the beam clamped at station 0.

With the stiffness integrals (positions measured from station 0)

.. math::

    \eta_r = \int_0^{x_r} \frac{dx}{EI}, \quad
    \mu_r = \int_0^{x_r} \frac{x\,dx}{EI}, \quad
    \beta_r = \int_0^{x_r} \frac{x^2\,dx}{EI},

the flexure coefficients are, for :math:`r \le n`,

.. math::

    \alpha_{r,n} = \beta_r - (x_n + x_r)\mu_r + x_n x_r \eta_r = \alpha_{n,r},
    \qquad
    \nu_{r,n} = x_n \eta_r - \mu_r, \quad \nu_{r,n} = \nu_{n,n}\ (r > n),

and a joint u at :math:`c_u` with flexibility :math:`\kappa_u` adds, for
:math:`x_r > c_u` and :math:`x_n > c_u` (zero otherwise),

.. math::

    \delta^{(u)}_{r,n} = \kappa_u (x_r - c_u)(x_n - c_u), \qquad
    \xi^{(u)}_{r,n} = \kappa_u (x_n - c_u).

Then :math:`\sigma = \alpha + \sum_u \delta^{(u)}` (deflection at r per unit
load at n, m/N) and :math:`\rho = \nu + \sum_u \xi^{(u)}` (slope at r per unit
load at n, rad/N).  Row and column 0 are zero (the clamp).

**Shear deformation** (a vehicle with ``kga``, the Timoshenko beam of
``docs/timoshenko.md``).  The centreline slope exceeds the section rotation
by the shear strain V / kGA.  A unit load at :math:`x_n` makes the shear 1
on :math:`[0, x_n)` and 0 forward of it, so the shear adds

.. math::

    \sigma^s_{r,n} = S_{\min(r,n)}, \qquad
    S_r = \int_0^{x_r} \frac{dx}{\kappa G A},

to the deflection (symmetric, positive semidefinite) and, to the slope of
the centreline at station r (which the angle of attack follows),

.. math::

    \rho^s_{r,n} = [n \ge r > 0]\, a_r + [n > r]\, f_r, \qquad
    a_r = \frac{w^-_r}{\kappa G A(x_r^-)}, \quad
    f_r = \frac{w^+_r}{\kappa G A(x_r^+)},

with :math:`w^-_r = h_{r-1} / (h_{r-1} + h_r)` and :math:`w^+_r = 1 - w^-_r`
(:math:`h_r = x_{r+1} - x_r`; :math:`h_{-1} = h_{p-1} = 0`).  The shear
strain jumps at a loaded station, so the slope there is taken as the mean
of the centreline's slope over the station's share of the length, half-way
to each neighbour: the share's aft part sees the shear just aft of the
station, its forward part the shear just forward of it.  The tail's share
lies forward of it, the nose's aft of it; two stations either side of a
joint (a distributed vehicle's lumping) each take their own side.  With the
plain mean of the two sides instead, the end stations' shares would be
wrong by O(h), and the static problems would converge at first order only
(measured: 0.68, 0.86 against 2.0 with this rule, tests/unit/test_timoshenko.py).
Shear does not turn the sections: the rotation of the section is
:math:`\nu + \sum_u \xi^{(u)}` as before (:meth:`InfluenceCoefficients.psi`).

The integrals are exact for the vehicle's EI representation: piecewise
constant ("step") or piecewise linear ("linear") between table rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import dsyrk

from ..errors import VehicleDataError
from ..model import Vehicle
from ..model.limit import require_lumped

__all__ = [
    "InfluenceCoefficients",
    "forward_sums",
    "influence_coefficients",
    "integrals",
    "rigid_body_basis",
    "shear_integrals",
    "stiffness_integrals",
    "vehicle_shear",
]

# |k| below which the linear-EI integrals are computed by quadrature (see
# _lin_moments): 10-point Gauss-Legendre on [0, 1], nodes s_g and the weights
# times s_g^m (m = 0, 1, 2) as a (10, 3) matrix
_QUAD_K = 0.3
_GL_S, _GL_W = np.polynomial.legendre.leggauss(10)
_GL_S = 0.5 * (_GL_S + 1.0)
_GL_WM = 0.5 * _GL_W[:, None] * _GL_S[:, None] ** np.arange(3.0)


def _lin_moments(
    k: np.ndarray, log_r: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""I_m = \int_0^1 s^m / (1 + k s) ds for m = 0, 1, 2 (k > -1), to round-off.

    ``log_r`` is log(1 + k), passed in as log(e_b) - log(e_a) so that it stays
    exact when the EI ratio r = 1 + k is far from 1 (for r below 1e-16,
    1 + k rounds to 0 and log1p(k) would be -inf).  Closed forms (I_0 =
    log(r) / k and the recurrence I_m = (1/m - I_{m-1}) / k) for |k| >= 0.3;
    below that, where the recurrence would cancel, 10-point Gauss-Legendre
    quadrature: the integrand's pole s = -1/k lies outside the Bernstein
    ellipse of parameter rho = 11.2 for |k| < 0.3, so the rule's error is
    below rho^-20 ~ 1e-21 (checked against 50-digit values,
    tests/unit/test_influence.py).
    """
    k = np.asarray(k, dtype=float)
    small = np.abs(k) < _QUAD_K
    # 1 + k s > 0 on [0, 1] (k > -1); a huge k gives 1/inf = 0, unused
    s0, s1, s2 = ((1.0 / (1.0 + k[:, None] * _GL_S)) @ _GL_WM).T
    if small.all():  # the usual case: EI varies little within a grid interval
        return s0, s1, s2
    kb = np.where(small, 1.0, k)
    c0 = np.where(small, 0.0, log_r) / kb
    c1 = (1.0 - c0) / kb
    c2 = (0.5 - c1) / kb
    return np.where(small, s0, c0), np.where(small, s1, c1), np.where(small, s2, c2)


def stiffness_integrals(vehicle: Vehicle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Exact stiffness integrals eta, mu, beta at every station.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle; positions are taken relative to station 0.

    Returns
    -------
    eta : ndarray, shape (p,)
        :math:`\int_0^{x_r} dx/EI` [1/(N m)].
    mu : ndarray, shape (p,)
        :math:`\int_0^{x_r} x\,dx/EI` [1/N].
    beta : ndarray, shape (p,)
        :math:`\int_0^{x_r} x^2 dx/EI` [m/N].

    Raises
    ------
    ValueError
        For a DistributedVehicle (pass one of its meshes, ``dv.lumped(n)``).
    """
    require_lumped(vehicle, "stiffness_integrals")
    x0 = vehicle.x[0]
    return integrals(
        vehicle.x - x0,
        vehicle.ei_x - x0,
        vehicle.ei,
        vehicle.interpolation,
        lambda: vehicle._where("stiffness.csv"),
    )[0]


def _interval_integrals(
    xs: np.ndarray, tx: np.ndarray, ei: np.ndarray, interpolation: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Grid (stations and EI rows) and, per grid interval [a, b], the local
    integrals J_j = int_a^b (x - a)^j / EI dx, j = 0, 1, 2 (may overflow)."""
    inner = tx[(tx > 0) & (tx < xs[-1])]
    grid = xs
    if inner.size:  # merge the sorted rows into the sorted stations
        grid = np.concatenate([xs, inner])
        grid.sort()
        keep = np.empty(grid.size, dtype=bool)
        keep[0] = True
        np.not_equal(grid[1:], grid[:-1], out=keep[1:])
        grid = grid[keep]
    a, b = grid[:-1], grid[1:]
    h = b - a
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        if interpolation == "step":
            k = np.searchsorted(tx, a, side="right") - 1
            w = h / ei[k]
            return grid, w, w * h / 2.0, w * h * h / 3.0
        # the EI row interval of each grid interval (clip(ss(tx) - 1, 0, k - 2))
        k = np.searchsorted(tx[1:-1], a, side="right")
        t0, t1 = tx[k], tx[k + 1]
        e0, e1 = ei[k], ei[k + 1]
        # convex combinations: exact at the rows and never <= 0 in between
        # (e0 + slope (x - t0) loses e1 entirely when e1 << e0)
        ta, tb = (a - t0) / (t1 - t0), (b - t0) / (t1 - t0)
        ea = e0 * (1.0 - ta) + e1 * ta
        eb = e0 * (1.0 - tb) + e1 * tb
        i0, i1, i2 = _lin_moments((eb - ea) / ea, np.log(eb) - np.log(ea))
        w = h / ea
        return grid, w * i0, w * h * i1, w * h * h * i2


def integrals(
    xs: np.ndarray,
    tx: np.ndarray,
    ei: np.ndarray,
    interpolation: str,
    where,
    column: str = "ei",
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """(eta, mu, beta) at stations ``xs`` (from station 0) for the EI table
    (``tx`` from station 0, ``ei``), and the (grid, J0, J1, J2) of
    :func:`_interval_integrals`; raises VehicleDataError naming ``where``
    (the stiffness file, or a callable giving it) and the table row if an
    integral is not finite."""
    grid, J0, J1, J2 = _interval_integrals(xs, tx, ei, interpolation)
    a = grid[:-1]
    cum = np.zeros((3, grid.size))
    with np.errstate(over="ignore", invalid="ignore"):
        cum[0, 1:], cum[1, 1:] = J0, a * J0 + J1
        cum[2, 1:] = a * a * J0 + 2 * a * J1 + J2
        np.cumsum(cum, axis=1, out=cum)
    if not np.isfinite(cum[:, -1]).all():  # a cumulative sum stays non-finite
        bad = ~np.isfinite(cum).all(axis=0)
        i = int(np.argmax(bad)) - 1  # first grid interval with a bad integral
        row = int(np.clip(np.searchsorted(tx, grid[i], side="right"), 1, tx.size))
        where = where() if callable(where) else where
        raise VehicleDataError(
            f"{where}, row {row}, column {column}: the flexibility integrals of "
            f"1/{column} overflow double precision ({column} too small or too "
            "widely spread)"
        )
    at = np.searchsorted(grid, xs)
    eta, mu, beta = cum[:, at]
    return (eta, mu, beta), (grid, J0, J1, J2)


def shear_integrals(
    xs: np.ndarray, tx: np.ndarray, kga: np.ndarray, interpolation: str, where
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""The shear flexibility at the stations: S, g^- and g^+.

    Parameters
    ----------
    xs : ndarray, shape (p,)
        Stations measured from station 0 [m].
    tx : ndarray, shape (k,)
        Stiffness rows measured from station 0 [m].
    kga : ndarray, shape (k,)
        Shear stiffness kappa G A at the rows [N], with EI's ``interpolation``.
    interpolation : {"step", "linear"}
        As for EI (two rows at one x are a jump of a linear table).
    where : str or callable
        The stiffness file, for an overflow message.

    Returns
    -------
    S : ndarray, shape (p,)
        :math:`\int_0^{x_r} dx / \kappa G A` [m/N], exact for the table.
    g_aft, g_fwd : ndarray, shape (p,)
        :math:`1/\kappa G A` just aft of and just forward of each station
        [1/N] (equal except where the table jumps at a station).
    """
    S = integrals(xs, tx, kga, interpolation, where, column="kga")[0][0]
    n = tx.size
    if interpolation == "step" or n == 1:
        aft = np.clip(np.searchsorted(tx, xs, side="left") - 1, 0, n - 1)
        fwd = np.clip(np.searchsorted(tx, xs, side="right") - 1, 0, n - 1)
        return S, 1.0 / kga[aft], 1.0 / kga[fwd]

    def at(k):
        k = np.clip(k, 0, n - 2)
        t0, t1 = tx[k], tx[k + 1]
        span = t1 - t0
        t = np.clip((xs - t0) / np.where(span > 0, span, 1.0), 0.0, 1.0)
        t = np.where(span > 0, t, 1.0)
        return 1.0 / (kga[k] * (1.0 - t) + kga[k + 1] * t)

    return (
        S,
        at(np.searchsorted(tx, xs, side="left") - 1),
        at(np.searchsorted(tx, xs, side="right") - 1),
    )


@dataclass(frozen=True, eq=False)
class InfluenceCoefficients:
    r"""Influence coefficients of a vehicle, as dense matrices or as operators.

    The dense matrices cost O(p^2); the ``*_dot`` products use the
    cumulative-sum structure of the flexure terms and cost O(p (J + k)) for
    k load cases and J joints.

    Attributes
    ----------
    x : ndarray, shape (p,)
        Station positions relative to station 0 [m].
    eta, mu, beta : ndarray, shape (p,)
        Stiffness integrals (see :func:`stiffness_integrals`).
    joint_c : ndarray, shape (J,)
        Joint positions relative to station 0 [m].
    joint_kappa : ndarray, shape (J,)
        Joint flexibilities [rad/(N m)].
    shear : tuple of ndarray or None
        (S, a, f) of :func:`vehicle_shear`; None without shear deformation.
    """

    x: np.ndarray
    eta: np.ndarray
    mu: np.ndarray
    beta: np.ndarray
    joint_c: np.ndarray
    joint_kappa: np.ndarray
    shear: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    # helpers: alpha[r, n] = A_r + x_n B_r and nu[r, n] = x_n eta_r - mu_r (r <= n)
    @property
    def _A(self) -> np.ndarray:
        return self.beta - self.x * self.mu

    @property
    def _B(self) -> np.ndarray:
        return self.x * self.eta - self.mu

    def joint_arms(self) -> np.ndarray:
        """(x_r - c_u) where x_r > c_u, else 0; shape (p, J)."""
        d = self.x[:, None] - self.joint_c[None, :]
        return np.where(d > 0, d, 0.0)

    # -- dense matrices -----------------------------------------------------
    def alpha(self) -> np.ndarray:
        """Flexure deflection coefficients alpha [m/N], shape (p, p), symmetric."""
        up = np.triu(self._A[:, None] + self._B[:, None] * self.x[None, :])
        return up + np.triu(up, 1).T

    def nu(self) -> np.ndarray:
        """Flexure slope coefficients nu [rad/N], shape (p, p)."""
        up = self.eta[:, None] * self.x[None, :] - self.mu[:, None]
        r = np.arange(self.x.size)
        return np.where(r[:, None] <= r[None, :], up, self._B[None, :])

    def delta(self) -> np.ndarray:
        """Joint deflection coefficients sum_u delta^(u) [m/N], shape (p, p)."""
        d = self.joint_arms() * np.sqrt(self.joint_kappa)
        return d @ d.T

    def xi(self) -> np.ndarray:
        """Joint slope coefficients sum_u xi^(u) [rad/N], shape (p, p)."""
        d = self.joint_arms()
        return ((d > 0) * self.joint_kappa) @ d.T

    def sigma(self) -> np.ndarray:
        """Total deflection coefficients sigma = alpha + delta (+ sigma^s)
        [m/N], (p, p)."""
        s = self.alpha()
        if self.joint_c.size:
            up = np.triu(self.delta())
            s += up + np.triu(up, 1).T  # exactly symmetric
        if self.shear is not None:
            S = self.shear[0]
            s += S[np.minimum.outer(np.arange(S.size), np.arange(S.size))]
        return s

    def sigma_diagonal(self) -> np.ndarray:
        """sigma_rr [m/N], shape (p,), in O(p (J + 1)) (flexure, joints and
        shear)."""
        sdiag = self.beta - self.x * (2.0 * self.mu - self.x * self.eta)
        if self.joint_c.size:
            sdiag = sdiag + (self.joint_arms() ** 2) @ self.joint_kappa
        if self.shear is not None:
            sdiag = sdiag + self.shear[0]
        return sdiag

    def shear_slope(self) -> np.ndarray:
        """Shear part rho^s of the centreline slope [rad/N], (p, p) (zero
        without shear)."""
        p = self.x.size
        if self.shear is None:
            return np.zeros((p, p))
        _, ga, gf = self.shear
        r = np.arange(p)
        ge = (r[:, None] <= r[None, :]) & (r[:, None] > 0)
        gt = r[:, None] < r[None, :]
        return np.where(ge, ga[:, None], 0.0) + np.where(gt, gf[:, None], 0.0)

    def sigma_upper(self) -> np.ndarray:
        """sigma for LAPACK: Fortran order, only the upper triangle r <= n set.

        One pass over p x p memory (the lower triangle holds junk), for
        symmetric solvers that read one triangle.
        """
        p = self.x.size
        s = np.empty((p, p), order="F")
        np.multiply(self._B[:, None], self.x[None, :], out=s)
        s += self._A[:, None]
        if self.shear is not None:  # S_r on and above the diagonal (r <= n)
            s += self.shear[0][:, None]
        if self.joint_c.size:
            d = np.asfortranarray(self.joint_arms() * np.sqrt(self.joint_kappa))
            s = dsyrk(1.0, d, beta=1.0, c=s, lower=0, overwrite_c=1)
        return s

    def psi(self) -> np.ndarray:
        """Section rotation per unit load, nu + xi [rad/N], (p, p)."""
        r = self.nu()
        if self.joint_c.size:
            r += self.xi()
        return r

    def rho(self) -> np.ndarray:
        """Total slope coefficients of the centreline, rho = nu + xi (+ rho^s)
        [rad/N], (p, p)."""
        r = self.psi()
        if self.shear is not None:
            r += self.shear_slope()
        return r

    # -- products without the dense matrices ---------------------------------
    def forward_sums(self, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`forward_sums` at this vehicle's stations."""
        return forward_sums(self.x, f)

    @staticmethod
    def _aft(g: np.ndarray) -> np.ndarray:
        """Strict aft sums sum_{n<r} g_n."""
        c = np.cumsum(g, axis=0)
        return np.concatenate([np.zeros_like(c[:1]), c[:-1]], axis=0)

    def sigma_dot(self, f: np.ndarray) -> np.ndarray:
        """sigma @ f for f of shape (p,) or (p, k), in O(p k)."""
        f = np.asarray(f, dtype=float)
        f2 = f.reshape(f.shape[0], -1)
        A, B = self._A[:, None], self._B[:, None]
        t0, t1 = self.forward_sums(f2)
        out = A * t0 + B * t1 + self._aft(A * f2) + self.x[:, None] * self._aft(B * f2)
        if self.joint_c.size:
            d = self.joint_arms()
            out += d @ (self.joint_kappa[:, None] * (d.T @ f2))
        if self.shear is not None:
            S = self.shear[0][:, None]
            out += S * t0 + self._aft(S * f2)
        return out.reshape(f.shape)

    def rho_dot(self, f: np.ndarray, sums=None) -> np.ndarray:
        """rho @ f for f of shape (p,) or (p, k), in O(p k).

        ``sums`` may pass ``forward_sums(f)`` when the caller has them already.
        """
        return self.psi_dot(f, sums, centreline=True)

    def psi_dot(self, f: np.ndarray, sums=None, centreline: bool = False):
        """Section rotations (nu + xi) @ f for f of shape (p,) or (p, k), in
        O(p k); ``centreline`` adds the shear strain (then it is rho @ f)."""
        f = np.asarray(f, dtype=float)
        f2 = f.reshape(f.shape[0], -1)
        t0, t1 = self.forward_sums(f2) if sums is None else sums
        out = (
            self.eta[:, None] * t1
            - self.mu[:, None] * t0
            + self._aft(self._B[:, None] * f2)
        )
        if self.joint_c.size:
            d = self.joint_arms()
            out += (d > 0) @ (self.joint_kappa[:, None] * (d.T @ f2))
        if centreline and self.shear is not None:
            out += self.shear_slope_dot(t0)
        return out.reshape(f.shape)

    def shear_slope_dot(self, t0: np.ndarray) -> np.ndarray:
        """rho^s @ f from the forward-inclusive sums ``t0`` of f, (p,) or (p, k).

        The shear just aft of station r is t0_r (r > 0; zero at the free
        tail), just forward of it t0_r - f_r = t0_{r+1}.
        """
        _, ga, gf = self.shear
        t0 = np.asarray(t0, dtype=float)
        fwd = np.zeros_like(t0)
        fwd[:-1] = t0[1:]
        aft = t0.copy()
        aft[0] = 0.0
        if t0.ndim == 2:
            ga, gf = ga[:, None], gf[:, None]
        return ga * aft + gf * fwd

    def couple_dot(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Deflection [m] and section rotation [rad] at every station under
        station couples ``c`` [N m] (nose-up), shape (p,) or (p, k), in O(p k).

        A couple at x_n bends [0, x_n) by a unit moment and shears nothing,
        so its deflection at r is x_r eta_m - mu_m and its rotation eta_m
        (m = min(r, n)), plus kappa_u (x_r - c_u) and kappa_u through each
        joint aft of both: the deflection is the transpose of the rotation
        per unit force (Maxwell), and the rotation matrix is symmetric.
        """
        return self.loads_dot(np.zeros_like(np.asarray(c, dtype=float)), c)

    def loads_dot(self, f: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Deflection [m] and section rotation [rad] under station forces
        ``f`` [N] and couples ``c`` [N m], both (p,) or (p, k): sigma f +
        D c and psi f + E c (:meth:`couple_dot`), with one forward and one
        aft cumulative sum over all the terms."""
        f, c = np.asarray(f, dtype=float), np.asarray(c, dtype=float)
        shape = f.shape
        f2, c2 = f.reshape(shape[0], -1), c.reshape(shape[0], -1)
        k = f2.shape[1]
        x, eta, mu = self.x[:, None], self.eta[:, None], self.mu[:, None]
        A, B = self._A[:, None], self._B[:, None]
        shear = self.shear is not None
        S = self.shear[0][:, None] if shear else None
        # forward-inclusive sums of f, x f, c; strict aft sums of the rest
        fwd = np.cumsum(np.concatenate([f2, x * f2, c2], axis=1)[::-1], axis=0)[::-1]
        t0, t1, tc = fwd[:, :k], fwd[:, k : 2 * k], fwd[:, 2 * k :]
        parts = [A * f2, B * f2, eta * c2, mu * c2] + ([S * f2] if shear else [])
        aft = self._aft(np.concatenate(parts, axis=1))
        aA, aB, ae, am = (aft[:, i * k : (i + 1) * k] for i in range(4))
        defl = A * t0 + B * t1 + aA + x * aB + B * tc + x * ae - am
        rot = eta * t1 - mu * t0 + aB + eta * tc + ae
        if shear:
            defl += S * t0 + aft[:, 4 * k :]
        if self.joint_c.size:
            d = self.joint_arms()
            u = self.joint_kappa[:, None] * (d.T @ f2 + (d > 0).T @ c2)
            defl += d @ u
            rot += (d > 0) @ u
        return defl.reshape(shape), rot.reshape(shape)


def forward_sums(x: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward-inclusive sums T0_r = sum_{n>=r} f_n, T1_r = sum_{n>=r} x_n f_n.

    Parameters
    ----------
    x : ndarray, shape (p,)
        Station positions [m].
    f : ndarray, shape (p, k)
        Station loads for k load cases [N].

    Returns
    -------
    T0, T1 : ndarray, shape (p, k)
        [N] and [N m].  The bending moment of the loads forward of station s
        is M_s = T1_s - x_s T0_s (the n = s terms cancel), in O(p k).
    """
    t0 = np.cumsum(f[::-1], axis=0)[::-1]
    t1 = np.cumsum((x[:, None] * f)[::-1], axis=0)[::-1]
    return t0, t1


def rigid_body_basis(x: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rigid-body modes R = [1, x - x_cg] and W = M R (R^T M R)^{-1}.

    With these, Pi = I - R W^T removes rigid motion from a deflection and
    Pi^T = I - W R^T removes the net force and moment from a load; R^T M R is
    diagonal because x is measured from the centre of gravity.

    Parameters
    ----------
    x : ndarray, shape (p,)
        Station positions [m].
    m : ndarray, shape (p,)
        Station masses [kg].

    Returns
    -------
    R : ndarray, shape (p, 2)
        Translation and pitch about the c.g. [-, m].
    W : ndarray, shape (p, 2)
        M R (R^T M R)^{-1} [1, 1/m].
    """
    total = m.sum()
    R, W = np.ones((x.size, 2)), np.empty((x.size, 2))
    R[:, 1] = d = x - (m @ x) / total
    W[:, 0] = m / total
    W[:, 1] = m * d / (m @ d**2)
    return R, W


def influence_coefficients(vehicle: Vehicle) -> InfluenceCoefficients:
    """Influence coefficients of ``vehicle`` clamped at station 0.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.

    Returns
    -------
    InfluenceCoefficients
        Call ``.sigma()`` [m/N] and ``.rho()`` [rad/N] for the dense
        matrices, or ``.sigma_dot(F)`` and ``.rho_dot(F)`` for products.

    Raises
    ------
    ValueError
        For a DistributedVehicle (pass one of its meshes, ``dv.lumped(n)``).
    """
    require_lumped(vehicle, "influence_coefficients")
    eta, mu, beta = stiffness_integrals(vehicle)
    x0 = vehicle.x[0]
    _check_joints(
        vehicle.joint_kappa, vehicle.length, lambda: vehicle._where("joints.csv")
    )
    return InfluenceCoefficients(
        x=vehicle.x - x0,
        eta=eta,
        mu=mu,
        beta=beta,
        joint_c=vehicle.joint_x - x0,
        joint_kappa=vehicle.joint_kappa,
        shear=vehicle_shear(vehicle),
    )


def vehicle_shear(vehicle: Vehicle):
    """(S, a, f) for ``vehicle`` (positions from station 0), or None when it
    has no ``kga``: S of :func:`shear_integrals` and the slope weights a_r
    = w^-_r g^-_r and f_r = w^+_r g^+_r of the shear just aft of and just
    forward of each station (the module docstring)."""
    if vehicle.kga is None:
        return None
    x0 = vehicle.x[0]
    S, g_aft, g_fwd = shear_integrals(
        vehicle.x - x0,
        vehicle.ei_x - x0,
        vehicle.kga,
        vehicle.interpolation,
        lambda: vehicle._where("stiffness.csv"),
    )
    w_aft, w_fwd = share_weights(vehicle.x)
    return S, w_aft * g_aft, w_fwd * g_fwd


def share_weights(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The parts of each station's share of the length (half-way to each
    neighbour) that lie aft of and forward of it, as fractions w^-, w^+
    (summing to 1; the tail's share is all forward, the nose's all aft).

    Parameters
    ----------
    x : ndarray, shape (p,)
        Station positions [m], increasing.

    Returns
    -------
    w_aft, w_fwd : ndarray, shape (p,)
    """
    h = np.diff(x)
    aft = np.concatenate([[0.0], h])
    fwd = np.concatenate([h, [0.0]])
    return aft / (aft + fwd), fwd / (aft + fwd)


def _check_joints(kappa: np.ndarray, length: float, where) -> None:
    """Raise VehicleDataError (file ``where``, or a callable giving it, and
    row) if a joint's deflection coefficient kappa L^2 overflows double
    precision."""
    with np.errstate(over="ignore"):
        ok = np.isfinite(kappa * length * length)
    if not ok.all():
        bad = np.flatnonzero(~ok)
        where = where() if callable(where) else where
        raise VehicleDataError(
            f"{where}, row {bad[0] + 1}, column kappa: kappa = {kappa[bad[0]]:g} "
            "overflows double precision in the joint's influence coefficients"
        )
