"""lvlib.io.ork: motor-mount clusters, and bad .ork values named in the .ork.

Clusters (review 17, F1).  OpenRocket's inner tube carries a
``<clusterconfiguration>`` naming one of a fixed set of layouts.  The tube
count of each is written down here from the layout itself, not from lvlib:

* a row of tubes side by side: "single" 1, "double" 2, "3-row" 3, "4-row" 4;
* a ring of N tubes round an empty centre: "3-ring" .. "6-ring", N tubes;
* a centre tube inside a ring of N: "3-star" .. "6-star", N + 1 tubes
  (the ring's N plus the centre one: 4, 5, 6, 7);
* a 3 x 3 square: "9-grid", 9 tubes; a centre tube inside a ring of 8:
  "9-star", 9 tubes.

In every layout the tubes' centroid is the centre (rows and grids are
symmetric, rings evenly spaced), so the tubes' lateral offsets
cancel in the CG and, all the tubes being side by side over the same axial
extent, the cluster's axial CG is one tube's: mid-length of the mount.

Errors (F4): values that used to reach the DistributedVehicle checks, whose
messages name a vehicle folder's files (vehicle.toml, properties.csv), are
refused by the reader in one line naming the .ork and the element.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from lvlib import VehicleDataError
from lvlib.io.ork import read_ork, to_distributed

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import ork_writer as w  # noqa: E402

PI = math.pi
R, T = 0.0245, 0.001  # body radius and wall [m]
L_M, RO_M, T_M = 0.15, 0.0155, 0.0008  # mount length, outer radius, wall [m]
CARD = 680.0  # the writer's "Cardboard" density [kg/m^3]
E_CARD = 3.0e9  # lvlib's materials.toml [paper_tube] modulus [Pa]
ONE_TUBE = CARD * PI * (RO_M**2 - (RO_M - T_M) ** 2) * L_M  # one mount tube [kg]

#: tubes per configuration, counted from the layouts in the module docstring
TUBES = {
    "single": 1,
    "double": 2,
    "3-row": 3,
    "4-row": 4,
    "3-ring": 3,
    "4-ring": 4,
    "5-ring": 5,
    "6-ring": 6,
    "3-star": 4,
    "4-star": 5,
    "5-star": 6,
    "6-star": 7,
    "9-grid": 9,
    "9-star": 9,
}
#: the layouts with a tube at their centre
CENTRED = {
    "single",
    "3-row",
    "3-star",
    "4-star",
    "5-star",
    "6-star",
    "9-grid",
    "9-star",
}


def design(tmp_path, cluster="single", name="c.ork", motors=(), **kw):
    """Nose 0.15 m, tube 0.45 m, the mount flush with the tube's aft end."""
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0.002, shape="conical"),
                w.bodytube(
                    0.45,
                    R,
                    T,
                    children=[
                        w.innertube(
                            L_M,
                            RO_M,
                            T_M,
                            cluster=cluster,
                            position=("bottom", 0.0),
                            motors=motors,
                        )
                    ],
                ),
            ),
            **kw,
        )
    )
    return w.write_ork(tmp_path / name, xml)


def mount(r):
    (c,) = [c for c in r.components if c.kind == "innertube"]
    return c


@pytest.mark.parametrize("cfg", sorted(TUBES))
def test_cluster_mass_is_tube_count_times_one_tube(tmp_path, cfg):
    """m = n rho pi (R_o^2 - R_i^2) L with n counted from the layout (module
    docstring); the mount's CG stays at its mid-length, 0.15 + 0.45 - L/2 m
    from the nose tip, for every symmetric layout."""
    c = mount(read_ork(design(tmp_path, cfg)))
    assert c.mass == pytest.approx(TUBES[cfg] * ONE_TUBE, rel=1e-12)
    assert c.x_cg == pytest.approx(0.6 - L_M / 2, abs=1e-12)
    assert c.geometry["cluster"] == TUBES[cfg]


def test_every_openrocket_name_is_known_and_nothing_else():
    """The reader's table holds exactly the 14 names counted above."""
    from lvlib.io.ork import CLUSTER_TUBES

    assert {k: v[0] for k, v in CLUSTER_TUBES.items()} == TUBES
    assert {k for k, v in CLUSTER_TUBES.items() if v[1]} == CENTRED


