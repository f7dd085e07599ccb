r"""lvlib.stability.flight against closed forms, an independent rigid-body formulation
and invariants.

Two rigid bodies and a hinge (discrete).  Stations n at x_n (mass m_n, lift
C_n, couple s_n, drag d_n); body A holds the stations with x_n <= c (a station
at the joint belongs to the aft side), body B the others; the joint at c has
flexibility kappa and EI is so large that the bodies are rigid (1e-12 of the
joint's compliance).  With z = 0 at the tail, tail attitude th and joint
rotation phi, the centreline is z_n = th x_n on A and th x_n + phi (x_n - c)
on B; the slopes are th and th + phi.  Loads (spec of issue 9):
alpha_n = slope_n - lam (x_n - x_cg) a / U^2, lift q C_n alpha_n, couple
q s_n alpha_n, inertia -m_n a, axial loads p_n = m_n a_x + q d_n along -x at
(x_n, z_n) with a_x = (T - q sum d) / M, thrust T at the tail along A's axis
(z component T th).  Three equations, linear in (th, phi, a):

1. force:   sum (q C alpha - m a) + T th = 0;
2. moment about the tail point (where T acts):
   sum (q C alpha - m a) x + sum q s alpha + sum p z = 0
   (a force (-p, 0) at (x, z) has the moment -z (-p) = p z);
3. hinge:   phi = kappa M_c, M_c = sum_B [(q C alpha - m a)(x - c)
   + q s alpha + p (z - z_c)], z_c = th c.

Each coefficient is affine in q (or in T, or in the multiplier K1 of C over
a range): det = 0 is a 3 x 3 generalized eigenproblem.  q = 0 is always a
root (a rigid rotation, with a = T th / M); the divergence is the smallest
root > 0.  This shares nothing with lvlib.stability.flight (no influence coefficients,
no string matrix, no elimination of the rigid root).

For three stations (0 at x = 0, 1 at c, 2 at L), no drag, couple or
crossflow, eliminating th and a by hand (F x_cg subtracted from the moment
makes T th cancel) gives a closed form linear in T:

    q_div = [S e / (kappa l) - T mu2 (C2 l + S e - mu2 S l)]
            / (C2 [C2 (L - x_cg) + (1 - mu2) S e - mu2 S (L - x_cg)]),

with S = sum C, e = x_cg - x_cp, l = L - c, mu2 = m2 / M.
"""

import json
import warnings

import numpy as np
import pytest
import scipy.linalg

import lvlib
from lvlib import Vehicle, flight_stability, modes_under_thrust
from lvlib.stability.flight import AXIAL_MODELS

RIGID_EI = 1e12


def hinge_vehicle(x, m, C, c, kappa, s=None, d=None, **kw):
    x = np.asarray(x, float)
    L = x[-1] - x[0]
    return Vehicle(
        name="hinge",
        x=x,
        mass=m,
        ei_x=[x[0]],
        ei=[RIGID_EI * L / kappa],  # flexure compliance L/EI = 1e-12 kappa
        joint_x=[c],
        joint_kappa=[kappa],
        cna_s=C,
        cma_s=s,
        cd_s=d,
        **kw,
    )


def hinge_matrix(x, m, C, c, kappa, q, T, s=None, d=None, lam=0.0, model="pull-up"):
    """The 3 x 3 matrix of the docstring's equations, unknowns (th, phi, a).

    ``model``: where the axial loads point in the pull-up (with the
    crossflow lam = 1/U^2).  Each station's relative wind is turned by
    (x - x_cg) a / U^2 from the centre of gravity's, the tail's by
    -x_cg a / U^2; "pull-up" turns the drag q d with its station's wind (a
    transverse load -lam q d (x - x_cg) a), "lar12004" turns every axial
    load p with the tail's (+lam x_cg p a), "cg" none.
    """
    x, m, C = (np.asarray(v, float) for v in (x, m, C))
    s = np.zeros_like(x) if s is None else np.asarray(s, float)
    d = np.zeros_like(x) if d is None else np.asarray(d, float)
    M = m.sum()
    x_cg = m @ x / M
    B = x > c
    # each quantity as a row of coefficients of (th, phi, a)
    slope = np.zeros((x.size, 3))
    slope[:, 0] = 1.0
    slope[B, 1] = 1.0
    alpha = slope.copy()
    alpha[:, 2] = -lam * (x - x_cg)
    z = np.zeros((x.size, 3))
    z[:, 0] = x
    z[B, 1] = x[B] - c
    f = q * C[:, None] * alpha
    f[:, 2] -= m
    g = q * s[:, None] * alpha
    p = m * (T - q * d.sum()) / M + q * d
    if model == "pull-up":
        f[:, 2] -= lam * q * d * (x - x_cg)
    elif model == "lar12004":
        f[:, 2] += lam * x_cg * p
    force = f.sum(0) + np.array([T, 0.0, 0.0])
    moment = x @ f + g.sum(0) + p @ z
    zc = np.array([c, 0.0, 0.0])
    mc = (x[B] - c) @ f[B] + g[B].sum(0) + p[B] @ (z[B] - zc)
    hinge = np.array([0.0, 1.0, 0.0]) - kappa * mc
    return np.array([force, moment, hinge])


