"""Load an exported schedule and re-simulate it in time, surge included.

    python examples/resimulate_schedule.py [SCHEDULE_DIR] [OUT_DIR]

SCHEDULE_DIR holds ``schedule.csv`` + ``schedule.json`` (from ``solve_one_sea_state.py``,
``wave-ocp optimize --out`` or a sweep's sea-state folder; default
``example_output/case2``).
"""
import sys
from pathlib import Path

import matplotlib.pyplot as plt

import wave_actuator_ocp as wao

src = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output/case2")
out = Path(sys.argv[2] if len(sys.argv) > 2 else src)

pair = wao.read_schedule(src)                          # validated on reading
print(f"{pair.model} variant, {pair.sea}, predicted speed {pair.speed:.4f} m/s")

phase_deg, outlet, inlet = pair.schedule.to_arrays()   # the breakpoints
for ph, o, i in zip(phase_deg, outlet, inlet):
    print(f"  from {ph:7.2f} deg: outlet {o:.0f}, inlet {i:.0f}")

# start at the predicted speed and let the surge equation run
sim = wao.simulate(pair.sea, pair.boat, pair.schedule, speed_m_s=pair.speed, duration_s=40.0)
u_end = sim.summary["final_speed_m_s"]
print(f"speed after {sim.t[-1]:.0f} s: {u_end:.4f} m/s "
      f"({100 * (u_end / pair.speed - 1):+.2f} % from the prediction; the surge transient "
      "takes minutes to settle, `wave-ocp verify` runs it to the end)")

fig, axes = plt.subplots(5, 1, figsize=(9, 10), sharex=True)
wao.plot_timeseries(sim, ax=axes, title="re-simulated optimal schedule")
fig.tight_layout()
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "resimulated.png", dpi=90)
print(f"wrote {out / 'resimulated.png'}")
