"""Benchmark of the periodic OCP: `python benchmarks/ocp.py [--quick]`.

Case 2, consistent variant, 100 intervals, degree 3 (Radau): NLP build, solver creation, cold
solve, warm re-solve (the same problem, and a sea state 1 % away), iterations. Without
``--quick`` also: every paper case (cruise speed, paper rule, relaxed vs bang-bang vs the
forward simulation) and the cruise speed at 50 / 100 / 200 intervals. ``--columns`` instead
times the OCP with the water-column states (Case 2, 0.5 m nozzle column, tank-water inertia
off, plate mass 0, paper hydrodynamics and hull force, c_t free; and every effect on):
``optimize`` cold (first call, NLP built), cold again (NLP cached), warm (f + 1 %),
iterations, per-iteration time, and where the time goes (:mod:`timers`); then ``verify``.
Usage: ``python benchmarks/ocp.py [--quick] [--columns]``.
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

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

if __name__ == "__main__":
    if "--columns" in sys.argv:
        columns_figures()
    else:
        timing_figures()
        if "--quick" not in sys.argv:
            case_figures()