def smallest_positive_root(fun, scale):
    """Smallest root > 0 of det(fun(t)) = 0, fun affine in t."""
    A = fun(0.0)
    B = fun(1.0) - A
    lam = scipy.linalg.eig(A, -B, right=False)
    lam = lam[np.isfinite(lam) & (np.abs(lam.imag) < 1e-9 * np.abs(lam))].real
    lam = lam[lam > 1e-9 * scale]
    return lam.min() if lam.size else None


# a vehicle with several stations per body, tail fins, nose lift
X = np.array([0.0, 0.8, 2.0, 3.0, 4.2, 5.0, 6.0])
MASS = np.array([30.0, 25.0, 40.0, 35.0, 20.0, 15.0, 8.0])
CNA = np.array([1.2, 0.1, 0.0, 0.05, 0.1, 0.2, 0.35])
CJ, KAPPA = 3.0, 2e-6


def test_three_station_closed_form_with_thrust():
    x, m, C = (
        np.array([0.0, 2.0, 5.0]),
        np.array([40.0, 30.0, 20.0]),
        np.array([1.5, 0.0, 0.4]),
    )
    c, kappa = 2.0, 1e-6
    M = m.sum()
    x_cg = m @ x / M
    S = C.sum()
    e = x_cg - x @ C / S
    ell = x[2] - c
    mu2 = m[2] / M
    den = C[2] * (C[2] * (x[2] - x_cg) + (1 - mu2) * S * e - mu2 * S * (x[2] - x_cg))
    v = hinge_vehicle(x, m, C, c, kappa)
    for T in (0.0, 2e4, 5e4):
        expect = (
            S * e / (kappa * ell) - T * mu2 * (C[2] * ell + S * e - mu2 * S * ell)
        ) / den
        fs = flight_stability(v, thrust=T, q=1e5)
        assert fs.q_div_Pa == pytest.approx(expect, rel=1e-9)
    # thrust lowers q_div here (compression of the forward body)
    assert flight_stability(v, thrust=5e4).q_div_Pa < flight_stability(v).q_div_Pa


@pytest.mark.parametrize(
    "terms",
    [
        dict(T=0.0),
        dict(T=3e4),
        dict(T=0.0, d=True),
        dict(T=3e4, d=True),
        dict(T=0.0, lam=True),
        dict(T=0.0, s=True),
        dict(T=2e4, d=True, lam=True, s=True),
        dict(T=2e4, d=True, lam=True, s=True, model="lar12004"),
        dict(T=2e4, d=True, lam=True, s=True, model="cg"),
        dict(T=0.0, d=True, lam=True, model="lar12004"),
    ],
)
def test_hinge_divergence_every_term(terms):
    """lvlib.stability.flight against the independent rigid-body formulation."""
    d = np.array([0.02, 0, 0, 0, 0.01, 0.02, 0.05]) if terms.get("d") else None
    s = np.array([0, 0, 0, 0, -0.01, -0.02, -0.01]) if terms.get("s") else None
    U = 300.0
    lam = 1 / U**2 if terms.get("lam") else 0.0
    T = terms["T"]
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, s=s, d=d, speed=U)
    model = terms.get("model", "pull-up")
    fs = flight_stability(
        v, thrust=T, crossflow=bool(lam), body_moment=s is not None, q=1e4, model=model
    )
    expect = smallest_positive_root(
        lambda q: hinge_matrix(
            X, MASS, CNA, CJ, KAPPA, q, T, s=s, d=d, lam=lam, model=model
        ),
        1e3,
    )
    assert fs.q_div_Pa == pytest.approx(expect, rel=1e-9)


