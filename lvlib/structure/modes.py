r"""Free-free natural vibration by the discrete-mass influence-coefficient method.

The inertia loads :math:`F_n = \omega^2 m_n y_n` deflect the beam (clamped at
station 0) by :math:`\sigma F`; a rigid motion :math:`\theta_0 x + y_0` is
added so that the loads carry no net force or moment.  Written with the
rigid-body projector

.. math::

    \Pi = I - R (R^T M R)^{-1} R^T M, \qquad R = [\,1,\ x - x_{cg}\,],

the deflection is :math:`y = \omega^2\,\Pi \sigma M y`, and because
:math:`M y = \Pi^T M y` the same nonzero eigenvalues
:math:`\lambda = 1/\omega^2` belong to the symmetric matrix

.. math::

    H = M^{1/2}\, \Pi \sigma \Pi^T\, M^{1/2}, \qquad y = M^{-1/2} z .

:math:`H` has p-2 positive eigenvalues (the elastic modes) and two zero ones
(the rigid translation and pitch).  Assembly is O(p^2): :math:`\Pi \sigma
\Pi^T` is a rank-4 update of :math:`\sigma` (one BLAS ``syr2k`` call).  A
symmetric eigensolver computes only the requested (largest) eigenvalues; for
a few modes of a fine discretisation, :math:`H z` is applied matrix-free in
O(p) and Lanczos finds them without forming any p x p matrix.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
import scipy.linalg
import scipy.sparse.linalg
from scipy.linalg.blas import dsymm, dsyr2k
from scipy.linalg.lapack import dsyevd, dsyevr

from ..accuracy import FREQUENCY_RTOL, LOST_RTOL, SHAPE_LOST, SHAPE_RTOL
from ..errors import AccuracyWarning, VehicleDataError
from ..model import Vehicle, nondimensional
from ..model.limit import continuous, stations_for_modes
from .fe_model import (
    SHIFT,
    condensed_with_rotations,
    dense_shifted,
    lambda_estimate,
    soft_joints,
    sparse_free_free_modes,
)
from .influence import (
    InfluenceCoefficients,
    integrals,
    rigid_body_basis,
    vehicle_shear,
)

__all__ = ["Modes", "free_free_modes", "normalise_columns"]

_EPS = np.finfo(float).eps
#: Largest p for which flagged upper modes are recomputed from the dense
#: condensed stiffness (an extra O(p^3) eigensolution).
_UPPER_P_MAX = 3000
#: From this p on, asking for more than p/_SPLIT_SHARE modes splits the
#: spectrum between the flexibility form (lower modes) and the stiffness form
#: (upper modes); below it the flexibility form alone meets the contract on
#: regular data.  (Fewer modes are solved as a subset of the flexibility form,
#: by MRRR, and the flagged upper ones again by the split: for many vectors
#: MRRR is several times slower on these graded matrices than the one
#: divide-and-conquer solution of the split.)
_SPLIT_P_MIN = 100
_SPLIT_SHARE = 8
#: At most this many modes at the seam are computed by both forms.
_SEAM = 16
#: Safety factor on the round-off estimates (calibrated against independent
#: solutions, see tests/validation/test_extreme.py).
_SAFETY = 10.0


@dataclass(frozen=True, eq=False)
class Modes:
    """Free-free modes of a vehicle.

    Mode shapes are normalised so that the largest deflection magnitude is 1 m
    and the deflection at the forward end (station p-1) is positive.  Slopes
    and bending moments belong to that amplitude.

    Attributes
    ----------
    x : ndarray, shape (p,)
        Station positions [m].
    omega : ndarray, shape (k,)
        Natural circular frequencies, ascending [rad/s].
    deflection : ndarray, shape (k, p)
        Mode deflection y_r at every station, station 0 included [m].
    slope : ndarray, shape (k, p)
        Mode slope theta_r = dy/dx at every station [rad]; with shear
        deformation (``kga``) the rotation psi of the section (what a rate
        gyro on the structure senses), which the centreline's slope exceeds
        by the shear strain V / kGA.
    moment : ndarray, shape (k, p)
        Bending moment M_s = sum_{r>s} F_r (x_r - x_s) with the inertia
        loads F_r = omega^2 m_r y_r [N m]; zero at both free ends.  With
        pitch inertias J_r the inertia couples omega^2 J_r psi_r add
        sum_{r>s} C_r: the moment just forward of the tail is then -C_0.
    generalized_mass : ndarray, shape (k,)
        sum_r m_r y_r^2 (+ sum_r J_r psi_r^2) for each normalised mode
        [kg m^2].
    shear : ndarray, shape (k, p) or None
        Shear force V_s = sum_{r>s} F_r just forward of each station [N]
        (zero forward of the nose; just forward of the tail, minus the
        tail's own inertia load), at the amplitude of ``deflection``.
    error_estimate : dict or None
        For a distributed vehicle's continuous limit, the estimated error of
        ``omega`` and how it was obtained (see :func:`lvlib.model.limit.continuous`).
    """

    x: np.ndarray
    omega: np.ndarray
    deflection: np.ndarray
    slope: np.ndarray
    moment: np.ndarray
    generalized_mass: np.ndarray
    error_estimate: dict | None = None
    shear: np.ndarray | None = None

    def __post_init__(self) -> None:
        # frozen means frozen: the arrays are read-only views of the result
        for name in (
            "x",
            "omega",
            "deflection",
            "slope",
            "moment",
            "generalized_mass",
            "shear",
        ):
            if getattr(self, name) is None:
                continue
            a = getattr(self, name).view()
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Natural frequencies f = omega / (2 pi) [Hz]."""
        return self.omega / (2.0 * np.pi)

    @property
    def n_modes(self) -> int:
        """Number of modes k."""
        return self.omega.size


def _eig_dense(ic, m, R, W, n_modes):
    """Largest n_modes eigenpairs of H, assembled densely (O(p^2) + eigh).

    Only the upper triangle is built, in Fortran order, and updated in place
    by one BLAS rank-2k call: G = S - R B^T - B R^T + R C R^T with B = S W,
    C = W^T S W, i.e. G = S + R b^T + b R^T with b = R C / 2 - B.
    """
    p = m.size
    G = ic.sigma_upper()
    B = dsymm(1.0, G, W, lower=0)  # S W from the upper triangle
    C = W.T @ B
    b = 0.5 * R @ C - B
    G = dsyr2k(
        1.0,
        np.asfortranarray(R),
        np.asfortranarray(b),
        beta=1.0,
        c=G,
        lower=0,
        overwrite_c=1,
    )
    sq = np.sqrt(m)
    G *= sq[:, None]
    G *= sq[None, :]
    # the LAPACK drivers directly (the data are finite: checked on input)
    if n_modes > p // 2:
        lam, z, info = dsyevd(G, compute_v=1, lower=0, overwrite_a=1)
        lam, z = lam[p - n_modes :], z[:, p - n_modes :]
    else:
        lam, z, k, _, info = dsyevr(
            G, compute_v=1, range="I", lower=0, il=p - n_modes + 1, iu=p, overwrite_a=1
        )
        lam, z = lam[:k], z[:, :k]
    if info != 0:
        raise scipy.linalg.LinAlgError(f"LAPACK eigensolver failed (info = {info})")
    return lam, z


def _eig_lanczos(ic, m, R, W, n_modes):
    """Largest n_modes eigenpairs of H by Lanczos, matrix-free (O(p) a product).

    H z = M^1/2 Pi sigma Pi^T M^1/2 z with Pi^T f = f - W (R^T f),
    Pi g = g - R (W^T g) and sigma f from the cumulative-sum operator.
    """
    p = m.size
    sq = np.sqrt(m)

    def matvec(z):
        f = sq * np.ravel(z)
        f = f - W @ (R.T @ f)
        g = ic.sigma_dot(f)
        return sq * (g - R @ (W.T @ g))

    op = scipy.sparse.linalg.LinearOperator((p, p), matvec=matvec, dtype=float)
    # deterministic start vector with no rigid-body component to speak of
    v0 = np.cos(np.linspace(0.0, 7.0, p)) + np.linspace(-1.0, 1.0, p) ** 3
    ncv = min(p, max(2 * n_modes + 1, 24))
    lam, z = scipy.sparse.linalg.eigsh(
        op, k=n_modes, which="LA", v0=v0, ncv=ncv, tol=0.0
    )
    order = np.argsort(lam)
    return lam[order], z[:, order]


@dataclass(frozen=True, eq=False)
class _Scaled:
    """A vehicle in nondimensional units: length L = 1 (station 0 to p-1),
    total mass M = 1, stiffness EI_ref = 1 (the geometric mean of the
    smallest and largest EI), so that no intermediate overflows for any
    finite data.  Then omega^2 scales by EI_ref / (M L^3), slopes by 1/L and
    moments by EI_ref / L^2 (for modes of unit largest deflection)."""

    ic: InfluenceCoefficients
    m: np.ndarray
    grid: np.ndarray  # stations and EI rows, for the slope integrals
    J: tuple[np.ndarray, np.ndarray, np.ndarray]  # int_a^b (x-a)^j / EI
    length: float
    mass: float
    ei_ref: float
    vehicle: Vehicle  # the scaled vehicle (lvlib.model.nondimensional)

    @cached_property
    def rigid(self) -> tuple[np.ndarray, np.ndarray]:
        """R and W of :func:`~lvlib.structure.influence.rigid_body_basis` (once)."""
        return rigid_body_basis(self.ic.x, self.m)


def _scaled(vehicle: Vehicle) -> _Scaled:
    nd = nondimensional(vehicle)
    v = nd.vehicle
    (eta, mu, beta), (grid, J0, J1, J2) = integrals(
        v.x, v.ei_x, v.ei, v.interpolation, lambda: vehicle._where("stiffness.csv")
    )
    ic = InfluenceCoefficients(
        x=v.x,
        eta=eta,
        mu=mu,
        beta=beta,
        joint_c=v.joint_x,
        joint_kappa=v.joint_kappa,
        shear=vehicle_shear(v),
    )
    return _Scaled(ic, v.mass, grid, (J0, J1, J2), nd.length, nd.mass, nd.ei_ref, v)


@continuous(
    refined={"omega": "omega_rad_s"},
    what="free-free frequencies",
    base="fine",
    min_stations=stations_for_modes,
)
def free_free_modes(
    vehicle: Vehicle,
    n_modes: int = 3,
    *,
    method: Literal["dense", "sparse"] = "dense",
    eigensolver: Literal["auto", "eigh", "lanczos"] = "auto",
) -> Modes:
    r"""Free-free natural modes of a vehicle.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle (SI units).
    n_modes : int, optional
        Number of elastic modes, 1 to p-2 (default 3).  The lowest ones are
        returned.
    method : {"dense", "sparse"}, optional
        ``"dense"`` (default): the influence-coefficient method of this
        module.  ``"sparse"``: the finite-element model of
        :mod:`lvlib.structure.fe_model` assembled sparse and solved by
        shift-invert Lanczos, for fine discretisations (10^4 to 10^5
        stations); see :func:`lvlib.structure.sparse_free_free_modes`.
    eigensolver : {"auto", "eigh", "lanczos"}, optional
        For ``method="dense"`` (with ``method="sparse"`` anything but
        ``"auto"`` is an error): ``"eigh"`` assembles the symmetric p x p
        matrix and calls LAPACK (all modes, or the requested subset);
        ``"lanczos"`` finds the requested modes matrix-free by ARPACK, with
        O(p) work per iteration.  ``"auto"`` (default) uses Lanczos when
        p >= 400 and at most p/20 modes are asked for, else eigh.
    rtol : float, optional
        Distributed vehicles only: the relative tolerance of the continuous
        limit (default 1e-8); the result's ``error_estimate`` states what was
        reached (:func:`lvlib.model.limit.continuous`).
    n_stations : int, optional
        Distributed vehicles only: solve the lumped vehicle of about this many
        stations instead (no extrapolation, no error estimate); not with
        ``rtol``.  The continuous limit's first mesh has at least
        ``n_modes + 2`` stations (:func:`lvlib.model.limit.stations_for_modes`).

    Returns
    -------
    Modes
        Frequencies [rad/s], and deflection [m], slope [rad] and bending
        moment [N m] at every station for each mode, normalised to a largest
        deflection of 1 m with the forward end deflecting positively.

    Raises
    ------
    ValueError
        If ``n_modes`` is not between 1 and p-2, ``method`` or
        ``eigensolver`` is not one of its values, or ``eigensolver`` is not
        ``"auto"`` with ``method="sparse"``.
    VehicleDataError
        If the data overflow double precision even in nondimensional form
        (the message names the file and row), or the flexibility matrix is
        not positive definite on the elastic subspace.

    Warns
    -----
    AccuracyWarning
        When a returned mode misses the accuracy contract below (the message
        names the modes and the estimated error).

    Notes
    -----
    **Accuracy contract** (method ``"dense"``).  The problem is solved in
    nondimensional units (L, M, EI_ref = 1), so any finite data give finite
    results or a VehicleDataError.  The flexibility form determines
    :math:`\lambda_k = 1/\omega_k^2` to an absolute error of about
    :math:`\epsilon h` (:math:`\epsilon` = 2.2e-16; :math:`h` the larger of
    the largest eigenvalue :math:`\lambda_1` and the largest assembled term
    :math:`m_r \sigma_{rr}`, which a heavy station makes far larger; for the
    dense eigh path their sum, the trace of :math:`M^{1/2}\sigma M^{1/2}`,
    because the dense assembly rounds relative to the clamped beam's
    flexibility before the projection cancels most of it), so the library
    estimates, for every returned mode, at O(p k) cost:

    * frequency: relative error :math:`\le 10\,\epsilon\,h /
      (2\lambda_k)`;
    * shape: error :math:`10\,\epsilon\,h / g_k` (:math:`g_k` the gap
      to the neighbouring eigenvalues), per station divided by
      :math:`\sqrt{m_n}`, relative to max |y| = 1; every shape is projected
      onto the elastic modes (:math:`y \leftarrow \Pi y`, no net inertia
      force or moment), so that this error is made of the other elastic
      modes only;
    * moments: the shape error propagated through the moment sums, each
      moment summed from the free end with the smaller error bound (so the
      moment at both free ends is zero to round-off);
    * slopes: computed from the equilibrium form, slope = theta_0 + integral
      of M/EI + sum kappa M(c_j), with the moment error propagated the same
      way (a soft joint multiplies it by kappa).

    The eigenvector error of the flexibility form is counted as the shape
    error in slopes and moments too (its share of higher modes reaches them
    attenuated).  Modes taken from the stiffness form (below) get their
    slopes from the finite-element model's rotation recovery,
    theta = -K_ss^-1 K_sm y, and, in the split all-modes solve, their moments
    from its element forces: computed at omega_k from the inertia loads,
    both would multiply a lower mode j's share of the eigenvector error by
    (omega_k / omega_j)^2 (7.6e-6 of the largest slope on the top modes of a
    uniform beam at p = 1000).  Their estimates sum every mode's first-order
    share, eps lambda_max(K) / |omega_k^2 - omega_j^2| times its largest
    slope or moment.

    Frequencies are promised to ``FREQUENCY_RTOL`` = 1e-8 relative, shapes,
    slopes and moments to ``SHAPE_RTOL`` = 1e-6 of each mode's largest
    value.  Where the estimate misses this, the library recomputes the
    flagged modes from the finite-element model of :mod:`lvlib.structure.fe_model` and
    keeps, mode by mode, the answer whose own estimate is smaller:

    * in shift-invert form (dense for p < 150, else sparse), for a nearly
      hinged joint (its near-mechanism mode makes :math:`\lambda_1` huge)
      or a station far heavier than the rest;
    * from the unshifted condensed stiffness, eigh(K_c, M), for the upper
      modes (p <= 3000), which that form loses only
      :math:`\epsilon\lambda_{max}(K)/\omega_k^2` on.  When more than p/8
      modes are asked for (100 <= p <= 3000), the spectrum is split from the
      start: one full eigensolution of the stiffness form gives every
      :math:`\omega_k^2` and its estimate, the flexibility form solves only
      the lower modes the stiffness form cannot deliver (plus up to 16 at
      the seam, where each mode comes from the form with the smaller
      estimate).

    Whatever still misses the contract (for example a mass contrast of
    1e300) is reported by an AccuracyWarning naming the modes and the
    estimated error.  The estimates and the fallbacks were checked against
    60-digit solutions of the same discrete model with mass contrasts 1e6 to
    1e10, an EI contrast of 1e8, joints with kappa EI/L of 1e6 and 1e14 and
    scales from 1e-150 to 1e150 (tests/validation/test_extreme.py): there
    the returned frequencies are right to 3e-13 and shapes, slopes and
    moments to 5e-11 of their largest value; and on random vehicles
    (irregular spacing, masses and EI over up to 5 decades, soft joints)
    against 35-digit solutions (tests/reference/modes_campaign.py).
    """
    p = vehicle.n_stations
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)):
        raise ValueError(f"n_modes must be an integer (got {n_modes!r})")
    if not 1 <= n_modes <= p - 2:
        raise ValueError(
            f"n_modes must be between 1 and p-2 = {p - 2} for {p} stations "
            f"(got {n_modes})"
        )
    if eigensolver not in ("auto", "eigh", "lanczos"):
        raise ValueError(
            f"eigensolver must be 'auto', 'eigh' or 'lanczos' (got {eigensolver!r})"
        )
    if method == "sparse":
        if eigensolver != "auto":
            raise ValueError(
                f"eigensolver={eigensolver!r} applies to method='dense' only; "
                "method='sparse' has its own shift-invert Lanczos solver: drop "
                "eigensolver, or use method='dense'"
            )
        try:
            with np.errstate(all="ignore"):
                fm = sparse_free_free_modes(vehicle, n_modes)
        except (RuntimeError, np.linalg.LinAlgError) as e:
            # residual or rigid-mode check failed, or a singular factor
            warnings.warn(
                AccuracyWarning(
                    f"{e}; the influence-coefficient method answers instead"
                ),
                stacklevel=3,
            )
            return free_free_modes(vehicle, n_modes)  # eigensolver is "auto"
        return _modes_from(vehicle, fm.omega, fm.deflection, fm.slope)
    if method != "dense":
        raise ValueError(f"method must be 'dense' or 'sparse' (got {method!r})")

    sc = _scaled(vehicle)
    R, W = sc.rigid
    requested = eigensolver
    rotary = vehicle.pitch_inertia is not None and bool(
        (vehicle.pitch_inertia > 0).any()
    )
    if rotary:
        # the stiffness-form fallbacks below know no rotary inertia: a mode
        # that misses the contract is reported (AccuracyWarning), not mended
        res = _rotary_modes(vehicle, sc, n_modes, eigensolver)
        fallbacks = []
    elif _SPLIT_P_MIN <= p <= _UPPER_P_MAX and n_modes > p // _SPLIT_SHARE:
        # most modes: the upper ones from the stiffness form, the lower ones
        # from the flexibility form, each solved only where it is accurate
        res = _split_modes(vehicle, sc, R, W, n_modes, requested)
        fallbacks = [_stiffness_fallback]  # the stiffness form is already used
    else:
        if eigensolver == "auto":
            eigensolver = "lanczos" if p >= 400 and n_modes <= p // 20 else "eigh"
        solve = _eig_dense if eigensolver == "eigh" else _eig_lanczos
        res = _flexibility_modes(vehicle, sc, R, W, n_modes, solve)
        fallbacks = [_stiffness_fallback]
        if _SPLIT_P_MIN <= p <= _UPPER_P_MAX:
            fallbacks.append(_split_fallback)
        elif p <= _UPPER_P_MAX:
            fallbacks.append(_upper_fallback)
    omega, y, slope, moment, err_omega, err = res
    bad = (err_omega > FREQUENCY_RTOL) | (err > SHAPE_RTOL)
    for fallback in fallbacks:
        if not bad.any():
            break
        try:
            with np.errstate(all="ignore"):  # estimates may overflow to inf
                bad, err_omega, err = fallback(
                    vehicle, sc, bad, omega, y, slope, moment, err_omega, err
                )
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            # the stiffness form cannot be factored for these data (singular
            # to round-off): keep the flexibility answer (a fallback writes
            # into the arrays only once all its computation has succeeded)
            pass
    # still a placeholder, a frequency with no two correct digits, or a shape,
    # slope or moment with no correct digit at all: an error, not a number
    lost = bad & ~((err_omega <= LOST_RTOL) & (err < SHAPE_LOST))
    if lost.any():
        with np.errstate(all="ignore"):
            message = _lost_message(vehicle, sc, np.flatnonzero(lost))
        raise VehicleDataError(message)
    _warn_accuracy(vehicle, bad, err_omega, err)
    return _physical(vehicle, sc, omega, y, slope, moment)


