r"""The dense finite-element cross-check keeps its accuracy where its shift
estimate misses, or says what it lost.

:func:`lvlib.verification.fem_free_free_modes` solves the shifted problem
(K_c - sigma M)^-1 with sigma = -5 % of a uniform-beam estimate of the first
eigenvalue.  Round-off in its station block is about eps times its largest
entry, 1 / |sigma| (the rigid modes' nu = -1 / sigma), so an eigenvalue
nu_k = 1 / (lambda_k - sigma) is off by eps / |sigma| and lambda_k =
sigma + 1 / nu_k by eps (lambda_k - sigma)^2 / |sigma| absolutely, i.e.

    |d lambda_k| / lambda_k ~ eps (lambda_k - sigma)^2 / (|sigma| lambda_k),

half of it on omega_k.  A station far heavier than the rest pins the beam:
lambda_1 stays of the order of the pinned beam's while the estimate, which
sees the total mass, falls (ram3 with station 5 1e8 times heavier, in the
nondimensional units of the solve: sigma = -4.0, lambda_1 = 1.2e10), so the
loss is eps lambda_1 / |sigma| ~ 1e-6: the first frequency was 6.1e-6 off,
silently, where the cross-checks compare at 1e-8.  The independent answers
are lvlib.free_free_modes (influence coefficients; its own accuracy on this
very variant is checked against 80 digits in tests/unit/test_thrust_t0.py)
and the 60-digit solution of the same discrete model
(tests/reference/decimal_modes.py).
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest
from reference.decimal_modes import reference_modes
from strategies import flagged_modes

import lvlib
from lvlib import AccuracyWarning, Vehicle
from lvlib.accuracy import FREQUENCY_RTOL
from lvlib.verification import fem_free_free_modes


def heavy_ram3(factor: float) -> Vehicle:
    v = lvlib.load_vehicle(lvlib.data_path("ram3"))
    m = v.mass.copy()
    m[5] *= factor
    return replace(v, name=f"ram3, station 5 x{factor:g}", mass=m)


def beam(p: int = 12, length: float = 10.0, ei: float = 1e7) -> Vehicle:
    """Uniform beam, p equal stations of 100 kg/m, half masses at the ends."""
    x = np.linspace(0.0, length, p)
    m = np.full(p, 100.0 * length / (p - 1))
    m[[0, -1]] /= 2
    return Vehicle("beam", x, m, [0.0], [ei], "step")


def _fem(v: Vehicle, k: int):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        fe = fem_free_free_modes(v, k)
    return fe, [w for w in rec if issubclass(w.category, AccuracyWarning)]


@pytest.mark.parametrize("factor", [1.0, 1e4, 1e8, 1e10])
def test_heavy_station_frequencies_match_the_influence_method(factor):
    """ram3 with station 5 up to 1e10 times heavier: the five frequencies
    within 1e-11 of the influence method's (6.1e-6 off at 1e8 before the
    shift followed the first eigenvalue), and no warning (nothing lost)."""
    v = heavy_ram3(factor)
    ref = lvlib.free_free_modes(v, 5)
    fe, warned = _fem(v, 5)
    assert not warned, [str(w.message) for w in warned]
    np.testing.assert_allclose(fe.omega, ref.omega, rtol=1e-11)
    np.testing.assert_allclose(fe.deflection, ref.deflection, rtol=0, atol=1e-7)


def test_heavy_nose_against_60_digits():
    """A uniform beam with a nose mass 1e10 times its neighbours' (the
    2e-6 the solver's docstring used to quote): four frequencies within
    1e-12 of the 60-digit solution."""
    v = beam()
    m = v.mass.copy()
    m[-1] *= 1e10
    v = replace(v, mass=m)
    omega = reference_modes(v, 4)[0]
    fe, warned = _fem(v, 4)
    assert not warned, [str(w.message) for w in warned]
    np.testing.assert_allclose(fe.omega, omega, rtol=1e-12)


def test_modes_far_above_a_soft_segment_are_named_with_their_error():
    """One EI segment 1e8 times softer: modes 1 and 2 are the soft segment's,
    far below the rest, and the shift next to them costs modes 3 and 4 about
    eps lambda_k / |sigma| (5e-8 against 60 digits, beyond the 1e-8 the
    cross-checks compare at, silently before).  Each mode is within
    FREQUENCY_RTOL of the 60-digit solution or named by an AccuracyWarning
    whose estimate bounds its error."""
    v = replace(beam(), ei_x=[0.0, 40 / 11, 50 / 11], ei=[1e7, 1e-1, 1e7])
    omega = reference_modes(v, 4)[0]
    fe, warned = _fem(v, 4)
    err = np.abs(fe.omega / omega - 1.0)
    named = flagged_modes(warned)
    assert np.any(err > FREQUENCY_RTOL)  # the case the warning is for
    for k in np.flatnonzero(err > FREQUENCY_RTOL):
        assert k in named, (k, err[k])
    (message,) = [str(w.message) for w in warned]
    assert message.startswith("beam: modes 3, 4 of the finite-element cross-check")
    estimate = float(message.split("off by up to ")[1].split()[0])
    assert err.max() <= estimate
