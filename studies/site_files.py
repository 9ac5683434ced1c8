"""The site study's files as data: ``bins.csv``'s rows and ``design.json``'s record
(:mod:`studies.site`; the report and its figures are :mod:`studies.site_report`)."""
from __future__ import annotations

import csv
import io
import math

from wave_actuator_ocp.models.scatter import ScatterDiagram

from .site import AVAILABILITY_SPEED_M_S, SiteResult, _num
from .site_bins import bin_key, sea_bins

BIN_COLUMNS = ("key", "status", "hm0_lo_m", "hm0_hi_m", "te_lo_s", "te_hi_s", "hm0_m", "te_s",
               "regular_height_m", "frequency_hz", "hours", "probability",
               "energy_flux_W_per_m", "U_adjustable_m_s", "c_t_adjustable_N_m",
               "U_site_design_m_s", "c_t_site_design_N_m", "contribution_m_s",
               "u_irregular_adjustable_m_s", "u_irregular_adjustable_se_m_s",
               "u_irregular_site_m_s", "u_irregular_site_se_m_s")


def bins_rows(res: SiteResult) -> list[dict]:
    """One row per scatter row (calms, sea bins, breaking bins): occurrence, energy flux,
    the adjustable spring's U and c_t, the site design's U and c_t, p U, and the irregular
    figures with both springs and their standard errors (m/s; NaN where not simulated or
    failed, 0 for the calms)."""
    rows, i = [], 0
    best, irr = res.site_design, res.irregular
    for b in res.diagram.bins:
        key = "calm" if b.status == "calm" else ""
        u_adj = c_adj = u_site = math.nan
        ir = [math.nan] * 4
        if b.status == "sea":
            key = bin_key(i)
            u_adj, c_adj = res.adjustable[key], res.adjustable_springs[key]
            u_site = best.speeds.get(key, math.nan) if best is not None else math.nan
            if irr is not None:
                ir = [f.get(key, math.nan) for x in (irr.adjustable, irr.site_design)
                      for f in (x.speeds, x.stderr)]
            i += 1
        elif b.status == "calm":
            u_adj = u_site = 0.0
            ir = [0.0] * 4 if irr is not None else ir
        elif b.status == "breaking":
            key = "breaking"
        rows.append({"key": key, "status": b.status, "hm0_lo_m": b.hm0_lo_m,
                     "hm0_hi_m": b.hm0_hi_m, "te_lo_s": b.te_lo_s, "te_hi_s": b.te_hi_s,
                     "hm0_m": b.hm0_m, "te_s": b.te_s, "regular_height_m": b.regular_height_m,
                     "frequency_hz": 1.0 / b.te_s, "hours": b.hours,
                     "probability": b.probability,
                     "energy_flux_W_per_m": b.energy_flux_W_per_m,
                     "U_adjustable_m_s": u_adj, "c_t_adjustable_N_m": c_adj,
                     "U_site_design_m_s": u_site,
                     "c_t_site_design_N_m": best.c_t_N_m if best is not None else math.nan,
                     "contribution_m_s": b.probability * u_site,
                     "u_irregular_adjustable_m_s": ir[0], "u_irregular_adjustable_se_m_s": ir[1],
                     "u_irregular_site_m_s": ir[2], "u_irregular_site_se_m_s": ir[3]})
    return rows


