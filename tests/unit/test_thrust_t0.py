r"""Modes under thrust at T = 0 are the free-free modes, with one sign rule
(issue 16, rule 2: one free-free mode solver).

At zero thrust the follower-force problem of :func:`lvlib.modes_under_thrust`
is the free-free problem of :func:`lvlib.free_free_modes`: the same
frequencies (to the contract's FREQUENCY_RTOL), shapes, slopes and moments
(to SHAPE_RTOL of their largest value) and the same signs (max |y| = 1, the
forward end positive).  Under thrust the shapes keep that sign rule.

The heavy-mass variant (ram3 with station 5 a 1e8 times heavier) is checked
against an independent answer: the same discrete model in 80-digit decimal
arithmetic, sharing no code with lvlib (tests/reference/decimal_modes.py,
which derives it: the influence coefficients' closed forms and
H = M^1/2 Pi sigma Pi^T M^1/2, whose eigenvalues are lambda = 1 / omega^2,
with z = M^1/2 y).  For a computed mode y, the Rayleigh quotient
r = z^T H z / z^T z and the residual rho = ||H z - r z|| / ||z|| bound the
eigenvalue (Kato-Temple: |lambda - r| <= rho^2 / delta, delta the gap to the
rest of the spectrum) and the vector (Davis-Kahan: sin angle <= rho /
delta, so each deflection is off by at most rho / delta ||z|| / sqrt(m_n));
Sylvester's law of inertia (the signs of the pivots of the LDL^T of
H - s I) confirms that no mode is missing below it.
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from decimal import Decimal, localcontext

import numpy as np
import pytest
from reference.decimal_modes import count_above, exact_model

import lvlib
from lvlib import Vehicle, free_free_modes, modes_under_thrust
from lvlib._numerics import REAL_TOL, is_real
from lvlib.accuracy import FREQUENCY_RTOL, SHAPE_RTOL
from lvlib.report import thrust_modes_text
from lvlib.structure import ModesUnderThrust
from lvlib.structure.modes import normalise_columns

# the data folders whose vehicles are lumped (the lift-free modes of their
# stations); lar12004_sample and upper_stage are distributed
LUMPED = ("ram3", "three_stage", "three_stage_timoshenko", "uniform_beam")
HEAVY_STATION, HEAVY_FACTOR = 5, 1e8


def load(name: str) -> Vehicle:
    return lvlib.load_vehicle(lvlib.data_path(name))


def heavy_ram3() -> Vehicle:
    v = load("ram3")
    m = v.mass.copy()
    m[HEAVY_STATION] *= HEAVY_FACTOR
    return replace(v, name="ram3 heavy", mass=m)


VEHICLES = {name: (lambda name=name: load(name)) for name in LUMPED}
VEHICLES["ram3 heavy"] = heavy_ram3


def assert_same_modes(mt: ModesUnderThrust, md, k: int) -> None:
    """Frequencies to FREQUENCY_RTOL, shapes, slopes and moments to
    SHAPE_RTOL of each mode's largest value, with the same signs."""
    assert np.isrealobj(mt.omega) and np.isrealobj(mt.deflection)
    np.testing.assert_allclose(mt.omega, md.omega, rtol=FREQUENCY_RTOL, atol=0)
    for got, want in (
        (mt.deflection, md.deflection),
        (mt.slope, md.slope),
        (mt.moment, md.moment),
    ):
        assert got.shape == want.shape == (k, md.x.size)
        err = np.abs(got - want).max(axis=1) / np.abs(want).max(axis=1)
        assert (err <= SHAPE_RTOL).all(), err
    np.testing.assert_array_equal(mt.x, md.x)


