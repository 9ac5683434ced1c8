"""Benchmark of the periodic OCP: `python benchmarks/ocp.py [--quick]`.

Case 2, consistent variant, 100 intervals, degree 3 (Radau): NLP build, solver creation, cold
solve, warm re-solve (the same problem, and a sea state 1 % away), iterations. Without
``--quick`` also: every paper case (cruise speed, paper rule, relaxed vs bang-bang vs the
forward simulation) and the cruise speed at 50 / 100 / 200 intervals. ``--columns`` instead
times the OCP with the water-column states (Case 2, 0.5 m nozzle column, tank-water inertia
off, plate mass 0, paper hydrodynamics and hull force, c_t free; and every effect on):
``optimize`` cold (first call, NLP built), cold again (NLP cached), warm (f + 1 %),
iterations, per-iteration time, and where the time goes (:mod:`timers`); then ``verify``.
``--cold`` times ``wave-ocp optimize --case 2`` with the default boat (the whole tank: water
columns, plate mass, tank water with its header, BEM hull) in fresh processes: the wall and
CPU time of the command, then, in a fresh process running the same command in-process, the
cold breakdown (imports, BEM database load, check-valve seed, polish NLP build, IPOPT,
paper-rule baseline, reach check, PNG) and the count of periodic orbits and period maps.
Usage: ``python benchmarks/ocp.py [--quick] [--columns] [--cold]``.
"""
from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

_T_START = time.perf_counter()  # the cold breakdown's imports: the package's, from here

from wave_actuator_ocp.models import PAPER_CASES, SeaState  # noqa: E402
from wave_actuator_ocp.ocp.config import OcpConfig  # noqa: E402
from wave_actuator_ocp.ocp.optimize import optimize  # noqa: E402
from wave_actuator_ocp.ocp.points import point_model  # noqa: E402
from wave_actuator_ocp.ocp.solve import ScalarDecisions, analytic_guess, bounds_and_guess, nlp_parameters, run  # noqa: E402
from wave_actuator_ocp.ocp.transcription import PeriodicNlp  # noqa: E402
from wave_actuator_ocp.simulation.valves import PhaseSchedule  # noqa: E402


def timing_figures(repeats: int = 5) -> None:
    """Build, cold and warm solve times of the relaxed NLP of Case 2."""
    case = PAPER_CASES[2]
    boat, sea = case.paper_boat, case.sea
    cfg = OcpConfig()
    model = point_model(boat, "consistent")
    t0 = time.perf_counter()
    nlp = PeriodicNlp(model, ((cfg.intervals, None),), cfg.degree, cfg.scheme, "speed", False)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    nlp.solver(False, cfg.max_iter, cfg.tol)
    nlp.solver(True, cfg.max_iter, cfg.tol)
    t_solver = time.perf_counter() - t0
    guess = analytic_guess(boat, sea, 0.3, boat.tank.stiffness, boat.tank.nozzle_radius,
                           PhaseSchedule.paper_rule())
    decisions = ScalarDecisions(0.3, boat.tank.stiffness, boat.tank.nozzle_radius, (0.0, 6.0),
                                cfg.c_t_bounds, (boat.tank.nozzle_radius,) * 2)
    bnds = bounds_and_guess(nlp, decisions, guess)
    p = nlp_parameters(boat, sea, cfg)
    cold = [run(nlp, p, bnds, cfg, 0.0) for _ in range(repeats)]
    warm = [run(nlp, p, bnds, cfg, 0.0, cold[-1]) for _ in range(repeats)]
    sea2 = SeaState(sea.height, sea.frequency_hz * 1.01, sea.heading_deg)
    p2 = nlp_parameters(boat, sea2, cfg)
    near = [run(nlp, p2, bnds, cfg, 0.0, cold[-1]) for _ in range(repeats)]
    near_cold = run(nlp, p2, bnds, cfg, 0.0)
    print(f"Case 2, consistent, {cfg.intervals} intervals, degree {cfg.degree} "
          f"({cfg.scheme}); {nlp.n_x} variables")
    print(f"  NLP build (SX):              {t_build:8.3f} s")
    print(f"  IPOPT creation (cold+warm):  {t_solver:8.3f} s")
    for name, sols in (("cold solve", cold), ("warm re-solve (same)", warm),
                       ("warm, f + 1 %", near)):
        ts = [s.solve_time_s for s in sols]
        print(f"  {name:28s} {statistics.median(ts) * 1e3:8.1f} ms  (min "
              f"{min(ts) * 1e3:.1f}), {sols[-1].iterations} iterations, {sols[-1].status}")
    print(f"  cold, f + 1 %:               {near_cold.solve_time_s * 1e3:8.1f} ms, "
          f"{near_cold.iterations} iterations")
    ev = nlp.evaluate(cold[-1].x, p)
    print(f"  relaxed cruise speed {ev['objective']:.6f} m/s")


