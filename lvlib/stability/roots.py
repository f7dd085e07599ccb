r"""The real roots of a trim pencil: one driver for every static stability root.

Every root lvlib's static problems ask for (the divergence dynamic pressure,
the lift multiplier at divergence, the critical thrust and tail force) is a
real root t of :math:`\det(A + t B) = 0`, where B is nonzero only on the r
rows that depend on the parameter.  The roots are :math:`t = 1/\mu` for the
nonzero eigenvalues :math:`\mu` of the r x r condensed operator
:math:`-B_R A^{-1} P_R^T`.  Two constructions of that operator exist, and
they are one problem:

* :meth:`lvlib.stability.classical.ClassicalTrim.condensed`: the classical
  trim problem (lift, normal inertia, bending, joints, shear) in closed form,
  :math:`\mathrm{diag}(C_S) (\rho E)_{SS}` on the lifting stations, where A is
  the identity bordered by the two equilibrium rows and columns and its
  inverse is the rank-two correction E;
* :func:`lvlib.stability.flight.condensed`: any combination of
  LAR-12004's powered-flight terms, with one sparse LU of A (the beam's
  recurrences, the string stiffness of the axial loads, the closure).

With every powered-flight term off the two are the same matrix up to a
similarity (tested to 1e-9 at p = 32 to 8,000); the closed form is used there
because it costs a tenth as much (``docs/architecture.md``).  This module
takes either and finds the root: up to :data:`DENSE_MAX` rows from LAPACK's
eigenvalues of the formed matrix (from :data:`ARNOLDI_FIRST` rows only when
ARPACK's eigenvalues of largest magnitude, asked first, hold no wanted root),
beyond from ARPACK, asking for more eigenvalues of largest magnitude until
the wanted root is among them or the rest cannot matter.  Which eigenvalue
counts as real and which as zero is decided once, by
:data:`lvlib._numerics.REAL_TOL` and :data:`lvlib._numerics.ZERO_TOL`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse.linalg
from scipy.linalg.lapack import dgeev

from .._numerics import (
    ARNOLDI_K,
    ARNOLDI_K_MAX,
    ARNOLDI_SHIFT_K_MAX,
    ARNOLDI_SHIFT_MAXITER,
    ARNOLDI_SHIFT_PROBE,
    ZERO_TOL,
    is_real,
    roundoff,
)
from ..accuracy import STABILITY_RTOL
from ..errors import AccuracyWarning

__all__ = [
    "ARNOLDI_FIRST",
    "ARNOLDI_SHIFT_FIRST",
    "DENSE_MAX",
    "DIVERGENCE_BEYOND",
    "Condensed",
    "Root",
    "below",
    "dense_path",
    "find_root",
    "real_nonzero",
    "shifted_probe",
    "smallest_positive",
    "smallest_positive_roots",
]

#: Up to this many rows the condensed operator is formed and its eigenvalues
#: come from LAPACK; beyond, from ARPACK (at least 40 rows go to LAPACK:
#: ARPACK needs room for its Krylov basis).
DENSE_MAX = 300

#: From this many rows up to DENSE_MAX, ARPACK's eigenvalues of largest
#: magnitude are asked first, and LAPACK's every eigenvalue only when they
#: hold no wanted root: the wanted root, chosen by the smallest |t| its rule
#: admits, is the same, and so is the searched bound (both from the largest
#: |mu|), at a fraction of the cost (the dense eigenvalues cost O(r^3) and
#: the sparse pencil's formed matrix r solves; on the NASA deck's meshes,
#: ARPACK first and LAPACK cross at about 60 rows for the sparse pencil and
#: 90 for the classical closed form: benchmarks/README.md).  Where no
#: wanted root is among them, LAPACK decides as it did below this size.
ARNOLDI_FIRST = 100

#: From this many rows up to DENSE_MAX, a shift-inverted operator asks
#: ARPACK's probe first (:func:`shifted_probe`: 4 eigenvalues, a basis of 12),
#: and LAPACK's every eigenvalue only when the probe does not certify the
#: root: on the NASA deck's meshes the probe costs 0.35-0.4 ms from 30 to 100
#: rows and LAPACK 0.38 ms at 59 rows, 1.6 ms at 98 (the roots nearest the
#: shift are few and converge fast; the unshifted search's 8 eigenvalues of
#: largest magnitude take more solves, hence its ARNOLDI_FIRST).
ARNOLDI_SHIFT_FIRST = 60


#: What an unsettled divergence search cannot exclude (:attr:`Condensed.beyond`).
DIVERGENCE_BEYOND = "a divergence at q above {:.4g} Pa"


def dense_path(n: int) -> bool:
    """True when an operator of n rows is formed and solved by LAPACK."""
    return n <= max(DENSE_MAX, 40)


@dataclass(frozen=True)
class Condensed:
    """The r x r operator -B_R A^{-1} P_R^T of a pencil A + t B.

    Attributes
    ----------
    size : int
        r, the number of parameter-dependent rows.
    matrix : callable or None
        Returns the formed r x r matrix (used when :func:`dense_path` holds).
    matvec : callable or None
        y -> the operator applied to y (ARPACK's: beyond :func:`dense_path`,
        and first from :data:`ARNOLDI_FIRST` rows).
    what : str
        What the operator is, for a warning (e.g. "the divergence operator of
        ram3").
    beyond : str
        What a warning says cannot be excluded, formatted with the bound
        (e.g. "a divergence at q above {:.4g} Pa").
    norm : callable or None
        Returns ||K||_inf (or an estimate) in the problem's own scaling, for
        the round-off estimate of a root; None: the spectral radius is used
        (an equilibrated operator's norm says nothing of its round-off).  With
        a shift, the norm of the unshifted operator.
    shift : float
        sigma: the operator is the shift-inverted -B_R (A + sigma B)^{-1}
        P_R^T, whose eigenvalues are mu = 1/(t - sigma) (t = sigma + 1/mu);
        0 (the default) is the operator above.
    unshifted : callable or None
        With a shift, returns the unshifted operator, on which
        :func:`find_root` starts over when the shifted search cannot certify
        the wanted root (None: it warns instead).
    """

    size: int
    matrix: Callable[[], np.ndarray] | None = None
    matvec: Callable[[np.ndarray], np.ndarray] | None = None
    what: str = "a trim pencil"
    beyond: str = "a root of magnitude above {:.4g}"
    norm: Callable[[], float] | None = None
    shift: float = 0.0
    unshifted: Callable[[], Condensed] | None = None


class Root(NamedTuple):
    """A root of a pencil, or None, and the |t| up to which every root was
    examined (beyond it, roots are taken as at infinity: eigenvalues mu at or
    below ZERO_TOL of the largest, or not computed by ARPACK)."""

    value: float | None
    searched: float


def real_nonzero(mu: np.ndarray, scale: np.ndarray | float) -> np.ndarray:
    """Which eigenvalues mu count as real and nonzero: |Im mu| <= REAL_TOL
    |mu| and |mu| > ZERO_TOL ``scale`` (the largest magnitude); stacked
    along the last axis when ``scale`` has a trailing axis of one."""
    return is_real(mu) & (np.abs(mu) > ZERO_TOL * scale)


def smallest_positive(t: np.ndarray) -> int | None:
    """``select`` for the smallest positive root (a divergence dynamic
    pressure)."""
    pos = np.flatnonzero(t > 0)
    return None if pos.size == 0 else int(pos[np.argmin(t[pos])])


def below(limit: float):
    """``select`` for the smallest positive root not above ``limit``."""

    def select(t):
        pos = np.flatnonzero((t > 0) & (t <= limit))
        return None if pos.size == 0 else int(pos[np.argmin(t[pos])])

    return select


def smallest_positive_roots(mu: np.ndarray) -> np.ndarray:
    """The smallest positive root 1/mu of each row of stacked eigenvalues
    ``mu`` (..., r) under the rule of :func:`real_nonzero`; NaN where none
    (``batch_study``'s vectorised form of :func:`find_root` with
    :func:`smallest_positive`)."""
    scale = np.abs(mu).max(axis=-1, keepdims=True)
    ok = real_nonzero(mu, scale) & (mu.real > 0) & (scale > 0)
    top = np.where(ok, mu.real, -np.inf).max(axis=-1)
    with np.errstate(divide="ignore"):
        return np.where(np.isfinite(top), 1.0 / top, np.nan)


def _pick(mu: np.ndarray, select, scale: float) -> int | None:
    """Index into mu of the root ``select`` chooses among the real, nonzero mu."""
    if scale == 0:
        return None
    keep = np.flatnonzero(real_nonzero(mu, scale))
    if keep.size == 0:
        return None
    i = select(1.0 / mu[keep].real)
    return None if i is None else int(keep[i])


def find_root(
    op: Condensed,
    select=smallest_positive,
    limit: float = math.inf,
    warn: bool = True,
    stacklevel: int = 3,
) -> Root:
    """The real finite root t of det(A + t B) = 0 chosen by ``select``.

    Parameters
    ----------
    op : Condensed
        The condensed operator -B_R A^{-1} P_R^T (its eigenvalues are 1/t).
    select : callable
        Maps an array of real roots to the index of the wanted one, or None;
        it must choose by the smallest |t| among the candidates its rule
        admits, so that the eigenvalues of largest |mu| decide.
    limit : float
        Roots with |t| above it are not wanted (and need not be searched).
    warn : bool
        When ARPACK stops short of settling the question, give an
        AccuracyWarning (for a caller whose result does not report
        ``searched``).
    stacklevel : int
        Of that warning.

    Returns
    -------
    Root
        The root (None if none) and the |t| up to which every root was
        examined.  Both LAPACK's and ARPACK's eigenvalues are backward
        stable for the operator.

    Notes
    -----
    A shifted operator (``op.shift`` = sigma, eigenvalues 1/(t - sigma)) is
    searched by :func:`_find_shifted`: only the roots with |t| <= R - sigma
    are chosen from (R: the radius about sigma within which every root was
    computed), starting with the probe ARNOLDI_SHIFT_PROBE, and over on
    ``op.unshifted()`` when that does not certify the wanted root.
    """
    r = op.size
    if r == 0:
        return Root(None, limit)
    if op.shift != 0:
        return _find_shifted(op, select, limit, warn, stacklevel + 1)
    if dense_path(r):
        if r >= ARNOLDI_FIRST and op.matvec is not None:
            found = _arnoldi_first(op, select, limit, stacklevel + 1)
            if found is not None:
                return found
        mu = _dense_eigenvalues(op)
        scale = float(np.abs(mu).max(initial=0.0))
        bound = math.inf if scale == 0 else 1.0 / (ZERO_TOL * scale)
        bound = min(bound, limit)
        pick = _pick(mu, select, scale)
        if pick is None:
            return Root(None, bound)
        return _found(op, mu[pick], scale, bound, stacklevel)

    k = ARNOLDI_K
    while True:
        kk = min(k, r - 2)
        mu = _arnoldi(op, kk)
        mag = np.abs(mu)
        scale = float(mag.max())
        if scale == 0:
            return Root(None, limit)
        bound = min(1.0 / (ZERO_TOL * scale), limit)
        pick = _pick(mu, select, scale)
        if pick is not None:
            return _found(op, mu[pick], scale, bound, stacklevel)
        # the kk of largest magnitude hold no wanted root: none outside them
        # is wanted when the smallest of them is already "zero" or beyond
        # the limit
        if mag.min() <= max(ZERO_TOL * scale, 1.0 / limit):
            return Root(None, bound)
        if k >= ARNOLDI_K_MAX or kk >= r - 2:
            if warn:
                _warn_unsettled(op, kk, mag, 1 / mag.min(), stacklevel)
            return Root(None, 1.0 / mag.min())
        k *= 2


def _arnoldi_first(op: Condensed, select, limit: float, stacklevel: int):
    """The wanted root from ARPACK's ARNOLDI_K eigenvalues of largest
    magnitude, when they hold it (then every root of smaller |t| is among
    them, and the searched bound is the dense one: both come from the
    largest |mu|); None when they do not or ARPACK does not converge (LAPACK
    then decides)."""
    try:
        mu = _arnoldi(op, min(ARNOLDI_K, op.size - 2))
    except scipy.sparse.linalg.ArpackError:  # (no convergence too)
        return None
    scale = float(np.abs(mu).max(initial=0.0))
    pick = _pick(mu, select, scale)
    if pick is None:
        return None
    bound = min(1.0 / (ZERO_TOL * scale), limit)
    return _found(op, mu[pick], scale, bound, stacklevel)


def _dense_eigenvalues(op: Condensed) -> np.ndarray:
    """Every eigenvalue of the formed operator (LAPACK)."""
    K = np.array(op.matrix(), dtype=float, order="F")
    if not np.isfinite(K).all():
        raise OverflowError(f"{op.what} is not finite")
    # LAPACK directly: numpy.linalg.eigvals costs 4 x dgeev at this size
    re, im, _, _, info = dgeev(K, compute_vl=0, compute_vr=0, overwrite_a=1)
    if info != 0:
        raise np.linalg.LinAlgError(
            f"the eigenvalues of {op.what} did not converge (LAPACK dgeev "
            f"info = {info})"
        )
    return re + 1j * im


def _arnoldi(
    op: Condensed, kk: int, ncv: int = 20, maxiter: int | None = None
) -> np.ndarray:
    """ARPACK's kk eigenvalues of largest magnitude of the operator (a Krylov
    basis of max(2 kk + 1, ``ncv``) vectors: for the search's k = 8, fewer
    than 20 take more solves at p = 96,876, benchmarks/README.md), in at
    most ``maxiter`` restarts (ArpackNoConvergence beyond).

    The start vector is all ones (reproducible results); where ARPACK
    stops on it with an error of its own (a uniform load on a vehicle of
    equal masses is balanced by its rigid-body acceleration, so the operator
    maps it to 0: "ARPACK error -9, starting vector is zero"), it starts
    again from a fixed pseudo-random vector, and a second failure is the
    caller's ArpackError."""
    r = op.size

    def matvec(y):
        return op.matvec(np.asarray(y).reshape(-1))

    lin = scipy.sparse.linalg.LinearOperator((r, r), matvec=matvec, dtype=float)
    starts = (np.ones(r), np.random.default_rng(1729).uniform(0.5, 1.5, r))
    for i, v0 in enumerate(starts):
        try:
            return scipy.sparse.linalg.eigs(
                lin,
                k=kk,
                which="LM",
                v0=v0,
                ncv=min(r, max(2 * kk + 1, ncv)),
                maxiter=maxiter,
                return_eigenvectors=False,
            )
        except scipy.sparse.linalg.ArpackNoConvergence:
            raise
        except scipy.sparse.linalg.ArpackError:
            if i == len(starts) - 1:
                raise
    raise AssertionError("unreachable")


def _warn_unsettled(op: Condensed, kk: int, mag: np.ndarray, bound: float, stacklevel):
    warnings.warn(
        f"no wanted real root among the {kk} eigenvalues of largest "
        f"magnitude of {op.what} (the smallest {mag.min() / mag.max():.1e} "
        f"of the largest); reported as none, but "
        f"{op.beyond.format(bound)} cannot be excluded",
        AccuracyWarning,
        stacklevel=stacklevel + 1,
    )


def _find_shifted(
    op: Condensed, select, limit: float, warn: bool, stacklevel: int
) -> Root:
    """:func:`find_root` on a shift-inverted operator (``op.shift`` = sigma).

    Its eigenvalues are mu = 1/(t - sigma): those of largest |mu| are the
    roots nearest sigma.  When they are every root within R of sigma (R =
    1/min |mu| of ARPACK's kk; for LAPACK's, or when that smallest is "zero",
    1/(ZERO_TOL max |mu|)), the disk of radius R about sigma holds the real
    interval |t| <= R - sigma, so every root with |t| <= R - sigma is among
    them: that is the ``searched`` bound, and ``select`` (which chooses by the
    smallest |t| its rule admits) is applied to the roots inside it only.
    A root outside it is not certified (a smaller one may not have been
    computed).  The first ARPACK call is the probe ARNOLDI_SHIFT_PROBE (k,
    basis, restarts); unconverged or not certifying, it goes on with k =
    ARNOLDI_K, doubled up to ARNOLDI_SHIFT_K_MAX, then the search starts
    over on ``op.unshifted()`` (without one, an AccuracyWarning as for an
    unsettled unshifted search); so does a call after the probe that has
    not converged within ARNOLDI_SHIFT_MAXITER restarts.  Up to DENSE_MAX
    rows LAPACK's every eigenvalue decides, from ARNOLDI_SHIFT_FIRST rows
    only when the probe (:func:`shifted_probe`) has not certified the root.
    """
    r = op.size
    dense = dense_path(r)
    if dense and r >= ARNOLDI_SHIFT_FIRST and op.matvec is not None:
        found, far = _probe(op, select, limit, stacklevel + 1)
        if far and op.unshifted is not None:
            return find_root(op.unshifted(), select, limit, warn, stacklevel + 1)
        if found is not None:
            return found
    k = ARNOLDI_SHIFT_PROBE[0]
    while True:
        kk = r if dense else min(k, r - 2)
        if dense:
            mu = _dense_eigenvalues(op)
        elif k < ARNOLDI_K:  # the probe: a small basis, few restarts
            try:
                mu = _arnoldi(op, kk, *ARNOLDI_SHIFT_PROBE[1:])
            except scipy.sparse.linalg.ArpackError:  # (no convergence too)
                k = ARNOLDI_K
                continue
        else:
            try:
                mu = _arnoldi(op, kk, maxiter=ARNOLDI_SHIFT_MAXITER)
            except scipy.sparse.linalg.ArpackError:  # (no convergence too)
                if op.unshifted is None:
                    raise
                return find_root(op.unshifted(), select, limit, warn, stacklevel + 1)
        mag = np.abs(mu)
        scale = float(mag.max(initial=0.0))
        if scale == 0:  # det(A + t B) does not vanish at any finite t
            return Root(None, limit)
        found, reach, rest, far = _certified(
            op, mu, dense, select, limit, stacklevel + 1
        )
        if far and op.unshifted is not None:
            return find_root(op.unshifted(), select, limit, warn, stacklevel + 1)
        if found is not None:
            return found
        if reach >= limit:
            return Root(None, limit)
        if rest or k >= ARNOLDI_SHIFT_K_MAX or kk >= r - 2:
            if op.unshifted is not None:
                return find_root(op.unshifted(), select, limit, warn, stacklevel + 1)
            searched = max(reach, 0.0)
            if warn:
                _warn_unsettled(op, kk, mag, searched, stacklevel)
            return Root(None, searched)
        k *= 2


def shifted_probe(
    op: Condensed, select, limit: float = math.inf, stacklevel: int = 3
) -> Root | None:
    """The wanted root of a shift-inverted operator (``op.shift`` = sigma)
    from ARPACK's probe alone (ARNOLDI_SHIFT_PROBE: 4 eigenvalues of largest
    |mu|, a basis of 12, at most 2 restarts), where they certify it; None
    where they do not, or ARPACK has not converged.

    Certified (:func:`_find_shifted`): every root within R = 1/min |mu| of
    sigma was computed, so every root with |t| <= R - sigma, and the root is
    the one ``select`` chooses among those; ``searched`` is min(R - sigma,
    ``limit``).  A few solves instead of LAPACK's O(r^3) on the formed
    operator (:func:`find_root` asks it first from ARNOLDI_SHIFT_FIRST rows,
    as the unshifted search asks ARPACK first from ARNOLDI_FIRST).  None too
    where the root is so far below the shift that t = sigma + 1/mu loses
    more than STABILITY_RTOL to cancellation (:func:`_certified`).
    """
    found, far = _probe(op, select, limit, stacklevel + 1)
    return None if far else found


def _probe(op: Condensed, select, limit: float, stacklevel: int):
    """:func:`shifted_probe`'s root (or None) and whether it is too far
    from the shift (:func:`_certified`)."""
    r = op.size
    if op.shift == 0 or op.matvec is None or r < 8:
        return None, False
    try:
        mu = _arnoldi(op, min(ARNOLDI_SHIFT_PROBE[0], r - 2), *ARNOLDI_SHIFT_PROBE[1:])
    except scipy.sparse.linalg.ArpackError:  # (no convergence too)
        return None, False
    if float(np.abs(mu).max(initial=0.0)) == 0:
        return None, False
    found, _, _, far = _certified(
        op, mu, False, select, limit, stacklevel + 1, keep_far=False
    )
    return found, far


def _certified(
    op: Condensed,
    mu,
    exhaustive: bool,
    select,
    limit: float,
    stacklevel,
    keep_far: bool = True,
):
    """The root ``select`` chooses among the computed roots t = sigma + 1/mu
    that lie within the certified reach (None if none), the reach R - sigma,
    whether every other root is as far (``exhaustive``: LAPACK's every
    eigenvalue; or one of ARPACK's is "zero"), and whether the root is too
    far from the shift for its digits (``far``).

    An eigenvalue mu carries round-off of about eps max |mu| (absolute:
    the operator's largest eigenvalue sets it, for LAPACK's and ARPACK's
    alike), so t = sigma + 1/mu carries eps max |mu| (t - sigma)^2, that is
    a relative growth max |mu| (t - sigma)^2 / |t|.  It is large where the
    root is far below the shift (at least |t - sigma| / |t|: a flight q 1e8
    times RAM III's q_div took its q_div 2.3e-3 off, silently) or where
    another root lies much nearer the shift than the wanted one (a flight
    thrust 9 times a random vehicle's critical thrust, near q_div: the
    critical thrust 2.4e-5 off, review finding).  ``far`` when that growth,
    by the law of :func:`_numerics.roundoff`, exceeds STABILITY_RTOL: the
    caller then searches unshifted, where the root is computed to its own
    round-off; without that search (and with ``keep_far``) the root is
    returned with the warning of :func:`_found_root`.  The root nearest 0,
    on which the rule for "zero" below rests, is held to the same law."""
    sigma = float(op.shift)
    mag = np.abs(mu)
    scale = float(mag.max())
    zero = mag <= ZERO_TOL * scale  # roots taken as at infinity
    rest = exhaustive or bool(zero.any())  # every other root is as far
    radius = 1.0 / (ZERO_TOL * scale) if rest else 1.0 / float(mag.min())
    reach = radius - sigma
    with np.errstate(divide="ignore", invalid="ignore"):
        t = sigma + 1.0 / mu
    inside = ~zero & is_real(t) & (np.abs(t) <= reach)
    keep = np.flatnonzero(inside)
    i = select(t[keep].real) if keep.size else None
    if i is None:
        return None, reach, rest, False
    pick = int(keep[i])
    value = float(t[pick].real)
    # the unshifted search's rule for "zero": 1/|t| at or below ZERO_TOL of
    # the largest 1/|t|, that of the root nearest 0, which is among those
    # computed (|t| is at most the chosen root's): such a root is at infinity
    # for it, and none is chosen (a vehicle at the edge of neutral stability)
    finite = t[~zero]
    near = finite[np.argmin(np.abs(finite))]
    nearest = float(abs(near))

    def growth_of(z) -> float:
        return scale * abs(z - sigma) ** 2 / abs(z) if z != 0 else math.inf

    growth = growth_of(value)
    if abs(value) * ZERO_TOL > nearest:
        if roundoff(growth_of(near)) > STABILITY_RTOL:  # is "nearest" round-off?
            growth = math.inf  # (review finding: a 1e-12 root computed as
            # -6.8e-13 had the root at 1 dropped as "at infinity", silently)
        else:
            return Root(None, min(nearest / ZERO_TOL, limit)), reach, rest, False
    far = roundoff(growth) > STABILITY_RTOL
    if far and (op.unshifted is not None or not keep_far):
        return None, reach, rest, True
    found = np.abs(t[~zero])
    found = found[found > 0]
    rho = max(float((1.0 / found).max(initial=0.0)), 1.0 / reach if reach > 0 else 0.0)
    norm = rho if op.norm is None else max(float(op.norm()), rho)
    root = _found_root(op, value, norm, min(reach, limit), stacklevel, growth)
    return root, reach, rest, far


def _found(op: Condensed, mu: complex, scale: float, bound: float, stacklevel: int):
    """The root 1/mu, with an AccuracyWarning when round-off alone may move it
    by more than STABILITY_RTOL: a root far above the operator's own scale
    (|t| ||K|| >> 1: a vehicle very stiff against its lift) is computed to
    about ROUNDOFF_GROWTH eps ||K|| / |mu| relative (the law of
    :data:`lvlib._numerics.ROUNDOFF_GROWTH`; ||K|| from ``op.norm``, else the
    spectral radius ``scale``)."""
    norm = scale if op.norm is None else max(float(op.norm()), scale)
    _roundoff_warning(op, norm / abs(mu), stacklevel + 1)
    return Root(float(1.0 / mu.real), bound)


def _found_root(
    op: Condensed, t: float, norm: float, bound: float, stacklevel: int, shifted=1.0
):
    """The root t of a shifted search, with :func:`_found`'s warning; ``norm``
    bounds the unshifted operator's spectral radius (the largest 1/|t| of the
    computed roots, and 1/bound for the others); ``shifted`` is the growth
    of t's round-off from the shifted eigenvalue (:func:`_certified`)."""
    _roundoff_warning(op, max(norm * abs(t), shifted), stacklevel + 1)
    return Root(t, bound)


def _roundoff_warning(op: Condensed, growth: float, stacklevel: int) -> None:
    est = roundoff(growth)
    if est > STABILITY_RTOL:
        warnings.warn(
            f"{op.what}: round-off limits the root's relative accuracy to about "
            f"{est:.0e} (the root is {growth:.1e} times the scale of the "
            "operator: a vehicle very stiff against its lift)",
            AccuracyWarning,
            stacklevel=stacklevel + 1,
        )
