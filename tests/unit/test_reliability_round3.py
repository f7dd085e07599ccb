"""Regression tests for the defects of the second outside campaign (issue 20)
that the layering did not already remove; each failed on main before."""

import shutil

import numpy as np
import pytest

import lvlib
from lvlib.cli import main

RAM = lvlib.data_path("ram3")


def cli(capsys, *args):
    rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_negative_thrust_is_refused(capsys):
    """A thrust pushes forward along the tail's axis; -5000 N was accepted by
    the flag and the API while the file's thrust_N = -5000 was refused."""
    ram = lvlib.load_vehicle(RAM)
    with pytest.raises(ValueError, match="thrust must be a finite number >= 0 N"):
        lvlib.flight_stability(ram, thrust=-5000)
    rc, out, err = cli(capsys, "stability", RAM, "--thrust", -5000)
    assert rc == 2 and out == "" and "thrust must be" in err
    assert err.count("\n") == 1


def test_lift_multiplier_over_all_the_lift_is_the_nontrivial_root():
    """Scaling all the lift by K1 is the same as scaling q by K1 in the
    classical problem (E depends on C only through C / sum C, which a factor
    leaves alone, and every aerodynamic load is q K1 C), so the vehicle
    diverges at q when K1 = q_div / q; the trivial root K1 = 0 (no lift at all)
    was returned instead."""
    ram = lvlib.load_vehicle(RAM)
    fs = lvlib.flight_stability(ram, lift_multiplier_range=(0.0, ram.length))
    q, q_div = ram.dynamic_pressure, lvlib.divergence(ram).q_div
    assert fs.lift_multiplier_div == pytest.approx(q_div / q, rel=1e-9)


def test_exponent_form_negative_values_of_a_two_value_option(capsys):
    rc, out, err = cli(
        capsys, "stability", RAM, "--lift-multiplier-range", "-1e-3", "1e-3", "--json"
    )
    assert rc == 0, err
    ram = lvlib.load_vehicle(RAM)
    fs = lvlib.flight_stability(ram, lift_multiplier_range=(-1e-3, 1e-3))
    assert f"{fs.lift_multiplier_div}" in out


def test_usage_errors_start_like_every_other_error(capsys):
    rc, _, err = cli(capsys, "stability", RAM, "--q")
    assert rc == 2 and err.startswith("lvlib: error: ")


def test_zero_dynamic_pressure_in_psi_names_its_key(tmp_path, capsys):
    d = tmp_path / "v"
    shutil.copytree(RAM, d)
    toml = (d / "vehicle.toml").read_text().splitlines()
    toml = [
        "dynamic_pressure_psi = 0" if t.startswith("dynamic_pressure_Pa") else t
        for t in toml
    ]
    (d / "vehicle.toml").write_text("\n".join(toml) + "\n")
    rc, _, err = cli(capsys, "stability", d)
    assert rc == 2 and "dynamic_pressure_psi must be a number > 0" in err


def test_crossflow_without_speed_names_the_file_and_key(tmp_path, capsys):
    d = tmp_path / "v"
    shutil.copytree(RAM, d)
    text = (
        (d / "vehicle.toml")
        .read_text()
        .replace("[flight]", "[flight]\ncrossflow = true")
    )
    (d / "vehicle.toml").write_text(text)
    rc, _, err = cli(capsys, "stability", d)
    assert rc == 2
    assert f"{d / 'vehicle.toml'}, [flight] crossflow" in err
    assert err.count(str(d)) == 1


def test_no_stray_numpy_warning_from_the_continuous_limit():
    """The Richardson error estimate divided by zero where two extrapolated
    values agreed exactly, and numpy's RuntimeWarning reached the user in most
    powered-flight runs (issue 17); the command line filtered it, the API and
    the book did not."""
    import warnings

    dv = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    off = dict(thrust=0.0, drag=False, crossflow=False, body_moment=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)  # 1e-9: not reached
        fs = lvlib.flight_stability(dv, **off, rtol=1e-9)
    assert fs.q_div_Pa > 0


