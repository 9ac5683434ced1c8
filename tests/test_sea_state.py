"""The sea-state interface: a regular wave is a one-component sea, and the regular-wave results
are those of the code before the interface existed (to the integrator and IPOPT tolerances)."""
import math

import numpy as np
import pytest

from wave_actuator_ocp.models import (PAPER_CASES, InputError, IrregularWave, RegularWave,
                                      SeaState, regular_wave)
from wave_actuator_ocp.models.dynamics import sea_vector
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.optimize import optimize
from wave_actuator_ocp.simulation.consistent import cruise_speed
from wave_actuator_ocp.simulation.paper import RTOL, simulate_paper

#: Cruise speeds (m/s, float.hex) of the four paper cases computed on main at 0abe72e, before
#: the sea-state interface: the paper rule's (consistent simulator), the periodic optimum's
#: (consistent OCP, default OcpConfig) and the paper variant's (simulate_paper at the case's
#: initial speed and counted cycles). They were equal bit for bit on the library versions of that
#: day; other numpy/scipy/casadi builds move the last bits, so each is compared to the tolerance
#: of the computation that makes it.
BEFORE = {
    1: ("0x1.413a39deb8e92p-9", "0x1.3ae036d25a38ep+0", "0x1.f09115f945f2cp+3"),
    2: ("0x1.26f6b745452fap-11", "0x1.5c433b3b62d45p-1", "0x1.8645a1cac27c3p+2"),
    3: ("0x0.0p+0", "0x1.8e2f58a0ef8b0p-2", "0x1.06153631f4cf9p+1"),
    4: ("0x0.0p+0", "0x1.8e2f2554347e0p-2", "0x1.8c615efb82f76p+1"),
}


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_paper_case_cruise_speeds_unchanged(n):
    case = PAPER_CASES[n]
    rule, opt, paper = (float.fromhex(h) for h in BEFORE[n])
    # the quasi-steady tank and c_t range these figures were recorded with; the compiled
    # right-hand side now carries the (zero) water-column terms and c_t is scaled by 1e7 N/m,
    # which moves the last bits: integrator and IPOPT tolerances instead of bit equality
    boat = case.paper_boat
    assert cruise_speed(boat, case.sea, samples=0).speed == pytest.approx(rule, abs=1e-6)  # xtol
    res = optimize(boat, case.sea, OcpConfig(c_t_bounds=(0.0, 5000.0)))
    assert res.status == "Solve_Succeeded"
    assert float(res.cruise_speed_m_s) == pytest.approx(opt, rel=1e-5)
    sim = simulate_paper(case.paper_boat, case.sea, speed0=case.initial_speed,
                         counted_cycles=case.counted_cycles)
    # DOP853 at rtol RTOL over the counted cycles: the cruise speed is a mean over an
    # integrated trajectory, so it carries that relative error (measured drift across library
    # versions: 3e-13 relative); 100 x RTOL leaves room for the event-location error as well
    assert float(sim.cruise_speed) == pytest.approx(paper, rel=100 * RTOL)


def test_one_component_sea_is_the_regular_wave():
    reg = RegularWave(height_m=1.25, frequency_hz=0.3, heading_deg=150.0)
    one = IrregularWave([0.625], [0.3], [0.0], heading_deg=150.0)
    assert SeaState is RegularWave
    assert regular_wave(one) == reg and regular_wave(reg) is reg
    assert np.array_equal(sea_vector(one), sea_vector(reg))
    c = reg.components
    assert (c.size, c.amplitude_m[0], c.frequency_hz[0], c.direction_deg[0]) == \
        (1, 0.625, 0.3, 150.0)
    t = np.linspace(0.0, 10.0, 101)
    # zeta = A0 sin(omega t - k x cos(beta)); with x = U t, theta' = omega_e (Eq. 11)
    u = 2.0
    assert np.allclose(reg.elevation(t, u * t),
                       reg.amplitude * np.sin(reg.encounter_frequency(u) * t), atol=1e-12)
    assert np.array_equal(one.elevation(t, u * t), reg.elevation(t, u * t))
    assert cruise_speed(PAPER_CASES[2].paper_boat, one, samples=0).speed == \
        cruise_speed(PAPER_CASES[2].paper_boat, reg, samples=0).speed


def test_elevation_is_the_sum_of_its_components():
    sea = IrregularWave([0.3, 0.2, 0.1], [0.2, 0.31, 0.45], [0.1, 2.0, -1.0], 180.0)
    t, x = np.linspace(0.0, 50.0, 200), np.linspace(0.0, 80.0, 200)
    parts = [RegularWave(2 * a, f, 180.0, phase_rad=p).elevation(t, x)
             for a, f, p in zip(sea.amplitudes_m, sea.frequencies_hz, sea.phases_rad)]
    assert np.allclose(sea.elevation(t, x), np.sum(parts, axis=0), rtol=0, atol=1e-14)


def test_bad_components_are_input_errors():
    with pytest.raises(InputError, match="amplitudes_m"):
        IrregularWave([-0.1], [0.3], [0.0])
    with pytest.raises(InputError, match="frequencies_hz"):
        IrregularWave([0.1, 0.2], [0.3, 0.0], [0.0, 0.0])
    with pytest.raises(InputError, match="components"):
        IrregularWave([0.1, 0.2], [0.3, 0.4], [0.0])
    with pytest.raises(InputError, match="sea"):
        regular_wave(IrregularWave([0.1, 0.2], [0.3, 0.4], [0.0, math.pi]))
    with pytest.raises(InputError, match="sea"):
        sea_vector(IrregularWave([0.1, 0.2], [0.3, 0.4], [0.0, math.pi]))
