"""The lift-multiplier range of flight_stability when it reaches past the
vehicle, for both kinds of vehicle.

There is no lift outside the vehicle, so a range that extends past its ends
multiplies what lies within them: the answer is the same as for the range cut
at the ends, and the result (and the CLI's text and JSON) says what was
multiplied, not what was asked: a lumped vehicle's first and last station on
the range, a distributed vehicle's part of the range within its table.  A
UserWarning says the range was cut.  A range that holds no station (lumped)
or no part of the vehicle (distributed) is refused, as before.  Before, a
lumped vehicle accepted such a range silently and quoted it as asked (RAM
III's [-5, 0.1] m read "stations -5.0000 ... 0.1000 m" for its tail panel
alone), and a distributed one refused it as "not a row position".
"""

import json
import warnings

import pytest

import lvlib
from lvlib import flight_stability
from lvlib.cli import main

RAM = lvlib.data_path("ram3")
FINS_HI = 7.5 * 0.0254  # the NASA deck's fins end at its station 3


@pytest.fixture(scope="module")
def ram():
    return lvlib.load_vehicle(RAM)


@pytest.fixture(scope="module")
def nasa():
    return lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))


def quiet(v, **kw):
    """flight_stability, asserting that it warns of nothing."""
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = flight_stability(v, **kw)
    assert not [str(x.message) for x in w]
    return r


def test_lumped_range_past_the_tail_is_the_tail_panel(ram):
    """RAM III's stations are at 0 ... 12.58 m; [-5, 0.1] m holds station 0
    only, the tail panel: the same K1 as the default, to the bit, quoted as
    station 0's x twice, with a warning; [0, 0.1] m the same without one."""
    default = quiet(ram)
    with pytest.warns(UserWarning, match=r"\[-5, 0.1\] m extends past the vehicle"):
        cut = flight_stability(ram, lift_multiplier_range=(-5.0, 0.1))
    inside = quiet(ram, lift_multiplier_range=(0.0, 0.1))
    for r in (cut, inside):
        assert r.lift_multiplier_div == default.lift_multiplier_div
        assert r.lift_multiplier_range_m == default.lift_multiplier_range_m
        assert r.lift_multiplier_range_m == (0.0, 0.0)


def test_lumped_range_past_the_nose_quotes_its_stations(ram):
    """[12, 13] m holds RAM III's last two stations (12.38 and 12.58 m): the
    same K1 as the range between them, which is what is quoted."""
    x = ram.x
    with pytest.warns(UserWarning, match=r"stations at 12.38 to 12.58 m"):
        cut = flight_stability(ram, lift_multiplier_range=(12.0, 13.0))
    exact = quiet(ram, lift_multiplier_range=(float(x[-2]), float(x[-1])))
    assert cut.lift_multiplier_div == exact.lift_multiplier_div
    assert cut.lift_multiplier_range_m == (float(x[-2]), float(x[-1]))


def test_lumped_range_over_the_whole_vehicle_is_q_div_over_q(ram):
    """K1 on every station scales all the lift (no couple, thrust or drag on
    RAM III): every aerodynamic load is q K1 C, so the vehicle diverges at q
    when K1 = q_div / q (lvlib.divergence), whatever the range's ends past
    the vehicle; it is quoted as 0 ... L."""
    q, q_div = ram.dynamic_pressure, lvlib.divergence(ram).q_div
    with pytest.warns(UserWarning, match="extends past"):
        r = flight_stability(ram, lift_multiplier_range=(-5.0, 100.0))
    assert r.lift_multiplier_div == pytest.approx(q_div / q, rel=1e-9)
    assert r.lift_multiplier_range_m == (0.0, ram.length)


def test_a_range_off_the_vehicle_is_refused(ram, nasa):
    with pytest.raises(ValueError, match=r"holds no station of ram3 \(its stations"):
        flight_stability(ram, lift_multiplier_range=(20.0, 30.0))
    with pytest.raises(ValueError, match="holds no part of lar12004_sample"):
        flight_stability(nasa, lift_multiplier_range=(3.0, 4.0), n_stations=60)
    with pytest.raises(ValueError, match="XMIN > XMAX"):
        flight_stability(ram, lift_multiplier_range=(5.0, 1.0))


@pytest.mark.parametrize("asked", [(-1.0, FINS_HI), (0.0, 5.0), (-1.0, 5.0)])
def test_distributed_range_past_the_vehicle_is_its_part_within(nasa, asked):
    """The NASA deck's table is at 0 ... 2.6162 m: a range past either end
    multiplies the lift on its part within the table, the same K1 as that
    part asked for directly (on one 60-station mesh, to the bit), and quotes
    that part."""
    part = (max(asked[0], 0.0), min(asked[1], nasa.length))
    want = quiet(nasa, lift_multiplier_range=part, n_stations=60)
    with pytest.warns(UserWarning, match="extends past the vehicle") as w:
        got = flight_stability(nasa, lift_multiplier_range=asked, n_stations=60)
    assert len([x for x in w if "extends past" in str(x.message)]) == 1
    assert got.lift_multiplier_div == want.lift_multiplier_div
    assert got.lift_multiplier_range_m == pytest.approx(part, abs=0.0)


def test_the_command_line_quotes_the_stations_multiplied(capsys):
    """Text and JSON say what was multiplied; the warning is one line on
    stderr after a successful run (exit 0)."""
    folder = str(RAM)
    args = ["stability", folder, "--lift-multiplier-range", "-5", "0.1"]
    assert main(args + ["--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["lift_multiplier_range_m"] == [0.0, 0.0]
    assert err.count("\n") == 1
    assert err.startswith("lvlib: warning: ram3: the lift multiplier range [-5, 0.1]")
    assert main(args) == 0
    out, _ = capsys.readouterr()
    assert "(stations 0.0000 ... 0.0000 m)" in out and "-5.0000" not in out
