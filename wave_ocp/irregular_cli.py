"""The irregular-sea and causal-law parts of ``wave-ocp optimize`` (kept apart from the
periodic OCP's command code).

A causal law (``--policy LAW``) is tuned on the boat's tank (:func:`simulation.tuning.
tune_policy`): with the whole tank (the default) its spring c_t is tuned with the law's
parameters (a law without parameters, ``paper-rule``, in c_t alone) unless
``--spring-stiffness`` fixes it; ``--tank quasi-steady`` keeps the boat's spring. The tuned law
is then simulated, with the tuned spring, in the realisation given. ``--policy schedule`` (the
default over an irregular sea) is the non-causal optimum: the horizon OCP with the
quasi-steady tank (:mod:`wave_ocp.horizon_cli`), the whole tank's in
:mod:`wave_ocp.noncausal_tank_cli`.
"""
from __future__ import annotations

import argparse

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.waves import MAX_DURATION_S

from .common import _int, parse_float, range_note, record_settings, resolve_sea_state, \
    resolve_spectral_sea, run_record, sea_and_cut


def is_irregular(args: argparse.Namespace) -> bool:
    """True for ``--spectrum`` or a causal ``--policy`` (the periodic OCP handles the rest)."""
    return getattr(args, "spectrum", None) is not None or \
        getattr(args, "policy", None) not in (None, "schedule") or \
        getattr(args, "policy_file", None) is not None


def tunes_spring(args: argparse.Namespace, boat) -> bool:
    """True when the tuning searches the spring c_t too: the whole tank, no
    ``--spring-stiffness``."""
    return bool(boat.tank.inertial) and getattr(args, "spring_stiffness", None) is None


def tuning_options(args: argparse.Namespace, boat, name: str) -> dict:
    """The keywords of :func:`simulation.tuning.tune_policy` for law ``name`` from
    ``--realisations``, ``--tune-duration``, ``--max-evals`` and ``--policy-file`` (start
    point: its parameters and, when the spring is tuned and the file names one in
    :data:`simulation.tuning.C_T_RANGE`, its c_t), the spring as :func:`tunes_spring` says;
    validated (one line, exit 2) before any work."""
    from wave_actuator_ocp.simulation.irregular_io import policy_file_c_t
    from wave_actuator_ocp.simulation.irregular_io import read_policy_file as read_policy
    from wave_actuator_ocp.simulation.laws import law, laws_with_parameters
    from wave_actuator_ocp.simulation.tuning import C_T_RANGE
    start = read_policy(args.policy_file).as_dict()["parameters"] if args.policy_file else None
    count = 2 if args.realisations is None else _int("realisations", args.realisations, 1, 50)
    tdur = 300.0 if args.tune_duration is None else parse_float("tune-duration",
                                                                args.tune_duration)
    if not 10.0 <= tdur <= MAX_DURATION_S:
        raise InputError("tune-duration", f"in [10, {MAX_DURATION_S:g}] s", tdur)
    evals = 30 if args.max_evals is None else _int("max-evals", args.max_evals, 1, 10000)
    spring = tunes_spring(args, boat)
    if not law(name).parameters and not spring:
        why = "--spring-stiffness fixes the spring" if boat.tank.inertial else \
            "the quasi-steady tank keeps its spring"
        raise InputError("policy", f"a law with parameters ({', '.join(laws_with_parameters())}"
                         f"; {why})", name)
    c_t_start = None
    if spring and args.policy_file:
        c = policy_file_c_t(args.policy_file)
        if c is not None and C_T_RANGE[0] <= c <= C_T_RANGE[1]:
            c_t_start = c
    return dict(count=count, duration_s=tdur, max_evals=evals, start=start, tune_c_t=spring,
                c_t_start=c_t_start)


