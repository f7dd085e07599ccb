"""Numerical decisions shared by the solvers, each made once.

Which eigenvalue counts as real and nonzero, when a total lift is zero or a
vehicle neutrally stable, when a linear system is too ill-conditioned to
trust.  The names are public inside the package (the module is private to it).

This module imports nothing from lvlib but :mod:`lvlib.errors`.
"""

from __future__ import annotations

import numpy as np

from .errors import VehicleDataError

__all__ = [
    "ARNOLDI_K",
    "ARNOLDI_K_MAX",
    "ARNOLDI_SHIFT_K_MAX",
    "ARNOLDI_SHIFT_MAXITER",
    "ARNOLDI_SHIFT_PROBE",
    "GMRES_ACCEPT",
    "GMRES_PASSES",
    "GMRES_RTOL",
    "NEUTRAL_TOL",
    "RCOND_MIN",
    "REAL_TOL",
    "ROUNDOFF_GROWTH",
    "ROUNDOFF_MEASURED",
    "TOTAL_LIFT_TOL",
    "TRIVIAL_MULTIPLIER_TOL",
    "ZERO_TOL",
    "check_lift",
    "check_q",
    "is_real",
    "roundoff",
]

#: An eigenvalue mu of a condensed trim operator (its roots are t = 1/mu;
#: :mod:`lvlib.stability.roots`, for the classical and the powered-flight
#: problems alike) counts as real when |Im mu| <= REAL_TOL |mu|, and as zero
#: (a root at infinity) when |mu| <= ZERO_TOL times the largest magnitude.
#: REAL_TOL is the looser of the values the classical (1e-9) and the
#: powered-flight (1e-8) solvers used before they shared one driver; ZERO_TOL
#: the classical one (the powered flight's was 1e-12): below it an eigenvalue
#: of a nonsymmetric matrix whose eigenvectors have condition 1e5 is
#: round-off, and a root 1e10 times the smallest one is no answer.  The same
#: REAL_TOL decides, through :func:`is_real`, whether omega^2 of a mode under
#: thrust and a frequency omega are real (the report and the trajectory used
#: 1e-9 on omega before).
REAL_TOL = 1e-8
ZERO_TOL = 1e-10
#: The round-off of the trim problems: q_div and the flexible margin at q
#: round to about ROUNDOFF_GROWTH eps q / q_s, with q / q_s the size of the
#: q-dependent part of the trim operator (q C rho), measured on random
#: vehicles against the full p x p formulation (tests/unit/test_fuzz_paths.py).
ROUNDOFF_GROWTH = 100.0
#: The size of q C rho up to which that law was checked (q up to 1e8 q_s and a
#: vehicle that barely diverges, q / q_s = 3e9); beyond it the round-off of
#: the flexible margin is not estimated (as q grows past every divergence the
#: margin tends to a finite limit, which the margin system, dominated by q C
#: rho, reaches to about eps cond(C rho) instead).
ROUNDOFF_MEASURED = 1e8
#: A lift multiplier |K1| at or below this is the trivial root K1 = 0 (no
#: aerodynamic load at all), not a divergence.
TRIVIAL_MULTIPLIER_TOL = 1e-8
#: |x_cg - x_cp| below this fraction of the length counts as neutral stability.
NEUTRAL_TOL = 1e-12
#: A total C_N_alpha S below this fraction of sum |C_r| counts as zero.
TOTAL_LIFT_TOL = 1e-9
#: The flexible margin is refused when the equilibrated margin system's
#: reciprocal condition number is below this (its error would exceed ~1e-6).
RCOND_MIN = 1e-10
#: Relative tolerance on the GMRES residual of the flexible-margin system, and
#: the largest true relative residual accepted from it.
GMRES_RTOL = 1e-13
GMRES_ACCEPT = 1e3 * GMRES_RTOL
#: ... in at most this many GMRES passes, each restarted from the last one's
#: solution (the classical matrix-free margin).
GMRES_PASSES = 3
#: Arnoldi (ARPACK) eigenvalues of largest magnitude: this many first, doubled
#: until the wanted one is among them or the rest cannot matter, at most
#: ARNOLDI_K_MAX.
ARNOLDI_K = 8
ARNOLDI_K_MAX = 64
#: A shift-inverted search (:func:`lvlib.stability.roots.find_root` with a
#: shift) that has not certified the wanted root with this many eigenvalues
#: starts over unshifted: the roots nearest the shift are not those nearest
#: 0, and more of them rarely reach back to 0 sooner than a new search does.
ARNOLDI_SHIFT_K_MAX = 2 * ARNOLDI_K
#: ... and it starts with a probe: (k, Krylov basis, restarts) = (4, 12, 2);
#: when ARPACK has not converged within them, or the roots found do not
#: certify the wanted one, it goes on with ARNOLDI_K.  The roots of a beam
#: grow fast, so that the few nearest the shift usually settle the question
#: (RAM III with thrust at p = 96,876: 13 solves instead of 21; on a vehicle
#: that barely diverges the probe's restarts are what it costs).
ARNOLDI_SHIFT_PROBE = (4, 12, 2)
#: ... and its later calls stop after this many restarts (a k = 8 basis of 20
#: vectors: about 12 solves each) and start over unshifted: where the shifted
#: eigenvalues cluster (a very stiff vehicle near or beyond its q_div),
#: ARPACK's default of 10 r restarts took 11,001 iterations, 12 s, and then
#: failed, on a fuzz vehicle whose unshifted search answers in 0.6 s.
ARNOLDI_SHIFT_MAXITER = 30


