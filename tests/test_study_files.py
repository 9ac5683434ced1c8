"""Study definitions: the shipped files load, and bad files are rejected naming the key."""
from __future__ import annotations

import pytest

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies.study import load_study, parse_study, study_from_grid

BASE = {"study": {"name": "t"}, "sea_states": [{"height_m": 1.0, "frequency_hz": 0.3}]}


def _with(section: str, **kv) -> dict:
    doc = {k: (dict(v) if isinstance(v, dict) else list(v)) for k, v in BASE.items()}
    doc.setdefault(section, {}).update(kv)
    return doc


def test_paper_cases_file() -> None:
    s = load_study("paper_cases")
    assert [p.key for p in s.sea_points] == ["case1", "case2", "case3", "case4"]
    c4 = s.sea_points[3]
    assert (c4.height_m, c4.frequency_hz, c4.damping, c4.stiffness) == (1.25, 0.2, 25.0, 40.0)
    assert not any(p.breaking for p in s.sea_points)


def test_regular_grid_file() -> None:
    s = load_study("studies/regular_grid.toml")
    hs = sorted({p.height_m for p in s.sea_points})
    fs = sorted({p.frequency_hz for p in s.sea_points})
    assert hs[0] == 0.25 and hs[-1] == 2.5 and fs[0] == 0.15 and fs[-1] == 0.5
    assert len(s.sea_points) == len(hs) * len(fs)
    broken = [p for p in s.sea_points if p.breaking]
    assert broken and all(p.height_m / p.wavelength_m >= 0.1412 for p in broken)
    assert ("H2.500_f0.500" in {p.key for p in broken}) and not s.sea_points[0].breaking


@pytest.mark.parametrize("doc, key", [
    ({**BASE, "extra": {}}, "extra"),
    (_with("study", colour="red"), "study.colour"),
    (_with("ocp", intervalls=50), "ocp.intervalls"),
    (_with("ocp", intervals=3), "ocp.intervals"),
    (_with("ocp", intervals=51), "ocp.intervals"),
    (_with("ocp", degree=0), "ocp.degree"),
    (_with("ocp", c_t_bounds_N_m=[10.0, 1.0]), "ocp.c_t_bounds_N_m"),
    (_with("ocp", c_t_bounds_N_m=[-1.0, 1.0]), "ocp.c_t_bounds_N_m[0]"),
    (_with("ocp", nozzle_radius_bounds_m=[0.0, 0.2]), "ocp.nozzle_radius_bounds_m[0]"),
    (_with("ocp", optimize_nozzle="yes"), "ocp.optimize_nozzle"),
    (_with("study", model="exact"), "study.model"),
    (_with("study", objective="fun"), "study.objective"),
    (_with("verify", tolerance=0.0), "verify.tolerance"),
    (_with("tank", nozzle_radius_m=2.0), "tank.nozzle_radius_m"),
    ({"sea_states": [{"height_m": -1.0, "frequency_hz": 0.3}]}, "sea_states[0].height_m"),
    ({"sea_states": [{"height_m": 1.0}]}, "sea_states[0].frequency_hz"),
    ({"sea_states": [{"case": 5}]}, "sea_states[0].case"),
    ({"sea_states": [{"case": 1, "height_m": 1.0}]}, "sea_states[0].height_m"),
    ({"sea_states": [{"height_m": 1.0, "frequency_hz": 0.3, "wind": 3}]}, "sea_states[0].wind"),
    ({"grid": {"heights_m": [1.0]}}, "grid.frequencies_hz"),
    ({"grid": {"heights_m": {"start": 1.0, "stop": 2.0}, "frequencies_hz": [0.2]}},
     "grid.heights_m.num"),
    ({"grid": {"heights_m": [1.0, 1.0], "frequencies_hz": [0.2]}}, "grid.heights_m"),
    ({"grid": {"heights_m": [1.0], "frequencies_hz": [9.0]}}, "grid.frequencies_hz[0]"),
    ({"study": {"name": "x"}}, "sea_states"),
])
def test_bad_study_names_key(doc: dict, key: str) -> None:
    with pytest.raises(InputError) as ei:
        parse_study(doc)
    assert ei.value.field == key


def test_bad_toml_and_missing_file(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\nname = 1")
    with pytest.raises(InputError, match="valid TOML"):
        load_study(bad)
    with pytest.raises(InputError, match="existing TOML"):
        load_study(tmp_path / "nope.toml")


def test_grid_from_cli_and_fingerprint() -> None:
    a = study_from_grid([1.0, 2.0], [0.2, 0.3])
    b = study_from_grid([1.0, 2.0], [0.2, 0.3], intervals=50)
    assert len(a.sea_points) == 4 and a.fingerprint() != b.fingerprint()
    with pytest.raises(InputError) as ei:
        study_from_grid([1.0], [0.2], intervals=7)
    assert ei.value.field == "ocp.intervals"
    with pytest.raises(InputError):
        study_from_grid([0.0], [0.2])


def test_tank_model_key() -> None:
    """[tank] model: ``whole`` (the default, every hydraulic effect) or ``quasi-steady``
    (QUASI_STEADY under the hydraulic keys given); the paper variant takes the quasi-steady
    tank only (its default, ``whole`` refused); a bad value names the key."""
    from wave_actuator_ocp.models import Tank
    from wave_actuator_ocp.models.parameters import QUASI_STEADY
    from wave_actuator_ocp.studies.solver import boat_for
    whole = parse_study(BASE)
    assert whole.tank == "whole" and whole.tank_changes() == {}
    assert boat_for(whole.sea_points[0], whole).tank.inertial
    qs = parse_study(_with("tank", model="quasi-steady"))
    assert qs.tank == "quasi-steady" and qs.tank_changes() == QUASI_STEADY
    tank = boat_for(qs.sea_points[0], qs).tank
    assert not tank.inertial and not tank.tank_water_inertia and tank.plate_mass_kg == 0.0
    # the resolved tank is the setting: the same tank spelt out is the same study
    spelt = parse_study(_with("tank", **QUASI_STEADY))
    assert spelt.fingerprint() == qs.fingerprint() != whole.fingerprint()
    # the individual keys go over the model's (a nozzle column brings its inlet nozzle)
    over = parse_study(_with("tank", model="quasi-steady", nozzle_length_m=0.585))
    t = Tank(**over.tank_changes())
    assert t.inertial and t.inlet_column_length == 0.585 and t.plate_mass_kg == 0.0
    paper = parse_study(_with("study", model="paper"))
    assert paper.tank == "quasi-steady" and not boat_for(paper.sea_points[0],
                                                          paper).tank.inertial
    for doc, key in ((_with("tank", model="columns"), "tank.model"),
                     ({**_with("tank", model="whole"), "study": {"name": "t", "model": "paper"}},
                      "tank.model"),
                     (_with("tank", model=3), "tank.model")):
        with pytest.raises(InputError) as ei:
            parse_study(doc)
        assert ei.value.field == key


def test_the_starts_key() -> None:
    assert parse_study(BASE).config.starts == "auto"
    s = parse_study(_with("ocp", starts="all"))
    assert s.config.starts == "all" and s.settings()["starts"] == "all"
    assert "starts" not in parse_study(BASE).settings()  # other studies' fingerprints kept
    with pytest.raises(InputError, match="ocp.starts"):
        parse_study(_with("ocp", starts="both"))
