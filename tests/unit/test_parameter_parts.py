r"""The parameter parts of the lift-multiplier, critical-thrust and tail-force
pencils (lvlib.stability.flight), assembled directly.

Each of these roots is a root t of det(A + t B) = 0 with B = dN/dt.  B had
been formed as the difference of two assemblies, N(T = 1) - N(T = 0) for the
thrust: that subtracted the drag's string stiffness q delta from itself plus
the thrust's mu (1 N), losing eps q d / (1 N) of the latter, and the
critical thrust of the NASA deck moved by 5e-9 under a 1e-14 change of its
masses at 4,000 stations.  The tail-force pencil N(k) (every axial load
scaled by k) was also taken as affine in k in the (psi, a') form, where with
the crossflow and the pull-up's drag its psi column k_rig acc1 = (k T / M)
(C + k d) lambda (x - x_cg) is quadratic: the critical tail force was 0.44 %
off the hinge formulation below and 1.5 % off the continuous beam's.

The checks: the perturbation of the masses (the roots must move by about
the round-off of a well-conditioned problem), the units (the same problem in
other units has the same roots, scaled), the direct parts against the
difference form where the latter is exact, and the roots against two
independent formulations: the rigid-body-and-hinge matrix of
tests/unit/test_flight.py (no influence coefficients, no string matrix, no
elimination of the rigid root; affine in the axial scale in every reading)
and the shooting solution of the continuous beam (tests/reference).
"""

import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import lvlib
from lvlib import flight_stability
from lvlib.model.vehicle import crossflow_factor
from lvlib.stability import flight
from lvlib.stability.flight import AXIAL_MODELS
from lvlib.structure.beam import SparseBeam

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from reference.shooting import (  # noqa: E402
    Params,
    beam_from_vehicle,
    determinant,
    switches_from_vehicle,
)
from reference.shooting import _roots as shooting_roots  # noqa: E402
from test_flight import (  # noqa: E402
    CJ,
    CNA,
    KAPPA,
    MASS,
    X,
    hinge_matrix,
    hinge_vehicle,
    smallest_positive_root,
)

FINS = (0.0, 7.5 * 0.0254)  # the deck's stations 0 to 3 (its &KASPAN)
D_HINGE = np.array([0.02, 0, 0, 0, 0.01, 0.02, 0.05])


@pytest.fixture(scope="module")
def nasa():
    return lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))


def roots(v, **kw):
    r = flight_stability(v, lift_multiplier_range=FINS, **kw)
    return {
        "critical_thrust_N": r.critical_thrust_N,
        "critical_tail_axial_force_N": r.critical_tail_axial_force_N,
        "lift_multiplier_div": r.lift_multiplier_div,
    }


def test_the_roots_do_not_move_with_a_round_off_change_of_the_masses(nasa):
    """A 1e-14 relative change of the NASA deck's masses at 4,000 stations
    (every term on: thrust, drag, crossflow, couple).  The roots are of
    moderate condition (q_div moves by ~1e-12); measured after the direct
    assembly: critical thrust 1.2e-12, tail force 4.7e-12, K1 3e-13.  Before,
    the critical thrust moved by 5.2e-9."""
    v = nasa.lumped(counts=nasa.segment_counts(4000))
    assert v.n_stations >= 4000
    base = roots(v)
    assert all(x is not None for x in base.values())
    rng = np.random.default_rng(1)
    for _ in range(2):
        m = v.mass * (1 + 1e-14 * rng.standard_normal(v.mass.size))
        moved = roots(replace(v, mass=m))
        for f, x in base.items():
            assert abs(moved[f] / x - 1) < 1e-11, f