def _flexibility_modes(vehicle, sc, R, W, n_modes, solve):
    """The lowest n_modes modes (nondimensional) from the flexibility form H,
    with their round-off estimates: omega (k,), y, slope, moment (p, k),
    err_omega and err (k,), the latter the largest relative error of shape,
    slope and moment."""
    ic, m = sc.ic, sc.m
    p = m.size
    n_solve = min(n_modes + 1, p - 2)  # one more mode: the gap of the last one
    lam, z = solve(ic, m, R, W, n_solve)
    lam, z = lam[::-1], z[:, ::-1]  # descending lambda: ascending frequency
    if not lam[0] > 0:
        raise VehicleDataError(
            f"{vehicle.name}: the flexibility matrix is not positive definite "
            "on the elastic subspace (check EI and masses)"
        )
    # round-off estimates (relative frequency error, absolute shape error),
    # relative to the size of H's assembled terms m_r sigma_rr as well as to
    # its largest eigenvalue (a heavy station's terms can be far larger)
    hscale = max(lam[0], _diag_scale(sc, assembled=solve is _eig_dense))
    # eigenvalues at or below zero are round-off (a near-mechanism swamps
    # them): a placeholder, flagged, for the stiffness form to replace
    noise = ~(lam > 0)
    lam = np.where(noise, _EPS * hscale, lam)
    err_omega = np.where(noise, np.inf, 0.5 * _SAFETY * _EPS * hscale / lam)
    nb = np.append(lam[1:], 0.0) if n_solve == p - 2 else np.append(lam[1:], np.nan)
    gap = np.fmin(np.abs(lam - np.append(np.inf, lam[:-1])), np.abs(lam - nb))
    with np.errstate(divide="ignore"):
        err_shape = np.fmin(_SAFETY * _EPS * hscale / gap[:n_modes], 1.0)
    lam, z, err_omega = lam[:n_modes], z[:, :n_modes], err_omega[:n_modes]

    omega = 1.0 / np.sqrt(lam)
    sq = np.sqrt(m)
    y = z / sq[:, None]
    _elastic_part(sc, y)  # z strays into H's null space by ~ eps h / lambda_k
    ymax = 1.0 / np.abs(normalise_columns(y))  # largest |y| before scaling
    # error of the unit modes: at most err_shape / sqrt(m_n) at station n
    dy = np.fmin(err_shape / (sq.min() * ymax), 1.0)
    # The eigenvector error is a mix of the other modes; the flexibility
    # form's (relative to the gap in 1/omega^2) is mostly of the neighbouring
    # and higher modes, whose share reaches moments and slopes computed at
    # omega_k attenuated by (omega_k / omega_j)^2, so it is counted as the
    # relative shape error dy (checked against 60-digit solutions,
    # tests/validation/test_extreme.py); propagating dy through the loads
    # as if it were arbitrary would overstate it by (omega_k / omega_1)^2.
    slope, moment, err_slope, err_moment = _post_process(sc, y, omega, dy)
    err = np.maximum.reduce([dy, err_slope, err_moment])

    return omega, y, slope, moment, err_omega, err


