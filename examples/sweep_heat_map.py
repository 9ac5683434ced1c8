"""Sweep a small grid of regular waves and draw a heat map of the optimal cruise speed
===================================================================================

Two heights x two frequencies, solved one after the other (each warm-started from its
neighbour), verified and bounded; rerunning resumes instead of solving again. OUT_DIR
defaults to ``wave_actuator_ocp_examples/grid`` in the system's temporary directory. With
``WAVE_OCP_EXAMPLE_QUICK=1`` in the environment (the test suite sets it) the grid is solved
for the paper's published model instead, the quasi-steady tank: seconds instead of a minute.

From the repository root::

    python examples/sweep_heat_map.py [OUT_DIR]
"""
import os
import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import wave_actuator_ocp as wao

out = Path(sys.argv[1]) if len(sys.argv) > 1 else \
    Path(tempfile.gettempdir()) / "wave_actuator_ocp_examples" / "grid"

# a study's default boat is Boat()'s: the BEM hull + tank body with the plate pressure and
# the whole tank; the quick run takes the paper's published model, as case.paper_boat does
quick = os.environ.get("WAVE_OCP_EXAMPLE_QUICK") == "1"
model = {"hydrodynamics": "paper", "plate_force": "hull", "tank_model": "quasi-steady"} \
    if quick else {}
study = wao.study_from_grid(heights=[1.0, 1.5], frequencies=[0.25, 0.3], name="small_grid",
                            intervals=20, **model)
summary = wao.sweep(study, out, workers=1, progress=False, report=False)
print(f"{summary.total} sea states, statuses {summary.statuses}")

rows = wao.read_matrix(out / "matrix.csv")
for r in rows:
    print(f"  H = {r['H_m']:.2f} m, f = {r['f_hz']:.2f} Hz: {r['status']:10s} "
          f"U* = {r.get('cruise_speed_m_s', float('nan')):.3f} m/s")

fig, ax = plt.subplots(figsize=(6.4, 4.6))
wao.plot_heat_map(rows, "cruise_speed_m_s", ax=ax)
fig.tight_layout()
fig.savefig(out / "cruise_speed_heat_map.png", dpi=90)
print(f"wrote {out / 'cruise_speed_heat_map.png'}")
