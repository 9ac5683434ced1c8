"""Solve one sea state and plot its optimal valve schedule
=======================================================

Optimises the valve timing of paper case 2 (H = 1.25 m, f = 0.3 Hz, head seas) for the
cruise speed, checks it by forward simulation and writes the schedule pair and a figure to
OUT_DIR (default: ``wave_actuator_ocp_examples/case2`` in the system's temporary directory,
where ``resimulate_schedule.py`` looks for it).

From the repository root::

    python examples/solve_one_sea_state.py [OUT_DIR]
"""
import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import wave_actuator_ocp as wao

DEFAULT_OUT = Path(tempfile.gettempdir()) / "wave_actuator_ocp_examples" / "case2"


def describe(check: dict) -> str:
    """One check's figure: its relative error where it compares two numbers, else what it
    looked at (the periodicity of the simulated orbit, the plate's range in its stroke)."""
    if check.get("rel_error") is not None:
        return f"rel. error {check['rel_error']:.2e}"
    if "residual" in check:
        return f"periodic after {check['periods']} periods (residual {check['residual']:.1e})"
    if "simulated_m" in check:
        lo, hi = check["simulated_m"]
        return f"z_t in [{lo:.3f}, {hi:.3f}] m, within the {check['stroke_m']:g} m stroke"
    return ""


out = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT

case = wao.paper_case(2)
# case.boat: the default boat (the BEM hull with the plate pressure, the whole tank: water
# columns, plate mass, tank-water inertia) with the case's b_t, c_t, as the command line builds
# it; case.paper_boat is the paper's published model (its constants a, b, c, the plate driven
# by the hull's force, the quasi-steady tank)
res = wao.optimize(case.sea, boat=case.boat)          # OcpConfig() defaults: cruise speed
print(res)
if res.status != "Solve_Succeeded":
    sys.exit(f"not converged: {res.status}")

check = wao.verify(res, surge=False)                   # forward simulation, in memory
print(check)
for name, figures in check.checks.items():
    word = "ok  " if figures["ok"] else ("--  " if figures["ok"] is None else "FAIL")
    print(f"  {word} {name:24s} {describe(figures)}")

phase = np.linspace(0.0, 360.0, 721)
outlet, inlet = res.schedule.sample(phase_deg=phase)  # openings as numpy arrays
print(f"outlet open {np.mean(outlet):.1%} of the period, inlet {np.mean(inlet):.1%}")

res.write(out)                                         # schedule.csv/.json, solution.*
fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
wao.plot_solution(res, axes)
fig.tight_layout()
fig.savefig(out / "schedule_figure.png", dpi=90)
print(f"wrote {out}")
