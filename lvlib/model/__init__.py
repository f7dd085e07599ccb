"""The vehicle model: lumped (:class:`Vehicle`) and distributed
(:class:`DistributedVehicle`) vehicles in SI, their validation, the tools that
discretise and modify them, and the continuous limit (:mod:`lvlib.model.limit`).

This layer imports only :mod:`lvlib.errors`, :mod:`lvlib.accuracy` and
:mod:`lvlib._numerics`.
"""

from .discretize import (
    Nondimensional,
    nondimensional,
    ordered,
    refine_stations,
    scale_stiffness,
    stiffness_segments,
)
from .distributed import (
    DistributedVehicle,
    lumped_uniform,
    point_joints,
    scale_lift,
    spread_joint,
)
from .limit import RefinedValue, refine
from .vehicle import INTERPOLATIONS, SOURCE_KINDS, Vehicle, VehicleBase, beam_variant

__all__ = [
    "INTERPOLATIONS",
    "SOURCE_KINDS",
    "DistributedVehicle",
    "Nondimensional",
    "RefinedValue",
    "Vehicle",
    "VehicleBase",
    "beam_variant",
    "lumped_uniform",
    "nondimensional",
    "ordered",
    "point_joints",
    "refine",
    "refine_stations",
    "scale_lift",
    "scale_stiffness",
    "spread_joint",
    "stiffness_segments",
]
