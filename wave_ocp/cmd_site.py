"""``wave-ocp site [RECORD] --out DIR``: one boat for a site, from a buoy's record (an NDBC
standard meteorological file) or an occurrence table (CSV): the scatter diagram, each bin's
optimum with its own spring and with one spring shared by the site (:mod:`studies.site`), and
each bin's irregular realisations with the check valves and those springs
(:mod:`studies.site_irregular`; ``--no-irregular`` leaves them out)."""
from __future__ import annotations

import argparse

from wave_actuator_ocp.models.errors import InputError, require_range

NAME = "site"
HELP = ("one boat for a site: scatter diagram, each bin's optimum, the best spring shared by "
        "every bin (the shipped NDBC 44005 year by default)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``wave-ocp site``."""
    p.add_argument("record", nargs="?", help="NDBC standard meteorological file (.txt or "
                   ".txt.gz) or occurrence table (.csv: hm0_m, te_s or tp_s, hours or "
                   "probability); default: the shipped year of NDBC 44005 (2012)")
    p.add_argument("--out", required=True, help="output folder (a second run resumes it)")
    p.add_argument("--period", default="dpd", help="buoy period turned into T_e: dpd (the "
                   "peak period, default) or apd (the average period T_m02)")
    p.add_argument("--gamma", default="3.3", help="JONSWAP peak enhancement assumed for that "
                   "conversion (default 3.3, IEC TS 62600-101)")
    p.add_argument("--hm0-step", default="1.0", help="H_m0 bin width, m (default 1)")
    p.add_argument("--te-step", default="2.0", help="T_e bin width, s (default 2)")
    p.add_argument("--calm", default="0.1", help="H_m0 below which a sea state is calm, m")
    p.add_argument("--intervals", default="40", help="collocation intervals per period")
    p.add_argument("--c-t-max", default="5e7", help="the spring's upper bound, N/m")
    p.add_argument("--timeout", default="300", help="wall-time limit per solve, s")
    p.add_argument("--no-paper-design", action="store_true",
                   help="do not apply the paper's spring (20 N/m) to the site")
    p.add_argument("--irregular-duration", default="600", metavar="S",
                   help="record length of each irregular realisation of a bin, s (60-7200, "
                   "default 600; after a 20 s ramp and a 120 s surge pilot)")
    p.add_argument("--irregular-seeds", default="1", metavar="N",
                   help="irregular realisations per bin and spring, seeds 1..N (1-20, "
                   "default 1)")
    p.add_argument("--no-irregular", action="store_true",
                   help="do not simulate the bins' irregular realisations (check valves with "
                   "the bin's own spring and the site design's)")
    p.add_argument("--design-nlp", action="store_true",
                   help="solve the multi-scenario NLP from the site design too: every bin's "
                   "OCP in one NLP, c_t shared, the valve timing free per bin, the site mean "
                   "speed maximised, each bin verified (design.json design_nlp, design_nlp/; "
                   "off by default)")
    p.add_argument("--design-nozzle", action="store_true",
                   help="share and design the nozzle radius too in that NLP (implies "
                   "--design-nlp; the spring neutral is the boat's: the default hull refuses "
                   "another)")
    p.add_argument("--inner", default="continuation", metavar="continuation|sweep",
                   help="how a design's bins are solved: continuation (default: each bin's "
                   "polished OCP continued in the spring from its own optimum, verified; a "
                   "bin it does not give solved in full) or sweep (every bin solved in full "
                   "at every design: tens of times slower)")
    p.add_argument("--retry-failed", action="store_true",
                   help="solve again the bins whose solve failed or timed out in an earlier run "
                   "into --out, and simulate again their failed irregular realisations (kept "
                   "otherwise)")
    p.add_argument("--workers", default="1", help="parallel workers (1 runs in this process)")
    p.add_argument("--dask", metavar="ADDRESS|local",
                   help="run on a Dask scheduler (tcp://host:8786) or a LocalCluster ('local')")


def run(args: argparse.Namespace) -> int:
    """Run (or resume) the site study; exit 1 when no design was solved in every bin, or
    the multi-scenario NLP asked for gave none verified in every bin."""
    from wave_actuator_ocp.result_dir import prepare_out
    from wave_actuator_ocp.studies.executors import check_executor
    from wave_actuator_ocp.studies.site import IRREGULAR_DURATION_RANGE_S, \
        IRREGULAR_SEEDS_RANGE, SiteSettings
    from wave_actuator_ocp.studies.site_report import site_study

    from .common import _int
    if args.period not in ("dpd", "apd"):
        raise InputError("period", "dpd or apd", args.period)
    settings = SiteSettings(
        hm0_step_m=require_range("hm0-step", args.hm0_step, 0.05, 10.0, unit="m"),
        te_step_s=require_range("te-step", args.te_step, 0.1, 20.0, unit="s"),
        calm_hm0_m=require_range("calm", args.calm, 0.0, 5.0, unit="m"),
        period=args.period, gamma=require_range("gamma", args.gamma, 1.0, 10.0),
        intervals=_int("intervals", args.intervals, 8, 400),
        c_t_max=require_range("c-t-max", args.c_t_max, 1.0, 1e10, unit="N/m"),
        timeout_s=require_range("timeout", args.timeout, 1.0, 1e6, unit="s"),
        paper_design=not args.no_paper_design, irregular=not args.no_irregular,
        irregular_duration_s=require_range("irregular-duration", args.irregular_duration,
                                           *IRREGULAR_DURATION_RANGE_S, unit="s"),
        irregular_seeds=_int("irregular-seeds", args.irregular_seeds, *IRREGULAR_SEEDS_RANGE),
        design_nlp=bool(args.design_nlp), design_nozzle=bool(args.design_nozzle),
        inner=args.inner)
    workers = _int("workers", args.workers, 1, 512)
    check_executor(workers, args.dask)
    from wave_actuator_ocp.models.site import SHIPPED_RECORD, read_site
    record = read_site(args.record or SHIPPED_RECORD, settings.period, settings.gamma)
    prepare_out(args.out)
    res = site_study(record, args.out, settings, workers=workers, dask=args.dask,
                     retry_failed=args.retry_failed)
    best, adj = res.site_design, res.adjustable_mean_m_s
    missing = [k for k, u in res.adjustable.items() if u != u]
    print("adjustable spring (each bin its own): " + (
        f"site mean {adj:.4f} m/s" if not missing else
        f"no site mean, bins not solved: {', '.join(missing)} (statuses in "
        f"{args.out}/adjustable/matrix.csv; --retry-failed solves them again)"))
    _print_irregular(res, args.out)
    if best is None:
        print(f"no design was solved in every bin; see {args.out}/report.md")
        return 1
    print(f"site design c_t = {best.c_t_N_m:.3g} N/m: site mean {best.site_mean_m_s:.4f} m/s "
          f"({best.site_mean_m_s * 86.4:.1f} km/day); checks {res.checks}")
    nlp_ok = _print_nlp(res)
    print(f"wrote {args.out}/scatter.csv, bins.csv, design.json, report.md")
    return 0 if nlp_ok else 1


def _print_nlp(res) -> bool:
    """The multi-scenario NLP's line (when it was asked for); False when it was asked for
    and gave no design verified in every bin (not run, not converged, a bin unverified)."""
    r = res.design_nlp
    if r is None:
        return True
    if r.get("status") == "not run":
        print(f"multi-scenario NLP not run: {r.get('note', '')}")
        return False
    if not r.get("converged"):
        print(f"multi-scenario NLP did not converge ({r['status']}): no design")
        return False
    print(f"multi-scenario NLP: c_t = {r['c_t_N_m']:.4g} N/m, nozzle radius "
          f"{r['nozzle_radius_m']:.4g} m: site mean {r['site_mean_speed_m_s']:.4f} m/s; "
          f"{r['verified_bins']} of {len(r['bins'])} bins verified")
    return r["verified_bins"] == len(r["bins"])


def _print_irregular(res, out: str) -> None:
    """One line per spring kind: the irregular site mean, or the bins it misses."""
    irr = res.irregular
    if irr is None:
        return
    for name, f in (("adjustable spring", irr.adjustable), ("site design", irr.site_design)):
        if f.missing:
            print(f"irregular seas, check valves, {name}: no site mean, bins missing: "
                  f"{', '.join(f.missing)} (statuses in {out}/report.md)")
        else:
            print(f"irregular seas, check valves, {name}: site mean {f.site_mean_m_s:.4f} m/s "
                  f"({f.site_mean_m_s * 86.4:.1f} km/day)")
