"""A causal valve law is one object in one place (docs/architecture.md, "Valve laws").

A toy law written here (an always-open outlet with a pressure-threshold inlet, one parameter)
is registered with :func:`register_law` and from then on is a ``--policy`` choice, runs in the
compiled irregular-sea simulator, is tuned within its parameter's range and round-trips through
``policy.json`` -- with no other file changed. No module switches on a law's name.
"""
from __future__ import annotations

import argparse
import ast
import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from wave_actuator_ocp.models import PAPER_CASES, InputError
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.simulation.irregular import simulate_irregular
from wave_actuator_ocp.simulation.irregular_io import read_policy_file, write_json
from wave_actuator_ocp.simulation.laws import (LAWS, POLICIES, Openings, Parameter, Policy,
                                               ValveLaw, law, register_law)

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_DIRS = ("wave_ocp", "models", "simulation", "ocp", "studies")
TOY = "open-outlet"


# --------------------------------------------------------------------------- the toy law
class OpenOutletThresholdInlet(ValveLaw):
    """The outlet always open; the inlet open while the suction -p reaches ``p_in_Pa``."""

    name = TOY
    doc = "outlet always open, inlet while -p >= p_in_Pa"
    parameters = (Parameter("p_in_Pa", "Pa", 0.0, 0.0, 2.0e4, "inlet opening suction"),)

    def decide(self, m, u_prev, prm):
        return Openings(1.0, ca.if_else(-m.p >= prm["p_in_Pa"], 1.0, 0.0))


@pytest.fixture
def toy():
    """The toy law registered for one test (and removed again: LAWS is process-wide)."""
    lw = register_law(OpenOutletThresholdInlet())
    try:
        yield lw
    finally:
        LAWS.pop(TOY, None)


def _sea() -> SpectralSea:
    return SpectralSea("jonswap", 1.0, 4.0, seed=3, duration_s=30.0, components_n=20)


def _run(policy: Policy, duration: float = 20.0):
    return simulate_irregular(PAPER_CASES[2].paper_boat, _sea(), policy, speed=0.8,
                              duration=duration, ramp_s=4.0, pilot_s=4.0, dt=0.05)


# --------------------------------------------------------------------------- one place
def test_a_registered_law_is_a_policy_everywhere(toy):
    """Registered, the toy is a --policy choice (the CLI's help, the live POLICIES), a law of
    the registry with its defaults and its validated range."""
    from wave_actuator_ocp.cli import build_parser
    assert law(TOY) is toy and TOY in POLICIES and TOY in list(POLICIES)
    assert Policy.make(TOY).values == (0.0,)
    with pytest.raises(InputError, match=r"p_in_Pa: must be in \[0, 20000\] Pa"):
        Policy.make(TOY, {"p_in_Pa": -1.0})
    with pytest.raises(InputError, match="policy parameter lead_s"):
        Policy.make(TOY, {"lead_s": 0.1})
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for command in ("simulate", "optimize"):
        helps = [a.help for a in sub.choices[command]._actions if "--policy" in a.option_strings]
        assert helps and TOY in helps[0], command


def test_the_toy_law_runs_in_the_compiled_simulator(toy):
    """A short coarse irregular run decides with the toy's rule: the outlet never closes; the
    inlet opens at zero suction threshold and never at the top of the range (20 kPa is far
    above the suction this sea reaches); the energy audit closes (1e-9, as for every law)."""
    low = _run(Policy.make(TOY))
    high = _run(Policy.make(TOY, {"p_in_Pa": 2.0e4}), duration=8.0)
    for r in (low, high):
        assert np.all(r.outputs["u_out"] > 0.5)
        assert abs(r.summary["energy_audit"]["balance_error_rel"]) < 1e-9
        assert r.summary["chunks_not_converged"] == 0
    assert np.any(low.outputs["u_in"] > 0.5)
    assert np.all(high.outputs["u_in"] < 0.5)
    assert low.summary["policy"] == {"policy": TOY, "parameters": {"p_in_Pa": 0.0}}