def _random_lift_beam():
    """Issue 20's reproducer: 301 stations on 10 m, 1000/301 kg each,
    C = 10**uniform(-4, -1) (numpy default_rng(0), one discarded
    uniform(0, 0, 301) draw first) with C_0 = 1, EI linear 1e7 -> 1e8."""
    import numpy as np

    rng = np.random.default_rng(0)
    rng.uniform(0, 0, 301)
    c = 10 ** rng.uniform(-4, -1, 301)
    c[0] = 1.0
    x = np.linspace(0, 10, 301)
    m = np.full(301, 1000 / 301)
    return lvlib.Vehicle(
        "random_lift",
        x,
        m,
        np.array([0.0, 10.0]),
        np.array([1e7, 1e8]),
        "linear",
        cna_s=c,
    )


def test_matrix_free_margin_accepts_a_well_conditioned_system():
    """301 lifting stations take the matrix-free (GMRES) path; GMRES stopped
    just short of its own rtol and the well-conditioned system was refused.
    Judged by its true residual it agrees with the dense full-matrix solve
    (0.41587 m) to the contract of the two paths, 1e-9."""
    from lvlib.stability.classical import ClassicalTrim

    v = _random_lift_beam()
    q = lvlib.divergence(v).q_div / 2
    trim = ClassicalTrim(v)
    dense = trim.flexible_margin_dense(trim.coefficients(None), q)
    assert lvlib.static_margin(v, q).flexible == pytest.approx(dense, rel=1e-9)


def test_an_ill_conditioned_margin_names_the_joints_file():
    """A nearly hinged joint (ram3's 10.48 m joint at 2.7e13 rad/(N m), the
    case of test_aeroelastic) makes the margin system singular at the flight
    q: the refusal is a VehicleDataError (it was a plain ValueError) and names
    joints.csv and the softest joint, not only stations.csv."""
    import dataclasses

    ram = lvlib.load_vehicle(RAM)
    kappa = ram.joint_kappa.copy()
    kappa[ram.joint_x == 10.48] = 2.7e13
    v = dataclasses.replace(ram, joint_kappa=kappa)
    with pytest.raises(
        lvlib.VehicleDataError, match=r"joints\.csv \(the softest: x = 10\.48"
    ):
        lvlib.static_margin(v, v.dynamic_pressure)


def test_shapes_with_no_correct_digit_are_an_error_naming_the_row():
    """A station of 2.5e-199 kg in the uniform beam: the frequencies are right,
    but every mode's shape was 100 % wrong and returned with a warning; a
    shape with no correct digit is a VehicleDataError naming that station
    (changed in code, so not as row 4 of stations.csv, which does not hold
    it: tests/unit/test_changed_vehicle.py)."""
    from dataclasses import replace

    beam = lvlib.load_vehicle(lvlib.data_path("uniform_beam"))
    m = beam.mass.copy()
    m[3] = 2.5e-199
    station = r"stations\.csv, station 3 \(x = 0\.75 m\), mass: this mass is"
    with pytest.raises(lvlib.VehicleDataError, match=station):
        lvlib.free_free_modes(replace(beam, mass=m), 3)


def _distributed(tmp_path, rows, flight=""):
    d = tmp_path / "dv"
    d.mkdir(parents=True)
    (d / "properties.csv").write_text(
        "x_m,mass_per_length_kg_per_m,ei_Nm2,dcna_s_dx_m2_per_m\n"
        + "\n".join(rows)
        + "\n"
    )
    (d / "vehicle.toml").write_text(
        'name = "dv"\n[source]\nkind = "verification"\n[model]\n'
        'kind = "distributed"\n' + flight
    )
    return d