@pytest.mark.parametrize("k", [1e-6, 1e6])
def test_the_roots_do_not_depend_on_the_units(nasa, k):
    """The same problem in other units: EI, q and T times k, the joint
    flexibilities divided by k, the masses, lengths and areas kept, so that
    every force is k times and (with the masses kept) every acceleration;
    the crossflow's lambda_cf (x - x_cg) a / U^2 stays an angle when U^2 is
    k times.  Then the critical thrust and tail force scale by k exactly and
    K1 does not change: here to 1e-12 (the rounding of the scaled data)."""
    v = nasa.lumped(counts=nasa.segment_counts(500))
    base = roots(v)
    w = replace(
        v,
        ei=v.ei * k,
        joint_kappa=v.joint_kappa / k,
        dynamic_pressure=v.dynamic_pressure * k,
        thrust=v.thrust * k,
        speed=v.speed * np.sqrt(k),
    )
    scaled = roots(w)
    assert scaled["critical_thrust_N"] == pytest.approx(
        k * base["critical_thrust_N"], rel=1e-12
    )
    assert scaled["critical_tail_axial_force_N"] == pytest.approx(
        k * base["critical_tail_axial_force_N"], rel=1e-12
    )
    assert scaled["lift_multiplier_div"] == pytest.approx(
        base["lift_multiplier_div"], rel=1e-12
    )


def terms(v, T=None, drag=True, crossflow=True, body_moment=True, model="pull-up"):
    """The flight module's terms of a lumped vehicle, as flight_stability
    builds them."""
    T_, d, cross, bm = flight.resolve_terms(
        v, thrust=T, drag=drag, crossflow=crossflow, body_moment=body_moment
    )
    lam = crossflow_factor(v, v.speed, False) if cross else 0.0
    s = np.asarray(v.cma_s, float) if bm else None
    return flight._Terms(C=v.cna_s.copy(), s=s, d=d, T=T_, lam=lam, model=model)


def dense(A):
    return A.toarray()


def test_direct_parts_are_the_difference_to_its_round_off(nasa):
    """The direct part must be the difference N(1) - N(0) of two assemblies
    to that difference's own round-off, entry by entry: |B - (N(1) - N(0))|
    <= 2 eps (|N(1)| + |N(0)|) (30 stations, crossflow and couple on):

    * K1 (T = 0, d = 0): N(C) - N(C - c_in) with c_in = C on the fins;
    * the thrust (d = 0), in the (psi, a') and LAR-12004's (theta_0, a_z)
      forms (the latter's theta_0 column (q C + mu) - q C is one where the
      difference loses eps q C / mu of the part: 1e-11 here);
    * every axial load scaled, where the (psi, a') form is affine in it (no
      crossflow) and, with the crossflow, in the (theta_0, a_z) form."""
    v = nasa.lumped(30)
    mod = SparseBeam(v)
    q = v.dynamic_pressure
    eps = np.finfo(float).eps

    def close(direct, one, zero):
        D, N1, N0 = dense(direct), dense(one), dense(zero)
        assert np.abs(D).max() > 0
        assert (np.abs(D - (N1 - N0)) <= 2 * eps * (np.abs(N1) + np.abs(N0))).all()

    # K1
    t = terms(v, T=0.0, drag=False)
    c_in = np.where((v.x >= FINS[0]) & (v.x <= FINS[1]), t.C, 0.0)
    direct = flight._pencil_part(mod, t, q, flight._direction(t, C=c_in))
    out = replace(t, C=t.C - c_in)
    close(direct, flight._pencil(mod, t, q), flight._pencil(mod, out, q))
    # the thrust, in both forms
    for model in ("pull-up", "lar12004"):
        t = terms(v, T=0.0, drag=False, model=model)
        form, part = flight._in_thrust(t)
        direct = part(mod, t, q, flight._direction(t, T=1.0))
        close(direct, form(mod, replace(t, T=1.0), q), form(mod, t, q))
    # the axial scale
    for crossflow in (False, True):
        t = terms(v, crossflow=crossflow)
        form, part = flight._in_axial(t)
        assert (form is flight._fixed_q) == crossflow
        t0 = replace(t, T=0.0, d=np.zeros_like(t.d))
        direct = part(mod, t0, q, flight._direction(t, T=t.T, d=t.d))
        close(direct, form(mod, t, q), form(mod, t0, q))


