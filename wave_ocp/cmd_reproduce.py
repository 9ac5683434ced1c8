"""``wave-ocp reproduce --out DIR``: the paper's cases in the ``paper`` variant (issue 2 item 5)."""
from __future__ import annotations

import argparse
from pathlib import Path

NAME = "reproduce"
HELP = ("reproduce the paper's Tables 3-7 in the paper variant (C calibrated on Case 2) and "
        "write table7.csv, cycles_case{N}.csv, plots and report.md")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """``--out DIR [--no-alternatives] [--no-consistent] [--quiet]``."""
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--no-alternatives", action="store_true",
                   help="skip re-running each alternative reading of docs/model.md §4a")
    p.add_argument("--no-consistent", action="store_true",
                   help="skip the consistent variant's cruise speeds")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args: argparse.Namespace) -> int:
    """Write the reproduction to ``args.out``; 0 on success."""
    from wave_actuator_ocp.result_dir import staged_run
    from wave_actuator_ocp.studies.reproduce import run as reproduce  # lazy: keeps ``wave-ocp --help`` fast

    from wave_actuator_ocp.result_dir import prepare_out
    prepare_out(args.out, command="reproduce")
    with staged_run(Path(args.out), "reproduce") as tmp:
        reproduce(tmp, with_alternatives=not args.no_alternatives,
                  with_consistent=not args.no_consistent, progress=not args.quiet)
    print(f"wrote {args.out}/report.md, table7.csv, cycles_case1-4.csv/.png, "
          "timeseries_case1-4.png, reproduce.json")
    return 0
