"""The objectives of the periodic OCP: each one object in one registry, the one place to add one.

An :class:`Objective` carries its name, units, the NLP scaling per variant, the expression it
maximises (written once over named period figures, so it serves the CasADi NLP, the paper
rule's baseline and the re-simulation alike), whether the speed is fixed or optimised, the
words that report its value, and which convex upper bound of :mod:`studies.bound` bounds it
(the sweep's ``gap_pct``), or that none does. :func:`register_objective` adds one to
:data:`OBJECTIVES`; the CLI, the study files, :class:`ocp.config.OcpConfig`, the sweep and the
bound read the registry, and no module compares an objective's name with a literal
(tests/test_objective_protocol.py scans for that).

Period figures (keys of the mapping an expression reads):

* consistent variant: ``speed`` (U, m/s), ``mean_thrust`` (N), ``resistance`` (R(U), N),
  ``plate_power`` (W);
* paper variant: ``crest_drag_speed`` (crest mean of V_drag, Eq. 26, m/s) and
  ``crest_jet_force`` (crest mean of F_r, N).
"""
from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from wave_actuator_ocp.models.errors import InputError

Figures = Mapping[str, Any]

#: The convex bounds :mod:`studies.bound` computes (its ``BOUNDS``, one entry per name) and
#: whether each holds at a fixed speed (True) or bounds the speed itself (False).
BOUND_KINDS: Mapping[str, bool] = {"cruise_speed": False, "mean_thrust": True,
                                   "plate_power": True}
#: The default report of a value: ``at`` names the speed, the other fields as in
#: :meth:`Objective.describe`.
DEFAULT_PHRASE = "{description} ({at}): {value:.6g} {units} (maximised)"
_NAME = re.compile(r"[a-z][a-z0-9_]{0,39}")


@dataclass(frozen=True)
class Objective:
    """One objective of the OCP (maximised).

    Examples
    --------
    >>> thrust = OBJECTIVES["thrust"]
    >>> thrust.units, thrust.fixed_speed, thrust.bound
    ('N', True, 'mean_thrust')
    >>> thrust.value("consistent", {"mean_thrust": 120.0, "resistance": 100.0})
    20.0
    """

    name: str
    units: str
    description: str
    consistent: Callable[[Figures], Any] | None  #: value from the consistent variant's figures
    paper: Callable[[Figures], Any] | None  #: value from the paper variant's (None: n/a)
    consistent_scale: float | None  #: the NLP minimises -value / scale (consistent variant)
    paper_scale: float | None  #: the same for the paper variant
    #: True: the speed is given (``OcpConfig.speed``); False: the speed is optimised, with
    #: the mean thrust meeting R(U) (a cruise speed, judged by :mod:`ocp.reach`)
    fixed_speed: bool = True
    #: name of the convex bound of :mod:`studies.bound` that bounds it (:data:`BOUND_KINDS`);
    #: None: no bound does (the sweep leaves the bound columns empty and says so)
    bound: str | None = None
    bounded: str | None = None  #: attribute of an OptimizationResult compared with the bound
    #: how :meth:`describe` reports a value, per variant (default :data:`DEFAULT_PHRASE`)
    phrases: Mapping[str, str] = field(default_factory=dict)

    def value(self, variant: str, figures: Figures) -> Any:
        """The objective's value from a variant's period figures (float or CasADi SX)."""
        return self._expression(variant)(figures)

    def scale(self, variant: str) -> float:
        """Scaling of the objective in the NLP (its value / scale is O(1))."""
        self._expression(variant)
        return self.consistent_scale if variant == "consistent" else self.paper_scale

    def describe(self, variant: str, value: float, at: str = "",
                 mean_thrust: float = math.nan, resistance: float = math.nan) -> str:
        """What was maximised and its ``value``, in words; ``at`` names the speed (e.g.
        ``at the fixed U = 1.5 m/s``), ``mean_thrust`` and ``resistance`` (N) may be quoted."""
        phrase = self.phrases.get(variant, DEFAULT_PHRASE)
        return phrase.format(description=self.description, units=self.units, at=at,
                             value=value, mean_thrust=mean_thrust, resistance=resistance)

    def _expression(self, variant: str) -> Callable[[Figures], Any]:
        fn = self.consistent if variant == "consistent" else self.paper
        if fn is None:
            raise InputError("objective", f"one of {', '.join(objectives_for(variant))} for "
                             f"the {variant} variant", self.name)
        return fn


#: The objectives by name, in registration order (:func:`register_objective`).
OBJECTIVES: dict[str, Objective] = {}