def test_the_psi_form_is_quadratic_in_the_axial_scale_with_crossflow_and_drag(
    nasa,
):
    """Why the tail force with the pull-up's crossflow and drag is solved in
    (theta_0, a_z): N(k) of the (psi, a') form has a second difference
    N(2) - 2 N(1) + N(0) = 2 Q e_psi^T with Q = (T/M) d lambda (x - x_cg) on
    the load rows (and nothing else), while the (theta_0, a_z) form's is
    zero to round-off.  The (psi, a') part refuses that direction."""
    v = nasa.lumped(30)
    mod = SparseBeam(v)
    q = v.dynamic_pressure
    t = terms(v)
    lam = crossflow_factor(v, v.speed, False)
    for form in (flight._pencil, flight._fixed_q):
        N = [dense(form(mod, replace(t, T=k * t.T, d=k * t.d), q)) for k in (0, 1, 2)]
        second = N[2] - 2 * N[1] + N[0]
        scale = np.abs(N[1]).max()
        if form is flight._fixed_q:
            assert np.abs(second).max() < 1e-12 * scale
            continue
        psi = second.shape[0] - 2  # the psi column
        Q = t.T / mod.M * t.d * lam * mod.dx
        psi_scale = np.abs(N[1][:, psi]).max()
        assert np.abs(Q).max() > 1e-6 * psi_scale  # not round-off
        want = np.zeros(second.shape[0])
        want[: v.n_stations] = 2 * Q
        np.testing.assert_allclose(second[:, psi], want, atol=1e-14 * psi_scale)
        second[:, psi] = 0.0
        assert np.abs(second).max() < 1e-12 * scale
    t0 = replace(t, T=0.0, d=np.zeros_like(t.d))
    with pytest.raises(ValueError, match="not affine"):
        flight._pencil_part(mod, t0, q, flight._direction(t, T=t.T, d=t.d))


@pytest.mark.parametrize("model", AXIAL_MODELS)
def test_hinge_critical_tail_force_in_every_reading(model):
    """The critical tail axial force against the hinge formulation, every
    axial load scaled by k: with the crossflow and drag, det of the 3 x 3
    hinge matrix at (k T, k d) is affine in k in every reading (its
    unknowns are theta, phi, a); k_crit f_tail with f_tail = T (no base
    drag).  Agreement to 1e-8 (the hinge vehicle's flexure is 1e-12 of its
    joint's).  The pull-up reading was 0.44 % off before."""
    U, T = 60.0, 2e4
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, d=D_HINGE, speed=U, thrust=T)
    q = 0.5 * flight_stability(v, crossflow=True, model=model).q_div_Pa
    fs = flight_stability(v, q=q, crossflow=True, model=model)
    assert fs.tail_axial_force_N == T
    k = smallest_positive_root(
        lambda k: hinge_matrix(
            X, MASS, CNA, CJ, KAPPA, q, k * T, d=k * D_HINGE, lam=1 / U**2, model=model
        ),
        1.0,
    )
    assert k is not None
    assert fs.critical_tail_axial_force_N == pytest.approx(k * T, rel=1e-8)


def test_critical_tail_force_of_the_nasa_deck_against_the_continuous_beam(nasa):
    """The deck's critical tail axial force in the continuous limit against
    the shooting solution of the continuous beam with thrust, drag (and base
    drag) scaled together by k (tests/reference/shooting.py, DOP853 at rtol
    1e-12, a root of its determinant in k): 26,976.643 N both (measured
    3.7e-9 apart, lvlib at rtol = 1e-8); lvlib had 26,574.7 N.  The critical
    thrust, by the same reference, is tests/validation/test_flight_reference.py's."""
    sw = switches_from_vehicle(nasa, "pull-up")
    q, T, base = nasa.dynamic_pressure, sw["thrust"], sw["base_cd_s"]
    beam = beam_from_vehicle(nasa)

    def det(k):
        s = dict(sw, thrust=k * T, base_cd_s=k * base)
        return determinant(replace(beam, dcd=beam.dcd * k), Params(q=q, **s))

    k = shooting_roots(det, np.linspace(1.0, 30.0, 30), 1)[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        fs = flight_stability(nasa, rtol=1e-8)  # (the default 1e-6: 5e-7 stated)
    f_tail = T - q * base
    assert fs.tail_axial_force_N == pytest.approx(f_tail, rel=1e-14)
    err = fs.error_estimate["critical_tail_axial_force_N"]
    assert err < 1e-8 * fs.critical_tail_axial_force_N
    # within twice the estimate (docs/accuracy.md), the shooting's own error
    # (DOP853 at 1e-12) aside
    assert abs(fs.critical_tail_axial_force_N - k * f_tail) <= 2 * err + 1e-10 * (
        k * f_tail
    )
