"""Valve laws a boat can run (causal): the openings from what is measured on board now.

A causal valve law is an object (:class:`ValveLaw`) that carries its name, its tunable
parameters (:class:`Parameter`: name, unit, default, search range) and its decision rule
:meth:`ValveLaw.decide`. It maps the measurements at the start of a control step
(:class:`Measurements`: the tank gauge pressure p, its rate p' by the backward difference over
the step, the elevation zeta at the boat from a wave probe, the hull heave velocity z', the
outlet and inlet flows) and
the openings in force to the openings for the step. The laws shipped:

* ``paper-rule``: outlet open while zeta > 0 (on the crest), inlet open in the trough;
* ``check-valve``: two check valves; one opens when the pressure difference across it reaches
  its cracking pressure (outlet: p >= p_out_crack; inlet: -p >= p_in_crack) and recloses when
  its flow stops and the pressure no longer drives it (in the quasi-steady tank: when the
  pressure across it changes sign; a water column flows on a while after);
* ``latching``: the outlet is held shut until the tank pressure reaches a release pressure,
  then open until its flow stops (and the pressure no longer drives it); the inlet likewise with
  a release suction. With both release pressures 0 it is the check-valve law;
* ``pressure-lead``: a feedback law on the predicted pressure p^ = p + tau p' (a phase lead of
  tau seconds): the outlet is open while p^ >= p_out, the inlet while p^ <= -p_in; with
  tau = 0 it is a pair of relief valves that close at their set pressures.

The registry :data:`LAWS` (filled by :func:`register_law`, read by :func:`law`) is the one list
every user of a law name reads: :data:`POLICIES` and the CLI's ``--policy`` choices, the tuner
(:mod:`simulation.tuning`, from the parameters' ranges), ``policy.json`` files
(:func:`simulation.irregular_io.policy_of_record`) and spectral studies. A new law is one
subclass of :class:`ValveLaw` and one :func:`register_law` call (docs/architecture.md).

``decide`` builds CasADi expressions, so the irregular-sea simulator compiles each law into its
step together with the model (one compiled step per law, its parameter vector as long as the
law's parameters); the parameter values are inputs (tuning them rebuilds nothing).
"""
from __future__ import annotations

import math
import re
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import casadi as ca

from wave_actuator_ocp.models.errors import InputError, require_finite

#: The name of the non-causal time-series policy: a policy, but not a causal law.
SCHEDULE = "schedule"
_NAME = re.compile(r"[a-z][a-z0-9]*(-[a-z0-9]+)*")  #: a law's name
_NAME_PARAM = re.compile(r"[A-Za-z][A-Za-z0-9_]*")  #: a parameter's name


class Measurements(NamedTuple):
    """What a law sees at the start of a control step (CasADi expressions in the simulator)."""

    p: Any  #: tank gauge pressure, Pa
    p_rate: Any  #: its backward difference over the control step, Pa/s
    zeta: Any  #: wave elevation at the boat (a wave probe), m
    z_dot: Any  #: hull heave velocity, m/s
    q_out: Any  #: outlet (nozzle) flow out of the tank, m^3/s (a flow meter)
    q_in: Any  #: inlet flow into the tank, m^3/s


#: Measurements a law may use, in the order of :class:`Measurements`.
MEASUREMENTS = Measurements._fields


class Openings(NamedTuple):
    """Valve openings in [0, 1] (1 open): the outlet (thrust nozzle) and the inlet."""

    outlet: Any
    inlet: Any


@dataclass(frozen=True)
class Parameter:
    """One tunable parameter of a law.

    Parameters
    ----------
    name : str
        Key in ``policy.json`` and in :meth:`ValveLaw.decide`'s ``prm`` (unit as suffix).
    unit : str
        Unit of the value (``Pa``, ``s``, ``-``).
    default : float
        Value where none is given, in ``unit``.
    lower, upper : float
        Allowed range and the tuner's search range (lower < upper), in ``unit``.
    doc : str
        One line on what it sets.
    """

    name: str
    unit: str
    default: float
    lower: float
    upper: float
    doc: str

    def __post_init__(self) -> None:
        if not _NAME_PARAM.fullmatch(self.name):
            raise ValueError(f"parameter name {self.name!r}: letters, digits and _")
        if not all(math.isfinite(v) for v in (self.default, self.lower, self.upper)) \
                or not self.lower <= self.default <= self.upper or not self.lower < self.upper:
            raise ValueError(f"parameter {self.name}: need lower <= default <= upper, "
                             f"lower < upper, all finite")

    def check(self, value: object) -> float:
        """``value`` as a float within [lower, upper]; InputError naming the parameter."""
        v = require_finite(self.name, value)
        if not self.lower <= v <= self.upper:
            raise InputError(self.name, f"in [{self.lower:g}, {self.upper:g}] {self.unit}", v)
        return v



