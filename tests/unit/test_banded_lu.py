"""The banded LU of the powered-flight systems against SuperLU.

Beyond ``flight.BANDED_MIN`` stations the flexible margin's system is
factored by LAPACK's banded LU (dgbtrf) in station order, its two dense
closure columns carried by a copy per station joined by equality rows
(``flight._Order``); everything else, and every smaller vehicle, by SuperLU
(COLAMD ordering, threshold pivoting) on the system as assembled.  The two
are independent factorisations of the same equations: on RAM III refined to
p = 2000 and 20,000 stations, with thrust, joints, the body couple and with
and without shear, every result computed with the banded LU in place of
SuperLU everywhere (the divergence pencil's ARPACK operator, the critical
thrust's and the lift multiplier's pencils, the margin) must agree with the
SuperLU results to 1e-10 relative.
"""

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse

import lvlib
from lvlib.model import refine_stations
from lvlib.stability import flight
from lvlib.structure.beam import SparseBeam

FIELDS = (
    "q_div_Pa",
    "static_margin_flexible_m",
    "critical_thrust_N",
    "critical_tail_axial_force_N",
    "lift_multiplier_div",
)


def _vehicle(factor: int, shear: bool):
    """RAM III refined ``factor`` times, with a body couple s = 0.05 m x
    C_N_alpha S and, with ``shear``, kappa G A = 50 m^-2 x EI on every
    stiffness row (q_div 1 % lower than without)."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    v = refine_stations(ram, factor)
    v = replace(v, cma_s=0.05 * v.cna_s)
    if shear:
        v = replace(v, kga=50.0 * v.ei)
    return v


def _results(v, monkeypatch, banded: bool):
    with monkeypatch.context() as m:
        if banded:
            order = flight._Order(SparseBeam(v), couples=True)
            m.setattr(
                flight,
                "_lu",
                lambda A, o=None, columns=None: flight._BandedLU(A, order),
            )
        else:
            m.setattr(flight, "BANDED_MIN", np.inf)
        r = lvlib.flight_stability(v, thrust=2e5, body_moment=True)
    return {f: getattr(r, f) for f in FIELDS}


@pytest.mark.parametrize("factor", [64, 640])
@pytest.mark.parametrize("shear", [False, True])
def test_banded_lu_agrees_with_superlu(factor, shear, monkeypatch):
    v = _vehicle(factor, shear)
    assert v.joint_x.size and v.n_stations > flight.BANDED_MIN
    banded = _results(v, monkeypatch, banded=True)
    sparse = _results(v, monkeypatch, banded=False)
    assert banded["q_div_Pa"] is not None
    assert banded["critical_thrust_N"] is not None
    for f in FIELDS:
        assert (banded[f] is None) == (sparse[f] is None), f
        if banded[f] is not None:
            assert banded[f] == pytest.approx(sparse[f], rel=1e-10), f


def test_banded_solve_takes_blocks_and_matches_its_columns():
    """solve(b) for an (n, k) block is the k column solves, and A x = b to
    round-off relative to |A| |x| (the matrix is equilibrated)."""
    v = _vehicle(16, shear=True)
    beam = SparseBeam(v)
    T, d, _, _ = flight.resolve_terms(v, thrust=2e5)
    t = flight._Terms(C=v.cna_s, s=v.cma_s, d=d, T=T, lam=0.0)
    A, _ = flight._equilibrated(
        flight._pencil(beam, t, 1e4), flight._pencil(beam, t, 2e4)
    )
    lu = flight._BandedLU(A, flight._Order(beam, couples=True))
    b = np.random.default_rng(1).standard_normal((A.shape[0], 3))
    x = lu.solve(b)
    for j in range(3):
        np.testing.assert_array_equal(x[:, j], lu.solve(b[:, j]))
    res = np.abs(A @ x - b).max(axis=0)
    scale = (abs(A) @ np.abs(x)).max(axis=0)
    assert (res <= 1e-12 * scale).all()


def test_a_singular_system_is_refused_as_by_superlu():
    """The pencil with its two closure columns made equal is singular (the
    null vector psi = -a' = 1, every other unknown 0): the banded LU raises
    LinAlgError("singular"), as SuperLU's exactly singular factor does."""
    v = _vehicle(16, shear=False)
    beam = SparseBeam(v)
    T, d, _, _ = flight.resolve_terms(v, thrust=2e5)
    t = flight._Terms(C=v.cna_s, s=None, d=d, T=T, lam=0.0)
    A = flight._pencil(beam, t, 1e4)
    n = A.shape[0]
    A = scipy.sparse.hstack([A[:, : n - 1], A[:, [n - 2]]], format="csc")
    A, _ = flight._equilibrated(A, A)
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        flight._BandedLU(A, flight._Order(beam, couples=False))
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        flight._lu(A)
