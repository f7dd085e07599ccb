"""Design studies: many variants of one vehicle at once.

* :func:`batch_study` evaluates N variants of a vehicle (joint
  flexibilities, EI per segment, station masses, C_0, q) in one call:
  frequencies, q_div, q/q_div and both static margins per sample, from
  stacked LAPACK calls (one variant as a Vehicle:
  :func:`lvlib.model.scale_stiffness`);
* :func:`sweep_cna_s0` sweeps the tail-panel coefficient (the paper's Figures
  8 and 9).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from ._numerics import (
    NEUTRAL_TOL,
    RCOND_MIN,
    ROUNDOFF_MEASURED,
    TOTAL_LIFT_TOL,
    check_q,
    roundoff,
)
from .accuracy import STABILITY_RTOL
from .errors import AccuracyWarning
from .model import Vehicle
from .model.discretize import scale_stiffness, stiffness_segments
from .model.limit import require_lumped
from .stability.classical import ClassicalTrim, shear_rows
from .stability.roots import dense_path, smallest_positive_roots
from .structure import influence_coefficients, stiffness_integrals

__all__ = ["CHUNK_BYTES", "batch_study", "sweep_cna_s0"]


# -- batched design studies --------------------------------------------------------

#: Default memory budget of one chunk of stacked matrices [bytes]: the
#: matrices of a chunk then fit in a 2 MB L2 cache (about 2.5 x faster than 16 MB
#: chunks for 22 x 22 matrices on the 2-core machine of benchmarks/).
CHUNK_BYTES = 4 * 2**20


def _as_samples(value, shape, name, n) -> np.ndarray | None:
    """A (N, *shape) float array (scalars and single rows broadcast) or None."""
    if value is None:
        return None
    a = np.asarray(value, dtype=float)
    try:
        a = np.broadcast_to(a, (n, *shape)) if n is not None else a
    except ValueError:
        raise ValueError(
            f"{name} must have shape (N, {', '.join(map(str, shape))}) "
            f"(got {np.shape(value)})"
        ) from None
    if not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite")
    return a


def batch_study(
    vehicle: Vehicle,
    *,
    kappa_factor: ArrayLike | None = None,
    ei_factor: ArrayLike | None = None,
    mass: ArrayLike | None = None,
    mass_factor: ArrayLike | None = None,
    cna_s0: ArrayLike | None = None,
    q: ArrayLike | None = None,
    n_modes: int = 3,
    stability: bool | None = None,
    chunk_bytes: int = CHUNK_BYTES,
) -> pd.DataFrame:
    r"""Frequencies, divergence and static margins of N variants of a vehicle.

    Every argument given describes N samples (arrays broadcast: a single row
    or a scalar applies to all).  Sample s is the vehicle with joint
    flexibilities ``kappa * kappa_factor[s]``, EI multiplied per stiffness
    segment by ``ei_factor[s]`` (see :func:`stiffness_segments`), station
    masses ``mass[s]`` (or ``vehicle.mass * mass_factor[s]``), tail-panel
    coefficient ``cna_s0[s]`` and flight dynamic pressure ``q[s]``; the
    results equal those of :func:`lvlib.free_free_modes`,
    :func:`lvlib.divergence` and :func:`lvlib.static_margin` on that vehicle
    (built with :func:`scale_stiffness` and ``dataclasses.replace``) to
    round-off.

    The matrices of all samples are assembled vectorised and solved by
    stacked LAPACK calls (``numpy.linalg.eigvalsh`` for the modes,
    ``numpy.linalg.eigvals`` and ``inv`` on the lifting stations for the
    stability problems, as in :mod:`lvlib.stability.classical`), a chunk of samples
    at a time so that the stacked matrices stay within ``chunk_bytes``.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle.
    kappa_factor : array_like, shape (N, J), optional
        Factors on the joint flexibilities kappa_j (> 0 or = 0).
    ei_factor : array_like, shape (N, n_segments), optional
        Factors on EI per stiffness segment (> 0).
    mass, mass_factor : array_like, shape (N, p), optional
        Station masses [kg] (> 0), or factors on them; not both.
    cna_s0 : array_like, shape (N,), optional
        Tail-panel coefficients C_0 [m^2/rad].
    q : array_like, shape (N,), optional
        Flight dynamic pressures [Pa] (>= 0); default the vehicle's.
    n_modes : int, optional
        Number of elastic frequencies per sample (0 for none; default 3).
    stability : bool, optional
        Compute divergence and margins (default: when the vehicle has
        C_N_alpha S).
    chunk_bytes : int, optional
        Memory budget of one chunk of stacked matrices [bytes] (default 4 MB:
        small enough to stay in the caches, large enough that the Python
        overhead per chunk does not count).

    Returns
    -------
    pandas.DataFrame
        One row per sample: ``omega_1_rad_s`` ... ``omega_k_rad_s``
        (ascending), and with stability ``cna_s0_m2``, ``q_Pa``,
        ``q_div_Pa`` (NaN: no divergence), ``q_over_q_div`` (0 without
        divergence, NaN without q), ``static_margin_rigid_m``,
        ``static_margin_flexible_m`` (NaN without q), ``x_cp_m``,
        ``statically_stable``.  A sample whose modes or flexible margin the
        numerics cannot deliver (a non-positive-definite flexibility, an
        ill-conditioned margin system) gets NaN there, with a warning naming
        the samples.

    Raises
    ------
    ValueError
        Bad shapes or values, or a sample whose C_N_alpha S is unusable
        (total not positive, neutral stability), with the sample's index.
        A shear stiffness ``kga`` and pitch inertias ``pitch_inertia``
        enter every kernel (the frequencies with the rotations of the
        stations that carry a pitch inertia, as in
        :func:`lvlib.free_free_modes`); neither is varied by the study.
    """
    require_lumped(vehicle, "batch_study")
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)):
        raise ValueError(f"n_modes must be an integer (got {n_modes!r})")
    p, J = vehicle.n_stations, vehicle.joint_x.size
    if not 0 <= n_modes <= p - 2:
        raise ValueError(f"n_modes must be between 0 and p-2 = {p - 2}")
    if stability is None:
        stability = vehicle.cna_s is not None
    if mass is not None and mass_factor is not None:
        raise ValueError("give mass or mass_factor, not both")
    nseg = stiffness_segments(vehicle)
    given = {
        "kappa_factor": (kappa_factor, (J,)),
        "ei_factor": (ei_factor, (nseg,)),
        "mass": (mass, (p,)),
        "mass_factor": (mass_factor, (p,)),
        "cna_s0": (cna_s0, ()),
        "q": (q, ()),
    }
    n = None  # the number of samples: the leading length of per-sample arrays
    for value, shape in given.values():
        a = np.asarray(value if value is not None else 0.0)
        if a.ndim == len(shape) + 1 and (n is None or n == 1):
            n = a.shape[0]
    n = 1 if n is None else n
    if n == 0:
        raise ValueError("no samples (the per-sample arrays are empty)")
    args = {k: _as_samples(v, s, k, n) for k, (v, s) in given.items()}
    kf, ef = args["kappa_factor"], args["ei_factor"]
    if kf is not None and not np.all(kf >= 0):
        raise ValueError("kappa_factor must be >= 0")
    if ef is not None and not np.all(ef > 0):
        raise ValueError("ei_factor must be > 0")
    if args["mass_factor"] is not None:
        args["mass"] = vehicle.mass * args["mass_factor"]
    if args["mass"] is not None and not np.all(args["mass"] > 0):
        raise ValueError("mass must be > 0 kg")
    if args["q"] is None and vehicle.dynamic_pressure is not None:
        args["q"] = np.full(n, float(vehicle.dynamic_pressure))
    if args["q"] is not None and not np.all(args["q"] >= 0):
        raise ValueError("q must be >= 0 Pa")
    if stability:
        aero = ClassicalTrim(vehicle)
        c0 = args["cna_s0"]
        args["cna_s0"] = np.full(n, vehicle.cna_s[0]) if c0 is None else c0

    study = _Study(vehicle, n_modes, aero if stability else None)
    per_sample = 8 * (study.modes_size + study.stability_size)
    if per_sample > chunk_bytes:
        raise ValueError(
            f"{vehicle.name}: one sample's stacked matrices need "
            f"{per_sample / 2**20:.3g} MB, more than chunk_bytes = "
            f"{chunk_bytes / 2**20:.3g} MB; use single calls (they are "
            "matrix-free at this size)"
        )
    step = max(1, int(chunk_bytes // per_sample))
    parts = []
    for start in range(0, n, step):
        sl = slice(start, min(n, start + step))
        chunk = {k: None if v is None else v[sl] for k, v in args.items()}
        parts.append(study.run(start, sl.stop - sl.start, **chunk))
    out = {k: np.concatenate([d[k] for d in parts]) for k in parts[0]}
    study.report()
    return pd.DataFrame(out)


class _Study:
    """The vectorised assembly of one batch study, chunk by chunk.

    Influence coefficients are split into the flexure part (from the
    stiffness integrals: the same for every sample unless EI factors are
    given) and the joint part sum_j kappa_j (arms of joint j) products.
    Every stacked matrix is then affine in the joint flexibilities,

        base + left diag(kappa) right,

    with base, left and right formed from the masses, C_N_alpha S and the
    flexure part.  Per-sample inputs carry a leading axis of length N (the
    chunk) and shared ones of length 1, so that what the samples share is
    formed once: in a study of joint flexibilities alone, base, left and
    right are the same for every sample and the assembly of a chunk's
    matrices is one matrix product (BLAS) and one addition.
    """

    def __init__(self, vehicle: Vehicle, n_modes: int, aero: ClassicalTrim | None):
        ic = influence_coefficients(vehicle)
        self.vehicle = vehicle
        self.n_modes = n_modes
        self.aero = aero
        self.x = x = ic.x
        p = x.size
        self.G = _segment_integrals(vehicle)  # (3, nseg, p)
        self.arms = np.maximum(x[:, None] - ic.joint_c, 0.0)  # (p, J)
        self.kappa = ic.joint_kappa
        i = np.arange(p)
        self.lo = np.minimum.outer(i, i)
        self.hi = np.maximum.outer(i, i)
        eta, mu, beta = (g.sum(axis=0) for g in self.G)
        # shear (kappa G A is never varied): a constant part of sigma and rho
        self.shear_S = None if ic.shear is None else ic.shear[0]
        self.modes_size = 6 * p * p if n_modes else 0
        self.stability_size = 0
        # stations with a pitch inertia (never varied): their rotations join
        # the modes, as in lvlib.structure.modes (the block flexibility)
        J = vehicle.pitch_inertia
        self.Q = None if J is None or not (J > 0).any() else np.flatnonzero(J > 0)
        if n_modes:
            self.sigma0 = self.sigma_flex(beta - x * mu, x * eta - mu)[None]
            self.H0 = None  # projected flexure of the nominal masses (when used)
            self.eta0, self.mu0 = eta[None], mu[None]
        if aero is not None:
            S = self.S = aero.S
            self.aft = (x[S, None] > ic.joint_c[None, :]).astype(float)  # (nS, J)
            self.shear_rows = None if ic.shear is None else shear_rows(ic, S)
            self.rows0 = self.rho_flex(eta, mu)[None]
            self.stability_size = 3 * S.size * p + 6 * S.size**2
        self.bad_modes: list[int] = []
        self.bad_margin: list[int] = []
        # samples whose q_div or margin round-off may exceed STABILITY_RTOL,
        # and the largest such estimate
        self.rough: list[int] = []
        self.rough_est = 0.0

    # -- the flexure parts -------------------------------------------------------
    def sigma_flex(self, A, B):
        """Flexure sigma[r, n] = A_min + x_max B_min (min, max of r and n)."""
        S = A[..., self.lo]
        S += self.x[self.hi] * B[..., self.lo]
        if self.shear_S is not None:  # and the shear's S_min
            S += self.shear_S[self.lo]
        return S

    def rho_flex(self, eta, mu):
        """Flexure rho[S, :] (rho_rows of lvlib.stability.classical without joints)."""
        x, S = self.x, self.S
        B = x * eta - mu
        up = eta[..., S, None] * x - mu[..., S, None]
        rows = np.where(S[:, None] <= np.arange(x.size), up, B[..., None, :])
        rows[..., S == 0, :] = 0.0  # the clamp
        rows[..., 0] = 0.0
        if self.shear_rows is not None:  # relative to the tail's slope
            rows = rows + self.shear_rows
        return rows

    def integrals(self, ei_factor):
        inv = 1.0 / ei_factor
        return tuple(inv @ self.G[k] for k in range(3))

    # -- one chunk -------------------------------------------------------------------
    def run(self, start, n, kappa_factor, ei_factor, mass, mass_factor, cna_s0, q):
        x = self.x
        flex = None if ei_factor is None else self.integrals(ei_factor)
        kap = self.kappa[None] if kappa_factor is None else self.kappa * kappa_factor
        m = self.vehicle.mass[None] if mass is None else mass  # (1 or n, p)
        M = m.sum(axis=1)
        x_cg = (m @ x) / M
        d = x - x_cg[:, None]
        R = np.stack([np.ones_like(d), d], axis=-1)  # (.., p, 2)
        W = np.stack([m / M[:, None], m * d / (m * d * d).sum(1)[:, None]], axis=-1)
        out = {}
        if self.n_modes:
            out.update(self.modes(start, n, flex, kap, m, R, W))
        if self.aero is not None:
            out.update(self.stability(start, n, flex, kap, m, M, x_cg, R, W, cna_s0, q))
        return out

    def modes(self, start, n, flex, kap, m, R, W):
        """H = D Pi sigma Pi^T D of lvlib.structure.modes for each sample (D =
        diag(m)^1/2, Pi = I - R W^T): the projected flexure part plus
        A diag(kappa) A^T with A = D Pi arms."""
        if self.Q is not None:
            lam = self.rotary_eigenvalues(flex, kap, m, R)
        else:
            lam = self.eigenvalues(flex, kap, m, R, W)
        lam = np.broadcast_to(lam, (n, self.n_modes))
        bad = ~(lam[:, -1] > 0)
        if bad.any():
            self.bad_modes += (start + np.flatnonzero(bad)).tolist()
            lam = np.where(bad[:, None], np.nan, lam)
        omega = 1.0 / np.sqrt(lam)
        return {f"omega_{k + 1}_rad_s": omega[:, k] for k in range(self.n_modes)}

    def rotary_eigenvalues(self, flex, kap, m, R):
        """The largest eigenvalues 1/omega^2 with the stations' pitch
        inertias: the block flexibility of lvlib.structure.modes on the
        translations and the rotations of the stations Q (deflection and
        rotation per unit couple, x_r eta_m - mu_m and eta_m, m = min), in
        the metric diag(m, J); the joints' part stays of low rank, with the
        arms [arms; [x_Q > c]]."""
        x, Q, p = self.x, self.Q, self.x.size
        J = self.vehicle.pitch_inertia[Q]
        eta, mu = (self.eta0, self.mu0) if flex is None else (flex[0], flex[1])
        sigma = (
            self.sigma0
            if flex is None
            else self.sigma_flex(flex[2] - x * flex[1], x * flex[0] - flex[1])
        )
        k = np.minimum(np.arange(p)[:, None], Q[None, :])
        D = x[:, None] * eta[:, k] - mu[:, k]  # (.., p, q)
        E = eta[:, np.minimum.outer(Q, Q)]  # (.., q, q)
        # sigma and D, E share their leading axis (1, or N with EI factors)
        S = np.concatenate(
            [
                np.concatenate([sigma, D], axis=2),
                np.concatenate([_transposed(D), E], axis=2),
            ],
            axis=1,
        )
        mall = np.concatenate([m, np.broadcast_to(J, (m.shape[0], Q.size))], axis=1)
        d = R[..., 1]  # x - x_cg of each sample
        Rall = np.zeros((m.shape[0], p + Q.size, 2))
        Rall[:, :p, 0] = 1.0
        Rall[:, :p, 1] = d
        Rall[:, p:, 1] = 1.0
        gram = np.stack([m.sum(axis=1), (m * d * d).sum(axis=1) + J.sum()], axis=1)
        Wall = mall[:, :, None] * Rall / gram[:, None, :]
        base = _projected(S, mall, Rall, Wall)
        arms = np.concatenate([self.arms, (self.arms[Q] > 0).astype(float)])
        A = np.sqrt(mall)[:, :, None] * (arms - Rall @ (_transposed(Wall) @ arms))
        H = _plus_low_rank(base, A, kap, _transposed(A))
        return np.linalg.eigvalsh(H)[:, ::-1][:, : self.n_modes]

    def eigenvalues(self, flex, kap, m, R, W):
        """The largest eigenvalues 1/omega^2 of H for each sample."""
        if flex is not None or m.shape[0] > 1:
            sigma = (
                self.sigma0
                if flex is None
                else self.sigma_flex(
                    flex[2] - self.x * flex[1], self.x * flex[0] - flex[1]
                )
            )
            base = _projected(sigma, m, R, W)
        else:  # the nominal masses and flexure: formed once for the study
            if self.H0 is None:
                self.H0 = _projected(self.sigma0, m, R, W)
            base = self.H0
        A = np.sqrt(m)[:, :, None] * (self.arms - R @ (_transposed(W) @ self.arms))
        H = _plus_low_rank(base, A, kap, _transposed(A))
        return np.linalg.eigvalsh(H)[:, ::-1][:, : self.n_modes]

    def stability(self, start, n, flex, kap, m, M, x_cg, R, W, cna_s0, q):
        aero, x = self.aero, self.x
        p = x.size
        # one C_N_alpha S for the chunk when every sample has the same C_0
        c0 = cna_s0[:1] if (cna_s0 == cna_s0[0]).all() else cna_s0
        c = np.empty((c0.size, p))
        c[:] = aero.vehicle.cna_s
        c[:, 0] = c0
        total = c.sum(axis=1)
        x_cp = (c @ x) / total
        arm = x_cg - x_cp
        with np.errstate(invalid="ignore"):
            bad = ~(total > TOTAL_LIFT_TOL * np.abs(c).sum(axis=1))
            bad = bad | ~(np.abs(arm) > NEUTRAL_TOL * x[-1])
        if bad.any():
            s = int(np.flatnonzero(bad)[0])
            try:  # the single call's message
                aero.check_not_neutral(aero.coefficients(cna_s0[s]))
            except ValueError as e:
                raise type(e)(f"sample {start + s}: {e}") from None
            raise ValueError(f"sample {start + s}: C_N_alpha S is unusable")
        # flexure rho[S, :] (1 or n, nS, p); the joints add aft diag(kappa) arms^T
        rows = self.rows0 if flex is None else self.rho_flex(flex[0], flex[1])

        def each(a):  # a per-chunk result, one value per sample
            return np.broadcast_to(a, (n,))

        out = {"cna_s0_m2": cna_s0.copy()}
        out["q_Pa"] = np.full(n, np.nan) if q is None else q
        out["q_div_Pa"] = each(
            self.q_div(start, n, rows, kap, c, m / M[:, None], x_cg, arm)
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            qd = out["q_div_Pa"]
            index = np.where(np.isnan(qd), 0.0, out["q_Pa"] / qd)
        out["q_over_q_div"] = np.where(np.isnan(out["q_Pa"]), np.nan, index)
        out["static_margin_rigid_m"] = each(arm)
        if q is None:
            out["static_margin_flexible_m"] = np.full(n, np.nan)
        else:
            xm = self.margin(start, rows, kap, c, q, x_cg, R, W)
            out["static_margin_flexible_m"] = np.where(q == 0, arm, xm)
        out["x_cp_m"] = each(x_cp + aero.vehicle.x[0])
        out["statically_stable"] = each(arm > 0)
        return out

    def q_div(self, start, n, rows, kap, c, mM, x_cg, arm):
        """Largest positive real eigenvalue of diag(C_S) (rho E)_SS, stacked.

        Over S1 (the lifting stations but the clamp), with f1 = m / M,
        f2 = C / Cbar and the joint part of rho = aft diag(kappa) arms^T:

            (rho E)_SS = rho_SS + (rho f1) w1^T + (rho f2) w2^T
                       = base + aft diag(kappa) [arms_S^T + (arms^T f) w^T].
        """
        S1 = self.S[1:]
        if S1.size == 0 or not c[:, S1].any():
            return np.full(1, np.nan)
        x = self.x
        a = arm[:, None]
        w1 = (x_cg[:, None] - a - x[S1]) / a  # (x_cp - x) / (x_cg - x_cp)
        w2 = (x[S1] - x_cg[:, None]) / a
        w = np.stack([w1, w2], axis=1)  # (.., 2, nS1)
        cn = c / c.sum(axis=1)[:, None]
        cn[:, 0] = 0.0
        f = np.stack(np.broadcast_arrays(mM, cn), axis=-1)  # (.., p, 2)
        cS = c[:, S1, None]
        base = rows[:, 1:, S1] + (rows[:, 1:] @ f) @ w
        base *= cS
        right = self.arms[S1].T + (self.arms.T @ f) @ w
        K = _plus_low_rank(base, cS * self.aft[1:], kap, right)
        try:
            lam = np.linalg.eigvals(K)  # refuses infs and NaNs
        except np.linalg.LinAlgError:
            raise ValueError(
                f"{self.vehicle.name}: the divergence matrices are not finite "
                "(q C_N_alpha S or the influence coefficients overflow)"
            ) from None
        qd = smallest_positive_roots(lam)
        # the single call's round-off estimate (lvlib.stability.roots)
        with np.errstate(invalid="ignore"):
            est = roundoff(1.0) * qd * np.abs(K).sum(axis=-1).max(axis=-1)
        self._rough(start, n, est)
        return qd

    def _rough(self, start, n, est):
        """Record the samples whose round-off estimate exceeds STABILITY_RTOL
        (``est`` per sample, or one for the chunk)."""
        over = np.broadcast_to(np.nan_to_num(est) > STABILITY_RTOL, (n,))
        if over.any():
            self.rough += (start + np.flatnonzero(over)).tolist()
            self.rough_est = max(self.rough_est, float(np.nanmax(est)))

    def margin(self, start, rows, kap, c, q, x_cg, R, W):
        """Flexible margins from (I - q diag(C_S) G) g_S = -C_S with
        G = rho_SS - (rho W)_S R_S^T (lvlib.stability.classical), rows equilibrated,
        stacked inverses; G = G_flexure + aft diag(kappa) [arms_S^T -
        (arms^T W) R_S^T].  The rows are scaled to unit absolute sum, so
        that ||K||_inf = 1 and 1 / ||K^-1||_inf is the reciprocal condition
        number (in the infinity norm; the single call estimates it in the
        1-norm, which differs by at most a factor nS)."""
        S = self.S
        R_S = _transposed(R[:, S])  # (.., 2, nS)
        cS = c[:, S, None]
        base = -cS * (rows[..., S] - (rows @ W) @ R_S)
        right = self.arms[S].T - (self.arms.T @ W) @ R_S
        K = _plus_low_rank(base, -cS * self.aft, kap, right)
        K = K * q[:, None, None]  # (N, nS, nS) also when K is shared by the chunk
        i = np.arange(S.size)
        K[:, i, i] += 1.0
        cS = cS[..., 0]
        ones = np.ones(S.size)  # row sums as products: sum(axis=2) is 3 x slower
        with np.errstate(all="ignore"):
            scale = 1.0 / (np.abs(K) @ ones)
            ok = (np.isfinite(scale) & (scale > 0)).all(axis=1)  # K finite
            K *= scale[:, :, None]
            if not ok.all():
                K[~ok] = np.eye(S.size)
            try:
                Kinv = np.linalg.inv(K)
            except np.linalg.LinAlgError:  # a singular sample: one at a time
                Kinv = np.stack([_inv_or_nan(k) for k in K])
            rcond = 1.0 / (np.abs(Kinv) @ ones).max(axis=1)
            g = (Kinv @ (-scale * cS)[:, :, None])[:, :, 0]
            xm = x_cg - (g @ self.x[S]) / g.sum(axis=1)
        bad = ~ok | ~(rcond > RCOND_MIN) | ~np.isfinite(xm)
        if bad.any():
            self.bad_margin += (start + np.flatnonzero(bad)).tolist()
            xm[bad] = np.nan
        # || q C G ||_inf: the row sums less the identity's (the single call's)
        with np.errstate(all="ignore"):
            est = roundoff(1.0) * np.where(bad, 0.0, (1.0 / scale).max(axis=1) - 1.0)
        self._rough(start, xm.size, est)
        return xm

    def report(self):
        for what, bad in (
            ("frequencies (the flexibility is not positive definite)", self.bad_modes),
            (
                "flexible margins (singular, ill-conditioned or overflowing margin "
                "system)",
                self.bad_margin,
            ),
        ):
            if bad:
                warnings.warn(
                    f"{self.vehicle.name}: {len(bad)} samples have NaN {what}; "
                    f"first: {bad[:5]}",
                    AccuracyWarning,
                    stacklevel=3,
                )
        if self.rough:
            rough = sorted(set(self.rough))
            warnings.warn(
                f"{self.vehicle.name}: {len(rough)} samples have q_div or flexible "
                f"margins computed to about {self.rough_est:.0e} relative only "
                "(round-off: variants very stiff against their lift; estimates "
                f"above {roundoff(ROUNDOFF_MEASURED):.0e} are beyond where lvlib's "
                f"law was checked); first: {rough[:5]}",
                AccuracyWarning,
                stacklevel=3,
            )


def _projected(sigma, m, R, W):
    """D Pi sigma Pi^T D (D = diag(m)^1/2, Pi = I - R W^T), stacked: sigma
    plus the rank-4 terms R b^T + b R^T with b = R C / 2 - sigma W and
    C = W^T sigma W."""
    Bm = sigma @ W
    b = 0.5 * R @ (_transposed(W) @ Bm) - Bm
    H = sigma + R @ _transposed(b)
    H += b @ _transposed(R)
    sq = np.sqrt(m)
    H *= sq[:, :, None]
    H *= sq[:, None, :]
    return H


def _plus_low_rank(base, left, kap, right):
    """base + left diag(kappa) right for each sample.

    base (.., r, k), left (.., r, J), kap (.., J), right (.., J, k): leading
    axes of length N or 1 (shared).  With a shared ``right`` all samples go
    through one matrix product (a stacked one calls BLAS once per sample).
    """
    lk = left * kap[:, None, :]
    if right.shape[0] == 1:
        n, r, J = lk.shape
        out = (lk.reshape(n * r, J) @ right[0]).reshape(n, r, right.shape[2])
    else:
        out = lk @ right
    if out.shape[0] < base.shape[0]:
        return base + out
    out += base
    return out


def _transposed(a: np.ndarray) -> np.ndarray:
    """The last two axes swapped, contiguous: stacked matmul on a transposed
    view falls back from BLAS to a loop several times slower."""
    return np.ascontiguousarray(np.swapaxes(a, -1, -2))


def _inv_or_nan(k: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.inv(k)
    except np.linalg.LinAlgError:
        return np.full_like(k, np.nan)


_SWEEP_COLUMNS = [
    "cna_s0_m2",
    "q_div_Pa",
    "q_over_q_div",
    "static_margin_rigid_m",
    "static_margin_flexible_m",
    "x_cp_m",
    "statically_stable",
]


def sweep_cna_s0(
    vehicle: Vehicle, cna_s0_values: ArrayLike, q: float | None = None
) -> pd.DataFrame:
    """Divergence and static margins over a range of tail-panel coefficients.

    This is the computation behind the paper's Figures 8 and 9.  The influence
    coefficients are computed once for the whole sweep; for a vehicle of
    paper size all C_0 are solved at once by :func:`batch_study`
    (a C_0 whose flexible margin cannot be trusted gets NaN there, with a
    warning), for a fine discretisation one at a time, matrix-free.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle; needs C_N_alpha S per station.
    cna_s0_values : array_like
        Values of C_0 [m^2/rad].
    q : float, optional
        Flight dynamic pressure [Pa]; defaults to the vehicle's.  Without one,
        the stability index and the flexible margin are NaN.

    Returns
    -------
    pandas.DataFrame
        One row per C_0 with columns ``cna_s0_m2``, ``q_div_Pa`` (NaN when the
        vehicle does not diverge), ``q_over_q_div`` (0 when it does not
        diverge), ``static_margin_rigid_m``, ``static_margin_flexible_m``,
        ``x_cp_m``, ``statically_stable`` (rigid margin > 0; where it is
        False the stability index says nothing about safety).
    """
    require_lumped(vehicle, "sweep_cna_s0 (station 0's C_N_alpha S)")
    # both paths take the shear stiffness; rotary inertia does not enter
    aero = ClassicalTrim(vehicle)
    q = check_q(vehicle.dynamic_pressure if q is None else q)
    values = np.asarray(cna_s0_values, dtype=float).reshape(-1)
    p = vehicle.n_stations
    if values.size == 0:
        return pd.DataFrame({k: [] for k in _SWEEP_COLUMNS})
    if dense_path(aero.S.size) and 8 * 3 * aero.S.size * p < 2**20:
        # small vehicle: all C_0 at once, stacked
        for c0 in values:
            if not np.isfinite(c0):
                raise ValueError(f"cna_s0 must be a finite number (got {c0!r})")
        qs = None if q is None else np.full(values.size, q)
        df = batch_study(vehicle, cna_s0=values, q=qs, n_modes=0, stability=True)
        if q is None:
            df["q_over_q_div"] = np.nan
        return df[_SWEEP_COLUMNS].reset_index(drop=True)
    x0 = vehicle.x[0]
    rows = []
    for c0 in values:
        c = aero.coefficients(c0)
        qd = aero.q_div(c)
        x_cp = aero.x_cp(c)
        if q is None:
            index, flex = np.nan, np.nan
        else:
            index = 0.0 if qd is None else q / qd
            flex = aero.flexible_margin(c, q)
        rig = aero.x_cg - x_cp
        rows.append(
            (c0, np.nan if qd is None else qd, index, rig, flex, x_cp + x0, rig > 0)
        )
    return pd.DataFrame(rows, columns=_SWEEP_COLUMNS)


def _segment_integrals(vehicle: Vehicle) -> np.ndarray:
    """(3, n_segments, p): eta, mu, beta contributed by each stiffness segment.

    The integrals of 1/EI are sums over segments, each scaling as 1/factor;
    each segment's share is taken from the exact integrals of the vehicle
    with every other segment made 1e100 times stiffer (a contribution of
    1e-100 relative: nothing is subtracted, so nothing cancels).
    """
    n = stiffness_segments(vehicle)
    out = np.empty((3, n, vehicle.n_stations))
    for i in range(n):
        f = np.full(n, 1e100)
        f[i] = 1.0
        out[:, i] = stiffness_integrals(scale_stiffness(vehicle, f))
    return out
