"""lvlib.plotting's figures of a rocket read from OpenRocket: they draw the
data they are given (rows, joints, modes from the nose tip), keep the book's
convention that modes differ in line style and marker, and refuse an unknown
quantity."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import lvlib  # noqa: E402
from lvlib import plotting  # noqa: E402
from lvlib.io.ork import read_ork, to_distributed  # noqa: E402
from lvlib.model import lumped_uniform  # noqa: E402
from lvlib.trajectory import along_flight  # noqa: E402

BOOK = Path(__file__).resolve().parents[2] / "book"
sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(scope="module")
def rocket():
    return read_ork(BOOK / "student_rocket.ork")


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


@pytest.mark.parametrize("quantity", ["mass", "ei", "lift"])
def test_property_draws_the_rows_and_the_joints(rocket, ax, quantity):
    arts = plotting.plot_rocket_property(ax, rocket, quantity)
    y = {"mass": rocket.mass_per_length, "ei": rocket.ei, "lift": rocket.dcna_s_dx}
    np.testing.assert_array_equal(arts[0].get_xdata(), rocket.x)
    np.testing.assert_array_equal(arts[0].get_ydata(), y[quantity])
    joints = sorted(float(a.get_xdata()[0]) for a in arts[1:])
    assert joints == pytest.approx(sorted(j.x for j in rocket.joints))
    assert (ax.get_yscale() == "log") == (quantity == "ei")
    with pytest.raises(ValueError, match="quantity"):
        plotting.plot_rocket_property(ax, rocket, "colour")


def test_modes_from_the_nose_tip_in_distinct_styles(rocket, ax):
    """x from the nose tip is L - x_tail; three modes, three looks."""
    v = lumped_uniform(to_distributed(rocket), 60)
    md = lvlib.free_free_modes(v, 3)
    lines = plotting.plot_rocket_modes(ax, md, rocket.length)[1:]
    assert len(lines) == 3
    np.testing.assert_allclose(lines[0].get_xdata(), rocket.length - md.x)
    assert len({(ln.get_linestyle(), ln.get_marker()) for ln in lines}) == 3


def test_along_flight_curves(rocket, ax):
    a = along_flight(rocket, n_times=4, n_stations=40, mesh_check=False)
    arts = plotting.plot_along_flight(ax, a, "margin")
    np.testing.assert_array_equal(arts[0].get_ydata(), a.static_margin_rigid)
    np.testing.assert_array_equal(arts[1].get_ydata(), a.static_margin_flexible)
    arts = plotting.plot_along_flight(ax, a, "frequency")
    np.testing.assert_allclose(arts[0].get_ydata(), a.omega[:, 0] / (2 * np.pi))
    with pytest.raises(ValueError, match="unknown quantity"):
        plotting.plot_along_flight(ax, a, "colour")
