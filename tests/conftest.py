import os
import sys
from pathlib import Path

from hypothesis import settings

# make tests/strategies.py importable as `strategies`
sys.path.insert(0, str(Path(__file__).parent))

# In CI the property tests draw the same examples every run, so a failure is
# reproducible from the log; locally they explore new examples each run.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


import pytest  # noqa: E402


@pytest.fixture
def sparse_pencil(monkeypatch):
    """flight_stability with every powered-flight term off answers q_div and
    the flexible margin by the classical condensation
    (lvlib.stability.flight.CLASSICAL_CLOSED_FORM); a test that holds the
    sparse pencil to the classical numbers needs the pencil itself."""
    from lvlib.stability import flight

    monkeypatch.setattr(flight, "CLASSICAL_CLOSED_FORM", False)