def test_modes_of_a_two_row_distributed_vehicle_default_to_three(tmp_path, capsys):
    """The default mode count came from the table's rows (2 rows: 'n_modes
    must be between 1 and p-2 = 28 for 30 stations (got 0)')."""
    d = _distributed(tmp_path, ["0,100,1e7,0", "10,100,1e7,0"])
    rc, out, err = cli(capsys, "modes", d)
    assert rc == 0, err
    assert [ln.split()[0] for ln in out.splitlines()[2:5]] == ["1", "2", "3"]


def test_a_distributed_vehicle_of_160_rows_has_a_stability(tmp_path, capsys):
    """Issue 20's reproducer (160 rows, 10 m, 100 kg/m, EI 1e7, lift 1.0 m^2/m
    below 1 m and 0.01 above, q = 1e4 Pa) failed with 'zip() argument 2 is
    shorter than argument 1'; its classical q_div now agrees with the
    distributed divergence of the API."""
    import numpy as np

    x = (10 * np.arange(160) / 159).tolist()
    rows = [f"{xi!r},100,1e7,{1.0 if xi < 1 else 0.01}" for xi in x]
    d = _distributed(tmp_path, rows, "[flight]\ndynamic_pressure_Pa = 1e4\n")
    rc, out, err = cli(capsys, "stability", d, "--json")
    assert rc == 0, err
    import json

    got = json.loads(out)
    want = lvlib.divergence(lvlib.load_vehicle(d))
    assert got["q_div_Pa"] == pytest.approx(want.q_div, rel=1e-12)


def test_a_joint_too_close_to_a_row_names_the_files_the_vehicle_has(tmp_path, capsys):
    """A 30-row uniform distributed beam with a joint 5e-10 m forward of row
    10 was refused as 'stations.csv, row 11, column x: stations must be
    strictly increasing' (the internal mesh, a file it does not have); now
    joints.csv and properties.csv are named."""
    import numpy as np

    x = np.linspace(0, 10, 30).tolist()
    d = _distributed(tmp_path, [f"{xi!r},100,1e7,0" for xi in x])
    (d / "joints.csv").write_text(f"x_m,kappa_rad_per_Nm\n{x[9] + 5e-10!r},1e-7\n")
    rc, _, err = cli(capsys, "modes", d)
    assert rc == 2
    assert "joints.csv, row 1, column x_m" in err and "properties.csv row 10" in err
    assert "stations.csv" not in err


def test_a_distributed_vehicle_of_1100_rows_is_refined(tmp_path, capsys):
    """Its first mesh was past half the station limit (2100), so it got one
    mesh, an infinite estimate, and `lvlib modes` refused 'a result is not
    finite'.  The cap is now at least eight times the first mesh (solvers
    that are O(p) there: Lanczos, matrix-free trim); the frequencies of this
    smooth beam (mu = 100 + 10 sin x kg/m, EI 1e7 N m^2, 10 m) reach the
    default rtol, and agree with the same beam tabulated at 60 rows."""
    import math

    def rows(n):
        x = [10 * i / (n - 1) for i in range(n)]
        return [f"{xi!r},{100 + 10 * math.sin(xi)!r},1e7,0" for xi in x]

    fine = lvlib.load_vehicle(_distributed(tmp_path, rows(1100)))
    md = lvlib.free_free_modes(fine, 3)
    assert md.error_estimate["converged"]
    coarse = lvlib.free_free_modes(
        lvlib.load_vehicle(_distributed(tmp_path / "c", rows(60))), 3
    )
    # the two tables differ by the linear interpolation of sin between rows:
    # (h^2/8) max|mu''| / mu ~ (10/59)^2 / 8 * 10 / 100 = 3.6e-4 relative at
    # most, far less in the frequencies (an average over the beam)
    assert np.allclose(md.omega, coarse.omega, rtol=1e-4)


