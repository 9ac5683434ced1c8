"""The non-causal optimum against a causal law on exactly the same waves (run: python
benchmarks/compare_noncausal.py [LAW PARAM=VALUE ...]).

The causal law's quasi-steady speed U_c (held-speed record of 300 s after the 60 s ramp and the
120 s pilot, mean thrust = R(U_c)) and, at U_c, the horizon OCP over the same window of the same
realisation (the boat at x = U t, t from 180 s to 480 s), with intervals of the simulator's
control step and the causal run's start and end volumes: its mean thrust is the most any
schedule can get there, so it must be at least R(U_c). With ``--speed`` also the non-causal
speed (volume balanced, same window and resolution).
"""
from __future__ import annotations

import sys
import time

from wave_actuator_ocp.models import PAPER_CASES, Boat
from wave_actuator_ocp.models.resistance import resistance
from wave_actuator_ocp.models.spectra import SpectralSea


def main(argv: list[str]) -> None:
    from wave_actuator_ocp.ocp.horizon import horizon_cruise_speed, solve_horizon
    from wave_actuator_ocp.simulation.irregular import (DEFAULT_PILOT_S, DEFAULT_RAMP_S,
                                                        simulate_irregular)
    from wave_actuator_ocp.simulation.laws import Policy
    from wave_actuator_ocp.simulation.tuning import held_speed_cruise
    name = argv[0] if argv else "check-valve"
    prm = {k: float(v) for k, v in (a.split("=") for a in argv[1:])} or \
        ({"p_out_crack_Pa": 2015.625} if name == "check-valve" else {})
    case = PAPER_CASES[2]
    boat = Boat()
    sea = SpectralSea.from_energy_period("jonswap", 2**0.5 * case.height_m,
                                         1.0 / case.frequency_hz, seed=7, duration_s=300.0)
    pol = Policy.make(name, prm)
    t0 = time.perf_counter()
    u_c, thrust = held_speed_cruise(boat, sea, pol, 300.0, volume_balanced=False)
    r = simulate_irregular(boat, sea, pol, speed=u_c, hold_speed=True, duration=300.0)
    s = r.summary
    dt, start = s["dt_s"], DEFAULT_RAMP_S + DEFAULT_PILOT_S
    n = int(round(300.0 / dt))
    print(f"{name} {prm}: quasi-steady U_c = {u_c:.4f} m/s, mean thrust {thrust:.3f} N, "
          f"R(U_c) = {float(resistance(boat, u_c)):.3f} N, stored volume change "
          f"{s['stored_volume_change_m3']:.4f} m^3 ({time.perf_counter() - t0:.0f} s)")
    ocp = solve_horizon(boat, sea, u_c, 300.0, n, 3, t0_s=start,
                        zt_ends=(s["zt_record_start_m"], s["zt_record_end_m"]))
    print(f"OCP at U_c over the same window, {n} intervals of {dt:.4f} s, the law's end "
          f"volumes: mean thrust {ocp.mean_thrust_N:.3f} N ({ocp.status}, {ocp.iterations} "
          f"iterations, build {ocp.build_time_s:.0f} s, solve {ocp.solve_time_s:.0f} s)")
    if "--speed" in sys.argv:
        nc = horizon_cruise_speed(boat, sea, 300.0, n, t0_s=start,
                                  bracket=(0.9 * u_c, 1.3 * u_c))
        print(f"non-causal optimum (volume balanced), same window and intervals: "
              f"{nc.speed:.4f} m/s ({nc.solution.status}, {len(nc.solves)} solves)")


if __name__ == "__main__":
    main([a for a in sys.argv[1:] if a != "--speed"])
