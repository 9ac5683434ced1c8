"""``wave-ocp ablate``: the optimum with each hydraulic effect off and on."""
from __future__ import annotations

import argparse

from .common import add_policy_arguments, add_sea_state_arguments, add_spectrum_arguments, \
    resolve_sea_state
from .hydro_args import add_hydro_arguments, boat_with_hydro, hydro_choice

NAME = "ablate"
HELP = ("cruise speed, c_t*, stroke and absorbed power with each hydraulic effect off and on "
        "(c_t = 0 and optimised); writes ablation.csv, ablation.png, report.md")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the command."""
    add_sea_state_arguments(p)
    add_hydro_arguments(p)
    p.add_argument("--intervals", default="60", help="collocation intervals (even)")
    p.add_argument("--out", required=True, help="output directory")
    add_spectrum_arguments(p, duration=True)
    add_policy_arguments(p)


def run(args: argparse.Namespace) -> int:
    """Run the ablation; 0 when every solve converged, 1 otherwise (rows say which)."""
    from wave_actuator_ocp.models.errors import require_int
    from wave_actuator_ocp.studies.ablation import AblationSettings, run_ablation
    from .common import resolve_spectral_sea
    spectral = resolve_spectral_sea(args)
    if spectral is not None:
        return _run_spectral(args, spectral)
    for k in ("policy", "policy_file"):
        if getattr(args, k) is not None:
            from wave_actuator_ocp.models.errors import InputError
            raise InputError(k.replace("_", "-"), "given only with --spectrum (the regular-wave "
                             "ablation optimises the schedule)", getattr(args, k))
    sea, boat, case = resolve_sea_state(args)
    boat = boat_with_hydro(boat, hydro_choice(args, "consistent"))
    n = require_int("intervals", args.intervals, 4, 2000)
    if n % 2:
        from wave_actuator_ocp.models.errors import InputError
        raise InputError("intervals", "an even integer in [4, 2000]", n)
    start = case.initial_speed if case is not None else 0.0  # as wave-ocp optimize
    from wave_actuator_ocp.result_dir import staged_run
    with staged_run(args.out, "ablate") as tmp:  # locked, refused if not ours, swapped in
        rows = run_ablation(boat, sea, tmp, AblationSettings(intervals=n), start,
                            progress=True)
    for r in rows:
        what = (f"U* {r['cruise_speed_m_s']:.4f} m/s  c_t* {r['c_t_N_m']:.3g} N/m"
                if r["status"] == "optimal" else "no cruise speed claimed")
        print(f"{r['configuration']:16s} c_t {r['c_t_mode']:9s} {r['status']:10s} {what}")
    print(f"wrote {args.out}/ablation.csv, ablation.png, report.md")
    return 0 if all(r["status"] == "optimal" for r in rows) else 1


def _run_spectral(args: argparse.Namespace, sea) -> int:
    """``ablate --spectrum ...``: a causal law under each hull model with the quasi-steady
    tank, then with the whole tank's effects added one at a time (studies.spectral_ablation;
    the spring of ``--policy-file`` when it names one, else the default boat's); 0 when every
    configuration ran."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.result_dir import prepare_out, staged_run
    from wave_actuator_ocp.studies.spectral_ablation import (SpectralAblationSettings,
                                                             run_spectral_ablation)
    from .cmd_simulate import causal_policy
    from .common import start_up
    for k in ("hydrodynamics", "plate_force", "case", "height", "frequency"):
        if getattr(args, k, None) is not None:
            raise InputError(k.replace("_", "-"), "absent with --spectrum (the spectral "
                             "ablation runs every hull model itself)", getattr(args, k))
    args.schedule = None
    policy = causal_policy(args)
    if policy is None or policy == "schedule":
        from wave_actuator_ocp.simulation.laws import LAWS, Policy
        if args.policy == "schedule":
            raise InputError("policy", f"a causal law ({', '.join(LAWS)})", "schedule")
        policy = Policy.make("check-valve")
    sim = start_up(args)
    for key, name in (("ramp_s", "ramp"), ("pilot_s", "pilot")):
        if getattr(args, name, None) is None:  # each simulator's own (the rows say which)
            sim[key] = None
    from wave_actuator_ocp.models.hull import DEFAULT_HULL
    settings = SpectralAblationSettings(sim["ramp_s"], sim["pilot_s"], args.hull or DEFAULT_HULL,
                                        sim["max_unresolved_energy"])
    from wave_actuator_ocp.models.hull import hull_for
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S
    from .common import sea_as_met
    bem = Boat(hull=hull_for("bem", "pressure", settings.hull))  # the BEM rows' database
    sea_as_met(bem, sea, DEFAULT_SPEED_M_S, sim)  # the BEM rows' cut (a note), or refused
    out = prepare_out(args.out, command="ablate")
    from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
    from .common import spring_of_policy_file, tank_line
    boat = spring_of_policy_file(args, Boat())  # the default boat (its whole tank last)
    print(f"tank: {IRREGULAR_TANK} in the hull-model rows; then water columns, plate mass and "
          f"tank water added: {tank_line(boat)}", flush=True)
    with staged_run(out, "ablate") as tmp:  # locked, refused if not ours, swapped in
        rows = run_spectral_ablation(boat, sea, policy, tmp, settings)
    for r in rows:
        what = (f"{r['mean_speed_m_s']:.4f} +- {r['mean_speed_stderr_m_s']:.4f} m/s"
                if r["status"] == "simulated" else r["message"])
        print(f"{r['configuration']:28s} {r['tank']:16s} {r['status']:9s} {what}")
    print(f"wrote {out}/ablation.csv, ablation.png, report.md")
    return 0 if all(r["status"] == "simulated" for r in rows) else 1