def csv_text(rows: list[dict], columns: tuple[str, ...]) -> str:
    """CSV text of ``rows`` (dicts) in ``columns``: floats to 10 digits, NaN empty."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow(["" if isinstance(r[c], float) and not math.isfinite(r[c]) else
                    (f"{r[c]:.10g}" if isinstance(r[c], float) else r[c]) for c in columns])
    return buf.getvalue()


def availability(diagram: ScatterDiagram, speeds: dict[str, float]) -> float | None:
    """The share of the counted hours with U >= :data:`AVAILABILITY_SPEED_M_S` (calms below
    it), -; None when a sea bin has no speed."""
    hours = 0.0
    for i, b in enumerate(sea_bins(diagram)):
        u = speeds.get(bin_key(i), math.nan)
        if not math.isfinite(u):
            return None
        hours += b.hours if u >= AVAILABILITY_SPEED_M_S else 0.0
    return hours / diagram.hours_counted


AVAILABILITY_KEY = f"availability_at_{AVAILABILITY_SPEED_M_S:g}_m_s"


def site_figures(diagram: ScatterDiagram, mean_m_s: float, speeds: dict[str, float],
                 missing: list[str]) -> dict:
    """A spring kind's site figures: the mean speed (m/s), the range (km/day = U * 86.4), the
    availability and the bins missing (then the first two null)."""
    return {"site_mean_speed_m_s": _num(mean_m_s), "range_km_per_day": _num(mean_m_s * 86.4),
            AVAILABILITY_KEY: availability(diagram, speeds), "missing_bins": list(missing)}


def irregular_record(res: SiteResult) -> dict | None:
    """design.json's ``irregular``: the settings, per spring kind the site figures beside
    the regular ones and the bins' statuses; None when not simulated."""
    irr, d = res.irregular, res.diagram
    if irr is None:
        return None
    from .site_irregular import PILOT_S, RAMP_S, START_SPEED_M_S  # noqa: PLC0415
    best = res.site_design
    reg = {"adjustable": (res.adjustable_mean_m_s, res.adjustable,
                          [k for k, u in res.adjustable.items() if not math.isfinite(u)]),
           "site_design": (math.nan, {}, []) if best is None else
           (best.site_mean_m_s, best.speeds, best.missing)}
    out = {"duration_s": irr.duration_s, "realisations_per_bin": irr.seeds,
           "ramp_s": RAMP_S, "pilot_s": PILOT_S, "spectrum": "jonswap", "gamma": irr.gamma,
           "start_speed": f"the bin's regular U_i* ({START_SPEED_M_S:g} m/s where none)",
           "max_balance_error_rel": irr.max_balance_error_rel,
           "simulated_this_run": irr.simulated, "kept_from_before": irr.kept,
           "redone_bins": irr.redone_bins, "wall_time_s": irr.wall_time_s}
    for v in ("adjustable", "site_design"):
        f = irr.figures(v)
        out[v] = {"irregular": site_figures(d, f.site_mean_m_s, f.speeds, f.missing),
                  "regular": site_figures(d, *reg[v]),
                  "statuses": {k: s for k, s in f.statuses.items() if s != "ok"}}
        if v == "site_design":
            out[v]["c_t_N_m"] = None if best is None else best.c_t_N_m
    return out


def design_record(res: SiteResult) -> dict:
    """design.json: the site, the designs compared, the checks, the irregular figures."""
    d, best = res.diagram, res.site_design
    counted = [b for b in d.bins if b.counted]
    irregular = irregular_record(res)
    nlp = {} if res.design_nlp is None else {"design_nlp": res.design_nlp}
    designed = "only the spring is designed (nozzle and spring neutral are the boat's)"
    if res.design_nlp is not None:
        designed = ("the spring is designed by the outer search and, in design_nlp, by the "
                    "multi-scenario NLP" + (" with the nozzle radius" if "nozzle_radius" in
                                            res.design_nlp.get("design_variables", []) else "")
                    + " (the spring neutral is the boat's)")
    return {
        "record": res.record.source, "period_source": res.record.period_source,
        "hours": {"total": d.hours_total, "counted": d.hours_counted,
                  "breaking": d.hours_breaking, "out_of_range": d.hours_out_of_range,
                  "missing_records": d.records_missing},
        "bins": {"sea": len(sea_bins(d)), "counted_rows": len(counted),
                 "hm0_edges_m": d.hm0_edges_m.tolist(), "te_edges_s": d.te_edges_s.tolist(),
                 "calm_hm0_m": d.calm_hm0_m},
        "mean_energy_flux_W_per_m": d.mean_energy_flux_W_per_m,
        "adjustable": {"site_mean_speed_m_s": _num(res.adjustable_mean_m_s),
                       "range_km_per_day": _num(res.adjustable_mean_m_s * 86.4),
                       AVAILABILITY_KEY: availability(d, res.adjustable)},
        "site_design": None if best is None else {
            **best.as_dict(), AVAILABILITY_KEY: availability(d, best.speeds)},
        "most_frequent_bin_design": None if res.most_frequent is None
        else res.most_frequent.as_dict(),
        "designs": [x.as_dict() for x in res.designs],
        "checks": res.checks, "wall_time_s": res.wall_time_s,
        "irregular": irregular,
        **nlp,
        "note": "each sea bin met as its energy-equivalent regular wave (H_m0/sqrt 2, T_e), "
                f"head seas; calms at U = 0; {designed}; the irregular figures are the check "
                "valves alone "
                "in JONSWAP realisations of each bin with the spring given (the bin's own or "
                "the site design's), not re-tuned",
    }


__all__ = ["BIN_COLUMNS", "bins_rows", "csv_text", "availability", "AVAILABILITY_KEY",
           "site_figures", "irregular_record", "design_record"]
