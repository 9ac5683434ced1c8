"""The whole tank (water columns, check valves, closures, plate mass) in an irregular sea:
the event-driven simulator against the regular-wave periodic orbit, its energy audit, surge
under check valves and its input checks."""
import math

import numpy as np
import pytest

from wave_actuator_ocp.models import Boat, InputError, IrregularWave
from wave_actuator_ocp.models.spectra import SpectralSea
from wave_actuator_ocp.models.waves import RegularWave
from wave_actuator_ocp.simulation.consistent import RTOL, I_V, I_ZT, periodic_steady_state
from wave_actuator_ocp.simulation.irregular import TimeSchedule
from wave_actuator_ocp.simulation.irregular_tank import simulate_irregular_tank
from wave_actuator_ocp.simulation.valves import PhaseSchedule

BOTH_OPEN = PhaseSchedule.from_arrays([0.0], [1.0], [1.0])


def _paper_rule_in_time(period: float, periods: int) -> TimeSchedule:
    """The paper's phase rule (outlet open on the crest half, inlet on the trough half) as
    rows in time for a wave of phase 0 at t = 0 met with encounter period ``period`` (s)."""
    times = np.arange(2 * periods + 2) * 0.5 * period
    outlet = np.tile([1.0, 0.0], periods + 1)
    return TimeSchedule(times, outlet, 1.0 - outlet)


@pytest.mark.parametrize("rule", ["check valves", "paper rule"])
def test_one_component_sea_follows_the_regular_periodic_orbit(rule):
    """A one-component sea at a held speed, the tank started on the regular-wave simulator's
    periodic orbit (plate position and column velocities at theta = 0; the forcing's hull is on
    its steady response from the start): the irregular-sea simulator stays on that orbit over
    two periods, sample by sample and in its period means. The plate is nearly neutral, so a
    start off the orbit drifts onto it over hundreds of periods: the start-up transient is
    skipped by starting on the orbit. The orbit itself is periodic only to its residual r
    (default 1e-6 of the stroke / column speed scale per period), so the bound is a few r per
    period run, far above the integrators' 1e-9 rtol and far below the orbit's own scales."""
    boat = Boat()
    reg = RegularWave(0.5, 0.25)
    one = IrregularWave([reg.amplitude], [reg.frequency_hz], [0.0], 180.0)
    speed = 0.5
    phase = BOTH_OPEN if rule == "check valves" else PhaseSchedule.paper_rule()
    orbit = periodic_steady_state(boat, reg, speed, phase, samples=200)
    assert orbit.converged
    period, x0 = orbit.period_s, orbit.final_state
    periods = 2
    schedule = None if rule == "check valves" else _paper_rule_in_time(period, periods)
    res = simulate_irregular_tank(boat, one, schedule, speed=speed, hold_speed=True,
                                  duration=periods * period, sample_dt=period / 200,
                                  zt0=float(x0[I_ZT]), columns=tuple(x0[list(I_V)]))
    kind = "check_close" if rule == "check valves" else "closure"
    assert res.summary["events"][kind] >= 2 * periods - 1  # the events the orbit has
    bound = 4.0 * (periods + 1) * max(orbit.periodicity_residual, RTOL)
    v_scale = reg.encounter_frequency(speed) * reg.amplitude
    # the columns jump at an instant closure (theta = 0, pi under the paper rule): a sample
    # there is either side of the jump, so those are left out
    half = orbit.t / (0.5 * period)
    away = np.abs(half - np.round(half)) > 1e-6
    for k in range(periods):
        for name, scale in (("zt", boat.tank.stroke), ("V_out", v_scale), ("V_in", v_scale)):
            ours = np.interp(orbit.t + k * period, res.t, res.outputs[name])
            err = float(np.max(np.abs(ours - orbit.outputs[name])[away])) / scale
            assert err < bound, (name, k, err, bound)
    # the period means (exact quadratures over the record = both periods): a power up to
    # cubic in a column velocity moves by up to 3x that velocity's relative error, which is
    # the bound above times v_scale over the column's own peak
    v_peak = min(float(np.max(orbit.outputs[n])) for n in ("V_out", "V_in"))
    bound_means = 3.0 * bound * v_scale / v_peak
    for name in ("thrust", "plate_power", "jet_power", "inlet_loss", "Q_out", "Q_in"):
        scale = float(np.max(np.abs(orbit.outputs[name])))
        err = abs(res.summary["means"][name] - orbit.means[name]) / scale
        assert err < bound_means, (name, err, bound_means)