class _RotaryFlexibility:
    """The flexibility of the beam clamped at station 0 on the translations
    of every station and the rotations of the stations Q that carry a pitch
    inertia: the symmetric block matrix

        [ sigma        D[:, Q] ]      D = deflection per unit couple,
        [ D[:, Q]^T    E[Q, Q] ]      E = section rotation per unit couple,

    (D^T is the section rotation per unit force, by Maxwell's reciprocity),
    with the two methods :func:`_eig_dense` and :func:`_eig_lanczos` use."""

    def __init__(self, ic: InfluenceCoefficients, Q: np.ndarray) -> None:
        self.ic, self.Q, self.p = ic, Q, ic.x.size

    def sigma_upper(self) -> np.ndarray:
        p, Q = self.p, self.Q
        n = p + Q.size
        G = np.empty((n, n), order="F")
        G[:p, :p] = self.ic.sigma_upper()
        unit = np.zeros((p, Q.size))
        unit[Q, np.arange(Q.size)] = 1.0
        D, E = self.ic.couple_dot(unit)
        G[:p, p:] = D
        G[p:, p:] = E[Q]
        return G

    def sigma_dot(self, f: np.ndarray) -> np.ndarray:
        p, Q = self.p, self.Q
        f = np.ravel(f)
        c = np.zeros(p)
        c[Q] = f[p:]
        y, psi = self.ic.loads_dot(f[:p], c)
        return np.concatenate([y, psi[Q]])

    def diagonal(self) -> np.ndarray:
        """The block matrix's diagonal: sigma_rr, then E_qq."""
        ic, Q = self.ic, self.Q
        ediag = ic.eta.copy()
        if ic.joint_c.size:
            ediag = ediag + (ic.joint_arms() > 0) @ ic.joint_kappa
        return np.concatenate([ic.sigma_diagonal(), ediag[Q]])


