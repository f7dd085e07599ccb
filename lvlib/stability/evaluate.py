"""One front door to the stability of a vehicle at a flight condition.

:func:`evaluate` answers what ``lvlib stability`` reports: the classical
divergence and static margins, and LAR-12004's powered-flight quantities.

* There is one trim problem, the powered-flight pencil of
  :mod:`~lvlib.stability.flight`, and one driver for its roots
  (:mod:`~lvlib.stability.roots`).  With every powered-flight term off it is
  the classical problem (lift, normal inertia, bending, joints, shear), whose
  condensed operator has a closed form
  (:class:`~lvlib.stability.classical.ClassicalTrim`, matrix-free beyond a
  few hundred lifting stations): :func:`~lvlib.stability.classical.assess`
  and :func:`~lvlib.stability.flight.flight_stability` then compute q_div
  and the flexible margin identically.
* When a powered-flight term is on (thrust, drag, crossflow, body couple) or
  the joints are removed, q_div and the flexible margin are the powered-flight
  problem's; the rigid x_cg - x_cp keeps its meaning, and the rigid margin
  with the couple and drag moments is reported apart.
* The powered-flight solver is sparse, O(p) in memory and close to O(p) in
  time (:mod:`lvlib.stability.flight`), so its extra quantities (critical
  thrust, lift multiplier at divergence, generalized static margin) are
  computed at every size.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .classical import Divergence, StaticMargin, assess
from .flight import FlightStability, flight_stability

__all__ = ["StabilityReport", "evaluate", "extended"]


@dataclass(frozen=True)
class StabilityReport:
    """The stability of a vehicle at one flight condition.

    Attributes
    ----------
    divergence : Divergence
        q_div [Pa] and q/q_div; from the powered-flight problem when
        ``extended`` (its ``error_estimate`` is then None: see ``flight``).
    margin : StaticMargin
        Rigid and flexible static margins [m] (the flexible one likewise).
    flight : FlightStability
        LAR-12004's quantities.
    extended : bool
        True when a powered-flight term is on or the joints were removed.
    """

    divergence: Divergence
    margin: StaticMargin
    flight: FlightStability
    extended: bool

    @property
    def error_estimate(self) -> dict | None:
        """The continuous limit's estimated absolute errors of q_div [Pa] and the
        flexible margin [m] (``q_div_Pa``, ``flexible_m``), with the finest mesh
        and whether rtol was reached; None for a lumped vehicle."""
        if self.extended:
            e = self.flight.error_estimate
            if e is None:
                return None
            return {
                "q_div_Pa": e.get("q_div_Pa"),
                "flexible_m": e.get("static_margin_flexible_m"),
                "n_stations": e["n_stations"],
                "rtol": e["rtol"],
                "converged": e["converged"],
            }
        d, m = self.divergence.error_estimate, self.margin.error_estimate
        if d is None and m is None:
            return None
        return {
            "q_div_Pa": None if d is None else d["q_div_Pa"],
            "flexible_m": None if m is None else m["flexible_m"],
            "n_stations": max(e["n_stations"] for e in (d, m) if e is not None),
            "rtol": (d or m)["rtol"],
            "converged": all(e["converged"] for e in (d, m) if e is not None),
        }


def extended(fs: FlightStability) -> bool:
    """True when a term beyond the classical model is on."""
    t = fs.terms
    return bool(t["thrust"] or t["drag"] or t["crossflow"] or t["body_moment"])


def evaluate(
    vehicle,
    *,
    q: float | None = None,
    cna_s0: float | None = None,
    thrust: float | None = None,
    drag: bool = True,
    crossflow: bool | None = None,
    body_moment: bool | None = None,
    joints: bool = True,
    speed: float | None = None,
    lift_multiplier_range: tuple[float, float] | None = None,
    model: str = "pull-up",
) -> StabilityReport:
    """Divergence, static margins and LAR-12004's quantities at one condition.

    Parameters
    ----------
    vehicle : Vehicle or DistributedVehicle
        The vehicle; needs C_N_alpha S.
    q : float, optional
        Flight dynamic pressure [Pa]; default the vehicle's.
    cna_s0 : float, optional
        Tail-panel coefficient C_0 [m^2/rad] (lumped vehicles only).
    thrust, drag, crossflow, body_moment, joints, speed, lift_multiplier_range, model
        As for :func:`~lvlib.stability.flight.flight_stability` (None: the
        vehicle's own flight data).

    Returns
    -------
    StabilityReport
        The classical results (from the powered-flight problem when a term is
        on), LAR-12004's quantities, and the accuracy of a continuous limit.
    """
    q = vehicle.dynamic_pressure if q is None else q
    options = dict(
        thrust=thrust,
        drag=drag,
        crossflow=crossflow,
        body_moment=body_moment,
        joints=joints,
        speed=speed,
        lift_multiplier_range=lift_multiplier_range,
        model=model,
    )
    div, sm = assess(vehicle, q=q, cna_s0=cna_s0)
    fs = flight_stability(vehicle, q=q, cna_s0=cna_s0, **options)
    ext = extended(fs) or not joints
    if ext:
        div = replace(div, q_div=fs.q_div_Pa, error_estimate=None)
        sm = replace(
            sm,
            flexible=fs.static_margin_flexible_m if q is not None else sm.flexible,
            error_estimate=None,
        )
    return StabilityReport(div, sm, fs, ext)
