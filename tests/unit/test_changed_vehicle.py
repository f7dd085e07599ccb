"""Errors about a vehicle changed in code name no file row it does not hold.

A Vehicle loaded from a folder remembers what each file gave
(``Vehicle.loaded``, carried by ``dataclasses.replace``).  A message names
the file, its row and its column (as typed) only while the fields from that
file still hold what was read; for a vehicle changed after loading (the
book's and the studies' ``replace(v, cna_s=...)``) it names the vehicle,
the file it was changed from, and the station (with its x) or the array
element and the field, whose value was never in the file.  Messages about a
vehicle as loaded, and about one built in code, are those of before
(tests/golden/cli, tests/unit/test_loader*.py, test_aeroelastic.py).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import lvlib
from lvlib import Vehicle, VehicleDataError


@pytest.fixture(scope="module")
def ram():
    return lvlib.load_vehicle(lvlib.data_path("ram3"))


def _message(make) -> str:
    with pytest.raises(VehicleDataError) as info:
        make()
    return str(info.value)


def test_a_replaced_station_value_is_named_by_station_and_field(ram):
    c = ram.cna_s.copy()
    c[3] = np.nan
    msg = _message(lambda: replace(ram, cna_s=c))
    stations = str(ram.path / "stations.csv")
    assert msg.startswith(f"vehicle ram3, changed after loading from {stations},")
    assert f"station 3 (x = {float(ram.x[3])!r} m), cna_s: value is not finite" in msg
    assert "row" not in msg and "column" not in msg
    m = ram.mass.copy()
    m[2] = -1.0
    msg = _message(lambda: replace(ram, mass=m))
    assert (
        f"station 2 (x = {float(ram.x[2])!r} m), mass: mass must be > 0 (got -1)" in msg
    )


def test_replaced_table_and_joint_values_are_named_by_element(ram):
    ei = ram.ei.copy()
    ei[1] = 0.0
    msg = _message(lambda: replace(ram, ei=ei))
    assert msg.startswith(
        f"vehicle ram3, changed after loading from {ram.path / 'stiffness.csv'},"
    )
    assert f"ei[1] (ei_x = {float(ram.ei_x[1])!r} m): EI must be > 0" in msg
    assert "row" not in msg and "column" not in msg
    msg = _message(lambda: replace(ram, joint_kappa=-ram.joint_kappa))
    assert "joints.csv, joint_kappa[0] (joint_x = " in msg
    assert "kappa must be >= 0" in msg and "row" not in msg


def test_a_solver_error_on_a_replaced_vehicle_cites_no_file_column(ram):
    """divergence refuses a total C_N_alpha S of zero; on the changed vehicle
    the message names the vehicle and the field, not 'column cna_s' of a
    file whose column is cna_s_m2 and does not hold these values."""
    c = ram.cna_s.copy()
    c[0] = -c[1:].sum()
    msg = _message(lambda: lvlib.divergence(replace(ram, cna_s=c)))
    assert msg.startswith(
        f"vehicle ram3, changed after loading from {ram.path / 'stations.csv'}, "
        "cna_s: the total C_N_alpha S must be > 0"
    )
    assert "column" not in msg


def test_the_loaded_vehicle_keeps_its_messages(ram):
    """The same refusal through cna_s0 on the vehicle as loaded: the file
    and column of before; and a copy whose fields are the file's (renamed,
    or one file's fields changed but not another's) names its files."""
    msg = _message(lambda: lvlib.divergence(ram, cna_s0=-ram.cna_s[1:].sum()))
    assert msg.startswith(f"{ram.path / 'stations.csv'}, column cna_s with C_0 = ")
    renamed = replace(ram, name="ram3 copy", cna_s=ram.cna_s.copy())
    assert renamed._where("stations.csv") == str(ram.path / "stations.csv")
    doubled = replace(ram, cna_s=2 * ram.cna_s)
    assert doubled._where("stiffness.csv") == str(ram.path / "stiffness.csv")
    assert "changed after loading" in doubled._where("stations.csv")


def test_an_unchanged_column_of_a_changed_file_is_named_as_typed(ram):
    """Only cna_s changed: a message about the stations' masses (still the
    file's, at the file's positions) names stations.csv, its row and the
    column as typed in its header (mass_kg)."""
    changed = replace(ram, cna_s=2 * ram.cna_s)
    e = VehicleDataError(
        f"{changed._where('stations.csv')}, row 3, column mass: a mass message"
    )
    assert str(changed._honest(e)) == (
        f"{ram.path / 'stations.csv'}, row 3, column mass_kg: a mass message"
    )


def test_a_vehicle_built_in_code_keeps_its_messages():
    x = np.linspace(0.0, 10.0, 5)
    c = np.array([1.0, 0.1, np.nan, 0.1, 0.2])
    msg = _message(
        lambda: Vehicle("beam", x, np.ones(5), [0.0], [1e7], "step", cna_s=c)
    )
    assert msg == "stations.csv, row 3, column cna_s: value is not finite"


def test_a_joint_outside_a_shortened_vehicle_says_the_vehicle_changed():
    """ram3 cut to its first 10 stations: its joint at 5.38 m (joints.csv,
    unchanged) lies beyond the new forward end.  The joint is still the
    file's row, but the vehicle's extent is not the file's: the message says
    which file the vehicle was changed after loading from (review finding:
    it named the joint's row only, as if the data were the files')."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    with pytest.raises(VehicleDataError) as e:
        replace(ram, x=ram.x[:10], mass=ram.mass[:10], cna_s=ram.cna_s[:10])
    msg = str(e.value)
    assert msg.startswith(f"{ram.path / 'joints.csv'}, row 1, column x_m: joint at ")
    assert msg.endswith(
        f"; vehicle ram3, changed after loading from {ram.path / 'stations.csv'})"
    )


def _no_lift_folder(tmp_path):
    """ram3 with every C_N_alpha S zero: the files read, but the solvers
    refuse it (no total lift, x_cp undefined)."""
    import shutil

    folder = tmp_path / "nolift"
    shutil.copytree(lvlib.data_path("ram3"), folder)
    path = folder / "stations.csv"
    lines = path.read_text().splitlines()
    data = [i for i, line in enumerate(lines) if not line.startswith("#")]
    col = lines[data[0]].split(",").index("cna_s_m2")
    for i in data[1:]:
        cells = lines[i].split(",")
        cells[col] = "0"
        lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return folder


def test_a_solver_names_the_column_as_typed_in_the_file(tmp_path, capsys):
    """A solver's message (not the loader's) names the column by its header
    in the file, cna_s_m2, as the loader's messages do: through the API
    (assess, flight_stability, divergence) and the command line (one line,
    exit 2).  A vehicle built in code has no header: the quantity's name."""
    from lvlib.cli import main

    folder = _no_lift_folder(tmp_path)
    v = lvlib.load_vehicle(folder)
    want = f"{folder / 'stations.csv'}, column cna_s_m2: the total C_N_alpha S"
    for solve in (lvlib.assess, lvlib.flight_stability, lvlib.divergence):
        with pytest.raises(VehicleDataError) as e:
            solve(v)
        assert str(e.value).startswith(want), (solve.__name__, str(e.value))
    assert main(["stability", str(folder)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"lvlib: error: {want}") and "\n" not in err
    coded = Vehicle(
        name="coded",
        x=v.x,
        mass=v.mass,
        ei_x=v.ei_x,
        ei=v.ei,
        interpolation=v.interpolation,
        cna_s=v.cna_s,
    )
    with pytest.raises(VehicleDataError, match=r"^stations.csv, column cna_s: "):
        lvlib.assess(coded)