def case_figures() -> None:
    """Every paper case: optimum, paper rule, relaxed / bang-bang / forward simulation."""
    import tempfile

    from wave_actuator_ocp.ocp.optimize import write_outputs
    from wave_actuator_ocp.ocp.verify import verify
    print("\ncase  U_opt (m/s)  paper rule  relaxed     bang-bang   simulated   rel.err   "
          "c_t    iter  IPOPT s  total s")
    for n, case in PAPER_CASES.items():
        t0 = time.perf_counter()
        res = optimize(case.paper_boat, case.sea, OcpConfig())
        tot = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as d:
            write_outputs(res, d)
            rep = verify(d, surge=False)
        sim = rep["checks"]["cruise_speed"]["simulated_m_s"]
        print(f"{n:4d}  {res.cruise_speed_m_s:11.6f}  {res.baseline_speed_m_s:10.6f}  "
              f"{res.relaxed_objective:10.6f}  {res.bangbang_objective:10.6f}  {sim:10.6f}  "
              f"{rep['checks']['cruise_speed']['rel_error']:8.1e}  {res.c_t:5.1f}  "
              f"{res.iterations:4d}  {res.solve_time_s:7.3f}  {tot:7.2f}")
    print("\nCase 2 with the nozzle radius free (0.05-0.5 m):")
    res = optimize(PAPER_CASES[2].paper_boat, PAPER_CASES[2].sea,
                   OcpConfig(optimize_nozzle=True))
    print(f"  U = {res.cruise_speed_m_s:.6f} m/s, r = {res.nozzle_radius_m:.4f} m, "
          f"c_t = {res.c_t:.2f} N/m, {res.status}")
    print("\nCase 2, intervals -> cruise speed (relaxed, bang-bang):")
    for n in (50, 100, 200):
        res = optimize(PAPER_CASES[2].paper_boat, PAPER_CASES[2].sea,
                       OcpConfig(intervals=n))
        print(f"  {n:4d}: {res.relaxed_objective:.9f}  {res.bangbang_objective:.9f}  "
              f"({res.iterations} iterations, {res.solve_time_s:.3f} s)")


def _solve_line(name: str, res, wall: float) -> None:
    stages = ", ".join(f"{st['iterations']}{' (given up)' if st.get('discarded') else ''}"
                       for st in res.solver["stages"])
    print(f"  {name:30s} wall {wall:7.2f} s, IPOPT {res.solve_time_s:7.3f} s, "
          f"{res.iterations:4d} iterations ({stages}), "
          f"{res.solve_time_s / max(res.iterations, 1) * 1e3:6.2f} ms per iteration; "
          f"U = {res.cruise_speed_m_s:.6f} m/s, c_t = {res.c_t:.4g} N/m, {res.status}")


def columns_figures(intervals: int = 100) -> None:
    """The OCP with the water-column states: cold, cold with the NLP cached, warm; parts."""
    import wave_actuator_ocp as wao
    from timers import SEA_STATE_PARTS, print_parts, timed_parts
    case = PAPER_CASES[2]
    parts = [p for p in SEA_STATE_PARTS if p[0].startswith("    ")]
    configs = (("0.5 m nozzle, c_t free", case.paper_boat.with_water_columns().with_tank(
        nozzle_length_m=0.5, tank_water_inertia=False, plate_mass_kg=0.0)),
        ("every effect on", case.paper_boat.with_water_columns()))
    sea2 = SeaState(case.sea.height, case.sea.frequency_hz * 1.01, case.sea.heading_deg)

    def timed(name: str, boat, sea, cfg, warm_start=None):
        """One optimize call, its line and where its time went."""
        with timed_parts(parts) as tot:
            t0 = time.perf_counter()
            res = optimize(boat, sea, cfg, warm_start=warm_start)
            wall = time.perf_counter() - t0
        _solve_line(name, res, wall)
        print_parts(tot, wall, 1, parts)
        return res

    for label, boat in configs:
        print(f"\nCase 2 with water columns ({label}; paper hydrodynamics, hull force), "
              f"{intervals} intervals, degree 3:")
        cfg = OcpConfig(intervals=intervals)
        cold = timed("cold (NLP built)", boat, case.sea, cfg)
        print(f"    {'NLP build (relaxed + polish)':40s} {cold.build_time_s:8.2f} s")
        timed("cold (NLP cached)", boat, case.sea, cfg)
        if cold.success:
            timed("warm, f + 1 %", boat, sea2, cfg, warm_start=cold)
            t0 = time.perf_counter()
            check = wao.verify(cold, surge=False)
            print(f"  verify (no surge run): {time.perf_counter() - t0:.2f} s, "
                  f"{'passed' if check.passed else 'FAILED'}")

