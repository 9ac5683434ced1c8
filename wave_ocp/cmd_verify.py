"""``wave-ocp verify DIR``: forward-simulate an exported schedule and compare."""
from __future__ import annotations

import argparse
from pathlib import Path

from wave_actuator_ocp.models.errors import require_range

NAME = "verify"
HELP = ("re-simulate DIR/schedule.csv + schedule.json (events.csv, when there, must be its "
        "open intervals) until periodic and compare with the prediction; writes "
        "DIR/verification.json and .png; exit 1 beyond tolerance")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the command."""
    p.add_argument("dir", help="directory written by `wave-ocp optimize`")
    p.add_argument("--tolerance", default="0.01", help="relative tolerance (default 0.01)")
    p.add_argument("--no-surge", action="store_true",
                   help="skip the surge run from the initial speed")


def run(args: argparse.Namespace) -> int:
    """Verify; 0 when every counted check passes, 1 otherwise. Each line says whether its
    check counted: ``ok``/``FAIL`` (counted) or ``--`` (reported, not counted, and why)."""
    from wave_actuator_ocp.ocp.verify import counted, verify
    from .horizon_cli import is_time_series
    tol = require_range("tolerance", args.tolerance, 0.0, 1.0, True)
    if Path(args.dir).is_dir():  # held from the first read to the last write
        from wave_actuator_ocp.result_dir import lock_run_dir
        lock_run_dir(args.dir, "verify")
    if is_time_series(args.dir):
        return verify_horizon_cli(args.dir, tol)
    from .horizon_cli import is_policy_dir
    if is_policy_dir(args.dir):
        return verify_horizon_cli(args.dir, tol, policy=True)
    rep = verify(args.dir, tol, surge=not args.no_surge)
    for name, c in rep["checks"].items():
        err = c.get("rel_error")
        extra = f" rel. error {err:.3e}" if isinstance(err, (int, float)) else ""
        note = f"; {c['note']}" if c.get("note") else ""
        if counted(c):
            print(f"{'ok  ' if c['ok'] else 'FAIL'} {name}{extra} (counted{note})")
        else:
            print(f"--   {name}{extra} (not counted{note})")
    status = rep.get("status", "optimal")
    print(f"verification {'passed' if rep['passed'] else 'FAILED'} (tolerance {tol:g}); "
          f"schedule status: {status}; wrote {rep['file']}")
    if rep["file"].endswith("verification_rerun.json"):
        print("this is a sweep's folder: its verification.json and matrix.csv are unchanged")
    return 0 if rep["passed"] else 1


def verify_horizon_cli(d: str, tol: float, policy: bool = False) -> int:
    """``verify`` of a non-causal time-series schedule, or (``policy``) of a causal law's
    record (see :mod:`wave_ocp.horizon_cli`)."""
    import json
    from pathlib import Path

    from wave_actuator_ocp.ocp.verify import counted
    from wave_actuator_ocp.result_dir import add_to_run
    from .horizon_cli import verify_horizon, verify_policy
    rep = verify_policy(Path(d), tol) if policy else verify_horizon(Path(d), tol)
    files = add_to_run(Path(d), {"verification.json": json.dumps(rep, indent=2).encode()})
    for name, c in rep["checks"].items():
        note = f"; {c['note']}" if c.get("note") else ""
        if counted(c):
            print(f"{'ok  ' if c['ok'] else 'FAIL'} {name} rel. error {c['rel_error']:.3e} "
                  f"(counted{note})")
        else:
            print(f"--   {name} rel. error {c['rel_error']:.3e} (not counted{note})")
    used = rep.get("tolerance", tol)  # a whole-tank law's: its integrator's
    basis = f", {rep['tolerance_basis']}" if rep.get("tolerance_basis") else ""
    print(f"verification {'passed' if rep['passed'] else 'FAILED'} (tolerance {used:.3g}"
          f"{basis}); wrote {files[0]}")
    return 0 if rep["passed"] else 1
