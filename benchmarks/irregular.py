"""Irregular seas (run: python benchmarks/irregular.py [--quick]).

0. The whole tank (the default boat, event by event, simulation/irregular_tank.py): wall time
   of 20 minutes of the same JONSWAP sea after its 20 s ramp and 120 s pilot, at a spring of
   5 MN/m, for the check valves alone, the check-valve law and the paper rule sampled every
   0.02 s: segments, forcing evaluations, the energy audit's error and the mean speed.
1. Wall time of 20 minutes of a JONSWAP sea (H_m0 1 m, T_p 4 s, seed 7) in the irregular-sea
   simulator with surge under the check-valve law (after one warm-up run that compiles the
   step; the 60 s ramp and 120 s pilot included in the time).
2. The non-causal horizon OCP at a fixed speed over 10, 30 and 100 encounter periods at the
   spectral peak (40 intervals per period, Radau degree 3): variables, IPOPT iterations, build
   and solve time, and the solve time per interval and iteration, which stays flat when the
   cost grows linearly with the horizon; and the same horizons solved in windows of 10
   periods planned 1 period further (``ocp.horizon_window.solve_windowed``, what the
   non-causal optimum with surge does along the boat's path): windows, total solve time and
   solve time per window, flat when the cost is linear.
The 1200 s non-causal optimum itself: ``wave-ocp optimize --spectrum jonswap --hs 1.0 --tp 4.0
--seed 7 --duration 1200 --out N`` prints its windows, NLP solves and times.
Timings on a shared 2-core machine are noisy (several developers run at once).
"""
from __future__ import annotations

import sys
import time

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.spectra import SpectralSea


def whole_tank(quick: bool = False) -> None:
    from wave_actuator_ocp.simulation.irregular_record import simulate_record
    from wave_actuator_ocp.simulation.laws import Policy
    boat = Boat().with_tank(stiffness=5.0e6)
    duration = 300.0 if quick else 1200.0
    sea = SpectralSea("jonswap", 1.0, 4.0, gamma=3.3, seed=7, duration_s=duration)
    simulate_record(boat, sea, None, speed=0.13, duration=10.0)  # compile the Functions
    print(f"whole tank, {duration:g} s of JONSWAP (H_m0 1 m, T_p 4 s, gamma 3.3, "
          f"{sea.n_components} components) after a 20 s ramp and 120 s pilot, c_t 5 MN/m:")
    print(" policy          wall_s  segments  forcing_evals  audit_err  U (m/s)")
    for name, pol in (("check valves", None), ("check-valve law", Policy.make("check-valve")),
                      ("paper rule", Policy.make("paper-rule"))):
        t0 = time.perf_counter()
        s = simulate_record(boat, sea, pol, speed=0.13).summary
        wall = time.perf_counter() - t0
        print(f" {name:<15} {wall:6.2f}  {s['segments']:8d}  {s['forcing_evaluations']:13d}"
              f"  {s['energy_audit']['balance_error_rel']:9.1e}  {s['mean_speed_m_s']:.4f}"
              f" +- {s['mean_speed_stderr_m_s']:.4f}", flush=True)


def main(quick: bool = False) -> None:
    whole_tank(quick)
    from wave_actuator_ocp.ocp.horizon import solve_horizon
    from wave_actuator_ocp.ocp.horizon_window import solve_windowed
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.laws import Policy
    boat = Boat.paper()  # the paper's published model (the quasi-steady tank)
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=7)
    pol = Policy.make("check-valve")
    simulate_irregular(boat, sea, pol, duration=60.0)  # warm-up: compile the step
    t0 = time.perf_counter()
    r = simulate_irregular(boat, sea, pol)
    wall = time.perf_counter() - t0
    s = r.summary
    print(f"20 min JONSWAP (Hm0 1 m, Tp 4 s, {sea.n_components} components, dt {s['dt_s']:.4f}"
          f" s, {s['steps']} steps incl. ramp + pilot): {wall:.2f} s wall; mean speed "
          f"{s['mean_speed_m_s']:.4f} +- {s['mean_speed_stderr_m_s']:.4f} m/s")
    speed = 1.4
    from wave_actuator_ocp.horizon_cli import INTERVALS_PER_PERIOD, peak_encounter_period
    te = peak_encounter_period(sea, speed)
    print(f"horizon OCP at U = {speed} m/s, T_e,peak = {te:.3f} s, {INTERVALS_PER_PERIOD} "
          "intervals per period, Radau 3:")
    print(" periods intervals variables iters  build_s  solve_s  ms/(interval*iter)")
    for periods in ((10, 30) if quick else (10, 30, 100)):
        n = periods * INTERVALS_PER_PERIOD
        sol = solve_horizon(boat, sea, speed, periods * te, n, 3)
        per = 1e3 * sol.solve_time_s / (n * max(sol.iterations, 1))
        print(f" {periods:7d} {n:9d} {sol.variables:9d} {sol.iterations:5d} "
              f"{sol.build_time_s:8.2f} {sol.solve_time_s:8.2f} {per:12.4f}   {sol.status}")
    win = 10 * INTERVALS_PER_PERIOD
    print(f"windows of 10 periods ({win} intervals) + 1 period overlap, same resolution:")
    print(" periods windows iterations  solve_s  s/window  wall_s")
    for periods in ((10, 30) if quick else (10, 30, 100)):
        n = periods * INTERVALS_PER_PERIOD
        t0 = time.perf_counter()
        ws = solve_windowed(boat, sea, speed, periods * te, n, win, INTERVALS_PER_PERIOD)
        wall = time.perf_counter() - t0
        it = ws.iterations
        print(f" {periods:7d} {len(ws.windows):7d} {min(it):4d}-{max(it):<5d} "
              f"{ws.solve_time_s:8.2f} {ws.solve_time_s / len(ws.windows):9.3f} {wall:7.2f}"
              f"   {'ok' if ws.success else 'NOT CONVERGED'}")


if __name__ == "__main__":
    main("--quick" in sys.argv)
