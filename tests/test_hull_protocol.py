"""A hull is an interface, not a type test: the hull protocol (models/hull.py), its registry,
and a new hull model added in this file alone -- simulated, optimised and read back from
schedule.json without a change to the package."""
from __future__ import annotations

import ast
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.models import Hull
from wave_actuator_ocp.models import hull as hull_module
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import (HULL_PROTOCOL, HullModel, bem_hull, check_resolved,
                                           heave_transfer, hull_for, hull_from_hydrodynamics,
                                           hull_from_record, hull_kinds, hydrodynamics_record,
                                           register_hull)
from wave_actuator_ocp.ocp.schedule_io import read_schedule, schedule_json, write_schedule

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_FOLDERS = ("wave_ocp", "models", "simulation", "ocp", "studies")


@dataclass(frozen=True)
class ToyHull(Hull):
    """A hull model of its own: constant coefficients (not the paper's: a lighter, more
    heavily damped hull) whose hydrodynamics are only trusted up to 6 rad/s."""

    kind: ClassVar[str] = "toy"
    mass: float = 3000.0
    added_mass: float = 450.0
    damping: float = 4000.0
    stiffness: float = 120000.0
    length: float = 6.0
    beam: float = 2.0
    draft: float = 0.45
    plate_force: str = "pressure"

    def resolved_omega_max(self) -> float:
        return 6.0


@pytest.fixture
def toy(monkeypatch):
    """``toy`` registered for one test (the registry is restored afterwards)."""
    monkeypatch.setattr(hull_module, "_HULLS", dict(hull_module._HULLS))
    register_hull("toy", ToyHull)
    return ToyHull()


def _isinstance_on_a_hull(path: Path) -> list[str]:
    """``isinstance(...)`` / ``issubclass(...)`` calls of ``path`` with ``Hull`` in their
    arguments, as ``file:line``."""
    text = path.read_text(encoding="utf-8")
    if "Hull" not in text or ("isinstance" not in text and "issubclass" not in text):
        return []
    tree = ast.parse(text)
    return [f"{path.relative_to(ROOT)}:{node.lineno}" for node in ast.walk(tree)
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id in ("isinstance", "issubclass")
            and any("Hull" in ast.unparse(a) for a in node.args)]


def test_no_type_test_on_a_hull_outside_the_hull_module():
    files = [f for d in PACKAGE_FOLDERS for f in sorted((ROOT / d).glob("*.py"))]
    assert len(files) > 50  # the package's sources were found
    found = [hit for f in files if f != ROOT / "models" / "hull.py"
             for hit in _isinstance_on_a_hull(f)]
    assert found == []


def test_the_built_in_hulls_implement_the_protocol():
    assert {"radiation", "excitation", "heave_acceleration", "plate_pressure", "record",
            "from_record", "resolved_omega_max", "kind"} <= set(HULL_PROTOCOL)
    for hull in (Hull(), bem_hull("box")):
        assert isinstance(hull, HullModel)
        assert all(hasattr(type(hull), m) for m in HULL_PROTOCOL)
    assert hull_kinds() == ("bem", "paper")
    assert Hull().resolved_omega_max() is None
    assert Hull().record() == {"kind": "paper", **asdict(Hull())}
    assert bem_hull("box").record()["kind"] == "bem"


def test_the_registry_refuses_what_is_not_a_hull_model(toy):
    class NotAHull:
        kind = "nothing"

    with pytest.raises(TypeError, match="radiation"):
        register_hull("nothing", NotAHull)
    with pytest.raises(ValueError, match="toy"):
        register_hull("other", ToyHull)  # its kind says toy
    @dataclass(frozen=True)
    class PaperCopy(Hull):  # of kind paper, but not the paper's class
        pass

    with pytest.raises(ValueError, match="already"):
        register_hull("paper", PaperCopy)
    register_hull("toy", ToyHull)  # the same class again: a no-op
    assert hull_kinds() == ("bem", "paper", "toy")


def test_records_without_a_kind_are_read_as_before():
    """Files written before records had a ``kind``: ``bem`` when they name a database."""
    paper = Hull(plate_force="pressure")
    assert hull_from_record(asdict(paper)) == paper
    box = bem_hull("box")
    assert hull_from_record(asdict(box)) == box
    assert hull_from_record(box.record()) == box
    with pytest.raises(InputError) as err:
        hull_from_record({**Hull().record(), "kind": "toy"})  # not registered here
    assert err.value.field == "hull.kind" and "bem, paper" in err.value.allowed


