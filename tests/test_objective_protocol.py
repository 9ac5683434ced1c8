"""An objective of the OCP is one object in one place (docs/architecture.md, "A new objective").

A toy objective written here (the mean thrust less a charge of 1e-3 N per W of plate power, at
a fixed speed, with no convex bound) is registered with :func:`register_objective` and from
then on is a choice of OcpConfig, of the study files and of the CLI, solves, and the sweep's
bound step reports that it has no bound instead of quietly using another objective's. No
module compares an objective's name with a literal.
"""
from __future__ import annotations

import argparse
import ast
import dataclasses
import math
from pathlib import Path

import pytest

from wave_actuator_ocp.models import SeaState
from wave_actuator_ocp.ocp.config import OBJECTIVES as CONFIG_OBJECTIVES, OcpConfig
from wave_actuator_ocp.ocp.objectives import (BOUND_KINDS, OBJECTIVE_NAMES, OBJECTIVES,
                                              Objective, get_objective, register_objective)
from wave_actuator_ocp.ocp.result import OptimizationResult

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_DIRS = ("wave_ocp", "models", "simulation", "ocp", "studies")
TOY = "thrust_less_power"
CHARGE_N_PER_W = 1e-3  #: the toy's charge on the plate power, N/W
SPEED_M_S = 0.5  #: the toy study's fixed speed (Case 2 makes thrust there), m/s


def _toy() -> Objective:
    return Objective(
        TOY, "N", "mean thrust less 1e-3 N/W x plate power at the fixed speed",
        consistent=lambda f: f["mean_thrust"] - CHARGE_N_PER_W * f["plate_power"],
        paper=None, consistent_scale=10.0, paper_scale=None)  # fixed speed, no bound


@pytest.fixture
def toy():
    """The toy registered for one test (and removed again: OBJECTIVES is process-wide)."""
    obj = register_objective(_toy())
    try:
        yield obj
    finally:
        OBJECTIVES.pop(TOY, None)


def _study(objective: str):
    """Case 2 at 20 intervals, the paper's hydrodynamics, the quasi-steady tank (a tank the
    convex bound applies to, so that only the objective decides whether there is one)."""
    from wave_actuator_ocp.studies.study import parse_study
    return parse_study({
        "study": {"objective": objective, "speed_m_s": SPEED_M_S, "hydrodynamics": "paper",
                  "plate_force": "hull"},
        "ocp": {"intervals": 20},
        "tank": {"nozzle_length_m": 0.0, "inlet_length_m": 0.0, "plate_mass_kg": 0.0,
                 "tank_water_inertia": False, "spring_neutral_m": 0.0},
        "sea_states": [{"case": 2}]})


# --------------------------------------------------------------------------- one place
def test_a_registered_objective_is_a_choice_everywhere(toy):
    """Registered, the toy is in the live name lists, a valid OcpConfig objective (with the
    registry's names in the error otherwise), a study objective and a CLI --objective."""
    from wave_actuator_ocp.cli import build_parser
    from wave_actuator_ocp.models.errors import InputError
    assert get_objective(TOY) is toy and TOY in OBJECTIVE_NAMES and TOY in CONFIG_OBJECTIVES
    assert OcpConfig(objective=TOY, speed=SPEED_M_S).objective == TOY
    assert _study(TOY).config.objective == TOY
    with pytest.raises(InputError, match=TOY):
        OcpConfig(objective="no_such_objective")
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    helps = [a.help for a in sub.choices["optimize"]._actions
             if "--objective" in a.option_strings]
    assert helps and TOY in helps[0]


def test_the_toy_solves_and_the_sweep_reports_no_bound(toy, tmp_path):
    """The sweep's worker solves Case 2 with the toy (20 intervals) and verifies it; its value
    is the toy's expression of the result's mean thrust and plate power; the bound step leaves
    every bound column empty and says why. With the thrust objective the same boat and sea do
    get a bound (so the empty columns are the toy's doing), and that bound on the mean thrust
    holds for the toy's optimum too (any valve timing's mean thrust is below it)."""
    from wave_actuator_ocp.studies.solver import _bound, boat_for, solve_one
    from wave_actuator_ocp.studies.tasks import Task
    study = _study(TOY)
    point = study.sea_points[0]
    row = solve_one(Task(point, study)).row
    assert row["status"] == "optimal" and row["verified"], row.get("message")
    assert row["fixed_speed_m_s"] == pytest.approx(SPEED_M_S, rel=1e-12)
    assert row["mean_thrust_N"] > 1.0  # the toy's optimum pumps (not all valves shut)
    for col in ("upper_bound_speed_m_s", "upper_bound_branch_speed_m_s",
                "upper_bound_thrust_N", "bound_stroke_use"):
        assert math.isnan(row[col]), col
    assert math.isnan(row.get("gap_pct", math.nan))
    assert f"no convex upper bound for the objective {TOY}" in row["message"]
    from wave_actuator_ocp.studies.matrix import write_matrix
    from wave_actuator_ocp.studies.report import write_report
    from wave_actuator_ocp.studies.tasks import base_row
    write_matrix(tmp_path / "matrix.csv", [{**base_row(point), **row}])
    report = write_report(tmp_path, study).read_text("utf-8")
    assert f"No upper bound is reported: no convex upper bound for the objective {TOY}" \
        in report

    thrust = _study("thrust")
    sea = SeaState(point.height_m, point.frequency_hz, point.heading_deg)
    control = _bound(boat_for(point, thrust), sea, thrust, SPEED_M_S)
    assert math.isfinite(control["upper_bound_thrust_N"])
    # the LP bounds the continuous relaxation; the collocated optimum may sit above it by
    # the discretisation error only (~1e-6 relative at 20 intervals is far inside 1e-3)
    assert row["mean_thrust_N"] <= control["upper_bound_thrust_N"] * (1 + 1e-3)