def test_hinge_critical_thrust_and_lift_multiplier():
    d = np.array([0.02, 0, 0, 0, 0.01, 0.02, 0.05])
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, d=d)
    q = 0.6 * flight_stability(v).q_div_Pa
    fs = flight_stability(v, q=q, lift_multiplier_range=(0.0, 0.8))
    # critical thrust: the smallest T > 0 making the hinge matrix singular at q
    T_crit = smallest_positive_root(
        lambda T: hinge_matrix(X, MASS, CNA, CJ, KAPPA, q, T, d=d), 1.0
    )
    if T_crit is None:
        assert fs.critical_thrust_N is None
    else:
        assert fs.critical_thrust_N == pytest.approx(T_crit, rel=1e-8)
    # lift multiplier on stations 0 and 1 at q: det(K1) affine in K1
    rng = X <= 0.8

    def with_k1(k):
        C = np.where(rng, k * CNA, CNA)
        return hinge_matrix(X, MASS, C, CJ, KAPPA, q, 0.0, d=d)

    A, B = with_k1(0.0), with_k1(1.0) - with_k1(0.0)
    ks = scipy.linalg.eig(A, -B, right=False)
    ks = ks[np.isfinite(ks) & (np.abs(ks.imag) < 1e-9)].real
    k_expect = ks[np.argmin(np.abs(ks - 1))]
    assert 0 < k_expect < 1  # losing fin lift brings divergence at 0.6 q_div
    assert fs.lift_multiplier_div == pytest.approx(k_expect, rel=1e-9)
    # GSM exactly as the program defines it (K1_act = 1, no couple here)
    x_cg = MASS @ X / MASS.sum()
    gsm = (1 - k_expect) * CNA[rng] @ (x_cg - X[rng]) / CNA.sum()
    assert fs.generalized_static_margin_m == pytest.approx(gsm, rel=1e-9)


def test_classical_lift_multiplier_matches_divergence_in_c0():
    """K1 on the tail panel at q: q_div(K1 C_0) = q, by lvlib.divergence."""
    v = lvlib.load_vehicle(lvlib.data_path("ram3"))
    fs = flight_stability(v)
    c0 = fs.lift_multiplier_div * v.cna_s[0]
    assert lvlib.divergence(v, cna_s0=c0).q_div == pytest.approx(v.dynamic_pressure)


@pytest.mark.parametrize("name", ["ram3"])
def test_all_options_off_is_lvlib(name, sparse_pencil):
    v = lvlib.load_vehicle(lvlib.data_path(name))
    fs = flight_stability(v)
    div, sm = lvlib.assess(v)
    assert fs.q_div_Pa == pytest.approx(div.q_div, rel=1e-9)
    assert fs.static_margin_rigid_m == pytest.approx(sm.rigid, rel=1e-13)
    assert fs.static_margin_flexible_m == pytest.approx(sm.flexible, rel=1e-9)
    for c0 in (0.9, 1.2, 2.5):
        fs = flight_stability(v, cna_s0=c0, q=2e5)
        div, sm = lvlib.assess(v, cna_s0=c0, q=2e5)
        assert fs.q_div_Pa == pytest.approx(div.q_div, rel=1e-9)
        assert fs.static_margin_flexible_m == pytest.approx(sm.flexible, rel=1e-9)


def test_flexible_margin_vanishes_at_q_div_with_every_term():
    d = np.array([0.02, 0, 0, 0, 0.01, 0.02, 0.05])
    s = np.array([0, 0, 0, 0, -0.01, -0.02, -0.01])
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, s=s, d=d, speed=300.0)
    kw = dict(thrust=2e4, crossflow=True, body_moment=True)
    qd = flight_stability(v, **kw).q_div_Pa
    fs = flight_stability(v, q=qd, **kw)
    assert abs(fs.static_margin_flexible_m) < 1e-7 * v.length
    # q = 0 (the limit): with no thrust and no crossflow it is the rigid margin
    fs0 = flight_stability(v, q=0.0, body_moment=True)
    assert fs0.static_margin_flexible_m == pytest.approx(fs0.static_margin_rigid_m)
    # and it is continuous there
    fse = flight_stability(v, q=1e-3, body_moment=True)
    assert fse.static_margin_flexible_m == pytest.approx(
        fs0.static_margin_flexible_m, rel=1e-6
    )


