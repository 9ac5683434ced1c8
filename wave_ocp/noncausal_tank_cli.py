"""``wave-ocp optimize --spectrum ... [--policy schedule]`` with the whole tank: the non-causal
optimum over the realisation with water columns (:mod:`ocp.noncausal_tank`), exported as an
on/off schedule with its ``events.csv``, and its verification. The quasi-steady tank's is
:func:`wave_ocp.horizon_cli.optimize_horizon` (``--tank quasi-steady``)."""
from __future__ import annotations

import argparse
from dataclasses import asdict
from pathlib import Path
from typing import Callable

from wave_actuator_ocp.models.errors import InputError

#: ``kind`` of a whole-tank non-causal schedule.json (a time series, as the quasi-steady one).
KIND = "non-causal time series over the realisation (whole tank)"


def _start_up(args: argparse.Namespace) -> tuple[float, float]:
    """(ramp, pilot) s: ``--ramp`` / ``--pilot``, else the whole tank's record's own."""
    from wave_actuator_ocp.simulation.irregular_record import TANK_PILOT_S, TANK_RAMP_S

    from .common import parse_float
    out = []
    for name, default in (("ramp", TANK_RAMP_S), ("pilot", TANK_PILOT_S)):
        v = getattr(args, name, None)
        val = default if v is None else parse_float(name, v)
        if not 0.0 <= val <= 3600.0:
            raise InputError(name, "in [0, 3600] s", v)
        out.append(float(val))
    return out[0], out[1]


def optimize_noncausal_tank(args: argparse.Namespace, sea, boat, out: Path,
                            get_start: Callable[[], tuple]) -> int:
    """The whole tank's non-causal optimum over ``sea`` (already cut to the hull's resolved
    range) for ``boat`` (``boat.tank.inertial``), written into ``out`` (prepared and locked for
    ``optimize``).

    Parameters
    ----------
    args : argparse.Namespace
        The ``optimize`` options (``--window``, ``--overlap``, ``--fixed-point-iterations``,
        ``--max-iter``, ``--ramp``, ``--pilot``).
    sea : Sea
        The realisation as the hull meets it from the start speed.
    boat : Boat
        The boat with the whole tank and the tank options applied.
    out : Path
        The output directory.
    get_start : callable
        Called once the options are validated: (start law :class:`simulation.laws.Policy`,
        where it comes from (text), the boat with the start law's spring c_t).

    Returns
    -------
    int
        0 with schedule.csv, events.csv (every opening 0 or 1), schedule.json, sea.csv,
        summary.json (the re-simulation from the events); 1 when a window's NLP did not
        converge (failed.json, no schedule written).
    """
    from wave_actuator_ocp.models.hull import hydrodynamics_record
    from wave_actuator_ocp.ocp.noncausal_tank import ITERATIONS, OVERLAP_S, WINDOW_S, \
        non_causal_tank
    from wave_actuator_ocp.result_dir import staged_run
    from wave_actuator_ocp.simulation.irregular import resolved_record
    from wave_actuator_ocp.simulation.irregular_io import (series_events_record,
                                                           time_schedule_csv_text,
                                                           write_irregular_outputs, write_json,
                                                           write_text_atomic)
    from wave_actuator_ocp.simulation.irregular_tank import CONTROL_DT

    from .common import range_note, tank_line
    from .horizon_cli import non_causal_summary_line, window_options, window_progress, \
        write_failed
    horizon = float(getattr(sea, "duration_s", 0.0) or 0.0)
    if not horizon > 0:
        raise InputError("duration", "> 0 s (the horizon)", horizon)
    ramp_s, pilot_s = _start_up(args)
    window, overlap, iters, max_iter = window_options(args, WINDOW_S, OVERLAP_S, ITERATIONS)
    start, how, boat = get_start()
    print(f"start law {start.name} {start.as_dict()['parameters']} {how}; spring c_t "
          f"{boat.tank.stiffness:.4g} N/m", flush=True)

    progress = window_progress
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S
    speed = float(getattr(args, "speed", None) or DEFAULT_SPEED_M_S)
    nc = non_causal_tank(boat, sea, start, speed=speed, duration=horizon, ramp_s=ramp_s,
                         pilot_s=pilot_s, window_s=window, overlap_s=overlap,
                         iterations=iters, max_iter=max_iter, progress=progress)
    res, causal = nc.result.summary, nc.causal.summary
    solver = nc.as_dict()
    solver.pop("window_reports", None)
    data = {
        "model": "consistent", "kind": KIND,
        "hydrodynamics": hydrodynamics_record(boat.hull), "tank": tank_line(boat),
        "tank_parameters": asdict(boat.tank),
        "sea_state": res["sea_state"],
        "cruise_speed_m_s": res["mean_speed_m_s"],
        "cruise_speed_stderr_m_s": res["mean_speed_stderr_m_s"],
        "status": nc.status,
        "start_policy": {**start.as_dict(), "mean_speed_m_s": causal["mean_speed_m_s"],
                         "mean_speed_stderr_m_s": causal["mean_speed_stderr_m_s"],
                         "stored_volume_change_m3": causal["stored_volume_change_m3"]},
        "stored_volume_change_m3": res["stored_volume_change_m3"],
        "initial_speed_m_s": speed, "duration_s": horizon,
        "record_s": res["duration_s"], "ramp_s": ramp_s, "pilot_s": pilot_s,
        "dt_s": CONTROL_DT, "degree": nc.degree, "solver": solver, **resolved_record(res),
    }
    summary_line = non_causal_summary_line(nc, solver["solves"], f" on a {nc.dt:g} s grid")
    if not nc.success:
        return write_failed(out, sea, data, nc.status, summary_line)
    end_s = ramp_s + pilot_s + res["duration_s"]
    events_text, events_keys = series_events_record(nc.schedule, end_s)
    if events_text is None:  # the driver exports on/off openings only
        raise AssertionError("the whole tank's non-causal schedule is not on/off")
    data.update(events_keys)
    with staged_run(out, "optimize") as tmp:
        write_irregular_outputs(nc.result, sea.components, tmp, tank=boat.tank)
        write_text_atomic(tmp / "schedule.csv", time_schedule_csv_text(nc.schedule))
        write_text_atomic(tmp / "events.csv", events_text)
        write_json(tmp / "schedule.json", data)
    print(f"non-causal optimum over {horizon:g} s: {summary_line}")
    relaxed = solver.get("relaxed_mean_thrust_N")
    print(f"  mean thrust: relaxed OCPs {relaxed:.4g} N (their own, not a bound), on/off "
          f"{solver['on_off_mean_thrust_N']:.4g} N, start law {solver['start_mean_thrust_N']:.4g}"
          f" N; {solver['chatter'].get('short_pulses', 0)} pulses shorter than "
          f"{solver['chatter'].get('threshold_s', 0):g} s left")
    if range_note(res):
        print(range_note(res))
    print(f"wrote {out / 'schedule.csv'}, {out / 'events.csv'}, {out / 'schedule.json'}, "
          f"{out / 'sea.csv'}, {out / 'summary.json'}")
    return 0
