"""Paper rule, tuned causal laws and the non-causal optimum in the irregular sea of paper
Case 2's energy (run: python benchmarks/compare_case2.py).

Case 2 is a regular wave H = 1.25 m, f = 0.3 Hz; the JONSWAP sea with the same energy flux has
H_m0 = sqrt(2) H = 1.768 m and T_e = 1 / f = 3.333 s (IEC gamma). The realisation (seed 7) has
a repeat period of 300 s. Printed side by side:
* the regular-wave periodic optimum of Case 2 (the OCP; mean speed = cruise speed);
* in the irregular sea, the mean speed with surge (20-min record after ramp and pilot) of the
  paper rule and of the check-valve and pressure-lead laws, tuned on two realisations;
* the quasi-steady mean speed (volume-balanced mean thrust at the held speed = R(U)) of the
  same laws and of the non-causal optimum over the same 300 s of the same realisation, at the
  simulator's control step: the like-for-like comparison.
"""
from __future__ import annotations

import time

from wave_actuator_ocp.models import PAPER_CASES, Boat
from wave_actuator_ocp.models.spectra import SpectralSea


def main() -> None:
    from wave_actuator_ocp.simulation.irregular import (DEFAULT_PILOT_S, DEFAULT_RAMP_S,
                                                        default_step)
    from wave_actuator_ocp.ocp.config import OcpConfig
    from wave_actuator_ocp.ocp.horizon import horizon_cruise_speed
    from wave_actuator_ocp.ocp.optimize import optimize
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.laws import Policy
    from wave_actuator_ocp.simulation.tuning import held_speed_cruise, tune_policy
    case = PAPER_CASES[2]
    boat = Boat.paper()  # the paper's published model (the quasi-steady tank)
    t0 = time.perf_counter()
    reg = optimize(case.paper_boat, case.sea, OcpConfig())
    print(f"regular Case 2 periodic optimum: {reg.cruise_speed_m_s:.4f} m/s ({reg.status})")
    hm0, te = 2**0.5 * case.height_m, 1.0 / case.frequency_hz
    sea20 = SpectralSea.from_energy_period("jonswap", hm0, te, seed=7, duration_s=1200.0)
    sea5 = SpectralSea.from_energy_period("jonswap", hm0, te, seed=7, duration_s=300.0)
    print(f"JONSWAP H_m0 {hm0:.4f} m, T_e {sea20.te_s:.4f} s, T_p {sea20.tp_s:.4f} s, gamma "
          f"{sea20.gamma:.3f}, J {sea20.energy_flux(1025.0):.1f} W/m")
    laws = {"paper-rule": Policy.make("paper-rule")}
    for name in ("check-valve", "pressure-lead"):
        tuned = tune_policy(boat, sea20, name, count=2, duration_s=300.0, max_evals=30)
        laws[name] = tuned.policy
        print(f"tuned {name}: {tuned.policy.as_dict()['parameters']} "
              f"({tuned.evaluations} simulations, {tuned.wall_time_s:.0f} s)")
    for name, pol in laws.items():
        s = simulate_irregular(boat, sea20, pol).summary
        u, _ = held_speed_cruise(boat, sea5, pol, 300.0)
        print(f"{name:14s} surge mean speed {s['mean_speed_m_s']:.4f} +- "
              f"{s['mean_speed_stderr_m_s']:.4f} m/s (volume-balanced "
              f"{s['mean_speed_volume_balanced_m_s']:.4f}, stored volume change "
              f"{s['stored_volume_change_m3']:.3f} m^3); quasi-steady over the 300 s "
              f"realisation {u:.4f} m/s")
    # the same waves as the quasi-steady records (after the 60 s ramp and 120 s pilot), with
    # intervals of the simulator's control step
    dt = default_step(sea5.components)
    n = int(round(300.0 / dt))
    nc = horizon_cruise_speed(boat, sea5, 300.0, n, t0_s=DEFAULT_RAMP_S + DEFAULT_PILOT_S,
                              bracket=(1.5, 3.0))
    print(f"non-causal optimum over the 300 s realisation ({n} intervals): {nc.speed:.4f} m/s "
          f"({nc.solution.status}, {len(nc.solves)} solves, "
          f"{sum(s.solve_time_s for s in nc.solves):.0f} s)")
    print(f"total {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