# issue 20's 9-station vehicle: two stations one ulp apart (6.659447001387365
# and 6.659447001387366 m), 10 kg each, EI 1e7 N m^2 throughout
_ULP_X = [
    0.0,
    2.439995281264441,
    4.5080416934194485,
    5.103068791897473,
    6.659447001387365,
    6.659447001387366,
    8.900678616718247,
    12.606177648395612,
    13.030503586208212,
]


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_two_stations_one_ulp_apart_are_two_masses_at_one_place(method):
    """A valid vehicle (strictly increasing) that was refused: the default
    path as 'mode slopes are outside double precision' (its scaled positions
    x / L rounded to one value, and the slope integrals divided 0 by 0), the
    sparse path as not strictly increasing.  The pair is two 10 kg masses
    8.9e-16 m apart: the same beam as one 20 kg station there, to round-off
    (moving a mass by 8.9e-16 m changes the flexibility matrix by about
    eps).  So the frequencies of the 8-station vehicle with the merged mass
    are the answer, to the 1e-8 contract, and the pair's two deflections
    and slopes are equal to it."""
    import warnings

    v = lvlib.Vehicle("ulp", _ULP_X, np.full(9, 10.0), [0.0], [1e7], "step")
    x8 = _ULP_X[:5] + _ULP_X[6:]
    m8 = [10.0] * 4 + [20.0] + [10.0] * 3
    merged = lvlib.free_free_modes(lvlib.Vehicle("one", x8, m8, [0.0], [1e7]), 3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no 0/0 on the way
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)  # sparse: see below
        md = lvlib.free_free_modes(v, 3, method=method)
    assert md.omega == pytest.approx(merged.omega, rel=1e-8)
    keep = [0, 1, 2, 3, 4, 6, 7, 8]
    assert np.allclose(md.deflection[:, keep], merged.deflection, atol=1e-6)
    assert np.allclose(md.deflection[:, 4], md.deflection[:, 5], atol=1e-12)
    assert np.allclose(md.slope[:, keep], merged.slope, rtol=1e-6, atol=1e-9)
    assert np.all(np.isfinite(md.moment))


def _ram3_with_flight(tmp_path, lines):
    d = tmp_path / "v"
    shutil.copytree(RAM, d)
    toml = (d / "vehicle.toml").read_text()
    (d / "vehicle.toml").write_text(toml.replace("[flight]", "[flight]\n" + lines))
    return d


@pytest.mark.parametrize("speed", ["1e-300", "1e200"])
def test_a_crossflow_speed_out_of_range_names_its_key(tmp_path, capsys, speed):
    """ram3 with crossflow = true and speed_m_s = 1e-300 printed 'float
    division by zero', with 1e200 '(34, 'Numerical result out of range')':
    the crossflow's factor 1/U^2 is outside double precision.  The key, as
    typed, and the range are named, in one line."""
    d = _ram3_with_flight(tmp_path, f"crossflow = true\nspeed_m_s = {speed}")
    rc, out, err = cli(capsys, "stability", d)
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert f"{d / 'vehicle.toml'}: [flight] speed_m_s = {float(speed)!r}" in err
    assert "out of range" in err and "1/U^2" in err


@pytest.mark.parametrize("speed", [1e-300, 1e200])
def test_a_crossflow_speed_argument_out_of_range_is_named(tmp_path, capsys, speed):
    """The same speeds given by --speed (or the API's speed argument) to a
    vehicle whose file asks for the crossflow."""
    d = _ram3_with_flight(tmp_path, "crossflow = true\nspeed_m_s = 300")
    rc, out, err = cli(capsys, "stability", d, "--speed", speed)
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "--speed" in err and "out of range" in err
    with pytest.raises(lvlib.VehicleDataError, match="speed argument"):
        lvlib.flight_stability(lvlib.load_vehicle(d), speed=speed)


