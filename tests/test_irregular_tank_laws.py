"""Causal valve laws on the whole tank in an irregular sea (simulation/irregular_tank.py with a
Policy): sampled at the control instants along each segment's dense output, the realised gates
returned as a schedule, the check-valve law with no cracking equal to the check valves alone,
the energy audit closing, and the spring tuned with the law."""
import math

import numpy as np
import pytest

from wave_actuator_ocp.models import Boat, InputError
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.simulation.consistent import RTOL
from wave_actuator_ocp.simulation.irregular_tank import simulate_irregular_tank
from wave_actuator_ocp.simulation.laws import Policy

BOAT = Boat().with_tank(stiffness=5.0e6)  # a spring near the check valves' best for this sea
DURATION, RAMP = 30.0, 10.0


def _sea(seed: int = 7) -> SpectralSea:
    return SpectralSea("jonswap", 1.0, 4.0, gamma=3.3, seed=seed, duration_s=300.0)


def _run(schedule, **kw):
    return simulate_irregular_tank(BOAT, _sea(), schedule, speed=0.25, duration=DURATION,
                                   ramp_s=RAMP, **kw)


def _distance_scale(res) -> float:
    return max(res.summary["distance_m"], 1.0)


def test_check_valve_law_without_cracking_is_the_check_valves_alone():
    """Gates that open at zero pressure and shut once the flow has stopped change nothing
    but the latency: a gate shut after its flow stopped reopens at the first control instant
    after the pressure has turned, not at the turn, so the column starts up to one step late
    from rest, where the flow it misses is second order in the step. The records agree to
    1e-5 of the distance at the default 0.02 s step, closer at a finer step than at a coarse
    one, and no gate ever shuts on a flowing column."""
    alone = _run(None)
    gap = {}
    for dt in (0.04, 0.02, 0.005):
        law = _run(Policy.make("check-valve"), control_dt=dt)
        gap[dt] = abs(law.summary["distance_m"] - alone.summary["distance_m"])
        assert law.summary["events"]["closure"] == 0
    assert gap[0.02] < 1e-5 * _distance_scale(alone)
    assert gap[0.005] < gap[0.04]


def test_latching_without_release_pressure_is_the_check_valves():
    law = _run(Policy.make("latching", {"p_release_Pa": 0.0}))
    cv = _run(Policy.make("check-valve"))
    assert abs(law.summary["distance_m"] - cv.summary["distance_m"]) \
        < 50 * RTOL * _distance_scale(cv)


@pytest.mark.parametrize("policy", [Policy.make("paper-rule"),
                                    Policy.make("latching", {"p_release_Pa": 3.0e3}),
                                    Policy.make("pressure-lead", {"p_out_Pa": 300.0,
                                                                  "p_in_Pa": 300.0,
                                                                  "lead_s": 0.2})])
def test_a_law_replayed_from_its_realised_schedule_is_the_same_record(policy):
    """The gates a law commanded, at its control instants only, replayed as a time schedule
    give the same record (the law's decisions are the schedule's rows); the audit closes."""
    law = _run(policy, control_dt=0.02)
    sched = law.schedule
    assert sched is not None and sched.time_s.size >= 3
    k = sched.time_s[1:] / 0.02  # every change at a control instant (or the start)
    assert np.all(np.abs(k - np.round(k)) < 1e-6)
    assert set(np.unique(sched.outlet)) <= {0.0, 1.0} and set(np.unique(sched.inlet)) <= {0.0, 1.0}
    replay = _run(sched)
    assert abs(replay.summary["distance_m"] - law.summary["distance_m"]) \
        < 100 * RTOL * _distance_scale(law) + 1e-6
    for res in (law, replay):
        assert abs(res.summary["energy_audit"]["balance_error_rel"]) < 1e-7
    assert math.isfinite(law.summary["mean_speed_stderr_m_s"])
    assert law.summary["policy"]["policy"] == policy.name


def test_a_law_shuts_a_flowing_column_by_the_closure_law():
    """The paper rule shuts its gates on the clock of the wave, columns still flowing: the
    instant closures fire and their loss is booked."""
    law = _run(Policy.make("paper-rule"))
    assert law.summary["events"]["closure"] > 0
    assert law.summary["means"]["closure_loss"] > 0


def test_bad_control_step_and_policy_are_refused():
    with pytest.raises(InputError, match="control_dt"):
        _run(Policy.make("check-valve"), control_dt=0.0)
    with pytest.raises(InputError, match="control_dt"):
        _run(Policy.make("check-valve"), control_dt=float("nan"))
    with pytest.raises(InputError, match="schedule"):
        _run("check-valve")


def test_the_spring_is_tuned_with_the_law():
    """With the whole tank the tuner searches log10 c_t too; the best it keeps is at least
    its start (the start is one of its evaluations), the record names the spring."""
    from wave_actuator_ocp.simulation.tuning import C_T_RANGE, tune_policy
    res = tune_policy(Boat(), _sea(), "paper-rule", count=1, duration_s=20.0, max_evals=4,
                      speed=0.25, c_t_start=5.0e6, ramp_s=5.0)
    assert res.tuned_c_t and C_T_RANGE[0] <= res.c_t <= C_T_RANGE[1]
    assert res.mean_speed_m_s >= res.default_speed_m_s
    assert res.as_dict()["c_t_N_per_m"] == res.c_t
    assert res.boat_for(Boat()).tank.stiffness == res.c_t
    with pytest.raises(InputError, match="c_t_start"):
        tune_policy(Boat(), _sea(), "paper-rule", count=1, duration_s=20.0, max_evals=1,
                    c_t_start=1.0)
