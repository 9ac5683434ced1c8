"""``wave-ocp optimize --spectrum ...`` (default ``--policy schedule``): the non-causal optimum
over the realisation, exported as a time-series schedule, and its verification."""
from __future__ import annotations

import argparse
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.errors import InputError

#: Collocation intervals per encounter period at the spectral peak (the scaling benchmark).
INTERVALS_PER_PERIOD = 40


def peak_encounter_period(sea, speed: float) -> float:
    """2 pi / omega_e of the most energetic component at ``speed`` (m/s), s."""
    c = sea.components
    i = int(np.argmax(c.amplitude_m))
    we = c.omega[i] - c.wavenumber[i] * c.cos_direction[i] * speed
    return 2.0 * math.pi / abs(we)


def optimize_horizon(args: argparse.Namespace, sea, boat, out: Path) -> int:
    """Solve, write schedule.csv / schedule.json / sea.csv, verify in the same realisation."""
    from wave_actuator_ocp.ocp.horizon import horizon_cruise_speed
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    from wave_actuator_ocp.simulation.irregular_io import (sea_csv_text, time_schedule_csv_text,
                                                           write_json, write_text_atomic)
    horizon = float(getattr(sea, "duration_s", 0.0) or 0.0)
    if getattr(args, "duration", None) is not None:
        horizon = float(args.duration)
    if not horizon > 0:
        raise InputError("duration", "> 0 s (the horizon)", horizon)
    from wave_actuator_ocp.simulation.irregular import default_step
    # intervals of the simulator's control step: the optimum can switch wherever a causal law
    # sampled by the simulator can
    n = max(2, int(math.ceil(horizon / default_step(sea.components))))
    max_iter = int(getattr(args, "max_iter", 500) or 500)
    cruise = horizon_cruise_speed(boat, sea, horizon, n, max_iter=max_iter)
    sol = cruise.solution
    figures = sea.figures(boat.water.density) if hasattr(sea, "figures") else sea.as_dict()
    from wave_actuator_ocp.models.hull import hydrodynamics_record
    data = {
        "model": "consistent", "kind": "non-causal time series over the realisation",
        "hydrodynamics": hydrodynamics_record(boat.hull),
        "sea_state": figures, "cruise_speed_m_s": cruise.speed,
        "mean_thrust_N": sol.mean_thrust_N, "horizon_s": horizon, "intervals": n,
        "degree": sol.degree, "zt0_m": float(sol.zt[0]),
        "solver": {"status": sol.status, "success": cruise.success,
                   "iterations": [s.iterations for s in cruise.solves],
                   "speeds_m_s": [s.speed for s in cruise.solves],
                   "solve_time_s": [s.solve_time_s for s in cruise.solves],
                   "variables": sol.variables},
    }
    from wave_actuator_ocp.result_dir import staged_run
    if not cruise.success:
        with staged_run(out, "optimize") as tmp:
            write_text_atomic(tmp / "sea.csv", sea_csv_text(sea.components))
            write_json(tmp / "failed.json", data)
        print(f"not converged ({sol.status}): no schedule written; see {out / 'failed.json'}")
        return 1
    sched = TimeSchedule(sol.time_s, sol.outlet, sol.inlet)
    with staged_run(out, "optimize") as tmp:
        write_text_atomic(tmp / "sea.csv", sea_csv_text(sea.components))
        write_text_atomic(tmp / "schedule.csv", time_schedule_csv_text(sched))
        write_json(tmp / "schedule.json", data)
    print(f"non-causal optimum over {horizon:g} s ({n} intervals): mean speed "
          f"{cruise.speed:.4f} m/s (mean thrust {sol.mean_thrust_N:.4g} N = R(U)); "
          f"{len(cruise.solves)} solves, {sum(s.solve_time_s for s in cruise.solves):.1f} s")
    print(f"wrote {out / 'schedule.csv'}, {out / 'schedule.json'}, {out / 'sea.csv'}")
    return 0


def boat_of_record(rec) -> "Boat":
    """The default boat with the hull a result file records (``hydrodynamics`` block)."""
    from wave_actuator_ocp.models import Boat
    boat = Boat()
    if isinstance(rec, dict):
        from wave_actuator_ocp.models.hull import hull_for
        hull = "default" if rec.get("hull") in (None, "paper") else str(rec["hull"])
        boat = replace(boat, hull=hull_for(str(rec["hydrodynamics"]), str(rec["plate_force"]),
                                           hull, boat.hull, boat.water))
    return boat


def is_policy_dir(out_dir) -> bool:
    """True for a directory holding a causal law's policy.json with its sea.csv."""
    d = Path(out_dir)
    return (d / "policy.json").is_file() and (d / "sea.csv").is_file() and \
        (d / "summary.json").is_file()


