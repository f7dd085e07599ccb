"""Issue 16, rule 3: distributed and lumped vehicles take the same arguments
everywhere; an option that has no meaning for one kind, or a value that would
be silently rounded or dropped, is one clear error.

Each test here failed on the main of 2026-12-24 (the defects a review found:
an AttributeError for a distributed vehicle's influence coefficients, rtol
dropped beside n_stations, n_stations = 0 or 2.5 solved on the coarsest
mesh, no continuous limit of more modes than the first mesh has, and an
eigensolver accepted and ignored by the sparse method)."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lvlib

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def nasa():
    return lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))


@pytest.fixture(scope="module")
def ram():
    return lvlib.load_vehicle(lvlib.data_path("ram3"))


def run(*args):
    """``python -m lvlib`` as a user runs it, in its own process."""
    return subprocess.run(
        [sys.executable, "-m", "lvlib", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )


# -- 1. the lumped-only structure functions ---------------------------------


@pytest.mark.parametrize(
    "solver", [lvlib.influence_coefficients, lvlib.stiffness_integrals]
)
def test_structure_functions_refuse_a_distributed_vehicle_in_one_line(nasa, solver):
    with pytest.raises(ValueError, match=r"needs a lumped vehicle") as e:
        solver(nasa)
    message = str(e.value)
    assert solver.__name__ in message and "dv.lumped(n)" in message
    assert "\n" not in message


def test_the_suggested_mesh_has_the_exact_stiffness_integral(nasa):
    """What the message says to do works: on ``dv.lumped(n)`` (joints made
    rigid, so that EI is the table's) eta at the nose is the exact integral of
    1/EI over the table, EI linear between rows: on a row interval of length
    h from EI = e0 to e1, int dx / EI = h ln(e1 / e0) / (e1 - e0) (h / e0
    where e0 = e1; a repeated x, a step, adds nothing)."""
    dv = nasa.without_joints()
    eta = lvlib.stiffness_integrals(dv.lumped(60))[0]
    x, ei = dv.x, dv.ei * dv.k2
    h, e0, e1 = np.diff(x), ei[:-1], ei[1:]
    exact = 0.0
    for hi, a, b in zip(h, e0, e1, strict=True):
        if hi > 0:
            exact += hi / a if a == b else hi * math.log(b / a) / (b - a)
    assert eta[-1] == pytest.approx(exact, rel=1e-12)


# -- 2. the continuous limit's own arguments --------------------------------


def test_rtol_and_n_stations_together_are_refused(nasa):
    """Both used to be accepted and rtol silently dropped (no estimate)."""
    with pytest.raises(ValueError, match="rtol and n_stations cannot be given"):
        lvlib.free_free_modes(nasa, 3, rtol=1e-4, n_stations=50)
    with pytest.raises(ValueError, match="rtol and n_stations cannot be given"):
        lvlib.divergence(nasa, rtol=1e-6, n_stations=60)


@pytest.mark.parametrize("n", [0, -5, 1, 2, 2.5, 40.0, True, "40"])
def test_n_stations_must_be_an_integer_of_at_least_three(nasa, n):
    """0, -5, 1 and 2.5 all used to give the coarsest mesh (q_div 0.6 % off
    the limit) with no word."""
    with pytest.raises(ValueError, match=r"n_stations must be an integer >= 3"):
        lvlib.free_free_modes(nasa, 1, n_stations=n)


def test_n_stations_takes_any_integer_type(nasa):
    """A numpy integer is an integer: the same mesh as the Python int."""
    a = lvlib.free_free_modes(nasa, 2, n_stations=np.int64(40))
    b = lvlib.free_free_modes(nasa, 2, n_stations=40)
    assert np.array_equal(a.omega, b.omega) and a.error_estimate is None


@pytest.mark.parametrize("rtol", [0.0, -1.0, math.nan, math.inf, True, "1e-6"])
def test_rtol_must_be_a_finite_positive_number(nasa, rtol):
    """The static margin at q = 0 is exact on every mesh, so no refinement
    ran to check rtol: -1, nan and 0 used to be accepted and reported back
    in error_estimate["rtol"]."""
    with pytest.raises(ValueError, match=r"rtol must be a finite number > 0"):
        lvlib.static_margin(nasa, 0.0, rtol=rtol)
    with pytest.raises(ValueError, match=r"rtol must be a finite number > 0"):
        lvlib.free_free_modes(nasa, 2, rtol=rtol)


def test_segment_counts_refuses_what_it_would_round(nasa):
    """n at or below the breakpoints is the coarsest mesh, one element per
    segment (lumped(0) is that mesh, by design); a fraction, a bool or a
    negative count is an error, not a rounding."""
    assert np.all(nasa.segment_counts(0) == 1)
    for n in (2.5, True, -1):
        with pytest.raises(ValueError, match="stations must be an integer >= 0"):
            nasa.segment_counts(n)


# -- 3. more modes than the first mesh has ----------------------------------


def test_continuous_limit_of_more_modes_than_the_first_mesh_has(nasa):
    """The first mesh of lar12004_sample has 35 stations (33 elastic modes).
    34 modes need 36 stations: the refinement starts from a mesh that has
    them.  Invariant: the lowest modes of the continuous vehicle do not
    depend on how many are asked for, so the first three agree with the
    3-mode limit to within the two error estimates; and the frequencies of
    a free-free beam are positive and distinct (simple spectrum)."""
    many = lvlib.free_free_modes(nasa, 34, rtol=1e-4)
    few = lvlib.free_free_modes(nasa, 3)
    assert many.omega.size == 34 and many.error_estimate["converged"]
    assert np.all(np.diff(many.omega) > 0) and many.omega[0] > 0
    tol = many.error_estimate["omega_rad_s"][:3] + few.error_estimate["omega_rad_s"]
    assert np.all(np.abs(many.omega[:3] - few.omega) <= tol)


def test_too_many_modes_for_the_limit_say_to_give_n_stations(nasa):
    with pytest.raises(ValueError, match=r"n_modes=200 needs lumped meshes") as e:
        lvlib.free_free_modes(nasa, 200)
    assert "n_stations" in str(e.value) and "202" in str(e.value)


def test_cli_modes_beyond_the_first_mesh():
    """``lvlib modes`` of a distributed vehicle: 34 modes are solved (exit 0,
    34 rows); 200 are one line on stderr, exit 2."""
    r = run("modes", "data/lar12004_sample", "--modes", 34)
    assert r.returncode == 0, r.stderr
    rows = [ln.split() for ln in r.stdout.splitlines()]
    assert [int(w[0]) for w in rows if w and w[0].isdigit()] == list(range(1, 35))
    r = run("modes", "data/lar12004_sample", "--modes", 200)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("lvlib: error:") and r.stderr.count("\n") == 1
    assert "n_stations" in r.stderr


# -- 4. the eigensolver of the sparse method ---------------------------------


@pytest.mark.parametrize("eigensolver", ["eigh", "lanczos"])
def test_sparse_method_refuses_a_dense_eigensolver(ram, nasa, eigensolver):
    """eigensolver used to be accepted and ignored (except on a fallback)."""
    for v in (ram, nasa):
        with pytest.raises(ValueError, match="eigensolver=") as e:
            lvlib.free_free_modes(v, 3, method="sparse", eigensolver=eigensolver)
        assert "method='sparse'" in str(e.value) and "\n" not in str(e.value)


def test_sparse_method_with_its_own_eigensolver_agrees_with_the_dense(ram):
    """The sparse finite-element model and the influence-coefficient method
    are independent formulations of the same lumped beam: their frequencies
    agree."""
    sparse = lvlib.free_free_modes(ram, 3, method="sparse", eigensolver="auto")
    dense = lvlib.free_free_modes(ram, 3)
    assert sparse.omega == pytest.approx(dense.omega, rel=1e-8)


def test_modes_under_thrust_refine_from_a_mesh_with_room_for_the_modes():
    """The modes under thrust take the same first-mesh rule as the free-free
    modes: 40 modes of the 25-row NASA deck (first refinement mesh 35
    stations) needed n_stations before; now the refinement starts from a
    mesh of at least 42, and the lowest frequency agrees with 3 modes' to
    within the two error estimates."""
    import warnings

    nasa = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lvlib.AccuracyWarning)
        many = lvlib.modes_under_thrust(nasa, 1e5, 40)
        few = lvlib.modes_under_thrust(nasa, 1e5, 3)
    assert many.omega.size == 40
    tol = many.error_estimate["omega_rad_s"][0] + few.error_estimate["omega_rad_s"][0]
    assert abs(many.omega[0] - few.omega[0]) <= 2 * tol + 1e-12 * few.omega[0]
