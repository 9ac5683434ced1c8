"""``wave-ocp simulate``: forward simulation of one sea state under a valve schedule."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.simulation.plots import plot_timeseries
from wave_actuator_ocp.simulation.valves import PhaseSchedule

from .hydro_args import add_hydro_arguments, boat_with_hydro, hydro_choice
from .common import add_model_argument, add_sea_state_arguments, parse_float, parse_model, \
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
    p.add_argument("--speed", help="initial speed U0, m/s (default: the case's, else 1.0)")
    p.add_argument("--hold-speed", action="store_true", help="keep the speed constant")
    add_model_argument(p, "consistent")
    add_hydro_arguments(p)
    p.add_argument("--duration", default="30", help="simulated time, s (default 30)")
    p.add_argument("--schedule",
                   help="a schedule.csv (docs/model.md §7) instead of the paper rule")
    p.add_argument("--out", required=True, help="output directory")


def _schedule(path: str | None) -> PhaseSchedule:
    if path is None:
        return PhaseSchedule.paper_rule()
    from wave_actuator_ocp.ocp.schedule_io import read_schedule_csv  # docs/model.md §7
    return read_schedule_csv(Path(path))


def run(args: argparse.Namespace) -> int:
    """Simulate and write timeseries.csv, summary.json and timeseries.png."""
    model = parse_model(args.model)
    sea, boat, case = resolve_sea_state(args)
    boat = boat_with_hydro(boat, hydro_choice(args, model))
    speed = case.initial_speed if (case and args.speed is None) else \
        parse_float("speed", 1.0 if args.speed is None else args.speed)
    duration = parse_float("duration", args.duration)
    if not 0 < duration <= 36000:
        raise InputError("duration", "in (0, 36000] s", args.duration)
    sea.encounter_frequency(speed)
    out = Path(args.out)
    if model == "consistent":
        from wave_actuator_ocp.simulation.consistent import simulate
        res = simulate(boat, sea, _schedule(args.schedule), speed=speed,
                       hold_speed=args.hold_speed, duration=duration)
        cols = COLUMNS + CONSISTENT_EXTRA
    else:
        if args.schedule is not None:
            raise InputError("schedule", "only with --model consistent (the paper variant "
                             "uses the paper's own valve rule)")
        from wave_actuator_ocp.simulation.paper import simulate_paper_cli
        res = simulate_paper_cli(boat, sea, speed, duration,
                                 counted_cycles=case.counted_cycles if case else None)
        res.outputs.setdefault("speed", res.outputs["V_drag"])
        res.outputs.setdefault("thrust", res.outputs["F_r"])
        res.outputs.setdefault("u_out", res.outputs.get("gate", 0 * res.t))
        res.outputs.setdefault("u_in", 1.0 - res.outputs["u_out"])
        cols = COLUMNS + PAPER_EXTRA
    out.mkdir(parents=True, exist_ok=True)
    res.write_csv(out / "timeseries.csv", cols)
    (out / "summary.json").write_text(json.dumps(res.summary, indent=2, default=float))
    label = f"case {case.number}" if case else f"H = {sea.height:g} m, f = {sea.frequency_hz:g} Hz"
    plot_timeseries(res, out / "timeseries.png", f"{model} variant, {label}")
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