def _rigid_with_inertia(x, m, J):
    """R and W = diag(m, J) R (R^T diag(m, J) R)^-1 of the rigid modes on
    (y, psi) at every station: translation (1, 0) and pitch (x - x_cg, 1);
    the Gram matrix is diag(M, I_cg + sum J)."""
    p = m.size
    d = x - (m @ x) / m.sum()
    R = np.zeros((2 * p, 2))
    R[:p, 0] = 1.0
    R[:p, 1] = d
    R[p:, 1] = 1.0
    mall = np.concatenate([m, J])
    W = mall[:, None] * R / np.array([m.sum(), m @ d**2 + J.sum()])
    return R, W


def _rotary_modes(vehicle, sc, n_modes, eigensolver):
    r"""The lowest n_modes modes (nondimensional) of a vehicle whose stations
    carry pitch inertias J_r: the flexibility form of the module on the
    translations and the rotations of the stations with J_r > 0.

    The inertia loads are forces omega^2 m_r y_r and couples omega^2 J_r
    psi_r, so y and psi are the eigenvector of the block flexibility
    (:class:`_RotaryFlexibility`) times diag(m, J).  The rigid modes are the
    translation (y = 1, psi = 0) and the pitch (y = x - x_cg, psi = 1); in
    the metric diag(m, J) their Gram matrix is diag(M, I_cg + sum J), and H
    is formed with that projector exactly as without rotations.  The round-
    off estimates are those of :func:`_flexibility_modes` with the block
    matrix's terms in place of m_r sigma_rr; the slopes (section rotations)
    and moments come from the equilibrium sums with the inertia couples.
    """
    ic, m = sc.ic, sc.m
    p = m.size
    J = sc.vehicle.pitch_inertia
    Q = np.flatnonzero(J > 0)
    blk = _RotaryFlexibility(ic, Q)
    mall = np.concatenate([m, J[Q]])
    n = mall.size
    R, W = _rigid_with_inertia(ic.x, m, J)
    keep = np.concatenate([np.arange(p), p + Q])
    R, W = R[keep], W[keep]
    if eigensolver == "auto":
        eigensolver = "lanczos" if n >= 400 and n_modes <= n // 20 else "eigh"
    solve = _eig_dense if eigensolver == "eigh" else _eig_lanczos
    n_solve = min(n_modes + 1, n - 2)
    lam, z = solve(blk, mall, R, W, n_solve)
    lam, z = lam[::-1], z[:, ::-1]
    if not lam[0] > 0:
        raise VehicleDataError(
            f"{vehicle.name}: the flexibility matrix is not positive definite "
            "on the elastic subspace (check EI, masses and pitch inertias)"
        )
    terms = mall * blk.diagonal()
    hscale = max(lam[0], float(terms.sum() if solve is _eig_dense else terms.max()))
    noise = ~(lam > 0)
    lam = np.where(noise, _EPS * hscale, lam)
    err_omega = np.where(noise, np.inf, 0.5 * _SAFETY * _EPS * hscale / lam)
    nb = np.append(lam[1:], 0.0 if n_solve == n - 2 else np.nan)
    gap = np.fmin(np.abs(lam - np.append(np.inf, lam[:-1])), np.abs(lam - nb))
    with np.errstate(divide="ignore"):
        err_shape = np.fmin(_SAFETY * _EPS * hscale / gap[:n_modes], 1.0)
    lam, z, err_omega = lam[:n_modes], z[:, :n_modes], err_omega[:n_modes]
    omega = 1.0 / np.sqrt(lam)
    u = z / np.sqrt(mall)[:, None]
    u -= R @ (W.T @ u)  # no net inertia force or moment (couples included)
    y, psi = u[:p], np.zeros((p, n_modes))
    psi[Q] = u[p:]
    scale = normalise_columns(y)
    psi *= scale[None, :]
    dy = np.fmin(err_shape * np.abs(scale) / np.sqrt(m.min()), 1.0)
    slope, moment, err_slope, err_moment = _post_process(sc, y, omega, dy, psi)
    err = np.maximum.reduce([dy, err_slope, err_moment])
    return omega, y, slope, moment, err_omega, err


def _lost_message(vehicle: Vehicle, sc: _Scaled, modes: np.ndarray) -> str:
    """Why modes could not be computed: name the nearly hinged joints."""
    names = ", ".join(str(i + 1) for i in modes)
    soft = soft_joints(sc.vehicle)
    heavy = int(np.argmax(sc.m))
    ei = vehicle.ei
    if ei.max() > 1e12 * ei.min():
        soft_row = int(np.argmin(ei))
        return (
            f"{vehicle._where('stiffness.csv')}, row {soft_row + 1}, column ei: "
            "the stiffness table spans a ratio of "
            f"1e{math.log10(ei.max()) - math.log10(ei.min()):.0f}; "
            f"modes {names} are lost to round-off in double precision"
        )
    if sc.m[heavy] > 1e12 * sc.m.min():
        # name the outlier: a station far heavier than the rest, or one far
        # lighter (a 2.5e-199 kg station among 10 kg ones, issue 20)
        light = int(np.argmin(sc.m))
        mid = float(np.median(sc.m))
        if mid / sc.m[light] > sc.m[heavy] / mid:
            return (
                f"{vehicle._where('stations.csv')}, row {light + 1}, column mass: "
                f"this mass is {sc.m[light] / mid:.1e} times the median; modes "
                f"{names} are lost to round-off in double precision"
            )
        return (
            f"{vehicle._where('stations.csv')}, row {heavy + 1}, column mass: "
            f"this mass is {sc.m[heavy] / sc.m.min():.1e} times the lightest; "
            f"modes {names} are lost to round-off in double precision"
        )
    if soft.size:
        rows = ", ".join(str(i + 1) for i in soft)
        return (
            f"{vehicle._where('joints.csv')}, row {rows}, column kappa: the "
            f"joint is so flexible (nearly a hinge) that modes {names} are lost "
            "to round-off in double precision"
        )
    return (
        f"{vehicle.name}: modes {names} are lost to round-off (the flexibility "
        "matrix is not positive definite on them; check EI, masses and joints)"
    )


def _factors(sc: _Scaled) -> tuple[float, float]:
    """sqrt(EI_ref / (M L^3)) [rad/s] and EI_ref / L^2 [N m per unit], by
    logarithms so that no intermediate overflows."""
    le, lm, ll = math.log(sc.ei_ref), math.log(sc.mass), math.log(sc.length)
    return math.exp(0.5 * (le - lm) - 1.5 * ll), math.exp(le - 2.0 * ll)


def _physical(vehicle, sc, omega, y, slope, moment) -> Modes:
    """Scale nondimensional results (p, k) back to SI, ascending modes."""
    f_omega, f_moment = _factors(sc)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        omega = omega * f_omega
        slope = slope / sc.length
        moment = moment * f_moment
        gm = np.einsum("r,rk,rk->k", vehicle.mass, y, y)
        if vehicle.pitch_inertia is not None:  # the sections' rotation too
            gm = gm + np.einsum("r,rk,rk->k", vehicle.pitch_inertia, slope, slope)
    for name, a in (
        ("frequencies", omega),
        ("slopes", slope),
        ("moments", moment),
        ("generalised masses", gm),
    ):
        if not np.isfinite(a).all() or (name == "frequencies" and not (a > 0).all()):
            raise VehicleDataError(
                f"{vehicle._where('stations.csv')}, {vehicle._where('stiffness.csv')}: "
                f"the mode {name} are outside double precision for these data "
                "(masses, EI or lengths too large or too small)"
            )
    # the shear just forward of each station, of the inertia loads in SI
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        F = (omega**2)[None, :] * vehicle.mass[:, None] * y
        shear = np.zeros_like(F)
        shear[:-1] = np.cumsum(F[::-1], axis=0)[::-1][1:]
    return Modes(
        x=vehicle.x.copy(),
        omega=omega,
        deflection=y.T,
        slope=slope.T,
        moment=moment.T,
        generalized_mass=gm,
        shear=shear.T,
    )