def test_cluster_shifts_the_rocket_cg_by_hand(tmp_path):
    """A 3-star (4 tubes) is the single-mount rocket plus 3 tube masses at the
    mount's mid-length x_m: M' = M + 3 m1, x_cg' = (M x_cg + 3 m1 x_m) / M'.
    The audit's error (3 tubes) would put the CG 3 m1 (x_m - x_cg)/M' too far
    forward."""
    single = read_ork(design(tmp_path, "single", "s.ork"))
    star = read_ork(design(tmp_path, "3-star", "t.ork"))
    x_m = 0.6 - L_M / 2
    M = single.dry_mass + 3 * ONE_TUBE
    assert star.dry_mass == pytest.approx(M, rel=1e-12)
    assert star.dry_cg == pytest.approx(
        (single.dry_mass * single.dry_cg + 3 * ONE_TUBE * x_m) / M, rel=1e-12
    )
    # the tabulated distribution carries the same mass (exact integral)
    x, mu = star.x, star.mass_per_length
    total = float(np.sum(0.5 * (mu[1:] + mu[:-1]) * np.diff(x)))
    assert total == pytest.approx(M, rel=1e-9)


@pytest.mark.parametrize(
    ("cfg", "extra"), [("single", 1), ("3-star", 1), ("4-ring", 0), ("double", 0)]
)
def test_only_a_centre_tube_adds_stiffness(tmp_path, cfg, extra):
    """Bonded inner tubes add E pi/4 (R_o^4 - R_i^4) when on the axis: the one
    centre tube of a layout that has one; off-axis tubes never count."""
    r = read_ork(design(tmp_path, cfg))
    # rows come in (fore, aft) pairs per segment: one segment inside the mount
    fore, aft = r.x[0::2], r.x[1::2]
    k = np.flatnonzero((fore >= 0.6 - L_M - 1e-9) & (aft <= 0.6 + 1e-9))
    assert k.size
    i = 2 * int(k[0])
    body = E_CARD * PI / 4 * (R**4 - (R - T) ** 4)
    tube = E_CARD * PI / 4 * (RO_M**4 - (RO_M - T_M) ** 4)
    assert r.ei[i] == pytest.approx(body + extra * tube, rel=1e-12)


def test_cluster_motors_share_the_motor_mass_per_tube(tmp_path):
    """Two mounts with the same motor: a 3-star (4 motors) aft, a single one
    forward.  The stored motor mass is all of them; by volume the aft mount
    takes 4/5 of it, the forward one 1/5."""
    motor = ("cfg-1", "F50", 0.029, 0.124)
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0.002, shape="conical"),
                w.bodytube(
                    0.45,
                    R,
                    T,
                    children=[
                        w.innertube(
                            L_M, RO_M, T_M, position=("top", 0.0), motors=[motor]
                        ),
                        w.innertube(
                            L_M,
                            RO_M,
                            T_M,
                            cluster="3-star",
                            position=("bottom", 0.0),
                            motors=[motor],
                        ),
                    ],
                ),
            )
        )
    )
    r = read_ork(w.write_ork(tmp_path / "two.ork", xml))
    assert sorted(m.count for m in r.motors) == [1, 4]
    pieces = r.motor_pieces(1.0)
    aft = sum((b - a) * 0.5 * (va + vb) for a, b, va, vb in pieces if a > 0.4)
    fore = sum((b - a) * 0.5 * (va + vb) for a, b, va, vb in pieces if a < 0.4)
    assert aft == pytest.approx(0.8, rel=1e-12)
    assert fore == pytest.approx(0.2, rel=1e-12)


@pytest.mark.parametrize(
    "typed", ["banana", "1000000000-ring", "9" * 400 + "-ring", "9" * 5000, "7-star"]
)
def test_unknown_cluster_is_one_line_naming_the_element(tmp_path, typed):
    """Anything but OpenRocket's names is refused (it used to be one tube, or
    any count at all, or a bare OverflowError / ValueError)."""
    p = design(tmp_path, typed)
    with pytest.raises(VehicleDataError) as e:
        read_ork(p)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(p))
    assert "bodytube/subcomponents/innertube/clusterconfiguration:" in msg
    assert repr(typed[:37]) in msg or typed[:30] in msg


# -- F4: errors against the .ork, not against a folder's files ---------------------

FOLDER_FILES = ("vehicle.toml", "properties.csv", "joints.csv", "stations.csv")


