r"""An independent finite-element formulation, used to cross-check the
influence-coefficient method.

Nothing here uses :mod:`lvlib.structure.influence`,
:mod:`lvlib.structure.modes` or :mod:`lvlib.stability.classical`: the same vehicle is
modelled from first principles as an Euler-Bernoulli beam of finite elements,
so that agreement of the two formulations to round-off tests both.  The
free-free modes' stiffness-form fallbacks (:mod:`lvlib.structure.modes`) and
``method="sparse"`` use this model too.

Mesh
----
Nodes sit at every station, at every stiffness-table row strictly inside the
vehicle and at every joint (positions measured from the aft end forward, as in
:class:`~lvlib.Vehicle`).  Node :math:`i` carries the deflection
:math:`w_i` (positive in the direction of the loads :math:`F`) and the slope
:math:`\theta_i = dw/dx`.  A joint with flexibility :math:`\kappa > 0` splits
the node's slope into an aft rotation :math:`\theta^-_i` (the end of the aft
element) and a forward one :math:`\theta^+_i`, coupled by a rotational spring
of stiffness :math:`1/\kappa`, with strain energy
:math:`(\theta^+_i - \theta^-_i)^2 / (2\kappa)`; :math:`\kappa = 0` merges
them, and joints at one position add their flexibilities (springs in series).
A station at a joint belongs to the aft side: its slope is :math:`\theta^-`.
Station masses are lumped on the deflections, so the mass
matrix is :math:`\mathbf M = \operatorname{diag}(m_r)` on the station
deflections and zero elsewhere (plus the station pitch inertias, if given:
"Rotary inertia" below).

Elements
--------
On an element of length :math:`L` with constant :math:`EI` the Hermite cubic
stiffness is exact,

.. math::

    \mathbf K_e = \frac{EI}{L^3}\begin{bmatrix}
      12 & 6L & -12 & 6L\\ 6L & 4L^2 & -6L & 2L^2\\
      -12 & -6L & 12 & -6L\\ 6L & 2L^2 & -6L & 4L^2 \end{bmatrix}
    \quad\text{on } (w_1, \theta_1, w_2, \theta_2).

For :math:`EI` linear in :math:`s \in [0, L]` the cubic is not exact.  The
exact element follows from the flexibility of the element clamped at its aft
end and loaded at its forward end by a shear :math:`P` and a moment
:math:`M_0`: the bending moment is :math:`P (L - s) + M_0` and by the unit-load
theorem

.. math::

    \begin{bmatrix} d \\ \varphi \end{bmatrix} =
    \begin{bmatrix} f_{11} & f_{12} \\ f_{12} & f_{22} \end{bmatrix}
    \begin{bmatrix} P \\ M_0 \end{bmatrix}, \quad
    f_{11} = \int_0^L \frac{(L-s)^2}{EI}\,ds,\;
    f_{12} = \int_0^L \frac{L-s}{EI}\,ds,\;
    f_{22} = \int_0^L \frac{ds}{EI},

with the tip deflection and rotation relative to the clamp
:math:`d = w_2 - w_1 - L\theta_1`, :math:`\varphi = \theta_2 - \theta_1`, i.e.
:math:`(d, \varphi)^T = \mathbf T (w_1, \theta_1, w_2, \theta_2)^T`.  Then
:math:`\mathbf K_e = \mathbf T^T \mathbf f^{-1} \mathbf T`.  The integrals are
evaluated by 30-point Gauss-Legendre quadrature on sub-intervals over which
:math:`EI` changes by at most a factor of 2 (so the pole of :math:`1/EI` stays
far from each sub-interval and the quadrature is exact to round-off).  Either
element is exact for nodal loads, so the nodal deflections and slopes of the
model are exact for the beam under the station loads.

Shear deformation (the Timoshenko element)
------------------------------------------
With ``Vehicle.kga`` given the beam is Timoshenko's, in the conventions of
docs/timoshenko.md: :math:`\psi' = M/EI` and :math:`w' = \psi + V/kGA`,
with :math:`\psi` the section rotation (nose-up) and :math:`V` the
transverse resultant of the loads forward of the section.  The rotation DOF
of every node is then :math:`\psi` (not :math:`dw/dx`); joints hinge the
section, as before.  In the cantilever element above the tip loads give
:math:`M(s) = P(L - s) + M_0` and :math:`V(s) = P`, so the complementary
energy is

.. math::

    U^* = \int_0^L \frac{(P(L-s) + M_0)^2}{2\,EI}\,ds
          + \int_0^L \frac{P^2}{2\,kGA}\,ds ,

and Castigliano's theorem, :math:`d = \partial U^*/\partial P`,
:math:`\varphi = \partial U^*/\partial M_0`, gives the same flexibility
with one term more,

.. math::

    f_{11} = \int_0^L \frac{(L-s)^2}{EI}\,ds + \int_0^L \frac{ds}{kGA},
    \qquad f_{12},\ f_{22}\ \text{unchanged}.

:math:`d = w_2 - w_1 - L\psi_1` and :math:`\varphi = \psi_2 - \psi_1`
still vanish on the rigid motions (:math:`w = x`, :math:`\psi = 1`), so
:math:`\mathbf T` is unchanged.  kGA is read at the element ends with EI's
interpolation (``"step"`` or ``"linear"``) and :math:`\int ds/kGA` is
integrated exactly as :math:`\int ds/EI` (:math:`L/kGA` if constant, else
the same quadrature).  The element is exact for nodal loads whatever
:math:`L^2 kGA / EI`, so it cannot lock: as kGA grows the extra term tends
to zero and the element to the Euler-Bernoulli one, continuously (a
displacement element with equal-order interpolation of :math:`w` and
:math:`\psi` would instead stiffen as :math:`L^2 kGA/EI`).  Without
``kga`` nothing is added and the model is the Euler-Bernoulli one, to the
bit.

Rotary inertia
--------------
With ``Vehicle.pitch_inertia`` given, station :math:`r` carries its own
pitch inertia :math:`J_r` on its rotation DOF (the aft side's at a joint):
:math:`\mathbf M = \operatorname{diag}(m_r \text{ on } w_r,\ J_r
\text{ on } \psi_r)`.  The rotations with :math:`J_r > 0` carry inertia and
are kept in the eigenproblem (``FEModel.inertial``); those with
:math:`J_r = 0` are condensed as before.  The rigid modes, translation
(:math:`w = 1, \psi = 0`) and pitch (:math:`w = x - x_{cg}, \psi = 1`),
remain the null space of :math:`\mathbf K`, and the elastic modes are
orthogonal to them in the metric diag(m, J): :math:`\sum m_r w_r = 0` and
:math:`\sum m_r (x_r - x_{cg}) w_r + \sum J_r \psi_r = 0`.  The pitch
inertia about the centre of gravity is :math:`\sum m (x - x_{cg})^2 +
\sum J`.

The stiffness in factored form
------------------------------
Assembled, :math:`\mathbf K = \sum_e \mathbf T_e^T\mathbf f_e^{-1}\mathbf T_e`
(+ the joint springs) has entries of order :math:`EI/h^3` for elements of
length :math:`h`, and their rounding breaks the exact rigid-body null space: a
spurious stiffness of order :math:`\epsilon EI/h^3` per node, which shifts
the low eigenvalues by a relative :math:`\sim\epsilon (L/h)^4/40` (measured
on a uniform beam, first frequency: 1e-7 at p = 1000, 1e-3 at 5000, 2e-2 at
20,000) and spoils static solutions with one short element (1e-4 relative for
two stations 2 mm apart on an 11 m vehicle).  The solvers therefore keep the
same model factored.  With the element end forces
:math:`\mathbf s_e = (P_e, M_{0,e})` and the joint moments as unknowns,
equilibrium :math:`\mathbf T^T\mathbf s = \mathbf F` and compatibility
:math:`\mathbf T\mathbf u = \mathbf f\mathbf s` (a joint: :math:`\theta^+ -
\theta^- = \kappa M`) read

.. math::

    \mathbf S \begin{bmatrix} \mathbf u \\ \mathbf s \end{bmatrix} =
    \begin{bmatrix} 0 & \mathbf T^T \\ \mathbf T & -\mathbf f \end{bmatrix}
    \begin{bmatrix} \mathbf u \\ \mathbf s \end{bmatrix} =
    \begin{bmatrix} \mathbf F \\ 0 \end{bmatrix},

and eliminating :math:`\mathbf s = \mathbf f^{-1}\mathbf T\mathbf u` gives
:math:`\mathbf K\mathbf u = \mathbf F` exactly.  :math:`\mathbf T` has entries
:math:`\pm 1` and :math:`-L`, so :math:`\mathbf T\mathbf u` vanishes exactly on
rigid motion, and the stiffness itself is never formed.  The static
solutions then agree with the influence coefficients to 1e-15, and the sparse
frequencies converge as :math:`h^2` with round-off near 1e-9 at p = 100,000.
(``assemble(vehicle, stiffness=True)`` also assembles :math:`\mathbf K` from
the element matrices; the tests check it equals
:math:`\mathbf T^T\mathbf f^{-1}\mathbf T`.)

Free-free vibration
-------------------
:math:`\mathbf K\boldsymbol\phi = \omega^2 \mathbf M\boldsymbol\phi` with both
matrices singular: :math:`\mathbf K` has the two rigid-body modes of planar
bending (translation :math:`w = 1, \theta = 0` and rotation
:math:`w = x, \theta = 1`), :math:`\mathbf M` is zero on the massless DOFs.
With a shift :math:`\sigma < 0` (5 % of a uniform-beam estimate of
:math:`\omega_1^2`), :math:`\mathbf K - \sigma\mathbf M` is positive definite
(the rigid modes move the stations, so they carry mass), and the shifted
factored matrix is :math:`\mathbf S - \sigma\mathbf B`,
:math:`\mathbf B = \operatorname{diag}(\mathbf M, 0)`.

* Dense (:func:`fem_free_free_modes`): the massless DOFs are condensed
  statically onto the station deflections (exact, no inertia acts on them;
  with rotary inertia, onto the deflections and the rotations with
  :math:`J_r > 0`).
  The station block of :math:`(\mathbf S - \sigma\mathbf B)^{-1}` is
  :math:`(\mathbf K_c - \sigma\mathbf M)^{-1}`, the inverse of the condensed
  shifted stiffness :math:`\mathbf K_c = \mathbf K_{mm} - \mathbf K_{ms}
  \mathbf K_{ss}^{-1}\mathbf K_{sm}`; ``scipy.linalg.eigh`` of
  :math:`\mathbf M^{1/2}(\mathbf K_c - \sigma\mathbf M)^{-1}\mathbf M^{1/2}`
  gives :math:`\nu = 1/(\lambda - \sigma)` for all :math:`p` modes of
  ``eigh(Kc, M)``.  The two largest :math:`\nu` are the rigid modes
  (:math:`\lambda = \sigma + 1/\nu` is checked to be zero) and are dropped.
  The spectral transformation makes the lowest modes the best-conditioned
  ones; ``eigh(Kc, M)`` itself loses :math:`\epsilon\lambda_{max}/\lambda`.
* Sparse (:func:`sparse_free_free_modes`): no condensation.
  ``scipy.sparse.linalg.eigsh`` of the pencil :math:`(\mathbf S, \mathbf B)`
  in shift-invert mode, with :math:`\mathbf S - \sigma\mathbf B` factored
  once by SuperLU, the unknowns ordered along x (a banded matrix).

The static problems (divergence, the generalised static margin) on the same
model are in :mod:`lvlib.verification.fem`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from functools import cache

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from ..accuracy import FREQUENCY_RTOL
from ..errors import AccuracyWarning
from ..model import Vehicle, nondimensional

__all__ = [
    "FEMModes",
    "FEModel",
    "SHIFT",
    "assemble",
    "check_n_modes",
    "check_rigid",
    "condensed_stiffness",
    "condensed_with_rotations",
    "dense_shifted",
    "equilibrate",
    "exact_element_stiffness",
    "fem_free_free_modes",
    "hermite_element_stiffness",
    "lambda_estimate",
    "normalise",
    "scaled_vehicle",
    "soft_joints",
    "sparse_free_free_modes",
]

#: Gauss-Legendre points per quadrature sub-interval of a linear-EI element.
N_GAUSS = 30
#: Largest EI ratio over one quadrature sub-interval.
_PIECE_RATIO = 2.0
#: Eigenvalue shift, as a fraction of the estimated first eigenvalue.
SHIFT = -0.05
#: The lowest two eigenvalues are rigid modes if below this fraction of the
#: first elastic one.
_RIGID_RTOL = 1e-6
#: The dense solve is repeated with the shift SHIFT * lambda_1 (the first
#: elastic eigenvalue found) when the estimate's shift is this many times
#: smaller in magnitude.
_RESHIFT = 10.0
#: Largest relative residual accepted from the sparse eigensolver.
_RESIDUAL_RTOL = 1e-10


# -- results ------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class FEMModes:
    """Elastic free-free modes of the finite-element model.

    Each mode is scaled so that max |y| over the stations is 1 with the
    deflection at the forward (last) station positive.

    Attributes
    ----------
    omega : ndarray, shape (k,)
        Circular frequencies [rad/s], ascending (rigid modes excluded).
    deflection : ndarray, shape (k, p)
        Deflection y at every station [m], for a mode of largest deflection
        1 m (scaled as above).
    slope : ndarray, shape (k, p)
        Slope dy/dx at every station [rad], same scaling (a station at a
        joint takes the slope of the aft side).  With shear (``kga``) this
        is the section rotation psi, not the centreline slope.
    """

    omega: np.ndarray
    deflection: np.ndarray
    slope: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        """Frequencies omega / (2 pi) [Hz], shape (k,)."""
        return self.omega / (2.0 * np.pi)


#: The sparse solver returns the same result type.
SparseModes = FEMModes


# -- elements -----------------------------------------------------------------


def hermite_element_stiffness(length: np.ndarray, ei: np.ndarray) -> np.ndarray:
    """Hermite cubic beam element stiffness for constant EI.

    Parameters
    ----------
    length : array_like, shape (n,)
        Element lengths L [m].
    ei : array_like, shape (n,)
        Flexural stiffness EI [N m^2].

    Returns
    -------
    ndarray, shape (n, 4, 4)
        Stiffness on (w_1, theta_1, w_2, theta_2) [N/m, N, N m].
    """
    L = np.asarray(length, dtype=float)
    c = np.asarray(ei, dtype=float) / L**3
    one = np.ones_like(L)
    pattern = np.array(
        [
            [12 * one, 6 * L, -12 * one, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12 * one, -6 * L, 12 * one, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )  # (4, 4, n)
    return np.moveaxis(pattern, -1, 0) * c[:, None, None]


@cache
def _gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def _flexibility_integrals(
    L: np.ndarray, ea: np.ndarray, eb: np.ndarray, n_gauss: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """f11, f12, f22 of elements with EI linear from ea (s=0) to eb (s=L).

    Each element is cut into sub-intervals whose end EI values are in
    geometric progression with ratio <= _PIECE_RATIO; every sub-interval gets
    ``n_gauss`` Gauss-Legendre points.  Vectorised over elements and pieces.
    """
    ratio = np.maximum(ea, eb) / np.minimum(ea, eb)
    m = np.maximum(1, np.ceil(np.log(ratio) / np.log(_PIECE_RATIO) - 1e-9))
    m = m.astype(np.int64)
    elem = np.repeat(np.arange(L.size), m)
    first = np.cumsum(m) - m
    j = np.arange(elem.size) - first[elem]
    mm = m[elem]
    La, ea_, eb_ = L[elem], ea[elem], eb[elem]
    de = eb_ - ea_
    safe = np.where(mm > 1, de, 1.0)

    def at(t):  # position of fraction t (in log-EI) of the element
        e = ea_ * (eb_ / ea_) ** t
        return np.where(mm > 1, La * (e - ea_) / safe, La * t)

    s0 = at(j / mm)
    s1 = np.where(j + 1 == mm, La, at((j + 1) / mm))
    xi, wq = _gauss(n_gauss)
    half = 0.5 * (s1 - s0)
    s = s0[:, None] + half[:, None] * (xi[None, :] + 1.0)  # (pieces, n_gauss)
    r = La[:, None] - s  # arm to the forward end
    w = half[:, None] * wq[None, :] / (ea_[:, None] + (de / La)[:, None] * s)
    f22 = np.bincount(elem, weights=w.sum(axis=1), minlength=L.size)
    f12 = np.bincount(elem, weights=(w * r).sum(axis=1), minlength=L.size)
    f11 = np.bincount(elem, weights=(w * r * r).sum(axis=1), minlength=L.size)
    return f11, f12, f22


def exact_element_stiffness(
    length: np.ndarray,
    ei_start: np.ndarray,
    ei_end: np.ndarray,
    n_gauss: int = N_GAUSS,
    *,
    kga_start: np.ndarray | None = None,
    kga_end: np.ndarray | None = None,
) -> np.ndarray:
    """Exact stiffness of beam elements whose EI varies linearly.

    Inverts the cantilever flexibility (integrals by Gauss-Legendre
    quadrature, see the module docstring) and maps it to the element's four
    DOFs with the rigid-body transformation.  With ``kga_start`` (and
    ``kga_end``, default equal) the element is Timoshenko's: f11 gains
    int ds / kGA (module docstring) and the rotation DOFs are the section
    rotations psi.

    Parameters
    ----------
    length : array_like, shape (n,)
        Element lengths L [m].
    ei_start, ei_end : array_like, shape (n,)
        EI at the aft (s = 0) and forward (s = L) ends [N m^2], > 0.
    n_gauss : int
        Gauss-Legendre points per sub-interval.
    kga_start, kga_end : array_like, shape (n,), optional
        Shear stiffness kappa G A at the aft and forward ends [N], > 0,
        linear in between; None (default): no shear deformation.

    Returns
    -------
    ndarray, shape (n, 4, 4)
        Stiffness on (w_1, theta_1, w_2, theta_2) [N/m, N, N m].
    """
    L = np.atleast_1d(np.asarray(length, dtype=float))
    ea = np.broadcast_to(np.asarray(ei_start, dtype=float), L.shape)
    eb = np.broadcast_to(np.asarray(ei_end, dtype=float), L.shape)
    f11, f12, f22 = _flexibility_integrals(L, ea, eb, n_gauss)
    if kga_start is not None:
        ka = np.broadcast_to(np.asarray(kga_start, dtype=float), L.shape).copy()
        kb = ka if kga_end is None else np.asarray(kga_end, dtype=float)
        kb = np.broadcast_to(kb, L.shape).copy()
        f11 = f11 + _shear_compliance(L, ka, kb)
    return _stiffness_from_flexibility(L, f11, f12, f22)


def _stiffness_from_flexibility(
    L: np.ndarray, f11: np.ndarray, f12: np.ndarray, f22: np.ndarray
) -> np.ndarray:
    """K_e = T^T f^-1 T on (w_1, theta_1, w_2, theta_2); shape (n, 4, 4)."""
    det = f11 * f22 - f12 * f12
    kc = np.array([[f22, -f12], [-f12, f11]]) / det  # (2, 2, n)
    zero, one = np.zeros_like(L), np.ones_like(L)
    T = np.array([[-one, -L, one, zero], [zero, -one, zero, one]])  # (2, 4, n)
    return np.einsum("ain,abn,bjn->nij", T, kc, T)


# -- mesh and assembly ----------------------------------------------------------


@dataclass(frozen=True, eq=False)
class FEModel:
    """Assembled finite-element model of a vehicle (see the module docstring).

    The solvers use the stiffness in factored form, the kinematic matrix
    ``T`` and the block-diagonal flexibility ``f`` (see "The stiffness in
    factored form" in the module docstring); ``K`` = T^T f^-1 T, assembled
    from the element stiffness matrices, is there on request
    (``assemble(..., stiffness=True)``) to show that the two are one model.
    """

    K: scipy.sparse.csc_matrix | None  # (n, n) stiffness on the nodal DOFs u
    T: scipy.sparse.csr_matrix  # (ns, n) deformations (d, phi per element; joints)
    f: scipy.sparse.csr_matrix  # (ns, ns) their flexibilities
    n: int  # number of nodal DOFs
    w_st: np.ndarray  # (p,) deflection DOF of each station
    th_st: np.ndarray  # (p,) slope DOF (aft side) of each station
    mass: np.ndarray  # (p,) station masses [kg]
    order: np.ndarray  # (n + ns,) banded ordering of the unknowns (u, s)
    st_elem: np.ndarray | None = None  # (p,) element starting at each station
    n_elements: int = 0  # beam elements (T's first 2 n_elements rows)
    elem_len: np.ndarray | None = None  # (n_elements,) their lengths
    inertia: np.ndarray | None = None  # (p,) station pitch inertias J [kg m^2]
    kga_sides: np.ndarray | None = None  # (2, p) kGA aft/forward of each station

    @property
    def inertial(self) -> tuple[np.ndarray, np.ndarray]:
        """The DOFs that carry inertia and their masses: the station
        deflections (m_r), then the rotations of the stations with J_r > 0
        (J_r), in station order; shapes (p + j,)."""
        if self.inertia is None or not np.any(self.inertia > 0):
            return self.w_st, self.mass
        j = self.inertia > 0
        return (
            np.concatenate([self.w_st, self.th_st[j]]),
            np.concatenate([self.mass, self.inertia[j]]),
        )

    @property
    def n_unknowns(self) -> int:
        """Nodal DOFs plus element and joint forces."""
        return self.n + self.f.shape[0]

    def saddle(self) -> scipy.sparse.csr_matrix:
        """[[0, T^T], [T, -f]] on (u, s), shape (n + ns, n + ns)."""
        return scipy.sparse.bmat([[None, self.T.T], [self.T, -self.f]], format="csr")


def _element_flexibility(
    L: np.ndarray, ea: np.ndarray, eb: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """f11, f12, f22 of elements with EI linear from ea to eb (closed form if equal)."""
    f11, f12, f22 = L**3 / (3.0 * ea), L**2 / (2.0 * ea), L / ea
    var = ea != eb
    if var.any():
        g11, g12, g22 = _flexibility_integrals(L[var], ea[var], eb[var], N_GAUSS)
        f11[var], f12[var], f22[var] = g11, g12, g22
    return f11, f12, f22


def _shear_compliance(L: np.ndarray, ka: np.ndarray, kb: np.ndarray) -> np.ndarray:
    """int_0^L ds / kGA(s) [m/N] of elements with kGA linear from ka to kb.

    The same integral as f22 of 1/EI, evaluated the same way: L / ka where
    constant, else the quadrature of :func:`_flexibility_integrals` (exact to
    round-off on sub-intervals of kGA ratio <= 2)."""
    out = L / ka
    var = ka != kb
    if var.any():
        out[var] = _flexibility_integrals(L[var], ka[var], kb[var], N_GAUSS)[2]
    return out


def _end_values(
    tx: np.ndarray,
    values: np.ndarray,
    interpolation: str,
    a: np.ndarray,
    b: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Values of a stiffness-table column (EI or kGA) at the aft (a) and
    forward (b) ends of each element, read with the table's interpolation
    (elements never straddle a row)."""
    mid = 0.5 * (a + b)
    if interpolation == "step":
        k = np.searchsorted(tx, mid, side="right") - 1
        ea = eb = values[k]
    else:
        k = np.clip(np.searchsorted(tx, mid, side="right") - 1, 0, tx.size - 2)
        t0, t1, e0, e1 = tx[k], tx[k + 1], values[k], values[k + 1]
        # convex combinations: exact at the rows, never <= 0 in between
        ta, tb = (a - t0) / (t1 - t0), (b - t0) / (t1 - t0)
        ea = e0 * (1.0 - ta) + e1 * ta
        eb = e0 * (1.0 - tb) + e1 * tb
        ea = np.where(e0 == e1, e0, ea)  # constant segment: exactly constant
        eb = np.where(e0 == e1, e0, eb)
    return ea, eb


def assemble(vehicle: Vehicle, stiffness: bool = False) -> FEModel:
    """Mesh the vehicle and assemble its sparse matrices (vectorised).

    ``stiffness``: also assemble K from the element stiffness matrices.
    """
    x = vehicle.x
    tx, tei = vehicle.ei_x, vehicle.ei
    inner = tx[(tx > x[0]) & (tx < x[-1])]
    nodes = np.unique(np.concatenate([x, inner, vehicle.joint_x]))
    nn = nodes.size
    ne = nn - 1

    # joints: flexibilities of coincident joints add (springs in series)
    jnode = np.searchsorted(nodes, vehicle.joint_x)
    kappa = np.bincount(jnode, weights=vehicle.joint_kappa, minlength=nn)
    split = kappa > 0
    js = np.flatnonzero(split)
    nj = js.size

    # nodal DOFs node by node along x: w, theta_aft[, theta_fwd]
    ndof = 2 + split.astype(np.int64)
    off = np.cumsum(ndof) - ndof
    w_dof, th_aft = off, off + 1
    th_fwd = off + 1 + split
    n = int(ndof.sum())

    # element EI at both ends, flexibility and stiffness
    a, b = nodes[:-1], nodes[1:]
    L = b - a
    ea, eb = _end_values(tx, tei, vehicle.interpolation, a, b)
    f11, f12, f22 = _element_flexibility(L, ea, eb)
    st = np.searchsorted(nodes, x)
    kga_sides = None
    if vehicle.kga is not None:
        # Timoshenko: the shear strain V / kGA adds int ds / kGA to the tip
        # deflection per unit tip force (module docstring), nothing else
        ka, kb = _end_values(tx, vehicle.kga, vehicle.interpolation, a, b)
        f11 = f11 + _shear_compliance(L, ka, kb)
        # kGA on either side of each station (nan beyond the ends)
        aft = np.where(st > 0, kb[np.maximum(st - 1, 0)], np.nan)
        fwd = np.where(st < ne, ka[np.minimum(st, ne - 1)], np.nan)
        kga_sides = np.stack([aft, fwd])
    edof = np.stack([w_dof[:-1], th_fwd[:-1], w_dof[1:], th_aft[1:]], axis=1)
    K = None
    if stiffness:
        # with shear every element needs its flexibility form (f11 changed)
        const = (ea == eb) if vehicle.kga is None else np.zeros(ne, dtype=bool)
        Ke = np.empty((ne, 4, 4))
        Ke[const] = hermite_element_stiffness(L[const], ea[const])
        if not const.all():
            Ke[~const] = _stiffness_from_flexibility(
                L[~const], f11[~const], f12[~const], f22[~const]
            )
        # joint springs 1/kappa on (theta_aft, theta_fwd)
        Kj = (1.0 / kappa[js])[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]])
        jdof = np.stack([th_aft[js], th_fwd[js]], axis=1)
        rows = np.concatenate(
            [np.repeat(edof, 4, axis=1).ravel(), np.repeat(jdof, 2, axis=1).ravel()]
        )
        cols = np.concatenate(
            [np.tile(edof, (1, 4)).ravel(), np.tile(jdof, (1, 2)).ravel()]
        )
        data = np.concatenate([Ke.ravel(), Kj.ravel()])
        K = scipy.sparse.coo_matrix((data, (rows, cols)), shape=(n, n)).tocsc()

    # factored form: deformations T u = f s, s = element end forces (P, M0)
    # then joint moments; d = w2 - w1 - L theta1, phi = theta2 - theta1
    ns = 2 * ne + nj
    eP, eM = 2 * np.arange(ne), 2 * np.arange(ne) + 1
    jm = 2 * ne + np.arange(nj)
    one = np.ones(ne)
    T = scipy.sparse.coo_matrix(
        (
            np.concatenate([-one, -L, one, -one, one, -np.ones(nj), np.ones(nj)]),
            (
                np.concatenate([eP, eP, eP, eM, eM, jm, jm]),
                np.concatenate(
                    [w_dof[:-1], th_fwd[:-1], w_dof[1:], th_fwd[:-1], th_aft[1:]]
                    + [th_aft[js], th_fwd[js]]
                ),
            ),
        ),
        shape=(ns, n),
    ).tocsr()
    f = scipy.sparse.coo_matrix(
        (
            np.concatenate([f11, f12, f12, f22, kappa[js]]),
            (
                np.concatenate([eP, eP, eM, eM, jm]),
                np.concatenate([eP, eM, eP, eM, jm]),
            ),
        ),
        shape=(ns, ns),
    ).tocsr()

    # banded ordering of (u, s) along x: at each node w, theta_aft, the joint
    # moment, theta_fwd, then the forces of the element starting there
    index = np.concatenate([w_dof, th_aft, th_fwd[js], n + eP, n + eM, n + jm])
    pos = np.concatenate([nodes, nodes, nodes[js], a, a, nodes[js]])
    rank = np.concatenate(
        [np.zeros(nn), np.ones(nn), np.full(nj, 3), np.full(ne, 4), np.full(ne, 5)]
        + [np.full(nj, 2)]
    )
    order = index[np.lexsort((rank, pos))]

    return FEModel(
        K=K,
        T=T,
        f=f,
        n=n,
        w_st=w_dof[st],
        th_st=th_aft[st],
        mass=vehicle.mass,
        order=order,
        st_elem=np.where(st < ne, st, -1),
        n_elements=ne,
        elem_len=L,
        inertia=vehicle.pitch_inertia,
        kga_sides=kga_sides,
    )


