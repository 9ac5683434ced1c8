"""The irregular-sea and causal-law parts of ``wave-ocp optimize`` (kept apart from the
periodic OCP's command code)."""
from __future__ import annotations

import argparse

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.waves import MAX_DURATION_S

from .common import _int, parse_float, range_note, resolve_sea_state, resolve_spectral_sea, \
    sea_as_met, start_up


def is_irregular(args: argparse.Namespace) -> bool:
    """True for ``--spectrum`` or a causal ``--policy`` (the periodic OCP handles the rest)."""
    return getattr(args, "spectrum", None) is not None or \
        getattr(args, "policy", None) not in (None, "schedule") or \
        getattr(args, "policy_file", None) is not None


def tune_from_args(args: argparse.Namespace, boat, sea, name: str, sim: dict):
    """Tune law ``name`` with ``--realisations``, ``--tune-duration``, ``--max-evals`` and
    ``--policy-file`` (start point) as ``optimize --policy LAW`` does."""
    from wave_actuator_ocp.simulation.irregular_io import read_policy_file as read_policy
    from wave_actuator_ocp.simulation.laws import law, laws_with_parameters
    from wave_actuator_ocp.simulation.tuning import tune_policy
    start = read_policy(args.policy_file).as_dict()["parameters"] if args.policy_file else None
    count = 2 if args.realisations is None else _int("realisations", args.realisations, 1, 50)
    tdur = 300.0 if args.tune_duration is None else parse_float("tune-duration",
                                                                 args.tune_duration)
    if not 10.0 <= tdur <= MAX_DURATION_S:
        raise InputError("tune-duration", f"in [10, {MAX_DURATION_S:g}] s", tdur)
    evals = 30 if args.max_evals is None else _int("max-evals", args.max_evals, 1, 10000)
    if not law(name).parameters:
        raise InputError("policy", f"a law with parameters ({', '.join(laws_with_parameters())})",
                         name)
    return tune_policy(boat, sea, name, count=count, duration_s=tdur, max_evals=evals,
                       start=start, **sim)


def optimize_irregular(args: argparse.Namespace) -> int:
    """``optimize --policy LAW``: tune a causal law; ``--policy schedule`` (default) over an
    irregular sea: the non-causal optimum (see :mod:`ocp.horizon`)."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S, resolved_record, \
        simulate_irregular
    from wave_actuator_ocp.simulation.irregular_io import write_irregular_outputs, write_json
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
    # the quasi-steady tank (the irregular-sea simulator's; printed), options needing columns
    # refused
    boat = irregular_boat(args, boat, "an irregular sea or a causal valve law")
    name = args.policy or "schedule"
    if name not in POLICIES:
        raise InputError("policy", f"one of {', '.join(POLICIES)}", name)
    sim = start_up(args)
    # the sea as the hull meets it from the start speed (cut, or refused before any work)
    sea = sea_as_met(boat, sea, DEFAULT_SPEED_M_S, sim)
    from wave_actuator_ocp.result_dir import prepare_out, staged_run
    out = prepare_out(args.out, command="optimize")
    if name == "schedule":
        from wave_actuator_ocp.simulation.irregular_io import read_policy_file as read_policy
        from wave_actuator_ocp.simulation.laws import law

        from .horizon_cli import optimize_horizon
        from wave_actuator_ocp.simulation.laws import LAWS, Policy
        start_name = getattr(args, "start_policy", None) or "check-valve"
        if start_name not in LAWS:
            raise InputError("start-policy", f"one of {', '.join(LAWS)}", start_name)
        if getattr(args, "policy_file", None) or not law(start_name).parameters:
            given = read_policy(args.policy_file) if getattr(args, "policy_file", None) \
                else Policy.make(start_name)

            def get_start():
                return given, (f"from {args.policy_file}" if args.policy_file else "")
        else:
            def get_start():
                tuned = tune_from_args(args, boat, sea, start_name, sim)
                return tuned.policy, (f"tuned ({tuned.evaluations} simulations, "
                                      f"{tuned.wall_time_s:.0f} s)")
        return optimize_horizon(args, sea, boat, out, get_start)
    tuned = tune_from_args(args, boat, sea, name, sim)
    # the tuned law in the sea as given (its own seed and duration)
    res = simulate_irregular(boat, sea, tuned.policy, **sim)
    data = {**tuned.as_dict(), "sea_state": res.summary["sea_state"],
            "mean_speed_m_s": res.summary["mean_speed_m_s"],
            "mean_speed_stderr_m_s": res.summary["mean_speed_stderr_m_s"],
            "mean_speed_volume_balanced_m_s": res.summary["mean_speed_volume_balanced_m_s"],
            **resolved_record(res.summary)}
    with staged_run(out, "optimize") as tmp:
        names = [f.name for f in write_irregular_outputs(res, sea.components, tmp)]
        write_json(tmp / "policy.json", data)
    files = [out / n for n in names + ["policy.json"]]
    print(f"tuned {name}: {tuned.policy.as_dict()['parameters']} after {tuned.evaluations} "
          f"simulations ({tuned.wall_time_s:.1f} s); mean speed over {len(tuned.seeds)} tuning "
          f"realisations {tuned.mean_speed_m_s:.4f} +- {tuned.stderr_m_s:.4f} m/s (default "
          f"parameters {tuned.default_speed_m_s:.4f} m/s)")
    print(f"in the given realisation: {res.summary['mean_speed_m_s']:.4f} +- "
          f"{res.summary['mean_speed_stderr_m_s']:.4f} m/s")
    note = range_note(res.summary)
    if note:
        print(note)
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


