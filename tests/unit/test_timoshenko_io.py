"""Issue 18's data: the shear stiffness and pitch-inertia columns, read, lumped,
refined and refused where a kernel cannot take them.

Conversion factors, written out independently of lvlib.io.units
(international inch and foot; 1 lbf = 0.45359237 kg x 9.80665 m/s^2):

    1 lbf          = 4.4482216152605 N                    (kga_lbf)
    1 lbf s^2 in   = 4.4482216152605 N s^2 x 0.0254 m
                   = 0.1129848290276167 kg m^2            (pitch_inertia_lbs2in)
    1 lbf s^2 ft   = 1.3558179483314004 kg m^2 (slug ft^2) (pitch_inertia_lbs2ft)
    1 lbf s^2      = 4.4482216152605 kg m                 (rotary_inertia_lbs2:
                     lbf s^2 in^2 of pitch inertia per inch of length)

(N s^2 = kg m: a newness of units only.)  The lumping checks use two facts of
the hat functions phi_i of the nodes: sum_i phi_i = 1 and sum_i x_i phi_i = x
on the vehicle, so sum_i J_i = int rho_I dx and sum_i x_i J_i = int x rho_I dx
exactly when J_i = int rho_I phi_i dx; for a rho_I linear on each segment
[a, b] those integrals are (b - a)(r_a + r_b)/2 and (b - a)(a (2 r_a + r_b) +
b (r_a + 2 r_b))/6, written below without lvlib.
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest
from test_loader import TOML, make

from lvlib import DistributedVehicle, Vehicle, VehicleDataError, load_vehicle
from lvlib.cli import main
from lvlib.model import (
    nondimensional,
    refine_stations,
    scale_lift,
    scale_stiffness,
    spread_joint,
)

LBF = 4.4482216152605
LBF_S2_IN = 0.1129848290276167
LBF_S2_FT = 1.3558179483314004

STATIONS_J = (
    "x_m,mass_kg,cna_s_m2,pitch_inertia_kgm2\n0,50,2,1.5\n2,80,0,0\n4,80,0.3,2\n"
    "6,60,0.4,0.25\n"
)
STIFF_KGA = "x_m,ei_Nm2,kga_N\n0,2e6,3e7\n3,1e6,2e7\n"

PROPS_TOML = """name = "dist"
[model]
kind = "distributed"
[source]
kind = "verification"
"""
PROPS = (
    "x_m,mass_per_length_kg_per_m,ei_Nm2,kga_N,rotary_inertia_kg_m,k2\n"
    "0,10,4e6,5e7,0.5,1\n"
    "1,12,3e6,4e7,0.25,0.5\n"
    "1,8,2e6,3e7,0.125,0.5\n"
    "2.5,6,1e6,2e7,0,1\n"
)


def make_dist(tmp_path, props=PROPS, joints=None):
    d = tmp_path / "dist"
    d.mkdir()
    (d / "vehicle.toml").write_text(PROPS_TOML)
    (d / "properties.csv").write_text(props)
    if joints is not None:
        (d / "joints.csv").write_text(joints)
    return d


def trapezoid(x, r):
    """int r dx and int x r dx of r linear between rows (steps as repeated x)."""
    x, r = np.asarray(x, float), np.asarray(r, float)
    a, b, ra, rb = x[:-1], x[1:], r[:-1], r[1:]
    h = b - a
    return float(np.sum(h * (ra + rb) / 2)), float(
        np.sum(h * (a * (2 * ra + rb) + b * (ra + 2 * rb)) / 6)
    )


# -- readers ------------------------------------------------------------------------


def test_lumped_columns_load(tmp_path):
    v = load_vehicle(
        make(tmp_path, {"stations.csv": STATIONS_J, "stiffness.csv": STIFF_KGA})
    )
    np.testing.assert_array_equal(v.kga, [3e7, 2e7])
    np.testing.assert_array_equal(v.pitch_inertia, [1.5, 0, 2, 0.25])


def test_columns_are_optional(tmp_path):
    v = load_vehicle(make(tmp_path))
    assert v.kga is None and v.pitch_inertia is None
    dv = load_vehicle(
        make_dist(tmp_path, "x_m,mass_per_length_kg_per_m,ei_Nm2\n0,1,1\n1,1,1\n")
    )
    assert dv.kga is None and dv.rotary_inertia is None


@pytest.mark.parametrize(
    "header, factor",
    [("pitch_inertia_lbs2in", LBF_S2_IN), ("pitch_inertia_lbs2ft", LBF_S2_FT)],
)
def test_us_customary_lumped(tmp_path, header, factor):
    st = STATIONS_J.replace("pitch_inertia_kgm2", header)
    sf = STIFF_KGA.replace("kga_N", "kga_lbf")
    v = load_vehicle(make(tmp_path, {"stations.csv": st, "stiffness.csv": sf}))
    np.testing.assert_allclose(v.kga, np.array([3e7, 2e7]) * LBF, rtol=1e-15)
    np.testing.assert_allclose(
        v.pitch_inertia, np.array([1.5, 0, 2, 0.25]) * factor, rtol=1e-15
    )


def test_distributed_columns_and_us_customary(tmp_path):
    dv = load_vehicle(make_dist(tmp_path))
    np.testing.assert_array_equal(dv.kga, [5e7, 4e7, 3e7, 2e7])
    np.testing.assert_array_equal(dv.rotary_inertia, [0.5, 0.25, 0.125, 0])
    us = PROPS.replace("kga_N", "kga_lbf").replace(
        "rotary_inertia_kg_m", "rotary_inertia_lbs2"
    )
    (tmp_path / "us").mkdir()
    dv_us = load_vehicle(make_dist(tmp_path / "us", us))
    np.testing.assert_allclose(dv_us.kga, dv.kga * LBF, rtol=1e-15)
    np.testing.assert_allclose(
        dv_us.rotary_inertia, dv.rotary_inertia * LBF, rtol=1e-15
    )


BAD_LUMPED = {
    # name: (files, regex the one-line message must match)
    "kGA zero": (
        {"stiffness.csv": "x_m,ei_Nm2,kga_N\n0,2e6,3e7\n3,1e6,0\n"},
        r"stiffness\.csv, row 2, column kga_N: kappa G A must be > 0 \(got 0\)",
    ),
    "kGA negative, US": (
        {"stiffness.csv": "x_m,ei_Nm2,kga_lbf\n0,2e6,-3e7\n3,1e6,1\n"},
        r"stiffness\.csv, row 1, column kga_lbf: kappa G A must be > 0 \(got -3e7\)",
    ),
    "kGA blank on one row": (
        {"stiffness.csv": "x_m,ei_Nm2,kga_N\n0,2e6,3e7\n3,1e6,\n"},
        r"stiffness\.csv, row 2, column kga_N: '' is not a number",
    ),
    "kGA without unit": (
        {"stiffness.csv": "x_m,ei_Nm2,kga\n0,2e6,3e7\n3,1e6,1\n"},
        r"stiffness\.csv, column 'kga': unknown header; the unit is part of the "
        r"header: kga is given as one of kga_N, kga_lbf",
    ),
    "kGA unknown unit": (
        {"stiffness.csv": "x_m,ei_Nm2,kga_kN\n0,2e6,3e7\n3,1e6,1\n"},
        r"column 'kga_kN': unknown header; .* one of kga_N, kga_lbf",
    ),
    "kGA twice": (
        {"stiffness.csv": "x_m,ei_Nm2,kga_N,kga_lbf\n0,2e6,3e7,1\n3,1e6,1,1\n"},
        r"stiffness\.csv, column kga_lbf: kga is given twice \(kga_N and kga_lbf\)",
    ),
    "kGA in the wrong file": (
        {"stations.csv": "x_m,mass_kg,kga_N\n0,1,1\n2,1,1\n4,1,1\n"},
        r"stations\.csv, column 'kga_N': unknown header; kga_N is a column of "
        r"stiffness\.csv",
    ),
    "J negative": (
        {"stations.csv": STATIONS_J.replace("80,0.3,2", "80,0.3,-2")},
        r"stations\.csv, row 3, column pitch_inertia_kgm2: the pitch inertia must "
        r"be >= 0 \(got -2\)",
    ),
    "J blank on one row": (
        {"stations.csv": STATIONS_J.replace("80,0,0", "80,0,")},
        r"stations\.csv, row 2, column pitch_inertia_kgm2: '' is not a number",
    ),
    "J without unit": (
        {"stations.csv": STATIONS_J.replace("pitch_inertia_kgm2", "pitch_inertia")},
        r"column 'pitch_inertia': unknown header; the unit is part of the header: "
        r"pitch_inertia is given as one of pitch_inertia_kgm2, pitch_inertia_lbs2in",
    ),
    "J twice": (
        {
            "stations.csv": "x_m,mass_kg,pitch_inertia_kgm2,pitch_inertia_lbs2in\n"
            "0,1,1,1\n2,1,1,1\n4,1,1,1\n"
        },
        r"stations\.csv, column pitch_inertia_lbs2in: pitch_inertia is given twice",
    ),
    "J not finite": (
        {"stations.csv": STATIONS_J.replace("80,0,0", "80,0,inf")},
        r"stations\.csv, row 2, column pitch_inertia_kgm2: 'inf' is not a finite",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_LUMPED))
def test_bad_lumped_columns_one_line_exit_2(tmp_path, case, capsys):
    files, pattern = BAD_LUMPED[case]
    files = {"stations.csv": STATIONS_J, "stiffness.csv": STIFF_KGA, **files}
    d = make(tmp_path, files)
    with pytest.raises(VehicleDataError, match=pattern):
        load_vehicle(d)
    assert main(["modes", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("lvlib: error: ")
    assert re.search(pattern, err), err


BAD_DIST = {
    "kGA zero": (
        PROPS.replace("2.5,6,1e6,2e7", "2.5,6,1e6,0"),
        r"properties\.csv, row 4, column kga_N: kappa G A must be > 0 \(got 0\)",
    ),
    "rho I negative": (
        PROPS.replace("0,10,4e6,5e7,0.5", "0,10,4e6,5e7,-0.5"),
        r"properties\.csv, row 1, column rotary_inertia_kg_m: the rotary inertia "
        r"rho I must be >= 0 \(got -0.5\)",
    ),
    "rho I blank": (
        PROPS.replace("1,8,2e6,3e7,0.125", "1,8,2e6,3e7,"),
        r"properties\.csv, row 3, column rotary_inertia_kg_m: '' is not a number",
    ),
    "rho I without unit": (
        PROPS.replace("rotary_inertia_kg_m", "rotary_inertia"),
        r"column 'rotary_inertia': unknown header; the unit is part of the header: "
        r"rotary_inertia is given as one of rotary_inertia_kg_m, rotary_inertia_lbs2",
    ),
    "pitch inertia in properties.csv": (
        PROPS.replace("rotary_inertia_kg_m", "pitch_inertia_kgm2"),
        r"column 'pitch_inertia_kgm2': unknown header; a distributed vehicle gives "
        r"its pitch inertia per unit length",
    ),
    "kGA twice": (
        PROPS.replace("kga_N,", "kga_N,kga_lbf,").replace("e7,", "e7,1,"),
        r"properties\.csv, column kga_lbf: kga is given twice",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_DIST))
def test_bad_distributed_columns_one_line_exit_2(tmp_path, case, capsys):
    props, pattern = BAD_DIST[case]
    d = make_dist(tmp_path, props)
    with pytest.raises(VehicleDataError, match=pattern):
        load_vehicle(d)
    assert main(["modes", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("lvlib: error: ")


# -- lumping a distributed vehicle -------------------------------------------------


def dist_vehicle(**kw):
    """The PROPS vehicle in code, with a joint at the step (x = 1)."""
    base = dict(
        name="d",
        x=[0, 1, 1, 2.5],
        mass_per_length=[10, 12, 8, 6],
        ei=[4e6, 3e6, 2e6, 1e6],
        k2=[1, 0.5, 0.5, 1],
        kga=[5e7, 4e7, 3e7, 2e7],
        rotary_inertia=[0.5, 0.25, 0.125, 0.0],
        joint_x=[1.0],
        joint_kappa=[1e-6],
    )
    base.update(kw)
    return DistributedVehicle(**base)


@pytest.mark.parametrize("n", [0, 7, 40, 201])
def test_lumped_pitch_inertia_is_the_exact_integral(n):
    dv = dist_vehicle()
    v = dv.lumped(n)
    total, first = trapezoid(dv.x, dv.rotary_inertia)
    assert total == pytest.approx(1.0 * 0.375 + 1.5 * 0.0625)  # by hand: 0.46875
    assert v.pitch_inertia.sum() == pytest.approx(total, rel=1e-14)
    # the first moment too, up to the split of the joint's node (1e-10 L aft
    # and forward of it, with half of J each: a change of order 1e-10)
    assert v.pitch_inertia @ v.x == pytest.approx(first, rel=1e-9)
    assert np.all(v.pitch_inertia >= 0)


def test_lumped_pitch_inertia_moment_exact_without_joint():
    dv = dist_vehicle(joint_x=[], joint_kappa=[])
    v = dv.lumped(30)
    total, first = trapezoid(dv.x, dv.rotary_inertia)
    assert v.pitch_inertia.sum() == pytest.approx(total, rel=1e-14)
    assert v.pitch_inertia @ v.x == pytest.approx(first, rel=1e-14)


def test_node_at_a_joint_gets_the_halves():
    """The two stations of the joint's node carry the aft and forward halves of
    its hat.  With elements h_a aft and h_f forward of x = 1 and rho_I linear
    on each side (r_aft, r_fwd below), the hat integrals are
    J_aft = h_a (r_aft(1 - h_a) + 2 r_aft(1)) / 6 and
    J_fwd = h_f (2 r_fwd(1) + r_fwd(1 + h_f)) / 6 (Simpson-exact for a linear
    density times a linear hat), and likewise for the mass.
    """
    dv = dist_vehicle()
    counts = np.array([4, 6])  # elements on [0, 1] and [1, 2.5]
    v = dv.lumped(counts=counts)
    i = int(np.flatnonzero(v.x < 1.0)[-1])  # the aft station of the joint's node
    assert v.x[i + 1] > 1.0 and v.x[i + 1] - v.x[i] < 1e-9
    h_a, h_f = 0.25, 0.25
    r_aft = lambda x: 0.5 - 0.25 * x  # noqa: E731  rho_I on [0, 1]
    r_fwd = lambda x: 0.125 - 0.125 * (x - 1) / 1.5  # noqa: E731  on [1, 2.5]
    assert v.pitch_inertia[i] == pytest.approx(h_a * (r_aft(0.75) + 2 * r_aft(1)) / 6)
    assert v.pitch_inertia[i + 1] == pytest.approx(
        h_f * (2 * r_fwd(1) + r_fwd(1.25)) / 6
    )
    assert v.mass[i] == pytest.approx(h_a * (11.5 + 2 * 12) / 6)


def test_lumped_kga_table_reproduces_the_rows_without_k2():
    dv = dist_vehicle()
    v = dv.lumped(25)
    assert v.interpolation == "linear"
    np.testing.assert_array_equal(v.ei_x, dv.x)
    np.testing.assert_array_equal(v.kga, dv.kga)  # not times K2 = 0.5
    np.testing.assert_array_equal(v.ei, dv.k2 * dv.ei)


def test_spread_joint_keeps_kga_and_rotary_inertia():
    """LAR-12004's reading of a joint over a segment changes EI only: kGA and
    rho_I stay the same functions of x, and sum J the same integral."""
    dv = dist_vehicle(joint_x=[1.625], joint_kappa=[1e-6])
    sp = spread_joint(dv, 0, (1.25, 2.0))
    xs = np.linspace(0, 2.5, 101)
    xs = xs[~np.isin(xs, [1.0])]  # the step itself is two-valued
    np.testing.assert_allclose(
        np.interp(xs, sp.x, sp.kga), np.interp(xs, dv.x, dv.kga), rtol=1e-14
    )
    v, v0 = sp.lumped(40), dv.lumped(40)
    assert v.pitch_inertia.sum() == pytest.approx(v0.pitch_inertia.sum(), rel=1e-14)
    segmented = replace(dv, joint_segments=np.array([[1.25, 2.0]]))
    vs = segmented.lumped(40)
    assert vs.kga is not None and vs.pitch_inertia.sum() == pytest.approx(
        trapezoid(dv.x, dv.rotary_inertia)[0], rel=1e-14
    )


def test_scale_lift_and_without_joints_keep_the_columns():
    dv = dist_vehicle(dcna_s_dx=[1, 1, 1, 1])
    s = scale_lift(dv, 2.0, (1.0, 2.5))
    assert s.lumped(20).pitch_inertia.sum() == pytest.approx(
        trapezoid(dv.x, dv.rotary_inertia)[0], rel=1e-14
    )
    w = dv.without_joints()
    np.testing.assert_array_equal(w.kga, dv.kga)
    np.testing.assert_array_equal(w.rotary_inertia, dv.rotary_inertia)


def test_lumped_uniform_carries_the_columns():
    from lvlib.model import lumped_uniform

    dv = dist_vehicle(joint_x=[], joint_kappa=[])
    v = lumped_uniform(dv, 33)
    np.testing.assert_array_equal(v.kga, dv.kga)
    assert v.pitch_inertia.sum() == pytest.approx(
        trapezoid(dv.x, dv.rotary_inertia)[0], rel=1e-13
    )


# -- lumped vehicles built from others ---------------------------------------------


def lumped_vehicle(**kw):
    base = dict(
        name="v",
        x=[0.0, 1.0, 3.0, 4.0],
        mass=[1.0, 2.0, 3.0, 1.0],
        ei_x=[0.0, 2.0, 4.0],
        ei=[1e6, 2e6, 3e6],
        interpolation="linear",
        kga=[1e8, 2e8, 3e8],
        pitch_inertia=[0.5, 2.0, 3.0, 0.0],
        cna_s=[1.0, 0.0, 0.0, 0.5],
        cd_s=[0.1, 0.2, 0.2, 0.1],
        diameter=[1.0, 1.0, 1.0, 0.5],
    )
    base.update(kw)
    return Vehicle(**base)


@pytest.mark.parametrize("n", [1, 2, 5, 16])
def test_refine_stations_keeps_the_pitch_inertia(n):
    v = lumped_vehicle()
    r = refine_stations(v, n)
    assert r.n_stations == n * (v.n_stations - 1) + 1
    assert r.pitch_inertia.sum() == pytest.approx(v.pitch_inertia.sum(), rel=1e-14)
    assert r.cd_s.sum() == pytest.approx(v.cd_s.sum(), rel=1e-14)
    np.testing.assert_array_equal(r.kga, v.kga)


def test_refine_stations_converges_to_the_piecewise_constant_rho_i():
    """J_r is read as J_r / l_r uniformly over station r's tributary length l_r
    (from the midpoints towards its neighbours): the refined stations inside
    one such share carry J proportional to their own share, and the density
    J_i / l_i tends to J_r / l_r."""
    v = lumped_vehicle()
    edges = np.array([0.0, 0.5, 2.0, 3.5, 4.0])
    density = v.pitch_inertia / np.diff(edges)  # [1, 4/3, 2, 0] kg m
    r = refine_stations(v, 64)
    trib = np.diff(np.concatenate([[r.x[0]], (r.x[:-1] + r.x[1:]) / 2, [r.x[-1]]]))
    inside = np.searchsorted(edges, r.x, side="right") - 1
    inside = np.clip(inside, 0, 3)
    away = np.min(np.abs(r.x[:, None] - edges[None, :]), axis=1) > trib
    np.testing.assert_allclose(
        (r.pitch_inertia / trib)[away], density[inside][away], rtol=1e-12
    )


def test_scale_stiffness_leaves_kga():
    v = lumped_vehicle()
    s = scale_stiffness(v, [2.0, 3.0])
    xs = np.array([0.5, 1.5, 2.5, 3.5])
    np.testing.assert_allclose(
        np.interp(xs, s.ei_x, s.kga), np.interp(xs, v.ei_x, v.kga), rtol=1e-14
    )
    np.testing.assert_allclose(
        np.interp(xs, s.ei_x, s.ei),
        np.interp(xs, v.ei_x, v.ei) * [2, 2, 3, 3],
        rtol=1e-14,
    )
    step = lumped_vehicle(interpolation="step", ei_x=[0, 2, 3])
    np.testing.assert_array_equal(scale_stiffness(step, [2, 2, 2]).kga, step.kga)


def test_nondimensional_scales_kga_and_pitch_inertia():
    """The dimensionless groups EI / (kGA L^2) and J / (M L^2) are the same in
    any units: the scaled vehicle must have them as its plain numbers."""
    v = lumped_vehicle()
    nd = nondimensional(v)
    L, M = v.length, v.total_mass
    np.testing.assert_allclose(
        nd.vehicle.ei / nd.vehicle.kga, v.ei / (v.kga * L**2), rtol=1e-14
    )
    np.testing.assert_allclose(
        nd.vehicle.pitch_inertia, v.pitch_inertia / (M * L**2), rtol=1e-14
    )
    assert nondimensional(replace(v, kga=None, pitch_inertia=None)).vehicle.kga is None
    # a kGA whose ratio to EI / L^2 leaves double precision is refused, by row
    huge = replace(v, kga=[1e8, 1e305, 3e8], ei=[1e-20, 2e6, 3e6])
    with pytest.raises(VehicleDataError, match=r"stiffness\.csv, row 2, column kga"):
        nondimensional(huge)


# -- studies: the statics ignore rotary inertia ------------------------------------


def test_batch_study_statics_ignore_rotary_inertia_by_physics():
    """Rotary inertia does not enter divergence or the margins (no pitch
    acceleration of the sections in steady trim): with n_modes = 0 a vehicle
    with pitch inertias is taken and answers as the one without."""
    from lvlib import batch_study

    v = lumped_vehicle(kga=None, dynamic_pressure=1e3)
    a = batch_study(v, q=[1e3, 2e3], n_modes=0)
    b = batch_study(replace(v, pitch_inertia=None), q=[1e3, 2e3], n_modes=0)
    assert a.equals(b)


def test_toml_unchanged_by_the_new_columns():
    """The loader test's TOML is shared: nothing new is needed in vehicle.toml."""
    assert "kga" not in TOML and "inertia" not in TOML
