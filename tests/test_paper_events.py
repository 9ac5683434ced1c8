"""Events and readings of the paper-variant simulator: stroke stop, holding plate, heave."""
from __future__ import annotations

import numpy as np
import pytest

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import steady_heave
from wave_actuator_ocp.models.paper_cases import PAPER_CASES
from wave_actuator_ocp.simulation.paper import PaperReading, alternatives, simulate_paper


def _run(n: int, **options):
    c = PAPER_CASES[n]
    return simulate_paper(c.paper_boat, c.sea, PaperReading(**options), c.initial_speed,
                          drag_area=0.1, counted_cycles=c.counted_cycles)


@pytest.fixture(scope="module")
def case1():
    """Case 1 reaches the stop within a few crests."""
    return _run(1)


def test_zt_never_exceeds_the_stroke(case1):
    h = PAPER_CASES[1].paper_boat.tank.stroke
    zt = case1.outputs["zt"]
    assert case1.summary["events"]["stop"] == 1
    assert zt.max() <= h + 1e-12 and zt.min() >= 0.0
    assert abs(zt[-1] - h) < 1e-12  # it rests on the stop once there


def test_without_the_limit_zt_goes_past_the_stroke():
    """The stop is what bounds z_t: the ``stop = none`` reading exceeds H_t in Case 1."""
    res = _run(1, stop="none")
    assert res.outputs["zt"].max() > 1.5 * PAPER_CASES[1].paper_boat.tank.stroke


def test_plate_velocity_zero_when_outlet_closed(case1):
    o = case1.outputs
    closed = (o["outlet_open"] < 0.5) | (o["on_stop"] > 0.5)
    assert closed.any() and (~closed).any()
    assert np.all(o["zt_dot"][closed] == 0.0)
    assert np.all(o["zt_dot"][~closed] >= 0.0) and o["zt_dot"][~closed].max() > 1e-3


def test_plate_holds_between_crests():
    """Under ``hold`` z_t is constant over each trough; under ``refill`` it restarts at 0."""
    hold, refill = _run(3), _run(3, closed_plate="refill")
    o = hold.outputs
    trough = o["zeta"] < -1e-6
    steps = np.diff(o["zt"])[trough[1:] & trough[:-1]]
    assert np.all(np.abs(steps) < 1e-12)
    ends = np.array([c.zt_end_m for c in refill.cycles])
    assert ends.min() > 0.0 and np.ptp(ends) < 1e-3 * ends.max()
    assert hold.cycles[-1].zt_end_m > 2.0 * hold.cycles[0].zt_end_m


def test_heave_is_the_closed_form_steady_state():
    """The hull integrated from its steady state stays on it (docs/model.md §3), < 1e-4."""
    res = _run(2)
    c = PAPER_CASES[2]
    we = c.sea.encounter_frequency(c.initial_speed)
    z_ref, _, _ = steady_heave(c.paper_boat.hull, c.sea.amplitude, we, res.outputs["theta"])
    amp = np.max(np.abs(z_ref))
    assert np.max(np.abs(res.outputs["z"] - z_ref)) / amp < 1e-4


def test_P_is_the_50Hz_sample_sum():
    """(1/t_s) * integral over the crest = sum of the 50 Hz samples of F_w zeta, within 1 %."""
    res = _run(4)
    o, t = res.outputs, res.t
    for c in res.cycles:
        m = (t >= c.t_start_s) & (t < c.t_end_s)
        assert abs(o["Fw_zeta"][m].sum() / c.P_W - 1.0) < 0.01


def test_readings_are_validated_and_enumerated():
    with pytest.raises(InputError):
        PaperReading(force="unknown")
    labels = [lab for lab, _ in alternatives()]
    assert len(labels) == len(set(labels)) == 12
    assert PaperReading(stop="zero").differences() == {"stop": "zero"}


def test_schedule_shuts_the_outlet():
    """A schedule opening the outlet only in the second quarter of the crest: no plate motion
    in the first quarter, motion in the second, and less P_c than the paper's rule."""
    import math

    from wave_actuator_ocp.simulation.valves import PhaseSchedule
    c = PAPER_CASES[2]
    sch = PhaseSchedule((0.0, math.pi / 2, math.pi), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    res = simulate_paper(c.paper_boat, c.sea, PaperReading(), c.initial_speed,
                         drag_area=0.1, counted_cycles=11, schedule=sch)
    o = res.outputs
    ph = np.mod(o["theta"], 2 * math.pi)
    assert np.all(o["zt_dot"][ph < math.pi / 2 - 1e-6] == 0.0)
    assert o["zt_dot"][(ph > math.pi / 2 + 0.1) & (ph < math.pi - 0.1)].min() > 0.0
    assert res.cycles[0].Pc_W < _run(2).cycles[0].Pc_W