def refused(p, *parts):
    with pytest.raises(VehicleDataError) as e:
        to_distributed(read_ork(p))
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(p)), msg
    assert not any(f in msg for f in FOLDER_FILES), msg
    for part in parts:
        assert part in msg, msg
    return msg


@pytest.mark.parametrize(
    ("ref", "what"),
    [
        (0.0, "must be > 0 (got 0)"),
        (-0.05, "must be > 0 (got -0.05)"),
        (1e-300, "more than 1000 times"),
        (1e300, "more than 1000 times"),
    ],
)
def test_custom_reference_is_checked_in_the_ork(tmp_path, ref, what):
    """A custom reference diameter of 0 used to be reported as vehicle.toml's
    [flight] max_diameter_m; 1e-300 gave margins of 1e299 calibers."""
    p = design(tmp_path, referencetype="custom", customreference=ref)
    refused(p, "openrocket/rocket/customreference:", what)


def test_custom_reference_in_range_is_kept(tmp_path):
    r = read_ork(design(tmp_path, referencetype="custom", customreference=0.06))
    assert r.reference_diameter == 0.06
    assert to_distributed(r).max_diameter == 0.06


def test_a_design_without_mass_names_its_zero_densities(tmp_path):
    """Every material of density 0: the design has no mass (it used to be
    "properties.csv, column mass_per_length: the total mass is 0")."""
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(
                    0.15, R, 0.002, shape="conical", material=("Polystyrene", 0.0)
                ),
                w.bodytube(0.4, R, T, material=("Cardboard", 0.0)),
            )
        )
    )
    p = w.write_ork(tmp_path / "d0.ork", xml)
    msg = refused(p, "openrocket/rocket: the design has no mass", "density is 0")
    assert "subcomponents/nosecone (Polystyrene)" in msg
    assert "subcomponents/bodytube (Cardboard)" in msg


def test_a_mass_beyond_double_precision_names_the_component(tmp_path):
    """A mass component of 1e308 kg over 0.02 m is 5e309 kg/m: not finite."""
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0.002, shape="conical"),
                w.bodytube(0.4, R, T, children=[w.masscomponent(1e308, 0.02)]),
            )
        )
    )
    p = w.write_ork(tmp_path / "m.ork", xml)
    refused(p, "masscomponent", "not a finite number")


def test_a_density_beyond_double_precision_names_the_component(tmp_path):
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0.002, shape="conical"),
                w.bodytube(0.4, R, T, material=("Cardboard", 1e308)),
            )
        )
    )
    p = w.write_ork(tmp_path / "rho.ork", xml)
    refused(p, "subcomponents/bodytube", "not a finite number")


def test_a_body_shorter_than_the_grid_is_refused(tmp_path):
    """A body tube of 1e-300 m used to raise a bare ZeroDivisionError."""
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0.002, shape="conical"),
                w.bodytube(1e-300, R, T),
            )
        )
    )
    p = w.write_ork(tmp_path / "short.ork", xml)
    refused(p, "bodytube/length: must be at least 1e-09 m (got 1e-300)")


def test_a_motor_without_diameter_keeps_its_mass(tmp_path):
    """Motor diameter 0 (optional in the file) made the volume shares 0/0; one
    motor carries the whole motor mass wherever its diameter is unknown."""
    p = design(tmp_path, motors=[("cfg-1", "F50", 0.0, 0.124)])
    r = read_ork(p)
    dv = to_distributed(r, motor_mass=0.1)
    assert np.all(np.isfinite(dv.mass_per_length))
    total = float(
        np.sum(0.5 * (dv.mass_per_length[1:] + dv.mass_per_length[:-1]) * np.diff(dv.x))
    )
    assert total == pytest.approx(r.dry_mass + 0.1, rel=1e-9)


def test_a_motor_of_length_zero_is_refused(tmp_path):
    p = design(tmp_path, motors=[("cfg-1", "F50", 0.029, 0.0)])
    refused(p, "motormount/motor/length: must be > 0 (got 0)")


def flight(n=11):
    t = np.linspace(0, 2, n)
    return {
        "Time": t,
        "Total velocity": 40 * t,
        "Mach number": 40 * t / 340.0,
        "Air density": np.full(n, 1.2),
        "Thrust": np.where(t < 1, 50.0, 0.0),
        "Motor mass": np.maximum(0.1 - 0.04 * t, 0.04),
    }


