"""``wave-ocp simulate``: forward simulation of one sea state under a valve schedule."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from wave_actuator_ocp.models.errors import InputError, require_range
from wave_actuator_ocp.models.parameters import check_speed
from wave_actuator_ocp.simulation.plots import plot_timeseries
from wave_actuator_ocp.simulation.valves import PhaseSchedule

from .common import add_hydraulics_arguments, apply_hydraulics
from .hydro_args import add_hydro_arguments, boat_with_hydro, hydro_choice
from .common import add_model_argument, add_sea_state_arguments, parse_model, parse_speed, \
    resolve_sea_state

NAME = "simulate"
HELP = "simulate one sea state in time (paper valve rule unless --schedule is given)"

COLUMNS = [("zeta_m", "zeta"), ("z_m", "z"), ("zt_m", "zt"), ("Fw_N", "Fw"),
           ("thrust_N", "thrust"), ("speed_m_s", "speed"), ("outlet_open", "u_out"),
           ("inlet_open", "u_in")]
CONSISTENT_EXTRA = [("p_Pa", "p"), ("Q_out_m3_s", "Q_out"), ("Q_in_m3_s", "Q_in"),
                    ("V_j_m_s", "V_j"), ("resistance_N", "resistance")]
PAPER_EXTRA = [("F_r_N", "F_r"), ("V_r_m_s", "V_r"), ("V_drag_m_s", "V_drag")]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """CLI arguments (see the README)."""
    add_sea_state_arguments(p)
    p.add_argument("--speed", help="initial speed U0, m/s, in [0, 30] (default: the "
                   "schedule's start, else the case's, else 1.0)")
    p.add_argument("--hold-speed", action="store_true", help="keep the speed constant")
    add_model_argument(p, "consistent")
    add_hydro_arguments(p)
    add_hydraulics_arguments(p, optimise=False)
    p.add_argument("--duration", default="30", help="simulated time, s (default 30)")
    p.add_argument("--schedule", help="a schedule.csv (with its schedule.json beside it, for "
                   "this sea state) instead of the paper rule")
    p.add_argument("--out", required=True, help="output directory")


def _schedule(path: str | None, sea) -> tuple[PhaseSchedule, float | None]:
    """The schedule and its stated start speed (m/s; None for the paper rule). A
    ``schedule.csv`` must have its ``schedule.json`` beside it, made for this sea state."""
    if path is None:
        return PhaseSchedule.paper_rule(), None
    from wave_actuator_ocp.ocp.schedule_io import JSON_NAME, read_schedule
    p = Path(path)
    if p.is_dir():
        p = p / "schedule.csv"
    if p.name != "schedule.csv" or not (p.parent / JSON_NAME).is_file():
        raise InputError("schedule", "a schedule.csv with its schedule.json beside it (as "
                         "`wave-ocp optimize` writes them; the JSON names the sea state)", path)
    pair = read_schedule(p.parent)
    mine, theirs = sea.as_dict(), pair.sea.as_dict()
    keys = ("height_m", "frequency_hz", "heading_deg")
    if any(abs(mine[k] - theirs[k]) > 1e-9 * max(1.0, abs(theirs[k])) for k in keys):
        raise InputError("schedule", "a schedule made for this sea state (it is for H = "
                         f"{pair.sea.height:g} m, f = {pair.sea.frequency_hz:g} Hz, heading "
                         f"{pair.sea.heading_deg:g} deg)", path)
    if pair.model != "consistent":
        raise InputError("schedule", "a consistent-variant schedule", pair.model)
    start = pair.data.get("initial_speed_m_s", pair.speed)
    return pair.schedule, check_speed("schedule.json initial_speed_m_s", start)


def run(args: argparse.Namespace) -> int:
    """Simulate and write timeseries.csv, summary.json and timeseries.png."""
    from wave_actuator_ocp.result_dir import prepare_out, staged_run
    model = parse_model(args.model)
    sea, boat, case = resolve_sea_state(args)
    boat = boat_with_hydro(boat, hydro_choice(args, model))
    boat = apply_hydraulics(args, boat)
    if args.schedule is not None and model != "consistent":
        raise InputError("schedule", "only with --model consistent (the paper variant "
                         "uses the paper's own valve rule)", args.schedule)
    schedule, sched_speed = _schedule(args.schedule, sea) if model == "consistent" \
        else (None, None)
    if args.speed is not None:
        speed = parse_speed("speed", args.speed)
    elif sched_speed is not None:
        speed = sched_speed
    elif case is not None:
        speed = case.initial_speed
    else:
        speed = 1.0
    duration = require_range("duration", args.duration, 0.0, 36000.0, True, "s")
    sea.encounter_frequency(speed)
    out = prepare_out(args.out, command="simulate")
    if model == "consistent":
        from wave_actuator_ocp.simulation.consistent import simulate
        res = simulate(boat, sea, schedule, speed=speed,
                       hold_speed=args.hold_speed, duration=duration)
        cols = COLUMNS + CONSISTENT_EXTRA
    else:
        from wave_actuator_ocp.simulation.paper import simulate_paper_cli
        res = simulate_paper_cli(boat, sea, speed, duration,
                                 counted_cycles=case.counted_cycles if case else None)
        res.outputs.setdefault("speed", res.outputs["V_drag"])
        res.outputs.setdefault("thrust", res.outputs["F_r"])
        res.outputs.setdefault("u_out", res.outputs.get("gate", 0 * res.t))
        res.outputs.setdefault("u_in", 1.0 - res.outputs["u_out"])
        cols = COLUMNS + PAPER_EXTRA
    label = f"case {case.number}" if case else f"H = {sea.height:g} m, f = {sea.frequency_hz:g} Hz"
    with staged_run(out, "simulate") as tmp:
        res.write_csv(tmp / "timeseries.csv", cols)
        (tmp / "summary.json").write_text(json.dumps(res.summary, indent=2, default=float))
        plot_timeseries(res, tmp / "timeseries.png", f"{model} variant, {label}")
    s = res.summary
    if model == "consistent":
        print(f"final speed {s['final_speed_m_s']:.4f} m/s, mean thrust "
              f"{s['means']['thrust']:.3f} N, energy balance error "
              f"{s['energy_audit']['balance_error_rel']:.2e}; periodic steady state "
              f"{'reached at t = %.2f s' % s['periodic_steady_state']['from_time_s'] if s['periodic_steady_state']['reached'] else 'not reached'}")
    else:
        print(f"paper reading: cruise speed {s['cruise_speed_m_s']:.3f} m/s, eta "
              f"{100 * s['eta']:.1f} % over {s['counted_cycles']} counted crests "
              f"(drag area C = {s['drag_area_m2']:.4f} m^2, calibrated on Case 2)")
    print(f"wrote {out / 'timeseries.csv'}, {out / 'summary.json'}, {out / 'timeseries.png'}")
    return 0