class ValveLaw(ABC):
    """A causal valve law: a name, its parameters and its decision rule.

    Subclass it with the class attributes ``name`` (lower case, words joined by ``-``),
    ``doc`` (one line) and ``parameters`` (a tuple of :class:`Parameter`), implement
    :meth:`decide`, and pass an instance to :func:`register_law`.
    """

    name: str = ""
    doc: str = ""
    parameters: tuple[Parameter, ...] = ()

    @abstractmethod
    def decide(self, m: Measurements, u_prev: Openings, prm: Mapping[str, Any]) -> Openings:
        """The openings for the coming control step.

        Parameters
        ----------
        m : Measurements
            Measured at the start of the step (CasADi expressions; units as in the class).
        u_prev : Openings
            The openings in force over the previous step (0 or 1).
        prm : mapping
            The law's parameter values by :attr:`Parameter.name` (CasADi symbols, in the
            parameter's unit).

        Returns
        -------
        Openings
            Outlet and inlet openings (CasADi expressions or numbers in [0, 1]); use
            ``casadi.if_else`` for a switch, not a Python ``if`` on a measurement.
        """

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def openings(self, m: Measurements, u_prev, prm_vector) -> Openings:
        """:meth:`decide` on a parameter vector ordered as :attr:`parameters` (what the
        compiled step passes)."""
        prm = {p.name: prm_vector[i] for i, p in enumerate(self.parameters)}
        out = self.decide(m, Openings(u_prev[0], u_prev[1]), prm)
        return Openings(*out)

    def values(self, given: Mapping[str, object] | None = None) -> list[float]:
        """Parameter values (defaults where not given), validated against the ranges."""
        given = dict(given or {})
        names = set(self.parameter_names)
        unknown = set(given) - names
        if unknown:
            raise InputError(f"policy parameter {sorted(unknown)[0]}",
                             f"one of {', '.join(sorted(names)) or '(none)'} for {self.name}")
        return [p.check(given.get(p.name, p.default)) for p in self.parameters]

    def __repr__(self) -> str:
        return f"<valve law {self.name}: {', '.join(self.parameter_names) or 'no parameters'}>"


#: The causal laws by name, in registration order (:func:`register_law`).
LAWS: dict[str, ValveLaw] = {}


def register_law(law: ValveLaw) -> ValveLaw:
    """Add ``law`` to :data:`LAWS` (and so to the CLI, tuning, policy files and studies).

    Raises ValueError for a name that is taken, is not lower-case words joined by ``-``, or a
    law whose parameters share a name (a programming error, not an input one).
    """
    if not isinstance(law, ValveLaw):
        raise TypeError(f"register_law needs a ValveLaw instance, not {type(law).__name__}")
    if not _NAME.fullmatch(law.name or "") or law.name == SCHEDULE:
        raise ValueError(f"valve law name {law.name!r}: lower-case words joined by '-', "
                         f"not {SCHEDULE!r}")
    if law.name in LAWS:
        raise ValueError(f"valve law {law.name!r} is registered already")
    if len(set(law.parameter_names)) != len(law.parameters):
        raise ValueError(f"valve law {law.name!r}: parameter names repeat")
    LAWS[law.name] = law
    return law


class _PolicyNames(Sequence):
    """``schedule`` and the registered laws' names, read from :data:`LAWS` at each use."""

    def _names(self) -> tuple[str, ...]:
        return (SCHEDULE, *LAWS)

    def __getitem__(self, i):
        return self._names()[i]

    def __len__(self) -> int:
        return 1 + len(LAWS)

    def __repr__(self) -> str:
        return repr(self._names())


#: Every ``--policy`` value: the time-series ``schedule`` and the registered causal laws.
POLICIES: Sequence[str] = _PolicyNames()


def law(name: str) -> ValveLaw:
    """The law called ``name``; InputError for an unknown one."""
    if name not in LAWS:
        raise InputError("policy", f"one of {', '.join(POLICIES)}", name)
    return LAWS[name]


def laws_with_parameters() -> tuple[str, ...]:
    """Names of the registered laws that have parameters to tune."""
    return tuple(n for n, lw in LAWS.items() if lw.parameters)


