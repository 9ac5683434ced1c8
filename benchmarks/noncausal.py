"""The whole tank's non-causal optimum: cost against the horizon (run: python
benchmarks/noncausal.py [--quick]).

The default boat (the whole tank) at c_t = 5.2 MN/m in JONSWAP H_m0 1 m, T_p 4 s, gamma 3.3,
seed 7, from the check-valve law after the 20 s ramp and the 120 s surge pilot
(``ocp.noncausal_tank.non_causal_tank`` with its defaults: 20 s windows planned 5 s further,
h = 0.1 s, Radau degree 2). For records of 60, 120 and 240 s (``--quick``: 40 and 80 s) it
prints the windows, IPOPT iterations, NLP solve and build time, the simulator's share, the
wall time and the wall time per window and per second of record, which stays flat when the
cost is linear in the horizon; and the mean speed against the start law's. The start-up (the
ramp and pilot, simulated twice: the start law's record and the final re-simulation) is a
fixed cost in the wall time. The 1200 s record itself: ``wave-ocp optimize --spectrum jonswap
--hs 1.0 --tp 4.0 --seed 7 --duration 1200`` prints its windows and times. Timings on a
shared 2-core machine are noisy.
"""
from __future__ import annotations

import sys
import time


def main(quick: bool = False) -> None:
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.spectra import SpectralSea
    from wave_actuator_ocp.ocp.noncausal_tank import DEGREE, non_causal_tank
    from wave_actuator_ocp.simulation.laws import Policy
    boat = Boat().with_tank(stiffness=5.2e6)
    start = Policy.make("check-valve")
    horizons = (40.0, 80.0) if quick else (60.0, 120.0, 240.0)
    print(f"whole-tank non-causal optimum, JONSWAP H_m0 1 m, T_p 4 s, seed 7, c_t 5.2 MN/m, "
          f"check-valve start, Radau degree {DEGREE}:")
    print(" record_s windows iterations  solve_s  build_s  wall_s  s/window  s/s_record"
          "  U (m/s)  start U  status")
    for horizon in horizons:
        sea = SpectralSea("jonswap", 1.0, 4.0, gamma=3.3, seed=7, duration_s=horizon)
        t0 = time.perf_counter()
        nc = non_causal_tank(boat, sea, start, speed=0.14, duration=horizon)
        wall = time.perf_counter() - t0
        d = nc.as_dict()
        n = d["windows"]
        print(f" {horizon:8g} {n:7d} {sum(d['ipopt_iterations']):10d} {nc.solve_time_s:8.2f}"
              f" {nc.build_time_s:8.2f} {wall:7.1f} {wall / n:9.2f} {wall / horizon:11.3f}"
              f"  {d['mean_speed_m_s']:.5f}  {d['start_mean_speed_m_s']:.5f}  {nc.status}",
              flush=True)


if __name__ == "__main__":
    main("--quick" in sys.argv)
