"""The sparse beam relations (lvlib.structure.beam) against the dense
influence coefficients, and the powered-flight pencil's two eigenvalue paths
against each other and against the classical solver.

The influence coefficients integrate 1/EI from the clamp once (cumulative
integrals eta, mu, beta and closed forms per load and station pair); the
sparse relations integrate segment by segment (shear and moment recurrences,
local integrals).  Two formulations of one beam: their deflections and slopes
under the same loads must agree to round-off.
"""

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.linalg

import lvlib
from lvlib.model.discretize import refine_stations
from lvlib.stability import roots
from lvlib.structure import influence_coefficients
from lvlib.structure.beam import SparseBeam, string_stiffness


def deflections(v, G, c):
    """z and z' from the sparse relations: the beam rows, with the loads G
    and couples c moved to the right-hand side."""
    beam = SparseBeam(v)
    p = beam.p
    r, col, val = beam.relations(2 * p, 0, p)
    A = scipy.sparse.csc_array(
        (val, (r, col)), shape=(2 * p + beam.n_unknowns, 2 * p + beam.n_unknowns)
    )
    # keep only the beam block: the loads are known
    blk = slice(2 * p, None)
    A_bb = A[blk][:, blk]
    rhs = -(A[blk][:, : 2 * p] @ np.concatenate([G, c]))
    u = scipy.sparse.linalg.spsolve(A_bb.tocsc(), rhs)
    return u[beam.deflection(np.arange(p))], u[beam.slope(np.arange(p))]


@pytest.mark.parametrize("name", ["ram3", "three_stage"])
def test_relations_equal_the_influence_coefficients(name):
    """z = sigma G + rho^T c and z' = rho G + H c (H the slope from a unit
    couple: eta at the nearer station plus the joints aft of both)."""
    v = lvlib.load_vehicle(lvlib.data_path(name))
    ic = influence_coefficients(v)
    rng = np.random.default_rng(1)
    G, c = rng.standard_normal(v.n_stations), rng.standard_normal(v.n_stations)
    z, zp = deflections(v, G, c)
    p = v.n_stations
    idx = np.minimum.outer(np.arange(p), np.arange(p))
    H = ic.eta[idx]
    if ic.joint_c.size:
        beyond = (ic.x[:, None] > ic.joint_c[None, :]).astype(float)
        H = H + (beyond * ic.joint_kappa) @ beyond.T
    rho = ic.rho()
    z_ref = ic.sigma() @ G + rho.T @ c
    zp_ref = rho @ G + H @ c
    assert np.abs(z - z_ref).max() <= 1e-11 * np.abs(z_ref).max()
    assert np.abs(zp - zp_ref).max() <= 1e-11 * np.abs(zp_ref).max()


def test_string_stiffness_of_a_rigid_rotation():
    """Rows sum to zero (axial loads have no z component); for z = theta x it
    gives g_0 = -theta P_0 and g_n = theta p_n (flight module docstring)."""
    x = np.array([0.0, 1.0, 2.5, 4.0, 4.5])
    pl = np.array([3.0, 1.0, -2.0, 0.5, 4.0])
    K = string_stiffness(x, pl).toarray()
    assert np.allclose(K.sum(axis=1), 0.0, atol=1e-14)
    assert np.allclose(K, K.T)
    g = K @ (0.3 * x)
    P0 = pl[1:].sum()
    assert g[0] == pytest.approx(-0.3 * P0)
    assert np.allclose(g[1:], 0.3 * pl[1:])


@pytest.mark.parametrize("kw", [{}, {"thrust": 2e5}, {"thrust": 1e5, "drag": True}])
def test_dense_and_arnoldi_paths_agree(monkeypatch, kw):
    """The same pencils through LAPACK (r x r matrix formed) and through
    ARPACK (applied with the sparse LU): the eigenvalues must agree."""
    v = refine_stations(lvlib.load_vehicle(lvlib.data_path("ram3")), 4)
    assert v.n_stations < roots.DENSE_MAX
    dense = lvlib.flight_stability(v, **kw)
    monkeypatch.setattr(roots, "DENSE_MAX", 10)
    arnoldi = lvlib.flight_stability(v, **kw)
    for f in (
        "q_div_Pa",
        "static_margin_flexible_m",
        "lift_multiplier_div",
        "critical_thrust_N",
        "critical_tail_axial_force_N",
    ):
        a, b = getattr(dense, f), getattr(arnoldi, f)
        assert (a is None) == (b is None), f
        if a is not None:
            assert b == pytest.approx(a, rel=1e-10), f


def test_terms_off_is_the_classical_problem_at_every_size(sparse_pencil):
    """With no term on, the powered-flight pencil (sparse, ARPACK) gives the
    classical q_div (dgeev on the lifting stations, or Arnoldi) and flexible
    margin: p = 32, and 8,000 (past the old 600-station cap)."""
    ram = lvlib.load_vehicle(lvlib.data_path("ram3"))
    for v in (ram, refine_stations(ram, 256)):
        fs = lvlib.flight_stability(v, thrust=0.0)
        d, m = lvlib.assess(v)
        assert fs.q_div_Pa == pytest.approx(d.q_div, rel=1e-9)
        assert fs.static_margin_flexible_m == pytest.approx(m.flexible, rel=1e-9)
