"""``wave-ocp verify DIR``: forward-simulate an exported schedule and compare."""
from __future__ import annotations

import argparse

from .common import parse_float

NAME = "verify"
HELP = ("re-simulate DIR/schedule.csv + schedule.json until periodic and compare with the "
        "prediction; writes DIR/verification.json and .png; exit 1 beyond tolerance")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the command."""
    p.add_argument("dir", help="directory written by `wave-ocp optimize`")
    p.add_argument("--tolerance", default="0.01", help="relative tolerance (default 0.01)")
    p.add_argument("--no-surge", action="store_true",
                   help="skip the surge run from the initial speed")


def run(args: argparse.Namespace) -> int:
    """Verify; 0 when every check passes, 1 otherwise."""
    from wave_actuator_ocp.ocp.verify import verify
    from .horizon_cli import is_time_series, verify_horizon
    tol = parse_float("tolerance", args.tolerance)
    if is_time_series(args.dir):
        from pathlib import Path
        from wave_actuator_ocp.simulation.irregular_io import write_json
        rep = verify_horizon(Path(args.dir), tol)
        write_json(Path(args.dir) / "verification.json", rep)
    else:
        rep = verify(args.dir, tol, surge=not args.no_surge)
    for name, c in rep["checks"].items():
        err = c.get("rel_error")
        extra = f" rel. error {err:.3e}" if err is not None else ""
        note = f" ({c['note']})" if c.get("note") else ""
        print(f"{'ok  ' if c.get('ok', True) else 'FAIL'} {name}{extra}{note}")
    print(f"verification {'passed' if rep['passed'] else 'FAILED'} (tolerance {tol:g}); "
          f"wrote {args.dir}/verification.json")
    return 0 if rep["passed"] else 1