#: (label, module, attribute) timed in the cold run; a part inside another is counted in both
COLD_PARTS = (
    ("BEM database load", "wave_actuator_ocp.models.hydro_database", "_read"),
    ("check-valve seed (simulation)", "wave_actuator_ocp.ocp.starts", "check_valve_seed"),
    ("seed polish (NLP, build, IPOPT)", "wave_actuator_ocp.ocp.starts", "polish_from_seed"),
    ("  polish NLP (transcription)", "wave_actuator_ocp.ocp.polish", "get_polish_nlp"),
    ("  IPOPT creation (nlpsol)", "wave_actuator_ocp.ocp.transcription", "nlpsol"),
    ("paper-rule baseline (simulation)", "wave_actuator_ocp.ocp.starts",
     "paper_rule_baseline"),
    ("verify: reach check (simulation)", "wave_actuator_ocp.api", "judge_result"),
    ("write files", "wave_actuator_ocp.ocp.optimize", "write_outputs"),
    ("  PNG", "wave_actuator_ocp.ocp.report", "write_solution_png"),
)


def _wrap(totals: dict, label: str, mod, attr: str) -> None:
    fn = getattr(mod, attr)

    def wrapper(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            totals[label][0] += time.perf_counter() - t0
            totals[label][1] += 1
    setattr(mod, attr, wrapper)


def cold_child(out: str) -> None:
    """In this fresh process: ``wave-ocp optimize --case 2 --out OUT`` in-process, timed."""
    import importlib

    from wave_actuator_ocp.cli import main as cli_main
    from wave_actuator_ocp.ocp import reach as reach_mod
    from wave_actuator_ocp.ocp import starts  # noqa: F401 - what the command imports
    from wave_actuator_ocp.simulation import consistent
    t_import = time.perf_counter() - _T_START
    totals: dict[str, list[float]] = defaultdict(lambda: [0.0, 0])
    for label, mod_name, attr in COLD_PARTS:
        mod = importlib.import_module(mod_name)
        if mod_name == "wave_actuator_ocp.api":  # imported inside OptimizeRequest.run
            mod = reach_mod
        if hasattr(mod, attr):
            _wrap(totals, label, mod, attr)
    orbits = defaultdict(lambda: [0, 0])  # caller -> [orbits, period maps]
    pss = consistent.periodic_steady_state

    def counted(*a, **k):
        st = pss(*a, **k)
        f = sys._getframe(1)
        while f is not None and f.f_code.co_filename.endswith(("consistent.py", "_zeros_py.py")):
            f = f.f_back
        who = Path(f.f_code.co_filename).stem if f is not None else "?"
        orbits[who][0] += 1
        orbits[who][1] += st.periods_used
        return st
    consistent.periodic_steady_state = counted
    t0 = time.perf_counter()
    rc = cli_main(["optimize", "--case", "2", "--out", out])
    wall = time.perf_counter() - t0
    print(f"  exit {rc}; in-process: imports (NumPy, CasADi, SciPy, the package) "
          f"{t_import:.2f} s, command {wall:.2f} s")
    for label, _, _ in COLD_PARTS:
        t, n = totals.get(label, (0.0, 0))
        if n:
            print(f"    {label:36s} {t:7.3f} s  ({n} calls)")
    if "seed polish (NLP, build, IPOPT)" in totals:
        ipopt = totals["seed polish (NLP, build, IPOPT)"][0] \
            - totals["  polish NLP (transcription)"][0] - totals["  IPOPT creation (nlpsol)"][0]
        print(f"    {'  IPOPT and the rest of the polish':36s} {ipopt:7.3f} s")
    n_orbits = sum(v[0] for v in orbits.values())
    n_maps = sum(v[1] for v in orbits.values())
    print(f"  periodic orbits {n_orbits}, period maps {n_maps}: " + ", ".join(
        f"{k} {v[0]} / {v[1]}" for k, v in sorted(orbits.items())))


def cold_figures(repeats: int = 3) -> None:
    """``wave-ocp optimize --case 2`` cold (fresh processes): wall and CPU time, breakdown."""
    exe = Path(sys.executable).with_name("wave-ocp")
    print("wave-ocp optimize --case 2 (default boat: the whole tank), fresh processes, "
          f"{os.cpu_count()} cores (wall times are noisy on a shared machine; CPU time is "
          "user + sys of the child)")
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            run = subprocess.run([str(exe), "optimize", "--case", "2", "--out",
                                  str(Path(tmp) / f"out{i}")], capture_output=True, text=True)
            wall = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            line = [ln for ln in run.stdout.splitlines() if ln.startswith("status:")]
            print(f"  run {i + 1}: wall {wall:5.2f} s, user {after.ru_utime - before.ru_utime:5.2f}"
                  f" s, sys {after.ru_stime - before.ru_stime:4.2f} s; "
                  f"{line[0][:60] if line else run.stderr.strip()[-200:]}")
        print("  breakdown (a fresh process, the command run in-process):")
        sys.stdout.flush()
        subprocess.run([sys.executable, __file__, "--cold-child", str(Path(tmp) / "child")],
                       check=False)


if __name__ == "__main__":
    if "--cold-child" in sys.argv:
        cold_child(sys.argv[sys.argv.index("--cold-child") + 1])
    elif "--cold" in sys.argv:
        cold_figures()
    elif "--columns" in sys.argv:
        columns_figures()
    else:
        timing_figures()
        if "--quick" not in sys.argv:
            case_figures()
