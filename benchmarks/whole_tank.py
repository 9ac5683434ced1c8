"""Benchmark of the whole-tank OCP: `python benchmarks/whole_tank.py [--quick]`.

The default boat (water columns, plate mass, tank water with its header; BEM hull with the
plate pressure), 100 intervals:

1. ``wave-ocp optimize --case 2`` in a fresh process, wall time from the shell's view (the
   import, the hull database, the solve, the reach check and the files);
2. in this process, per sea state (Cases 1-4, H 0.8 m f 0.35 Hz, H 1.5 m f 0.25 Hz): the
   cold solve (first call: NLPs built; then cached), its outcome, U*, c_t*, the check-valve
   seed's U and c_t, and where the time goes (:mod:`timers`);
3. the warm re-solve from a solved neighbour (Case 2, f + 1 %).

``--quick``: Case 2 only. The figures are printed; nothing is asserted.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from timers import print_parts, timed_parts  # noqa: E402

import wave_actuator_ocp as wao  # noqa: E402

PARTS = (
    ("optimize (with the reach check)", "wave_actuator_ocp.api", "optimize"),
    ("  check-valve seed (simulation)", "wave_actuator_ocp.ocp.starts", "check_valve_seed"),
    ("  seed polish (build + IPOPT)", "wave_actuator_ocp.ocp.starts", "polish_from_seed"),
    ("    NLP build / cache", "wave_actuator_ocp.ocp.polish", "get_polish_nlp"),
    ("    IPOPT", "wave_actuator_ocp.ocp.polish", "run"),
    ("  warm polish", "wave_actuator_ocp.ocp.starts", "_warm_polish"),
    ("  relaxed start", "wave_actuator_ocp.ocp.starts", "optimize_relaxed"),
    ("  paper-rule baseline (simulation)", "wave_actuator_ocp.ocp.starts",
     "paper_rule_baseline"),
    ("  result (trajectory, metrics)", "wave_actuator_ocp.ocp.starts", "consistent_result"),
    ("  reach (simulation)", "wave_actuator_ocp.ocp.reach", "assess_reach"),
)


def cli_wall(case: int = 2, intervals: int = 100) -> float:
    """Wall time (s) of ``wave-ocp optimize --case N`` in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(sys.executable).with_name("wave-ocp")
        cmd = [str(exe), "optimize", "--case", str(case), "--intervals", str(intervals),
               "--out", str(Path(tmp) / "out")]
        t0 = time.perf_counter()
        run = subprocess.run(cmd, capture_output=True, text=True,
                             env={**os.environ, "MPLBACKEND": "Agg"})
        wall = time.perf_counter() - t0
        last = [ln for ln in run.stdout.splitlines() if ln.startswith("status:")]
        print(f"  `{' '.join(cmd[1:5])}`: {wall:.2f} s wall, exit {run.returncode}; "
              f"{last[0] if last else run.stderr.strip()[-200:]}")
        return wall


def states(quick: bool) -> list[tuple[str, object, object]]:
    """(label, sea or case, boat) of the benchmark's sea states."""
    cases = (2,) if quick else (1, 2, 3, 4)
    out = [(f"Case {n}", wao.paper_case(n), wao.case_boat(wao.paper_case(n)))
           for n in cases]
    if not quick:
        for h, f in ((0.8, 0.35), (1.5, 0.25)):
            out.append((f"H {h} m, f {f} Hz", wao.RegularWave(h, f), wao.default_boat()))
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="Case 2 only")
    p.add_argument("--intervals", type=int, default=100)
    args = p.parse_args(argv)
    n = args.intervals
    print(f"whole tank, default boat, {n} intervals, {os.cpu_count()} cores")
    print("1. the command line, cold (fresh process)")
    cli_wall(2, n)
    print("2. cold solves in this process")
    print(f"  {'sea state':18s} {'outcome':9s} {'U* m/s':>8s} {'c_t* N/m':>10s} "
          f"{'seed U':>8s} {'seed c_t':>10s} {'starts':18s} {'wall s':>7s}")
    first = None
    for label, sea, boat in states(args.quick):
        with timed_parts(PARTS) as parts:
            t0 = time.perf_counter()
            res = wao.optimize(sea, boat, intervals=n)
            wall = time.perf_counter() - t0
        seed = res.metrics.get("check_valve_seed") or {}
        starts = ",".join(f"{s['start']}{'*' if s.get('kept') else ''}"
                          for s in res.solver.get("starts", []))
        print(f"  {label:18s} {res.outcome:9s} {res.cruise_speed_m_s:8.4f} {res.c_t:10.4g} "
              f"{seed.get('speed_m_s', float('nan')):8.4f} "
              f"{seed.get('c_t_N_per_m', float('nan')):10.4g} {starts:18s} {wall:7.2f}")
        print_parts(parts, wall, 1, PARTS)
        if label == "Case 2":
            first = res
    if first is not None:
        print("3. warm from a solved neighbour (Case 2, f + 1 %)")
        sea = wao.RegularWave(first.sea.height_m, first.sea.frequency_hz * 1.01)
        boat = first.boat.with_tank(stiffness=wao.paper_case(2).boat.tank.stiffness)
        with timed_parts(PARTS) as parts:
            t0 = time.perf_counter()
            res = wao.optimize(sea, boat, intervals=n, warm_start=first)
            wall = time.perf_counter() - t0
        kept = res.solver.get("start_kept")
        print(f"  {res.outcome}, U* {res.cruise_speed_m_s:.4f} m/s, start kept {kept}, "
              f"{res.iterations} iterations, {wall:.2f} s wall")
        print_parts(parts, wall, 1, PARTS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