def test_rigid_margin_terms():
    """Rigid margin: -dM_cg/dalpha / dN/dalpha of a rigid body at alpha.

    Lift q C alpha at x_n: moment about the cg q C alpha (x_n - x_cg);
    couple q s alpha; drag (-q d, 0) at height alpha (x_n - x_cg) above the
    cg: moment -alpha (x_n - x_cg)(-q d) = q d alpha (x_n - x_cg).  So
    x_sm = [sum C (x_cg - x) - sum s - sum d (x - x_cg)] / sum C.
    """
    d = np.array([0.02, 0, 0, 0, 0.01, 0.02, 0.05])
    s = np.array([0, 0, 0, 0, -0.01, -0.02, -0.01])
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, s=s, d=d)
    x_cg = MASS @ X / MASS.sum()
    fs = flight_stability(v, body_moment=True)
    expect = (CNA @ (x_cg - X) - s.sum() - d @ (X - x_cg)) / CNA.sum()
    assert fs.static_margin_rigid_m == pytest.approx(expect, rel=1e-13)


def test_short_period_and_inertia_dumbbell():
    """Two masses m1, m2 a distance l apart: I_cg = m1 m2 l^2 / (m1 + m2).

    Rigid pitch at a fixed flight path (alpha = theta, no damping):
    I theta'' = -q sum C (x_cg - x_cp) theta, so
    omega_sp = sqrt(q sum C (x_cg - x_cp) / I_cg).
    """
    m1, m2, ell = 30.0, 10.0, 4.0
    v = Vehicle(
        name="dumbbell",
        x=[0.0, 1.0, ell],
        mass=[m1, 1e-9, m2],
        ei_x=[0.0],
        ei=[1e9],
        cna_s=[2.0, 0.0, 0.5],
        dynamic_pressure=5e4,
    )
    fs = flight_stability(v)
    M = m1 + m2 + 1e-9
    x_cg = (m2 * ell + 1e-9) / M
    I_cg = m1 * x_cg**2 + 1e-9 * (1 - x_cg) ** 2 + m2 * (ell - x_cg) ** 2
    assert fs.pitch_inertia_kgm2 == pytest.approx(I_cg, rel=1e-13)
    assert fs.pitch_inertia_kgm2 == pytest.approx(
        m1 * m2 * ell**2 / (m1 + m2), rel=1e-9
    )
    x_cp = 0.5 * ell / 2.5
    assert fs.short_period_rad_s == pytest.approx(
        np.sqrt(5e4 * 2.5 * (x_cg - x_cp) / I_cg), rel=1e-12
    )


def test_axial_inertia_alone_changes_nothing():
    """The axial inertia is in equilibrium with the thrust and the drag: with
    neither, a_x = 0 and P = 0, and the answers are lvlib's classical ones.
    The invariant with content: a thrust balanced by the uniform axial
    inertia of its own acceleration (no drag) exerts no moment on a rigid
    body about its centre of gravity (the thrust line, along the body's
    axis, passes through it, and the inertia loads' resultant acts there),
    and its transverse component only turns the path (a = T th / M).  So on
    a rigid vehicle it changes neither the static margin nor the existence
    of divergence, whatever T; and q = 0 (that steady turn) is never
    reported as a divergence."""
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA)
    div = lvlib.divergence(v)
    assert flight_stability(v, thrust=0.0).q_div_Pa == pytest.approx(div.q_div, 1e-9)
    for T in (1.0, 1e3, 1e5):
        assert flight_stability(v, thrust=T).q_div_Pa > 1e-3 * div.q_div
        rigid = flight_stability(v, thrust=T, joints=False, q=3e4)
        assert rigid.static_margin_flexible_m == pytest.approx(
            rigid.static_margin_rigid_m, rel=1e-9
        )


def test_modes_under_thrust():
    v = lvlib.load_vehicle(lvlib.data_path("ram3"))
    md = lvlib.free_free_modes(v, 3)
    np.testing.assert_allclose(modes_under_thrust(v, 0.0, 3).omega, md.omega, rtol=1e-9)
    w = [modes_under_thrust(v, T, 3).omega[0] for T in (0.0, 2e5, 4e5)]
    assert w[0] > w[1] > w[2]  # compression lowers the frequency