def is_real(z: np.ndarray | complex, tol: float = REAL_TOL) -> np.ndarray:
    """Where a computed complex number counts as real: |Im z| <= tol |z|
    (default REAL_TOL).

    The one test of "real" for eigenvalues and frequencies: a root of a trim
    pencil, omega^2 of a mode under thrust (its imaginary part round-off, not
    flutter), and a frequency omega itself (real: an oscillation).  A
    frequency is imaginary (omega^2 < 0: divergence) where ``is_real(1j *
    omega)``, and complex (a coalesced pair: flutter) where neither holds.

    Parameters
    ----------
    z : complex or ndarray
        The numbers (any unit; the test is relative).
    tol : float, optional
        Relative tolerance on the imaginary part.

    Returns
    -------
    ndarray of bool
        Same shape as ``z`` (a 0-d array for a scalar).  A real dtype is real
        everywhere; zero counts as real.
    """
    z = np.asarray(z)
    return np.abs(z.imag) <= tol * np.abs(z)


def roundoff(growth: float) -> float:
    """The relative round-off of a trim result whose q-dependent operator has
    size ``growth`` (q / q_s): ROUNDOFF_GROWTH eps growth."""
    return ROUNDOFF_GROWTH * float(np.finfo(float).eps) * float(growth)


def check_q(q: float | None, name: str = "q") -> float | None:
    """A dynamic pressure [Pa] as a float, refusing a negative or non-finite one."""
    if q is None:
        return None
    q = float(q)
    if not np.isfinite(q) or q < 0:
        raise ValueError(f"{name} must be a finite dynamic pressure >= 0 Pa (got {q})")
    return q


def check_lift(c: np.ndarray, x: np.ndarray, where: str) -> float:
    """The total C_N_alpha S [m^2/rad] of the station coefficients ``c``.

    The total must be positive, and not zero up to round-off relative to
    sum |C_r| (lift on the vehicle, so that x_cp and the sign of the margin mean
    what they say); it and its moment about station 0 must be finite.
    ``where`` names the data for the message (file and column).
    """
    total = c.sum()
    scale = np.abs(c).sum()
    if not np.isfinite(total) or not np.isfinite(x @ c):
        raise VehicleDataError(
            f"{where}: the total C_N_alpha S or its moment overflows"
        )
    if not total > TOTAL_LIFT_TOL * scale:
        raise VehicleDataError(
            f"{where}: the total C_N_alpha S must be > 0 m^2/rad "
            f"(got {total:g}, against sum |C| = {scale:g}); x_cp and the "
            "static margin are undefined"
        )
    return float(total)