def with_flight(path, cols):
    """A nose cone and a tube with one stored simulation of ``cols``."""
    xml = w.document(
        w.rocket(
            w.stage(w.nosecone(0.15, R, 0.002, shape="conical"), w.bodytube(0.4, R, T))
        ),
        [w.simulation("S", cols)],
    )
    return w.write_ork(path, xml)


@pytest.mark.parametrize(
    ("column", "value", "what"),
    [
        ("Total velocity", -40.0, "must be >= 0 and <= 1e+100 (got -40)"),
        ("Total velocity", 1e200, "(got 1e+200)"),
        ("Mach number", 1e300, "must be >= 0 and <= 100 (got 1e+300)"),
        ("Air density", -1.0, "(got -1)"),
        ("Air density", 1e300, "(got 1e+300)"),
        ("Thrust", -50.0, "(got -50)"),
        ("Motor mass", -1.0, "(got -1)"),
    ],
)
def test_stored_flight_values_are_checked_in_the_ork(tmp_path, column, value, what):
    """Stored columns lvlib uses are magnitudes (>= 0), bounded far beyond any
    flight so that rho V^2 / 2 cannot overflow (V = 1e200 used to raise a bare
    OverflowError; a negative density silently dropped q)."""
    cols = flight()
    cols[column] = np.full(11, value)
    p = with_flight(tmp_path / "f.ork", cols)
    with pytest.raises(VehicleDataError) as e:
        read_ork(p)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(p))
    assert f"databranch/datapoint[1]: column {column!r}: " in msg
    assert what in msg


@pytest.mark.parametrize(
    ("column", "value", "unit"),
    [
        ("Air temperature", -15.0, "K"),  # deg C typed for K
        ("Air temperature", 0.0, "K"),
        ("Air pressure", 0.0, "Pa"),
        ("Air pressure", -101325.0, "Pa"),
    ],
)
def test_air_pressure_and_temperature_are_absolute(tmp_path, column, value, unit):
    """Without an "Air density" column lvlib derives rho = p / (R T) from the
    stored air pressure and temperature, and the fin flutter margin takes the
    pressure: a temperature of -15 (deg C for K) gave a negative density, a
    q dropped as "none" and the whole flight reported at q = 0, and a zero
    pressure a flutter margin of null, silently (review finding).  Both are
    absolute values, > 0."""
    cols = flight()
    del cols["Air density"]
    cols["Air pressure"] = np.full(11, 101325.0)
    cols["Air temperature"] = np.full(11, 288.15)
    cols[column] = np.full(11, value)
    p = with_flight(tmp_path / "air.ork", cols)
    with pytest.raises(VehicleDataError) as e:
        read_ork(p)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(p))
    assert f"databranch/datapoint[1]: column {column!r}: must be > 0" in msg
    assert f"in {unit}; got {value:g})" in msg


def test_air_density_from_pressure_and_temperature(tmp_path):
    """The same columns with valid values: rho = p / (287.058 T)."""
    cols = flight()
    del cols["Air density"]
    cols["Air pressure"] = np.full(11, 101325.0)
    cols["Air temperature"] = np.full(11, 288.15)
    fl = read_ork(with_flight(tmp_path / "ok.ork", cols)).flight(0)
    assert fl.air_density == pytest.approx(101325.0 / (287.058 * 288.15), rel=1e-15)


def test_nan_in_stored_columns_is_still_no_value(tmp_path):
    """OpenRocket writes NaN where a quantity is undefined: kept as NaN."""
    cols = flight()
    cols["Thrust"][3] = np.nan
    fl = read_ork(with_flight(tmp_path / "n.ork", cols)).flight(0)
    assert np.isnan(fl.thrust[3]) and fl.thrust[0] == 50.0


def test_an_unknown_reference_type_is_refused(tmp_path):
    """OpenRocket's reference types are maximum, nosecone and custom; a typo
    used to be read silently as maximum."""
    p = design(tmp_path, referencetype="maximun")
    refused(p, "openrocket/rocket/referencetype: 'maximun' is not a reference type")


@pytest.mark.parametrize(("kind", "d"), [("maximum", 2 * R), ("nosecone", 2 * R)])
def test_reference_types_read(tmp_path, kind, d):
    assert read_ork(design(tmp_path, referencetype=kind)).reference_diameter == d
