r"""Free-free modes of a lumped vehicle in many-digit decimal arithmetic.

The independent answer of tests/validation/test_extreme.py,
tests/unit/test_thrust_t0.py and tests/validation/test_fem_shift.py: the
same discrete model as :func:`lvlib.free_free_modes` (stations, step or
linear EI, joints), sharing no code with lvlib (nothing here imports it; a
vehicle is read only through its fields ``x``, ``mass``, ``ei_x``, ``ei``,
``interpolation``, ``joint_x``, ``joint_kappa``).

The influence coefficients of the beam clamped at station 0 are

    sigma_rn = beta(x_a) - (x_a + x_b) mu(x_a) + x_a x_b eta(x_a)
               + sum_j kappa_j (x_r - c_j)(x_n - c_j) [x_r, x_n > c_j],
    rho_rn   = x_n eta(x_r) - mu(x_r)   (r <= n; r and n swapped otherwise)
               + sum_j kappa_j (x_n - c_j) [x_r, x_n > c_j],

a = min(r, n), b = max(r, n), with eta, mu, beta the integrals of 1, s, s^2
over EI(s) from station 0.  On an interval [a, a + h] where EI is linear,
EI = e_a + g t (t = s - a, g = (e_b - e_a) / h, L = ln(e_b / e_a)):

    int t^0 / EI = L / g,
    int t^1 / EI = [(e_b - e_a) - e_a L] / g^2,
    int t^2 / EI = [(e_b^2 - e_a^2) / 2 - 2 e_a (e_b - e_a) + e_a^2 L] / g^3

(substitute u = e_a + g t), and h^(j+1) / ((j+1) e_a) where g = 0.  The
elastic eigenvalues lambda = 1 / omega^2 are those of the symmetric
H = M^1/2 Pi sigma Pi^T M^1/2 (Pi = I - R (R^T M R)^-1 R^T M, R = [1, x -
x_cg]) with z = M^1/2 y; its eigenpairs come from cyclic Jacobi rotations
(:func:`jacobi`), the slopes from theta_0 + rho F and the moments from
sum F (x - x_s), summed directly.  :func:`count_above` counts the eigenvalues
above a value by Sylvester's law of inertia (the signs of the pivots of the
LDL^T of H - s I).  At 60 or 80 digits none of the cancellations that limit
double precision matter.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal, localcontext

import numpy as np

D = Decimal


@dataclass(frozen=True)
class ExactModel:
    """The discrete model in the decimal context it was built in (lists of
    Decimal; positions from station 0)."""

    x: list
    m: list
    sq: list  # sqrt(m)
    S: list  # sigma_rn
    rho: Callable  # rho(r, n)
    H: list
    total: Decimal  # M
    xbar: Decimal
    J: Decimal  # pitch inertia about the centre of gravity


def exact_model(v) -> ExactModel:
    """The model of the module docstring, in the current decimal context."""
    x0 = D(float(v.x[0]))
    x = [D(float(t)) - x0 for t in v.x]
    m = [D(float(t)) for t in v.mass]
    tx = [D(float(t)) - x0 for t in v.ei_x]
    ei = [D(float(t)) for t in v.ei]
    jc = [D(float(t)) - x0 for t in v.joint_x]
    jk = [D(float(t)) for t in v.joint_kappa]
    p = len(x)
    grid = sorted(set(x) | {t for t in tx if 0 < t < x[-1]})
    acc = [D(0)] * 3
    at = {grid[0]: acc}
    for a, b in zip(grid[:-1], grid[1:], strict=True):
        h = b - a
        if v.interpolation == "step":
            e = ei[max(i for i, t in enumerate(tx) if t <= a)]
            ea = eb = e
        else:  # linear between rows k, k + 1 (extrapolated past the ends)
            k = min(max(sum(1 for t in tx[1:-1] if t <= a), 0), len(tx) - 2)
            t0, t1, e0, e1 = tx[k], tx[k + 1], ei[k], ei[k + 1]
            ea = e0 + (e1 - e0) * (a - t0) / (t1 - t0)
            eb = e0 + (e1 - e0) * (b - t0) / (t1 - t0)
        g = (eb - ea) / h
        if abs(eb - ea) <= D("1e-30") * ea:
            j = [h / ea, h * h / 2 / ea, h**3 / 3 / ea]
        else:
            L = (eb / ea).ln()
            j = [
                L / g,
                ((eb - ea) - ea * L) / g**2,
                ((eb * eb - ea * ea) / 2 - 2 * ea * (eb - ea) + ea * ea * L) / g**3,
            ]
        # int s^i / EI over [a, b] with s = a + t
        acc = [
            acc[0] + j[0],
            acc[1] + a * j[0] + j[1],
            acc[2] + a * a * j[0] + 2 * a * j[1] + j[2],
        ]
        at[b] = acc
    eta, mu, beta = ([at[t][i] for t in x] for i in range(3))

    def sigma(r, n):
        a, b = min(r, n), max(r, n)
        s = beta[a] - (x[a] + x[b]) * mu[a] + x[a] * x[b] * eta[a]
        for c, kap in zip(jc, jk, strict=True):
            if x[r] > c and x[n] > c:
                s += kap * (x[r] - c) * (x[n] - c)
        return s

    def rho(r, n):
        s = x[n] * eta[r] - mu[r] if r <= n else x[n] * eta[n] - mu[n]
        for c, kap in zip(jc, jk, strict=True):
            if x[r] > c and x[n] > c:
                s += kap * (x[n] - c)
        return s

    S = [[sigma(r, n) for n in range(p)] for r in range(p)]
    M = sum(m)
    xbar = sum(mi * xi for mi, xi in zip(m, x, strict=True)) / M
    d = [xi - xbar for xi in x]
    J = sum(mi * di * di for mi, di in zip(m, d, strict=True))
    # Pi = I - R W^T, R = [1, d], W = [m/M, m d/J]
    Pi = [
        [(1 if r == n else 0) - m[n] / M - d[r] * m[n] * d[n] / J for n in range(p)]
        for r in range(p)
    ]
    PS = [
        [sum(Pi[r][i] * S[i][n] for i in range(p)) for n in range(p)] for r in range(p)
    ]
    sq = [mi.sqrt() for mi in m]
    H = [
        [sq[r] * sum(PS[r][i] * Pi[n][i] for i in range(p)) * sq[n] for n in range(p)]
        for r in range(p)
    ]
    return ExactModel(x=x, m=m, sq=sq, S=S, rho=rho, H=H, total=M, xbar=xbar, J=J)


def jacobi(A, tol):
    """Eigenvalues and eigenvectors (columns) of a symmetric matrix by
    cyclic Jacobi rotations, in the current decimal context."""
    n = len(A)
    A = [row[:] for row in A]
    V = [[Decimal(1 if i == j else 0) for j in range(n)] for i in range(n)]
    for _ in range(60):
        off = sum(A[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        scale = sum(A[i][i] ** 2 for i in range(n))
        if off <= tol * tol * scale:
            break
        for p_ in range(n - 1):
            for q in range(p_ + 1, n):
                if A[p_][q] == 0:
                    continue
                th = (A[q][q] - A[p_][p_]) / (2 * A[p_][q])
                t = (1 if th >= 0 else -1) / (abs(th) + (th * th + 1).sqrt())
                c = 1 / (t * t + 1).sqrt()
                s = t * c
                for k in range(n):
                    akp, akq = A[k][p_], A[k][q]
                    A[k][p_], A[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = A[p_][k], A[q][k]
                    A[p_][k], A[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = V[k][p_], V[k][q]
                    V[k][p_], V[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    return [A[i][i] for i in range(n)], V


def count_above(H, s) -> int:
    """How many eigenvalues of H exceed s: the positive pivots of the LDL^T
    of H - s I (Sylvester's law of inertia)."""
    p = len(H)
    A = [[H[i][j] - (s if i == j else 0) for j in range(p)] for i in range(p)]
    count = 0
    for k in range(p):
        piv = A[k][k]
        count += piv > 0
        for i in range(k + 1, p):
            f = A[i][k] / piv
            for j in range(k + 1, p):
                A[i][j] -= f * A[k][j]
    return count


def reference_modes(v, k: int, digits: int = 60):
    """omega [rad/s], deflection y, slope [rad], moment [N m] (k modes as
    rows, ascending) in ``digits``-digit arithmetic, scaled as lvlib scales
    them (max |y| = 1, the forward end positive, or the largest deflection
    where the forward end is below 1e-9 of it)."""
    with localcontext() as ctx:
        ctx.prec = digits
        em = exact_model(v)
        x, m, sq, S = em.x, em.m, em.sq, em.S
        p = len(x)
        lam, V = jacobi(em.H, D(10) ** (-digits + 2))
        order = sorted(range(p), key=lambda i: -lam[i])[:k]
        out = []
        for i in order:
            w2 = 1 / lam[i]
            y = [V[r][i] / sq[r] for r in range(p)]
            big = max(y, key=abs)
            ref_ = y[-1] if abs(y[-1]) > D("1e-9") * abs(big) else big
            s = (1 if ref_ > 0 else -1) / abs(big)
            y = [yi * s for yi in y]
            F = [w2 * mi * yi for mi, yi in zip(m, y, strict=True)]
            sF = [sum(S[r][n] * F[n] for n in range(p)) for r in range(p)]
            a = sum(mi * si for mi, si in zip(m, sF, strict=True)) / em.total
            b = sum(mi * xi * si for mi, xi, si in zip(m, x, sF, strict=True))
            b /= em.total
            theta0 = (em.xbar * a - b) / (em.J / em.total)
            slope = [
                theta0 + sum(em.rho(r, n) * F[n] for n in range(p)) for r in range(p)
            ]
            mom = [
                sum(F[r] * (x[r] - x[s_]) for r in range(s_ + 1, p)) for s_ in range(p)
            ]
            out.append((w2.sqrt(), y, slope, mom))
    f = lambda j: np.array([[float(t) for t in o[j]] for o in out])  # noqa: E731
    return np.array([float(o[0]) for o in out]), f(1), f(2), f(3)