def tune_from_args(args: argparse.Namespace, boat, sea, name: str, sim: dict,
                   options: dict | None = None):
    """Tune law ``name`` as ``optimize --policy LAW`` does (:func:`tuning_options`, or the
    ``options`` it returned) in ``sea`` with the record settings ``sim``."""
    from wave_actuator_ocp.simulation.tuning import tune_policy
    kw = tuning_options(args, boat, name) if options is None else options

    def progress(n, total, value, best, prm):
        shown = ", ".join(f"{k} {v:.4g}" for k, v in prm.items())
        print(f"  tuning {name} [{n}/{total}]: {value:.4f} m/s (best {best:.4f}) at {shown}",
              flush=True)
    return tune_policy(boat, sea, name, progress=progress, **kw, **sim)


def _tuned_note(tuned) -> str:
    """How a tuning ended, for the start line of the non-causal optimum."""
    spring = f", c_t = {tuned.c_t:.4g} N/m" if tuned.tuned_c_t else ""
    return f"tuned ({tuned.evaluations} simulations, {tuned.wall_time_s:.0f} s{spring})"


def _start_getter(args: argparse.Namespace, boat, sea, sim: dict):
    """``get_start`` of the non-causal optimum: the start law (``--start-policy``, default
    check-valve) from ``--policy-file`` or tuned. With the quasi-steady tank it returns
    (Policy, where it comes from); with the whole tank (Policy, where it comes from, the boat
    with the start law's spring: the tuned c_t, or the file's)."""
    from wave_actuator_ocp.simulation.irregular_io import read_policy_file as read_policy
    from wave_actuator_ocp.simulation.laws import LAWS, Policy, law

    from .common import spring_of_policy_file
    whole = bool(boat.tank.inertial)
    start_name = getattr(args, "start_policy", None) or "check-valve"
    if start_name not in LAWS:
        raise InputError("start-policy", f"one of {', '.join(LAWS)}", start_name)
    pfile = getattr(args, "policy_file", None)
    tunable = bool(law(start_name).parameters) or tunes_spring(args, boat)
    if pfile or not tunable:
        given = read_policy(pfile) if pfile else Policy.make(start_name)
        how = f"from {pfile}" if pfile else ""
        start_boat = spring_of_policy_file(args, boat)

        def get_start():
            return (given, how, start_boat) if whole else (given, how)
        return get_start

    options = tuning_options(args, boat, start_name)  # validated before any work

    def get_start():
        tuned = tune_from_args(args, boat, sea, start_name, sim, options)
        how = _tuned_note(tuned)
        return (tuned.policy, how, tuned.boat_for(boat)) if whole else (tuned.policy, how)
    return get_start