def _scaled_ram3(tmp_path, ei_factor, kappa_factor):
    """ram3 with every EI and every kappa multiplied, in its own files."""
    d = tmp_path / "scaled"
    shutil.copytree(RAM, d)
    for name, col, f in (
        ("stiffness.csv", 1, ei_factor),
        ("joints.csv", 1, kappa_factor),
    ):
        out = []
        for line in (d / name).read_text().splitlines():
            if line and line[0].isdigit():
                cells = line.split(",")
                cells[col] = repr(float(cells[col]) * f)
                line = ",".join(cells)
            out.append(line)
        (d / name).write_text("\n".join(out) + "\n")
    return d


def test_a_structure_far_past_divergence_is_named_not_a_numpy_message(tmp_path, capsys):
    """Every EI of ram3 times 1e-200 and every kappa times 1e200: `lvlib
    stability` printed numpy's 'Array must not contain infs or NaNs' (the
    powered-flight pencils, assembled in SI, overflow), while lvlib.assess
    answers (q_div = 4.5e-139 Pa, the classical problem is nondimensional).
    The powered-flight pencils are assembled in SI from flexibility
    coefficients of about L^2 (int dx/EI + sum kappa) = 158 m^2 x (2.0e195 +
    5.8e193) rad/(N m) = 3.3e197 m/N here, whose products overflow (every
    EI x 1e-160, 3e157 m/N, failed; x 1e-150, 3e147 m/N, answered).  The
    stiffness row with the largest share of int dx/EI is named, with the
    size; the limit is 1e140 m/N."""
    d = _scaled_ram3(tmp_path, 1e-200, 1e200)
    v = lvlib.load_vehicle(d)
    div, _ = lvlib.assess(v)
    assert 0 < div.q_div < 1e-130  # the classical answer stands
    rc, out, err = cli(capsys, "stability", d)
    assert rc == 2 and out == "" and err.count("\n") == 1
    i = int(np.argmin(v.ei))  # linear EI: the softest row has the most of it
    assert f"{d / 'stiffness.csv'}, row {i + 1}, column ei" in err
    assert "3.3e197 m/N" in err and "Array must not" not in err


def test_joints_far_too_soft_for_the_powered_flight_problem_name_joints_csv(
    tmp_path, capsys
):
    """kappa times 1e250 alone (EI as in the file): the joints dominate the
    flexibility, so joints.csv and its softest row are named."""
    d = _scaled_ram3(tmp_path, 1.0, 1e250)
    v = lvlib.load_vehicle(d)
    with pytest.raises(lvlib.VehicleDataError) as e:
        lvlib.flight_stability(v)
    j = int(np.argmax(v.joint_kappa))
    assert f"{d / 'joints.csv'}, row {j + 1}, column kappa" in str(e.value)


def _beam_rows(n=30, ei=None, mu=None, lift=None):
    """Rows of a 10 m distributed beam: 100 kg/m, EI 1e7 N m^2, lift 1.0
    m^2/m below 1 m and 0.01 above, with the given rows replaced."""
    x = np.linspace(0, 10, n).tolist()
    rows = []
    for i, xi in enumerate(x):
        e = (ei or {}).get(i, "1e7")
        m = (mu or {}).get(i, "100")
        c = (lift or {}).get(i, 1.0 if xi < 1 else 0.01)
        rows.append(f"{xi!r},{m},{e},{c}")
    return rows


def test_a_distributed_vehicle_without_lift_names_its_lift_column(tmp_path, capsys):
    """A distributed beam with no lift was refused as 'stations.csv, column
    cna_s: the total C_N_alpha S must be > 0' (the lumped mesh's file and
    column); it has properties.csv, whose lift column is dcna_s_dx_m2_per_m."""
    d = _distributed(tmp_path, _beam_rows(lift=dict.fromkeys(range(30), 0)))
    rc, out, err = cli(capsys, "stability", d)
    assert rc == 2 and err.count("\n") == 1
    assert f"{d / 'properties.csv'}, column dcna_s_dx_m2_per_m" in err
    assert "stations.csv" not in err and "cna_s:" not in err


