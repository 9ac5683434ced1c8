"""``wave-ocp simulate``: forward simulation of one sea state under a valve schedule."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from wave_actuator_ocp.models import Boat, PaperCase
from wave_actuator_ocp.models.errors import InputError, require_range
from wave_actuator_ocp.models.parameters import check_speed
from wave_actuator_ocp.models.waves import MAX_DURATION_S
from wave_actuator_ocp.simulation.plots import plot_timeseries
from wave_actuator_ocp.simulation.valves import PhaseSchedule

from .common import PAPER_VARIANT_TANK, add_hydraulics_arguments, apply_hydraulics, \
    irregular_boat, record_settings, run_record, sea_and_cut, \
    schedule_sea_note, spring_of_policy_file, spring_of_schedule_file
from .hydro_args import add_hydro_arguments, hydro_choice
from .common import (add_model_argument, add_policy_arguments, add_sea_state_arguments,
                     add_spectrum_arguments, parse_float, parse_model, parse_speed,
                     range_note, resolve_sea_state, resolve_spectral_sea)

NAME = "simulate"
HELP = ("simulate one sea state in time (paper valve rule unless --schedule or --policy is "
        "given; --spectrum for an irregular sea)")

COLUMNS = [("zeta_m", "zeta"), ("z_m", "z"), ("zt_m", "zt"), ("Fw_N", "Fw"),
           ("thrust_N", "thrust"), ("speed_m_s", "speed"), ("outlet_open", "u_out"),
           ("inlet_open", "u_in")]
CONSISTENT_EXTRA = [("p_Pa", "p"), ("Q_out_m3_s", "Q_out"), ("Q_in_m3_s", "Q_in"),
                    ("V_j_m_s", "V_j"), ("resistance_N", "resistance")]
PAPER_EXTRA = [("F_r_N", "F_r"), ("V_r_m_s", "V_r"), ("V_drag_m_s", "V_drag")]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """CLI arguments (see the README)."""
    add_sea_state_arguments(p)
    add_spectrum_arguments(p)
    p.add_argument("--speed", help="initial speed U0, m/s, in [0, 30] (default: the "
                   "schedule's start, else the case's, else 1.0; 0.5 in an irregular sea)")
    p.add_argument("--hold-speed", action="store_true", help="keep the speed constant")
    add_model_argument(p, "consistent")
    add_hydro_arguments(p)
    add_hydraulics_arguments(p, optimise=False)
    p.add_argument("--duration", default=None, help="simulated time, s (default 30; an "
                   "irregular sea: its record, 1200, after the ramp and pilot)")
    p.add_argument("--schedule", help="a schedule.csv or events.csv (with its schedule.json "
                   "beside it, for this sea state) instead of the paper rule; with --spectrum "
                   "(or --policy schedule) a time-series schedule.csv or events.csv on the "
                   "realisation's clock")
    add_policy_arguments(p)
    p.add_argument("--out", required=True, help="output directory")


def _schedule(path: str | None, sea) -> tuple[PhaseSchedule, float | None]:
    """The schedule and its stated start speed (m/s; None for the paper rule). A
    ``schedule.csv`` or an ``events.csv`` (the schedule its open/close instants run) must have
    its ``schedule.json`` beside it, made for this sea state."""
    if path is None:
        return PhaseSchedule.paper_rule(), None
    from wave_actuator_ocp.ocp.schedule_io import JSON_NAME, read_events, read_schedule
    from wave_actuator_ocp.simulation.events import EVENTS_NAME
    p = Path(path)
    if p.is_dir():
        p = p / "schedule.csv"
    if p.name not in ("schedule.csv", EVENTS_NAME) or not (p.parent / JSON_NAME).is_file():
        raise InputError("schedule", f"a schedule.csv or {EVENTS_NAME} with its schedule.json "
                         "beside it (as `wave-ocp optimize` writes them; the JSON names the "
                         "sea state)", path)
    pair = read_events(p) if p.name == EVENTS_NAME else read_schedule(p.parent)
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


def _boat(args: argparse.Namespace, case: PaperCase | None, variant: str,
          irregular: bool = False) -> Boat:
    """The boat the Python API builds for this sea (:func:`api.case_boat` of a case, else
    :func:`api.default_boat`) with the hull options, then the tank options applied; the paper
    variant takes the quasi-steady tank only; ``irregular`` (an irregular sea or a causal
    law): the tank said in one printed line (:func:`common.irregular_boat`)."""
    from wave_actuator_ocp.api import case_boat, default_boat
    given = {k: getattr(args, k, None) for k in hydro_choice(args, variant)}
    boat = case_boat(case, **given, variant=variant) if case is not None else \
        default_boat(**given, variant=variant)
    if irregular:
        return irregular_boat(args, boat, "an irregular-sea simulation")
    return apply_hydraulics(args, boat, PAPER_VARIANT_TANK if variant == "paper" else None)


def run(args: argparse.Namespace) -> int:
    """Simulate (:func:`api.simulate`, the Python API's one implementation) and write
    timeseries.csv, summary.json and timeseries.png."""
    from dataclasses import replace

    from wave_actuator_ocp.api import simulate as api_simulate
    from wave_actuator_ocp.result_dir import prepare_out, staged_run
    model = parse_model(args.model)
    spectral = resolve_spectral_sea(args)
    policy = causal_policy(args)
    if spectral is not None or policy is not None:
        if model != "consistent":
            raise InputError("model", "consistent for an irregular sea or a valve law")
        return _run_irregular(args, spectral, policy)
    sea, _, case = resolve_sea_state(args)
    if case is not None:  # the case with --heading, if given
        case = replace(case, heading_deg=sea.heading_deg)
    boat = _boat(args, case, model)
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
    duration = require_range("duration", "30" if args.duration is None else args.duration,
                             0.0, MAX_DURATION_S, True, "s")
    sea.encounter_frequency(speed)
    out = prepare_out(args.out, command="simulate")
    options = {"hold_speed": args.hold_speed} if model == "consistent" else {}
    res = api_simulate(case if case is not None else sea, boat, schedule, model=model,
                       speed_m_s=speed, duration_s=duration, **options)
    if model == "consistent":
        cols = COLUMNS + CONSISTENT_EXTRA
    else:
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
    _print_summary(res.summary, model)
    print(f"wrote {out / 'timeseries.csv'}, {out / 'summary.json'}, {out / 'timeseries.png'}")
    return 0


def _print_summary(s: dict, model: str) -> None:
    """The one-line summary of a regular-wave run."""
    if model == "consistent":
        steady = s["periodic_steady_state"]
        reached = f"reached at t = {steady['from_time_s']:.2f} s" if steady["reached"] \
            else "not reached"
        print(f"final speed {s['final_speed_m_s']:.4f} m/s, mean thrust "
              f"{s['means']['thrust']:.3f} N, energy balance error "
              f"{s['energy_audit']['balance_error_rel']:.2e}; periodic steady state {reached}")
    else:
        print(f"paper reading: cruise speed {s['cruise_speed_m_s']:.3f} m/s, eta "
              f"{100 * s['eta']:.1f} % over {s['counted_cycles']} counted crests "
              f"(drag area C = {s['drag_area_m2']:.4f} m^2, calibrated on Case 2)")


def causal_policy(args: argparse.Namespace):
    """The causal policy of ``--policy`` / ``--policy-file`` (None: the schedule path)."""
    from wave_actuator_ocp.simulation.irregular_io import read_policy_file as read_policy
    from wave_actuator_ocp.simulation.laws import POLICIES, Policy
    name = args.policy
    if name is not None and name not in POLICIES:
        raise InputError("policy", f"one of {', '.join(POLICIES)}", name)
    if args.policy_file is not None:
        pol = read_policy(args.policy_file)
        if name is not None and name != pol.name:
            raise InputError("policy", f"{pol.name} (the law of {args.policy_file})", name)
        return pol
    if name is None or name == "schedule":
        if name == "schedule" and args.schedule is None and args.spectrum is not None:
            raise InputError("schedule", "a time-series schedule.csv with --policy schedule")
        return None if args.spectrum is None else ("schedule" if name else None)
    return Policy.make(name)


def _run_irregular(args: argparse.Namespace, spectral, policy) -> int:
    """An irregular sea (or a regular one under a causal law): one record of the boat's tank
    (:func:`common.run_record`: the whole tank's event-driven simulator by default, the
    fixed-step one with ``--tank quasi-steady``)."""
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S, resolved_record
    from wave_actuator_ocp.simulation.irregular_io import read_any_time_schedule, \
        realised_schedule_files, write_irregular_outputs, write_json, write_text_atomic
    from wave_actuator_ocp.simulation.laws import Policy
    # the tank (printed); an option the tank cannot take refused before --out is made
    if spectral is not None:
        sea, boat = spectral, _boat(args, None, "consistent", irregular=True)
        duration = sea.duration_s
        label = (f"{sea.spectrum} H_m0 = {sea.hm0_m:g} m, T_p = {sea.tp_s:.4g} s, "
                 f"seed {sea.seed}")
    else:
        sea, _, case = resolve_sea_state(args)
        boat = _boat(args, case, "consistent", irregular=True)
        duration = parse_float("duration", "1200" if args.duration is None else args.duration)
        label = f"H = {sea.height:g} m, f = {sea.frequency_hz:g} Hz"
    if not 0 < duration <= MAX_DURATION_S:
        raise InputError("duration", f"in (0, {MAX_DURATION_S:g}] s", duration)
    boat = spring_of_schedule_file(args, spring_of_policy_file(args, boat))
    note = schedule_sea_note(args, sea)
    if note is not None:
        print(note, flush=True)
    speed = parse_speed("speed", DEFAULT_SPEED_M_S if args.speed is None else args.speed)
    sim = record_settings(args, boat)
    sea, cut = sea_and_cut(boat, sea, speed, sim)  # cut to the hull's resolved range, or refused
    if isinstance(policy, Policy) and args.schedule is not None:
        raise InputError("schedule", f"not given with the causal law {policy.name} (it decides "
                         "the openings itself)", args.schedule)
    if policy is None:
        policy = "schedule" if args.schedule is not None else Policy.make("paper-rule")
    if policy == "schedule":
        if args.schedule is None:
            raise InputError("schedule", "a time-series schedule.csv with --policy schedule")
        policy = read_any_time_schedule(args.schedule)
    from wave_actuator_ocp.result_dir import prepare_out, staged_run
    out = prepare_out(args.out, command="simulate")
    res = run_record(boat, sea, policy, speed, sim, cut, duration, args.hold_speed)
    res_dec = res
    every = max(1, int(round(0.05 / res.dt))) if hasattr(res, "speed_window") else 1
    if every > 1:  # the fixed-step simulator's every step: files at about 0.05 s
        from dataclasses import replace
        res_dec = replace(res, t=res.t[::every],
                          outputs={k: v[::every] for k, v in res.outputs.items()})
    with staged_run(out, "simulate") as tmp:
        names = [f.name for f in write_irregular_outputs(res_dec, sea.components, tmp,
                                                         tank=boat.tank)]
        if isinstance(policy, Policy):
            files, keys = realised_schedule_files(res)
            for name, text in files.items():
                write_text_atomic(tmp / name, text)
                names.append(name)
            write_json(tmp / "policy.json", {
                **policy.as_dict(), "c_t_N_per_m": float(boat.tank.stiffness),
                "sea_state": res.summary["sea_state"],
                "mean_speed_m_s": res.summary["mean_speed_m_s"],
                "mean_speed_stderr_m_s": res.summary["mean_speed_stderr_m_s"],
                **keys, **resolved_record(res.summary)})
            names.append("policy.json")
        plot_timeseries(res_dec, tmp / "timeseries.png", f"consistent variant, {label}")
    files = [out / n for n in names]
    _print_irregular(res.summary)
    print("wrote " + ", ".join(str(f) for f in files + [out / "timeseries.png"]))
    return 0


def _print_irregular(s: dict) -> None:
    """The summary lines of an irregular-sea record."""
    ss = s["sea_state"]
    start = f"a {s['ramp_s']:.0f} s ramp" + (f" and a {s['pilot_s']:.0f} s pilot"
                                             if s.get("pilot_s") else "")
    print(f"mean speed {s['mean_speed_m_s']:.4f} +- {s['mean_speed_stderr_m_s']:.4f} m/s "
          f"(1 s.e.) over {s['duration_s']:.0f} s after {start}; H_m0 "
          f"{ss.get('hm0_m', float('nan')):.4g} m "
          f"(realised {ss.get('hm0_realised_m', float('nan')):.4g} m), energy flux "
          f"{ss.get('energy_flux_W_per_m', float('nan')):.4g} W/m; energy balance error "
          f"{s['energy_audit']['balance_error_rel']:.1e}; {s['wall_time_s']:.1f} s wall")
    print(f"stored volume change {s['stored_volume_change_m3']:.4f} m^3 over the record "
          f"({s['stored_volume_thrust_N']:.3g} N of the mean thrust); volume-balanced mean "
          f"speed {s['mean_speed_volume_balanced_m_s']:.4f} m/s")
    note = range_note(s)
    if note:
        print(note)
