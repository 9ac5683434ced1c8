"""Load an exported schedule and re-simulate it in time, surge included
====================================================================

SCHEDULE_DIR holds ``schedule.csv`` + ``schedule.json`` (from ``solve_one_sea_state.py``,
``wave-ocp optimize --out`` or a sweep's sea-state folder; default: where
``solve_one_sea_state.py`` writes, ``wave_actuator_ocp_examples/case2`` in the system's
temporary directory). The figure goes to OUT_DIR (default:
``wave_actuator_ocp_examples/resimulated`` there).

From the repository root::

    python examples/resimulate_schedule.py [SCHEDULE_DIR] [OUT_DIR]
"""
import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import wave_actuator_ocp as wao

EXAMPLES_DIR = Path(tempfile.gettempdir()) / "wave_actuator_ocp_examples"


def period_mean(t: np.ndarray, u: np.ndarray, start: float, period: float) -> float:
    """Time mean of the samples ``u`` over [start, start + period] (s), trapezoidal."""
    m = (t >= start - 1e-9) & (t <= start + period + 1e-9)
    tt, uu = t[m], u[m]
    return float(np.sum(0.5 * (uu[1:] + uu[:-1]) * np.diff(tt)) / (tt[-1] - tt[0]))


src = Path(sys.argv[1]) if len(sys.argv) > 1 else EXAMPLES_DIR / "case2"
out = Path(sys.argv[2]) if len(sys.argv) > 2 else EXAMPLES_DIR / "resimulated"

pair = wao.read_schedule(src)                          # validated on reading
print(f"{pair.model} variant, {pair.sea}, predicted speed {pair.speed:.4f} m/s "
      "(the mean over a period)")

phase_deg, outlet, inlet = pair.schedule.to_arrays()   # the breakpoints
for ph, o, i in zip(phase_deg, outlet, inlet):
    print(f"  from {ph:7.2f} deg: outlet {o:.0f}, inlet {i:.0f}")

# start at the predicted speed and let the surge equation run
sim = wao.simulate(pair.sea, pair.boat, pair.schedule, speed_m_s=pair.speed, duration_s=40.0)
t, u = sim.t, sim.outputs["speed"]
last = sim.summary["last_period"]                      # the last whole encounter period
first_mean = period_mean(t, u, 0.0, sim.summary["encounter_period_initial_s"])
last_mean = period_mean(t, u, last["start_s"], last["period_s"])
in_last = (t >= last["start_s"]) & (t <= last["start_s"] + last["period_s"])
ripple = 0.5 * (u[in_last].max() - u[in_last].min()) / last_mean
# The speed ripples within each wave period, so only period means compare with the
# prediction. The run starts at the predicted mean speed at phase 0, where the periodic
# orbit's speed is near its crest: the first period's mean is below the prediction and
# approaches it with the surge's time constant (minutes).
closer = abs(last_mean - pair.speed) < abs(first_mean - pair.speed)
print(f"period-mean speed: {first_mean:.4f} m/s over the first encounter period, "
      f"{last_mean:.4f} m/s over the last (from {last['start_s']:.1f} s; "
      f"{100 * (last_mean / pair.speed - 1):+.2f} % from the prediction, "
      f"{'approaching' if closer else 'NOT approaching'} it: the surge settles over minutes, "
      "`wave-ocp verify` runs it to the end)")
print(f"within a period the speed ripples by +-{100 * ripple:.2f} % about its mean, so the "
      f"instantaneous speed at {t[-1]:.0f} s ({u[-1]:.4f} m/s) is not the figure to compare")

fig, axes = plt.subplots(5, 1, figsize=(9, 10), sharex=True)
wao.plot_timeseries(sim, ax=axes, title="re-simulated optimal schedule")
axes[4].axhline(pair.speed, ls="--", color="k", lw=1, label="predicted (period mean)")
axes[4].legend(loc="lower right", fontsize=8)
fig.tight_layout()
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "resimulated.png", dpi=90)
print(f"wrote {out / 'resimulated.png'}")
