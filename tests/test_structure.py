"""Where a change goes stays obvious: no import cycles between modules, one list of objectives
and of collocation schemes, one validation path for the OCP settings."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.ocp.collocation import SCHEMES
from wave_actuator_ocp.ocp.config import OBJECTIVES, OcpConfig
from wave_actuator_ocp.ocp.objectives import OBJECTIVES as OBJECTS, objectives_for
from wave_actuator_ocp.studies.study import parse_study

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = {"wave_ocp": "wave_actuator_ocp", "models": "wave_actuator_ocp.models",
            "ocp": "wave_actuator_ocp.ocp", "simulation": "wave_actuator_ocp.simulation",
            "studies": "wave_actuator_ocp.studies"}
#: Known and deliberate: the paper simulator calibrates its drag area on first use (a lazy
#: import inside simulate_paper), and the calibration runs the simulator; the default boat's
#: hull is the BEM hull of models.hull (a lazy import inside Boat's default factory,
#: models.parameters.default_hull), whose classes derive from models.parameters.Hull.
ALLOWED_CYCLES = [{"wave_actuator_ocp.simulation.paper",
                   "wave_actuator_ocp.simulation.paper_calibration"},
                  {"wave_actuator_ocp.models.parameters", "wave_actuator_ocp.models.hull"}]


def _import_graph() -> dict[str, set[str]]:
    mods = {}
    for folder, pkg in PACKAGES.items():
        for f in (ROOT / folder).glob("*.py"):
            mods[pkg if f.stem == "__init__" else f"{pkg}.{f.stem}"] = f
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, f in mods.items():
        base_pkg = m if f.stem == "__init__" else m.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):  # lazy imports too
            if isinstance(node, ast.ImportFrom):
                base = base_pkg
                for _ in range(max(node.level - 1, 0)):
                    base = base.rsplit(".", 1)[0]
                tgt = (f"{base}.{node.module}" if node.module else base) if node.level \
                    else (node.module or "")
                names = [tgt] + [f"{tgt}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            graph[m] |= {n for n in names if n in mods and n != m}
    packages = set(PACKAGES.values())  # package __init__ files only re-export
    return {m: t - packages for m, t in graph.items() if m not in packages}


def _cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles() -> None:
    graph = _import_graph()
    assert "wave_actuator_ocp.ocp.paper_ocp" in graph["wave_actuator_ocp.ocp.optimize"]
    assert [c for c in _cycles(graph) if c not in ALLOWED_CYCLES] == []


def test_one_list_of_objectives_and_schemes() -> None:
    assert OBJECTIVES == tuple(OBJECTS) == ("speed", "thrust", "power")
    assert objectives_for("paper") == ("speed", "thrust")
    with pytest.raises(InputError):
        OBJECTS["power"].scale("paper")
    for o in OBJECTS.values():
        assert o.units and o.consistent_scale > 0
    assert SCHEMES == ("radau", "legendre")


def test_study_and_config_share_one_validation() -> None:
    with pytest.raises(InputError) as cfg:
        OcpConfig(c_t_bounds=(0.0, 2e9))
    with pytest.raises(InputError) as toml:
        parse_study({"ocp": {"c_t_bounds_N_m": [0.0, 2e9]}, "sea_states": [{"case": 2}]})
    assert cfg.value.field == "c_t_bounds[1]" and toml.value.field == "ocp.c_t_bounds_N_m[1]"
    assert cfg.value.allowed == toml.value.allowed
    study = parse_study({"ocp": {"intervals": 40, "collocation": "legendre"},
                         "study": {"objective": "thrust", "speed_m_s": 1.5},
                         "sea_states": [{"case": 2}]})
    assert study.config == OcpConfig(objective="thrust", speed=1.5, intervals=40,
                                     scheme="legendre")