def _post_process(sc, y, omega, dy, psi=None):
    """Slopes and moments of unit modes y (p, k) in nondimensional units, with
    error bounds relative to each mode's largest slope and moment.

    ``dy`` (k,) bounds the error of y (largest over the stations); it enters
    the rigid slope theta_0 only, and the moment and slope bounds are those
    of the rounding of the sums (the caller accounts for the eigenvector
    error's effect on them).  Moments: M_s = sum_{r>s} F_r (x_r -
    x_s) from the forward end, or -sum_{r<=s} F_r (x_r - x_s) from the aft
    end (equal because the loads are self-equilibrated); each station takes
    the end whose error bound is smaller.  Slopes: theta = theta_0 + int M/EI
    + sum kappa_j M(c_j), theta_0 from the rigid part of y - w (w the
    deflection of the clamped beam, same integrals), so that no large
    flexibility term multiplies the loads.

    With shear deformation, w adds the shear deflection int V / kGA (the
    clamped beam's, V the shear of the loads); with rotary inertia, ``psi``
    (p, k) are the section rotations of the modes, whose inertia couples
    C_r = omega^2 J_r psi_r enter the moments (M_s = sum_{r>s} F_r (x_r -
    x_s) + C_r) and so the slopes.
    """
    x, m = sc.ic.x, sc.m
    w2 = (omega**2)[None, :]
    F = y * m[:, None] * w2
    Fb = 4.0 * _EPS * np.abs(F)
    C = None
    if psi is not None:
        C = psi * sc.vehicle.pitch_inertia[:, None] * w2
    moment, Mb = _moments(x, F, Fb, C)
    theta_e, w = _integrate_moments(sc, moment, C)
    if sc.ic.shear is not None:
        w = w + _shear_deflection(sc, F)
    xc = x - x.mean()
    theta0 = xc @ (y - w) / (xc @ xc)
    slope = theta_e + theta0[None, :]
    smax = np.abs(slope).max(axis=0)
    mmax = np.abs(moment).max(axis=0)
    with np.errstate(all="ignore"):  # an estimate may be inf (then flagged)
        # |int M/EI + sum kappa M(c)| <= max|M| (int 1/EI + sum kappa), and
        # the deflection error is at most that times the length 1
        mb = Mb.max(axis=0)
        tb = mb * (sc.ic.eta[-1] + sc.ic.joint_kappa.sum())
        err_theta0 = 2.0 * (dy + tb) / np.sqrt(xc @ xc / x.size)
        err_slope = (tb + err_theta0) / smax
        err_moment = mb / mmax
    return slope, moment, np.fmin(err_slope, 1.0), np.fmin(err_moment, 1.0)


def _moments(x, F, Fb, C=None):
    """Moments (p, k) of loads F from the nearer free end (smaller bound on
    the propagated errors Fb >= 0), and that bound.

    ``C`` (p, k): station couples (nose-up), which add sum_{r>s} C_r to the
    moment just forward of station s (-sum_{r<=s} C_r from the aft end).
    """

    k = F.shape[1]
    G = np.concatenate([F, Fb], axis=1)  # Fb holds the rounding of F as well
    xG = x[:, None] * G
    # forward: sum_{r>=s} F_r x_r - x_s sum_{r>=s} F_r; aft: the same over r<=s
    fwd = (
        np.cumsum(xG[::-1], axis=0)[::-1]
        - x[:, None] * np.cumsum(G[::-1], axis=0)[::-1]
    )
    aft = x[:, None] * np.cumsum(G, axis=0) - np.cumsum(xG, axis=0)
    if C is not None:
        Cb = 4.0 * _EPS * np.abs(C)
        H = np.concatenate([C, Cb], axis=1)
        tail = np.cumsum(H[::-1], axis=0)[::-1]  # sum_{r>=s}
        fwd[:-1] += tail[1:]  # strictly forward
        cum = np.cumsum(H, axis=0)
        aft[:, :k] -= cum[:, :k]
        aft[:, k:] += cum[:, k:]
    bf, ba = fwd[:, k:], aft[:, k:]  # both sums of Fb >= 0 times arms >= 0
    use_f = bf <= ba
    M = np.where(use_f, fwd[:, :k], aft[:, :k])
    M[-1] = 0.0  # both sums are exactly zero at their own free end
    M[0] = 0.0 if C is None else -C[0]  # (forward of the tail: all but its couple)
    return M, np.where(use_f, bf, ba)


def _integrate_moments(sc, M, C=None):
    """Slope theta and deflection w (p, k) of the beam clamped at station 0
    under the moment distribution M (linear between stations), from the
    exact integrals of 1/EI over the grid and the joint rotations.

    With station couples ``C`` (p, k), M is the moment just forward of each
    station and jumps by C_r there: segment k runs from M_k to M_{k+1} + C_{k+1}.
    """
    x, grid = sc.ic.x, sc.grid
    J0, J1, J2 = sc.J
    h = np.diff(grid)[:, None]
    if C is None:
        j = np.clip(np.searchsorted(x, grid, side="right") - 1, 0, x.size - 2)
        t = ((grid - x[j]) / (x[j + 1] - x[j]))[:, None]
        Mg = M[j] * (1.0 - t) + M[j + 1] * t  # at every grid point
        Ma, Mb = Mg[:-1], Mg[1:]
        end = M
    else:
        end = np.empty_like(M)  # the aft side of each station, for segment j-1
        end[1:] = M[1:] + C[1:]
        end[0] = M[0]
        a = grid[:-1]
        j = np.clip(np.searchsorted(x, a, side="right") - 1, 0, x.size - 2)
        span = x[j + 1] - x[j]
        ta = ((a - x[j]) / span)[:, None]
        tb = ((grid[1:] - x[j]) / span)[:, None]
        Ma = M[j] * (1.0 - ta) + end[j + 1] * ta
        Mb = M[j] * (1.0 - tb) + end[j + 1] * tb
    J0, J1, J2 = J0[:, None], J1[:, None], J2[:, None]
    dtheta = Ma * J0 + (Mb - Ma) * (J1 / h)
    # int (b - x) M / EI with M = Ma (b - x)/h + Mb (x - a)/h
    dw_own = Ma * ((h * J0 - 2.0 * J1) + J2 / h) + Mb * (J1 - J2 / h)
    theta_g = np.concatenate([np.zeros_like(Ma[:1]), np.cumsum(dtheta, axis=0)])
    dw = h * theta_g[:-1] + dw_own
    w_g = np.concatenate([np.zeros_like(Ma[:1]), np.cumsum(dw, axis=0)])
    at = np.searchsorted(grid, x)
    theta, w = theta_g[at], w_g[at]
    c, kappa = sc.ic.joint_c, sc.ic.joint_kappa
    if c.size:
        jc = np.clip(np.searchsorted(x, c, side="right") - 1, 0, x.size - 2)
        tc = ((c - x[jc]) / (x[jc + 1] - x[jc]))[:, None]
        rot = kappa[:, None] * (M[jc] * (1.0 - tc) + end[jc + 1] * tc)  # (J, k)
        arm = x[:, None] - c[None, :]
        theta = theta + (arm > 0) @ rot
        w = w + np.where(arm > 0, arm, 0.0) @ rot
    return theta, w


def _shear_deflection(sc, F):
    """Shear deflection (p, k) of the beam clamped at station 0 under station
    loads F: sum over the segments aft of r of V_k (S_{k+1} - S_k), V_k =
    sum_{n>k} F_n the shear in segment k."""
    S = sc.ic.shear[0]
    V = np.cumsum(F[::-1], axis=0)[::-1][1:]  # segment k: loads forward of it
    out = np.zeros_like(F)
    out[1:] = np.cumsum(V * np.diff(S)[:, None], axis=0)
    return out