@pytest.fixture(scope="module")
def jonswap():
    return SpectralSea("jonswap", 1.0, 4.0, seed=3)


def test_energy_audit_closes_over_a_jonswap_record(jonswap):
    """Plate + inertia power = damper, jet, orifice, impact and closure losses + the change of
    kinetic and spring energy, over a 20 s record after a 5 s ramp with surge, under check
    valves and under a schedule that closes the flowing columns at once (closure losses
    booked); all terms are quadratures, so the balance closes to ~1e3 rtol."""
    boat = Boat()
    rows = np.arange(0.0, 25.0, 0.9)
    outlet = (np.arange(rows.size) % 2).astype(float)
    schedule = TimeSchedule(rows, outlet, 1.0 - outlet)
    for sched in (None, schedule):
        res = simulate_irregular_tank(boat, jonswap, sched, speed=0.5, duration=20.0,
                                      ramp_s=5.0, sample_dt=0.1)
        audit = res.summary["energy_audit"]
        assert audit["balance_error_rel"] < 1e3 * RTOL, audit
        assert abs(audit["plate_power"]) + abs(audit["inertia_power"]) > 1e-3  # not idle
        if sched is not None:
            assert audit["closure_loss"] > 0.0 and res.summary["events"]["closure"] > 0


def test_check_valves_move_the_boat_from_rest(jonswap):
    """Check valves alone, from rest with surge: the mean thrust is positive and the boat
    gets under way; the distance state is the integral of the speed."""
    res = simulate_irregular_tank(Boat(), jonswap, None, speed=0.0, duration=40.0,
                                  sample_dt=0.02)
    s = res.summary
    assert s["means"]["thrust"] > 0.0
    assert s["mean_speed_m_s"] > 0.0 and s["final_speed_m_s"] > 0.0
    assert s["events"]["check_open"] > 0 and s["events"]["check_close"] > 0
    u = res.outputs["speed"]
    trapz = float(np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(res.t)))
    # trapezoid error on a speed that changes over seconds: << the distance run
    assert trapz == pytest.approx(s["distance_m"], rel=1e-3)
    assert s["mean_speed_m_s"] == pytest.approx(s["distance_m"] / 40.0, rel=1e-12)


def test_bad_input_refused(jonswap):
    boat = Boat()
    with pytest.raises(InputError, match="tank"):
        simulate_irregular_tank(boat.quasi_steady(), jonswap, duration=1.0)
    with pytest.raises(InputError, match="duration"):
        simulate_irregular_tank(boat, jonswap, duration=0.0)
    with pytest.raises(InputError, match="duration"):
        simulate_irregular_tank(boat, jonswap, duration=math.nan)
    with pytest.raises(InputError, match="sample_dt"):
        simulate_irregular_tank(boat, jonswap, duration=1.0, sample_dt=2.0)
    with pytest.raises(InputError, match="speed"):
        simulate_irregular_tank(boat, jonswap, speed=-1.0, duration=1.0)
    with pytest.raises(InputError, match="ramp_s"):
        simulate_irregular_tank(boat, jonswap, duration=1.0, ramp_s=-1.0)
    with pytest.raises(InputError, match="zt0"):
        simulate_irregular_tank(boat, jonswap, duration=1.0, zt0=2.0 * boat.tank.stroke)
    with pytest.raises(InputError, match="schedule"):
        simulate_irregular_tank(boat, jonswap, BOTH_OPEN, duration=1.0)
    with pytest.raises(InputError, match="sea"):
        simulate_irregular_tank(boat, IrregularWave([0.0], [0.25], [0.0]), duration=1.0)
    with pytest.raises(InputError, match="rtol"):
        simulate_irregular_tank(boat, jonswap, duration=1.0, rtol=0.5)
    with pytest.raises(InputError, match="columns V_in"):
        simulate_irregular_tank(boat, jonswap, duration=1.0, columns=(0.0, -1.0))
    with pytest.raises(InputError, match="start"):
        simulate_irregular_tank(boat, jonswap, duration=1.0, start=np.zeros(3))
