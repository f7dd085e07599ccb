r"""Flight loads of LAR-12004's model on the discrete-mass vehicle.

Thrust, drag and axial inertia coupled with the slope; the crossflow of the
pitch rate in a steady pull-up; the distributed aerodynamic couple; lift
multipliers, critical thrust and tail axial force; pitch inertia, the rigid
short period and LAR-12004's generalized static margin.

Frame and loads
---------------
x runs from the tail (station 0, x_0 = 0 after shifting) to the nose; z is
transverse, positive toward the lift of a positive angle of attack.  The
centreline of the loaded vehicle is

.. math::

    z_r = \theta_0 x_r + (\sigma G)_r + (\rho^T c)_r, \qquad
    z'_r = \theta_0 + (\rho G)_r + (H c)_r,

where :math:`\theta_0` is the slope at the tail (the attitude of the frame in
which the influence coefficients clamp station 0), :math:`G_r` the net
transverse station load (+z) and :math:`c_r` the station couple (nose-up,
the sense of a positive :math:`z'`).  The deflection at r of a unit couple at
n is :math:`\rho_{n,r}` (Maxwell), and the slope at r of a unit couple at n is
:math:`H_{r,n} = \eta_{\min(r,n)} + \sum_j \kappa_j [x_r > c_j][x_n > c_j]`.
A translation :math:`z_0` changes nothing below and is left out.

With shear deformation (a vehicle with ``kga``), :math:`z'` above is the
rotation of the sections and :math:`\rho^T`, :math:`H` keep their meaning
(couples shear nothing); the deflection gains :math:`\int V / \kappa G A`,
and the angle of attack follows the slope of the centreline,
:math:`z'_r + (g^-_r V(x_r^-) + g^+_r V(x_r^+)) / 2`
(:mod:`lvlib.structure.influence`, :meth:`lvlib.structure.beam.SparseBeam.centreline`).
The axial loads shear the beam in Engesser's reading (the string loads
are transverse station loads, so the section is sheared by the force normal
to the deformed axis) and the thrust follows the tail's section, as in
:func:`lvlib.structure.thrust.modes_under_thrust`.
Rotary inertia does not enter: the steady pull-up turns no section with an
angular acceleration, and the flexible margin's pitch relief uses the
point masses' I_cg (the sections' own pitch inertias, sum J / I_cg, are
left out).

The bending moment (nose-up sense; :math:`EI z'' = M`) at a section x of the
loads forward of it is

.. math::

    M(x) = \sum_{n: x_n > x} \big[ G_n (x_n - x) + c_n
           + p_n (z_n - z(x)) \big],

the last term being the moment of the axial station loads :math:`-p_n`
(along -x) acting at the displaced stations.  Per station

.. math::

    p_n = m_n a_x + q\,d_n, \qquad a_x = \frac{T - q D}{M}, \qquad
    D = \sum_n d_n,

with :math:`d_n` the drag :math:`(C_D S)_n` (the base drag added at station
0) and T the thrust at station 0.  The compression of segment k (between
stations k and k+1) is :math:`P_k = \sum_{n>k} p_n`; it is zero forward of
the nose and :math:`T - p_0` just forward of the tail.  With z linear between
stations (the chord), the axial moment is, by summation by parts,
exactly the moment of equivalent transverse station loads

.. math::

    g_n = P_{n-1}\varphi_{n-1} - P_n \varphi_n, \qquad
    \varphi_k = \frac{z_{k+1} - z_k}{x_{k+1} - x_k}, \qquad P_{-1} = 0,

i.e. :math:`g = K z` with K the symmetric tridiagonal string matrix
(:math:`K_{nn} = P_{n-1}/h_{n-1} + P_n/h_n`, :math:`K_{n,n+1} = -P_n/h_n`):
a negative geometric stiffness in compression.  Its rows sum to zero (the
axial loads have no z component); for a rigid rotation it gives
:math:`g_0 = -\theta P_0`, :math:`g_n = \theta p_n`.  Its continuous limit is
:math:`(P z')'`.  The thrust acts along the tail's axis, a follower force:
its z component at station 0 is :math:`T \theta_0`.

Aerodynamics at station n: the local angle of attack, lift and couple are

.. math::

    \alpha_n = z'_n - \lambda_{cf} \frac{(x_n - x_{cg}) a_z}{U^2}, \qquad
    L_n = q C_n \alpha_n, \qquad c_n = q s_n \alpha_n,

with :math:`C_n = (C_{N_\alpha} S)_n`, :math:`s_n` the couple coefficient
(``cma_s``) and the pitch rate :math:`\Omega = a_z / U` of the steady
pull-up of normal acceleration :math:`a_z` (its crossflow lowers the angle
forward of the centre of gravity).  The net transverse load is

.. math::

    G = L - m a_z + K z + T \theta_0 e_0 + g^{ax} a_z,

with :math:`g^{ax}` the transverse component of the axial loads, per unit
:math:`a_z` (below), and the vehicle is in equilibrium when
:math:`\sum G = 0` and :math:`\sum x_n G_n + \sum c_n = 0` (no reaction at
the clamp).

Where the axial loads point
---------------------------
In the steady pull-up (constant path curvature, no angular acceleration)
the body turns at :math:`\Omega = a_z / U`; station n moves with the
centre of gravity's velocity U (along x) plus :math:`\Omega (x_n - x_{cg})`
along z, so its relative wind is turned from the centre of gravity's by
:math:`\epsilon_n = (x_n - x_{cg}) a_z / U^2` (the same angle that lowers
its angle of attack).  Its acceleration is the centre of gravity's,
:math:`a_x` along x and :math:`a_z` along z, plus
:math:`\dot\Omega \times r = 0` and the centripetal
:math:`-\Omega^2 (x_n - x_{cg})` along x, second order in :math:`a_z`
and dropped with every other second-order term.  So, to first order:

* the **axial inertia** :math:`-m_n a_x` acts along -x (the centre of
  gravity's acceleration): no transverse component;
* the **drag** acts along the station's own relative wind,
  :math:`-q d_n (1, \epsilon_n)`: a transverse load
  :math:`-q d_n (x_n - x_{cg}) a_z / U^2` (the base drag at station 0
  included), i.e. :math:`g^{ax}_n = -\lambda_{cf} q d_n (x_n - x_{cg})/U^2`.
  This is ``model="pull-up"``, the default;
* NASA's LAR-12004 resolves every axial load, inertia and drag, along the
  tail's velocity, :math:`\epsilon_0 = -x_{cg} a_z / U^2`:
  :math:`g^{ax}_n = \lambda_{cf} x_{cg} p_n / U^2` with
  :math:`p_n = m_n a_x + q d_n` (``model="lar12004"``; the base drag is
  kept, which the program's axial force leaves out);
* lvlib before December 2026 resolved them along the centre of gravity's
  velocity: :math:`g^{ax} = 0` (``model="cg"``).

Without the crossflow (:math:`\lambda_{cf} = 0`) the three are one.  On
the NASA sample deck the pull-up reading puts q_div 0.55 % above the cg
reading and LAR-12004's 0.41 % below it (``tests/validation`` checks each
against the shooting solution of its own continuous equations).

Eliminating the rigid root
--------------------------
At q = 0 a rigid rotation is always an equilibrium (with thrust, the tilted
thrust is balanced by the lateral acceleration :math:`a_z = T\theta_0/(M
\beta)`, :math:`\beta = 1` but for LAR-12004's reading, where the
transverse axial load :math:`\lambda_{cf} x_{cg} T \mu / U^2` of the
tail's direction makes it :math:`\beta = 1 - \lambda_{cf} x_{cg} T / (M
U^2)`).  Substituting :math:`a' = a_z - \theta_0 T / (M\beta)` and
:math:`\psi = q\theta_0` (every remaining :math:`\theta_0` term carries a
factor q) removes that root exactly.  Written below for :math:`g^{ax} = 0`;
the other readings add :math:`-g^{ax}` to the a' column and
:math:`-T/(M\beta)` times its part proportional to q to the psi column
(:func:`_pencil`).  With :math:`\mu = m/M`, :math:`\delta = d - \mu D`,
:math:`w = 1 - \lambda_{cf} (x - x_{cg}) T / (M U^2)` and
:math:`K = T K_\mu + q K_\delta`, the unknowns :math:`v = (G, c, \psi, a')`
satisfy :math:`(N_0 + q N_1) v = 0`:

.. math::

    \begin{aligned}
    G - q C (\rho G + H c) - K(\sigma G + \rho^T c)
      - \psi (w C + \delta) + (m + q\lambda_{cf} C \Delta / U^2) a' &= 0,\\
    c - q s (\rho G + H c) - \psi\, w s
      + q \lambda_{cf} s \Delta a' / U^2 &= 0,\\
    \textstyle\sum G = 0, \quad \sum x G + \sum c &= 0,
    \end{aligned}

with :math:`\Delta = x - x_{cg}` (diagonal products implied).  With drag
linear in q and the thrust fixed this is a linear pencil: the divergence
dynamic pressure is the smallest q > 0 with :math:`\det(N_0 + q N_1) = 0`,
found as :math:`1/\mu_{\max}` of :math:`-N_0^{-1} N_1` (positive real
:math:`\mu`).  With T = 0, no drag, no crossflow and no couple it is lvlib's
classical problem (:mod:`lvlib.stability.classical`), whose condensed
operator has a closed form: :func:`flight_stability` uses it there
(:data:`CLASSICAL_CLOSED_FORM`), and every root, of either construction,
comes from one driver (:func:`lvlib.stability.roots.find_root`).  The same
pencil, affine in other parameters at a fixed q, gives

* ``lift_multiplier_div``: the multiplier K1 of the lift C over a station
  range (not of the couple s, which uses the lift slope without K1) at which
  the vehicle diverges at the flight q (the real root nearest 1);
* ``critical_thrust_N``: the smallest T > 0 at which it diverges at the
  flight q, drag held;
* ``critical_tail_axial_force_N``: with every axial load (thrust, drag, base
  drag and axial inertia; hence the whole distribution P(x) and the follower
  thrust) scaled by one factor k from the flight condition's, the compression
  at x = 0+, :math:`k (T - q d_{base})`, at the smallest k > 0 that diverges.
  When the flight condition has no axial load the shape of a thrust alone
  (uniform acceleration) is used.

Static margins
--------------
For the flexible margin the tail slope is held at :math:`\theta_0 = 1` and
the out-of-balance moment is taken by a pitch acceleration
:math:`\ddot\theta` (d'Alembert load :math:`-m_n \ddot\theta (x_n - x_{cg})`),
as in :mod:`lvlib.stability.classical`.  The axial inertia has no moment about the
displaced centre of gravity, so the moment of all the other loads about it is
:math:`\ddot\theta I_{cg}`, and

.. math::

    x_{sm} = -\frac{\ddot\theta I_{cg}}{q \sum_n C_n \alpha_n} .

It is zero exactly where a trimmed equilibrium exists (q = q_div), and with
the classical terms only it is lvlib's :math:`x_{cg} - \sum x C \alpha /
\sum C \alpha`.  The rigid margin with all the q-independent terms is

.. math::

    x_{sm,rig} = \frac{\sum_n C_n (x_{cg} - x_n) - \sum_n s_n
                 - \sum_n d_n (x_n - x_{cg})}{\sum_n C_n},

the couple entering with a minus sign (a nose-up couple per unit angle
destabilises) and the drag at the displaced stations adding a nose-up moment
forward of the centre of gravity.  The crossflow is a rate term (it scales
with :math:`q / (M U^2)`) and is left out of the rigid margin; it is in the
flexible one.

Pitch inertia :math:`I_{cg} = \sum m_n (x_n - x_{cg})^2` (point masses).
The rigid short period is undamped:
:math:`\omega_{sp} = \sqrt{q \sum C\, x_{sm,rig} / I_{cg}}`; pitch damping,
the crossflow's rate terms and the coupling with the normal force are left
out.

LAR-12004's generalized static margin, as defined by the program (K1_act = 1):

.. math::

    X_{GSM} = \frac{(1 - K_{1,div}) \sum_{range} C_n (x_{cg} - x_n)
              - \sum_n s_n}{\sum_n C_n} .

For a stiff vehicle :math:`K_{1,div}` tends to the multiplier that makes the
rigid margin (with s) vanish, so that :math:`X_{GSM} \to x_{sm,rig} -
\sum s / \sum C`: the couple is counted twice, once through
:math:`K_{1,div}` and once explicitly.  The explicit term has the same sign
as in the rigid margin; it is the double count, not the sign, that makes
:math:`X_{GSM}` differ from the margin when s is on.

Vibration under thrust
----------------------
At q = 0 with thrust T and inertia loads :math:`\omega^2 m z`, substituting
:math:`\zeta' = \omega^2 z_0 + \theta_0 T / M` and
:math:`\vartheta = \omega^2 \theta_0` removes the rigid roots and leaves
:math:`A v = \omega^2 B v` with :math:`v = (G, \zeta', \vartheta)`,
:math:`A = [[I - T K_\mu \sigma, -m, -m x]; [1^T, 0, 0]; [x^T, 0, 0]]` and
:math:`B = [[m \sigma, 0, 0]; 0; 0]`; the p - 2 finite eigenvalues are the
elastic modes.  The follower thrust makes A unsymmetric: frequencies may
become complex (flutter), which is reported.
"""

from __future__ import annotations

import contextlib
import math
import warnings
import weakref
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg.lapack
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import ArrayLike

from .._numerics import (
    GMRES_ACCEPT,
    GMRES_RTOL,
    RCOND_MIN,
    TRIVIAL_MULTIPLIER_TOL,
    ZERO_TOL,
    check_lift,
    check_q,
)
from ..accuracy import FLIGHT_CONTINUOUS_RTOL
from ..errors import AccuracyWarning, VehicleDataError
from ..model import Vehicle, scale_lift
from ..model.limit import continuous
from ..model.vehicle import check_flight_scales, crossflow_factor
from ..structure.beam import SparseBeam
from .classical import LENGTH_FRACTION, NO_TAIL_PANEL, ClassicalTrim
from .roots import (
    ARNOLDI_SHIFT_FIRST,
    DENSE_MAX,
    DIVERGENCE_BEYOND,
    Condensed,
    Root,
    below,
    dense_path,
    find_root,
    shifted_probe,
    smallest_positive,
)

