"""Static aeroelastic stability: the trim problem with NASA LAR-12004's
powered-flight terms (:mod:`lvlib.stability.flight`), its closed form with
the terms off, the classical problem (divergence, rigid and flexible static
margins; :mod:`lvlib.stability.classical`), and the one driver of their roots
(:mod:`lvlib.stability.roots`).

This layer imports :mod:`lvlib.structure` and :mod:`lvlib.model`, never a
study, a report or the command line.
"""

from .classical import (
    LENGTH_FRACTION,
    STABILITY_INDEX_LIMIT,
    ClassicalTrim,
    Divergence,
    StaticMargin,
    assess,
    divergence,
    static_margin,
)
from .flight import FlightStability, flight_stability

__all__ = [
    "LENGTH_FRACTION",
    "STABILITY_INDEX_LIMIT",
    "ClassicalTrim",
    "Divergence",
    "FlightStability",
    "StaticMargin",
    "assess",
    "divergence",
    "flight_stability",
    "static_margin",
]
