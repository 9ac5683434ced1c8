"""``wave-ocp ablate``: the optimum with each hydraulic effect off and on."""
from __future__ import annotations

import argparse

from .common import add_sea_state_arguments, resolve_sea_state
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


def run(args: argparse.Namespace) -> int:
    """Run the ablation; 0 when every solve converged, 1 otherwise (rows say which)."""
    from wave_actuator_ocp.models.errors import require_int
    from wave_actuator_ocp.studies.ablation import AblationSettings, run_ablation
    sea, boat, case = resolve_sea_state(args)
    boat = boat_with_hydro(boat, hydro_choice(args, "consistent"))
    n = require_int("intervals", args.intervals, 4, 2000)
    if n % 2:
        from wave_actuator_ocp.models.errors import InputError
        raise InputError("intervals", "an even integer in [4, 2000]", n)
    start = case.initial_speed if case is not None else 0.0  # as wave-ocp optimize
    rows = run_ablation(boat, sea, args.out, AblationSettings(intervals=n), start)
    for r in rows:
        what = (f"U* {r['cruise_speed_m_s']:.4f} m/s  c_t* {r['c_t_N_m']:.3g} N/m"
                if r["status"] == "optimal" else "no cruise speed claimed")
        print(f"{r['configuration']:16s} c_t {r['c_t_mode']:9s} {r['status']:10s} {what}")
    print(f"wrote {args.out}/ablation.csv, ablation.png, report.md")
    return 0 if all(r["status"] == "optimal" for r in rows) else 1