def test_the_toy_law_round_trips_through_policy_json(toy, tmp_path):
    """policy.json written from the toy's policy reads back as the same policy; a value out of
    the toy's range, or a parameter it does not have, is refused naming the file and key."""
    pol = Policy.make(TOY, {"p_in_Pa": 750.0})
    path = tmp_path / "policy.json"
    write_json(path, pol.as_dict())
    back = read_policy_file(path)
    assert back == pol  # JSON writes a float's repr, which reads back as the same float
    for bad, field in (({"p_in_Pa": 3.0e4}, "policy.json parameters.p_in_Pa"),
                       ({"lead_s": 0.1}, "policy.json parameters.lead_s")):
        path.write_text(json.dumps({"policy": TOY, "parameters": bad}))
        with pytest.raises(InputError) as err:
            read_policy_file(path)
        assert err.value.field == field
    path.write_text(json.dumps({"policy": "no-such-law"}))
    with pytest.raises(InputError, match=TOY):  # the allowed names come from the registry
        read_policy_file(path)


def test_tuning_reads_the_search_range_from_the_law(toy):
    """The tuner scales the toy's one parameter to its range: every point it tries is in it."""
    from wave_actuator_ocp.simulation.tuning import tune_policy
    res = tune_policy(PAPER_CASES[2].paper_boat, _sea(), TOY, count=1, duration_s=6.0,
                      max_evals=3, speed=0.8, ramp_s=2.0, pilot_s=2.0, dt=0.05)
    assert res.policy.name == TOY and res.evaluations >= 2
    assert all(0.0 <= x[0] <= 2.0e4 for x, _ in res.history)


def test_registry_refuses_what_would_break_it():
    """A taken name, one that is not lower-case words joined by '-', 'schedule', a law whose
    parameters repeat, and a parameter whose default is outside its range are refused."""
    class Twice(OpenOutletThresholdInlet):
        parameters = OpenOutletThresholdInlet.parameters * 2

    for name in ("check-valve", "Check Valve", "schedule", ""):
        lw = OpenOutletThresholdInlet()
        lw.name = name
        with pytest.raises(ValueError, match="valve law"):
            register_law(lw)
    with pytest.raises(ValueError, match="repeat"):
        register_law(Twice())
    with pytest.raises(TypeError):
        register_law("check-valve")
    with pytest.raises(ValueError, match="lower <= default <= upper"):
        Parameter("x_Pa", "Pa", 5.0, 0.0, 1.0, "out of range")
    assert TOY not in LAWS and TOY not in POLICIES


# --------------------------------------------------------------------------- no if-chain
def _law_literals(node: ast.AST) -> list[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value] if node.value in LAWS else []
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [v for e in node.elts for v in _law_literals(e)]
    return []


def test_no_module_switches_on_a_law_name():
    """No comparison (``name == "check-valve"``, ``self.name in (...)``), match case or dict
    keyed by a registered law's name in the package: a law's behaviour is its own object."""
    found = []
    for folder in PACKAGE_DIRS:
        for f in sorted((ROOT / folder).glob("*.py")):
            for node in ast.walk(ast.parse(f.read_text("utf-8"))):
                hits: list[str] = []
                if isinstance(node, ast.Compare) and any(
                        isinstance(op, (ast.Eq, ast.NotEq, ast.In, ast.NotIn))
                        for op in node.ops):
                    hits = [v for x in (node.left, *node.comparators) for v in _law_literals(x)]
                elif isinstance(node, ast.MatchValue):
                    hits = _law_literals(node.value)
                elif isinstance(node, ast.Dict):
                    hits = [v for k in node.keys if k is not None for v in _law_literals(k)]
                found += [f"{f.relative_to(ROOT)}:{node.lineno}: {v}" for v in hits]
    assert found == [], found
    assert set(LAWS) >= {"paper-rule", "check-valve", "pressure-lead"}  # the scan has names


def test_the_docs_list_every_shipped_law_and_parameter():
    """docs/model.md section 14 names each registered law and each of its parameters; the
    architecture page names the one place to change and this test."""
    model = (ROOT / "docs" / "model.md").read_text("utf-8")
    section = model.split("## 14.", 1)[1].split("\n## ", 1)[0]
    for name, lw in LAWS.items():
        assert f"`{name}`" in section, name
        for p in lw.parameters:
            assert p.name in section, (name, p.name)
    arch = (ROOT / "docs" / "architecture.md").read_text("utf-8")
    for needle in ("register_law", "simulation/laws.py", "tests/test_valve_law_protocol.py",
                   "simulation/valves.py", "valve_closure"):
        assert needle in arch, needle