__all__ = ["AXIAL_MODELS", "FlightStability", "flight_stability", "resolve_terms"]

#: Where the axial loads point in the pull-up (module docstring): "pull-up"
#: (derived: the drag along each station's relative wind, the inertia along
#: the acceleration of the centre of gravity), "lar12004" (NASA's program:
#: every axial load along the tail's velocity) and "cg" (every axial load
#: along the centre of gravity's velocity, lvlib's reading before 2026-12).
AXIAL_MODELS = ("pull-up", "lar12004", "cg")

#: With every powered-flight term off (no thrust, drag, crossflow or body
#: couple) the pencil is the classical trim problem, and flight_stability
#: takes its q_div and flexible margin from the classical condensation
#: (:class:`~lvlib.stability.classical.ClassicalTrim`, the same roots at a
#: tenth of the cost); False sends them to the sparse pencil (the tests that
#: hold the two to one answer).
CLASSICAL_CLOSED_FORM = True

#: Beyond this many stations the LU of the margin system is LAPACK's banded
#: one in station order (:class:`_BandedLU`); up to it, SuperLU's.
#: ``math.inf`` selects SuperLU at every size (benchmarks).
BANDED_MIN = DENSE_MAX

#: The flexible margin is solved by GMRES
#: preconditioned with the divergence pencil's LU (:func:`_margin_gmres`)
#: while q is at most this fraction of q_div (nearer, the system nears
#: singularity and the direct solve is kept), in at most MARGIN_GMRES_MAXITER
#: solves and a few refinement steps; else directly.
MARGIN_GMRES_INDEX = 0.9
#: ... and from this many stations: below, GMRES is not faster than the
#: direct solve (RAM III with thrust: 5.8 against 5.6 ms at p = 497, 10.9
#: against 13.4 ms at 1985, 48 against 86 ms at 19,841).  From this many
#: stations, too, the divergence pencil is factored at the flight q
#: (:func:`_divergence_pencil`), and the margin is then a rank-2 change of
#: that LU rather than a GMRES solve; below, :func:`_flight_pencil` factors it
#: at q where the q_div search costs no more so, and the margin is that
#: rank-2 change there too (never GMRES below this many stations).
MARGIN_GMRES_MIN = 1000
MARGIN_GMRES_MAXITER = 20
#: Its refinement: the relative tolerance of each step's correction (which
#: must reach MARGIN_REFINE_ACCEPT: its right side is the residual, at the
#: level of the solves' own errors), at most MARGIN_REFINE_STEPS steps, until
#: one moves the margin by at most MARGIN_REFINE_TOL relative (the order of
#: the margin's own sensitivity to its data at p = 96,876: entries perturbed
#: by one ulp move the direct solve's by 1e-11 to 1e-10).
MARGIN_REFINE_RTOL = 1e-6
MARGIN_REFINE_ACCEPT = 1e-3
MARGIN_REFINE_STEPS = 2
MARGIN_REFINE_TOL = 1e-10

#: SuperLU's panel (the columns its symbolic and numeric factorisation take
#: together) from LU_PANEL_MIN rows: one column.  These pencils have about
#: seven nonzeros per column of L + U, so a panel saves no BLAS work and its
#: bookkeeping is what costs: the LU of the divergence pencil at p = 96,876
#: takes 0.15 s against 0.23 s with SuperLU's default panel (COLAMD), and at
#: 1923 stations 2.1 against 3.6 ms (benchmarks/README.md); below about 300
#: stations the two are equal.  LU_PANEL_MIN is 5 MARGIN_GMRES_MIN rows (the
#: divergence pencil of 1000 stations), above the golden outputs' meshes,
#: which keep SuperLU's defaults and their arithmetic.
LU_PANEL_SIZE = 1
LU_PANEL_MIN = 5 * MARGIN_GMRES_MIN
#: From this many stations the divergence pencil's LU is SuperLU's with the
#: unknowns in station order (:func:`_station_columns`: COLAMD's order,
#: without COLAMD's 0.06 s at p = 96,876); ``math.inf``: COLAMD at every
#: size (benchmarks, tests).
LU_STATION_ORDER_MIN = MARGIN_GMRES_MIN


@dataclass(frozen=True)
class FlightStability:
    """Static aeroelastic stability of a vehicle with LAR-12004's terms.

    Attributes
    ----------
    q_div_Pa : float or None
        Smallest divergence dynamic pressure > 0 [Pa]; None if none.
    q_Pa : float or None
        Flight dynamic pressure [Pa].
    q_over_q_div : float or None
        Stability index (0 when the vehicle does not diverge).
    static_margin_rigid_m : float
        Rigid margin with the couple and drag moments [m].
    static_margin_flexible_m : float or None
        Flexible margin at the flight q with every active term [m].
    x_cg_m, x_cp_m : float
        Centre of gravity and rigid centre of pressure of the lift, in the
        vehicle's coordinates [m].
    length_m : float
        Vehicle length [m].
    total_mass_kg : float
        Total mass [kg].
    pitch_inertia_kgm2 : float
        Pitch moment of inertia about the centre of gravity [kg m^2].
    short_period_rad_s : float or None
        Rigid undamped short-period frequency at q [rad/s]; None without q
        or when the rigid margin is not positive.
    lift_multiplier_div : float or None
        Multiplier K1 of the lift over ``lift_multiplier_range_m`` (not of the
        body couple, which uses the lift slope without K1) that makes the
        vehicle diverge at q; None without q or without a real root.
    lift_multiplier_range_m : tuple of float
        The x range [m] of the multiplied stations: of a lumped vehicle the
        first and last station on the range asked for (station 0's x twice
        by default), of a distributed one the range asked for, within the
        vehicle.
    generalized_static_margin_m : float or None
        LAR-12004's X_GSM [m]; None when ``lift_multiplier_div`` is None.
    critical_thrust_N : float or None
        Smallest thrust > 0 at which the vehicle diverges at q [N]; None if
        there is none (or no q).  It is the smallest positive root T of
        det N(q; T) = 0, found among all the roots of that linear pencil, not
        by a search in a window.
    critical_tail_axial_force_N : float or None
        Compression at x = 0+ at which it diverges at q, the axial load
        distribution's shape held [N]; None if none.
    tail_axial_force_N : float
        Compression at x = 0+ at the flight condition, T - q (C_D S)_base [N].
    critical_thrust_searched_N, critical_tail_axial_force_searched_N : float or None
        Where the critical value is None: the magnitude [N] up to which every
        root of its pencil was examined, so that "none" means "no divergence
        at q for any thrust (or tail force) up to this": roots beyond it are
        those whose eigenvalue is at or below ZERO_TOL = 1e-10 of the largest
        (:data:`lvlib._numerics.ZERO_TOL`: at infinity to the search), or
        were not computed (then an AccuracyWarning says so); inf when the
        pencil does not depend on the thrust at all.  None without q.
    thrust_N : float
        Thrust used [N].
    terms : dict
        Which terms were on: ``thrust``, ``drag``, ``crossflow``,
        ``body_moment``, ``joints``, and ``speed_m_s``.
    error_estimate : dict or None
        For a distributed vehicle's continuous limit: the estimated absolute
        error of every extrapolated field (same names), ``n_stations`` of the
        finest mesh and ``rtol``.
    """

    q_div_Pa: float | None
    q_Pa: float | None
    q_over_q_div: float | None
    static_margin_rigid_m: float
    static_margin_flexible_m: float | None
    x_cg_m: float
    x_cp_m: float
    length_m: float
    total_mass_kg: float
    pitch_inertia_kgm2: float
    short_period_rad_s: float | None
    lift_multiplier_div: float | None
    lift_multiplier_range_m: tuple[float, float]
    generalized_static_margin_m: float | None
    critical_thrust_N: float | None
    critical_tail_axial_force_N: float | None
    tail_axial_force_N: float
    thrust_N: float
    terms: dict
    critical_thrust_searched_N: float | None = None
    critical_tail_axial_force_searched_N: float | None = None
    error_estimate: dict | None = None

    @property
    def length_criterion_m(self) -> float:
        """L / 15 [m]."""
        return self.length_m * LENGTH_FRACTION


# -- the discrete model -----------------------------------------------------------


@dataclass(frozen=True)
class _Terms:
    C: np.ndarray  # lift coefficients (C_N_alpha S)_n [m^2/rad]
    s: np.ndarray | None  # couple coefficients [m^3/rad], None: off
    d: np.ndarray  # drag (C_D S)_n with the base drag at station 0 [m^2]
    T: float  # thrust [N]
    lam: float  # crossflow: lambda_cf / U^2 [s^2/m^2]
    model: str = "pull-up"  # the direction of the axial loads (AXIAL_MODELS)


