"""The main job: the paper-case study end to end into ``results/`` (``make run``).

1. the reproduction of the paper's Tables 3-7 in the ``paper`` variant
   (:func:`studies.reproduce.run` -> ``results/reproduce/``);
2. the optimum per paper case in the ``consistent`` variant, each schedule verified by forward
   simulation and bounded by the convex relaxation (sweep of ``studies/paper_cases.toml`` ->
   ``results/paper_cases/``, resumable; BEM hydrodynamics and plate pressure), and the same
   under the paper's hydrodynamics (``results/paper_cases_paper_hydrodynamics/``), compared in
   ``results/hydrodynamics.md``;
3. what each hydraulic effect does (water columns, plate mass, tank water and its header;
   c_t = 0 and optimised) for paper Case 2 under the default BEM hull with the plate pressure
   (:mod:`studies.ablation` -> ``results/ablation/case2/``; the other cases with
   ``wave-ocp ablate --case N``: about 3 minutes each);
4. the study report (``results/paper_cases/report.md``), an index ``results/report.md`` and
   ``results/results.md``, the results page of the documentation site (the headline tables,
   the hydrodynamics comparison, Table 7, the ablation and the figures, with the date, the
   machine and the command; :mod:`studies.results_page`, included by ``make docs``).

Embedded settings only (no server); a few minutes at most on two cores.

Results are reused only while their inputs and the code are unchanged: each part has a
fingerprint (SHA-256 of every source file of the package, the study file, the versions of the
numerical libraries) in ``results/fingerprints.json``; a part whose fingerprint changed is
recomputed from scratch (its directory replaced), one whose fingerprint matches is kept. The
last lines printed are the headline numbers: each case's optimum and whether it was verified.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import hashlib
import json
import shutil

from wave_actuator_ocp.models.errors import InputError

from .fingerprint import code_fingerprint
from .matrix import atomic_write, read_matrix
from .report import write_report
from .ablation import CONFIGURATIONS, AblationSettings
from .study import load_study
from .sweep import run_sweep


def _index(out: Path, rows: list[dict], timings: dict[str, float]) -> Path:
    from wave_actuator_ocp.models.paper_cases import PAPER_CASES
    lines = ["# Main job: the paper's four cases", "",
             "- [Reproduction of Tables 3-7 (`paper` variant)](reproduce/report.md)",
             "- [Optimal valve timing and spring per case (`consistent` variant, the default "
             "boat: the whole tank, BEM hydrodynamics and plate pressure), verified and "
             "bounded](paper_cases/report.md), data in `paper_cases/matrix.csv`",
             "- [The same under the paper's hydrodynamics](paper_cases_paper_hydrodynamics/"
             "report.md) and [both side by side, with A33, B33, |X3| and the RAO against "
             "frequency](hydrodynamics.md)",
             "- What each hydraulic effect (water columns, plate mass, tank water and its "
             "header) does to the optimum under the BEM hull, with c_t = 0 and optimised: "
             + ", ".join(
                 f"[Case {n}](ablation/case{n}/report.md)" for n in ABLATION_CASES), "",
             "| case | paper Table 7 U (m/s) | paper rule, consistent (m/s) | optimum U* (m/s) "
             "| c_t* (N/m) | bound (m/s) | gap (%) | verified |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c = PAPER_CASES.get(int(r["case"])) if r.get("case") is not None else None
        def f(k: str, fmt: str = ".4g") -> str:
            v = r.get(k)
            return "" if not isinstance(v, float) or math.isnan(v) else format(v, fmt)
        bound = "upper_bound_branch_speed_m_s"
        lines.append(f"| {r['label'] or r['key']} | {c.cruise_speed_m_s if c else ''} | "
                     f"{f('baseline_speed_m_s')} | {f('cruise_speed_m_s')} | "
                     f"{f('c_t_N_m', '.3g')} | {f(bound)} | "
                     f"{f('branch_gap_pct', '.2f')} | {r.get('verified')} |")
    lines += ["", "The bound column is the convex upper bound on the speeds reachable from "
              "rest (studies/bound.py); see the study report for the global bound.", "",
              "Run times: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()), ""]
    path = out / "report.md"
    atomic_write(path, "\n".join(lines))
    return path


#: Paper cases whose hydraulic effects are ablated (each is 10 coarse solves).
#: The paper cases of the main job's ablation (14 solves each, ~3 min on one core; the main
#: job stays under 5 minutes on two).
ABLATION_CASES = (2,)
#: The ablation's mesh in the main job: a comparison of effects, not a converged figure
#: (Case 2's polished optimum with the nozzle column agrees to 1e-6 m/s between 30 and 120
#: intervals, tests/test_hydraulics_ocp.py), so the coarse mesh keeps ``make run`` short.
#: The main job's ablation: every effect, not the closure-law variant (``wave-ocp ablate``
#: solves that too), 40 s a row (a soft spring's reach check with every effect on takes
#: minutes: such a row is a labelled ``timeout``).
ABLATION_SETTINGS = AblationSettings(
    intervals=40, row_time_limit_s=40.0,
    configurations=tuple(c for c, _ in CONFIGURATIONS if c != "columns, closure at rest"))


def _ablation_boat(n: int):
    """Paper case ``n``'s default boat (the BEM hull with the plate pressure; the ablation
    sets the tank of each configuration)."""
    from wave_actuator_ocp.models.paper_cases import PAPER_CASES
    return PAPER_CASES[n].boat


def ablate_case(n: int, out_dir: str, workers: int = 1) -> int:
    """One paper case's ablation into ``out_dir`` (a process-pool task, or its rows
    ``workers`` at a time); returns ``n``."""
    from wave_actuator_ocp.models.paper_cases import PAPER_CASES
    from .ablation import run_ablation
    case = PAPER_CASES[n]
    run_ablation(_ablation_boat(n), case.sea, out_dir, ABLATION_SETTINGS, case.initial_speed,
                 progress=True, workers=workers)
    return n


def _ablations(out: Path, code: str, notes: list[str], workers: int = 1) -> None:
    """``out/ablation/case{N}/`` (studies/ablation.py) under the default BEM hull; the
    cases whose fingerprint changed are recomputed, ``workers`` at a time (processes)."""
    todo: dict[int, str] = {}
    for n in ABLATION_CASES:
        part = f"ablation/case{n}"
        fp = hashlib.sha256(f"{part}:{code}:{ABLATION_SETTINGS}".encode()).hexdigest()[:16]
        if _fresh(out, part, fp, "report.md"):
            notes.append(f"ablation case {n} reused (fingerprint {fp})")
        else:
            todo[n] = fp
    if not todo:
        return
    t0 = time.perf_counter()
    print(f"ablation: {len(todo)} paper case(s), {2 * len(ABLATION_SETTINGS.selected())} "
          f"solves each, {workers} at a time", flush=True)

    def done(k: int, n: int) -> None:  # recorded as soon as it is finished
        _record(out, f"ablation/case{n}", todo[n])
        notes.append(f"ablation case {n} recomputed (fingerprint {todo[n]})")
        print(f"[{k}/{len(todo)}] ablation case {n} done ({time.perf_counter() - t0:.0f} s)",
              flush=True)
    def failed(k: int, n: int, exc: Exception) -> None:  # a row is a row; a case is a note
        why = " ".join(f"{type(exc).__name__}: {exc}".split())[:200]
        notes.append(f"ablation case {n} FAILED ({why}); it is recomputed by the next run")
        print(f"[{k}/{len(todo)}] ablation case {n} failed: {why}", flush=True)
    if workers > 1 and len(todo) > 1:
        from concurrent.futures import as_completed

        from .executors import worker_pool
        with worker_pool(min(workers, len(todo))) as ex:
            futures = {ex.submit(ablate_case, n, str(out / f"ablation/case{n}")): n
                       for n in todo}
            for k, f in enumerate(as_completed(futures), start=1):
                try:
                    done(k, f.result())
                except Exception as exc:  # noqa: BLE001 - the worker died, a write failed
                    failed(k, futures[f], exc)
    else:
        for k, n in enumerate(list(todo), start=1):  # one case: its rows in parallel
            try:
                done(k, ablate_case(n, str(out / f"ablation/case{n}"), workers))
            except Exception as exc:  # noqa: BLE001 - as above
                failed(k, n, exc)


FINGERPRINTS = "fingerprints.json"


def _site_scatter(out: Path) -> str:
    """The shipped buoy year's scatter diagram (IEC bins, 0.5 m x 1 s) into ``out/site``:
    ``scatter.csv`` and ``scatter.png``; the site study itself (``make site``, ``wave-ocp
    site``) solves every bin and is not part of the main job (tens of minutes)."""
    from wave_actuator_ocp.models.scatter import scatter_diagram
    from wave_actuator_ocp.models.site import SHIPPED_RECORD, read_ndbc_stdmet
    from wave_actuator_ocp.simulation.irregular_io import write_text_atomic

    from .site_report import scatter_figure
    d = scatter_diagram(read_ndbc_stdmet(SHIPPED_RECORD))
    folder = out / "site"
    folder.mkdir(parents=True, exist_ok=True)
    cols = ("status", "hm0_lo_m", "hm0_hi_m", "te_lo_s", "te_hi_s", "hm0_m", "te_s", "hours",
            "probability", "energy_flux_W_per_m", "records")
    lines = [",".join(cols)] + [",".join(f"{getattr(b, c):.10g}" if isinstance(
        getattr(b, c), float) else str(getattr(b, c)) for c in cols) for b in d.bins]
    write_text_atomic(folder / "scatter.csv", "\n".join(lines) + "\n")
    scatter_figure(d, folder / "scatter.png", "NDBC 44005, 2012: hours per bin")
    return (f"site scatter diagram: {len(d.bins)} bins, {d.hours_counted:.0f} h counted, mean "
            f"energy flux {d.mean_energy_flux_W_per_m / 1000:.2f} kW/m ({folder})")


def _fingerprints(out: Path) -> dict:
    try:
        d = json.loads((out / FINGERPRINTS).read_text())
    except (OSError, ValueError):
        return {}
    return d if isinstance(d, dict) else {}


def _fresh(out: Path, part: str, fp: str, marker: str) -> bool:
    """True if ``out/part`` holds a finished result of this fingerprint; otherwise the old
    directory (if any) is removed so the part is recomputed from scratch."""
    d = out / part
    if _fingerprints(out).get(part) == fp and (d / marker).is_file():
        return True
    if d.is_dir() and ((d / "study.json").is_file() or (d / "run.json").is_file()
                       or (d / "reproduce.json").is_file()):
        from wave_actuator_ocp.result_dir import hold_lock, release_lock
        hold_lock(d, "main job")  # refused (one line) while another run works in it
        try:
            shutil.rmtree(d)
        finally:
            release_lock(d)
    return False


def _record(out: Path, part: str, fp: str) -> None:
    d = _fingerprints(out)
    d[part] = fp
    atomic_write(out / FINGERPRINTS, json.dumps(d, indent=1) + "\n")


def headline(rows: list[dict]) -> list[str]:
    """One line per paper case: the optimum, its status and whether it was verified."""
    out = []
    for r in rows:
        u = r.get("cruise_speed_m_s")
        per = r.get("periodic_speed_m_s")
        if isinstance(u, float) and math.isfinite(u):
            ct = r.get("c_t_N_m")
            what = f"optimum U* = {u:.4f} m/s" + (
                f" at c_t* = {ct:.3g} N/m" if isinstance(ct, float) and math.isfinite(ct)
                else "")
        elif isinstance(per, float) and math.isfinite(per):
            what = (f"periodic optimum {per:.4f} m/s, not a cruise speed (reached from rest: "
                    f"{r.get('reached_speed_m_s', math.nan):.4f} m/s)")
        else:
            what = "no optimum"
        ver = "verified" if r.get("verified") else "NOT verified"
        out.append(f"  {r.get('label') or r['key']}: {what}; {r['status']}, {ver}")
    return out


def run_main_job(out: str | Path = "results", workers: int = 1, progress: bool = True,
                 reproduction: bool = True) -> int:
    """Run the main job into ``out``; returns 0 when every case is solved and verified.
    ``out`` is locked for the whole run (a second main job into it is refused)."""
    from wave_actuator_ocp.result_dir import run_scope
    with run_scope():  # every lock taken below is released when the job ends
        return _run_main_job(out, workers, progress, reproduction)


def _run_main_job(out: str | Path, workers: int, progress: bool, reproduction: bool) -> int:
    from wave_actuator_ocp.result_dir import prepare_out
    command = " ".join(["python -m wave_actuator_ocp.studies.main_job", "--out", str(out),
                        "--workers", str(workers)] + ([] if reproduction else
                                                      ["--no-reproduction"]))
    out = prepare_out(out)
    from wave_actuator_ocp.result_dir import hold_lock
    hold_lock(out, "main job")  # one main job per directory, for the whole run
    timings: dict[str, float] = {}
    code = code_fingerprint()
    notes = []
    if reproduction:
        fp = hashlib.sha256(f"reproduce:{code}".encode()).hexdigest()[:16]
        if _fresh(out, "reproduce", fp, "reproduce.json"):
            notes.append(f"reproduction reused (code and inputs unchanged, fingerprint {fp})")
        else:
            from wave_actuator_ocp.result_dir import staged_run

            from .reproduce import run as reproduce
            t0 = time.perf_counter()
            with staged_run(out / "reproduce", "reproduce") as tmp:
                reproduce(tmp, progress=progress)
            timings["reproduction"] = time.perf_counter() - t0
            _record(out, "reproduce", fp)
            notes.append(f"reproduction recomputed (fingerprint {fp})")
    study = load_study("paper_cases")
    fp = hashlib.sha256(f"paper_cases:{code}:{study.fingerprint()}:"
                        f"{json.dumps([p.key for p in study.sea_points])}".encode()
                        ).hexdigest()[:16]
    t0 = time.perf_counter()
    if _fresh(out, "paper_cases", fp, "report.md"):
        notes.append(f"optimisation study reused (fingerprint {fp})")
    else:
        run_sweep(study, out / "paper_cases", workers=workers, progress=progress)
        write_report(out / "paper_cases", study)
        _record(out, "paper_cases", fp)
        notes.append(f"optimisation study recomputed (fingerprint {fp})")
    timings["optimisation study"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    paper_hydro = study.with_overrides(name=f"{study.name}_paper_hydrodynamics",
                                       hydrodynamics="paper", plate_force="hull")
    part = "paper_cases_paper_hydrodynamics"
    paper_dir = out / part
    fp = hashlib.sha256(f"{part}:{code}:{paper_hydro.fingerprint()}:"
                        f"{json.dumps([p.key for p in paper_hydro.sea_points])}".encode()
                        ).hexdigest()[:16]
    if _fresh(out, part, fp, "report.md"):
        notes.append(f"paper-hydrodynamics study reused (fingerprint {fp})")
    else:
        run_sweep(paper_hydro, paper_dir, workers=workers, progress=progress)
        write_report(paper_dir, paper_hydro)
        _record(out, part, fp)
        notes.append(f"paper-hydrodynamics study recomputed (fingerprint {fp})")
    from wave_actuator_ocp.models.parameters import Boat
    from .hydro_compare import write_comparison
    sweeps = {"paper": (paper_dir, Boat(hull=paper_hydro.hull_model())),
              "bem": (out / "paper_cases", Boat(hull=study.hull_model()))}
    write_comparison(out, sweeps)
    timings["paper-hydrodynamics study and comparison"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    _ablations(out, code, notes, workers)
    timings["ablation of the hydraulic effects"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    notes.append(_site_scatter(out))
    timings["the shipped buoy year's scatter diagram"] = time.perf_counter() - t0
    rows = read_matrix(out / "paper_cases" / "matrix.csv")
    paper_rows = read_matrix(paper_dir / "matrix.csv")
    index = _index(out, rows, timings)
    from .hydro_compare import comparison_rows
    from .results_page import write_results_page
    page = write_results_page(out, rows, paper_rows, command=command,
                              hydro=comparison_rows(sweeps), ablation_cases=ABLATION_CASES,
                              timings=timings)
    ok = all(r["status"] == "optimal" and r["verified"] for r in rows + paper_rows)
    print("; ".join(notes), file=sys.stderr)
    print(f"main job: {index}")
    print("headline (consistent variant, the default boat: the whole tank, BEM "
          "hydrodynamics and plate pressure; optimal valve timing and spring per paper case):")
    print("\n".join(headline(rows)))
    print("the same under the paper's hydrodynamics (hull force):")
    print("\n".join(headline(paper_rows)))
    print(f"side by side: {out / 'hydrodynamics.md'}")
    print(f"results page: {page} (`make docs` includes it)")
    print("all cases optimal and verified" if ok else
          "NOT all cases optimal and verified: see results/paper_cases*/report.md")
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    """``python -m wave_actuator_ocp.studies.main_job [--out results] [--workers N] [--no-reproduction]``."""
    p = argparse.ArgumentParser(prog="python -m wave_actuator_ocp.studies.main_job", description=__doc__)
    p.add_argument("--out", default="results")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--no-reproduction", action="store_true")
    a = p.parse_args(argv)
    from wave_actuator_ocp import limits
    with limits.interrupt_handlers():  # Ctrl-C / SIGTERM: one line, exit 130 / 143
        try:
            code = run_main_job(a.out, a.workers, reproduction=not a.no_reproduction)
            got = limits.received()
            if got is None:
                return code
            code = limits.exit_code(signum=got)
        except KeyboardInterrupt as exc:
            code = limits.exit_code(exc)
        except InputError as exc:  # a directory in use, a bad --out: one line
            print(f"main job: error: {exc}", file=sys.stderr)
            return 2
    print("main job: " + ("terminated" if code == 143 else "interrupted"), file=sys.stderr)
    if argv is None:
        limits.exit_now(code)
    return code


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
