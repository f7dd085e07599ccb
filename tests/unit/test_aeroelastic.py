"""Divergence and static margins: closed forms and the q_div / margin identity."""

import numpy as np
import pytest
from strategies import random_vehicle

from lvlib import Vehicle, VehicleDataError, divergence, static_margin, sweep_cna_s0


def hinge_vehicle(kappa=2e-6, c0=1.5):
    """Two (practically) rigid bodies joined at x = c = 4 m by a rotational
    spring; EI = 1e15 N m^2 makes bending 1e-9 of the hinge's flexibility.
    Station 2 sits exactly at the hinge and so belongs to the aft body."""
    x = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
    m = np.array([80.0, 120.0, 60.0, 90.0, 70.0, 40.0])
    cna = np.array([c0, 0.0, 0.25, 0.4, 0.0, 0.6])
    return Vehicle(
        "hinge",
        x,
        m,
        [0.0],
        [1e15],
        "step",
        joint_x=[4.0],
        joint_kappa=[kappa],
        cna_s=cna,
    )


def hinge_q_div(v: Vehicle) -> float | None:
    r"""Closed form for two rigid bodies A (x <= c) and B (x > c).

    Clamp A at station 0: the only deformation is the hinge rotation phi, so
    the slope is 0 on A and phi on B.  With a = u gammadot, b = v/u,
    F_r = m_r a - q C_r (b - theta_r).  Write, for body B, M_B... as
    Q_B = sum_B m (x - c), C_B = sum_B C, P_B = sum_B C (x - c); totals M,
    Cbar; g = x_cg - c, e = x_cp - c.  Then

      sum F = 0:            M a - q Cbar b + q C_B phi = 0
      sum (x - c) F = 0:    M g a - q Cbar e b + q P_B phi = 0
      hinge:                phi = kappa (Q_B a - q P_B b + q P_B phi).

    The first two give a = q phi (C_B e - P_B) / (M (g - e)) and
    b = phi (g C_B - P_B) / (Cbar (g - e)); the third then reads phi = q K phi
    with

      K = kappa [P_B + ((C_B e - P_B) Q_B / M - P_B (g C_B - P_B) / Cbar) / (g - e)],

    so q_div = 1 / K when K > 0, and no divergence otherwise.
    """
    c = v.joint_x[0]
    kappa = v.joint_kappa[0]
    x, m, C = v.x, v.mass, v.cna_s
    B = x > c
    M, Cbar = m.sum(), C.sum()
    g = m @ x / M - c
    e = C @ x / Cbar - c
    Q_B = m[B] @ (x[B] - c)
    C_B = C[B].sum()
    P_B = C[B] @ (x[B] - c)
    K = kappa * (
        P_B + ((C_B * e - P_B) * Q_B / M - P_B * (g * C_B - P_B) / Cbar) / (g - e)
    )
    return 1.0 / K if K > 0 else None


@pytest.mark.parametrize("kappa", [1e-6, 2e-6, 1e-5])
@pytest.mark.parametrize("c0", [1.5, 2.5, 4.0])
def test_two_body_hinge_closed_form(kappa, c0):
    v = hinge_vehicle(kappa, c0)
    ref = hinge_q_div(v)
    got = divergence(v).q_div
    assert ref is not None
    assert got == pytest.approx(ref, rel=1e-6)
    # halving the hinge flexibility doubles q_div (rigid bodies: q_div ~ 1/kappa)
    assert divergence(hinge_vehicle(kappa / 2, c0)).q_div == pytest.approx(
        2 * got, rel=1e-6
    )


def test_two_body_hinge_unstable_vehicle_does_not_diverge():
    """With C_0 = 0.8 the centre of pressure is forward of the c.g.; the closed
    form's K is negative there, and lvlib agrees that there is no q_div."""
    v = hinge_vehicle(2e-6, 0.8)
    assert static_margin(v).rigid < 0
    assert hinge_q_div(v) is None and divergence(v).q_div is None


def test_lift_only_at_tail_never_diverges():
    """All lift at station 0, the clamp: no elastic angle of attack can change
    any aerodynamic load, so the trim problem has no eigenvalue."""
    v = random_vehicle(np.random.default_rng(0), 10, "step", 2)
    c = np.zeros(10)
    c[0] = 2.0
    v = Vehicle(
        "tail-only",
        v.x,
        v.mass,
        v.ei_x,
        v.ei,
        "step",
        joint_x=v.joint_x,
        joint_kappa=v.joint_kappa,
        cna_s=c,
    )
    d = divergence(v, q=5e4)
    assert d.q_div is None and not d.diverges
    assert d.stability_index == 0.0 and d.meets_criterion


@pytest.mark.parametrize("seed", range(6))
def test_flexible_margin_identity(seed):
    """x_sm(q = 0) = x_sm,rig, and x_sm changes sign exactly at q_div: a zero
    flexible margin means a deformed equilibrium with no pitching moment,
    which is the divergence eigenvector."""
    v = random_vehicle(np.random.default_rng(seed), 12, None, 2)
    sm0 = static_margin(v, 0.0)
    assert sm0.flexible == pytest.approx(sm0.rigid, rel=1e-12)
    qd = divergence(v).q_div
    assert qd is not None
    at = static_margin(v, qd).flexible
    assert abs(at) < 1e-7 * abs(sm0.rigid)
    lo, hi = static_margin(v, 0.99 * qd).flexible, static_margin(v, 1.01 * qd).flexible
    assert np.sign(lo) == np.sign(sm0.rigid) and np.sign(hi) == -np.sign(sm0.rigid)