def test_modes_under_thrust_hinge():
    """One elastic mode of three masses on two rigid bodies and a hinge, with
    the axial loads p_n = m_n T / M (q = 0).  Harmonic motion z e^{i w t}:
    inertia loads m w^2 z; with z = z0 + th x (+ phi (x - c) on B), force
    sum m w^2 z + T th = 0, moment about the displaced tail point (x = 0,
    z = z0, where the thrust acts) sum m w^2 z x + sum p (z - z0) = 0,
    hinge phi = kappa [sum_B m w^2 z (x - c) + p (z - z_c)]: det = 0 is a
    generalized eigenproblem in w^2 for (z0, th, phi)."""
    x, m = np.array([0.0, 2.0, 5.0]), np.array([40.0, 30.0, 20.0])
    c, kappa = 2.0, 1e-6
    v = hinge_vehicle(x, m, [1.0, 0, 0], c, kappa)
    for T in (0.0, 3e4):
        p = m * T / m.sum()
        # rows of z in (z0, th, phi)
        z = np.array([[1, x[0], 0], [1, x[1], 0], [1, x[2], x[2] - c]], float)
        zc = np.array([1, c, 0.0])
        A = np.array(
            [
                [0, T, 0],
                p @ (z - [1.0, 0, 0]),
                np.array([0, 0, 1.0]) - kappa * p[2] * (z[2] - zc),
            ]
        )
        # the equations are (A + w^2 Bm) (z0, th, phi) = 0
        Bm = np.array([m @ z, (m * x) @ z, -kappa * m[2] * (x[2] - c) * z[2]])
        w2 = scipy.linalg.eig(A, -Bm, right=False)
        w2 = w2[np.isfinite(w2)].real
        w2 = w2[w2 > 1e-6 * np.abs(w2).max()]
        assert w2.size == 1
        om = modes_under_thrust(v, T, 1).omega[0]
        assert om == pytest.approx(np.sqrt(w2[0]), rel=1e-8)


def test_defaults_come_from_the_file_and_errors(sparse_pencil):
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, thrust=2e4, speed=250.0, crossflow=True)
    fs = flight_stability(v)
    assert fs.thrust_N == 2e4 and fs.terms["crossflow"]
    off = flight_stability(v, thrust=0, crossflow=False)
    assert off.q_div_Pa == pytest.approx(lvlib.divergence(v).q_div, rel=1e-9)
    with pytest.raises(ValueError, match="speed"):
        flight_stability(hinge_vehicle(X, MASS, CNA, CJ, KAPPA), crossflow=True)
    with pytest.raises(ValueError, match="holds no station"):
        flight_stability(v, lift_multiplier_range=(0.1, 0.2), q=1e4)
    with pytest.raises(ValueError, match="dynamic pressure"):
        flight_stability(v, q=-1.0)


def test_no_joints_and_flutter_warning():
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA)
    stiff = flight_stability(v, joints=False)
    assert stiff.q_div_Pa is None or stiff.q_div_Pa > 1e6 * flight_stability(v).q_div_Pa
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        modes_under_thrust(v, 0.0, 1)


def test_cli_flags_and_keys(tmp_path):
    """The stability command: today's keys unchanged by default, the new keys
    beside them, and the flags reaching flight_stability."""
    import json

    from lvlib.cli import main

    d = lvlib.data_path("ram3")
    v = lvlib.load_vehicle(d)

    def run(*args, capsys=None):
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["stability", str(d), "--json", *args]) == 0
        return json.loads(buf.getvalue())

    out = run()
    div = lvlib.divergence(v)
    assert out["q_div_Pa"] == div.q_div  # today's number, exactly
    fs = flight_stability(v)
    for key, val in (
        ("critical_thrust_N", fs.critical_thrust_N),
        ("critical_tail_axial_force_N", fs.critical_tail_axial_force_N),
        ("lift_multiplier_div", fs.lift_multiplier_div),
        ("pitch_inertia_kgm2", fs.pitch_inertia_kgm2),
        ("short_period_rad_s", fs.short_period_rad_s),
        ("generalized_static_margin_m", fs.generalized_static_margin_m),
    ):
        assert out[key] == pytest.approx(val, rel=1e-12)
    out = run("--thrust", "2e5", "--lift-multiplier-range", "0", "1.0")
    fs = flight_stability(v, thrust=2e5, lift_multiplier_range=(0, 1.0))
    assert out["q_div_Pa"] == pytest.approx(fs.q_div_Pa, rel=1e-12)
    assert out["lift_multiplier_div"] == pytest.approx(fs.lift_multiplier_div)
    assert out["flight_terms"]["thrust"] is True
    out = run("--no-joints")
    assert out["q_div_Pa"] == pytest.approx(
        flight_stability(v, joints=False).q_div_Pa, rel=1e-12
    )
    assert main(["stability", str(d), "--speed", "-3"]) == 2