def _check(o: Objective) -> None:
    """Refuse an objective that would break the OCP, the sweep or the bound (ValueError)."""
    if not _NAME.fullmatch(o.name or ""):
        raise ValueError(f"objective name {o.name!r}: lower-case letters, digits and '_'")
    if o.name in OBJECTIVES:
        raise ValueError(f"objective {o.name!r} is registered already")
    if o.consistent is None and o.paper is None:
        raise ValueError(f"objective {o.name!r}: an expression for at least one variant")
    for fn, scale, variant in ((o.consistent, o.consistent_scale, "consistent"),
                               (o.paper, o.paper_scale, "paper")):
        if fn is not None and not (callable(fn) and isinstance(scale, (int, float))
                                   and math.isfinite(scale) and scale > 0):
            raise ValueError(f"objective {o.name!r}: the {variant} expression must be "
                             "callable and its scale a finite number > 0")
    if not isinstance(o.fixed_speed, bool):
        raise ValueError(f"objective {o.name!r}: fixed_speed must be True or False")
    if o.bound is not None:
        if o.bound not in BOUND_KINDS:
            raise ValueError(f"objective {o.name!r}: bound must be one of "
                             f"{', '.join(BOUND_KINDS)} or None, not {o.bound!r}")
        if BOUND_KINDS[o.bound] != o.fixed_speed:
            raise ValueError(f"objective {o.name!r}: the bound {o.bound!r} is for "
                             f"{'a fixed' if BOUND_KINDS[o.bound] else 'a free'} speed")
        if not isinstance(o.bounded, str) or not o.bounded:
            raise ValueError(f"objective {o.name!r}: a bound needs 'bounded', the result "
                             "attribute it is compared with")


def register_objective(objective: Objective) -> Objective:
    """Add ``objective`` to :data:`OBJECTIVES` (and so to the CLI's ``--objective``, the study
    files' ``study.objective``, :class:`ocp.config.OcpConfig` and the sweep).

    Raises ValueError for a name that is taken or not lower-case letters, digits and ``_``,
    an objective without an expression, a scale that is not a number > 0, or a bound that
    :mod:`studies.bound` does not compute or computes for the other kind of speed (programming
    errors, not input ones).
    """
    if not isinstance(objective, Objective):
        raise TypeError(f"register_objective needs an Objective, not {type(objective).__name__}")
    _check(objective)
    OBJECTIVES[objective.name] = objective
    return objective


class _ObjectiveNames(Sequence):
    """The registered objectives' names, read from :data:`OBJECTIVES` at each use."""

    def __getitem__(self, i):
        return tuple(OBJECTIVES)[i]

    def __len__(self) -> int:
        return len(OBJECTIVES)

    def __eq__(self, other: object) -> bool:
        return tuple(self) == (tuple(other) if isinstance(other, Sequence) else other)

    __hash__ = None  # type: ignore[assignment]  # a live view: not a dict key

    def __repr__(self) -> str:
        return repr(tuple(OBJECTIVES))


#: The objectives' names (a live view of :data:`OBJECTIVES`).
OBJECTIVE_NAMES: Sequence[str] = _ObjectiveNames()


def objectives_for(variant: str) -> tuple[str, ...]:
    """Names of the objectives a variant supports."""
    return tuple(n for n, o in OBJECTIVES.items()
                 if (o.consistent if variant == "consistent" else o.paper) is not None)


def fixed_speed_objectives() -> tuple[str, ...]:
    """Names of the objectives at a fixed (given) speed."""
    return tuple(n for n, o in OBJECTIVES.items() if o.fixed_speed)


def simulated_figures(means: Mapping[str, float], speed: float) -> dict[str, float]:
    """The consistent variant's objective figures from a simulated period's means
    (``thrust`` N, ``resistance`` N, ``plate_power`` W) at ``speed`` (m/s)."""
    return {"speed": speed, "mean_thrust": means["thrust"], "resistance": means["resistance"],
            "plate_power": means["plate_power"]}


def get_objective(name: str) -> Objective:
    """The objective called ``name`` (InputError naming ``objective`` otherwise)."""
    if name not in OBJECTIVES:
        raise InputError("objective", f"one of {', '.join(OBJECTIVE_NAMES)}", name)
    return OBJECTIVES[name]


# --------------------------------------------------------------------------- the objectives
register_objective(Objective(
    "speed", "m/s", "cruise speed where the mean thrust meets R(U)",
    consistent=lambda f: f["speed"], paper=lambda f: f["crest_drag_speed"],
    consistent_scale=1.0, paper_scale=1.0, fixed_speed=False,
    bound="cruise_speed", bounded="cruise_speed_m_s",
    phrases={"consistent": "speed U = {value:.6g} m/s where T = R(U) (maximised)",
             "paper": "crest-mean V_drag (Eq. 26) {at}: {value:.6g} m/s (maximised)"}))
register_objective(Objective(
    "thrust", "N", "mean net thrust T - R(U) at the fixed speed (paper variant: crest-mean F_r)",
    consistent=lambda f: f["mean_thrust"] - f["resistance"],
    paper=lambda f: f["crest_jet_force"], consistent_scale=10.0, paper_scale=1e4,
    bound="mean_thrust", bounded="mean_thrust_N",
    phrases={"consistent": "net thrust T - R(U) {at}: {value:.6g} N (maximised; mean thrust "
                           "{mean_thrust:.4g} N, R(U) {resistance:.4g} N)",
             "paper": "crest-mean jet force F_r {at}: {value:.6g} N (maximised)"}))
register_objective(Objective(
    "power", "W", "mean power absorbed by the plate at the fixed speed",
    consistent=lambda f: f["plate_power"], paper=None, consistent_scale=100.0,
    paper_scale=None, bound="plate_power", bounded="absorbed_power_W",
    phrases={"consistent": "mean power absorbed by the plate {at}: {value:.6g} W "
                           "(maximised)"}))
