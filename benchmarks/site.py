"""The site study's designs: continued against solved in full (run: python benchmarks/site.py
[--quick] [--workers N]).

A site of two sea bins (an occurrence table: H_m0 1.5 m at T_e 6 s for 500 h, 1.0 m at 8 s
for 300 h, calms 100 h), the default boat (the whole tank), 40 intervals, no irregular
realisations, the paper's design left out. The study is run twice into fresh folders: with
the default inner solves (each bin's own optimum continued in the spring and verified,
``inner`` continuation) and with every bin solved in full at every design (``inner``
sweep; left out with ``--quick``). For each it prints the adjustable sweep's wall time, the
designs evaluated, the wall time per design and per bin-design, the bins solved in full
(fallbacks), the site design and its site mean speed; then, over the designs both
evaluated, the largest difference of a bin's speed between the two and of the site mean.
The whole shipped year's figures come from ``make site`` (design.json ``wall_time_s`` per
design in ``continuation/c_t_<c>/``). Timings on a shared 2-core machine are noisy.
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

TABLE = "hm0_m,te_s,hours\n0.05,5.0,100\n1.5,6.0,500\n1.0,8.0,300\n"


def _run(table: Path, out: Path, inner: str, workers: int):
    from wave_actuator_ocp.studies.site import SiteSettings, run_site_study
    settings = SiteSettings(paper_design=False, irregular=False, inner=inner)
    t0 = time.perf_counter()
    res = run_site_study(table, out, settings, workers=workers, progress=False)
    return res, time.perf_counter() - t0


def _adjustable_s(out: Path) -> float:
    from wave_actuator_ocp.studies.matrix import read_matrix
    rows = read_matrix(out / "adjustable" / "matrix.csv")
    return float(sum(float(r["wall_time_s"] or 0.0) for r in rows))


def main(quick: bool = False, workers: int = 1) -> None:
    inners = ("continuation",) if quick else ("continuation", "sweep")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        table = Path(tmp) / "site.csv"
        table.write_text(TABLE)
        print(f"site study, 2 sea bins + calms, default boat, 40 intervals, {workers} "
              "worker(s):")
        print("  inner         wall_s  adjustable_s  designs  s/design  s/bin-design  "
              "fallbacks  site c_t (N/m)  site mean (m/s)")
        for inner in inners:
            out = Path(tmp) / inner
            res, wall = _run(table, out, inner, workers)
            results[inner] = res
            n = len(res.designs)
            fall = sum(m != inner and m != "continuation" for d in res.designs
                       for m in d.methods.values()) if inner == "continuation" else 0
            bins = len(res.adjustable)
            adj = _adjustable_s(out)
            per = (wall - adj) / max(n, 1)
            best = res.site_design
            c = f"{best.c_t_N_m:.3g}" if best else "none"
            u = f"{best.site_mean_m_s:.6f}" if best else "none"
            print(f"  {inner:12s} {wall:7.1f} {adj:13.1f} {n:8d} {per:9.1f} "
                  f"{per / max(bins, 1):13.2f} {fall:10d}  {c:>14s}  {u:>15s}")
    if len(results) == 2:
        a, b = results["continuation"], results["sweep"]
        by_c = {d.c_t_N_m: d for d in b.designs}
        du = dm = 0.0
        for d in a.designs:
            other = by_c.get(d.c_t_N_m)
            if other is None:
                continue
            for k, u in d.speeds.items():
                v = other.speeds.get(k, math.nan)
                if math.isfinite(u) and math.isfinite(v):
                    du = max(du, abs(u - v) / v)
            if math.isfinite(d.site_mean_m_s) and math.isfinite(other.site_mean_m_s):
                dm = max(dm, abs(d.site_mean_m_s - other.site_mean_m_s)
                         / other.site_mean_m_s)
        shared = len(set(by_c) & {d.c_t_N_m for d in a.designs})
        print(f"  over the {shared} designs both evaluated: largest relative difference of a "
              f"bin's speed {du:.2e}, of the site mean {dm:.2e}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the continued designs only")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (default 1)")
    a = ap.parse_args()
    from wave_actuator_ocp.models.errors import InputError, check_int
    try:
        n = check_int("workers", a.workers, 1, 64)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    main(a.quick, n)
