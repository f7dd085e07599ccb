"""The stability front door (lvlib.stability.evaluate), which the command line
calls: which solver answers, and that the answer is the same either way."""

import json

import numpy as np
import pytest

import lvlib
from lvlib.cli import main
from lvlib.model import refine_stations
from lvlib.stability.evaluate import evaluate


@pytest.fixture(scope="module")
def ram():
    return lvlib.load_vehicle(lvlib.data_path("ram3"))


def test_classical_vehicle_is_answered_by_the_classical_solver(ram, sparse_pencil):
    """No powered-flight term on: q_div and margins are assess()'s to the bit,
    and the powered-flight problem with every term off agrees to round-off
    (the classical problem is that problem with its terms off)."""
    rep = evaluate(ram)
    div, sm = lvlib.assess(ram)
    assert not rep.extended
    assert rep.divergence.q_div == div.q_div and rep.margin.flexible == sm.flexible
    assert rep.flight.q_div_Pa == pytest.approx(div.q_div, rel=1e-10)
    assert rep.flight.static_margin_flexible_m == pytest.approx(sm.flexible, rel=1e-9)
    assert rep.error_estimate is None


def test_a_term_on_moves_q_div_to_the_powered_flight_problem(ram):
    rep = evaluate(ram, thrust=2e5)
    fs = lvlib.flight_stability(ram, thrust=2e5)
    assert rep.extended and rep.divergence.q_div == fs.q_div_Pa
    assert rep.divergence.q_div != lvlib.divergence(ram).q_div
    # the rigid x_cg - x_cp keeps its meaning
    assert rep.margin.rigid == lvlib.static_margin(ram).rigid


def test_a_large_classical_vehicle_gets_every_quantity(ram, sparse_pencil):
    """Above the old 600-station cap with no term on, the powered-flight
    quantities are computed too (sparse), and its q_div and flexible margin
    with every term off are the classical ones (issue 20: the dense pencil
    took 13 s and 595 MB at p = 2000)."""
    big = refine_stations(ram, 70)
    assert big.n_stations > 2000
    rep = evaluate(big)
    assert not rep.extended
    fs = rep.flight
    assert fs.q_div_Pa == pytest.approx(rep.divergence.q_div, rel=1e-9)
    assert fs.static_margin_flexible_m == pytest.approx(rep.margin.flexible, rel=1e-9)
    assert fs.critical_thrust_N is not None and fs.lift_multiplier_div is not None


def test_a_large_vehicle_on_the_command_line(ram, tmp_path, capsys):
    """The same through `lvlib stability --json`: classical and powered-flight
    keys present."""
    import shutil

    big = refine_stations(ram, 70)
    d = tmp_path / "big"
    shutil.copytree(lvlib.data_path("ram3"), d)
    rows = ["x_m,mass_kg,cna_s_m2"] + [
        f"{x!r},{m!r},{c!r}"
        for x, m, c in zip(
            big.x.tolist(), big.mass.tolist(), big.cna_s.tolist(), strict=True
        )
    ]
    (d / "stations.csv").write_text("\n".join(rows) + "\n")
    assert main(["stability", str(d), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    v = lvlib.load_vehicle(d)
    assert out["q_div_Pa"] == pytest.approx(lvlib.divergence(v).q_div, rel=1e-12)
    assert out["critical_thrust_N"] > 0 and out["flight_terms"]["thrust"] is False


def test_distributed_powered_flight_states_its_accuracy():
    """Rule 4 of issue 16: a distributed vehicle's stability output states the
    continuous limit's error estimate, also when q_div comes from the
    powered-flight problem (it printed none)."""
    nasa = lvlib.load_vehicle(lvlib.data_path("lar12004_sample"))
    rep = evaluate(nasa)
    assert rep.extended
    err = rep.error_estimate
    assert err["converged"] and 0 < err["q_div_Pa"] < 1e-6 * rep.divergence.q_div
    assert err["n_stations"] > 0 and np.isfinite(err["flexible_m"])
