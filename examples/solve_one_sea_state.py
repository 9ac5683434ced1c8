"""Solve one sea state and plot its optimal valve schedule.

    python examples/solve_one_sea_state.py [OUT_DIR]

Optimises the valve timing of paper case 2 (H = 1.25 m, f = 0.3 Hz, head seas) for the
cruise speed, checks it by forward simulation and writes the schedule pair and a figure to
OUT_DIR (default ``example_output/case2``).
"""
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import wave_actuator_ocp as wao

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output/case2")

case = wao.paper_case(2)
# case.boat: the paper's hull constants (a, b, c) with the plate driven by the hull's force;
# wao.Boat(hull=wao.hull_for("bem", "pressure")) is the BEM hull, the command line's default
res = wao.optimize(case.sea, boat=case.boat)          # OcpConfig() defaults: cruise speed
print(res)
if res.status != "Solve_Succeeded":
    sys.exit(f"not converged: {res.status}")

check = wao.verify(res, surge=False)                   # forward simulation, in memory
print(check)
for name, figures in check.checks.items():
    print(f"  {name:24s} rel. error {figures.get('rel_error', float('nan')):.2e}")

phase = np.linspace(0.0, 360.0, 721)
outlet, inlet = res.schedule.sample(phase_deg=phase)  # openings as numpy arrays
print(f"outlet open {np.mean(outlet):.1%} of the period, inlet {np.mean(inlet):.1%}")

res.write(out)                                         # schedule.csv/.json, solution.*
fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
wao.plot_solution(res, axes)
fig.tight_layout()
fig.savefig(out / "schedule_figure.png", dpi=90)
print(f"wrote {out}")