def verify_policy(out: Path, tolerance: float = 0.01) -> dict:
    """Re-simulate a causal law (policy.json) in its realisation rebuilt from sea.csv, with the
    record's settings (summary.json): the mean speed must be the recorded one."""
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.irregular_io import read_sea_csv
    from wave_actuator_ocp.simulation.laws import read_policy
    summ = json.loads((out / "summary.json").read_text())
    pol = read_policy(out / "policy.json")
    sea = read_sea_csv(out / "sea.csv")
    boat = boat_of_record(summ.get("hydrodynamics"))
    res = simulate_irregular(boat, sea, pol, speed=float(summ["initial_speed_m_s"]),
                             duration=float(summ["duration_s"]),
                             hold_speed=bool(summ["hold_speed"]), ramp_s=float(summ["ramp_s"]),
                             pilot_s=float(summ["pilot_s"]), dt=float(summ["dt_s"]))
    u, ref = res.summary["mean_speed_m_s"], float(summ["mean_speed_m_s"])
    err = abs(u - ref) / max(abs(ref), 1e-9)
    checks = {"mean_speed": {"simulated_m_s": u, "recorded_m_s": ref, "rel_error": err,
                             "stderr_m_s": res.summary["mean_speed_stderr_m_s"],
                             "ok": bool(err <= tolerance)}}
    return {"passed": checks["mean_speed"]["ok"], "tolerance": tolerance, "checks": checks}


def is_time_series(out_dir) -> bool:
    """True for a directory holding a non-causal time-series schedule (schedule.json kind)."""
    p = Path(out_dir) / "schedule.json"
    try:
        return str(json.loads(p.read_text()).get("kind", "")).startswith("non-causal")
    except (OSError, ValueError, AttributeError):
        return False


def verify_horizon(out: Path, tolerance: float = 0.01) -> dict:
    """Re-simulate a non-causal schedule in its realisation (rebuilt from sea.csv) at the
    cruise speed held: its mean thrust must equal R(U) and the OCP's mean thrust within
    ``tolerance`` (relative to R). A run with surge from that speed is reported beside."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.resistance import resistance
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.irregular_io import read_sea_csv, read_time_schedule
    data = json.loads((out / "schedule.json").read_text())
    sea = read_sea_csv(out / "sea.csv")
    sched = read_time_schedule(out / "schedule.csv")
    boat = Boat()
    boat = boat_of_record(data.get("hydrodynamics"))
    u = float(data["cruise_speed_m_s"])
    horizon = float(data["horizon_s"])
    dt = horizon / int(data["intervals"]) / 4
    held = simulate_irregular(boat, sea, sched, speed=u, hold_speed=True, duration=horizon,
                              ramp_s=0.0, pilot_s=0.0, dt=dt, zt0=float(data["zt0_m"]))
    surge = simulate_irregular(boat, sea, sched, speed=u, duration=horizon, ramp_s=0.0,
                               pilot_s=0.0, dt=dt, zt0=float(data["zt0_m"]))
    r = float(resistance(boat, u))
    t = held.summary["means"]["thrust"]
    checks = {
        "thrust_vs_resistance": {"mean_thrust_N": t, "resistance_N": r,
                                 "rel_error": abs(t - r) / r},
        "mean_thrust_vs_ocp": {"simulated_N": t, "ocp_N": data["mean_thrust_N"],
                               "rel_error": abs(t - data["mean_thrust_N"]) / abs(r)},
        "mean_speed_with_surge": {"simulated_m_s": surge.summary["mean_speed_m_s"],
                                  "stderr_m_s": surge.summary["mean_speed_stderr_m_s"],
                                  "cruise_speed_m_s": u,
                                  "rel_error": abs(surge.summary["mean_speed_m_s"] - u) / u},
    }
    for c in checks.values():
        c["ok"] = bool(c["rel_error"] <= tolerance)
    # The optimum is timed for the held speed: with surge the boat's position drifts from
    # U t (speed fluctuations over tens of seconds), the phases it meets shift by k times the
    # drift and the timed schedule loses its timing. Reported, not a pass criterion.
    sc = checks["mean_speed_with_surge"]
    sc["counted"] = False
    drift = surge.outputs["x"] - u * surge.t
    sc["position_drift_max_m"] = float(np.max(np.abs(drift)))
    sc["note"] = (f"timed for the held speed; position drift up to "
                  f"{sc['position_drift_max_m']:.2f} m")
    passed = all(c["ok"] for c in checks.values() if c.get("counted", True))
    return {"passed": passed, "tolerance": tolerance, "checks": checks}
