"""The whole tank's starts: the check-valve seed, its polish, the relaxed start, warm starts."""
from __future__ import annotations

import math

import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.models import regular_wave
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.seed import CHECK_VALVES, check_valve_seed
from wave_actuator_ocp.simulation.consistent import cruise_speed

INTERVALS = 40


@pytest.fixture(scope="module")
def case2():
    case = wao.paper_case(2)
    return case, wao.case_boat(case).with_water_columns()


@pytest.fixture(scope="module")
def seed2(case2):
    case, boat = case2
    return check_valve_seed(boat, regular_wave(case.sea), OcpConfig().c_t_bounds)


@pytest.fixture(scope="module")
def result2(case2):
    case, boat = case2
    return wao.optimize(case, boat, intervals=INTERVALS, starts="seed")


def test_seed_spring_is_a_local_maximum_of_the_check_valve_cruise_speed(case2, seed2):
    """The seed's spring beats its neighbours a factor 1.5 either side (the search's
    tolerance is ~10 % in c_t, so these are outside it), inside the bounds."""
    case, boat = case2
    sea = regular_wave(case.sea)
    lo, hi = OcpConfig().c_t_bounds
    assert lo < seed2.c_t < hi
    assert seed2.speed_m_s > 0.1  # the passive valves propel the boat
    for factor in (1.5, 1 / 1.5):
        u = cruise_speed(boat.with_tank(stiffness=seed2.c_t * factor), sea, CHECK_VALVES,
                         xtol=1e-6, samples=0).speed
        assert u < seed2.speed_m_s
    # the seed's effective timing: each valve opens and closes once a period
    assert all(len(ev) >= 2 for ev in seed2.timing.events)


def test_seed_polish_is_optimal_reached_and_not_below_the_seed(result2, seed2):
    res = result2
    assert res.success and res.outcome == "optimal"
    lo, hi = res.config.c_t_bounds
    assert lo < res.c_t < hi  # the spring is chosen, strictly inside its bounds
    reach = res.metrics["reach"]
    assert reach["reachable"]
    seed = res.metrics["check_valve_seed"]
    assert math.isclose(seed["speed_m_s"], seed2.speed_m_s, rel_tol=1e-3)
    # simulated against simulated: the polished schedule reaches at least the seed's speed
    assert reach["reached_speed_m_s"] >= seed["speed_m_s"] * (1 - 1e-4)
    assert res.metrics["below_seed"] is False
    starts = res.solver["starts"]
    assert [s["start"] for s in starts] == ["seed"] and starts[0]["kept"]
    assert res.solver["start_kept"] == "seed"


def test_every_start_is_recorded_in_schedule_json(result2, tmp_path):
    import json
    wao.write_outputs(result2, tmp_path) if hasattr(wao, "write_outputs") else \
        __import__("wave_actuator_ocp.ocp.optimize", fromlist=["write_outputs"]).write_outputs(
            result2, tmp_path)
    data = json.loads((tmp_path / "schedule.json").read_text())
    text = json.dumps(data)
    assert '"starts"' in text and '"check_valve_seed"' in text


def test_warm_start_from_a_neighbour_converges_in_few_iterations(case2, result2):
    case, boat = case2
    sea = wao.RegularWave(case.sea.height_m * 1.05, case.sea.frequency_hz)
    res = wao.optimize(sea, boat, intervals=INTERVALS, starts="seed", warm_start=result2)
    assert res.success
    first = res.solver["starts"][0]
    assert first["start"] == "warm" and first["kept"]
    assert first["iterations"] <= 40
    # the seed is computed on a warm start too: the warm polish is judged against it, and
    # only one below it brings the seed's polish in (here it is above: one start)
    seed = res.metrics["check_valve_seed"]
    assert seed is not None and res.cruise_speed_m_s >= seed["speed_m_s"]
    assert [s["start"] for s in res.solver["starts"]] == ["warm"]


def test_auto_runs_the_relaxed_start_only_when_the_seed_fails(result2):
    # a converged seed polish at or above the seed: the relaxed start is not run
    assert "relaxed" not in [s["start"] for s in result2.solver["starts"]]


def test_starts_is_validated():
    with pytest.raises(InputError, match="starts"):
        OcpConfig(starts="everything")


def test_quasi_steady_tank_has_the_relaxed_start_only(case2):
    case, boat = case2
    res = wao.optimize(case, boat.quasi_steady(), intervals=20)
    assert res.success and "starts" not in res.solver


def test_the_seed_is_kept_for_equal_arguments(case2, seed2):
    case, boat = case2
    sea = regular_wave(case.sea)
    bounds = OcpConfig().c_t_bounds
    assert check_valve_seed(boat, sea, bounds) is seed2  # equal frozen boat and sea
    other = check_valve_seed(boat, sea, (1e6, 2e6))  # other bounds: searched anew
    assert other is not seed2 and 1e6 <= other.c_t <= 2e6