def test_a_new_hull_model_is_chosen_and_read_back_by_its_kind(toy):
    assert hull_for("toy", "hull") == replace(toy, plate_force="hull")
    assert hull_for("toy", "pressure", base=Hull()) == toy  # a paper base is not a toy
    rec = hydrodynamics_record(toy)
    assert rec == {"hydrodynamics": "toy", "plate_force": "pressure", "hull": "toy",
                   "hull_database_sha256": ""}
    assert hull_from_hydrodynamics(rec) == toy
    assert hull_from_record(toy.record()) == toy
    with pytest.raises(InputError) as err:
        hull_from_hydrodynamics({**rec, "hull": "default"})
    assert err.value.field == "hydrodynamics.hull"
    # its resolved range is its own, and the check names it
    short = wao.RegularWave(0.1, 1.2, 180.0)  # omega = 7.5 rad/s > 6
    with pytest.raises(InputError, match="'toy'"):
        check_resolved(toy, short, [0.0])


def test_a_new_hull_model_is_simulated_with_its_own_coefficients(toy):
    """Heave of the consistent simulator at a held speed against the toy's closed-form RAO
    H = (c - a w^2 + i b w) / (c - (m + a) w^2 + i b w): the sampled peaks lie within
    (omega_e dt)^2 / 8 ~ 2e-4 of the true amplitude (dt = 0.02 s), hence rel 1e-3."""
    case = wao.paper_case(2)
    boat = replace(case.boat.quasi_steady(), hull=toy)
    sim = wao.simulate(case.sea, boat, duration_s=10.0, speed_m_s=0.5, hold_speed=True)
    assert sim.summary["hydrodynamics"] == "toy" and sim.summary["hull"] == "toy"
    we = case.sea.encounter_frequency(0.5)
    m, a, b, c = toy.mass, toy.added_mass, toy.damping, toy.stiffness
    h = (c - a * we**2 + 1j * b * we) / (c - (m + a) * we**2 + 1j * b * we)
    assert heave_transfer(toy, we) == pytest.approx(h, rel=1e-12)  # rounding only
    z, t = sim.outputs["z"], sim.t
    last = t > t[-1] - 2.0 * math.pi / we
    amplitude = 0.5 * float(np.ptp(z[last]))
    want = abs(h) * case.sea.height_m / 2.0
    assert amplitude == pytest.approx(want, rel=1e-3)
    paper = abs(heave_transfer(Hull(), we)) * case.sea.height_m / 2.0
    assert abs(paper - want) > 0.01 * want  # the paper's constants would not pass


def test_a_new_hull_model_round_trips_through_schedule_json(toy, tmp_path):
    """An optimisation on the toy hull (20 intervals, fixed speed: < 2 s) written as a
    schedule pair and read back: the same hull, by its recorded kind."""
    case = wao.paper_case(2)
    boat = replace(case.boat.quasi_steady(), hull=replace(toy, plate_force="hull"))
    res = wao.optimize(case.sea, boat, intervals=20, objective="thrust", speed=0.5)
    assert res.status == "Solve_Succeeded"
    data = schedule_json(res)
    assert data["hull"]["kind"] == "toy" and data["parameters"]["hydrodynamics"] == "toy"
    write_schedule(tmp_path, res.schedule, data)
    pair = read_schedule(tmp_path)
    assert type(pair.boat.hull) is ToyHull and pair.boat.hull == boat.hull


def test_a_boat_takes_any_hull_model_not_only_the_papers_class() -> None:
    """Boat checks its hull by the protocol's members, not by class: a hull model that does
    not derive from the paper's Hull is accepted, something without the members is refused."""
    from wave_actuator_ocp.models import Boat, InputError

    class Wrapped:  # delegates to the paper hull, derives from nothing
        def __init__(self) -> None:
            self._inner = Hull()

        def __getattr__(self, name):
            return getattr(self._inner, name)

    boat = Boat(hull=Wrapped())
    assert boat.hull.kind == "paper"
    with pytest.raises(InputError, match="boat.hull"):
        Boat(hull=object())