def test_rigid_margin_and_criteria():
    """x_cp = sum x C / sum C by hand; criteria against L/15 and D_max."""
    v = hinge_vehicle()
    sm = static_margin(v)
    x_cp = (v.x @ v.cna_s) / v.cna_s.sum()
    x_cg = (v.x @ v.mass) / v.mass.sum()
    assert sm.x_cp == pytest.approx(x_cp) and sm.x_cg == pytest.approx(x_cg)
    assert sm.rigid == pytest.approx(x_cg - x_cp)
    assert sm.length_criterion == pytest.approx(10.0 / 15)
    assert sm.meets_length_criterion == (sm.rigid >= 10.0 / 15)
    assert sm.meets_diameter_criterion is None


def test_translation_invariance():
    v = random_vehicle(np.random.default_rng(11), 10, "linear", 2)
    w = v.shifted(-3.25)
    assert divergence(w).q_div == pytest.approx(divergence(v).q_div, rel=1e-9)
    a, b = static_margin(v, 1e4), static_margin(w, 1e4)
    assert b.flexible == pytest.approx(a.flexible, rel=1e-9)
    assert b.x_cg == pytest.approx(a.x_cg - 3.25)


def test_sweep_against_the_independent_formulation():
    """Each row of the sweep (influence coefficients computed once for all
    C_0) against the finite-element formulation of lvlib.verification, which shares no
    code with it: q_div, q/q_div and the flexible margin at the flight q."""
    from lvlib.verification import fem_divergence, fem_static_margin

    v = random_vehicle(np.random.default_rng(17), 12, "linear", 2)
    vals = [1.2, 2.0, 3.5]
    q = 0.3 * divergence(v, cna_s0=vals[0]).q_div
    df = sweep_cna_s0(v, vals, q=q)
    for row, c0 in zip(df.itertuples(), vals, strict=True):
        qd = fem_divergence(v, cna_s0=c0)
        fm = fem_static_margin(v, q, cna_s0=c0)
        assert row.q_div_Pa == pytest.approx(qd, rel=1e-8)
        assert row.q_over_q_div == pytest.approx(q / qd, rel=1e-8)
        assert row.static_margin_rigid_m == pytest.approx(fm.rigid, rel=1e-10)
        assert row.static_margin_flexible_m == pytest.approx(fm.flexible, rel=1e-8)


def test_cna_s0_override_and_stability_index():
    v = hinge_vehicle(c0=1.5)
    a = divergence(v, cna_s0=4.0, q=1e4)
    b = divergence(hinge_vehicle(c0=4.0), q=1e4)
    assert a.q_div == pytest.approx(b.q_div, rel=1e-12)
    assert divergence(v).stability_index is None


def test_total_lift_must_be_positive():
    """With sum C <= 0 the 'centre of pressure' flips to the wrong side and
    x_cg - x_cp no longer says which way the vehicle turns: refuse, naming the
    column, rather than report a margin."""
    v = hinge_vehicle()
    with pytest.raises(
        VehicleDataError, match=r"column cna_s with C_0 = -1.25: the total"
    ):
        divergence(v, cna_s0=-v.cna_s[1:].sum())
    with pytest.raises(VehicleDataError, match="total C_N_alpha S must be > 0"):
        static_margin(v, cna_s0=-5.0)
    with pytest.raises(ValueError, match="cna_s0 must be a finite number"):
        divergence(v, cna_s0=float("nan"))


def test_bad_arguments():
    v = hinge_vehicle()
    with pytest.raises(ValueError, match="dynamic pressure"):
        static_margin(v, -1.0)
    no_aero = Vehicle("n", v.x, v.mass, v.ei_x, v.ei, "step")
    with pytest.raises(ValueError, match="C_N_alpha S"):
        divergence(no_aero)
    with pytest.raises(ValueError, match="centre of gravity"):
        # C_0 chosen to put x_cp exactly on x_cg
        x_cg = v.x_cg
        rest = v.cna_s[1:]
        c0 = (rest @ v.x[1:] - x_cg * rest.sum()) / x_cg
        divergence(v, cna_s0=c0)


def test_statically_unstable_vehicle_is_flagged():
    """With the centre of pressure forward of the c.g. the rigid vehicle is
    unstable whatever q/q_div says; the result and the sweep say so."""
    v = hinge_vehicle(2e-6, 0.8)
    d = divergence(v, q=1e4)
    assert d.rigid_static_margin < 0 and not d.statically_stable
    assert d.meets_criterion is False  # whatever q/q_div says
    assert divergence(v, cna_s0=4.0).statically_stable
    df = sweep_cna_s0(v, [0.8, 4.0], q=1e4)
    assert df["statically_stable"].tolist() == [False, True]


