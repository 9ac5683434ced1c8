"""The main job: the paper-case study end to end into ``results/`` (``make run``).

1. the reproduction of the paper's Tables 3-7 in the ``paper`` variant
   (:func:`studies.reproduce.run` -> ``results/reproduce/``);
2. the optimum per paper case in the ``consistent`` variant, each schedule verified by forward
   simulation and bounded by the convex relaxation (sweep of ``studies/paper_cases.toml`` ->
   ``results/paper_cases/``, resumable; BEM hydrodynamics and plate pressure), and the same
   under the paper's hydrodynamics (``results/paper_cases_paper_hydrodynamics/``), compared in
   ``results/hydrodynamics.md``;
3. the study report (``results/paper_cases/report.md``) and an index ``results/report.md``.

Embedded settings only (no server); a few minutes at most on two cores.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from .matrix import SOLVED, atomic_write, read_matrix
from .report import write_report
from .study import load_study
from .sweep import run_sweep


def _index(out: Path, rows: list[dict], timings: dict[str, float]) -> Path:
    from wave_actuator_ocp.models.paper_cases import PAPER_CASES
    lines = ["# Main job: the paper's four cases", "",
             "- [Reproduction of Tables 3-7 (`paper` variant)](reproduce/report.md)",
             "- [Optimal valve timing per case (`consistent` variant, BEM hydrodynamics and "
             "plate pressure), verified and bounded](paper_cases/report.md), data in "
             "`paper_cases/matrix.csv`",
             "- [The same under the paper's hydrodynamics](paper_cases_paper_hydrodynamics/"
             "report.md) and [both side by side, with A33, B33, |X3| and the RAO against "
             "frequency](hydrodynamics.md)", "",
             "| case | paper Table 7 U (m/s) | paper rule, consistent (m/s) | optimum U* (m/s) "
             "| bound (m/s) | gap (%) | verified |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        c = PAPER_CASES.get(int(r["case"])) if r.get("case") is not None else None
        def f(k: str, fmt: str = ".4g") -> str:
            v = r.get(k)
            return "" if not isinstance(v, float) or math.isnan(v) else format(v, fmt)
        bound = "upper_bound_branch_speed_m_s"
        lines.append(f"| {r['label'] or r['key']} | {c.cruise_speed_m_s if c else ''} | "
                     f"{f('baseline_speed_m_s')} | {f('cruise_speed_m_s')} | {f(bound)} | "
                     f"{f('branch_gap_pct', '.2f')} | {r.get('verified')} |")
    lines += ["", "The bound column is the convex upper bound on the speeds reachable from "
              "rest (studies/bound.py); see the study report for the global bound.", "",
              "Run times: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()), ""]
    path = out / "report.md"
    atomic_write(path, "\n".join(lines))
    return path


def run_main_job(out: str | Path = "results", workers: int = 1, progress: bool = True,
                 reproduction: bool = True) -> int:
    """Run the main job into ``out``; returns 0 when every case is solved and verified."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    if reproduction:
        from .reproduce import run as reproduce
        t0 = time.perf_counter()
        reproduce(out / "reproduce", progress=progress)
        timings["reproduction"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    study = load_study("paper_cases")
    run_sweep(study, out / "paper_cases", workers=workers, progress=progress)
    write_report(out / "paper_cases", study)
    timings["optimisation study"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    paper_hydro = study.with_overrides(name=f"{study.name}_paper_hydrodynamics",
                                       hydrodynamics="paper", plate_force="hull")
    paper_dir = out / "paper_cases_paper_hydrodynamics"
    run_sweep(paper_hydro, paper_dir, workers=workers, progress=progress)
    write_report(paper_dir, paper_hydro)
    from wave_actuator_ocp.models.parameters import Boat
    from .hydro_compare import write_comparison
    write_comparison(out, {"paper": (paper_dir, Boat(hull=paper_hydro.hull_model())),
                           "bem": (out / "paper_cases", Boat(hull=study.hull_model()))})
    timings["paper-hydrodynamics study and comparison"] = time.perf_counter() - t0
    rows = read_matrix(out / "paper_cases" / "matrix.csv")
    index = _index(out, rows, timings)
    rows = rows + read_matrix(paper_dir / "matrix.csv")
    ok = all(r["status"] in SOLVED and r["verified"] for r in rows)
    print(f"main job: {index} ({'all cases optimal and verified' if ok else 'see failures'})",
          file=sys.stderr)
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    """``python -m wave_actuator_ocp.studies.main_job [--out results] [--workers N] [--no-reproduction]``."""
    p = argparse.ArgumentParser(prog="python -m wave_actuator_ocp.studies.main_job", description=__doc__)
    p.add_argument("--out", default="results")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--no-reproduction", action="store_true")
    a = p.parse_args(argv)
    return run_main_job(a.out, a.workers, reproduction=not a.no_reproduction)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