class _Layout:
    """Where the unknowns and rows of the trim pencil and the margin system sit.

    Unknowns: the station loads G (p), the couples c (p, with the body
    moment), the beam block of :class:`~lvlib.structure.beam.SparseBeam`
    (shears, moments, slopes z' and deflections z: 4p - 2) and the two
    closure unknowns last.  Rows: the load rows of G and c, the beam rows,
    and the two equilibrium rows (sum G = 0, sum x G + sum c = 0) last.

    The entries of every matrix of the pencils and the margin system fall in
    named blocks (:data:`_BLOCKS`) whose places do not depend on q or on the
    terms' values: :meth:`matrix` puts the blocks' values into the CSC
    pattern of those blocks, made once per layout and set of blocks (the
    sparse assembly from COO triplets cost more than the LU of the pencil
    at the NASA deck's coarse meshes).  One layout per beam and couples
    (:func:`_layout`).
    """

    def __init__(self, beam: SparseBeam, couples: bool) -> None:
        p = beam.p
        self.p = p
        self.c = p if couples else None
        self.beam = p + (p if couples else 0)
        self.n = self.beam + beam.n_unknowns + 2
        self.slope = self.beam + beam.slope(np.arange(p))
        self.deflection = self.beam + beam.deflection(np.arange(p))
        # the centreline slope (the angle of attack's): z', and the shear strain
        self.angle = beam.centreline(self.beam)
        # weakly: the layout is cached for the beam (_LAYOUTS), which a strong
        # reference from its value would keep alive for ever (the beam's
        # lru-cached relations keep at most the last four beams alive)
        self._beam = weakref.ref(beam)
        self._places: dict[str, tuple[np.ndarray, np.ndarray]] | None = None
        self._patterns: dict[tuple[str, ...], tuple] = {}

    def alpha(self, v: np.ndarray) -> np.ndarray:
        """The centreline slope at every station of the solution ``v``."""
        r, c, w = self.angle
        return np.bincount(r, weights=w * v[c], minlength=self.p)

    def places(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(rows, columns) of every block (:data:`_BLOCKS`) of this layout."""
        if self._places is None:
            beam, p, n = self._beam(), self.p, self.n
            st, k = np.arange(p), np.arange(p - 1)
            ar, ac, _ = self.angle
            br, bc, _ = beam.relations(self.beam, 0, self.c)
            # the string stiffness on the load rows and the deflections: its
            # diagonal, then the entries above and below it (_string_values)
            sr = np.concatenate([st, k, k + 1])
            sc = self.deflection[np.concatenate([st, k + 1, k])]
            er = np.array([n - 2, n - 2, n - 1])
            ec = np.array([0, self.beam + beam.V(0), self.beam + beam.Mo(0)])
            nl = self.beam
            places = {
                "identity": (st, st),
                "lift": (ar, ac),
                "string": (sr, sc),
                "beam": (br, bc),
                "equilibrium": (er, ec),
                "closure": (
                    np.tile(np.arange(nl), 2),
                    np.repeat(np.array([n - 2, n - 1]), nl),
                ),
            }
            if self.c is not None:
                places["couple"] = (p + ar, ac)
                places["couple identity"] = (p + st, p + st)
                places["equilibrium"] = (
                    np.append(er, n - 1),
                    np.append(ec, p),
                )
            if self.p > PATTERN_MAX:  # made for each matrix (PATTERN_MAX)
                return places
            self._places = places
        return self._places

    def matrix(self, values: dict[str, np.ndarray]) -> scipy.sparse.csc_array:
        """The CSC matrix whose blocks (the keys of ``values``, in the order of
        :data:`_BLOCKS`) hold ``values``, every entry of them explicit (zeros
        too: the lift's entries at q = 0 are in N0's pattern, which COLAMD
        needs, :class:`_Equilibrated`); OverflowError when one is not
        finite."""
        names = tuple(b for b in _BLOCKS if b in values)
        vals = np.concatenate([values[b] for b in names])
        if not np.isfinite(vals).all():
            raise OverflowError("the powered-flight system is not finite")
        if self.p > PATTERN_MAX:  # from COO triplets (the same matrix)
            places = self.places()
            rows = np.concatenate([places[b][0] for b in names])
            cols = np.concatenate([places[b][1] for b in names])
            return scipy.sparse.csc_array((vals, (rows, cols)), shape=(self.n, self.n))
        pattern = self._patterns.get(names)
        if pattern is None:
            pattern = self._patterns[names] = self._pattern(names)
        indices, indptr, order = pattern
        return scipy.sparse.csc_array(
            (vals[order], indices, indptr), shape=(self.n, self.n)
        )

    def _pattern(self, names: tuple[str, ...]):
        """The CSC indices and index pointer of the blocks ``names``, and
        where each of their concatenated values goes (no block shares an
        entry with another or with itself)."""
        places = self.places()
        rows = np.concatenate([places[b][0] for b in names])
        cols = np.concatenate([places[b][1] for b in names])
        n = self.n
        key = cols.astype(np.int64) * n + rows
        order = np.argsort(key, kind="stable")
        key = key[order]
        if key.size > 1 and not (np.diff(key) > 0).all():  # pragma: no cover
            raise AssertionError("two entries of the trim pencil share a place")
        indices = (key % n).astype(np.int32)
        indptr = np.searchsorted(key // n, np.arange(n + 1)).astype(np.int32)
        return indices, indptr, order


#: The blocks of the trim pencil's and the margin system's entries
#: (:meth:`_Layout.matrix`): the identity of the load rows G, the lift
#: -q C z' (the centreline slope), the string stiffness -K z, the couple
#: rows' -q s z' and identity, the beam recurrences, the equilibrium rows and
#: the two closure columns on the load rows.
_BLOCKS = (
    "identity",
    "lift",
    "string",
    "couple",
    "couple identity",
    "beam",
    "equilibrium",
    "closure",
)

#: Up to this many stations :meth:`_Layout.matrix` keeps the CSC pattern of
#: each set of blocks; beyond, it converts COO triplets each time, as scipy
#: does (the same matrix): there the conversion is a small part of the LU's
#: cost, while the patterns' index arrays would be held with the beam (about
#: 60 MB at 96,876 stations, where the argsort that makes them costs as much
#: as the conversion); so are the blocks' places.
PATTERN_MAX = MARGIN_GMRES_MIN

#: One layout per beam and couples (:func:`_layout`); dropped with the beam.
_LAYOUTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _layout(beam: SparseBeam, couples: bool) -> _Layout:
    """The :class:`_Layout` of ``beam`` with or without couple rows, made
    once (its patterns serve every matrix of that beam)."""
    per_beam = _LAYOUTS.setdefault(beam, {})
    lay = per_beam.get(couples)
    if lay is None:
        lay = per_beam[couples] = _Layout(beam, couples)
    return lay


def _string_values(beam: SparseBeam, p_load: np.ndarray) -> np.ndarray:
    """-K of the axial station loads ``p_load`` in the order of the layout's
    "string" block: the diagonal -(k_{n-1} + k_n), then +k_k above and below
    it (:func:`lvlib.structure.beam.string_coefficients`)."""
    k = beam.string_coefficients(p_load)
    diag = np.empty(beam.p)
    diag[0], diag[-1] = k[0], k[-1]
    diag[1:-1] = k[1:] + k[:-1]
    return np.concatenate([-diag, k, k])


def _assemble(
    beam: SparseBeam,
    t: _Terms,
    q: float,
    q_part: bool = False,
    along: _Terms | None = None,
):
    """What the trim pencil and the margin system share (one assembly).

    Returns the values of every block except the two closure columns (a
    dict by block, :meth:`_Layout.matrix`),
    the layout, the normal-acceleration column of the load rows as its
    constant and q parts (inertia m, the crossflow's lift and the axial loads'
    transverse component), the axial station loads and the relative drag
    delta.  With ``q_part`` the blocks are those of the q-dependent entries
    only, per unit q (the lift's and the couple's, the drag's string
    stiffness): the parameter part of a pencil assembled as it is, not as the
    difference of two assemblies (which lost the drag's and the lift's digits
    to the thrust's: eps T / (q d) relative).

    With ``along`` (a :class:`_Terms` holding a direction dT, dd, dC, ds of
    the parameters at the same q; ``s`` None for ds = 0), the blocks are
    those of the derivative of the shared rows along it, and the loads are
    :func:`_loads`' along it.  Every entry of these rows is linear in (T, d,
    C, s) jointly, or independent of them: the lift -q C z' and couple
    -q s z' entries, and the string stiffness K(p) with p = T mu + q delta(d)
    linear in (T, d); the identity, beam and equilibrium rows depend on
    none.  So the derivative is the same linear forms evaluated at the
    direction, assembled directly (no difference of two assemblies, whose
    digits the larger of the two would take): -q dC z', -q ds z' and
    K(dT mu + q delta(dd)).
    """
    p = beam.p
    lay = _layout(beam, t.s is not None)
    if along is not None:
        (acc0, acc1), pl, delta = _loads(beam, t, q, along=along)
        K = _string_values(beam, pl)
        C, s, qq = along.C, along.s, q
    else:
        (acc0, acc1), pl, delta = _loads(beam, t, q)
        K = _string_values(beam, delta if q_part else pl)
        C, s, qq = t.C, t.s, 1.0 if q_part else q
    part = q_part or along is not None
    ar, _, aw = lay.angle
    blocks = {"lift": -qq * C[ar] * aw, "string": K}
    if not part:
        blocks["identity"] = np.ones(p)
    if lay.c is not None:
        if s is not None:
            blocks["couple"] = -qq * s[ar] * aw
        if not part:
            blocks["couple identity"] = np.ones(p)
    if part:
        return blocks, lay, (acc0, acc1), pl, delta
    blocks["beam"] = beam.relations(lay.beam, 0, lay.c)[2]
    # equilibrium: sum G = G_0 + V_0, sum x G + sum c = M_0 + c_0
    blocks["equilibrium"] = np.ones(3 if lay.c is None else 4)
    return blocks, lay, (acc0, acc1), pl, delta


def _loads(beam: SparseBeam, t: _Terms, q: float, along: _Terms | None = None):
    """The load rows' normal-acceleration column as its constant and q parts
    (inertia m, the crossflow's lift and the axial loads' transverse
    component, moved to the left), the axial station loads p_n and the
    relative drag delta (:func:`_assemble`).

    With ``along`` (a direction of (T, d, C, s), :func:`_assemble`): their
    derivatives along it.  Each is linear in (T, d, C, s) but for the
    inertia m, which depends on none of them: p_n = T mu + q delta (d
    p_n = dT mu + q delta(dd)), the crossflow's lift C cf, the pull-up's drag
    d cf, LAR-12004's -lambda x_cg (T mu + q delta) and the couple's s cf.
    So the derivative is the same forms at the direction, m left out; the
    layout (whether there are couple rows) is ``t``'s.
    """
    p, m = beam.p, beam.m
    u = t if along is None else along
    mu = m / beam.M
    delta = u.d - mu * u.d.sum()
    pl = u.T * mu + q * delta  # axial station loads p_n
    cf = t.lam * beam.dx  # crossflow per unit a'
    n_load = p if t.s is None else 2 * p
    # the normal-acceleration column, acc0 + q acc1: inertia, the crossflow's
    # lift, and the transverse component of the axial loads in the pull-up
    # (module docstring, "Where the axial loads point"), moved to the left
    acc0, acc1 = np.zeros(n_load), np.zeros(n_load)
    if along is None:
        acc0[:p] = m
    acc1[:p] = u.C * cf
    if t.model == "pull-up":  # drag along each station's relative wind
        acc1[:p] += u.d * cf
    elif t.model == "lar12004":  # every axial load along the tail's velocity
        acc0[:p] -= t.lam * beam.x_cg * u.T * mu
        acc1[:p] -= t.lam * beam.x_cg * delta
    if t.s is not None and u.s is not None:
        acc1[p:] = u.s * cf
    return (acc0, acc1), pl, delta


def _matrix(blocks: dict, lay: _Layout, closure: tuple[np.ndarray, np.ndarray]):
    """The sparse matrix of the shared rows and the two closure columns."""
    return lay.matrix({**blocks, "closure": np.concatenate(closure)})


def _pencil(beam: SparseBeam, t: _Terms, q: float) -> scipy.sparse.csc_array:
    """N(q) of the module docstring (load rows G, [c]; psi, a' last).

    The tail slope theta_0 and the normal acceleration a_z enter the load
    rows through columns linear in q, c_theta(q) = -(q C + p) and
    c_a(q) = acc(q) (and -q s, acc on the couple rows).  At q = 0 they are
    proportional, c_theta(0) = -k c_a(0) with k = T / (M beta) (the rigid
    root); with a' = a_z - k theta_0 and psi = q theta_0 the psi column is
    the q-part of c_theta + k c_a, and the a' column is c_a.
    """
    blocks, lay, (acc0, acc1), _, delta = _assemble(beam, t, q)
    p = beam.p
    psi = _rigid_k(beam, t) * acc1
    psi[:p] -= t.C + delta
    if t.s is not None:
        psi[p:] -= t.s
    return _matrix(blocks, lay, (psi, acc0 + q * acc1))


def _pencil_parts(beam: SparseBeam, t: _Terms):
    """N0 and N1 of N(q) = N0 + q N1 (:func:`_pencil`), each assembled
    directly (the psi column is q-independent; the a' column's q part is
    acc1)."""
    N0 = _pencil(beam, t, 0.0)
    blocks, lay, (_, acc1), _, _ = _assemble(beam, t, 1.0, q_part=True)
    return N0, _matrix(blocks, lay, (np.zeros_like(acc1), acc1))


def _rigid_k(beam: SparseBeam, t: _Terms) -> float:
    """k = T / (M beta) of the rigid root (:func:`_pencil`)."""
    beta = 1.0 - (t.lam * beam.x_cg * t.T / beam.M if t.model == "lar12004" else 0.0)
    return t.T / (beam.M * beta)


def _pencil_part(
    beam: SparseBeam, t: _Terms, q: float, along: _Terms
) -> scipy.sparse.csc_array:
    r"""The derivative of :func:`_pencil`'s N(q) at ``t`` along a direction
    ``along`` of the parameters (dT, dd, dC, ds; :func:`_assemble`), at the
    same q, assembled directly.

    The shared rows are linear in (T, d, C, s) (:func:`_assemble` with
    ``along``); so is the a' column acc0 + q acc1 (:func:`_loads`), whose
    part is d acc0 + q d acc1.  The psi column is
    :math:`k\,\mathrm{acc}_1 - (C + \delta) - s` (the couple rows: k times
    their acc1, less s) with k = T / (M beta): along :math:`t + \epsilon
    u` it is :math:`(k + \epsilon\,dk)(\mathrm{acc}_1 + \epsilon\,
    d\mathrm{acc}_1) - \ldots`, so its first derivative is :math:`dk\,
    \mathrm{acc}_1 + k\,d\mathrm{acc}_1 - (dC + \delta(dd)) - ds` and the
    second-order term :math:`\epsilon^2 dk\,d\mathrm{acc}_1`.  N is affine
    along the direction where that term vanishes: dk = 0 (the lift, K1) or
    d acc1 = 0 (the thrust alone); a direction with both (the axial loads
    scaled together with the crossflow and the pull-up's drag) is refused
    (:func:`_in_axial`).  dk = dT / M needs beta = 1: LAR-12004's beta
    depends on T, so a direction with dT != 0 in that reading is
    :func:`_fixed_q_part`'s (refused here too).
    """
    if t.model == "lar12004" and along.T != 0:
        raise ValueError("the (psi, a') pencil is not affine in LAR-12004's T")
    blocks, lay, (da0, da1), _, _ = _assemble(beam, t, q, along=along)
    (_, acc1), _, _ = _loads(beam, t, q)
    p = beam.p
    k, dk = _rigid_k(beam, t), along.T / beam.M
    if dk != 0 and da1.any():
        raise ValueError("the (psi, a') pencil is not affine along this direction")
    psi = dk * acc1 + k * da1
    psi[:p] -= along.C + (along.d - beam.m / beam.M * along.d.sum())
    if t.s is not None and along.s is not None:
        psi[p:] -= along.s
    return _matrix(blocks, lay, (psi, da0 + q * da1))


def _fixed_q(beam: SparseBeam, t: _Terms, q: float) -> scipy.sparse.csc_array:
    """N at a fixed q > 0 with theta_0 and a_z themselves as the closure
    unknowns (columns c_theta(q) and c_a(q) of :func:`_pencil`).

    Affine in every parameter that enters the loads linearly (the thrust, the
    axial loads' scale, the lift multiplier), which the (psi, a') form is not
    when the rigid root's k = T / (M beta) depends on the thrust (LAR-12004's
    reading: beta is 1 - lambda x_cg T / (M U^2)).  Its determinant is the
    (psi, a') form's times q, so the roots at q > 0 are the same.
    """
    blocks, lay, (acc0, acc1), pl, _ = _assemble(beam, t, q)
    p = beam.p
    theta = np.zeros(lay.beam)
    theta[:p] = -(q * t.C + pl)
    if t.s is not None:
        theta[p:] = -q * t.s
    return _matrix(blocks, lay, (theta, acc0 + q * acc1))


def _fixed_q_part(
    beam: SparseBeam, t: _Terms, q: float, along: _Terms
) -> scipy.sparse.csc_array:
    """The derivative of :func:`_fixed_q`'s N at ``t`` along ``along``
    (:func:`_pencil_part`), assembled directly: N is affine in (T, d, C, s)
    in this form, its theta_0 column -(q C + p) (-q s on the couple rows)
    and a_z column acc0 + q acc1 linear in them (:func:`_loads`), so the
    part is -(q dC + dp), -q ds and d acc0 + q d acc1, with the shared rows'
    (:func:`_assemble` with ``along``)."""
    blocks, lay, (da0, da1), dpl, _ = _assemble(beam, t, q, along=along)
    p = beam.p
    theta = np.zeros(lay.beam)
    theta[:p] = -(q * along.C + dpl)
    if t.s is not None and along.s is not None:
        theta[p:] = -q * along.s
    return _matrix(blocks, lay, (theta, da0 + q * da1))


def _in_thrust(t: _Terms):
    """The form of N that is affine in the thrust, and its parameter part:
    the (psi, a') form of :func:`_pencil` (:func:`_pencil_part`), whose
    rigid-root substitution is exact at every thrust and keeps the problem
    well conditioned when T is large against q (the theta_0 and a_z columns
    are then parallel to 1e-7); for LAR-12004's reading, whose k = T / (M
    beta(T)) is not affine in T, :func:`_fixed_q` (:func:`_fixed_q_part`),
    searched only as far as :func:`_thrust_reach` allows."""
    if t.model == "lar12004":
        return _fixed_q, _fixed_q_part
    return _pencil, _pencil_part


def _in_axial(t: _Terms):
    """The form of N that is affine in the scale k of every axial load (T
    and d together), and its parameter part: :func:`_in_thrust`'s, but for
    the pull-up's reading with the crossflow, the drag and the thrust on,
    where the (psi, a') form's psi column k_rig acc1 = (k T / M)(C + k d)
    lambda (x - x_cg) is quadratic in k (:func:`_axial_pencil`): there
    :func:`_fixed_q`, searched as far as :func:`_thrust_reach` allows."""
    if t.model == "pull-up" and t.lam != 0 and t.T != 0 and t.d.any():
        return _fixed_q, _fixed_q_part
    return _in_thrust(t)


def _direction(
    t: _Terms, T: float = 0.0, d: np.ndarray | None = None, C: np.ndarray | None = None
) -> _Terms:
    """A direction (dT, dd, dC; ds = 0) of the parameters of ``t``, for the
    parameter parts (:func:`_assemble` with ``along``)."""
    return replace(
        t,
        T=float(T),
        d=np.zeros_like(t.d) if d is None else d,
        C=np.zeros_like(t.C) if C is None else C,
        s=None,
    )


def _scalings(S) -> tuple[np.ndarray, np.ndarray]:
    """Row then column scalings that make the largest |entry| of every row
    and column of the nonnegative sparse S equal to 1."""
    S = _canonical(S)
    cols = np.repeat(np.arange(S.shape[1]), np.diff(S.indptr))
    with np.errstate(divide="ignore"):
        rmax = np.zeros(S.shape[0])
        np.maximum.at(rmax, S.indices, S.data)
        r = np.where(rmax > 0, 1.0 / np.where(rmax > 0, rmax, 1.0), 1.0)
        cmax = np.zeros(S.shape[1])
        np.maximum.at(cmax, cols, S.data * r[S.indices])
        c = np.where(cmax > 0, 1.0 / np.where(cmax > 0, cmax, 1.0), 1.0)
    return r, c


def _canonical(A) -> scipy.sparse.csc_array:
    """A as a CSC array with sorted indices and no duplicates (no copy when
    it is one already, as every matrix assembled here is)."""
    if not isinstance(A, scipy.sparse.csc_array):
        A = scipy.sparse.csc_array(A)
    A.sum_duplicates()
    return A


def _scaled(A, r: np.ndarray, c: np.ndarray):
    """diag(r) A diag(c), as CSC (scaled in place of the data, the pattern
    kept)."""
    A = _canonical(A)
    cols = np.repeat(np.arange(A.shape[1]), np.diff(A.indptr))
    return scipy.sparse.csc_array(
        (A.data * r[A.indices] * c[cols], A.indices.copy(), A.indptr.copy()),
        shape=A.shape,
    )


def _positions(A, B) -> np.ndarray | None:
    """Where each entry of the canonical CSC B sits in the data of the
    canonical CSC A, or None when A's pattern does not hold B's."""
    n = np.int64(A.shape[0])
    key_a = np.repeat(np.arange(A.shape[1], dtype=np.int64), np.diff(A.indptr))
    key_a *= n
    key_a += A.indices
    key_b = np.repeat(np.arange(B.shape[1], dtype=np.int64), np.diff(B.indptr))
    key_b *= n
    key_b += B.indices
    pos = np.searchsorted(key_a, key_b)
    if pos.size and not (pos.max() < key_a.size and np.array_equal(key_a[pos], key_b)):
        return None
    return pos


def _equilibrated(A, B):
    """The pencil A + t B scaled by rows and columns (the roots do not move)."""
    e = _Equilibrated(A, B)
    return e.A, e.B


class _Equilibrated:
    """The pencil A + t B scaled by rows and columns, diag(r) (A + t B)
    diag(c), and the LU of its S = A + shift B (equilibrated), made when first
    asked for and kept: the divergence pencil's serves the flexible margin
    from :data:`MARGIN_GMRES_MIN` stations (:func:`_margin_gmres`).

    Without a shift the scalings are those of |A| + |B| and S is A; with one
    (the flight q: :func:`_divergence_pencil`), those of |A| + shift |B|, the
    matrix factored.  ``columns``: the order of the unknowns SuperLU factors
    S in (:func:`_station_columns`); None: COLAMD's (:func:`_lu`).
    """

    def __init__(
        self, A, B, shift: float = 0.0, columns: np.ndarray | None = None
    ) -> None:
        self.shift = float(shift)
        self.columns = columns
        self._pos = None
        if self.shift == 0:
            self.r, self.c = _scalings(abs(A) + abs(B))
        else:
            A, B = _canonical(A), _canonical(B)
            self._pos = _positions(A, B)
            if self._pos is None:
                self.r, self.c = _scalings(abs(A) + self.shift * abs(B))
            else:  # on A's pattern, without forming the sum
                data = np.abs(A.data)
                data[self._pos] += self.shift * np.abs(B.data)
                self.r, self.c = _scalings(
                    scipy.sparse.csc_array((data, A.indices, A.indptr), shape=A.shape)
                )
        self.A, self.B = _scaled(A, self.r, self.c), _scaled(B, self.r, self.c)
        self._lu = self._S = None

    @property
    def S(self):
        """The equilibrated A + shift B (A itself without a shift), on A's
        pattern: B's lies in it, and A's explicit zeros (the lift's entries
        at q = 0) stay in it, which COLAMD needs to find N0's order (without
        them SuperLU's factor of N(q) at p = 96,876 has 3 % more nonzeros
        and solves in twice the time)."""
        if self.shift == 0:
            return self.A
        if self._S is None:
            A, B = self.A, self.B
            if self._pos is None:  # B's pattern is not in A's
                self._S = _canonical(A + self.shift * B)
            else:
                data = A.data.copy()
                data[self._pos] += self.shift * B.data
                self._S = scipy.sparse.csc_array(
                    (data, A.indices, A.indptr), shape=A.shape
                )
        return self._S

    @property
    def lu(self):
        if self._lu is None:
            if self.columns is None:
                self._lu = _lu(self.S)
            else:
                self._lu = _lu(self.S, columns=self.columns)
        return self._lu


def _divergence_pencil(beam: SparseBeam, N0, N1, q: float | None) -> _Equilibrated:
    """The equilibrated divergence pencil N0 + t N1, shifted to the flight q
    where that pays: from :data:`MARGIN_GMRES_MIN` stations (ARPACK's path)
    and 0 < q, its LU is that of N(q), so that the flexible margin at q is a
    rank-2 change of it (:func:`_margin_gmres`) and the roots come from the
    shift-inverted operator (:func:`condensed`).  When N(q) is singular (q is
    a root), the pencil is not shifted.  From :data:`LU_STATION_ORDER_MIN`
    stations either LU is SuperLU's with the unknowns in station order
    (:func:`_station_columns`, COLAMD's order without COLAMD)."""
    columns = None
    if beam.p >= LU_STATION_ORDER_MIN and N0.shape[0] in (5 * beam.p, 6 * beam.p):
        # the layout's n: p loads G, [p couples c], 4p - 2 beam unknowns, 2
        columns = _station_columns(beam, N0.shape[0] == 6 * beam.p)
    if (
        q is not None
        and q > 0
        and beam.p >= MARGIN_GMRES_MIN
        and not dense_path(beam.p)
    ):
        pencil = _Equilibrated(N0, N1, shift=q, columns=columns)
        try:
            _ = pencil.lu
        except np.linalg.LinAlgError:
            pass
        else:
            return pencil
    return _Equilibrated(N0, N1, columns=columns)


def _flight_pencil(beam: SparseBeam, N0, N1, q: float | None) -> _Equilibrated:
    """The equilibrated divergence pencil of :func:`flight_stability`: from
    :data:`MARGIN_GMRES_MIN` stations :func:`_divergence_pencil`'s; below,
    factored at the flight q > 0 too (its LU that of N(q), which makes the
    flexible margin a rank-2 change of it, :func:`_flexible_margin`, instead
    of an LU of its own, and serves the critical loads' pencils,
    :func:`_reshifted_roots`), where the shifted search of q_div costs no
    more than the unshifted one: below
    :data:`~lvlib.stability.roots.ARNOLDI_SHIFT_FIRST` rows of the condensed
    operator both take LAPACK's eigenvalues; from it the shifted search asks
    ARPACK's probe of 4 eigenvalues first
    (:func:`~lvlib.stability.roots.shifted_probe`), which costs less than
    the unshifted search's LAPACK below
    :data:`~lvlib.stability.roots.ARNOLDI_FIRST` rows and its 8 ARPACK
    eigenvalues from it.
    When N(q) is singular (q is a root) the pencil is factored at 0.
    q_div's ``searched`` bound, which a shifted search reports differently
    (:func:`lvlib.stability.roots.find_root`), is not a result."""
    if beam.p >= MARGIN_GMRES_MIN or q is None or not q > 0:
        return _divergence_pencil(beam, N0, N1, q)
    pencil = _Equilibrated(N0, N1, shift=q)
    try:
        _ = pencil.lu
    except np.linalg.LinAlgError:
        return _Equilibrated(N0, N1)
    return pencil


class _Reshifted:
    """A pencil A + t B whose A + sigma B is the flight matrix N(q) that a
    shifted divergence pencil (``flight``, :func:`_flight_pencil`) has
    factored, but for its two closure columns (the fixed-q form's theta_0 and
    a_z, :func:`_fixed_q`, where the (psi, a') form has psi and a'), solved
    with that LU: for :func:`condensed` (the attributes it reads: ``A``,
    ``B``, ``lu``, ``shift``), so that the critical thrust's and tail force's
    pencils, shifted to the flight condition (T, k = 1), need no LU of
    their own.

    Equilibrated with ``flight``'s row and column scalings (the closure
    columns scaled to largest entry 1), A + sigma B is S + P_R^T D [0 I],
    S ``flight``'s factored matrix: D is the difference of the closure
    columns on the load rows R, and a solve is a rank-2 change of S's
    (Sherman-Morrison-Woodbury, :func:`_rank2_solver`: two solves once, one
    per right-hand side).  The other entries of A + sigma B are S's up to
    round-off (the same matrix, assembled along another parameter).
    ``solver`` is None when the 2 x 2 capacitance matrix is not well
    conditioned (A + sigma B nearly singular while S is not).
    """

    def __init__(self, A, B, shift: float, flight: _Equilibrated, nl: int) -> None:
        n = A.shape[0]
        r, c = flight.r, flight.c.copy()
        A, B = _canonical(A), _canonical(B)
        cl = _closure(A, nl) + shift * _closure(B, nl)
        cl *= r[:nl, None]
        for j in range(2):
            big = np.abs(cl[:, j]).max()
            c[n - 2 + j] = 1.0 / big if big > 0 else 1.0
        D = cl * c[n - 2 :] - _closure(flight.S, nl)
        self.shift = float(shift)
        self.A, self.B = _scaled(A, r, c), _scaled(B, r, c)
        solve = None
        if np.isfinite(D).all():
            solve = _rank2_solver(flight.lu, D, n, nl)
        self.solver = None if solve is None else _Solver(solve)
        self.lu = self.solver


def _closure(A, nl: int) -> np.ndarray:
    """The two closure columns (the last two) of the canonical CSC ``A`` on
    the first ``nl`` rows, dense (the load rows, which alone have them)."""
    n = A.shape[1]
    out = np.zeros((nl, 2))
    for j in range(2):
        at = slice(int(A.indptr[n - 2 + j]), int(A.indptr[n - 1 + j]))
        rows = A.indices[at]
        keep = rows < nl
        out[rows[keep], j] = A.data[at][keep]
    return out


class _Solver:
    """``solve(b)`` of a ``solve(f, rtol) -> (x, residual)`` function (the
    rank-2 solver of :func:`_rank2_solver`), as SuperLU's factor has it."""

    def __init__(self, solve) -> None:
        self._solve = solve

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._solve(np.asarray(b, dtype=float), 0.0)[0]


def _reshifted_roots(
    A, B, shift: float, flight: _Equilibrated | None, nl: int, select, limit: float
) -> Root | None:
    """The root of the pencil A + t B (:func:`_roots`, ``warn`` off) from
    its operator shift-inverted at ``shift`` with ``flight``'s LU
    (:class:`_Reshifted`), where that gives the unshifted search's answer;
    None where it may not (the caller then searches unshifted, with an LU
    of A).  ``select`` must choose by the smallest |t| its rule admits
    (:func:`~lvlib.stability.roots.below`).

    The unshifted search reports the root chosen among the eigenvalues of
    largest |mu| = 1/|t| and the bound min(|t|_min / ZERO_TOL, limit), with
    |t|_min the smallest |t| of every root (the largest |mu|): the limit,
    unless a root lies within ZERO_TOL ``limit`` of 0 (the pencil at t = 0
    singular to 1e-10).

    * Below :data:`~lvlib.stability.roots.ARNOLDI_SHIFT_FIRST` rows both
      searches take LAPACK's every eigenvalue: the same roots, and the
      shifted bound is min(|t - shift|_min / ZERO_TOL - shift, limit), the
      limit too unless a root lies within ZERO_TOL ``limit`` of the shift; a
      shifted search that reports less than ``limit``, or that saw a real
      root within ZERO_TOL ``limit`` of 0 (where the unshifted bound is below
      the limit), is not taken.
    * From it, ARPACK's shifted search (up to
      :data:`~lvlib.stability.roots.DENSE_MAX` rows its probe alone,
      :func:`~lvlib.stability.roots.shifted_probe`) chooses among the roots
      within its radius R about the shift, every root with |t| <= R - shift,
      and reports that as its bound.  Where it finds the root, every root of
      smaller |t| is among those, the real one nearest 0 too: the root is
      the unshifted search's (LAPACK's or ARPACK's, whose bound both come
      from the largest |mu|; its value to the accuracy that
      :func:`lvlib.stability.roots.find_root` checks, or the search goes
      unshifted), and so is the bound, the limit, when no real
      root it was given lies within ZERO_TOL ``limit`` of 0 (the one case it
      cannot exclude: a complex root there).  Where it finds none its bound
      means something else (how far about the shift it looked), and the
      unshifted search answers.
    """
    if flight is None or flight.shift == 0:
        return None
    Bc = _canonical(B)
    r = np.unique(Bc.indices[Bc.data != 0]).size
    dense = dense_path(r)
    probe = dense and r >= ARNOLDI_SHIFT_FIRST
    pencil = _Reshifted(A, B, shift, flight, nl)
    if pencil.solver is None:
        return None
    given = []  # the real roots the search chose from

    def chosen(t):
        given.append(np.abs(t))
        return select(t)

    if probe:
        root = shifted_probe(condensed(A, B, pencil=pencil), chosen, limit)
        if root is None:
            return None
        dense = False  # ARPACK's certified root, as beyond DENSE_MAX
    else:
        root = _roots(A, B, chosen, limit, False, pencil=pencil)
    # a real root within ZERO_TOL limit of 0 (q within about 1e-10 of the
    # q_div at zero axial load): the unshifted bound is below the limit
    # there, so the unshifted search answers (review finding: below 100 rows
    # the shifted search had reported the limit, 4.7e6 N against 2.2e5 N for
    # RAM III at 3e-12 above that q_div)
    nearest = min((float(t.min()) for t in given if t.size), default=math.inf)
    if not nearest >= ZERO_TOL * limit:
        return None
    if dense:
        return root if root.searched == limit else None
    if root.value is None:
        return None
    return Root(root.value, limit)


def _lu(A, order: _Order | None = None, columns: np.ndarray | None = None):
    """The LU of the equilibrated A: banded (:class:`_BandedLU`) in the
    station order ``order``; else SuperLU's, of A with its unknowns in the
    order ``columns`` (:func:`_station_columns`, :class:`_PermutedLU`) or,
    without one, in COLAMD's.  From :data:`LU_PANEL_MIN` rows SuperLU takes
    a panel of :data:`LU_PANEL_SIZE` columns."""
    if order is not None:
        return _BandedLU(A, order)
    opts = {"panel_size": LU_PANEL_SIZE} if A.shape[0] >= LU_PANEL_MIN else {}
    with warnings.catch_warnings():
        warnings.simplefilter("error", scipy.sparse.linalg.MatrixRankWarning)
        try:
            if columns is not None:
                return _PermutedLU(A, columns, opts)
            return scipy.sparse.linalg.splu(A, permc_spec="COLAMD", **opts)
        except (RuntimeError, scipy.sparse.linalg.MatrixRankWarning):
            raise np.linalg.LinAlgError("singular") from None


def _station_columns(beam: SparseBeam, couples: bool) -> np.ndarray:
    """The unknowns of the trim pencil (:class:`_Layout`) station by station
    from the nose to the tail, the closure unknowns last: ``columns[j]`` is
    the unknown in column j.  At station k: G_k, V_k, M_k, z'_k, z_k, [c_k]
    (the nose station has no segment: no V, M).

    Without couples this is the order COLAMD finds for these pencils
    (checked at p = 96,876: the same but for the six unknowns at stations 0
    and 1; SuperLU's factor in it has 3,496,484 nonzeros against 3,496,483),
    computed in O(p) arithmetic where COLAMD takes 0.06 s of the 0.27 s LU.
    The couple goes last at its station: placed after G_k (where COLAMD puts
    no couple: it orders them all first), the shifted pencil's q_div of RAM
    III x 640 with shear and couple was 9e-9 from that of a refined solve;
    last, within 5e-12 of it, as COLAMD's, with shear, couple, drag (0.01 m x
    C_N_alpha S) and crossflow each on and off, at q/q_div 0.3 to 1.5.  With
    the drag of tests/strategies.py's ``refined_ram3_with_drag`` at that size
    no unrefined factor holds 1e-10 (COLAMD's 2e-11 to 1.8e-10 off, this
    order's 1.6e-11 to 3.8e-10: the drag's round-off; benchmarks/README.md,
    tests/unit/test_station_order.py).
    """
    p = beam.p
    lay = _Layout(beam, couples)
    per = 6 if couples else 5  # unknowns at a station with a segment
    last = per - 2  # at the nose station (no V, M)
    st, k = np.arange(p), np.arange(p - 1)
    # the position of station s's j-th unknown: the nose's first, then p - 2
    # down to 0, ``per`` each (j counts G, V, M, z', z, [c])
    nose = p - 1

    def at(s, j):
        return np.where(s == nose, j - 2 * (j > 2), last + (nose - 1 - s) * per + j)

    cols = np.empty(lay.n, dtype=np.int64)
    b0 = lay.beam
    cols[at(st, 0)] = st
    cols[at(k, 1)] = b0 + beam.V(k)
    cols[at(k, 2)] = b0 + beam.Mo(k)
    cols[at(st, 3)] = b0 + beam.slope(st)
    cols[at(st, 4)] = b0 + beam.deflection(st)
    if couples:
        cols[at(st, 5)] = p + st
    cols[lay.n - 2 :] = lay.n - 2, lay.n - 1
    return cols


class _PermutedLU:
    """SuperLU's LU of A with its columns in a given order (``columns[j]``,
    the unknown in column j), factored in that order (no COLAMD), with the
    ``solve`` of SuperLU's factor object: vectors and (n, k) blocks."""

    def __init__(self, A, columns: np.ndarray, opts: dict) -> None:
        A = _canonical(A)
        ptr = A.indptr
        counts = np.diff(ptr)[columns]
        new = np.zeros(columns.size + 1, dtype=ptr.dtype)
        np.cumsum(counts, out=new[1:])
        take = np.arange(A.nnz, dtype=ptr.dtype)
        take += np.repeat(ptr[columns] - new[:-1], counts)
        Ap = scipy.sparse.csc_array((A.data[take], A.indices[take], new), shape=A.shape)
        self._lu = scipy.sparse.linalg.splu(Ap, permc_spec="NATURAL", **opts)
        self.columns = columns
        self.at = np.empty_like(columns)  # the column of each unknown
        self.at[columns] = np.arange(columns.size)
        self.shape = A.shape

    def solve_in_order(self, b: np.ndarray) -> np.ndarray:
        """The solution of A x = b in the factor's order, x[columns]."""
        return self._lu.solve(b)

    def solve(self, b: np.ndarray) -> np.ndarray:
        y = self._lu.solve(b)
        if y.ndim == 1:
            return y[self.at]
        x = np.empty_like(y)
        for j in range(y.shape[1]):  # by columns: 0.3 ms each, a block's 3.4
            x[:, j] = y[:, j][self.at]
        return x


class _Order:
    """Where every row and unknown of a layout sits station by station, for
    the banded LU (:class:`_BandedLU`).

    The unknowns of station k are G_k, M_k, c_k, z'_k, V_k, a'_k, z_k and
    psi_k; its rows c_k, G_k (the load rows), the slope and deflection rows
    of station k + 1 (z'_{k+1}, z_{k+1} from station k's), the moment and
    shear rows of segment k, and the two rows below.  The beam recurrences and
    the load rows couple a station with its neighbours only, so that in this
    order the matrix is banded (about 8 diagonals either side) but for the two
    closure columns (psi, a'), dense on the load rows.  Those become banded
    as well by giving every station its own copy of them, joined by the rows
    a'_k - a'_{k+1} = 0 and psi_k - psi_{k+1} = 0: a system equivalent to the
    original one, regular exactly when it is (the copies are unknowns like
    the others, so that the LU pivots over the whole system; no block of it
    need be regular by itself).  The equilibrium rows come first.
    """

    def __init__(self, beam: SparseBeam, couples: bool) -> None:
        lay = _Layout(beam, couples)
        p, n, b0 = beam.p, lay.n, lay.beam
        self.p, self.n = p, n
        N = n - 2 + 2 * p
        st, k = np.arange(p), np.arange(p - 1)

        def positions(keys):
            at = np.zeros(N, dtype=np.int64)
            rank = np.zeros(N, dtype=np.int64)
            for idx, station, r in keys:
                at[idx], rank[idx] = station, r
            order = np.lexsort((rank, at))
            pos = np.empty(N, dtype=np.int64)
            pos[order] = np.arange(N)
            return pos

        # unknowns: all but the closure ones, then the copies of psi and a'
        cols = [
            (st, st, 0),  # G
            (b0 + beam.Mo(k), k, 1),
            (b0 + beam.slope(st), st, 3),
            (b0 + beam.V(k), k, 4),
            (n - 2 + p + st, st, 5),  # a'
            (b0 + beam.deflection(st), st, 6),
            (n - 2 + st, st, 7),  # psi
        ]
        # rows: all of A's, then the chains of psi and of a'
        rows = [
            (np.array([n - 1, n - 2]), -1, np.array([0, 1])),
            (st, st, 3),  # G
            (b0 + beam.slope(st), st - 1, 4),
            (b0 + beam.deflection(st), st - 1, 5),
            (b0 + beam.Mo(k), k, 6),
            (b0 + beam.V(k), k, 7),
            (n + p - 1 + k, k, 8),  # a'
            (n + k, k, 9),  # psi
        ]
        if couples:
            cols.append((p + st, st, 2))
            rows.append((p + st, st, 2))
        self.cpos, self.rpos = positions(cols), positions(rows)
        # a closure column's entry on row i goes to the copy at that row's
        # station (only the load rows have them)
        self.row_station = np.tile(st, lay.beam // p)
        # the chains' entries (rows n, ...; +1 at copy k, -1 at copy k + 1)
        copy = n - 2 + np.concatenate([k, p + k])
        chain = n + np.arange(copy.size)
        self.chain = (
            self.rpos[np.concatenate([chain, chain])],
            self.cpos[np.concatenate([copy, copy + 1])],
            np.concatenate([np.ones(copy.size), -np.ones(copy.size)]),
        )
        self.size = N

    def banded(self, A):
        """(ab, kl, ku) of the equivalent banded system of ``A`` (LAPACK's
        band storage for dgbtrf)."""
        A = _canonical(A)
        n, p = self.n, self.p
        ptr = A.indptr
        # the entries' positions: rows and columns in station order, the
        # closure columns' entries (last in CSC) at their rows' copies
        rows = np.concatenate([self.rpos[A.indices], self.chain[0]])
        cols = np.empty_like(rows)
        m = int(ptr[n - 2])
        cols[:m] = np.repeat(self.cpos[: n - 2], np.diff(ptr[: n - 1]))
        for b in range(2):
            at = slice(int(ptr[n - 2 + b]), int(ptr[n - 1 + b]))
            cols[at] = self.cpos[n - 2 + b * p + self.row_station[A.indices[at]]]
        cols[A.nnz :] = self.chain[1]
        rows -= cols  # the offsets below the diagonal
        kl = int(max(rows.max(), 0))
        ku = int(max(-rows.min(), 0))
        ld = 2 * kl + ku + 1
        rows += kl + ku
        cols *= ld
        rows += cols  # the index into the band storage, flat in Fortran order
        ab = np.zeros((ld, self.size), order="F")
        flat = ab.reshape(-1, order="F")
        flat[rows[: A.nnz]] = A.data
        flat[rows[A.nnz :]] = self.chain[2]
        return ab, kl, ku


def _order(beam: SparseBeam, t: _Terms) -> _Order | None:
    """The station order of the banded LU beyond :data:`BANDED_MIN` stations,
    else None (SuperLU)."""
    return _Order(beam, t.s is not None) if beam.p > BANDED_MIN else None


class _BandedLU:
    """LAPACK's banded LU (dgbtrf, partial pivoting within the band) of a
    trim pencil or margin matrix in station order (:class:`_Order`), with the
    ``solve`` of SuperLU's factor object: vectors and (n, k) blocks.

    An exactly zero pivot, or one below ``eps`` of the largest (the matrix is
    equilibrated, its entries at most 1), is np.linalg.LinAlgError("singular"),
    as SuperLU's exactly singular factor is.
    """

    def __init__(self, A, order: _Order) -> None:
        ab, kl, ku = order.banded(A)
        lu, piv, info = scipy.linalg.lapack.dgbtrf(ab, kl, ku, overwrite_ab=1)
        if info > 0:
            raise np.linalg.LinAlgError("singular")
        if info < 0:  # pragma: no cover (an argument error is a bug here)
            raise ValueError(f"dgbtrf: argument {-info} is illegal")
        pivots = np.abs(lu[kl + ku])
        if not pivots.min() > np.finfo(float).eps * pivots.max():
            raise np.linalg.LinAlgError("singular")
        self._lu, self._piv, self._kl, self._ku = lu, piv, kl, ku
        self._order = order
        n = order.n
        self._rows = order.rpos[:n]
        # the solution: the unknowns but the closure ones, then psi and a'
        # from the copies at station 0
        self._cols = np.concatenate(
            [order.cpos[: n - 2], order.cpos[[n - 2, n - 2 + order.p]]]
        )
        self.shape = (n, n)
        self.bandwidths = (kl, ku)

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        rhs = np.zeros((self._order.size,) + b.shape[1:])
        rhs[self._rows] = b
        x, info = scipy.linalg.lapack.dgbtrs(
            self._lu, self._kl, self._ku, rhs, self._piv, overwrite_b=1
        )
        return x[self._cols]


def condensed(
    A,
    B,
    what: str = "a powered-flight pencil",
    beyond: str | None = None,
    pencil=None,
) -> Condensed:
    """The condensed operator -B_R A^{-1} P_R^T of the pencil A + t B.

    B is nonzero only on the r load rows R (the q- or parameter-dependent
    terms), B = P_R^T B_R, so the nonzero eigenvalues of -A^{-1} B are those
    of this r x r operator, applied with one sparse LU of A (A must be
    regular; the pencil is equilibrated first, which moves no root).  Its
    roots come from :func:`lvlib.stability.roots.find_root`.
    ``pencil``: A + t B already equilibrated (:class:`_Equilibrated`), whose
    LU the caller keeps (the flexible margin reuses the divergence pencil's);
    when it is shifted (:func:`_divergence_pencil`), the operator is the
    shift-inverted -B_R (A + sigma B)^{-1} P_R^T, with the unshifted one to
    fall back on.
    """
    pencil = _Equilibrated(A, B) if pencil is None else pencil
    A0, B0 = A, B
    A, B = pencil.A, pencil.B
    B = B.tocsr()
    B.eliminate_zeros()
    rows = np.flatnonzero(np.diff(B.indptr))
    r = rows.size
    says = dict(what=what) if beyond is None else dict(what=what, beyond=beyond)
    if r == 0:
        return Condensed(0, **says)
    # B_R: B's rows that are not empty, so B's entries in B's order
    ptr = np.append(B.indptr[rows], B.indptr[rows[-1] + 1])
    Br = scipy.sparse.csr_array((B.data, B.indices, ptr), shape=(r, B.shape[1]))
    n = A.shape[0]
    lu = pencil.lu
    solve = lu.solve
    if isinstance(lu, _PermutedLU):  # B_R's columns in the factor's order
        Br = scipy.sparse.csr_array(
            (Br.data, lu.at[Br.indices], Br.indptr), shape=Br.shape
        )
        solve = lu.solve_in_order

    def matrix():
        E = np.zeros((n, r))
        E[rows, np.arange(r)] = 1.0
        return -(Br @ solve(E))

    def matvec(y):
        u = np.zeros(n)
        u[rows] = y
        return -(Br @ solve(u))

    if pencil.shift == 0:
        return Condensed(r, matrix=matrix, matvec=matvec, **says)

    def unshifted():
        return condensed(A0, B0, what, beyond)

    return Condensed(
        r,
        matrix=matrix,
        matvec=matvec,
        shift=pencil.shift,
        unshifted=unshifted,
        **says,
    )


def _roots(
    A,
    B,
    select,
    limit: float = math.inf,
    warn: bool = True,
    pencil=None,
    **says,
) -> Root:
    """The real root of det(A + t B) = 0 chosen by ``select``
    (:func:`lvlib.stability.roots.find_root` on :func:`condensed`; ``says``:
    its ``what`` and ``beyond``; ``pencil``: A + t B already equilibrated)."""
    op = condensed(A, B, pencil=pencil, **says)
    return find_root(op, select, limit, warn, stacklevel=5)


def _multiplied_lift(dv, args: dict):
    """Per mesh, the lumped share of the distributed lift on the multiplier's
    range: the lumped lift of ``dv`` less that of ``dv`` with its lift zero on
    the range (sharp edges, ends at table rows; :func:`lvlib.model.scale_lift`
    adds no breakpoint, so both are lumped on the same mesh).  Without a range,
    none: a distributed vehicle has no tail-panel station."""
    rng = args.get("lift_multiplier_range")
    if rng is None:
        return lambda v, counts: {"multiplied_lift": np.zeros(v.n_stations)}
    lo, hi = map(float, rng)
    ends = float(dv.x[0]), float(dv.x[-1])
    if lo <= hi and (lo < ends[0] or hi > ends[1]):
        # no lift outside the vehicle: its part of the range, as a lumped
        # vehicle takes the stations on it (flight_stability)
        part = max(lo, ends[0]), min(hi, ends[1])
        if not part[0] < part[1]:
            raise ValueError(
                f"lift multiplier range [{lo:g}, {hi:g}] m holds no part of "
                f"{dv.name} (its table is at {ends[0]:g} to {ends[1]:g} m)"
            )
        warnings.warn(
            f"{dv.name}: the lift multiplier range [{lo:g}, {hi:g}] m extends "
            f"past the vehicle ({ends[0]:g} to {ends[1]:g} m); K1 multiplies "
            f"its lift on {part[0]:g} to {part[1]:g} m",
            UserWarning,
            stacklevel=4,
        )
        lo, hi = part
    outside = scale_lift(dv, 0.0, (lo, hi))
    return lambda v, counts: {
        "multiplied_lift": v.cna_s - outside.lumped(counts=counts).cna_s
    }


def _index_in_the_limit(r, dv, args) -> dict:
    if r.q_div_Pa and r.q_Pa is not None:
        return {"q_over_q_div": r.q_Pa / r.q_div_Pa}
    return {}


def resolve_terms(
    v: Vehicle,
    *,
    thrust: float | None = None,
    drag: bool = True,
    crossflow: bool | None = None,
    body_moment: bool | None = None,
) -> tuple[float, np.ndarray, bool, bool]:
    """Which powered-flight terms act on a lumped vehicle: the arguments where
    given, else its own flight data.

    Returns the thrust T [N], the axial drag coefficients per station d
    [m^2] (C_D S, the base drag added at the tail station; zero without
    ``drag``), and whether the crossflow and the body couple are on.
    """
    T = float(getattr(v, "thrust", None) or 0.0) if thrust is None else float(thrust)
    if not (np.isfinite(T) and T >= 0):
        # a thrust acts forward along the tail's axis; a negative one would be a
        # tail pull, which neither LAR-12004 nor the file format (thrust_N >= 0)
        # describes
        raise ValueError(f"thrust must be a finite number >= 0 N (got {thrust})")
    d = np.zeros(v.n_stations)
    if drag:
        cd = getattr(v, "cd_s", None)
        if cd is not None:
            d += np.asarray(cd, dtype=float)
        d[0] += float(getattr(v, "base_cd_s", None) or 0.0)
    cross = bool(getattr(v, "crossflow", False)) if crossflow is None else crossflow
    bm = bool(getattr(v, "body_moment", False)) if body_moment is None else body_moment
    return T, d, bool(cross), bool(bm)


# -- the public entry points ---------------------------------------------------


@continuous(
    refined={
        f: f
        for f in (
            "q_div_Pa",
            "static_margin_flexible_m",
            "pitch_inertia_kgm2",
            "short_period_rad_s",
            "lift_multiplier_div",
            "generalized_static_margin_m",
            "critical_thrust_N",
            "critical_tail_axial_force_N",
        )
    },
    # x_cg, x_cp, the total mass and the rigid margin are exact on every mesh
    # (the consistent lumping integrates the linear distributions exactly)
    what="flight stability",
    rtol=FLIGHT_CONTINUOUS_RTOL,
    base="fine",
    lumped_only={
        "cna_s0": NO_TAIL_PANEL,
        "multiplied_lift": "give lift_multiplier_range instead",
    },
    mesh_arguments=_multiplied_lift,
    finish=_index_in_the_limit,
    resolved={
        "critical_thrust_N": "critical_thrust_searched_N",
        "critical_tail_axial_force_N": "critical_tail_axial_force_searched_N",
    },
    partial=lambda v, fields, **kw: _flight_stability(v, fields, **kw),
)
def flight_stability(
    vehicle: Vehicle,
    *,
    q: float | None = None,
    thrust: float | None = None,
    drag: bool = True,
    crossflow: bool | None = None,
    body_moment: bool | None = None,
    joints: bool = True,
    speed: float | None = None,
    lift_multiplier_range: tuple[float, float] | None = None,
    cna_s0: float | None = None,
    multiplied_lift: ArrayLike | None = None,
    model: str = "pull-up",
) -> FlightStability:
    """Divergence, margins and LAR-12004's quantities with flight loads.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        A lumped vehicle, or a distributed one (lumped at ``n_stations``).
    q : float, optional
        Flight dynamic pressure [Pa]; default the vehicle's.
    thrust : float, optional
        Thrust at the tail along the tail's axis [N]; default the vehicle's
        ``thrust`` (0 if none).  0 switches thrust off.
    drag : bool
        Use the vehicle's ``cd_s`` and ``base_cd_s`` (if any) as axial loads.
    crossflow : bool, optional
        Pitch-rate crossflow of the steady pull-up; default the vehicle's
        ``crossflow`` (off if unset).  Needs a speed.
    body_moment : bool, optional
        The distributed couple ``cma_s``; default the vehicle's
        ``body_moment`` (off if unset).
    joints : bool
        False removes the joints (rigid joints).
    speed : float, optional
        Flight speed U [m/s]; default the vehicle's ``speed``.
    lift_multiplier_range : (float, float), optional
        x range [m] (vehicle coordinates, inclusive) of the stations whose
        lift K1 multiplies; default station 0 (the tail panel).  For a
        distributed vehicle, the part of the lift distribution on the range
        (ends at table rows, sharp edges: :func:`lvlib.model.scale_lift`).
        A range that holds no station (lumped) or no part of the vehicle
        (distributed) is refused; one that extends past the vehicle's ends
        is taken within them (there is no lift outside it), with a
        UserWarning, and the result's ``lift_multiplier_range_m`` says what
        was multiplied: the stations on the range, or its part within the
        vehicle.  A distributed vehicle has no tail-panel station, so
        without a range ``lift_multiplier_div`` and
        ``generalized_static_margin_m`` are None (station 0's share of the
        lift vanishes as the mesh is refined).
    cna_s0 : float, optional
        Tail-panel coefficient replacing ``cna_s[0]`` [m^2/rad].
    multiplied_lift : array_like, optional
        Lumped vehicles only: the C_N_alpha S per station [m^2/rad] that the
        lift multiplier K1 scales, in place of the stations within
        ``lift_multiplier_range`` (how the continuous limit passes a
        distributed vehicle's lift on the range to each mesh); all zero: no
        lift multiplier (``lift_multiplier_div`` and the generalized static
        margin None).
    model : {"pull-up", "lar12004", "cg"}
        Where the axial loads (drag, axial inertia) point when the pitch-rate
        crossflow is on (:data:`AXIAL_MODELS`; without the crossflow all
        three are one): "pull-up" (default) as derived in the module
        docstring; "lar12004" NASA's program's reading (all along the tail's
        velocity), for users comparing with it (the base drag stays in: the
        program leaves it out of its axial force, an error); "cg" all along
        the centre of gravity's velocity.
    rtol : float, optional
        Distributed vehicles: relative tolerance of the continuous limit
        (default 1e-6), by Richardson extrapolation over doubled meshes
        (:func:`lvlib.model.refine`); the result's ``error_estimate`` states
        what was reached.
    n_stations : int, optional
        Distributed vehicles: solve the lumped vehicle of about this many
        stations instead (no extrapolation).

    Returns
    -------
    FlightStability
        The results; with none of the terms on, q_div and the flexible
        margin are :func:`lvlib.divergence`'s and :func:`lvlib.static_margin`'s
        (the same closed-form condensation of the one pencil, for a lumped
        vehicle equal to the bit).
    """
    return _flight_stability(
        vehicle,
        None,
        q=q,
        thrust=thrust,
        drag=drag,
        crossflow=crossflow,
        body_moment=body_moment,
        joints=joints,
        speed=speed,
        lift_multiplier_range=lift_multiplier_range,
        cna_s0=cna_s0,
        multiplied_lift=multiplied_lift,
        model=model,
    )


def _flight_stability(
    vehicle: Vehicle,
    fields: frozenset[str] | None,
    *,
    q: float | None = None,
    thrust: float | None = None,
    drag: bool = True,
    crossflow: bool | None = None,
    body_moment: bool | None = None,
    joints: bool = True,
    speed: float | None = None,
    lift_multiplier_range: tuple[float, float] | None = None,
    cna_s0: float | None = None,
    multiplied_lift: ArrayLike | None = None,
    model: str = "pull-up",
) -> FlightStability:
    """:func:`flight_stability` of a lumped vehicle; with ``fields`` (the
    continuous limit's ``partial`` solve of a mesh, :func:`lvlib.model.continuous`)
    only the searches those refined fields need: q_div for it or the
    flexible margin, the margin, the lift multiplier at divergence for it
    or the generalized margin, the critical thrust, the critical tail force
    (the others None, their ``searched`` bounds too)."""

    def wanted(*names: str) -> bool:
        return fields is None or not fields.isdisjoint(names)

    v = vehicle
    if v.cna_s is None:
        raise VehicleDataError(
            f"{v._where('stations.csv')}: the aeroelastic solvers need a "
            "C_N_alpha S column (cna_s_m2)"
        )
    q = check_q(v.dynamic_pressure if q is None else q)
    if model not in AXIAL_MODELS:
        raise ValueError(f"model must be one of {AXIAL_MODELS} (got {model!r})")
    T, d, cross, bm = resolve_terms(
        v, thrust=thrust, drag=drag, crossflow=crossflow, body_moment=body_moment
    )
    mod = SparseBeam(v, joints=joints)
    p = mod.p
    C = v.cna_s.copy()
    if cna_s0 is not None:
        C[0] = float(cna_s0)
    check_lift(C, v.x, f"{v._where('stations.csv')}, column cna_s")
    U = getattr(v, "speed", None) if speed is None else speed
    lam = crossflow_factor(v, U, speed is not None) if cross else 0.0
    check_flight_scales(v, joints)  # what the SI assembly holds
    s = None
    if bm:
        s = getattr(v, "cma_s", None)
        if s is None:
            raise VehicleDataError(
                f"{v._where('stations.csv')}: the body moment needs cma_s "
                "(or switch it off)"
            )
        s = np.asarray(s, dtype=float)
    terms = _Terms(C=C, s=s, d=d, T=T, lam=lam, model=model)
    if multiplied_lift is not None:
        shape = np.shape(multiplied_lift)
        if shape != (p,):
            raise ValueError(
                f"multiplied_lift must hold one C_N_alpha S [m^2/rad] per station "
                f"of {v.name} (shape ({p},)); got shape {shape}"
            )
    _check_resolved(mod, terms, q or 0.0)

    x0 = v.x[0]
    if lift_multiplier_range is None:
        in_range = np.zeros(p, dtype=bool)
        in_range[0] = True
        rng = (float(v.x[0]), float(v.x[0]))
    else:
        lo, hi = map(float, lift_multiplier_range)
        if not lo <= hi:
            raise ValueError(f"lift multiplier range: XMIN > XMAX ({lo} > {hi})")
        in_range = (v.x >= lo) & (v.x <= hi)
        ends = float(v.x[0]), float(v.x[-1])
        if multiplied_lift is not None:
            # the caller's lift on the range (a distributed vehicle's share,
            # _multiplied_lift): the part of the vehicle it covers
            rng = (min(max(lo, ends[0]), ends[1]), max(min(hi, ends[1]), ends[0]))
        elif not in_range.any():
            raise ValueError(
                f"lift multiplier range [{lo:g}, {hi:g}] m holds no station of "
                f"{v.name} (its stations are at {ends[0]:g} to {ends[1]:g} m)"
            )
        else:
            # what is multiplied: the stations on the range, quoted as such
            rng = (float(v.x[in_range][0]), float(v.x[in_range][-1]))
            if lo < ends[0] or hi > ends[1]:
                at = (
                    f"station at {rng[0]:g} m"
                    if rng[0] == rng[1]
                    else f"stations at {rng[0]:g} to {rng[1]:g} m"
                )
                warnings.warn(
                    f"{v.name}: the lift multiplier range [{lo:g}, {hi:g}] m "
                    f"extends past the vehicle ({ends[0]:g} to {ends[1]:g} m); "
                    f"K1 multiplies the lift of its {at}",
                    UserWarning,
                    stacklevel=4,
                )

    with _refusals(v):
        # divergence in q and the flexible margin: with every powered-flight
        # term off, the classical condensation of the same pencil
        pencil = q_div = flex = None
        margin = q is not None and wanted("static_margin_flexible_m")
        divergence = margin or wanted("q_div_Pa")
        # (the critical loads share N(q)'s LU below MARGIN_GMRES_MIN stations)
        loads = q is not None and q > 0 and p < MARGIN_GMRES_MIN
        loads = loads and wanted("critical_thrust_N", "critical_tail_axial_force_N")
        if CLASSICAL_CLOSED_FORM and _classical(terms):
            trim = ClassicalTrim(mod.vehicle)
            q_div = trim.q_div(C) if divergence else None
            flex = trim.flexible_margin(C, q) if margin else None
        elif divergence or loads:
            N0, N1 = _pencil_parts(mod, terms)
            pencil = _flight_pencil(mod, N0, N1, q)  # its LU serves the margin
            if divergence:
                q_div = _roots(
                    N0,
                    N1,
                    smallest_positive,
                    pencil=pencil,
                    what=f"the powered-flight divergence pencil of {v.name}",
                    beyond=DIVERGENCE_BEYOND,
                ).value
            if margin:
                flex = _flexible_margin(mod, terms, q, pencil, q_div)

        # margins
        x_cp = float(mod.x @ C / C.sum())
        ssum = 0.0 if s is None else float(s.sum())
        rigid = (C @ (mod.x_cg - mod.x) - ssum - d @ mod.dx) / C.sum()
        index = None if q is None else (0.0 if q_div is None else q / q_div)
        sp = None
        if q is not None and rigid > 0:
            sp = float(np.sqrt(q * C.sum() * rigid / mod.I_cg))

        k1 = gsm = t_crit = f_crit = None
        base = float(getattr(v, "base_cd_s", None) or 0.0) if drag else 0.0
        f_tail = T - (q or 0.0) * base
        if q is not None and q > 0:
            c_in = (
                np.where(in_range, C, 0.0)
                if multiplied_lift is None
                else np.asarray(multiplied_lift, dtype=float)
            )
            multiplier = wanted("lift_multiplier_div", "generalized_static_margin_m")
            if c_in.any() and multiplier:
                k1 = _lift_multiplier_div(mod, terms, q, c_in)
            if k1 is not None:
                gsm = float(((1.0 - k1) * (c_in @ (mod.x_cg - mod.x)) - ssum) / C.sum())
            # the critical loads' pencils shifted to the flight condition
            # share the LU of N(q) where _flight_pencil made one below
            # MARGIN_GMRES_MIN stations (beyond, the unshifted searches stay:
            # at 96,876 stations RAM III's critical thrust from N(q)'s LU is
            # 4e-9 from theirs)
            flight = None
            if pencil is not None and pencil.shift == q and p < MARGIN_GMRES_MIN:
                flight = pencil
            if wanted("critical_thrust_N"):
                t_crit = _critical_thrust(mod, terms, q, flight)
            if wanted("critical_tail_axial_force_N"):
                f_crit = _critical_tail_force(mod, terms, q, f_tail, flight)
            # (above by more than round-off: at q = q_div, T is the root)
            t_c = None if t_crit is None else t_crit.value
            if t_c is not None and T > t_c * (1 + 1e-8):
                warnings.warn(
                    f"{v.name}: the thrust ({T:.4g} N) is above the critical "
                    f"thrust at q = {q:g} Pa ({t_crit.value:.4g} N): along the "
                    "thrust at the flight q the vehicle passes a divergence, so "
                    "q/q_div does not make it safe",
                    UserWarning,
                    stacklevel=4,
                )
    return FlightStability(
        q_div_Pa=q_div,
        q_Pa=None if q is None else float(q),
        q_over_q_div=index,
        static_margin_rigid_m=float(rigid),
        static_margin_flexible_m=flex,
        x_cg_m=float(mod.x_cg + x0),
        x_cp_m=x_cp + float(x0),
        length_m=v.length,
        total_mass_kg=float(mod.M),
        pitch_inertia_kgm2=mod.I_cg,
        short_period_rad_s=sp,
        lift_multiplier_div=k1,
        lift_multiplier_range_m=rng,
        generalized_static_margin_m=gsm,
        critical_thrust_N=None if t_crit is None else t_crit.value,
        critical_tail_axial_force_N=None if f_crit is None else f_crit.value,
        critical_thrust_searched_N=None if t_crit is None else t_crit.searched,
        critical_tail_axial_force_searched_N=None
        if f_crit is None
        else f_crit.searched,
        tail_axial_force_N=float(f_tail),
        thrust_N=T,
        terms={
            "thrust": T != 0,
            "drag": bool(d.any()),
            "crossflow": bool(cross),
            "body_moment": bm,
            "joints": bool(joints and v.joint_x.size),
            "speed_m_s": None if U is None else float(U),
            "model": model,
        },
    )


def _check_resolved(mod: SparseBeam, t: _Terms, q: float) -> None:
    """An AccuracyWarning when the flight condition's compression exceeds
    what the lumped model resolves (``mod.axial_resolution``, the Euler load
    of its weakest segment): beyond it the discrete string stiffness buckles
    single segments, and q_div, the margin and the critical loads are
    artefacts of the mesh (on RAM III, 4.7e6 N: a thrust of 6.0e6 N gave
    q/q_div = 23, one of 6.2e6 N q/q_div = 0.013)."""
    _, pl, _ = _loads(mod, t, q)  # the axial station loads
    P = np.cumsum(pl[::-1])[::-1][1:]  # compression of each segment
    worst = float(P.max(initial=0.0))
    if worst > mod.axial_resolution:
        warnings.warn(
            f"{mod.vehicle.name}: the compression at the flight condition "
            f"({worst:.4g} N) exceeds what its {mod.p} stations resolve (the Euler "
            f"load of the weakest segment, {mod.axial_resolution:.4g} N): q_div, "
            "the margins and the critical loads are artefacts of the mesh there "
            "(give more stations)",
            AccuracyWarning,
            stacklevel=4,
        )


def _classical(t: _Terms) -> bool:
    """True when every powered-flight term is off: the classical problem."""
    return t.T == 0 and not t.d.any() and t.lam == 0 and t.s is None


@contextlib.contextmanager
def _refusals(v: Vehicle):
    """Turn a singular or non-finite powered-flight system into one clear
    VehicleDataError naming the vehicle's files."""
    try:
        yield
    except np.linalg.LinAlgError:
        raise VehicleDataError(
            f"{v._where('stations.csv')}: the powered-flight system is singular "
            "(no unique equilibrium: a neutrally stable vehicle, x_cp at x_cg, or "
            f"a hinge: a joint in {v._where('joints.csv')} with kappa too large)"
        ) from None
    except OverflowError:
        raise VehicleDataError(
            f"{v._where('stations.csv')}: the powered-flight system is not finite "
            "(q C_N_alpha S, the axial loads or the flexibility integrals overflow "
            "double precision)"
        ) from None


def _lift_multiplier_div(mod, t: _Terms, q: float, c_in) -> float | None:
    r"""K1 on the lift c_in at which N(q) is singular: the real root nearest 1.

    K1 multiplies the lift only, not the couple s (s = D D' c / 4 uses c
    without K1, as the distributed format does).  N(K1) = A + (K1 - 1) B
    with A = N(q) at K1 = 1 and B = d N / d K1, the lift C + (K1 - 1) c_in
    differentiated, assembled directly (:func:`_pencil_part` along dC =
    c_in): the lift entries -q c_in z' of the load rows, the a' column's
    crossflow lift q c_in lambda (x - x_cg) and the psi column's
    k c_in lambda (x - x_cg) - c_in (k = T / (M beta) does not depend on
    the lift).  N is affine in K1 (no second-order term: dk = 0).  The
    difference N(q) - N(q; C - c_in) had lost eps (C + d) / c_in of each
    entry of B where c_in is a small share of the lift.
    """
    A = _pencil(mod, t, q)  # K1 = 1
    B = _pencil_part(mod, t, q, _direction(t, C=np.asarray(c_in, dtype=float)))
    r = _roots(
        A,
        B,
        _nearest_nontrivial,
        what=f"the lift-multiplier pencil of {mod.vehicle.name}",
        beyond="a lift multiplier K1 with |K1 - 1| above {:.4g}",
    ).value
    return None if r is None else float(1.0 + r)


def _nearest_nontrivial(r: np.ndarray) -> int | None:
    """The root K1 - 1 nearest 0 (K1 nearest 1), leaving out K1 = 0.

    When the multiplied lift is all the lift, K1 = 0 removes every
    aerodynamic load and N is singular there for any q: a root that says
    nothing about divergence (issue 20).  The wanted one is the nontrivial
    root: all the lift scaled by q_div/q diverges at q.
    """
    ok = np.flatnonzero(np.abs(1.0 + r) > TRIVIAL_MULTIPLIER_TOL)
    return None if ok.size == 0 else int(ok[np.argmin(np.abs(r[ok]))])


def _critical_thrust(
    mod, t: _Terms, q: float, flight: _Equilibrated | None = None
) -> Root:
    r"""The smallest thrust > 0 that diverges at q, among the thrusts the
    lumped model resolves (below ``mod.axial_resolution``, the Euler load of
    its weakest segment; a root above it is a shape of one segment, which
    grows as 1/h^2 with the mesh: a lumping artefact, not the vehicle's).

    N(T) = A + T B with A = N at T = 0 and B = d N / d T assembled directly
    (:func:`_in_thrust`'s form and part, along dT = 1): the string stiffness
    K(mu) of the axial loads' thrust share p_n = T mu_n (:func:`_loads`); in
    the (psi, a') form the psi column's acc1 / M (k = T / M: the crossflow's
    lift and the pull-up's drag, per unit T; the a' column does not depend
    on T), in LAR-12004's (theta_0, a_z) form the theta_0 column's -mu and
    the a_z column's -lambda x_cg mu.  Forming B as N(T = 1) - N(T = 0) had
    subtracted the drag's string stiffness q delta from itself plus the
    thrust's mu, losing eps q d / (1 N) of the latter (the critical thrust
    of the NASA deck moved by 5e-9 under a 1e-14 change of its masses at
    4,000 stations).
    """
    form, part = _in_thrust(t)
    t0 = replace(t, T=0.0)
    A = form(mod, t0, q)
    B = part(mod, t0, q, _direction(t, T=1.0))
    limit = _thrust_reach(mod, t, q, form)
    nl = mod.p if t.s is None else 2 * mod.p
    root = _reshifted_roots(A, B, t.T, flight, nl, below(limit), limit)
    return _roots(A, B, below(limit), limit, False) if root is None else root


def _thrust_reach(mod, t: _Terms, q: float, form=None) -> float:
    """The largest compression [N] the fixed-q problems are searched to: what
    the mesh resolves, and for a pencil solved in (theta_0, a_z)
    (:func:`_fixed_q`: LAR-12004's reading, and the axial scale with the
    pull-up's crossflow and drag, :func:`_in_axial`; ``form`` None:
    :func:`_in_thrust`'s) also 1e8 q sum C, beyond which its two closure
    columns agree to eight digits and the roots lose them (the (psi, a')
    form removes that near-dependence exactly)."""
    reach = mod.axial_resolution
    if (_in_thrust(t)[0] if form is None else form) is _fixed_q:
        reach = min(reach, 1e8 * q * abs(float(t.C.sum())))
    return reach


def _critical_tail_force(
    mod, t: _Terms, q: float, f_tail: float, flight: _Equilibrated | None = None
) -> Root:
    """Scale every axial load by k; k * (compression at x = 0+) at the
    smallest k > 0 that diverges, and |k f_tail| searched (below the
    resolved compression, as for the thrust).  ``flight``: the divergence
    pencil factored at the flight q (:func:`_flight_pencil`), whose LU
    serves the pencil shifted to k = 1, the flight condition
    (:func:`_reshifted_roots`)."""
    if t.T == 0 and not t.d.any():
        # no axial load at the flight condition: k = 1 is not it
        t, f_tail, flight = replace(t, T=1.0), 1.0, None
    if f_tail == 0:
        return Root(None, 0.0)
    A, B, form = _axial_pencil(mod, t, q)
    limit = _thrust_reach(mod, t, q, form) / abs(f_tail)
    nl = mod.p if t.s is None else 2 * mod.p
    k = _reshifted_roots(A, B, 1.0, flight, nl, below(limit), limit)
    if k is None:
        k = _roots(A, B, below(limit), limit, False)
    value = None if k.value is None else float(k.value * f_tail)
    return Root(value, float(k.searched * abs(f_tail)))


def _axial_pencil(mod, t: _Terms, q: float):
    """The pencil A + k B of N(q) with every axial load scaled by k (T and
    d by k; lift and couple unchanged), and its form (:func:`_in_axial`):
    A = N at k = 0 and B = d N / d k along (dT, dd) = (T, d), assembled
    directly (the form's part): the string stiffness K(T mu + q delta) of
    the whole axial load and the closure columns' axial parts (the thrust's
    T mu and the drag's q delta, the pull-up's drag crossflow
    d lambda (x - x_cg), LAR-12004's -lambda x_cg p, and in the (psi, a')
    form the thrust's k_rig acc1).

    The drag enters the pencil only through the axial loads, so scaling d by
    k at the same q scales the drag loads; the thrust scales with it.  In
    the (psi, a') form with the crossflow and the pull-up's drag, N is not
    affine in k: the psi column's k_rig acc1 is (k T / M)(C + k d) lambda
    (x - x_cg), quadratic.  Taken as affine before 2026-12-24 (B = N(1) -
    N(0)), the critical tail force of the NASA deck was 1.5 % low (26,575
    against 26,977 N) and that of the hinge vehicle of
    tests/unit/test_flight.py 0.44 %; that case is solved in the (theta_0,
    a_z) form, affine in k in every reading.  (Linearising the quadratic by
    one more unknown chi = k psi keeps the determinant, but ARPACK resolved
    that condensed operator only to 2e-9 at 400 stations and 1e-6 at
    16,000, where the (theta_0, a_z) form agrees with the dense
    eigenvalues.)
    """
    form, part = _in_axial(t)
    t0 = replace(t, T=0.0, d=np.zeros_like(t.d))
    A = form(mod, t0, q)
    B = part(mod, t0, q, _direction(t, T=t.T, d=t.d))
    return A, B, form


def _flexible_margin(
    beam: SparseBeam,
    t: _Terms,
    q: float,
    pencil: _Equilibrated | None = None,
    q_div: float | None = None,
) -> float:
    """-thetaddot I / (q sum C alpha) at tail slope 1 (module docstring).

    From :data:`MARGIN_GMRES_MIN` stations, with the divergence pencil's LU
    (``pencil``, of N0 + q N1: at the flight q, :func:`_divergence_pencil`,
    or at 0), and below them when that LU is of N(q) itself
    (:func:`_flight_pencil`: the margin system is then a rank-2 change of
    it), with q at most :data:`MARGIN_GMRES_INDEX` q_div, by
    :func:`_margin_gmres`; else (and when that does not settle) by a direct
    solve of the margin system.
    """
    if (
        pencil is not None
        and (beam.p >= MARGIN_GMRES_MIN or pencil.shift == q)
        and q > 0
        and (q_div is None or q <= MARGIN_GMRES_INDEX * q_div)
    ):
        x_sm = _margin_gmres(beam, t, q, pencil)
        if x_sm is not None:
            return x_sm
    A0, b0, lay = _margin_system(beam, t, 0.0)
    A1, b1 = _margin_q_part(beam, t)
    it = lay.n - 1
    order = _order(beam, t)
    if q > 0:
        v = _solve(A0 + q * A1, b0 + q * b1, beam, q, order)
        na = q * (t.C @ _alpha(lay, t, beam, v))
        return float(-v[it] * beam.I_cg / na)
    # q = 0: both numerator and q sum C alpha vanish; take the derivative
    v0 = _solve(A0, b0, beam, q, order)
    v1 = _solve(A0, b1 - A1 @ v0, beam, q, order)
    return float(-v1[it] * beam.I_cg / (t.C @ _alpha(lay, t, beam, v0)))


def _margin_gmres(
    beam: SparseBeam, t: _Terms, q: float, pencil: _Equilibrated
) -> float | None:
    """The flexible margin at q > 0 [m] from the margin system solved with
    the LU of the divergence pencil: a rank-2 change of it when that LU is of
    N(q) itself (``pencil.shift`` = q, :func:`_rank2_solver`), else GMRES
    preconditioned with it (below); None when that does not settle (the
    caller then solves directly).

    The margin system at q is the pencil N(q) = N0 + q N1 with its two
    closure columns (psi, a') replaced by (a_z: the pencil's a' column at q;
    thetaddot: m (x - x_cg)), so that in the pencil's equilibration
    (diag(r) . diag(c), the new closure unknowns scaled to columns of largest
    entry 1) it is S + P_R^T E, with S = A_s + sigma B_s the factored matrix
    (sigma = ``pencil.shift``) and E nonzero only on the load rows R: (q -
    sigma) B_R and the replaced closure columns, a rank-2 term alone when
    sigma = q.  Else, right-preconditioned by S, S y = P_R^T u leaves the r
    unknowns u_R:

        (I + E S^{-1} P_R^T) u_R = r b_R,

    (the right-hand side is zero off the load rows), whose operator is, but
    for a rank-2 term, I + q B_R A_s^{-1} P_R^T at sigma = 0: eigenvalues
    1 - q / q_i over the pencil's roots q_i, clustered at 1, so that GMRES
    converges in a few
    solves while q stays away from q_div (7 to 9 on RAM III: with thrust at
    p = 96,876; with thrust, drag, crossflow and couple at p = 1985).  GMRES
    stops at GMRES_RTOL or after MARGIN_GMRES_MAXITER solves; the result is
    accepted when the recomputed residual of that system is at most
    GMRES_ACCEPT of r b_R, and then refined on the whole system (each
    correction solved the same way towards MARGIN_REFINE_RTOL, its recomputed
    residual at most MARGIN_REFINE_ACCEPT) until a step moves the margin by at
    most MARGIN_REFINE_TOL, within MARGIN_REFINE_STEPS steps.
    """
    A, B, r, c = pencil.A, pencil.B, pencil.r, pencil.c
    S, lu, sigma = pencil.S, pencil.lu, pencil.shift
    n = A.shape[0]
    p = beam.p
    nl = p if t.s is None else 2 * p  # the load rows R = 0 .. nl - 1
    (acc0, acc1), pl, _ = _loads(beam, t, q)
    pitch = np.zeros(nl)
    pitch[:p] = beam.m * beam.dx
    b = np.zeros(nl)
    b[:p] = q * t.C + pl  # K x + T e0 = p (rigid rotation), plus the lift
    if t.s is not None:
        b[p:] = q * t.s
    rl = r[:nl]
    a_z, th = rl * (acc0 + q * acc1), rl * pitch
    cm = c.copy()
    for j, col in ((n - 2, a_z), (n - 1, th)):
        big = np.abs(col).max()
        cm[j] = 1.0 / big if big > 0 else 1.0
    # E: (q - sigma) B on the load rows, and the closure columns replaced
    BR = B[:, : n - 2].tocsr()[:nl] if q != sigma else None
    D = np.column_stack([a_z * cm[n - 2], th * cm[n - 1]])
    D -= S[:, n - 2 :].toarray()[:nl]
    bs = rl * b
    if not (np.isfinite(D).all() and np.isfinite(bs).all()):
        raise OverflowError("the powered-flight system is not finite")

    if q == sigma:  # the LU is N(q)'s: M is a rank-2 change of it
        BR = None
        solve = _rank2_solver(lu, D, n, nl)
        if solve is None:
            return None
    else:
        solve = _gmres_solver(lu, BR, D, q - sigma, n, nl)

    def E(y):
        """M y - S y on the load rows."""
        if BR is None:
            return D @ y[n - 2 :]
        return (q - sigma) * (BR @ y[: n - 2]) + D @ y[n - 2 :]

    lay = _Layout(beam, t.s is not None)

    def margin(y):
        v = cm * y
        return -v[n - 1] * beam.I_cg / (q * (t.C @ _alpha(lay, t, beam, v)))

    f = np.zeros(n)
    f[:nl] = bs
    with np.errstate(all="ignore"):
        y, res = solve(f, GMRES_RTOL)
        if not res <= GMRES_ACCEPT:  # the recomputed residual, not GMRES's
            return None
        # iterative refinement on the whole system: A_s's LU leaves a
        # residual off the load rows that GMRES does not see (the margin 4e-11
        # to 8e-10 from the direct solve's at p = 96,876 before the first
        # step, 1e-12 to 2e-11 after it; with the couple at p = 1985, 8e-7
        # before); the corrections need only a few digits.  Accepted when a
        # step moves the margin by at most MARGIN_REFINE_TOL.  The residual
        # is of A_s + sigma B_s as two products, not of S, their sum rounded
        # entry by entry: refined against S, the margin settled 1.05e-10 from
        # the direct solve's (RAM III x 640 with every term, q = q_div / 2),
        # against the two products within 2e-11 of it.
        x_sm = margin(y)
        for _ in range(MARGIN_REFINE_STEPS):
            r1 = f - (A @ y + sigma * (B @ y) if sigma else S @ y)
            r1[:nl] -= E(y)
            if not r1.any():
                return float(x_sm)
            dy, res = solve(r1, MARGIN_REFINE_RTOL)
            if not (res <= MARGIN_REFINE_ACCEPT and np.isfinite(dy).all()):
                return None
            y = y + dy
            x_sm, before = margin(y), x_sm
            if abs(x_sm - before) <= MARGIN_REFINE_TOL * abs(x_sm):
                return float(x_sm)
    return None


def _gmres_solver(lu, BR, D: np.ndarray, dq: float, n: int, nl: int):
    """``solve(f, rtol)`` of :func:`_margin_gmres`'s system M y = f by GMRES
    right-preconditioned with ``lu`` (of S; M = S + P_R^T E, E y = dq B_R
    y[:n-2] + D y[n-2:]): (y, the recomputed residual of the load rows
    relative to their right side)."""

    def E(y):
        return dq * (BR @ y[: n - 2]) + D @ y[n - 2 :]

    def apply(u):
        w = np.zeros(n)
        w[:nl] = np.asarray(u).reshape(-1)
        return w[:nl] + E(lu.solve(w))

    op = scipy.sparse.linalg.LinearOperator((nl, nl), matvec=apply, dtype=float)

    def solve(f, rtol):
        """M y = f (n rows) as A_s y = g, g = (u_R, f off R)."""
        g = f.copy()
        g[:nl] = 0.0
        rhs = f[:nl] - E(lu.solve(g)) if g.any() else f[:nl]
        u, _ = scipy.sparse.linalg.gmres(
            op, rhs, rtol=rtol, atol=0.0, restart=MARGIN_GMRES_MAXITER, maxiter=1
        )
        g[:nl] = u
        y = lu.solve(g)
        return y, np.linalg.norm(f[:nl] - u - E(y)) / np.linalg.norm(rhs)

    return solve


def _rank2_solver(lu, D: np.ndarray, n: int, nl: int):
    """``solve(f, rtol)`` of :func:`_margin_gmres`'s system when ``lu`` is
    that of N(q) itself: M = S + P_R^T D [0 I] (the two closure columns
    replaced), by the Sherman-Morrison-Woodbury formula, M^{-1} f = w - Z
    (I + Z_c)^{-1} w_c with w = S^{-1} f, Z = S^{-1} P_R^T D and _c the two
    closure unknowns: two solves once, then one per right-hand side.  Its
    residual is left to the caller's refinement (returned as 0).  None when
    the 2 x 2 capacitance matrix is not finite or has a condition number
    above 1 / RCOND_MIN (M nearly singular while S is not)."""
    Z = np.zeros((n, 2))
    Z[:nl] = D
    Z = lu.solve(Z)
    cap = np.eye(2) + Z[n - 2 :]
    if not (np.isfinite(cap).all() and np.linalg.cond(cap) < 1.0 / RCOND_MIN):
        return None

    Zc = Z @ np.linalg.inv(cap)  # (well conditioned: a 2 x 2 solve per call
    # cost as much as the LU's solve, in the critical loads' ARPACK searches)

    def solve(f, rtol):
        w = lu.solve(f)
        return w - Zc @ w[n - 2 :], 0.0

    return solve


def _solve(A, b, beam: SparseBeam, q: float, order: _Order | None = None) -> np.ndarray:
    """A v = b by an LU of the equilibrated A (one refinement step): banded
    in the station order ``order`` (:func:`_order`), else SuperLU's; refuse
    an exactly singular system or a non-finite solution.

    The reciprocal condition number of this augmented system says little:
    its beam rows are integrations whose conditioning falls as p^-2 whatever
    q is (1e-14 at 8,000 stations on a well-posed vehicle), so it is not
    compared with RCOND_MIN as the classical margin's condensed system is.
    """
    r, c = _scalings(abs(A))
    As = _scaled(A, r, c)
    rhs = r * b
    try:
        lu = _lu(As, order)
    except np.linalg.LinAlgError:
        lu = None
    if lu is not None:
        with np.errstate(all="ignore"):
            y = lu.solve(rhs)
            y = y + lu.solve(rhs - As @ y)  # one step of iterative refinement
        if np.isfinite(y).all():
            return c * y
    v = beam.vehicle
    if v.joint_kappa.size:
        j = int(np.argmax(v.joint_kappa))
        why = (
            f"a nearly hinged joint in {v._where('joints.csv')} (the softest: "
            f"x = {v.joint_x[j]:g} m, kappa = {v.joint_kappa[j]:.3g} rad/(N m)), "
            f"or the C_N_alpha S contrast in {v._where('stations.csv')}"
        )
    else:
        why = f"the C_N_alpha S contrast in {v._where('stations.csv')}"
    raise VehicleDataError(
        f"{v._where('stations.csv')}, column cna_s: the flexible-margin system "
        f"with the flight loads at q = {q:g} Pa is singular or ill-conditioned: "
        f"the flexible margin cannot be trusted there ({why})"
    )


def _alpha(lay: _Layout, t: _Terms, beam: SparseBeam, v: np.ndarray) -> np.ndarray:
    """Local angle of attack at the stations at tail slope 1."""
    return 1.0 + lay.alpha(v) - t.lam * beam.dx * v[lay.n - 2]


def _margin_q_part(beam: SparseBeam, t: _Terms):
    """The q part of the margin system, A(q) = A(0) + q A1, b(q) = b(0) + q
    b1, assembled directly (:func:`_assemble` with ``q_part``)."""
    blocks, lay, (_, acc1), _, delta = _assemble(beam, t, 1.0, q_part=True)
    p = beam.p
    A1 = _matrix(blocks, lay, (acc1, np.zeros_like(acc1)))
    b1 = np.zeros(lay.n)
    b1[:p] = t.C + delta
    if t.s is not None:
        b1[p : 2 * p] = t.s
    return A1, b1


def _margin_system(beam: SparseBeam, t: _Terms, q: float):
    """A v = b for v = (G, [c], beam, a_z, thetaddot) at tail slope 1."""
    blocks, lay, (acc0, acc1), pl, _ = _assemble(beam, t, q)
    p = beam.p
    pitch = np.zeros(lay.beam)
    pitch[:p] = beam.m * beam.dx
    A = _matrix(blocks, lay, (acc0 + q * acc1, pitch))
    b = np.zeros(lay.n)
    b[:p] = q * t.C + pl  # K x + T e0 = p (rigid rotation), plus the lift
    if t.s is not None:
        b[p : 2 * p] = q * t.s
    return A, b, lay
