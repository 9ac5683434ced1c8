"""``wave-ocp optimize``: periodic optimal valve timing (and spring, nozzle) for a sea state."""
from __future__ import annotations

import argparse
from dataclasses import replace

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import hydrodynamics_record
from wave_actuator_ocp.ocp.collocation import SCHEMES
from wave_actuator_ocp.ocp.config import OBJECTIVES, OcpConfig
from wave_actuator_ocp.ocp.objectives import fixed_speed_objectives, get_objective
from wave_actuator_ocp.ocp.solver_options import check_solver_options, parse_assignment

from .common import PAPER_VARIANT_TANK, add_hydraulics_arguments, apply_hydraulics, \
    c_t_bounds
from .hydro_args import add_hydro_arguments, hydro_choice
from .common import (add_model_argument, add_policy_arguments, add_sea_state_arguments,
                     add_spectrum_arguments, parse_model, parse_speed, resolve_sea_state)

NAME = "optimize"
HELP = ("optimise the valve timing, c_t (and the nozzle) over one encounter period; writes "
        "schedule.csv/.json, solution.csv/.png")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the command."""
    add_sea_state_arguments(p)
    add_model_argument(p, "consistent")
    add_hydro_arguments(p)
    p.add_argument("--objective", default="speed", help=f"one of {', '.join(OBJECTIVES)}")
    p.add_argument("--speed", default=None,
                   help="speed U, m/s: fixed speed of the thrust/power objectives and the "
                        "paper variant's forcing speed (default: the case's initial speed, "
                        "else 4 kn = 2.058 m/s)")
    p.add_argument("--initial-speed", default=None,
                   help="start of the surge from which the cruise speed must be reached, m/s "
                        "(default: the case's initial speed, else 0 = rest)")
    p.add_argument("--no-cap-search", action="store_true",
                   help="when the periodic optimum is not reached from the start, report it "
                        "(status unreachable, exit 1) without searching for the best cruise "
                        "speed below it")
    p.add_argument("--optimize-nozzle", action="store_true",
                   help="also optimise the nozzle radius (bounds 0.05-0.5 m)")
    p.add_argument("--intervals", default="100", help="collocation intervals (even)")
    p.add_argument("--degree", default="3", help="collocation degree")
    p.add_argument("--scheme", default="radau", help=f"one of {', '.join(SCHEMES)}")
    p.add_argument("--max-iter", default="1000", help="IPOPT iteration limit per solve")
    p.add_argument("--starts", default="auto", help="whole tank: auto (the check-valve seed's "
                   "polish; the outer-convexified relaxed start too if that fails or ends "
                   "below the seed), seed, all (both, the best kept) or relaxed (the former "
                   "fractional-opening collocation alone, for comparison)")
    p.add_argument("--ipopt-option", action="append", default=[], metavar="NAME=VALUE",
                   help="an IPOPT option for every solve, over the defaults and --max-iter "
                        "(repeatable; e.g. mu_strategy=monotone, ipopt.NAME for any other)")
    add_hydraulics_arguments(p, optimise=True)
    p.add_argument("--out", required=True, help="output directory")
    add_spectrum_arguments(p, duration=True)
    add_policy_arguments(p)
    p.add_argument("--realisations", default=None,
                   help="realisations the causal law is tuned on (default 2)")
    p.add_argument("--tune-duration", default=None,
                   help="record of each tuning realisation, s (default 300)")
    p.add_argument("--max-evals", default=None, help="simulations the tuning may spend "
                   "(default 30)")
    p.add_argument("--start-policy", default=None, help="non-causal optimum: the causal law "
                   "it starts from, tuned first unless --policy-file (default check-valve)")
    p.add_argument("--window", default=None, help="non-causal optimum: window kept per NLP, "
                   "s (default 40, whole simulator chunks)")
    p.add_argument("--overlap", default=None, help="non-causal optimum: planned beyond each "
                   "window, s (default 5)")
    p.add_argument("--fixed-point-iterations", default=None, help="non-causal optimum: most "
                   "path iterations per window (default 3)")


def _int(field: str, value: str, lo: int, hi: int) -> int:
    try:
        n = int(str(value).strip())
    except ValueError:
        raise InputError(field, f"an integer in [{lo}, {hi}]", value) from None
    if not lo <= n <= hi:
        raise InputError(field, f"an integer in [{lo}, {hi}]", n)
    return n


def _ipopt_options(assignments: list[str]) -> dict:
    """``--ipopt-option NAME=VALUE`` (repeated) as validated IPOPT options."""
    options: dict = {}
    for text in assignments:
        name, value = parse_assignment("ipopt-option", text)
        if name in options:
            raise InputError(f"ipopt-option {name}", "given once", text)
        options[name] = value
    return dict(check_solver_options(options, "ipopt-option"))


def _check_applicable(args: argparse.Namespace, variant: str) -> None:
    """Options that would be silently ignored are errors."""
    free = not get_objective(args.objective).fixed_speed
    if free and variant == "consistent" and args.speed is not None:
        raise InputError("speed", f"given only with --objective "
                         f"{'|'.join(fixed_speed_objectives())} or --model paper (the "
                         f"{args.objective} objective optimises the speed)", args.speed)
    if args.optimize_nozzle and variant == "paper":
        raise InputError("optimize-nozzle", "used only with --model consistent (the paper "
                         "variant's nozzle is fixed)", "--model paper")
    if args.initial_speed is not None and not (variant == "consistent" and free):
        raise InputError("initial-speed", "used only with --model consistent --objective "
                         "speed (the start of the surge to the cruise speed)",
                         args.initial_speed)


def run(args: argparse.Namespace) -> int:
    """Optimise (:func:`api.optimize_request`, the Python API's one implementation), write the
    files; exit 1 unless IPOPT converged and (speed objective) the periodic optimum is a
    cruise speed reached from the start."""
    from wave_actuator_ocp.api import case_boat, default_boat, optimize_request
    from wave_actuator_ocp.ocp.optimize import write_outputs
    from wave_actuator_ocp.ocp.reach import CAP_STEPS, Reach, outcome_status
    from wave_actuator_ocp.result_dir import prepare_out
    from .irregular_cli import is_irregular, optimize_irregular
    if is_irregular(args):
        if args.ipopt_option:  # the irregular paths keep their own IPOPT settings
            raise InputError("ipopt-option", "used only with the periodic OCP (a regular "
                             "wave, no --spectrum or causal --policy)", args.ipopt_option[0])
        return optimize_irregular(args)
    if not getattr(args, "no_plot", False):  # solution.png is drawn at the end
        from wave_actuator_ocp.simulation.plots import prefetch_figure_modules
        prefetch_figure_modules()
    sea, _, case = resolve_sea_state(args)
    variant = parse_model(args.model)
    if args.objective not in OBJECTIVES:
        raise InputError("objective", f"one of {', '.join(OBJECTIVES)}", args.objective)
    _check_applicable(args, variant)
    given = {k: getattr(args, k, None) for k in hydro_choice(args, variant)}
    if case is not None:  # the case (with --heading, if given), its boat as the API builds it
        case = replace(case, heading_deg=sea.heading_deg)
        boat = case_boat(case, **given, variant=variant)
    else:  # a bare sea: the API's default boat too
        boat = default_boat(**given, variant=variant)
    boat = apply_hydraulics(args, boat, PAPER_VARIANT_TANK if variant == "paper" else None)
    ct_bounds = c_t_bounds(args, OcpConfig.c_t_bounds)
    speed = None if args.speed is None else parse_speed("speed", args.speed)
    start = None if args.initial_speed is None else parse_speed("initial-speed",
                                                                args.initial_speed)
    cfg = OcpConfig(variant=variant, objective=args.objective,
                    intervals=_int("intervals", args.intervals, 2, 2000),
                    degree=_int("degree", args.degree, 1, 9), scheme=args.scheme,
                    optimize_nozzle=bool(args.optimize_nozzle), speed=speed,
                    max_iter=_int("max-iter", args.max_iter, 1, 100000), c_t_bounds=ct_bounds,
                    solver_options=_ipopt_options(args.ipopt_option), starts=args.starts)
    request = optimize_request(case if case is not None else sea, boat, cfg,
                               initial_speed_m_s=start, cap_search=not args.no_cap_search)
    cfg = request.config
    speed = cfg.speed
    out = prepare_out(args.out, command="optimize")  # before the solve: a bad --out fails at once

    def unreachable(first) -> None:
        reach = Reach(**{k: v for k, v in first.metrics["reach"].items() if k != "status"})
        print(f"status: {reach.status}: the periodic optimum {first.cruise_speed_m_s:.6g} m/s "
              f"(T = R there) is not a cruise speed: {reach.describe()}")
        if request.cap_search:
            print(f"searching below it: bisection on the speed bound ({CAP_STEPS} solves)")
    res = request.run(on_unreachable=unreachable)
    rec = res.metrics.get("reach")
    reach = None if rec is None else Reach(**{k: v for k, v in rec.items() if k != "status"})
    status = outcome_status(res)
    if request.cap_search and reach is not None and not reach.reachable:
        print("no cruise speed found below it")
    files = write_outputs(res, out)
    unit = get_objective(cfg.objective).units
    print(f"solver: {res.status} ({res.iterations} iterations, {res.solve_time_s:.3f} s, "
          f"max violation {res.max_constraint_violation:.2e})")
    if not res.success:
        print(f"status: {status}: not converged, no schedule written; see {files[0]}")
        return 1
    if variant == "paper":
        print(f"crest-mean V_drag (Eq. 26/29): {res.cruise_speed_m_s:.6g} m/s at forcing speed "
              f"{speed if speed is not None else res.initial_speed:.6g} m/s (paper rule: "
              f"{res.baseline_speed_m_s:.6g} m/s)")
    elif not get_objective(cfg.objective).fixed_speed:
        if status == "capped":
            cap = res.metrics["speed_cap"]
            print(f"status: capped; cruise speed {res.cruise_speed_m_s:.6g} m/s, "
                  f"{reach.describe()}, with the speed bound lowered to {cap['cap_m_s']:.4g} "
                  f"m/s (the best found; the uncapped periodic optimum "
                  f"{cap['uncapped_periodic_speed_m_s']:.6g} m/s is not a cruise speed)")
        elif reach is not None and not reach.reachable:
            pass  # said above
        elif status == "local" and res.metrics.get("below_seed"):
            seed = res.metrics["check_valve_seed"]
            print(f"status: local; cruise speed {res.cruise_speed_m_s:.6g} m/s, "
                  f"{reach.describe() if reach else ''}, below the check-valve seed's "
                  f"{seed['speed_m_s']:.6g} m/s (c_t = {seed['c_t_N_per_m']:.4g} N/m), a "
                  "feasible point of the NLP: a local optimum, not the optimum")
        elif status == "local":
            print(f"status: local; cruise speed {res.cruise_speed_m_s:.6g} m/s, "
                  f"{reach.describe() if reach else ''}, below the paper rule's "
                  f"{res.baseline_speed_m_s:.6g} m/s, a schedule the NLP could have taken: a "
                  "local optimum, not the optimum")
        else:
            print(f"status: optimal; cruise speed {res.cruise_speed_m_s:.6g} m/s, "
                  f"{reach.describe() if reach else ''} (paper rule: "
                  f"{res.baseline_speed_m_s:.6g} m/s)")
    else:
        net = res.mean_thrust_N - res.resistance_N
        held = "held" if net >= -1e-6 * max(res.resistance_N, 1.0) else \
            "NOT held: thrust below resistance, the boat slows down"
        print(f"fixed speed {res.cruise_speed_m_s:.6g} m/s (not a cruise speed: {held}); best "
              f"mean thrust {res.mean_thrust_N:.6g} N against R(U) {res.resistance_N:.6g} N, "
              f"absorbed power {res.absorbed_power_W:.6g} W")
    cont = res.solver.get("c_t_continued_from_N_per_m")
    free = "" if cont is None else f" (c_t free, then followed from {cont:.4g} N/m)"
    relaxed = "" if res.relaxed_objective != res.relaxed_objective else \
        f"relaxed{free} {res.relaxed_objective:.6g} {unit}, "
    print(f"objective {cfg.objective}: {relaxed}bang-bang {res.bangbang_objective:.6g} {unit}, "
          f"paper rule {res.baseline_objective:.6g} {unit}")
    _print_starts(res, unit)
    hyd = res.boat.hull
    rec = hydrodynamics_record(hyd)
    print(f"hydrodynamics {rec['hydrodynamics']}, plate force {hyd.plate_force}"
          + (f", hull {rec['hull']}" if rec["hull"] != rec["hydrodynamics"] else ""))
    print(f"c_t = {res.c_t:.4g} N/m, nozzle radius = {res.nozzle_radius_m:.4g} m, "
          f"period = {res.period_s:.6g} s")
    for t in res.timing:
        print(f"  {t['valve']:6s} open {t['open_deg']:8.3f} deg ({t['open_s']:.4f} s) -> "
              f"close {t['close_deg']:8.3f} deg ({t['close_s']:.4f} s)")
    if variant == "consistent" and not get_objective(cfg.objective).fixed_speed \
            and res.cruise_speed_m_s >= cfg.speed_bounds[1] * (1 - 1e-6):
        print(f"warning: the speed sits on its upper bound {cfg.speed_bounds[1]:g} m/s")
    if res.metrics.get("paper_rule_on_stops") and res.success \
            and res.baseline_speed_m_s > res.cruise_speed_m_s:
        print("note: the paper rule is faster here because its plate rests on a stroke stop, "
              "which the OCP's periodic orbits exclude")
    print("wrote " + ", ".join(str(f) for f in files))
    return 0 if status in ("optimal", "capped") else 1


def _print_starts(res, unit: str) -> None:
    """The whole tank's starts, one line each, and the check-valve seed."""
    seed = res.metrics.get("check_valve_seed")
    if seed is not None:
        print(f"check-valve seed: {seed['objective']:.6g} {unit} at c_t = "
              f"{seed['c_t_N_per_m']:.4g} N/m ({seed['evaluations']} cruise speeds, "
              f"{seed['seconds']:.2f} s)")
    for rec in res.solver.get("starts", []):
        kept = " (kept)" if rec.get("kept") else ""
        if rec["status"] == "not_run":
            print(f"  start {rec['start']}: not run: {rec.get('note', '')}")
            continue
        print(f"  start {rec['start']}: {rec['status']}, {rec['objective']:.6g} {unit}, "
              f"c_t = {rec['c_t_N_per_m']:.4g} N/m, {rec['iterations']} iterations, "
              f"{rec['seconds']:.2f} s{kept}")
        if rec.get("form"):  # the convexified relaxed start: a bound or a start
            print(f"    convexified relaxed {rec['relaxed_objective']:.6g} {unit} ("
                  + ("an upper bound of the schedules switching on its grid" if rec["bound"]
                     else "a start, not a bound") + f"), rounded "
                  f"{rec['rounded_objective']:.6g} {unit}, "
                  f"{100 * rec['fractional_share']:.3g} % fractional intervals")
