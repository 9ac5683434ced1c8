"""The objectives of the periodic OCP: each one object, the one place to add another.

An :class:`Objective` carries its name, units, the NLP scaling per variant, the expression it
maximises (written once over named period figures, so it serves the CasADi NLP, the paper
rule's baseline and the re-simulation alike), and how it is compared with the upper bound of
:mod:`studies.bound` (the sweep's ``gap_pct``).

Period figures (keys of the mapping an expression reads):

* consistent variant: ``speed`` (U, m/s), ``mean_thrust`` (N), ``resistance`` (R(U), N),
  ``plate_power`` (W);
* paper variant: ``crest_drag_speed`` (crest mean of V_drag, Eq. 26, m/s) and
  ``crest_jet_force`` (crest mean of F_r, N).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

from wave_actuator_ocp.models.errors import InputError

Figures = Mapping[str, Any]


@dataclass(frozen=True)
class Objective:
    """One objective of the OCP (maximised).

    Examples
    --------
    >>> thrust = OBJECTIVES["thrust"]
    >>> thrust.units, thrust.fixed_speed
    ('N', True)
    >>> thrust.value("consistent", {"mean_thrust": 120.0, "resistance": 100.0})
    20.0
    """

    name: str
    units: str
    description: str
    consistent: Callable[[Figures], Any]  #: value from the consistent variant's figures
    paper: Callable[[Figures], Any] | None  #: value from the paper variant's (None: n/a)
    consistent_scale: float  #: the NLP minimises -value / scale (consistent variant)
    paper_scale: float | None  #: the same for the paper variant
    bounded: str  #: attribute of an OptimizationResult compared with the bound
    bound_field: str  #: attribute of the bound (:mod:`studies.bound`) it is compared with

    @property
    def fixed_speed(self) -> bool:
        """True when the speed is fixed (given) rather than optimised."""
        return self.name != "speed"

    def value(self, variant: str, figures: Figures) -> Any:
        """The objective's value from a variant's period figures (float or CasADi SX)."""
        return self._expression(variant)(figures)

    def scale(self, variant: str) -> float:
        """Scaling of the objective in the NLP (its value / scale is O(1))."""
        self._expression(variant)
        return self.consistent_scale if variant == "consistent" else self.paper_scale

    def _expression(self, variant: str) -> Callable[[Figures], Any]:
        fn = self.consistent if variant == "consistent" else self.paper
        if fn is None:
            raise InputError("objective", f"one of {', '.join(objectives_for(variant))} for "
                             f"the {variant} variant", self.name)
        return fn


OBJECTIVES: dict[str, Objective] = {o.name: o for o in (
    Objective("speed", "m/s", "cruise speed where the mean thrust meets R(U)",
              consistent=lambda f: f["speed"], paper=lambda f: f["crest_drag_speed"],
              consistent_scale=1.0, paper_scale=1.0,
              bounded="cruise_speed_m_s", bound_field="speed_m_s"),
    Objective("thrust", "N", "mean net thrust T - R(U) at the fixed speed (paper variant: "
              "crest-mean F_r)",
              consistent=lambda f: f["mean_thrust"] - f["resistance"],
              paper=lambda f: f["crest_jet_force"], consistent_scale=10.0, paper_scale=1e4,
              bounded="mean_thrust_N", bound_field="thrust_N"),
    Objective("power", "W", "mean power absorbed by the plate at the fixed speed",
              consistent=lambda f: f["plate_power"], paper=None, consistent_scale=100.0,
              paper_scale=None, bounded="absorbed_power_W", bound_field="power_W"),
)}
OBJECTIVE_NAMES = tuple(OBJECTIVES)


def objectives_for(variant: str) -> tuple[str, ...]:
    """Names of the objectives a variant supports."""
    return tuple(n for n, o in OBJECTIVES.items()
                 if (o.consistent if variant == "consistent" else o.paper) is not None)


def get_objective(name: str) -> Objective:
    """The objective called ``name`` (InputError naming ``objective`` otherwise)."""
    if name not in OBJECTIVES:
        raise InputError("objective", f"one of {', '.join(OBJECTIVE_NAMES)}", name)
    return OBJECTIVES[name]