def normalise(y: np.ndarray, slope: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale each row to max |y| = 1 with y at the last station positive.

    Where the last deflection is zero to round-off (< 1e-9 of the largest),
    the largest-magnitude deflection is made positive instead.
    """
    rows = np.arange(y.shape[0])
    big = y[rows, np.argmax(np.abs(y), axis=1)]
    last = y[:, -1]
    ref = np.where(np.abs(last) > 1e-9 * np.abs(big), last, big)
    scale = np.sign(ref) / np.abs(big)
    return y * scale[:, None], slope * scale[:, None]


def check_rigid(lam: np.ndarray) -> None:
    """The lowest two eigenvalues (ascending) must be the rigid modes, ~0."""
    if lam.size < 3 or not np.all(np.abs(lam[:2]) <= _RIGID_RTOL * abs(lam[2])):
        raise RuntimeError(
            "the two lowest eigenvalues are not rigid-body modes "
            f"(lambda = {lam[:3]} (rad/s)^2)"
        )


def scaled_vehicle(vehicle: Vehicle):
    """:func:`lvlib.model.nondimensional` with the Timoshenko fields scaled
    as well: kappa G A by EI_ref / L^2 (a force) and the pitch inertias by
    M L^2.  The fields are set from ``vehicle`` itself, so the result is the
    same whether or not ``nondimensional`` already carries them."""
    nd = nondimensional(vehicle)
    if vehicle.kga is None and vehicle.pitch_inertia is None:
        return nd
    L, M, ei_ref = nd.length, nd.mass, nd.ei_ref
    with np.errstate(over="ignore", under="ignore"):
        kga = None if vehicle.kga is None else vehicle.kga / (ei_ref / L / L)
        pitch = (
            None if vehicle.pitch_inertia is None else vehicle.pitch_inertia / M / L / L
        )
    return replace(nd, vehicle=replace(nd.vehicle, kga=kga, pitch_inertia=pitch))


def _has_inertia(vehicle: Vehicle) -> bool:
    """True if some station carries pitch inertia (J_r > 0)."""
    J = vehicle.pitch_inertia
    return J is not None and bool(np.any(J > 0))


# -- free-free vibration ----------------------------------------------------------


def dense_shifted(
    vehicle: Vehicle, n_modes: int, sigma: float, eigenvectors: bool = False
) -> tuple[np.ndarray, ...]:
    """Lowest n_modes + 2 eigenpairs (rigid modes included, ascending) of the
    dense condensed model with shift ``sigma`` < 0: eigenvalues
    lambda = omega^2, station deflections and slopes (p, n_modes + 2).
    With pitch inertia the condensation keeps the rotations with J_r > 0
    (the eigenvectors are unit in the metric diag(m, J)); the slopes are
    the section rotations psi.

    The full modes come from one more solve with (K - sigma M), which
    multiplies a lower mode j's share of an upper mode k's error by
    (lambda_k - sigma) / (lambda_j - sigma); with ``eigenvectors`` the
    station deflections of the eigenvectors themselves (unit M-norm) are
    returned as well, fourth, so that a caller can see that growth."""
    model = assemble(vehicle)
    p = vehicle.n_stations
    # the DOFs with inertia: station deflections, and the rotations of
    # stations with pitch inertia J_r > 0 (the others are condensed)
    dofs, m = model.inertial
    S = model.saddle().toarray()
    S[dofs, dofs] -= sigma * m
    rhs = np.zeros((S.shape[0], dofs.size))
    rhs[dofs, np.arange(dofs.size)] = 1.0
    r, c = equilibrate(S)
    with warnings.catch_warnings():
        # a nearly hinged joint makes S ill-conditioned, not the station block
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        U = c[:, None] * scipy.linalg.solve(
            r[:, None] * S * c[None, :], r[:, None] * rhs
        )
    G = U[dofs]  # (Kc - sigma M)^-1, symmetric
    sq = np.sqrt(m)
    H = sq[:, None] * G * sq[None, :]
    nu, z = scipy.linalg.eigh(0.5 * (H + H.T))
    nu, z = nu[::-1][: n_modes + 2], z[:, ::-1][:, : n_modes + 2]
    lam = sigma + 1.0 / nu
    y = z / sq[:, None]
    # full mode: (K - sigma M) u = (lambda - sigma) M u
    full = U @ (m[:, None] * y) * (lam - sigma)[None, :]
    if eigenvectors:
        return lam, full[model.w_st], full[model.th_st], y[:p]
    return lam, full[model.w_st], full[model.th_st]


def condensed_stiffness(vehicle: Vehicle, inertial: bool = False) -> np.ndarray:
    """Stiffness K_c (p, p) on the station deflections, the other nodal DOFs
    condensed out statically, from the assembled element matrices.

    Assembled, K carries a spurious stiffness of order eps EI/h^3 on the
    rigid modes (module docstring), which spoils the lowest eigenvalues but
    not the highest: eigh(K_c, M) loses eps lambda_max / lambda_k relative,
    so it is the accurate form for the upper modes.

    With pitch inertia (some J_r > 0) the rotations that carry it cannot be
    condensed out statically: ``inertial=True`` keeps them, K_c is then
    (p + j, p + j) on the station deflections followed by the rotations of
    the j stations with J_r > 0 (station order), to be paired with
    M = diag(m, J_r > 0) (``assemble(vehicle).inertial``); without it such a
    vehicle raises ValueError.
    """
    Kc = condensed_with_rotations(vehicle, inertial=inertial)[0]
    return 0.5 * (Kc + Kc.T)


def condensed_with_rotations(vehicle: Vehicle, inertial: bool = False):
    """K_c of :func:`condensed_stiffness`, the recovery of the condensed
    DOFs and a bound for it.

    ``inertial`` (needed when some station has pitch inertia J_r > 0, else a
    ValueError): K_c, ``K_ww`` and ``recover``'s argument are on the
    inertial DOFs, the p station deflections followed by the rotations of
    the stations with J_r > 0 (``assemble(vehicle).inertial``, which also
    gives the masses m then J); ``recover`` still returns the slopes of all
    p stations (those with J_r > 0 are their own DOFs) and ``row_norms`` are
    taken in the metric diag(m, J).  Without pitch inertia ``inertial`` makes
    no difference.

    Returns ``(Kc, recover, row_norms, K_ww)``, Kc symmetric to rounding (not
    symmetrised, for eigensolvers that read one triangle); ``K_ww`` is the
    assembled station block before the condensation (sparse, p x p), whose
    terms set the condensation's rounding: an element far shorter than the
    rest (a stiffness-table row an ulp from a station) makes them huge while
    they cancel in Kc.  ``recover(w)`` maps station
    deflections w (p, k) to the station slopes (aft side at a joint) of the
    same condensed model, theta = -(K_ss^-1 K_sm w) restricted to the slope
    DOFs, by one banded solve (K_ss has bandwidth 3 in the DOFs' order
    along x, so O(p k)); it is exact for any deflection of the model and
    involves no frequency, so an eigenvector's error reaches its slopes
    without amplification.  ``recover(w, moments=True)`` also returns the
    bending moment at each station from the element end forces (zero at the
    free ends) and a bound on its rounding, the same sums in absolute
    values: ``(theta, M, M_round)``.  ``row_norms`` (p,) are the 2-norms of
    the rows of the slope map times M^-1/2: the largest station slope change
    a deflection change dw with ||M^1/2 dw|| = 1 can cause.
    """
    if _has_inertia(vehicle) and not inertial:
        raise ValueError(
            f"{vehicle.name}: {int(np.count_nonzero(vehicle.pitch_inertia > 0))} "
            "stations carry pitch inertia, so their rotations cannot be "
            "condensed out statically onto the station deflections; use "
            "inertial=True (K_c on the deflections and those rotations, "
            "M = diag(m, J))"
        )
    model = assemble(vehicle, stiffness=True)
    K = model.K.tocsc()
    st, mass = model.inertial
    p = vehicle.n_stations
    j_st = np.flatnonzero(model.inertia > 0) if st.size > p else np.zeros(0, np.int64)
    rest = np.setdiff1d(np.arange(model.n), st)
    Kss = K[rest][:, rest].tocoo()
    Ksm_sp = K[rest][:, st].tocsr()
    # K_ss in LAPACK band storage (LU with partial pivoting, like a sparse LU)
    bw = int(np.abs(Kss.row - Kss.col).max()) if Kss.nnz else 0
    band = np.zeros((2 * bw + 1, rest.size))
    band[bw + Kss.row - Kss.col, Kss.col] = Kss.data

    def solve(b: np.ndarray) -> np.ndarray:
        return scipy.linalg.solve_banded(
            (bw, bw), band, b, overwrite_b=True, check_finite=False
        )

    X = solve(Ksm_sp.toarray())
    Kww = K[st][:, st]
    Kc = Kww.toarray() - Ksm_sp.T @ X
    if j_st.size:  # stations whose rotation is an inertial DOF
        cond = np.setdiff1d(np.arange(p), j_st)  # the others, condensed
        th = np.searchsorted(rest, model.th_st[cond])
        row_norms = np.empty(p)
        row_norms[cond] = np.linalg.norm(X[th] / np.sqrt(mass)[None, :], axis=1)
        row_norms[j_st] = 1.0 / np.sqrt(mass[p:])
    else:
        th = np.searchsorted(rest, model.th_st)
        row_norms = np.linalg.norm(X[th] / np.sqrt(mass)[None, :], axis=1)
    del X

    # element end forces s = f^-1 T u (2 x 2 blocks) of the element starting
    # at each station but the first and the last: the bending moment at its
    # forward end is P L + M0 (EI w'' = M, M = P (L - s) + M0), with
    # P = (f22 d - f12 phi) / det and M0 = (f11 phi - f12 d) / det, a linear
    # map of the deformations (d, phi) = T u, so of the nodal DOFs u; its
    # rounding is bounded by the same sums in absolute values
    se = model.st_elem[1:-1]
    fd = model.f.diagonal()
    f11, f22 = fd[2 * se], fd[2 * se + 1]
    f12 = np.asarray(model.f[2 * se, 2 * se + 1]).ravel()
    det = f11 * f22 - f12 * f12
    L = model.elem_len[se]
    diag = scipy.sparse.diags
    Td, Tphi = model.T[2 * se], model.T[2 * se + 1]
    Mop = diag((f22 * L - f12) / det) @ Td + diag((f11 - f12 * L) / det) @ Tphi
    Rop = diag((f22 * L + abs(f12)) / det) @ abs(Td)
    Rop = Rop + diag((f11 + abs(f12) * L) / det) @ abs(Tphi)
    Mop, Rop = Mop.tocsc(), Rop.tocsc()
    # each split into the columns of the station deflections and of the rest
    M_st, M_rest, R_st, R_rest = (
        A[:, idx].tocsr() for A in (Mop, Rop) for idx in (st, rest)
    )

    def recover(w: np.ndarray, moments: bool = False):
        # row-major throughout: sparse products and row gathers want it
        w = np.ascontiguousarray(w)
        ur = np.ascontiguousarray(-solve(np.asarray(Ksm_sp @ w)))
        if j_st.size:
            theta = np.empty((p, w.shape[1]))
            theta[cond] = ur[th]
            theta[j_st] = w[p:]
        else:
            theta = ur[th]
        if not moments:
            return theta
        # the free ends carry no moment (natural conditions)
        M = np.zeros((vehicle.n_stations, w.shape[1]))
        R = np.zeros_like(M)
        M[1:-1] = M_st @ w + M_rest @ ur
        R[1:-1] = R_st @ np.abs(w) + R_rest @ np.abs(ur)
        return theta, M, R

    # symmetric to rounding (LAPACK's symmetric solvers read one triangle)
    return Kc, recover, row_norms, Kww


def check_n_modes(vehicle: Vehicle, n_modes: int) -> None:
    p = vehicle.n_stations
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)):
        raise ValueError(f"n_modes must be an integer (got {n_modes!r})")
    if not 1 <= n_modes <= p - 2:
        raise ValueError(f"n_modes must be between 1 and p-2 = {p - 2} (got {n_modes})")


def lambda_estimate(vehicle: Vehicle, cap: bool = True) -> float:
    """Rough first elastic eigenvalue omega_1^2 [(rad/s)^2] of the vehicle.

    The uniform free-free beam value (4.73)^4 EI / (M L^3), with EI the
    harmonic mean over the length and the joint flexibilities added to the
    integral of 1/EI (both are rotation per unit moment).  Shear and rotary
    inertia are left out: both only lower the frequencies (the first
    eigenvalue of a uniform beam of L / r_g = 10 is 0.56 times the
    Euler-Bernoulli one), so the shift SHIFT times the estimate stays
    negative and of the order of the first eigenvalue.
    """
    x = vehicle.x
    grid = np.linspace(x[0], x[-1], 2001)
    if vehicle.interpolation == "step":
        k = np.searchsorted(vehicle.ei_x, grid, side="right") - 1
        ei = vehicle.ei[k]
    else:
        ei = np.interp(grid, vehicle.ei_x, vehicle.ei)
    L = vehicle.length
    flexure = L * np.mean(1.0 / ei)
    # a nearly hinged joint adds a near-mechanism mode below the others; the
    # shift must stay next to the elastic modes (else the rigid modes swamp
    # them), so each joint counts at most as much as the flexure
    kappa = np.minimum(vehicle.joint_kappa, flexure) if cap else vehicle.joint_kappa
    compliance = flexure + kappa.sum()
    return 4.7300408**4 * (L / compliance) / (vehicle.total_mass * L**3)


def sparse_free_free_modes(vehicle: Vehicle, n_modes: int = 5) -> FEMModes:
    r"""Elastic free-free modes by sparse finite elements (fine meshes).

    The finite-element model of :func:`fem_free_free_modes`, assembled sparse
    (CSC, vectorised) and solved without condensation by
    ``scipy.sparse.linalg.eigsh`` in shift-invert mode for the lowest
    ``n_modes + 2`` eigenpairs; the two rigid modes are checked to be zero and
    dropped.  The shift :math:`\sigma` is minus 5 % of a uniform-beam
    estimate of the first eigenvalue, so that the shifted matrix is
    non-singular (the rigid modes carry mass).

    The stiffness is used in its factored form (module docstring), as the
    symmetric pencil

    .. math::

        \begin{bmatrix} 0 & \mathbf T^T \\ \mathbf T & -\mathbf f \end{bmatrix}
        \begin{bmatrix} \mathbf u \\ \mathbf s \end{bmatrix}
        = \omega^2
        \begin{bmatrix} \mathbf M & 0 \\ 0 & 0 \end{bmatrix}
        \begin{bmatrix} \mathbf u \\ \mathbf s \end{bmatrix},

    whose singular right-hand matrix is positive semi-definite, as ARPACK's
    shift-invert mode requires.  The unknowns are ordered along x, so
    :math:`\mathbf S - \sigma\mathbf B` is banded and SuperLU factors it in
    that order, once.  Time and memory are linear in the number of stations:
    about 0.6 s and 0.4 GB peak (process) for the first five modes at
    p = 100,000, where the frequencies are right to about 1e-9 (the assembled
    stiffness is off by 1e-3 at p = 5000 and 2e-2 at p = 20,000).  With
    ``kga`` the elements are Timoshenko's and with ``pitch_inertia`` the
    pencil's :math:`\mathbf B` also carries :math:`J_r` on the station
    rotations (module docstring); the cost is about the same (1.2 times the
    Euler-Bernoulli call for ten modes at p = 10,000, measured once).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (SI units).
    n_modes : int
        Number of elastic modes wanted (1 to p - 2).

    Returns
    -------
    FEMModes
        ``omega`` [rad/s], ``frequency_hz`` [Hz], station ``deflection`` and
        ``slope`` of the lowest ``n_modes`` elastic modes, each scaled to
        max |y| = 1 with the forward station's deflection positive.

    Raises
    ------
    RuntimeError
        If the two lowest eigenvalues are not rigid modes or an eigenpair
        fails the backward-error check (``free_free_modes(...,
        method="sparse")`` then answers by the influence method instead,
        with an AccuracyWarning).
    VehicleDataError
        If a joint's kappa overflows in nondimensional form.

    Notes
    -----
    **Accuracy contract.**  The model is solved in nondimensional units
    (L, M and EI_ref = 1, the geometric mean of the extreme EI), so scales
    from 1e-150 to 1e150 give the same relative accuracy.  The shift is
    -5 % of a uniform-beam estimate of the first eigenvalue in which each
    joint counts at most as much as the flexure; joints whose kappa exceeds
    1e6 times the flexure compliance int dx/EI (nearly hinged) add
    near-mechanism modes far below the rest, which get a second solve with
    a shift next to them.  Every returned pair is checked, in O(nnz), by its
    backward error ||(A - lambda B) phi|| / (|| |A| |phi| || +
    |lambda| ||B phi||), which must be below 1e-10 (a correct pair gives
    about 1e-16).  Where it passes, the frequencies of the lowest modes are
    accurate to about 1e-13 relative (checked against 60-digit solutions of
    the same discrete model with mass contrast 1e10, EI contrast 1e8 and
    kappa EI/L = 1e14, tests/validation/test_extreme.py) and shapes and
    slopes to about 1e-11 of their largest value; mode k loses about
    eps (omega_k / omega_1)^2 relative.
    """
    check_n_modes(vehicle, n_modes)
    p = vehicle.n_stations
    if min(p, max(2 * n_modes + 5, 20)) <= n_modes + 2:
        # M has rank p, so ARPACK needs n_modes + 2 < ncv <= p: go dense
        return fem_free_free_modes(vehicle, n_modes)
    nd = scaled_vehicle(vehicle)
    scaled, f_omega, length = nd.vehicle, nd.omega_factor, nd.length
    model = assemble(scaled)
    perm = model.order
    A = model.saddle()[perm][:, perm].tocsc()
    where = np.empty_like(perm)
    where[perm] = np.arange(perm.size)  # position of each unknown in A
    iw, ith = where[model.w_st], where[model.th_st]
    dofs, mass = model.inertial  # deflections, rotations with J > 0
    idofs = where[dofs]
    B = scipy.sparse.csc_matrix((mass, (idofs, idofs)), shape=A.shape)
    # nearly hinged joints (kappa above 1e6 times the flexure compliance) add
    # near-mechanism modes far below the others: they get their own shift
    soft = soft_joints(scaled)
    lam_parts, phi_parts = [], []
    if soft.size:
        lam, phi = _shift_invert(
            A, B, iw, soft.size, SHIFT * lambda_estimate(scaled, cap=False), p
        )
        lam_parts.append(lam[2:])
        phi_parts.append(phi[:, 2:])
    n_rest = n_modes - soft.size
    if n_rest > 0:
        lam, phi = _shift_invert(
            A, B, iw, n_modes, SHIFT * lambda_estimate(scaled), p, n_soft=soft.size
        )
        lam_parts.append(lam[2 + soft.size :])
        phi_parts.append(phi[:, 2 + soft.size :])
    lam = np.concatenate(lam_parts)[:n_modes]
    phi = np.concatenate(phi_parts, axis=1)[:, :n_modes]
    _check_residuals(A, B, lam, phi, vehicle)
    defl, slope = normalise(phi[iw].T, phi[ith].T)
    return FEMModes(omega=np.sqrt(lam) * f_omega, deflection=defl, slope=slope / length)


def _shift_invert(A, B, iw, n_modes, sigma, p, n_soft=0):
    """Lowest n_modes + 2 eigenpairs of the pencil (A, B) by shift-invert
    Lanczos about sigma < 0, ascending; the two lowest must be rigid modes
    (zero to 1e-6 of |sigma| or of the first elastic eigenvalue).  The
    ``n_soft`` near-mechanism modes next to them are not checked."""
    k = n_modes + 2
    ncv = min(p, max(2 * k + 1, 20))
    lu = scipy.sparse.linalg.splu((A - sigma * B).tocsc(), permc_spec="NATURAL")
    op = scipy.sparse.linalg.LinearOperator(A.shape, matvec=lu.solve, dtype=float)
    v0 = np.zeros(A.shape[0])
    v0[iw] = 1.0 + np.linspace(0.0, 1.0, iw.size) ** 2  # deterministic start
    try:
        lam, phi = scipy.sparse.linalg.eigsh(
            A, k=k, M=B, sigma=sigma, which="LM", ncv=ncv, OPinv=op, v0=v0
        )
    except scipy.sparse.linalg.ArpackError as e:
        raise RuntimeError(f"sparse eigensolver failed ({e})") from None
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    scale = abs(sigma) if n_soft else max(abs(sigma), abs(lam[2]))
    if not np.all(np.abs(lam[:2]) <= _RIGID_RTOL * scale):
        raise RuntimeError(
            "the two lowest eigenvalues are not rigid-body modes "
            f"(lambda = {lam[:3]}, nondimensional)"
        )
    return lam, phi


def _check_residuals(A, B, lam, phi, vehicle) -> None:
    """Backward error of each eigenpair, O(nnz): the residual
    ||(A - lam B) phi|| relative to || |A| |phi| || + |lam| ||B phi|| (the
    size of the terms it is the difference of).  A correct pair gives about
    1e-16; raise if one exceeds 1e-10 (a wrong mode)."""
    Bphi = B @ phi
    r = A @ phi - Bphi * lam[None, :]
    size = np.linalg.norm(abs(A) @ np.abs(phi), axis=0)
    size += np.abs(lam) * np.linalg.norm(Bphi, axis=0)
    rel = np.linalg.norm(r, axis=0) / size
    bad = np.flatnonzero(~(rel <= _RESIDUAL_RTOL))
    if bad.size:
        raise RuntimeError(
            f"{vehicle.name}: sparse modes {', '.join(str(i + 1) for i in bad)} "
            f"failed the residual check (backward error {rel[bad].max():.1e}); "
            'use method="dense"'
        )


def soft_joints(vehicle: Vehicle) -> np.ndarray:
    """Indices of nearly hinged joints: kappa above 1e6 times int dx/EI."""
    return np.flatnonzero(vehicle.joint_kappa > 1e6 * _flexure_compliance(vehicle))


def _flexure_compliance(vehicle: Vehicle) -> float:
    """Integral of 1/EI over the length [rad/(N m)] (sampled, for estimates)."""
    grid = np.linspace(vehicle.x[0], vehicle.x[-1], 2001)
    if vehicle.interpolation == "step":
        ei = vehicle.ei[np.searchsorted(vehicle.ei_x, grid, side="right") - 1]
    else:
        ei = np.interp(grid, vehicle.ei_x, vehicle.ei)
    return float(vehicle.length * np.mean(1.0 / ei))


# -- static problems (clamped at station 0) ---------------------------------------


def fem_free_free_modes(vehicle: Vehicle, n_modes: int = 3) -> FEMModes:
    r"""Elastic free-free modes by dense finite elements with static condensation.

    The massless DOFs (slopes, deflections of nodes without a station, the
    element forces of the factored form) are condensed onto the station
    deflections, exactly: with the shift :math:`\sigma < 0` of
    :func:`sparse_free_free_modes`, the station block of
    :math:`(\mathbf S - \sigma\mathbf B)^{-1}` (a dense LU of the factored
    form) is :math:`\mathbf G = (\mathbf K_c - \sigma\mathbf M)^{-1}`, the inverse
    of the condensed shifted stiffness.  ``scipy.linalg.eigh`` of
    :math:`\mathbf M^{1/2}\mathbf G\mathbf M^{1/2}` gives
    :math:`\nu = 1/(\lambda - \sigma)` for all :math:`p` modes; the largest two
    are the rigid modes (:math:`\lambda = \sigma + 1/\nu` is checked to be
    zero) and are dropped.  This is ``eigh(Kc, M)`` spectrally transformed:
    the same eigenpairs, but the lowest modes are now the best-conditioned
    ones (``eigh(Kc, M)`` itself loses :math:`\epsilon\lambda_{max}/\lambda`,
    which is 1e-6 relative for two stations 2 mm apart on an 11 m vehicle).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (SI units).
    n_modes : int
        Number of elastic modes wanted (1 to p - 2).

    Returns
    -------
    FEMModes
        ``omega`` [rad/s], ``frequency_hz`` [Hz], station ``deflection`` and
        ``slope`` of the lowest ``n_modes`` elastic modes, each scaled to
        max |y| = 1 with the forward station's deflection positive.  With
        ``kga`` (Timoshenko elements) the slope is the section rotation psi;
        with ``pitch_inertia`` the rotations of the stations with J_r > 0
        are kept with the deflections (module docstring, "Rotary inertia").

    Notes
    -----
    Dense: O(p^3) time and O(p^2) memory, for up to a few hundred stations;
    for more use :func:`sparse_free_free_modes`.  Solved in nondimensional
    units (L, M, EI_ref = 1).  Mode k loses about
    eps (lambda_k - sigma)^2 / (|sigma| lambda_k) relative, which a shift far
    below the first eigenvalue makes large: a station far heavier than the
    rest pins the beam and the uniform-beam estimate misses low (ram3 with
    station 5 1e8 times heavier: the shift at 3e-10 of lambda_1, the first
    frequency 6.1e-6 off).  Where the shift is more than 10 times below
    SHIFT lambda_1, the solve is repeated with the shift SHIFT lambda_1 of
    the first elastic eigenvalue found (that vehicle: 2.5e-13 from
    :func:`lvlib.free_free_modes`).  Where the estimate, halved for omega,
    still exceeds FREQUENCY_RTOL (the tolerance the cross-checks compare at;
    modes far above a few very low ones, as with one EI segment 1e8 times
    softer than the rest), an AccuracyWarning names the modes and the
    estimate (tests/validation/test_fem_shift.py).
    """
    check_n_modes(vehicle, n_modes)
    nd = scaled_vehicle(vehicle)
    scaled, f_omega, length = nd.vehicle, nd.omega_factor, nd.length
    sigma = SHIFT * lambda_estimate(scaled)
    lam, defl, slope = dense_shifted(scaled, n_modes, sigma)
    check_rigid(lam)
    if SHIFT * lam[2] < _RESHIFT * sigma:
        # the estimate missed low (a station far heavier than the rest pins
        # the beam: ram3 with station 5 1e8 times heavier puts the shift at
        # 3e-10 of lambda_1 and the first frequency 6.1e-6 off); solve again
        # with the shift at SHIFT times the first eigenvalue found
        sigma = SHIFT * lam[2]
        lam, defl, slope = dense_shifted(scaled, n_modes, sigma)
        check_rigid(lam)
    _warn_shift_roundoff(vehicle, lam[2:], sigma)
    defl, slope = normalise(defl[:, 2:].T, slope[:, 2:].T)
    return FEMModes(
        omega=np.sqrt(lam[2:]) * f_omega, deflection=defl, slope=slope / length
    )


def _warn_shift_roundoff(vehicle: Vehicle, lam: np.ndarray, sigma: float) -> None:
    """AccuracyWarning where the dense solve's round-off, estimated as
    eps (lambda_k - sigma)^2 / (2 |sigma| lambda_k) relative on omega_k
    (4 to 140 times the errors measured on ram3 with station 5 1e4 and 1e8
    times heavier, at the estimate's shift), may exceed FREQUENCY_RTOL, the
    tolerance its callers compare frequencies at."""
    with np.errstate(divide="ignore", invalid="ignore"):
        est = np.where(
            lam > 0,
            0.5 * np.finfo(float).eps * (lam - sigma) ** 2 / (-sigma * lam),
            np.inf,
        )
    bad = np.flatnonzero(~(est <= FREQUENCY_RTOL))
    if bad.size:
        warnings.warn(
            f"{vehicle.name}: modes {', '.join(str(i + 1) for i in bad)} of "
            f"the finite-element cross-check may be off by up to "
            f"{est[bad].max():.1e} relative in frequency (round-off of its "
            f"shifted dense solve; the cross-checks compare at "
            f"{FREQUENCY_RTOL:.0e})",
            AccuracyWarning,
            stacklevel=3,
        )


def equilibrate(A: np.ndarray, sweeps: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Row and column scalings (powers of 2) balancing |A|.

    Returns (r, c) such that diag(r) A diag(c) has rows and columns of
    comparable size (largest entries near 1); powers of 2 make the scaling
    exact in floating point.  The unknowns mix metres, radians, newtons and
    newton-metres, so the unscaled entries span 20 orders of magnitude.
    """
    S = np.abs(A)
    r = np.ones(S.shape[0])
    c = np.ones(S.shape[1])
    for _ in range(sweeps):
        rmax = (S * c[None, :]).max(axis=1) * r
        r = r / np.exp2(np.round(np.log2(np.where(rmax > 0, rmax, 1.0))))
        cmax = (S * r[:, None]).max(axis=0) * c
        c = c / np.exp2(np.round(np.log2(np.where(cmax > 0, cmax, 1.0))))
    return r, c