def test_the_toy_value_is_its_expression(toy):
    """Through the Python API the toy's reported value is thrust - 1e-3 N/W x power of the
    same evaluation (rounding only: 1e-9 relative), and its summary uses its description."""
    import wave_actuator_ocp as wao
    case = wao.paper_case(2)
    res = wao.optimize(case, case.paper_boat, intervals=20, objective=TOY,
                       speed=SPEED_M_S)
    assert res.success, res.status
    expected = res.mean_thrust_N - CHARGE_N_PER_W * res.absorbed_power_W
    assert res.bangbang_objective == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert res.objective_summary().startswith(toy.description + " (at the fixed U = 0.5 m/s)")


def test_the_bound_comes_from_the_objective():
    """Every shipped objective names a bound studies/bound.py computes, for its kind of speed,
    compared with a field an OptimizationResult has; the toy gets None, not another's."""
    from wave_actuator_ocp.studies.bound import BOUNDS, bound_for, no_bound_note
    assert {k: b.at_fixed_speed for k, b in BOUNDS.items()} == dict(BOUND_KINDS)
    fields = {f.name for f in dataclasses.fields(OptimizationResult)}
    assert set(OBJECTIVES) >= {"speed", "thrust", "power"}
    for obj in OBJECTIVES.values():
        bound = bound_for(obj)
        assert bound is not None and bound.at_fixed_speed == obj.fixed_speed, obj.name
        assert obj.bounded in fields and no_bound_note(obj) == ""
    assert bound_for(_toy()) is None and TOY in no_bound_note(_toy())
    assert [bound_for(OBJECTIVES[n]).name for n in ("speed", "thrust", "power")] == \
        ["cruise_speed", "mean_thrust", "plate_power"]


def test_registry_refuses_what_would_break_it():
    """A taken or malformed name, no expression, a scale that is not > 0, a bound that does
    not exist or is for the other kind of speed, a bound without its result field."""
    bad = [dataclasses.replace(_toy(), name="thrust"),
           dataclasses.replace(_toy(), name="Thrust Less"),
           dataclasses.replace(_toy(), consistent=None),
           dataclasses.replace(_toy(), consistent_scale=0.0),
           dataclasses.replace(_toy(), bound="jet_power", bounded="mean_thrust_N"),
           dataclasses.replace(_toy(), bound="cruise_speed", bounded="cruise_speed_m_s"),
           dataclasses.replace(_toy(), bound="mean_thrust")]
    for obj in bad:
        with pytest.raises(ValueError, match="objective"):
            register_objective(obj)
    with pytest.raises(TypeError):
        register_objective("thrust")
    assert TOY not in OBJECTIVES and TOY not in OBJECTIVE_NAMES


# --------------------------------------------------------------------------- no if-chain
def _mentions_objective(node: ast.AST) -> bool:
    return "objective" in ast.unparse(node).lower()


def _literal(node: ast.AST) -> bool:
    if isinstance(node, ast.Constant):
        return isinstance(node.value, str)
    return isinstance(node, (ast.Tuple, ast.List, ast.Set)) and bool(node.elts) and \
        all(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts)


def _comparisons(tree: ast.AST) -> list[ast.AST]:
    """``objective == "..."``, ``cfg.objective in ("...", ...)``, ``match objective: case
    "..."``: an operand that mentions an objective compared with string literals."""
    hits: list[ast.AST] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare) and any(
                isinstance(op, (ast.Eq, ast.NotEq, ast.In, ast.NotIn)) for op in node.ops):
            sides = [node.left, *node.comparators]
            if any(_literal(s) for s in sides) and any(
                    _mentions_objective(s) for s in sides if not _literal(s)):
                hits.append(node)
        elif isinstance(node, ast.Match) and _mentions_objective(node.subject):
            hits += [c.pattern for c in node.cases if isinstance(c.pattern, ast.MatchValue)]
    return hits


def test_the_scan_finds_a_comparison():
    """The scanner below sees the forms it looks for (else its empty result proves nothing)."""
    src = ('if cfg.objective == "speed": pass\nif "power" != objective: pass\n'
           'if args.objective in ("thrust", "power"): pass\n'
           'match study.objective:\n    case "speed": pass\n'
           'if k not in ("t", "speed"): pass\n')
    assert len(_comparisons(ast.parse(src))) == 4


def test_no_module_compares_an_objective_name():
    """Outside ocp/objectives.py no comparison of an objective with a name literal: what
    differs between objectives is the objective's own (``fixed_speed``, ``bound``, ...)."""
    found = []
    for folder in PACKAGE_DIRS:
        for f in sorted((ROOT / folder).glob("*.py")):
            if f.relative_to(ROOT).as_posix() == "ocp/objectives.py":
                continue
            tree = ast.parse(f.read_text("utf-8"))
            found += [f"{f.relative_to(ROOT)}:{n.lineno}: {ast.unparse(n)}"
                      for n in _comparisons(tree)]
    assert found == [], found


def test_the_architecture_page_names_the_one_place():
    arch = (ROOT / "docs" / "architecture.md").read_text("utf-8")
    section = arch.split("## A new objective", 1)[1].split("\n## ", 1)[0]
    for needle in ("register_objective", "ocp/objectives.py", "tests/test_objective_protocol.py",
                   "studies/bound.py", "fixed_speed", "bound"):
        assert needle in section, needle
