"""Fake optimisers for the sweep tests (module-level, so processes and Dask can pickle them).

Results are a deterministic function of the sea state; ``H = 0.75 m`` fails with an IPOPT-like
status, ``H = 0.5 m`` fails only when cold-started, and ``H = 1.75 m`` raises. ``SWEEP_FAKE_SLEEP`` (s) slows each solve down and
``SWEEP_FAKE_LOG`` names a file each solve appends its key to.
"""
from __future__ import annotations

import json
import os
import time

from wave_actuator_ocp.studies.sweep import Outcome, Task


def fake_solve(task: Task) -> Outcome:
    """A fake solve: U = 0.1 H + f (m/s), warm start = that speed."""
    p = task.point
    delay = float(os.environ.get("SWEEP_FAKE_SLEEP", "0"))
    if delay:
        time.sleep(delay)
    log = os.environ.get("SWEEP_FAKE_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(p.key + "\n")
    if abs(p.height_m - 1.75) < 1e-9:
        raise RuntimeError("fake solver crashed")
    if abs(p.height_m - 0.75) < 1e-9 or (abs(p.height_m - 0.5) < 1e-9
                                         and task.warm_start is None):
        return Outcome({"status": "Infeasible_Problem_Detected", "verified": False,
                        "iterations": 3000.0})
    u = 0.1 * p.height_m + p.frequency_hz
    row = {"status": "optimal", "verified": True, "cruise_speed_m_s": u, "c_t_N_m": 100.0 * p.height_m,
           "nozzle_radius_m": 0.1, "mean_thrust_N": 10.0 * u, "absorbed_power_W": 100.0 * u,
           "iterations": 5.0 if task.warm_start is not None else 20.0,
           "upper_bound_speed_m_s": 1.1 * u, "gap_pct": 100.0 / 11.0}
    files = {"schedule.csv": b"time_s,phase_deg,outlet_open,inlet_open\n0,0,1,0\n",
             "schedule.json": json.dumps({"cruise_speed_m_s": u}).encode()}
    return Outcome(row, files, {"speed": u, "from": p.key})


def fake_site_solve(task: Task) -> Outcome:
    """A fake periodic optimum of a site's bin: the spring tuned to the wave period,
    U(c) = 0.1 H exp(-(log10 c - log10 c*)^2 / 0.1), c* = 1e6 T^2 N/m (free spring: c*);
    a bin with f > 0.4 Hz fails (an IPOPT-like status)."""
    import math
    p = task.point
    if p.frequency_hz > 0.4:
        return Outcome({"status": "Maximum_Iterations_Exceeded", "verified": False})
    lo, hi = task.study.config.c_t_bounds
    best = 1e6 / p.frequency_hz**2
    c = best if lo != hi else lo
    u = 0.1 * p.height_m * math.exp(-(math.log10(c) - math.log10(best)) ** 2 / 0.1)
    row = {"status": "optimal", "verified": True, "cruise_speed_m_s": u, "c_t_N_m": c,
           "nozzle_radius_m": 0.1, "iterations": 5.0}
    return Outcome(row, {"schedule.json": json.dumps({"cruise_speed_m_s": u}).encode()})


def fake_site_solve_local(task: Task) -> Outcome:
    """As :func:`fake_site_solve`, but the free-spring solve lands on a local optimum: a spring
    1.6 times the best, so some fixed springs beat it."""
    lo, hi = task.study.config.c_t_bounds
    out = fake_site_solve(task)
    if lo != hi and out.row.get("status") == "optimal":
        import math
        best = 1e6 / task.point.frequency_hz**2
        c = 1.6 * best
        u = 0.1 * task.point.height_m * math.exp(-math.log10(1.6) ** 2 / 0.1)
        out.row.update(cruise_speed_m_s=u, c_t_N_m=c)
    return out


class _FakeRecord:
    def __init__(self, summary: dict) -> None:
        self.summary = summary


#: The fake irregular record's speed over the fake regular optimum's (:func:`fake_simulate_record`).
FAKE_IRREGULAR_RATIO = 0.8


def fake_simulate_record(boat, sea, policy, speed=0.5, duration=None, **kw):
    """A fake check-valve record of a site's bin: :data:`FAKE_IRREGULAR_RATIO` times
    :func:`fake_site_solve`'s U(c) of the energy-equivalent regular wave (H_m0 / sqrt 2 at
    T_e), standard error 1 mm/s; a sea of H_m0 = 0.6 m with seed ``SITE_FAKE_FAIL_SEED``
    (environment) raises; ``SITE_FAKE_SEED_SCATTER`` = e scales seed k's speed by
    1 + e (k - 1). ``SWEEP_FAKE_LOG`` names a file each call appends a line to."""
    import math
    log = os.environ.get("SWEEP_FAKE_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(f"{sea.hm0_m} {sea.seed} {boat.tank.stiffness}\n")
    fail = os.environ.get("SITE_FAKE_FAIL_SEED")
    if fail and abs(sea.hm0_m - 0.6) < 1e-9 and sea.seed == int(fail):
        raise RuntimeError("fake simulator diverged")
    f = 1.0 / sea.te_requested_s
    best = 1e6 / f**2
    c = boat.tank.stiffness
    u = 0.1 * sea.hm0_m / math.sqrt(2.0) * math.exp(-(math.log10(c) - math.log10(best)) ** 2
                                                   / 0.1)
    u *= 1.0 + float(os.environ.get("SITE_FAKE_SEED_SCATTER", "0")) * (sea.seed - 1)
    return _FakeRecord({"mean_speed_m_s": FAKE_IRREGULAR_RATIO * u,
                        "mean_speed_stderr_m_s": 0.001, "capture_width_m": 0.01,
                        "energy_audit": {"balance_error_rel": 1e-12}, "wall_time_s": 0.0})
