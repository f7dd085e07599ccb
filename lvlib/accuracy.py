"""The accuracy contract: what lvlib promises of every number it returns.

Each constant is a promise quoted by the README and the docstrings; a result
that cannot keep it comes with an :class:`lvlib.AccuracyWarning` (or, where
not even two digits are right, a :class:`lvlib.VehicleDataError`).

* ``FREQUENCY_RTOL``: free-free frequencies of a lumped vehicle, relative.
* ``SHAPE_RTOL``: mode shapes, slopes and moments, relative to each mode's
  largest value.
* ``CONTINUOUS_RTOL``: the default tolerance of the continuous limit of a
  distributed vehicle (Richardson extrapolation over doubled meshes); the
  result's ``error_estimate`` states what was reached.
* ``FLIGHT_CONTINUOUS_RTOL``: the same for the powered-flight quantities, whose
  pencils are unsymmetric (each mesh is one sparse LU of the pencil and an
  eigensolution of its condensed operator, :mod:`lvlib.stability.flight`).
* ``STABILITY_RTOL``: q_div and the flexible margin of a lumped vehicle,
  relative (the dense and matrix-free paths agree to it); where round-off
  alone may exceed it (a vehicle stiff against its lift, q far above the
  dynamic pressure q_s at which the lift's elastic twist is of order one),
  an AccuracyWarning states the estimate.
* ``LOST_RTOL``: an estimated frequency error beyond which a mode is an error,
  not a number with a warning; ``SHAPE_LOST`` the same for shapes, slopes and
  moments (an estimate of 1: not one correct digit).

This module imports nothing from lvlib.
"""

from __future__ import annotations

__all__ = [
    "CONTINUOUS_RTOL",
    "FLIGHT_CONTINUOUS_RTOL",
    "FREQUENCY_RTOL",
    "LOST_RTOL",
    "MESH_TOLERANCE",
    "SHAPE_LOST",
    "SHAPE_RTOL",
    "STABILITY_RTOL",
]

#: Relative accuracy promised for frequencies; modes whose error estimate
#: exceeds it are recomputed from the stiffness form or flagged.
FREQUENCY_RTOL = 1e-8
#: Accuracy promised for mode shapes, slopes and moments, relative to each
#: mode's largest value.
SHAPE_RTOL = 1e-6
#: Estimated relative frequency error beyond which a mode is an error, not a
#: number with a warning.
LOST_RTOL = 1e-2
#: Estimated error of a shape, slope or moment, relative to the mode's largest
#: value, at which it has no correct digit: an error, not a number.  (Between
#: SHAPE_RTOL and this a mode is returned with an AccuracyWarning: the upper
#: modes of an all-modes call on hard data are often estimated a few 1e-2 off,
#: pessimistically, and are still useful.)
SHAPE_LOST = 1.0
#: Relative accuracy promised for q_div and the flexible margin of a lumped
#: vehicle (the paths agree to it: tests/unit/test_fuzz_paths.py); where the
#: round-off estimate exceeds it, an AccuracyWarning.
STABILITY_RTOL = 1e-9
#: Default relative tolerance of the continuous-limit solvers.
CONTINUOUS_RTOL = 1e-8
#: Default relative tolerance of the continuous limit of the flight quantities.
FLIGHT_CONTINUOUS_RTOL = 1e-6
#: Largest relative change of a number ``lvlib report`` quotes under a doubled
#: mesh that passes without an AccuracyWarning: the report rounds to three
#: significant digits, and the coarse mesh's error is about 4/3 of the change
#: once the mesh is in its second-order range, so beyond 2e-3 the third digit
#: is no longer sure (:mod:`lvlib.trajectory`, "Accuracy").  It is an
#: estimate, not a bound: on a distributed folder crowded with table rows a
#: review measured errors up to 3.3 times the change (that case warned).
MESH_TOLERANCE = 2e-3
