"""``wave-ocp sweep``: solve every sea state of a study, resumably, locally or on Dask."""
from __future__ import annotations

import argparse
import sys

from wave_actuator_ocp.models.errors import InputError, require_int, require_range
from wave_actuator_ocp.models.parameters import FREQUENCY_RANGE, HEADING_RANGE, HEIGHT_RANGE, \
    check_speed
from wave_actuator_ocp.models.waves import MAX_DURATION_S
from wave_actuator_ocp.ocp.objectives import OBJECTIVE_NAMES, fixed_speed_objectives, \
    get_objective

from .common import add_hydraulics_arguments, c_t_bounds, hydraulic_changes, parse_tank_model
from .hydro_args import add_hydro_arguments

NAME = "sweep"
HELP = ("optimise every sea state of a study (STUDY.toml or --heights/--frequencies) into "
        "DIR: one folder per sea state, DIR/matrix.csv, heat maps, DIR/report.md; rerun "
        "to resume")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``wave-ocp sweep``."""
    p.add_argument("study", nargs="?", help="study TOML file (or a name in studies/, e.g. "
                   "paper_cases, regular_grid)")
    p.add_argument("--heights", help="comma-separated wave heights H, m (instead of a study)")
    p.add_argument("--frequencies", help="comma-separated wave frequencies f, Hz")
    p.add_argument("--heading", default="180", help="wave heading with --heights, deg")
    p.add_argument("--model", help="variant: consistent or paper (overrides the study)")
    p.add_argument("--objective", help=f"one of {', '.join(OBJECTIVE_NAMES)} (overrides the "
                   "study)")
    add_hydro_arguments(p)
    add_hydraulics_arguments(p, optimise=True)
    p.add_argument("--speed", help="fixed speed of the thrust/power objectives, m/s")
    p.add_argument("--intervals", help="collocation intervals per period (even)")
    p.add_argument("--degree", help="collocation degree")
    p.add_argument("--optimize-nozzle", action="store_true", help="optimise the nozzle radius")
    p.add_argument("--workers", help="parallel workers (default: the number of cores; 1 runs "
                   "in this process)")
    p.add_argument("--dask", metavar="ADDRESS|local",
                   help="run on a Dask scheduler (tcp://host:8786) or a LocalCluster ('local')")
    p.add_argument("--retry-failed", action="store_true",
                   help="redo sea states whose solve failed (finished ones are always kept)")
    p.add_argument("--timeout", default="600", help="wall-time limit per sea state, s "
                   "(local runs; 0 = none); a sea state past it is a 'timeout' row")
    p.add_argument("--time-budget", metavar="SECONDS",
                   help="refuse up front when the estimated wall time (solves x a typical "
                   "time per solve / workers, printed as the plan) exceeds it, s")
    g = p.add_argument_group("spectral sea states (a causal law simulated in each; --tank "
                             "whole, the default, or quasi-steady)")
    g.add_argument("--spectrum", help="jonswap or pm: sweep irregular seas over --hs x --te")
    g.add_argument("--hs", help="comma-separated significant wave heights H_m0, m")
    g.add_argument("--te", help="comma-separated energy periods T_e, s")
    g.add_argument("--tp", help="comma-separated peak periods T_p, s (instead of --te)")
    g.add_argument("--gamma", help="JONSWAP peak enhancement (default: IEC TS 62600-2)")
    g.add_argument("--seeds", help="comma-separated phase seeds, one realisation each "
                   "(default 0)")
    g.add_argument("--components", help="number of wave components")
    g.add_argument("--duration", help="record per realisation, s (default 300)")
    g.add_argument("--ramp", help="half-cosine ramp of the wave before each record, s "
                   "(default: the simulator's, 20 with the whole tank, 60 quasi-steady)")
    g.add_argument("--pilot", help="pilot after the ramp with a reduced surge inertia, s "
                   "(default 120)")
    g.add_argument("--policy", help="causal valve law (default check-valve)")
    g.add_argument("--tune-evals", help="tune the law per sea state with this many "
                   "simulation sets (default 0: the law's default parameters; the whole "
                   "tank tunes the spring c_t with it)")
    g.add_argument("--max-unresolved-energy",
                   help="fraction of a realisation's energy m0 a BEM hull may meet above the "
                   "frequencies its database resolves, at the start speed: cut and reported "
                   "(energy_fraction_cut); more makes the sea state an error row (default "
                   "0.02, in [0, 1); a study TOML's [sea] max_unresolved_energy)")
    p.add_argument("--no-report", action="store_true", help="skip heat maps and report.md")
    p.add_argument("--out", required=True, help="output directory DIR")


def _floats(field: str, text: str, lo: float, hi: float, unit: str) -> list[float]:
    items = text.split(",")
    for i, t in enumerate(items, start=1):
        if not t.strip():
            raise InputError(f"{field} item {i}", "a number (the list has an empty item)", text)
    return [require_range(f"{field} item {i}", t, lo, hi, True, unit)
            for i, t in enumerate(items, start=1)]


def _int(field: str, text: str | None, lo: int, hi: int) -> int | None:
    if text is None:
        return None
    return require_int(field, text, lo, hi)


def build_study(args: argparse.Namespace, loaded=None):
    """The study from the arguments (file, or ``loaded`` from it, or grid), with the
    overrides applied."""
    from wave_actuator_ocp.studies.study import load_study, study_from_grid
    if args.study and (args.heights or args.frequencies):
        raise InputError("study", "given alone, without --heights/--frequencies")
    if args.study:
        study = loaded if loaded is not None else load_study(args.study)
    elif args.heights and args.frequencies:
        study = study_from_grid(_floats("heights", args.heights, 0.0, HEIGHT_RANGE[1], "m"),
                                _floats("frequencies", args.frequencies, 0.0,
                                        FREQUENCY_RANGE[1], "Hz"),
                                require_range("heading", args.heading, *HEADING_RANGE,
                                              unit="deg"),
                                # the hull asked for (else the default BEM data is read too)
                                hydrodynamics=args.hydrodynamics,
                                plate_force=args.plate_force, hull=args.hull)
    else:
        raise InputError("study", "a STUDY.toml, or --heights with --frequencies")
    speed = None if args.speed is None else check_speed("speed", args.speed)
    study = study.with_overrides(model=args.model, objective=args.objective, speed_m_s=speed,
                                 intervals=_int("intervals", args.intervals, 4, 2000),
                                 degree=_int("degree", args.degree, 1, 9),
                                 optimize_nozzle=True if args.optimize_nozzle else None,
                                 hydrodynamics=args.hydrodynamics,
                                 plate_force=args.plate_force, hull=args.hull)
    if args.tank is not None:  # the tank model first (QUASI_STEADY under the options below)
        study = study.with_overrides(tank_model=parse_tank_model("tank", args.tank))
    changes = hydraulic_changes(args.nozzle_length, args.inlet_length, args.plate_mass,
                                args.tank_water_inertia, args.spring_neutral,
                                valve_closure=args.valve_closure,
                                tank_header=args.tank_header)
    if changes:
        study = study.with_overrides(hydraulics=tuple({**dict(study.hydraulics),
                                                        **changes}.items()))
    if args.spring_stiffness is not None or args.c_t_bounds is not None:
        study = study.with_overrides(c_t_bounds=c_t_bounds(args, study.config.c_t_bounds))
    if speed is not None and not get_objective(study.objective).fixed_speed \
            and study.model == "consistent":
        raise InputError("speed", f"given only with --objective "
                         f"{'|'.join(fixed_speed_objectives())} (the {study.objective} "
                         "objective optimises the speed)", args.speed)
    if study.config.optimize_nozzle and study.model == "paper":
        raise InputError("optimize-nozzle", "used only with the consistent variant (the paper "
                         "variant's nozzle is fixed)", "--model paper")
    return study


_SPECTRAL_ONLY = ("hs", "te", "tp", "gamma", "seeds", "components", "duration", "ramp",
                  "pilot", "policy", "tune_evals", "max_unresolved_energy")
#: Refused in a spectral sweep (``--tank`` is taken: the tank model of every sea state).
_REGULAR_ONLY = ("heights", "frequencies", "model", "objective", "speed", "intervals",
                 "degree", "nozzle_length", "inlet_length", "plate_mass",
                 "tank_water_inertia", "tank_header", "spring_neutral", "spring_stiffness",
                 "c_t_bounds", "valve_closure", "time_budget")
_HYDRO = ("hydrodynamics", "plate_force", "hull")


def build_spectral_study(args: argparse.Namespace):
    """The spectral study of ``--spectrum ...`` (or of a STUDY.toml with ``[sea]``)."""
    from wave_actuator_ocp.studies.spectral import spectral_study
    for k in _REGULAR_ONLY:
        if getattr(args, k, None) not in (None, False):
            raise InputError(k.replace("_", "-"), "absent in a spectral sweep", getattr(args, k))
    if args.optimize_nozzle:
        raise InputError("optimize-nozzle", "absent in a spectral sweep", "given")
    if args.study:
        raise InputError("study", "given alone, without --spectrum", args.study)
    if args.hs is None:
        raise InputError("hs", "given with --spectrum (significant wave heights, m)")
    if (args.te is None) == (args.tp is None):
        raise InputError("te", "given, or --tp instead (exactly one of them)")
    kind = "te" if args.te is not None else "tp"
    settings = {}
    if args.seeds is not None:
        settings["seeds"] = [_int(f"seeds item {i}", t, 0, 2**63 - 1)
                             for i, t in enumerate(args.seeds.split(","), start=1)]
    if args.components is not None:
        settings["components"] = _int("components", args.components, 1, 100000)
    if args.duration is not None:
        settings["duration_s"] = require_range("duration", args.duration, 0.0, MAX_DURATION_S,
                                               True, "s")
    for key, name in (("ramp_s", "ramp"), ("pilot_s", "pilot")):
        if getattr(args, name) is not None:
            settings[key] = require_range(name, getattr(args, name), 0.0, 3600.0, unit="s")
    if args.tank is not None:
        settings["tank"] = parse_tank_model("tank", args.tank)
    if args.policy is not None:
        settings["policy"] = args.policy
    if args.tune_evals is not None:
        settings["tune_evals"] = _int("tune-evals", args.tune_evals, 0, 10000)
    if args.max_unresolved_energy is not None:
        from wave_actuator_ocp.models.hull import check_max_unresolved_energy
        settings["max_unresolved_energy"] = check_max_unresolved_energy(
            args.max_unresolved_energy, "max-unresolved-energy")
    settings.update({k: getattr(args, k) for k in _HYDRO if getattr(args, k) is not None})
    gamma = None if args.gamma is None else require_range("gamma", args.gamma, 1.0, 20.0)
    return spectral_study(args.spectrum, _floats("hs", args.hs, 0.0, HEIGHT_RANGE[1], "m"),
                          _floats(kind, getattr(args, kind), 0.0, 100.0, "s"), kind, gamma,
                          require_range("heading", args.heading, *HEADING_RANGE, unit="deg"),
                          name="spectral", **settings)


def run_spectral(args: argparse.Namespace, study) -> int:
    """The spectral sweep: every sea state simulated, resumably; heat maps and report.md."""
    from wave_actuator_ocp.result_dir import prepare_out
    from wave_actuator_ocp.studies.spectral import run_spectral_sweep, write_spectral_report
    workers = _int("workers", args.workers, 1, 512)
    timeout = require_range("timeout", args.timeout, 0.0, 1e7, unit="s")
    from wave_actuator_ocp.studies.executors import check_executor
    check_executor(workers, args.dask)  # Dask there and answering: before writing anything
    prepare_out(args.out)
    from .common import tank_line
    print(f"tank: {tank_line(study.boat())}", flush=True)
    summary = run_spectral_sweep(study, args.out, retry_failed=args.retry_failed,
                                 workers=workers, dask=args.dask, timeout_s=timeout or None)
    if not args.no_report:
        print(f"report: {write_spectral_report(args.out, study)}")
    counts = ", ".join(f"{k}: {v}" for k, v in sorted(summary.statuses.items()))
    print(f"{summary.total} sea states ({summary.reused} kept from before, {summary.solved} "
          f"run now) in {summary.wall_time_s:.1f} s; {counts}; matrix: "
          f"{summary.out_dir / 'matrix.csv'}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Run the sweep; exit 0 when every sea state has a row (failed solves included)."""
    from wave_actuator_ocp.studies.spectral import SpectralStudy
    if args.spectrum is not None:
        return run_spectral(args, build_spectral_study(args))
    for k in _SPECTRAL_ONLY:
        if getattr(args, k, None) is not None:
            raise InputError(k.replace("_", "-"), "given together with --spectrum jonswap|pm "
                             "(or in a study's [sea] table)", getattr(args, k))
    workers = _int("workers", args.workers, 1, 512)  # the cheap checks first
    timeout = require_range("timeout", args.timeout, 0.0, 1e7, unit="s")
    budget = None if args.time_budget is None else require_range(
        "time-budget", args.time_budget, 0.0, 1e9, True, "s")
    print("sweep: setting up (the study, the hull data) ...", flush=True)
    loaded = None
    if args.study and not (args.heights or args.frequencies):
        from wave_actuator_ocp.studies.study import load_study
        loaded = load_study(args.study)
        if isinstance(loaded, SpectralStudy):
            for k in _REGULAR_ONLY:
                if getattr(args, k, None) not in (None, False):
                    raise InputError(k.replace("_", "-"), "absent with a spectral study (one "
                                     "with [sea])", getattr(args, k))
            if args.optimize_nozzle:
                raise InputError("optimize-nozzle", "absent in a spectral sweep", "given")
            hydro = {k: getattr(args, k) for k in _HYDRO if getattr(args, k) is not None}
            if args.tank is not None:  # the study's [sea] tank overridden
                hydro["tank"] = parse_tank_model("tank", args.tank)
            if hydro:
                from dataclasses import replace
                from wave_actuator_ocp.studies.spectral_study import check_boat
                loaded = check_boat(replace(loaded, **hydro))
            return run_spectral(args, loaded)
    from wave_actuator_ocp.studies.report import write_report
    from wave_actuator_ocp.studies.sweep import run_sweep
    study = build_study(args, loaded)
    from wave_actuator_ocp.result_dir import prepare_out
    from wave_actuator_ocp.studies.executors import check_executor, default_workers
    from wave_actuator_ocp.studies.progress import check_budget, plan_sweep
    check_executor(workers, args.dask)  # Dask there and answering: before writing anything
    plan = plan_sweep(study, args.out, workers or default_workers(), timeout or None,
                      args.retry_failed)
    check_budget(plan, budget)  # before anything is written
    prepare_out(args.out)
    print(plan.line(), flush=True)
    summary = run_sweep(study, args.out, workers=workers, dask=args.dask,
                        retry_failed=args.retry_failed, timeout_s=timeout or None)
    if not args.no_report:
        path = write_report(args.out, study)
        print(f"report: {path}")
    counts = ", ".join(f"{k}: {v}" for k, v in sorted(summary.statuses.items()))
    print(f"{summary.total} sea states ({summary.reused} kept from before, {summary.solved} "
          f"run now) in {summary.wall_time_s:.1f} s; {counts}; matrix: "
          f"{summary.out_dir / 'matrix.csv'}", file=sys.stdout)
    return 0