@pytest.mark.parametrize("name", list(VEHICLES))
def test_zero_thrust_gives_the_free_free_modes(name):
    v = VEHICLES[name]()
    k = 5
    with warnings.catch_warnings(record=True) as w_ff:
        warnings.simplefilter("always")
        md = free_free_modes(v, k)
    with warnings.catch_warnings(record=True) as w_mt:
        warnings.simplefilter("always")
        mt = modes_under_thrust(v, 0.0, k)
    assert mt.thrust == 0.0 and mt.error_estimate is None
    assert_same_modes(mt, md, k)
    # the sign rule: max |y| = 1 and the forward end positive (none of these
    # modes has a node at the nose)
    np.testing.assert_allclose(np.abs(mt.deflection).max(axis=1), 1.0, rtol=1e-15)
    assert (mt.deflection[:, -1] > 0).all()
    # the same warnings (none here: these are within the contract)
    assert [str(x.message) for x in w_mt] == [str(x.message) for x in w_ff] == []


def test_zero_thrust_without_joints_is_the_vehicle_without_joints():
    v = load("three_stage")
    rigid = replace(v, joint_x=np.zeros(0), joint_kappa=np.zeros(0), joint_labels=None)
    assert_same_modes(
        modes_under_thrust(v, 0.0, 3, joints=False), free_free_modes(rigid, 3), 3
    )


def test_zero_thrust_continuous_limit_is_the_free_free_one():
    """A distributed vehicle: the same continuous limit, error estimate
    included (one solver on every mesh)."""
    dv = load("lar12004_sample")
    md = free_free_modes(dv, 2, rtol=1e-6)
    mt = modes_under_thrust(dv, 0.0, 2, rtol=1e-6)
    assert_same_modes(mt, md, 2)
    assert mt.error_estimate["n_stations"] == md.error_estimate["n_stations"]
    np.testing.assert_allclose(
        mt.error_estimate["omega_rad_s"], md.error_estimate["omega_rad_s"], rtol=1e-12
    )


@pytest.mark.parametrize("name", LUMPED)
def test_shapes_under_thrust_keep_the_sign_rule(name):
    """Under thrust (real modes, well below any flutter load) the forward end
    deflects positively, as at T = 0, and a small thrust moves each shape
    by little (no sign flip between T = 0 and T > 0)."""
    v = load(name)
    T = 1e-3 * float(v.mass.sum()) * 9.81  # 1/1000 g of axial acceleration
    mt, m0 = modes_under_thrust(v, T, 3), modes_under_thrust(v, 0.0, 3)
    assert np.isrealobj(mt.deflection)
    assert (mt.deflection[:, -1] > 0).all()
    np.testing.assert_allclose(np.abs(mt.deflection).max(axis=1), 1.0, rtol=1e-15)
    assert np.abs(mt.deflection - m0.deflection).max() < 1e-2


@pytest.mark.parametrize("factor", [1.0, 1e4, 1e8, 1e10, 1e12])
def test_small_thrust_tends_to_the_free_free_modes(factor):
    """The dense follower-force solve (T != 0) tends to the free-free modes
    as T -> 0, also with a station up to 1e12 times heavier than the rest.

    At T = 1e-6 N the axial loads change omega^2 by about T / (M omega^2 L)
    < 1e-12 (M = 2.4e3 kg, omega_1 = 43 rad/s, L = 12.6 m), so the modes must
    agree with free_free_modes (right to 1e-14 on these vehicles against 60
    digits) within the contract.  Solved in the loads G themselves, the
    dense solve lost eps m_max / m_min: 6.3e-8 at 1e8, 5.6e-6 at 1e10,
    5.6e-4 at 1e12, unflagged."""
    v = load("ram3")
    m = v.mass.copy()
    m[HEAVY_STATION] *= factor
    v = replace(v, mass=m)
    assert_same_modes(modes_under_thrust(v, 1e-6, 5), free_free_modes(v, 5), 5)