def test_a_mesh_stiffness_row_is_the_same_row_of_properties_csv(tmp_path, capsys):
    """EI of 1e-190 N m^2 on rows 3 and 4 of the beam: the mesh's stiffness
    table is the distribution's rows (EI linear between them), so what the
    lumped solvers say of 'stiffness.csv, row 3' (issue 20: 'EI over 1e193
    reported as stiffness.csv, row 3') is properties.csv's row 3, column
    ei_Nm2 as typed, with the folder."""
    d = _distributed(
        tmp_path,
        _beam_rows(ei={2: "1e-190", 3: "1e-190"}),
        "[flight]\ndynamic_pressure_Pa = 1e4\n",
    )
    for command in ("stability", "modes"):
        rc, out, err = cli(capsys, command, d)
        assert rc == 2 and err.count("\n") == 1, (command, err)
        assert "stiffness.csv" not in err and "stations.csv" not in err
        assert f"{d / 'properties.csv'}" in err
    assert f"{d / 'properties.csv'}, row 3, column ei_Nm2" in err  # modes'
    with pytest.raises(lvlib.VehicleDataError, match=r"properties\.csv, row 3, col"):
        lvlib.flight_stability(lvlib.load_vehicle(d))  # the scale check's


@pytest.mark.parametrize("rows, station", [((0, 1), 1), ((5, 6), 6)])
def test_a_mesh_station_is_named_by_its_position_and_table_rows(
    tmp_path, capsys, rows, station
):
    """A mass per length of 1e-250 kg/m (rows 1-2) or 1e250 kg/m (rows 6-7)
    loses every mode to round-off; the lumped solver names the mesh station
    ('stations.csv, row N, column mass'), which the vehicle does not have: the
    message names properties.csv, the row at that station's x, and the
    column mass_per_length_kg_per_m it was lumped from."""
    mu = "1e-250" if rows == (0, 1) else "1e250"
    d = _distributed(tmp_path, _beam_rows(mu=dict.fromkeys(rows, mu)))
    rc, out, err = cli(capsys, "modes", d)
    assert rc == 2 and "stations.csv" not in err
    assert f"{d / 'properties.csv'}, row {station} (x = " in err
    assert "column mass_per_length_kg_per_m" in err


def test_one_soft_row_of_a_linear_table_is_not_refused(tmp_path, capsys):
    """One row of EI = 1e-300 N m^2 in a linear table is a short soft spot:
    int dx/EI over its two segments is h ln(1e7 / 1e-300) / 1e7 = 2.4e-5
    rad/(N m), so the powered-flight problem is well scaled and must answer
    (the check of what double precision holds counts the integral, not
    L / EI_min = 1e301)."""
    d = _distributed(
        tmp_path, _beam_rows(ei={2: "1e-300"}), "[flight]\ndynamic_pressure_Pa = 1e4\n"
    )
    rc, out, err = cli(capsys, "stability", d, "--json")
    assert rc == 0, err
    import json

    assert json.loads(out)["critical_thrust_N"] > 0


def test_a_barely_diverging_vehicle_is_told_what_to_change(tmp_path, capsys):
    """Issue 20: a distributed vehicle whose q_div (3e15 to 2e17 Pa) appears
    and disappears with the mesh was refused naming only the vehicle.  Here
    a 10 m beam (11 rows, 100 kg/m, EI 1e7 N m^2) with its lift on the
    first metre and 1e-9 m^2/m at the nose: q_div scales as 1 / (the nose
    lift) (1.6e9 Pa at 1e-3 m^2/m), so about 1.7e15 Pa here, 1.7e11 times the
    flight q, where the divergence eigenvalue is at round-off and its sign
    changes with the mesh.  The message names properties.csv and its lift
    and EI columns, the q_div of the mesh that has one, and what to change."""
    x = np.linspace(0, 10, 11)
    rows = [
        f"{xi!r},100,1e7,{1.0 if i < 1 else (1e-9 if i == 10 else 0)}"
        for i, xi in enumerate(x.tolist())
    ]
    d = _distributed(tmp_path, rows, "[flight]\ndynamic_pressure_Pa = 1e4\n")
    rc, out, err = cli(capsys, "stability", d)
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert f"{d / 'properties.csv'}, columns dcna_s_dx_m2_per_m and ei_Nm2" in err
    assert "barely diverges" in err and "change the lift distribution or EI" in err
    qd = float(err.split("q_div = ")[1].split()[0])
    assert 1e15 < qd < 3e15
    # each mesh alone answers (n_stations), with the q_div of that mesh
    v = lvlib.load_vehicle(d)
    assert lvlib.divergence(v, n_stations=30).q_div == pytest.approx(qd, rel=1e-2)