def optimize_irregular(args: argparse.Namespace) -> int:
    """``optimize --policy LAW``: tune a causal law (module text); ``--policy schedule``
    (default) over an irregular sea: the non-causal optimum (see :mod:`ocp.horizon`)."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S
    from wave_actuator_ocp.simulation.laws import POLICIES
    spectral = resolve_spectral_sea(args)
    if spectral is not None:
        sea, boat = spectral, Boat()
    else:
        sea, boat, _ = resolve_sea_state(args)
    if hasattr(args, "hydrodynamics") or hasattr(args, "hydro"):
        from .hydro_args import boat_with_hydro, hydro_choice
        boat = boat_with_hydro(boat, hydro_choice(args, "consistent"))
    from .common import irregular_boat
    # the boat's tank (whole by default; printed), an option it cannot take refused
    boat = irregular_boat(args, boat, "an irregular sea or a causal valve law")
    name = args.policy or "schedule"
    if name not in POLICIES:
        raise InputError("policy", f"one of {', '.join(POLICIES)}", name)
    if getattr(args, "c_t_bounds", None) is not None:
        raise InputError("c-t-bounds", "used only with the periodic OCP (a causal law's spring "
                         "is searched over the tuner's range; --spring-stiffness fixes it)",
                         args.c_t_bounds)
    sim = record_settings(args, boat)
    if name == "schedule":  # the window options refused before any note is printed
        from .horizon_cli import window_options
        window_options(args, 1.0, 0.0, 1)
    # the sea as the hull meets it from the start speed (cut, or refused before any work)
    sea, cut = sea_and_cut(boat, sea, DEFAULT_SPEED_M_S, sim)
    from wave_actuator_ocp.result_dir import prepare_out
    if name == "schedule":
        get_start = _start_getter(args, boat, sea, sim)
        out = prepare_out(args.out, command="optimize")
        if boat.tank.inertial:
            from .noncausal_tank_cli import optimize_noncausal_tank
            return optimize_noncausal_tank(args, sea, boat, out, get_start)
        from .horizon_cli import optimize_horizon
        return optimize_horizon(args, sea, boat, out, get_start)
    options = tuning_options(args, boat, name)  # validated before any work
    out = prepare_out(args.out, command="optimize")
    return _tune_and_write(args, boat, sea, cut, name, sim, out, options)


def _tune_and_write(args: argparse.Namespace, boat, sea, cut, name: str, sim: dict,
                    out, options: dict) -> int:
    """Tune law ``name``, simulate it with the tuned spring in the given realisation and
    write sea.csv, summary.json, timeseries.csv, convergence.png, policy.json (the tuning
    record, ``c_t_N_per_m`` the spring) and, with the whole tank, the openings it commanded
    (schedule.csv; events.csv when all 0/1)."""
    from wave_actuator_ocp.result_dir import staged_run
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S, resolved_record
    from wave_actuator_ocp.simulation.irregular_io import realised_schedule_files, \
        write_irregular_outputs, write_json, write_text_atomic
    tuned = tune_from_args(args, boat, sea, name, sim, options)
    boat = tuned.boat_for(boat)  # the tuned spring (the boat's when it was not tuned)
    # the tuned law in the sea as given (its own seed and duration)
    res = run_record(boat, sea, tuned.policy, DEFAULT_SPEED_M_S, sim, cut)
    realised, keys = realised_schedule_files(res)
    data = {**tuned.as_dict(), "c_t_N_per_m": float(boat.tank.stiffness),
            "sea_state": res.summary["sea_state"],
            "mean_speed_m_s": res.summary["mean_speed_m_s"],
            "mean_speed_stderr_m_s": res.summary["mean_speed_stderr_m_s"],
            "mean_speed_volume_balanced_m_s": res.summary["mean_speed_volume_balanced_m_s"],
            **keys, **resolved_record(res.summary)}
    with staged_run(out, "optimize") as tmp:
        names = [f.name for f in write_irregular_outputs(res, sea.components, tmp,
                                                         tank=boat.tank)]
        for fname, text in realised.items():
            write_text_atomic(tmp / fname, text)
            names.append(fname)
        write_json(tmp / "policy.json", data)
    files = [out / n for n in names + ["policy.json"]]
    spring = (f"c_t = {tuned.c_t:.4g} N/m (tuned from {tuned.c_t_start:.4g} N/m)"
              if tuned.tuned_c_t else f"c_t = {boat.tank.stiffness:.4g} N/m (fixed)")
    print(f"tuned {name}: {tuned.policy.as_dict()['parameters']}, {spring} after "
          f"{tuned.evaluations} simulations ({tuned.wall_time_s:.1f} s); mean speed over "
          f"{len(tuned.seeds)} tuning realisations {tuned.mean_speed_m_s:.4f} +- "
          f"{tuned.stderr_m_s:.4f} m/s (default parameters {tuned.default_speed_m_s:.4f} m/s)")
    print(f"in the given realisation: {res.summary['mean_speed_m_s']:.4f} +- "
          f"{res.summary['mean_speed_stderr_m_s']:.4f} m/s")
    note = range_note(res.summary)
    if note:
        print(note)
    print("wrote " + ", ".join(str(f) for f in files))
    return 0
