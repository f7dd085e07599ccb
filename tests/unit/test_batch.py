"""Batched design studies against single calls, invariants and input checks."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from strategies import random_vehicle

import lvlib
from lvlib import batch_study
from lvlib.model import scale_stiffness, stiffness_segments

DATA = Path(__file__).parents[2] / "data"
OMEGAS = ["omega_1_rad_s", "omega_2_rad_s", "omega_3_rad_s"]


def variant(v, kf, ef, mf):
    return dataclasses.replace(
        scale_stiffness(v, ef), joint_kappa=v.joint_kappa * kf, mass=v.mass * mf
    )


def single(w, q, c0):
    """The same sample by the single-call API."""
    out = dict(zip(OMEGAS, lvlib.free_free_modes(w, 3).omega, strict=True))
    if w.cna_s is not None:
        d, sm = lvlib.assess(w, q=q, cna_s0=c0)
        out.update(
            q_div_Pa=np.nan if d.q_div is None else d.q_div,
            q_over_q_div=d.stability_index,
            static_margin_rigid_m=sm.rigid,
            static_margin_flexible_m=sm.flexible,
            x_cp_m=sm.x_cp,
            statically_stable=d.statically_stable,
        )
    return out


def assert_rows_equal(df, refs, rel=1e-12):
    for s, ref in enumerate(refs):
        for k, r in ref.items():
            got = df[k].iloc[s]
            if isinstance(r, (bool, np.bool_)):
                assert bool(got) == r, (s, k)
            elif np.isnan(r):
                assert np.isnan(got), (s, k)
            else:
                assert got == pytest.approx(r, rel=rel, abs=1e-12 * abs(r)), (s, k)


@pytest.mark.parametrize("name", ["ram3", "three_stage", "uniform_beam"])
def test_batch_equals_single_calls(name):
    """Random kappa, EI (per segment) and mass factors, C_0 and q: every
    column of every sample equals the single calls on the modified Vehicle
    to 1e-12."""
    v = lvlib.load_vehicle(DATA / name)
    if name == "uniform_beam":  # a coarser beam with a joint keeps this fast
        v = dataclasses.replace(
            v,
            x=v.x[::4],
            mass=np.add.reduceat(v.mass, np.arange(0, v.n_stations, 4)),
            joint_x=np.array([0.37 * v.length]),
            joint_kappa=np.array([1e-7]),
            cna_s=None,
            station_labels=None,
        )
    rng = np.random.default_rng(7)
    N = 24
    kf = rng.lognormal(0.0, 0.4, (N, v.joint_x.size))
    ef = rng.lognormal(0.0, 0.1, (N, stiffness_segments(v)))
    mf = rng.uniform(0.8, 1.2, (N, v.n_stations))
    aero = v.cna_s is not None
    c0 = rng.uniform(0.9, 2.5, N) if aero else None
    q = rng.uniform(0.0, 5e5, N) if aero else None
    if aero:
        q[0] = 0.0  # the flexible margin is the rigid one
    df = batch_study(
        v,
        kappa_factor=kf,
        ei_factor=ef,
        mass_factor=mf,
        cna_s0=c0,
        q=q,
        chunk_bytes=200_000,  # several chunks
    )
    assert len(df) == N
    refs = [
        single(
            variant(v, kf[s], ef[s], mf[s]),
            None if q is None else q[s],
            None if c0 is None else c0[s],
        )
        for s in range(N)
    ]
    assert_rows_equal(df, refs)
    if aero:
        assert df["static_margin_flexible_m"][0] == df["static_margin_rigid_m"][0]


def test_random_vehicles_including_unstable_and_non_diverging():
    """Random vehicles with C_0 from statically unstable to stable: q_div
    (NaN where none), index and margins as the single calls."""
    rng = np.random.default_rng(21)
    for _ in range(6):
        v = random_vehicle(rng, int(rng.integers(6, 14)))
        N = 8
        c0 = rng.uniform(-0.3, 3.0, N)
        c0 = c0[c0 + v.cna_s[1:].sum() > 0.05]
        q = np.full(c0.size, 3e4)
        kf = rng.lognormal(0.0, 0.5, (c0.size, v.joint_x.size))
        df = batch_study(v, kappa_factor=kf, cna_s0=c0, q=q)
        refs = [
            single(
                dataclasses.replace(v, joint_kappa=v.joint_kappa * kf[s]), q[s], c0[s]
            )
            for s in range(c0.size)
        ]
        assert_rows_equal(df, refs, rel=1e-10)


def test_uniform_scaling_laws():
    """Scaling every EI by f and every kappa by 1/f scales omega by sqrt(f)
    and q_div by f (the flexibilities scale by 1/f); scaling all masses by
    f scales omega by 1/sqrt(f) and leaves q_div and the margins alone."""
    v = lvlib.load_vehicle(DATA / "ram3")
    f = np.array([0.5, 1.0, 3.0])
    J, ns = v.joint_x.size, stiffness_segments(v)
    base = batch_study(v, q=1e5)
    stiff = batch_study(
        v,
        ei_factor=np.repeat(f[:, None], ns, 1),
        kappa_factor=np.repeat(1 / f[:, None], J, 1),
        q=1e5 * f,
    )
    heavy = batch_study(v, mass_factor=np.repeat(f[:, None], v.n_stations, 1), q=1e5)
    for k in OMEGAS:
        np.testing.assert_allclose(stiff[k], base[k][0] * np.sqrt(f), rtol=1e-12)
        np.testing.assert_allclose(heavy[k], base[k][0] / np.sqrt(f), rtol=1e-12)
    np.testing.assert_allclose(stiff["q_div_Pa"], base["q_div_Pa"][0] * f, rtol=1e-12)
    for k in ("q_over_q_div", "static_margin_flexible_m"):
        np.testing.assert_allclose(stiff[k], base[k][0], rtol=1e-11)
    np.testing.assert_allclose(heavy["q_div_Pa"], base["q_div_Pa"][0], rtol=1e-12)


def test_scale_stiffness_linear_table_keeps_ei_where_factor_is_one():
    v = lvlib.load_vehicle(DATA / "ram3")
    same = scale_stiffness(v, np.ones(stiffness_segments(v)))
    a = lvlib.stiffness_integrals(v)
    b = lvlib.stiffness_integrals(same)
    np.testing.assert_allclose(b, a, rtol=1e-14)
    with pytest.raises(ValueError, match="positive EI factors"):
        scale_stiffness(v, np.ones(3))


def test_sweep_uses_the_batch_and_matches_single_calls():
    v = lvlib.load_vehicle(DATA / "ram3")
    vals = [0.85, 1.2, 1.59, 3.0]
    df = lvlib.sweep_cna_s0(v, vals)
    for row, c0 in zip(df.itertuples(), vals, strict=True):
        d, sm = lvlib.assess(v, cna_s0=c0)
        assert row.q_div_Pa == pytest.approx(d.q_div, rel=1e-12)
        assert row.static_margin_flexible_m == pytest.approx(sm.flexible, rel=1e-12)
    assert list(df.columns)[:3] == ["cna_s0_m2", "q_div_Pa", "q_over_q_div"]
    assert len(lvlib.sweep_cna_s0(v, [])) == 0


def test_bad_input_and_unusable_samples():
    v = lvlib.load_vehicle(DATA / "ram3")
    with pytest.raises(ValueError, match="kappa_factor must have shape"):
        batch_study(v, kappa_factor=np.ones((3, 7)))
    with pytest.raises(ValueError, match="ei_factor must be > 0"):
        batch_study(v, ei_factor=np.zeros((2, stiffness_segments(v))))
    with pytest.raises(ValueError, match="not both"):
        batch_study(v, mass=v.mass, mass_factor=np.ones(v.n_stations))
    with pytest.raises(ValueError, match="finite"):
        batch_study(v, cna_s0=[1.0, np.nan])
    # sample 1's C_0 cancels the body's lift (issue 10 A3): named, with the file
    with pytest.raises(lvlib.VehicleDataError, match=r"sample 1: .*stations.csv"):
        batch_study(v, cna_s0=[1.59, -0.9803339875590992])


def test_ill_conditioned_margin_is_nan_with_a_warning():
    """The C2 vehicle (a hinge-like joint) in a batch: q_div is computed,
    the flexible margin the single call refuses is NaN, with a warning."""
    v = lvlib.load_vehicle(DATA / "ram3")
    kf = np.ones((2, v.joint_x.size))
    kf[1, v.joint_x == 10.48] = 2.7e13 / v.joint_kappa[v.joint_x == 10.48]
    nan = r"1 samples have NaN flexible margins"
    with pytest.warns(lvlib.AccuracyWarning, match=nan):
        df = batch_study(v, kappa_factor=kf, n_modes=0)
    assert np.isfinite(df["static_margin_flexible_m"][0])
    assert np.isnan(df["static_margin_flexible_m"][1])
    assert df["q_div_Pa"][1] == pytest.approx(
        lvlib.divergence(
            dataclasses.replace(v, joint_kappa=v.joint_kappa * kf[1])
        ).q_div,
        rel=1e-10,
    )


@pytest.mark.parametrize("name", ["ram3", "three_stage"])
def test_joint_only_study_equals_single_calls(name):
    """Only the joint flexibilities vary (the Monte Carlo study of the book):
    the masses, C_N_alpha S and flexure are shared by all samples and formed
    once; every column still equals the single calls to 1e-12, over several
    chunks (the last one partial), with one joint made rigid (factor 0) and
    one 30 times softer."""
    v = lvlib.load_vehicle(DATA / name)
    rng = np.random.default_rng(11)
    N = 13
    kf = rng.lognormal(0.0, 0.5, (N, v.joint_x.size))
    kf[3, 0] = 0.0
    kf[5, -1] = 30.0
    q = np.full(N, v.dynamic_pressure or 5e4)
    q[2] = 0.0
    chunk = {"ram3": 300_000, "three_stage": 120_000}[name]  # 4 or 5 a chunk
    df = batch_study(v, kappa_factor=kf, q=q, chunk_bytes=chunk)
    refs = [
        single(dataclasses.replace(v, joint_kappa=v.joint_kappa * kf[s]), q[s], None)
        for s in range(N)
    ]
    assert_rows_equal(df, refs)
    # nothing varies but q: one shared matrix per problem, one row per sample
    same = batch_study(v, q=q[:4])
    ref = single(v, q[0], None)
    assert_rows_equal(same.iloc[[0, 1, 3]], [ref] * 3)