def _stiffness_fallback(vehicle, sc, bad, omega, y, slope, moment, err_omega, err):
    """Recompute the flagged modes (``bad``) from the stiffness form of
    :mod:`lvlib.structure.fe_model` (shift-invert: dense for p < 150, else
    sparse) and keep them where its own error estimate is smaller; updates the
    arrays in place and returns the new flags and estimates."""
    lam2 = omega**2
    scaled = sc.vehicle
    k, p = omega.size, sc.m.size
    # shift -5 % of the first flagged eigenvalue, or of the data's estimate
    # of the first elastic one if larger (a garbled eigenvalue can be tiny)
    sig = -0.05 * max(lam2[int(np.argmax(bad))], lambda_estimate(scaled))
    if p >= 150:  # sparse: run it only where its predicted errors are smaller
        if k > max(20, p // 20):
            return bad, err_omega, err  # too many modes for shift-invert Lanczos
        sig = SHIFT * lambda_estimate(scaled)
        nu = np.concatenate([[-1.0 / sig], 1.0 / (lam2 - sig)])
        g = np.abs(np.diff(nu))
        g = np.fmin(g, np.append(g[1:], np.inf))
        pred = np.maximum(
            0.5 * _SAFETY * _EPS * (lam2 - sig) ** 2 / (-sig * lam2) / FREQUENCY_RTOL,
            _SAFETY * _EPS * nu[0] / g / SHAPE_RTOL,
        )
        now = np.maximum(err_omega / FREQUENCY_RTOL, err / SHAPE_RTOL)
        if not np.any(bad & (10.0 * pred < now)):
            return bad, err_omega, err
    shift = sig
    ye = None
    if p < 150:  # dense finite elements
        lam, yf, sf, ye = dense_shifted(scaled, k, shift, eigenvectors=True)
        if not np.all(np.abs(lam[:2]) <= 1e-6 * max(abs(shift), abs(lam[2]))):
            return bad, err_omega, err
        lam, yf, sf, ye = lam[2:], yf[:, 2:], sf[:, 2:], ye[:, 2:]
        # The full modes (with their slopes) come from one more solve, which
        # multiplies a lower mode's share of an upper mode's error by the
        # ratio of their shifted eigenvalues (the top mode's moments 4e-4
        # off, unflagged, on a vehicle with heavy stations,
        # tests/validation/test_extreme.py): in exact arithmetic they equal
        # the eigenvectors, so their difference is error the estimate counts.
        _elastic_part(sc, ye)
    else:  # sparse, its own shifts and residual check
        try:
            fm = sparse_free_free_modes(scaled, k)
        except RuntimeError:
            return bad, err_omega, err
        lam, yf, sf = fm.omega**2, fm.deflection.T.copy(), fm.slope.T.copy()
    nu = 1.0 / (lam - shift)
    nu_all = np.concatenate([[-1.0 / shift], nu])
    gap = np.abs(np.diff(nu_all))
    gap = np.fmin(gap, np.append(gap[1:], np.inf)) if k > 1 else gap
    with np.errstate(divide="ignore", invalid="ignore"):
        eo = np.where(
            lam > 0, 0.5 * _SAFETY * _EPS * (lam - shift) ** 2 / (-shift * lam), 1.0
        )
    es = np.fmin(_SAFETY * _EPS * (-1.0 / shift) / gap, 1.0)
    _elastic_part(sc, yf, sf)
    growth = 0.0 if ye is None else np.abs(yf - ye)
    dy = (es[None, :] / np.sqrt(sc.m)[:, None] + growth) / np.abs(yf).max(axis=0)
    cols = np.arange(k)
    big = np.argmax(np.abs(yf), axis=0)
    before = yf[big, cols].copy()
    normalise_columns(yf)
    sf = sf * (yf[big, cols] / before)[None, :]  # the same scale and sign as yf
    om = np.sqrt(np.where(lam > 0, lam, np.nan))
    F = yf * sc.m[:, None] * lam[None, :]
    Fb = (dy + 4.0 * _EPS * np.abs(yf)) * sc.m[:, None] * lam[None, :]
    mf, mb = _moments(sc.ic.x, F, Fb)
    ef = np.maximum(
        np.minimum(dy.max(axis=0), 1.0), mb.max(axis=0) / np.abs(mf).max(axis=0)
    )
    better = (
        bad
        & (lam > 0)
        & (
            np.maximum(eo / FREQUENCY_RTOL, ef / SHAPE_RTOL)
            < np.maximum(err_omega / FREQUENCY_RTOL, err / SHAPE_RTOL)
        )
    )
    omega[better] = om[better]
    y[:, better] = yf[:, better]
    slope[:, better] = sf[:, better]
    moment[:, better] = mf[:, better]
    err_omega = np.where(better, eo, err_omega)
    err = np.where(better, ef, err)
    return (err_omega > FREQUENCY_RTOL) | (err > SHAPE_RTOL), err_omega, err


def _upper_fallback(vehicle, sc, bad, omega, y, slope, moment, err_omega, err):
    """Recompute the flagged modes from the unshifted stiffness form,
    eigh(K_c, M) of the condensed finite-element model, which loses
    eps lambda_max(K) / omega_k^2: accurate where the flexibility form is
    not (the upper modes).  Keeps each mode from the form whose estimate is
    smaller; updates the arrays in place, returns the new flags and
    estimates."""
    idx = np.flatnonzero(bad)
    lo, hi = max(idx[0] - 1, 0), min(idx[-1] + 1, sc.m.size - 3)
    A, kscale, recover, rnorm, k_raw = _stiffness_matrix(vehicle, sc)
    lam, z, n, _, info = dsyevr(A, compute_v=1, range="I", il=lo + 3, iu=hi + 3)
    if info != 0 or n != hi - lo + 1 or not np.all(lam[:n] > 0):
        return bad, err_omega, err
    lam, z = lam[:n], z[:, :n]
    gap = np.abs(np.diff(lam))
    gap = np.fmin(np.append(np.inf, gap), np.append(gap, np.inf))
    sel = slice(idx[0] - lo, idx[-1] - lo + 1)
    lam, z, gap = lam[sel], z[:, sel], gap[sel]
    kscale = _mode_scales(kscale, k_raw, z)
    # slopes by the rotation recovery; their error at most ||dz|| (<= the
    # shape estimate, sin-theta) times the recovery's largest row norm
    sq = np.sqrt(sc.m)
    theta = recover(z / sq[:, None])
    dz = np.fmin(_SAFETY * _EPS * kscale / gap, 1.0) + _SAFETY * _EPS
    e_theta = np.fmin(dz * rnorm.max() / np.abs(theta).max(axis=0), 1.0)
    # moments at omega_k: ||dz|| lambda_k times the sums' largest row norm
    e_mix = dz * lam * _arm_norm(sc) / _all_moment_maxima(sc, z / sq[:, None], lam)
    cand = _stiffness_candidates(sc, lam, z, gap, kscale, theta, e_theta, e_mix)
    cols = np.arange(idx[0], idx[-1] + 1)
    _keep_better(bad[cols], cols, cand, omega, y, slope, moment, err_omega, err)
    return (err_omega > FREQUENCY_RTOL) | (err > SHAPE_RTOL), err_omega, err


def _split_fallback(vehicle, sc, bad, omega, y, slope, moment, err_omega, err):
    """Recompute all modes by the split between the two forms
    (:func:`_split_modes`) and keep, mode by mode, the answer whose estimate
    is smaller: for the modes above those the flexibility form delivers,
    which the stiffness form's recovery gets right (the inertia-load moments
    of :func:`_upper_fallback` would amplify the lower modes' share of its
    error).  Updates the arrays in place, returns the new flags and
    estimates."""
    R, W = sc.rigid
    cand = _split_modes(vehicle, sc, R, W, omega.size, "auto")
    cols = np.arange(omega.size)
    _keep_better(bad, cols, cand, omega, y, slope, moment, err_omega, err)
    return (err_omega > FREQUENCY_RTOL) | (err > SHAPE_RTOL), err_omega, err


def _stiffness_matrix(vehicle, sc):
    """M^-1/2 K_c M^-1/2 of the condensed finite-element stiffness
    (nondimensional, Fortran order for LAPACK), a bound on its largest
    eigenvalue (the largest absolute row sum), and the model's recovery of
    station slopes (and moments) from station deflections with its row norms
    (see :func:`lvlib.structure.fe_model.condensed_with_rotations`)."""
    sq = np.sqrt(sc.m)
    A, recover, rnorm, Kww = condensed_with_rotations(sc.vehicle)
    A /= sq[:, None]
    A /= sq[None, :]
    a = np.abs(A)
    kscale = float(a.sum(axis=1).max())
    # The condensation rounds each row relative to the assembled terms, which
    # cancel in K_c: an element an ulp long (a stiffness-table row an ulp from
    # a station) left them 1e23 times K_c's, and the upper fallback returned
    # a spurious frequency 4000 times too high with an estimate of 6e-10.
    # Their row sums (in the units of A) enter each mode's estimate weighted
    # by its squared components (_mode_scales): a first-order bound on the
    # eigenvalue's error that stays near kscale where no row is special.
    k_raw = (abs(Kww) @ (1.0 / sq)) / sq
    # The terms decay geometrically away from the diagonal, and inside the
    # tridiagonal reduction such data produce subnormal numbers, on which
    # LAPACK runs 2 to 4 times slower.  Terms below t = eps kscale / (100 p)
    # are replaced by a fixed pattern of size <= t (a perturbation of norm
    # <= eps kscale / 50, below the round-off eps kscale the estimates allow
    # for), which keeps every intermediate far from underflow.
    p = sc.m.size
    t = _EPS * kscale / (100.0 * p)
    h = t * np.cos(np.arange(2 * p - 1) * 754.8776662466927)
    hankel = np.lib.stride_tricks.sliding_window_view(h, p)  # h[i + j], symmetric
    A = np.asfortranarray(A)
    np.copyto(A, hankel, where=a < t)
    return A, kscale, recover, rnorm, k_raw


def _mode_scales(kscale: float, k_raw: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Per mode (columns of the unit eigenvectors z), the scale of the
    stiffness form's round-off: the larger of kscale and sum_r k_raw_r z_r^2,
    the first-order bound z^T E z on the eigenvalue's error from a rounding
    E of each row r relative to its assembled terms."""
    return np.maximum(kscale, k_raw @ (z * z))


def _stiffness_candidates(sc, lam, z, gap, kscale, theta, e_theta, e_mix, moments=None):
    """Modes from eigenpairs (lam = omega^2, z) of the stiffness form, with
    their round-off estimates (eps lambda_max(K) / omega^2 in frequency, over
    the gap in shape): omega, y, slope, moment, err_omega, err as
    :func:`_flexibility_modes` returns them.

    ``theta`` are the slopes of the deflections z / M^1/2 by the model's
    rotation recovery, ``e_theta`` bounds on their errors relative to their
    largest value, ``e_mix`` (k,) bounds on the moments' error from the
    eigenvector error, relative to their largest value (the rounding of the
    sums is added here); ``moments``, if given, are the moments of z / M^1/2
    by the element forces, and ``e_mix`` their whole error bound.  (The
    slopes of :func:`_post_process`, the integral of the inertia loads'
    moments at the mode's frequency, would multiply a lower mode j's share
    of the eigenvector error by (omega_k / omega_j)^2: 7.6e-6 of the largest
    slope on the top modes of a uniform beam at p = 1000,
    tests/validation/test_extreme.py.)"""
    sq = np.sqrt(sc.m)
    eo = 0.5 * _SAFETY * _EPS * kscale / lam
    es = np.fmin(_SAFETY * _EPS * kscale / gap, 1.0)
    ys = z / sq[:, None]
    theta = theta.copy()
    _elastic_part(sc, ys, theta)
    scale = normalise_columns(ys)
    # error of the unit modes: at most es / sqrt(m_n) times the scale at n
    dy = np.fmin(es * np.abs(scale) / sq.min(), 1.0)
    om = np.sqrt(lam)
    if moments is None:  # those of the inertia loads at omega_k
        _, ms, _, e_m = _post_process(sc, ys, om, dy)
        e_m = np.fmin(e_m + e_mix, 1.0)
    else:
        ms, e_m = moments * scale[None, :], e_mix
    ss = theta * scale[None, :]
    ef = np.maximum.reduce([dy, e_theta, e_m])
    return om, ys, ss, ms, eo, ef


def _keep_better(mask, cols, cand, omega, y, slope, moment, err_omega, err):
    """Where ``mask`` holds and the candidate's estimate (relative to the
    contract) is smaller, replace modes ``cols`` by the candidate's, in
    place."""
    om, ys, ss, ms, eo, ef = cand
    now = np.maximum(err_omega[cols] / FREQUENCY_RTOL, err[cols] / SHAPE_RTOL)
    better = mask & (np.maximum(eo / FREQUENCY_RTOL, ef / SHAPE_RTOL) < now)
    take = cols[better]
    omega[take] = om[better]
    y[:, take] = ys[:, better]
    slope[:, take] = ss[:, better]
    moment[:, take] = ms[:, better]
    err_omega[take] = eo[better]
    err[take] = ef[better]


def _mixing_bounds(lam_all, q_all, k, eps_k, amplify=False):
    """First-order bounds on the error that an eigenvector's error puts into
    a linear quantity of modes ``k`` (indices into the elastic spectrum).

    An eigenvector z_k of a matrix known to eps_k (absolute, 2-norm) is
    z_k + sum_j c_j z_j with |c_j| <= eps_k / |lambda_k - lambda_j|, so the
    error is at most sum_j |c_j| q_j, q_j the quantity's largest value for
    the unit mode z_j (lam_all, q_all: every elastic mode, p - 2).  For
    moments of the inertia loads at omega_k (``amplify``), mode j's share is
    multiplied by lambda_k / lambda_j.  Returns the absolute bounds (k,)."""
    out = np.empty(k.size)
    for a in range(0, k.size, 256):  # O(k p) work in blocks of O(256 p) memory
        kk = k[a : a + 256]
        with np.errstate(divide="ignore"):
            w = 1.0 / np.abs(lam_all[None, :] - lam_all[kk, None])
            if amplify:
                w *= lam_all[kk, None] / lam_all[None, :]
        w[np.arange(kk.size), kk] = 0.0
        out[a : a + 256] = eps_k * (w @ q_all)
    return out


def _all_moment_maxima(sc, y, lam):
    """Largest |moment| of each mode (columns of y, at its own omega^2 =
    lam), in blocks of 256 modes."""
    out = np.empty(lam.size)
    for a in range(0, lam.size, 256):
        F = y[:, a : a + 256] * sc.m[:, None] * lam[None, a : a + 256]
        M, _ = _moments(sc.ic.x, F, np.zeros_like(F))
        out[a : a + 256] = np.abs(M).max(axis=0)
    return out


def _arm_norm(sc):
    """max_s of the 2-norms of the moment sums' rows times M^-1/2 (from
    either end): the largest moment a unit change of z = M^1/2 y can cause
    per unit omega^2."""
    x, m = sc.ic.x, sc.m
    c0, c1, c2 = (np.cumsum(m * x**j) for j in range(3))
    aft = c2 - 2.0 * x * c1 + x**2 * c0  # sum_{r<=s} m_r (x_s - x_r)^2
    t0, t1, t2 = (np.sum(m * x**j) for j in range(3))
    fwd = (t2 - c2) - 2.0 * x * (t1 - c1) + x**2 * (t0 - c0)
    return float(np.sqrt(np.maximum(np.maximum(aft, fwd), 0.0)).max())


def _split_modes(vehicle, sc, R, W, n_modes, eigensolver):
    """The lowest n_modes modes, most of them, split between the two forms.

    The flexibility form loses eps h / lambda_k on lambda_k = 1/omega_k^2,
    the stiffness form eps lambda_max(K) / omega_k^2: the first is accurate
    for the lower modes, the second for the upper ones.  One full
    divide-and-conquer eigensolution of the stiffness form gives every
    omega^2 and its estimate (MRRR, dsyevr, computes the same vectors 4 to 10
    times slower on this graded matrix, benchmarks/all_modes.py); the flexibility form
    then solves only the lower modes the stiffness form cannot deliver, plus
    those both forms are predicted to deliver (at most _SEAM of them), where
    each mode is taken from the form with the smaller estimate.  Modes are
    matched by their index in the ascending spectrum (both forms have
    exactly p - 2 elastic modes), so the seam has no gap and no duplicate.
    """
    p = sc.m.size
    A, kscale, recover, rnorm, k_raw = _stiffness_matrix(vehicle, sc)
    lam, z, info = dsyevd(A, compute_v=1, overwrite_a=1)
    if info != 0:
        return _flexibility_modes(vehicle, sc, R, W, n_modes, _eig_dense)
    lam_e = lam[2:]  # elastic omega^2, ascending (the two rigid ones are ~0)
    scales = _mode_scales(kscale, k_raw, z[:, 2:])
    with np.errstate(divide="ignore"):
        eo = 0.5 * _SAFETY * _EPS * scales / lam_e
    # the stiffness form delivers modes f0, f0+1, ... (eo mostly decreases
    # with lam; a mode above a miss is left to the flexibility form too)
    missed = np.flatnonzero(~(eo <= FREQUENCY_RTOL))
    f0 = int(missed[-1]) + 1 if missed.size else 0
    # the flexibility form's predicted estimate, from these eigenvalues
    hscale = max(1.0 / lam_e[0] if lam_e[0] > 0 else 0.0, _diag_scale(sc))
    pred = 0.5 * _SAFETY * _EPS * hscale * lam_e
    n_ok = int(np.count_nonzero(pred <= FREQUENCY_RTOL))
    n_flex = min(max(f0 + 1, min(n_ok, f0 + _SEAM)), n_modes)
    # candidates from the stiffness form for every mode it has (lambda > 0)
    cols = np.flatnonzero(lam_e[:n_modes] > 0)
    cand = None
    if cols.size:
        cand = _split_candidates(sc, lam, z, cols, kscale, scales, recover, rnorm)
        # where they miss the contract just above the seam (their moments
        # lose eps lambda_max(K) / omega_1^2), the flexibility form, if
        # predicted accurate there, solves those modes too
        miss = cols[(cand[4] > FREQUENCY_RTOL) | (cand[5] > SHAPE_RTOL)]
        miss = miss[miss < n_ok]
        if miss.size:
            n_flex = min(max(n_flex, int(miss.max()) + 2), n_modes)
    if eigensolver == "eigh" or (eigensolver == "auto" and n_flex >= p // 20):
        solve = _eig_dense
    else:
        solve = _eig_lanczos
    flex = _flexibility_modes(vehicle, sc, R, W, n_flex, solve)
    # the modes above the flexibility solve start as placeholders
    rest = n_modes - n_flex
    omega, err_omega, err = (
        np.concatenate([a, np.full(rest, fill)])
        for a, fill in ((flex[0], np.nan), (flex[4], np.inf), (flex[5], np.inf))
    )
    y, slope, moment = (np.pad(a, ((0, 0), (0, rest))) for a in flex[1:4])
    # each mode from the form with the smaller estimate
    if cand is not None:
        _keep_better(True, cols, cand, omega, y, slope, moment, err_omega, err)
    return omega, y, slope, moment, err_omega, err


def _split_candidates(sc, lam, z, cols, kscale, scales, recover, rnorm):
    """Stiffness-form candidates (as :func:`_stiffness_candidates`) for the
    elastic modes ``cols`` from the full eigensolution (lam, z: all p
    eigenpairs, the two rigid ones first), with first-order error bounds
    from every mode's share of the eigenvector error (O(p^2) work).  Slopes
    and moments come from the finite-element model's own recovery
    (``recover``), which involves no frequency: a mode's share of the error
    reaches them as its own slopes and moments, not amplified.  ``scales``
    (p - 2,) are the modes' round-off scales (:func:`_mode_scales`) for their
    own estimates; the shares of the other modes use kscale."""
    p = sc.m.size
    lam_e = lam[2:]
    gap = np.diff(lam)
    gap = np.fmin(gap[cols + 1], np.append(gap, np.inf)[cols + 2])
    # slopes of every elastic mode by the rotation recovery, whose largest
    # values enter the bounds
    sq = np.sqrt(sc.m)
    ye = z[:, 2:] / sq[:, None]
    theta, Me, Mr = recover(ye, moments=True)
    q = np.abs(theta).max(axis=0)
    xc = sc.ic.x - sc.m @ sc.ic.x
    q_rigid = 1.0 / math.sqrt(sc.m @ xc**2)  # pitch mode of unit M-norm
    eps_k = _SAFETY * _EPS * kscale
    q_round = _SAFETY * _EPS * math.sqrt(p) * rnorm.max()
    with np.errstate(all="ignore"):  # a bound may be inf (then flagged)
        # slopes: the modes' shares, the rigid pitch mode's (eps_k / lambda_k)
        # and the recovery's rounding, relative to the largest slope
        e_theta = _mixing_bounds(lam_e, q, cols, eps_k)
        e_theta = (e_theta + eps_k * q_rigid / lam_e[cols] + q_round) / q[cols]
        # moments from the element forces (the rigid modes carry none), and
        # the rounding of that recovery
        qm = np.abs(Me).max(axis=0)
        e_mix = _mixing_bounds(lam_e, qm, cols, eps_k)
        e_mix = (e_mix + _SAFETY * _EPS * Mr[:, cols].max(axis=0)) / qm[cols]
    cand = _stiffness_candidates(
        sc,
        lam_e[cols],
        z[:, cols + 2],
        gap,
        scales[cols],
        theta[:, cols],
        np.fmin(e_theta, 1.0),
        np.fmin(e_mix, 1.0),
        moments=Me[:, cols],
    )
    return cand


def _diag_scale(sc, assembled: bool = False) -> float:
    """The largest assembled term m_r sigma_rr of H (nondimensional), or with
    ``assembled`` their sum: the trace of the positive definite
    M^1/2 sigma M^1/2, which bounds its norm.  The dense assembly of H forms
    every term of sigma before the projection cancels most of them, so its
    rounding is relative to that norm, up to 40 times the largest eigenvalue
    of H (measured: slopes 4e-5 off where the largest term promised 1e-6)."""
    terms = sc.m * sc.ic.sigma_diagonal()
    return float(terms.sum() if assembled else terms.max())


def _warn_accuracy(vehicle, bad, err_omega, err) -> None:
    """One AccuracyWarning naming the modes that miss the contract."""
    if not bad.any():
        return
    idx = np.flatnonzero(bad) + 1
    names = f"{idx[0]}" if idx.size == 1 else f"{idx[0]} to {idx[-1]}"
    if idx.size > 1 and idx.size != idx[-1] - idx[0] + 1:
        names = ", ".join(str(i) for i in idx)
    warnings.warn(
        AccuracyWarning(
            f"{vehicle.name}: modes {names} of {bad.size} are not accurate to the "
            f"contract (estimated relative error up to "
            f"{err_omega[bad].max():.1e} in frequency and {err[bad].max():.1e} in "
            "shape, slope or moment: round-off of the flexibility form, which grows "
            "as (omega_k / omega_1)^2 and with mass or stiffness contrast)"
        ),
        stacklevel=4,
    )


def normalise_columns(y: np.ndarray) -> np.ndarray:
    """Scale the columns of ``y`` (mode shapes, one per column) in place to a
    largest magnitude of 1 with the forward end positive; return the factors.

    This is the sign rule of every mode shape lvlib returns (free-free, and
    under thrust): the last entry (station p-1, the forward end) is made
    positive; where it is zero to round-off (|y_last| <= 1e-9 max|y|), the
    largest-magnitude entry is made positive instead.

    A complex column (a mode under thrust past a flutter load) is first
    turned by the unit phase that makes its largest-magnitude entry real
    (the best-determined phase reference), then given the sign that makes
    the real part of the forward end positive, or, where that real part is
    zero to round-off (<= 1e-9 max|y|), the largest entry positive; it is
    scaled to max |y| = 1 and its largest entry set exactly real.  For a
    column whose imaginary part is zero this is the real rule: the phase of
    a real entry is its sign, and the product of the two signs is that of
    the forward end (or of the largest entry).

    Parameters
    ----------
    y : ndarray, shape (p, k), real or complex
        Columns to normalise (overwritten).

    Returns
    -------
    ndarray, shape (k,)
        The factor each column was multiplied by (real for a real ``y``).
    """
    if not np.iscomplexobj(y):
        hi, lo = y.max(axis=0), y.min(axis=0)
        big = np.where(hi >= -lo, hi, lo)
        last = y[-1]
        sign = np.where(np.abs(last) > 1e-9 * np.abs(big), np.sign(last), np.sign(big))
        scale = sign / np.abs(big)
        y *= scale[None, :]
        return scale
    cols = np.arange(y.shape[1])
    mag = np.abs(y)
    at = mag.argmax(axis=0)
    big = mag[at, cols]
    phase = big / y[at, cols]  # the largest entry real and positive
    last = (phase * y[-1]).real
    sign = np.where(np.abs(last) > 1e-9 * big, np.sign(last), 1.0)
    scale = phase * sign / big
    y *= scale[None, :]
    y[at, cols] = y[at, cols].real
    return scale


def _elastic_part(sc: _Scaled, y: np.ndarray, slope: np.ndarray | None = None) -> None:
    """Remove, in place, the rigid-body part of computed mode shapes y (p, k)
    and its rotation from their slopes: y <- Pi y = y - R W^T y.

    An elastic mode carries no net inertia force or moment (R^T M y = 0).
    A computed eigenvector strays into the rigid modes (the flexibility
    form's null space, the shifted stiffness form's dominant pair) by round-
    off, and the loads of that rigid part, unlike those of the other modes,
    do not cancel in the moment sums: found by tests/reference/
    modes_campaign.py, slopes 5e-4 off through a soft joint and moments 4e-4
    off on a vehicle with heavy stations, unflagged, where the shapes were
    right to 1e-9.  What remains of the error is made of elastic modes."""
    R, W = sc.rigid
    c = W.T @ y  # translation and pitch (about the c.g.) of each column
    y -= R @ c
    if slope is not None:
        slope -= c[1][None, :]


def _modes_from(vehicle: Vehicle, omega, y, slope) -> Modes:
    """Result of the sparse path (y, slope of shape (k, p)): add the moments,
    summed from the nearer free end, in nondimensional units."""
    sc = _scaled(vehicle)
    om = omega / _factors(sc)[0]
    yt, st = y.T.copy(), slope.T * sc.length
    if sc.vehicle.pitch_inertia is None:
        _elastic_part(sc, yt, st)
    else:  # the rigid modes in the metric diag(m, J) of (y, psi)
        R, W = _rigid_with_inertia(sc.ic.x, sc.m, sc.vehicle.pitch_inertia)
        u = np.concatenate([yt, st])
        u -= R @ (W.T @ u)
        yt, st = u[: yt.shape[0]], u[yt.shape[0] :]
    st *= normalise_columns(yt)[None, :]  # max |y| = 1 again, slopes alike
    F = yt * sc.m[:, None] * (om**2)[None, :]
    C = None  # the inertia couples of the sections' rotations (slope = psi)
    if sc.vehicle.pitch_inertia is not None:
        C = st * sc.vehicle.pitch_inertia[:, None] * (om**2)[None, :]
    moment, _ = _moments(sc.ic.x, F, 4.0 * _EPS * np.abs(F), C)
    return _physical(vehicle, sc, om, yt, st, moment)
