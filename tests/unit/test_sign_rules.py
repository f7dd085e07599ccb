"""One table of the data's sign rules (issue 16, rule 2), kept by all three
readers of the data: the tables' reader (file values as typed), Vehicle and
DistributedVehicle (SI arrays built in code).

For every quantity of ``lvlib.model.messages.SIGN_RULES`` that a layer
carries, zero is accepted exactly where the rule is ">= 0", a negative value
is refused everywhere, and the refusal quotes the rule of the table.
"""

from __future__ import annotations

import numpy as np
import pytest

from lvlib import DistributedVehicle, Vehicle, VehicleDataError
from lvlib.io.tables import read_csv
from lvlib.model.distributed import PROPERTY_COLUMNS
from lvlib.model.messages import SIGN_RULES

LUMPED = {  # quantity -> the Vehicle field it fills
    "mass": "mass",
    "ei": "ei",
    "kappa": "joint_kappa",
    "cd_s": "cd_s",
    "diameter": "diameter",
    "kga": "kga",
    "pitch_inertia": "pitch_inertia",
}
# the columns of properties.csv that carry a sign rule (all but dC_N_alpha S/dx)
DISTRIBUTED = tuple(q for q in PROPERTY_COLUMNS if q in SIGN_RULES)


def _lumped(field: str, value: float) -> Vehicle:
    p = 4
    fields = {
        "mass": np.ones(p),
        "ei": np.array([1e7]),
        "joint_kappa": np.array([1e-8]),
        "cd_s": np.ones(p),
        "diameter": np.ones(p),
        "kga": np.array([1e8]),
        "pitch_inertia": np.ones(p),
    }
    fields[field] = fields[field].copy()
    fields[field][-1] = value
    mass, ei = fields.pop("mass"), fields.pop("ei")
    kappa = fields.pop("joint_kappa")
    return Vehicle(
        "rules",
        np.arange(p, dtype=float),
        mass,
        [0.0],
        ei,
        "step",
        joint_x=[1.5],
        joint_kappa=kappa,
        **fields,
    )


def _distributed(field: str, value: float) -> DistributedVehicle:
    k = 3
    fields = {name: np.ones(k) for name in DISTRIBUTED}
    fields[field][0] = value
    return DistributedVehicle(name="rules", x=np.arange(k, dtype=float), **fields)


def _accepts(make, value: float) -> tuple[bool, str]:
    try:
        make(value)
    except VehicleDataError as e:
        return False, str(e)
    return True, ""


@pytest.mark.parametrize("q", sorted(LUMPED))
def test_vehicle_keeps_the_table(q):
    rule = SIGN_RULES[q]
    ok, _ = _accepts(lambda v: _lumped(LUMPED[q], v), 0.0)
    assert ok is (rule.relation == ">= 0")
    ok, msg = _accepts(lambda v: _lumped(LUMPED[q], v), -1.0)
    assert not ok and "must be" in msg and msg.endswith(f"{rule.relation} (got -1)")


@pytest.mark.parametrize("q", DISTRIBUTED)
def test_distributed_vehicle_keeps_the_table(q):
    assert len(DISTRIBUTED) == len(PROPERTY_COLUMNS) - 1
    rule = SIGN_RULES[q]
    ok, msg = _accepts(lambda v: _distributed(q, v), 0.0)
    if q != "mass_per_length":  # a zero mass somewhere is fine, not all
        assert ok is (rule.relation == ">= 0"), msg
    ok, msg = _accepts(lambda v: _distributed(q, v), -1.0)
    assert not ok and f"must be {rule.relation}" in msg


@pytest.mark.parametrize("q", sorted(SIGN_RULES))
def test_the_reader_keeps_the_table(q, tmp_path):
    """The first file with a header for the quantity (lvlib.io.units.UNITS),
    its required columns 1 and the quantity's second row 0 or -1."""
    from lvlib.io.units import REQUIRED, UNITS

    fname, header = next(
        (f, h) for f, cols in UNITS.items() for h, (qq, _) in cols.items() if qq == q
    )
    first = {}  # quantity -> its first header in the file (the SI one)
    for h, (qq, _) in UNITS[fname].items():
        first.setdefault(qq, h)
    others = [first[r] for r in REQUIRED[fname] if r != q]
    if fname == "joints.csv":
        others.append(first["x"])
    rule = SIGN_RULES[q]
    for value, accepted in (("0", rule.relation == ">= 0"), ("-1", False)):
        path = tmp_path / fname
        rows = [",".join(["1"] * len(others) + ["1"])]
        rows.append(",".join(["2"] * len(others) + [value]))
        path.write_text(",".join([*others, header]) + "\n" + "\n".join(rows) + "\n")
        ok, msg = _accepts(lambda _: read_csv(path, required=False), 0.0)
        assert ok is accepted, (q, value, msg)
        if not ok:
            assert (
                msg == f"{path}, row 2, column {header}: {rule.message} (got {value})"
            )
