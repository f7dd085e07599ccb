"""Numbers are read strictly: plain decimal numerals of ASCII digits only.

Python's ``float`` also reads digit-group underscores ("1_5" is 15, perhaps a
typo for 1.5) and any Unicode decimal digit (full-width or Arabic-Indic
digits); review 17 (F7) found both readers, the vehicle folder's CSV tables and
the .ork reader, accepting them although their docstrings say "strictly".
The grammar kept is [+-] digits [. digits] [(e|E) [+-] digits], with ".5" and
"5." (data/lar12004_sample writes ".004", "0." and "7.E7").  The words nan and
inf are left to each caller's own rule, as before: refused in a design
value or a CSV cell ("not a finite number"), kept as "no value" in an
OpenRocket data point (OpenRocket writes NaN, Inf and -Inf there).
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from lvlib import VehicleDataError, load_vehicle
from lvlib.io.ork import read_ork
from lvlib.io.tables import parse_number

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import ork_writer as w  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
FULLWIDTH_15 = "\uff11\uff15"  # full-width digits one, five
ARABIC_15 = "\u0661\u0665"  # Arabic-Indic digits one, five


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("2.5", 2.5),
        ("-2.5", -2.5),
        ("+2.5", 2.5),
        ("244.3786929", 244.3786929),
        (".004", 0.004),
        ("0.", 0.0),
        ("7.E7", 7e7),
        ("1e-3", 1e-3),
        ("1.0E-4", 1e-4),
        ("3", 3.0),
        ("-0", -0.0),
    ],
)
def test_plain_numerals_are_read(text, value):
    assert parse_number(text) == value


@pytest.mark.parametrize(
    "text",
    [
        "2_44.3786929",
        "1_5",
        FULLWIDTH_15,
        ARABIC_15,
        "0x10",
        "244,37",
        "1 5",
        "",
        ".",
        "e5",
        "1e",
        "1e+",
        "--1",
        "1.2.3",
        " 1",
        "infinit",
    ],
)
def test_other_spellings_are_refused(text):
    with pytest.raises(ValueError):
        parse_number(text)


def test_float_itself_is_lenient():
    """The reason for the strict grammar: float() takes these as numbers."""
    assert float("1_5") == 15.0
    assert float(FULLWIDTH_15) == 15.0 and float(ARABIC_15) == 15.0


@pytest.mark.parametrize("text", ["nan", "NaN", "inf", "-Inf", "Infinity"])
def test_non_finite_words_are_left_to_the_caller(text):
    assert not math.isfinite(parse_number(text))


# -- the CSV tables of a vehicle folder -------------------------------------------


def ram3_with(tmp_path, cell: str) -> Path:
    """data/ram3 with data row 2's mass (244.3786929 kg) replaced by ``cell``."""
    d = tmp_path / "ram3"
    shutil.copytree(ROOT / "data" / "ram3", d)
    f = d / "stations.csv"
    text = f.read_text()
    assert text.count("244.3786929") == 1
    f.write_text(text.replace("244.3786929", cell))
    return d


@pytest.mark.parametrize(
    "cell",
    [
        "2_44.3786929",
        "\uff12\uff14\uff14.\uff13\uff17",
        "\u0662\u0664\u0664.\u0663\u0667",
        "1_5",
    ],
)
def test_csv_cell_with_python_only_numeral_is_refused(tmp_path, cell):
    """The existing one-line message: file, row, column and the cell as typed."""
    d = ram3_with(tmp_path, cell)
    with pytest.raises(VehicleDataError) as e:
        load_vehicle(d)
    msg = str(e.value)
    assert "\n" not in msg
    assert (
        msg == f"{d / 'stations.csv'}, row 2, column mass_kg: {cell!r} is not a number"
    )


@pytest.mark.parametrize(
    ("cell", "mass"), [("244.3786929", 244.3786929), ("+244.", 244.0), (".5e3", 500.0)]
)
def test_csv_plain_numerals_still_read(tmp_path, cell, mass):
    v = load_vehicle(ram3_with(tmp_path, cell))
    ref = load_vehicle(ROOT / "data" / "ram3")
    assert v.mass[1] == pytest.approx(mass, rel=1e-15)  # data row 2
    np.testing.assert_array_equal(np.delete(v.mass, 1), np.delete(ref.mass, 1))


def test_csv_nan_is_still_not_a_finite_number(tmp_path):
    d = ram3_with(tmp_path, "nan")
    with pytest.raises(VehicleDataError, match="'nan' is not a finite number"):
        load_vehicle(d)