def test_cli_text_lines(capsys):
    """Without flags today's text is unchanged (no new lines); a flight flag
    adds the LAR-12004 lines after the existing ones."""
    from lvlib.cli import main

    d = str(lvlib.data_path("ram3"))
    assert main(["stability", d]) == 0
    plain = capsys.readouterr().out
    assert "critical thrust" not in plain
    assert main(["stability", d, "--thrust", "0"]) == 0
    more = capsys.readouterr().out
    assert more.startswith(plain.rstrip("\n"))
    fs = flight_stability(lvlib.load_vehicle(d))
    assert f"{fs.pitch_inertia_kgm2:.4f} kg m^2" in more
    assert f"{fs.lift_multiplier_div:.4f}" in more


def test_distributed_vehicle_without_a_range_reports_no_multiplier():
    """A distributed vehicle has no tail-panel station: station 0's share of
    the lift on a lumped mesh is the integral of c over half an element, which
    vanishes as the mesh is refined, so the multiplier that diverges the vehicle
    grows without bound and its "continuous limit" would be a number with no
    meaning.  Without a range the result is None (the CLI says to give one);
    with the fins' range it is a finite multiplier between 0 and 1 (the sample
    diverges below its flight q once the fins lose most of their lift)."""
    dv = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    none = lvlib.flight_stability(dv, n_stations=120)
    assert none.lift_multiplier_div is None
    assert none.generalized_static_margin_m is None
    fins = lvlib.flight_stability(
        dv, n_stations=120, lift_multiplier_range=(0.0, 7.5 * 0.0254)
    )
    assert 0.0 < fins.lift_multiplier_div < 1.0
    assert fins.generalized_static_margin_m is not None


def test_axial_readings_are_one_without_the_crossflow():
    """The three readings of where the axial loads point differ only through
    the pitch rate's turning of the relative wind (flight module docstring):
    with the crossflow off they are the same equations, to round-off."""
    nasa = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    r = {
        m: lvlib.flight_stability(nasa, crossflow=False, model=m, n_stations=60)
        for m in AXIAL_MODELS
    }
    for m in ("lar12004", "cg"):
        for f in ("q_div_Pa", "static_margin_flexible_m", "critical_thrust_N"):
            a, b = getattr(r["pull-up"], f), getattr(r[m], f)
            assert b == pytest.approx(a, rel=1e-12), (m, f)


def test_axial_readings_on_the_command_line(capsys):
    """`--lar12004` is `--model lar12004`, which is the API's model=; with the
    crossflow on, the text says which reading was used."""
    from lvlib.cli import main

    d = str(lvlib.data_path("lar12004_sample"))
    assert main(["stability", d, "--lar12004", "--json", "--no-body-moment"]) == 0
    out = json.loads(capsys.readouterr().out)
    nasa = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    want = lvlib.flight_stability(nasa, model="lar12004", body_moment=False)
    assert out["q_div_Pa"] == pytest.approx(want.q_div_Pa, rel=1e-12)
    assert out["flight_terms"]["model"] == "lar12004"
    assert main(["stability", d]) == 0
    assert "relative wind" in capsys.readouterr().out
    assert main(["stability", d, "--model", "tail"]) == 2


@pytest.mark.parametrize("model", AXIAL_MODELS)
def test_hinge_critical_thrust_in_every_reading(model):
    """With the crossflow and drag on, the critical thrust of each reading of
    the axial loads against the hinge formulation (unknowns theta, phi, a:
    affine in T in every reading).  LAR-12004's reading makes the rigid
    root's a = T theta / (M beta) depend on T through beta, so a pencil in
    the (psi, a') unknowns would not be affine in T: lvlib solves the
    fixed-q problems in (theta_0, a_z) (this test failed with the other)."""
    d = np.array([0.02, 0, 0, 0, 0.01, 0.02, 0.05])
    U = 60.0
    v = hinge_vehicle(X, MASS, CNA, CJ, KAPPA, d=d, speed=U)
    q = 0.5 * flight_stability(v, crossflow=True, model=model).q_div_Pa
    fs = flight_stability(v, q=q, crossflow=True, model=model)
    T_crit = smallest_positive_root(
        lambda T: hinge_matrix(
            X, MASS, CNA, CJ, KAPPA, q, T, d=d, lam=1 / U**2, model=model
        ),
        1.0,
    )
    assert T_crit is not None
    assert fs.critical_thrust_N == pytest.approx(T_crit, rel=1e-8)
