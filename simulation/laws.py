"""Valve laws a boat can run (causal): the openings from what is measured on board now.

Each law maps the measurements at the start of a control step (the tank gauge pressure p, its
rate p' by the backward difference over the step, the elevation zeta at the boat from a wave
probe, the hull heave velocity z') and the openings in force to the openings for the step:

* ``paper-rule``: outlet open while zeta > 0 (on the crest), inlet open in the trough;
* ``check-valve``: two check valves; one opens when the pressure difference across it reaches
  its cracking pressure (outlet: p >= p_out_crack; inlet: -p >= p_in_crack) and recloses when
  its flow stops (the pressure across it changes sign);
* ``pressure-lead``: a feedback law on the predicted pressure p^ = p + tau p' (a phase lead of
  tau seconds): the outlet is open while p^ >= p_out, the inlet while p^ <= -p_in; with
  tau = 0 it is a pair of relief valves that close at their set pressures.

The laws are CasADi expressions, so the irregular-sea simulator compiles them into its step
together with the model; their parameters are inputs (tuning them rebuilds nothing).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

from wave_actuator_ocp.models.errors import InputError, require_finite

#: Measurements a law may use, in the order of the ``meas`` vector.
MEASUREMENTS = ("p", "p_rate", "zeta", "z_dot")
MAX_PARAMS = 4


@dataclass(frozen=True)
class Parameter:
    """One tunable parameter of a law: name (with unit), default, search range."""

    name: str
    default: float
    lower: float
    upper: float
    doc: str


@dataclass(frozen=True)
class Law:
    """A causal valve law: ``decide(meas, u_prev, prm) -> (u_out, u_in)`` in CasADi."""

    name: str
    doc: str
    parameters: tuple[Parameter, ...] = ()

    def decide(self, meas, u_prev, prm):
        p, rate, zeta = meas[0], meas[1], meas[2]
        if self.name == "paper-rule":
            out = ca.if_else(zeta > 0, 1.0, 0.0)
            return out, 1.0 - out
        if self.name == "check-valve":
            out = ca.if_else(u_prev[0] > 0.5, ca.if_else(p > 0, 1.0, 0.0),
                             ca.if_else(p >= prm[0], 1.0, 0.0))
            inl = ca.if_else(u_prev[1] > 0.5, ca.if_else(p < 0, 1.0, 0.0),
                             ca.if_else(-p >= prm[1], 1.0, 0.0))
            return out, inl
        if self.name == "pressure-lead":
            p_hat = p + prm[2] * rate
            return (ca.if_else(p_hat >= prm[0], 1.0, 0.0), ca.if_else(p_hat <= -prm[1], 1.0, 0.0))
        raise InputError("policy", f"one of {', '.join(LAWS)}", self.name)

    def values(self, given: dict | None = None) -> list[float]:
        """Parameter values (defaults where not given), validated against the ranges."""
        given = dict(given or {})
        names = {p.name for p in self.parameters}
        unknown = set(given) - names
        if unknown:
            raise InputError(f"policy parameter {sorted(unknown)[0]}",
                             f"one of {', '.join(sorted(names)) or '(none)'} for {self.name}")
        out = []
        for p in self.parameters:
            v = require_finite(p.name, given.get(p.name, p.default))
            if not p.lower <= v <= p.upper:
                raise InputError(p.name, f"in [{p.lower:g}, {p.upper:g}]", v)
            out.append(v)
        return out


LAWS: dict[str, Law] = {
    "paper-rule": Law("paper-rule", "outlet open while zeta > 0, inlet while zeta <= 0"),
    "check-valve": Law("check-valve", "check valves with cracking pressures", (
        Parameter("p_out_crack_Pa", 0.0, 0.0, 2.0e4, "outlet cracking pressure, Pa"),
        Parameter("p_in_crack_Pa", 0.0, 0.0, 2.0e4, "inlet cracking (suction) pressure, Pa"),
    )),
    "pressure-lead": Law("pressure-lead", "outlet while p + tau p' >= p_out, inlet while "
                         "p + tau p' <= -p_in", (
        Parameter("p_out_Pa", 0.0, -5.0e3, 2.0e4, "outlet set pressure, Pa"),
        Parameter("p_in_Pa", 0.0, -5.0e3, 2.0e4, "inlet set suction, Pa"),
        Parameter("lead_s", 0.0, -2.0, 2.0, "phase lead tau, s"),
    )),
}
POLICIES = ("schedule",) + tuple(LAWS)


def law(name: str) -> Law:
    """The law called ``name``; InputError for an unknown one."""
    if name not in LAWS:
        raise InputError("policy", f"one of {', '.join(POLICIES)}", name)
    return LAWS[name]


@dataclass(frozen=True)
class Policy:
    """A causal law with its parameter values (what ``policy.json`` holds)."""

    name: str
    values: tuple[float, ...] = field(default=())

    @classmethod
    def make(cls, name: str, params: dict | None = None) -> "Policy":
        return cls(name, tuple(law(name).values(params)))

    @property
    def law(self) -> Law:
        return law(self.name)

    def as_dict(self) -> dict:
        return {"policy": self.name,
                "parameters": {p.name: v for p, v in zip(self.law.parameters, self.values)}}

    def padded(self) -> list[float]:
        return list(self.values) + [0.0] * (MAX_PARAMS - len(self.values))