def test_complex_shapes_reduce_to_the_real_rule():
    """normalise_columns: a real shape stored as complex, or turned by any
    phase, normalises to the real rule's answer; a complex shape gets its
    largest entry real and positive... up to the sign that makes the forward
    end's real part positive; max |y| = 1 throughout."""
    rng = np.random.default_rng(16)
    y = rng.standard_normal((9, 4))
    y[-1, 3] = 1e-12 * np.abs(y[:, 3]).max()  # a node at the forward end
    real = y.copy()
    normalise_columns(real)
    for phase in (1.0, -1.0, np.exp(0.7j), 1j):
        c = y * phase
        normalise_columns(c)
        np.testing.assert_allclose(c, real, rtol=0, atol=1e-15)
    assert (real[-1, :3] > 0).all() and real[np.abs(real[:, 3]).argmax(), 3] == 1.0
    z = rng.standard_normal((9, 3)) + 1j * rng.standard_normal((9, 3))
    s = normalise_columns(z)
    np.testing.assert_allclose(np.abs(z).max(axis=0), 1.0, rtol=1e-15)
    at = np.abs(z).argmax(axis=0)
    assert (z[at, range(3)].imag == 0).all()
    assert (z[-1].real > 0).all()
    assert s.shape == (3,)


def test_one_test_of_real_for_the_report():
    """The report names a mode flutter (complex omega), divergence (omega
    imaginary: is_real(1j omega)) or real with the solver's REAL_TOL."""
    tiny = 0.1 * REAL_TOL
    w = np.array([10.0 + 10 * tiny * 1j, 10 * tiny + 5j, 12.0 - 3j])
    assert is_real(w).tolist() == [True, False, False]
    assert is_real(1j * w).tolist() == [False, True, False]
    z = np.ones((3, 4), complex)
    mt = ModesUnderThrust(omega=w, deflection=z, thrust=1.0, slope=z, moment=z)
    text = thrust_modes_text(load("uniform_beam"), mt).splitlines()
    assert text[2].split() == ["1", "10.0000", "1.5915"]
    assert "imaginary: +/- 5.0000 i" in text[3] and "complex: 12.0000" in text[4]
    assert any("mode 2 has omega^2 < 0" in line for line in text)
    assert any("modes 3 have coalesced" in line for line in text)


# -- the heavy-mass variant against 80 digits ----------------------------


def test_heavy_station_zero_thrust_against_80_digits():
    """ram3 with station 5 1e8 times heavier (the variant on which the dense
    follower-force solve lost 6.3e-8 in frequency, unflagged, before zero
    thrust was delegated): frequencies within FREQUENCY_RTOL and deflections
    within SHAPE_RTOL of the 80-digit answer, bounds included, and no mode
    missed."""
    v = heavy_ram3()
    k = 5
    mt = modes_under_thrust(v, 0.0, k + 1)  # one more, for the gap of mode k
    with localcontext() as ctx:
        ctx.prec = 80
        exact = exact_model(v)
        H, sq = exact.H, exact.sq
        p = len(H)
        r, rho, znorm = [], [], []
        for y in mt.deflection:
            z = [Decimal(float(t)) * s for t, s in zip(y, sq, strict=True)]
            zz = sum(t * t for t in z)
            Hz = [sum(H[i][j] * z[j] for j in range(p)) for i in range(p)]
            q = sum(a * b for a, b in zip(z, Hz, strict=True)) / zz
            res = sum((a - q * b) ** 2 for a, b in zip(Hz, z, strict=True)) / zz
            r.append(q)
            rho.append(res.sqrt())
            znorm.append(zz.sqrt())
        lam = np.array([float(t) for t in r])
        res = np.array([float(t) for t in rho])
        for i in range(k):
            gap = min(lam[i - 1] - lam[i] if i else np.inf, lam[i] - lam[i + 1])
            gap -= res[i] + res[i + 1]  # to the true neighbouring eigenvalues
            assert gap > 0
            bound = res[i] ** 2 / gap / lam[i]  # relative, on lambda
            assert bound < 1e-3 * FREQUENCY_RTOL  # the reference is far finer
            omega = 1.0 / np.sqrt(lam[i])
            assert abs(mt.omega[i] / omega - 1.0) <= FREQUENCY_RTOL
            # deflection error bound at each station, relative to max |y| = 1
            dy = 2 * res[i] / gap * float(znorm[i]) / np.array([float(t) for t in sq])
            assert dy.max() <= SHAPE_RTOL
            # exactly i + 1 eigenvalues above lambda_i (1 - 1e-6): none missed
            assert count_above(H, r[i] * (1 - Decimal("1e-6"))) == i + 1