def test_lar12004_fortran_style_numerals_read():
    """ ".004", "0." and "7.E7" are in data/lar12004_sample: still numbers."""
    v = load_vehicle(ROOT / "data" / "lar12004_sample")
    assert np.all(np.isfinite(v.mass_per_length)) and v.length > 0


# -- the .ork reader ---------------------------------------------------------------

R, T = 0.0245, 0.001


def ork(tmp_path, tube_length="0.4", fins="3", density=680.0, sims=()):
    xml = w.document(
        w.rocket(
            w.stage(
                w.nosecone(0.15, R, 0.002, shape="conical"),
                w.bodytube(
                    0.4,
                    R,
                    T,
                    material=("Cardboard", density),
                    children=[w.trapezoid_fins(3, 0.08, 0.04, 0.06, 0.04, 0.003)],
                ),
            )
        ),
        sims,
    )
    xml = xml.replace("<length>0.4</length>", f"<length>{tube_length}</length>")
    xml = xml.replace(
        "<instancecount>3</instancecount>", f"<instancecount>{fins}</instancecount>"
    )
    return w.write_ork(tmp_path / "n.ork", xml)


@pytest.mark.parametrize("typed", ["0_4", "\uff10.\uff14", "\u0660.\u0664"])
def test_ork_length_with_python_only_numeral_is_refused(tmp_path, typed):
    p = ork(tmp_path, tube_length=typed)
    with pytest.raises(VehicleDataError) as e:
        read_ork(p)
    assert str(e.value) == (
        f"{p}: openrocket/rocket/subcomponents/stage/subcomponents/bodytube/"
        f"length: {typed!r} is not a number"
    )


@pytest.mark.parametrize("typed", ["1_0", "\uff13", "\u0663"])
def test_ork_integer_with_python_only_numeral_is_refused(tmp_path, typed):
    p = ork(tmp_path, fins=typed)
    with pytest.raises(VehicleDataError) as e:
        read_ork(p)
    assert str(e.value).endswith(
        f"trapezoidfinset/instancecount: {typed!r} is not an integer"
    )


def test_ork_plain_numerals_read_the_same(tmp_path):
    """'+0.4' and '4.E-1' are the same 0.4 m tube as '0.4'."""
    ref = read_ork(ork(tmp_path, "0.4"))
    for typed in ("+0.4", "4.E-1", ".4"):
        r = read_ork(ork(tmp_path, typed))
        assert r.dry_mass == ref.dry_mass and r.length == ref.length


def test_ork_nan_length_is_still_not_finite(tmp_path):
    with pytest.raises(VehicleDataError, match="'nan' is not a finite number"):
        read_ork(ork(tmp_path, "nan"))


def test_ork_density_attribute_is_strict(tmp_path):
    p = ork(tmp_path)
    import zipfile

    xml = zipfile.ZipFile(p).read("rocket.ork").decode()
    xml = xml.replace('density="680.0"', 'density="6_80.0"')
    p = w.write_ork(tmp_path / "d.ork", xml)
    with pytest.raises(
        VehicleDataError, match="material density '6_80.0' is not a number"
    ):
        read_ork(p)


def flight(tmp_path, cell: str) -> Path:
    """A stored flight whose third data point holds ``cell`` as its thrust."""
    t = np.linspace(0, 1, 5)
    sim = w.simulation(
        "S", {"Time": t, "Total velocity": 10 * t, "Thrust": np.full(5, 7.0)}
    )
    sim = sim.replace("0.5,5.0,7.0", f"0.5,5.0,{cell}")
    assert cell in sim
    return ork(tmp_path, sims=[sim])


@pytest.mark.parametrize("cell", ["NaN", "Inf", "-Inf", "nan"])
def test_ork_data_point_keeps_openrocket_non_finite_words(tmp_path, cell):
    """OpenRocket writes NaN, Inf, -Inf for undefined values: no value (NaN)."""
    fl = read_ork(flight(tmp_path, cell)).flight(0)
    assert np.isnan(fl.thrust[2]) and fl.thrust[1] == 7.0


@pytest.mark.parametrize("cell", ["7_0", "\uff17.\uff10"])
def test_ork_data_point_with_python_only_numeral_is_refused(tmp_path, cell):
    p = flight(tmp_path, cell)
    with pytest.raises(VehicleDataError) as e:
        read_ork(p)
    assert str(e.value).endswith(f"databranch/datapoint[3]: {cell!r} is not a number")