# --------------------------------------------------------------------------- the shipped laws
class PaperRule(ValveLaw):
    """Outlet open on the crest (zeta > 0), inlet open in the trough."""

    name = "paper-rule"
    doc = "outlet open while zeta > 0, inlet while zeta <= 0"

    def decide(self, m, u_prev, prm):
        out = ca.if_else(m.zeta > 0, 1.0, 0.0)
        return Openings(out, 1.0 - out)


class CheckValve(ValveLaw):
    """Two check valves: open at the cracking pressure, reclose when the flow stops."""

    name = "check-valve"
    doc = "check valves with cracking pressures"
    parameters = (
        Parameter("p_out_crack_Pa", "Pa", 0.0, 0.0, 2.0e4, "outlet cracking pressure"),
        Parameter("p_in_crack_Pa", "Pa", 0.0, 0.0, 2.0e4, "inlet cracking (suction) pressure"),
    )

    def decide(self, m, u_prev, prm):
        p = m.p
        # an open valve recloses when its flow has stopped and the pressure no longer drives
        # it (the quasi-steady tank: when p changes sign; water columns flow on a while)
        out = ca.if_else(u_prev.outlet > 0.5,
                         ca.if_else(ca.logic_or(m.q_out > 0, p > 0), 1.0, 0.0),
                         ca.if_else(p >= prm["p_out_crack_Pa"], 1.0, 0.0))
        inl = ca.if_else(u_prev.inlet > 0.5,
                         ca.if_else(ca.logic_or(m.q_in > 0, p < 0), 1.0, 0.0),
                         ca.if_else(-p >= prm["p_in_crack_Pa"], 1.0, 0.0))
        return Openings(out, inl)


class PressureLead(ValveLaw):
    """Feedback on the predicted pressure p^ = p + tau p' (relief valves for tau = 0)."""

    name = "pressure-lead"
    doc = "outlet while p + tau p' >= p_out, inlet while p + tau p' <= -p_in"
    parameters = (
        Parameter("p_out_Pa", "Pa", 0.0, -5.0e3, 2.0e4, "outlet set pressure"),
        Parameter("p_in_Pa", "Pa", 0.0, -5.0e3, 2.0e4, "inlet set suction"),
        Parameter("lead_s", "s", 0.0, -2.0, 2.0, "phase lead tau"),
    )

    def decide(self, m, u_prev, prm):
        p_hat = m.p + prm["lead_s"] * m.p_rate
        return Openings(ca.if_else(p_hat >= prm["p_out_Pa"], 1.0, 0.0),
                        ca.if_else(p_hat <= -prm["p_in_Pa"], 1.0, 0.0))


class Latching(ValveLaw):
    """Latching of the plate on its compression stroke: the outlet is held shut until the
    tank pressure reaches the release pressure, then open until its flow stops; the inlet is a
    plain check valve (open while the tank sucks or its water still flows in)."""

    name = "latching"
    doc = "outlet shut until p >= p_release, then open until its flow stops; inlet free"
    parameters = (
        Parameter("p_release_Pa", "Pa", 2.0e3, 0.0, 5.0e4, "outlet release pressure"),
    )

    def decide(self, m, u_prev, prm):
        p = m.p
        out = ca.if_else(u_prev.outlet > 0.5,
                         ca.if_else(ca.logic_or(m.q_out > 0, p > 0), 1.0, 0.0),
                         ca.if_else(p >= prm["p_release_Pa"], 1.0, 0.0))
        inl = ca.if_else(ca.logic_or(m.q_in > 0, p < 0), 1.0, 0.0)
        return Openings(out, inl)


for _law in (PaperRule(), CheckValve(), Latching(), PressureLead()):
    register_law(_law)
del _law


# --------------------------------------------------------------------------- policies
@dataclass(frozen=True)
class Policy:
    """A causal law with its parameter values (what ``policy.json`` holds); ``values`` are
    ordered as the law's :attr:`ValveLaw.parameters`."""

    name: str
    values: tuple[float, ...] = field(default=())

    @classmethod
    def make(cls, name: str, params: Mapping[str, object] | None = None) -> "Policy":
        return cls(name, tuple(law(name).values(params)))

    @property
    def law(self) -> ValveLaw:
        return law(self.name)

    def as_dict(self) -> dict:
        return {"policy": self.name,
                "parameters": {p.name: v for p, v in zip(self.law.parameters, self.values)}}