def test_a_joint_just_outside_the_split_is_refined(tmp_path, capsys):
    """Found by the fuzz test of distributed tables: a joint 3e-10 L forward
    of a row (outside the 2e-10 L the meshes cannot resolve, so accepted)
    broke the fourth mesh, whose division of that 3e-10 L segment into 8
    elements put a station between the two halves of the joint's split node
    ('stations.csv, row 81: stations must be strictly increasing').  Moving a
    joint by 3e-10 L changes the beam by that much: the frequencies equal
    those with the joint exactly at the row to 1e-8."""
    rows = ["0,26.28,1e7,1.1", "8.4,329.0,1e7,0.012", "13.1,366.8,1e7,0.010"]
    at = _distributed(tmp_path / "at", rows)
    (at / "joints.csv").write_text("x_m,kappa_rad_per_Nm\n8.4,8.2e-8\n")
    near = _distributed(tmp_path / "near", rows)
    (near / "joints.csv").write_text(
        f"x_m,kappa_rad_per_Nm\n{8.4 + 3e-10 * 13.1!r},8.2e-8\n"
    )
    rc, out, err = cli(capsys, "modes", near, "--json")
    assert rc == 0, err
    import json

    want = lvlib.free_free_modes(lvlib.load_vehicle(at), 3).omega
    assert np.allclose(json.loads(out)["omega_rad_s"], want, rtol=1e-8)


def test_a_lift_multiplier_range_off_the_rows_names_properties_csv(tmp_path, capsys):
    """Found by the fuzz test of the stability options: on a distributed
    vehicle --lift-multiplier-range 0.5 1 said 'x_range end 0.5 m is not a row
    position of the table' (an internal name, no file); the multiplier's
    range must start and end at rows, and the message says so, naming the
    file and its rows."""
    d = _distributed(tmp_path, _beam_rows(n=6), "[flight]\ndynamic_pressure_Pa = 1e4\n")
    rc, out, err = cli(capsys, "stability", d, "--lift-multiplier-range", 0.5, 2)
    assert rc == 2 and err.count("\n") == 1
    assert f"end 0.5 m is not a row position of {d / 'properties.csv'}" in err
    assert "(its rows are at 0, 2, 4, 6, 8, 10 m)" in err and "x_range" not in err


def test_ordered_moves_only_collapsed_positions_by_one_ulp():
    """lvlib.model.ordered: a strictly increasing array is returned as it is; a
    collapsed pair is parted by one ulp, and a pair collapsed at the end
    keeps the last position where it was (1, the scaled length)."""
    from lvlib.model import ordered

    s = np.array([0.0, 0.25, 0.5, 1.0])
    assert ordered(s) is s
    got = ordered(np.array([0.0, 0.5, 0.5, 0.5, 1.0]))
    assert np.all(np.diff(got) > 0) and got[1] == 0.5
    assert got[3] == np.nextafter(np.nextafter(0.5, 1), 1) and got[-1] == 1.0
    end = ordered(np.array([0.0, 0.3, 1.0, 1.0]))
    assert end[-1] == 1.0 and end[2] == np.nextafter(1.0, 0) and end[1] == 0.3
