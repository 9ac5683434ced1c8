"""The paper variant's reproduction of Tables 3-7 under the best reading (docs/model.md §4a).

Tolerances are what the best reading achieves, measured on this model, plus a small margin:
cycle-mean P error of Cases 2-4 is -7.4 / -0.6 / +0.2 % (bound 8 %); per-cycle max |P error|
is 26.8 / 10.1 / 7.5 % (bound: achieved + 1.5 pts); P_c rises in Cases 2-4.
"""
from __future__ import annotations

import numpy as np
import pytest

from wave_actuator_ocp.models.paper_cases import PAPER_CASES
from wave_actuator_ocp.simulation.paper import PaperReading, simulate_paper
from wave_actuator_ocp.simulation.paper_calibration import calibrate, reproduce
from wave_actuator_ocp.studies.reproduce_data import cycle_rows

PER_CYCLE_P_BOUND_PCT = {2: 26.8 + 1.5, 3: 10.1 + 1.5, 4: 7.5 + 1.5}
MEAN_P_BOUND_PCT = 8.0


@pytest.fixture(scope="module")
def best():
    """All four cases under the best reading, C calibrated on Case 2."""
    return reproduce(PaperReading())


def test_case2_calibrated_cruise_speed(best):
    """Case 2's cruise speed within 0.5 % of 6.098 m/s after calibrating c_d."""
    assert abs(best.runs[2].cruise_speed / 6.098 - 1.0) < 5e-3


def test_default_drag_area_uses_the_calibration():
    """simulate_paper without drag_area takes c_d from Case 2 and c_f at speed0."""
    c = PAPER_CASES[2]
    res = simulate_paper(c.paper_boat, c.sea, PaperReading(), c.initial_speed,
                         counted_cycles=c.counted_cycles)
    assert abs(res.cruise_speed / 6.098 - 1.0) < 5e-3
    assert 0.0 < calibrate(PaperReading()).c_d < 0.05


def test_cruise_speed_scales_as_inverse_sqrt_of_drag_area():
    """V_drag ~ C^-1/2 exactly (the closed-form calibration relies on it)."""
    c = PAPER_CASES[3]
    kw = dict(counted_cycles=c.counted_cycles)
    a = simulate_paper(c.paper_boat, c.sea, PaperReading(), c.initial_speed, drag_area=1.0, **kw)
    b = simulate_paper(c.paper_boat, c.sea, PaperReading(), c.initial_speed, drag_area=4.0, **kw)
    assert abs(a.cruise_speed / b.cruise_speed - 2.0) < 1e-9


@pytest.mark.parametrize("n", [2, 3, 4])
def test_per_cycle_P_within_what_the_reading_achieves(best, n):
    """Per-cycle P of Cases 2-4 against Tables 4-6."""
    rows = cycle_rows(best.runs[n])
    p = np.array([r["P_W"] for r in rows])
    pp = np.array([r["P_paper_W"] for r in rows])
    assert np.max(np.abs(p / pp - 1.0)) * 100 < PER_CYCLE_P_BOUND_PCT[n]
    assert abs(p.mean() / pp.mean() - 1.0) * 100 < MEAN_P_BOUND_PCT


def test_case2_P_before_the_stop_within_7pct(best):
    """Case 2's cycles 1-7 (plate not yet on the stop): every P within 7 % of Table 4."""
    rows = cycle_rows(best.runs[2])[:7]
    err = [abs(r["P_W"] / r["P_paper_W"] - 1.0) for r in rows]
    assert max(err) < 0.07


@pytest.mark.parametrize("n", [2, 3, 4])
def test_Pc_rises_over_the_cycles(best, n):
    """P_c non-decreasing cycle after cycle and at least doubled (Tables 4-6 rise too)."""
    pc = np.array([c.Pc_W for c in best.runs[n].result.cycles])
    assert np.all(np.diff(pc) >= -1e-6 * pc.max())
    assert pc[-1] > 2.0 * pc[0]


def test_predicted_cruise_speeds_are_off_by_tens_of_percent(best):
    """The reproduction does not match Cases 1, 3, 4 (documented residuals, not hidden)."""
    for n in (1, 3, 4):
        assert abs(best.runs[n].cruise_error_pct) > 20.0


@pytest.mark.parametrize("n", [2, 3, 4])
def test_jet_power_is_about_A1_over_A2_times_plate_work(best, n):
    """While the plate moves the jet carries ~A1/A2 = 318 times the plate work (F_r ~ F_w;
    F_r is smaller by b_t z_t' + c_t z_t, hence the 2 % tolerance below the ratio)."""
    a = best.runs[n].result.summary["energy_audit"]
    ratio = a["area_ratio_A1_over_A2"]
    assert abs(ratio - 318.31) < 0.01
    assert 0.98 * ratio < a["jet_over_plate"] <= ratio * (1 + 1e-6)


def test_paper_P_exceeds_incident_power_across_the_beam(best):
    """Case 2's P is several times J B (7.3 here): the published P is not a wave power."""
    a = best.runs[2].result.summary["energy_audit"]
    assert a["P_over_incident_beam"] > 3.0