# -- issue 10: no silently wrong number -----------------------------------------


def test_total_lift_zero_up_to_round_off_is_refused():
    """A3: C = 0.1, 0.2, -0.3, 0 sums to 5.6e-17 in floating point, not 0;
    x_cp would be -7e15 m.  The total is judged against sum |C| and refused,
    naming stations.csv; so is ram3's C_0 that cancels the body's lift."""
    v = hinge_vehicle()
    w = Vehicle(
        "round-off",
        v.x[:4],
        v.mass[:4],
        v.ei_x,
        v.ei,
        "step",
        cna_s=np.array([0.1, 0.2, -0.3, 0.0]),
    )
    assert w.cna_s.sum() != 0  # the round-off this test is about
    with pytest.raises(VehicleDataError, match="stations.csv, column cna_s: the total"):
        static_margin(w)
    from pathlib import Path

    import lvlib

    ram3 = lvlib.load_vehicle(Path(__file__).parents[2] / "data" / "ram3")
    with pytest.raises(VehicleDataError, match=r"ram3.stations.csv.*C_0 = -0.98"):
        divergence(ram3, cna_s0=-0.9803339875590992)


def test_neutral_stability_names_the_file_and_uses_a_relative_tolerance():
    """x_cp on x_cg up to round-off (relative to the length) is neutral."""
    v = hinge_vehicle()
    rest = v.cna_s[1:]
    c0 = (rest @ v.x[1:] - v.x_cg * rest.sum()) / v.x_cg
    for nudge in (1.0, 1.0 + 1e-13):
        with pytest.raises(ValueError, match="stations.csv.*centre of gravity"):
            divergence(v, cna_s0=c0 * nudge)


def test_huge_q_gives_the_finite_limit_not_nan():
    """A8: at q = 1e300 the margin system is I - q K with K of rank < n (row 0
    is the clamp); equilibrated rows keep it well conditioned.  The margin
    tends to a limit as q -> infinity: 1e20 and 1e300 agree, and the
    independent finite-element formulation agrees at 1e12."""
    from lvlib.verification import fem_static_margin

    v = random_vehicle(np.random.default_rng(3), 12, "linear", 2)
    a, b = static_margin(v, 1e20).flexible, static_margin(v, 1e300).flexible
    assert np.isfinite(b) and b == pytest.approx(a, rel=1e-9)
    fm = fem_static_margin(v, 1e12).flexible
    assert static_margin(v, 1e12).flexible == pytest.approx(fm, rel=1e-6)


def test_overflowing_aerodynamic_load_is_an_error():
    """A8: C_0 = 1e308 makes q C_0 overflow: an error naming the cause."""
    v = hinge_vehicle()
    with pytest.raises(ValueError, match="stations.csv.*not finite.*overflow"):
        static_margin(v, 1e4, cna_s0=1e308)


def test_ill_conditioned_margin_is_refused_but_q_div_is_right():
    """C2: ram3 with the 10.48 m joint's kappa at 2.7e13 rad/(N m) (a hinge):
    q_div becomes tiny, which the finite-element formulation confirms; at the
    flight q the margin system's condition number is ~1e17 and three
    formulations disagree in the first digit, so the margin is refused with a
    message naming the file; below q_div it agrees with the FE formulation."""
    import dataclasses
    from pathlib import Path

    import lvlib
    from lvlib.verification import fem_divergence, fem_static_margin

    ram3 = lvlib.load_vehicle(Path(__file__).parents[2] / "data" / "ram3")
    kappa = ram3.joint_kappa.copy()
    kappa[ram3.joint_x == 10.48] = 2.7e13
    v = dataclasses.replace(ram3, joint_kappa=kappa)
    qd = divergence(v).q_div
    assert qd == pytest.approx(fem_divergence(v), rel=1e-8)
    with pytest.raises(ValueError, match="stations.csv.*ill-conditioned"):
        static_margin(v, v.dynamic_pressure)
    got = static_margin(v, 0.5 * qd).flexible
    assert got == pytest.approx(fem_static_margin(v, 0.5 * qd).flexible, rel=1e-8)


def test_cli_stability_edge_cases_give_one_line_or_a_finite_margin(capsys):
    """Issue 10 from the command line: the cancelling C_0 (A3) and C_0 = 1e308
    (A8) end with exit status 2 and one line naming stations.csv; q = 1e300
    prints a finite flexible margin, not 'nan m'."""
    from pathlib import Path

    from lvlib.cli import main

    ram3 = str(Path(__file__).parents[2] / "data" / "ram3")
    for args in (["--cna-s0", "-0.9803339875590992"], ["--cna-s0", "1e308"]):
        assert main(["stability", ram3, *args]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "stations.csv" in err[0]
    assert main(["stability", ram3, "--q", "1e300"]) == 0
    out = capsys.readouterr().out
    line = next(s for s in out.splitlines() if "flexible static margin" in s)
    value = line.split("at q", 1)[1].split()[0]  # "<margin> m   (q >= q_div: ...)"
    assert "nan" not in line and np.isfinite(float(value))
    assert "past divergence" in line  # q = 1e300 Pa is far above q_div
