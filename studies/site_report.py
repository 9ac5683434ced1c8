"""The site study's files: ``scatter.csv``, ``bins.csv``, ``design.json``, ``report.md`` and
its figures (the scatter diagram, the speed matrix under the site design, each bin's
contribution to the site mean, the designs compared, and the regular against the irregular
speed per bin), and :func:`site_study`, the study and its files in one call (``wave-ocp
site``, ``wao.site_study``).

A bin without a speed is drawn as missing — hatched and labelled with its status — never as
a zero; calms and breaking bins are labelled as such.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from wave_actuator_ocp.simulation.irregular_io import write_text_atomic
from wave_actuator_ocp.simulation.plots import file_axes


def _save(fig, path: Path) -> Path:
    """Write ``fig`` to ``path`` atomically (a temporary file beside it, then renamed)."""
    import os  # noqa: PLC0415
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=110, format="png")
    os.replace(tmp, path)
    return path

from wave_actuator_ocp.models.site import SiteRecord

from .site import AVAILABILITY_SPEED_M_S, SiteResult, SiteSettings, bin_key, run_site_study, \
    sea_bins
from .site_files import AVAILABILITY_KEY, BIN_COLUMNS, bins_rows, csv_text, design_record, \
    irregular_record


def _cell_index(edges: np.ndarray, lo: float) -> int:
    return int(np.searchsorted(edges, lo + 1e-9, "right")) - 1


def _grid(res: SiteResult, value) -> np.ndarray:
    """(T_e bins, H_m0 bins) of ``value(row)`` over the bins' rows (NaN where none)."""
    d = res.diagram
    m = np.full((d.te_edges_s.size - 1, d.hm0_edges_m.size - 1), np.nan)
    for r in bins_rows(res):
        if r["status"] == "calm":
            continue
        m[_cell_index(d.te_edges_s, r["te_lo_s"]), _cell_index(d.hm0_edges_m, r["hm0_lo_m"])] \
            = value(r)
    return m


def _matrix_figure(res: SiteResult, path: Path, values: np.ndarray, label: str,
                   annotate, title: str) -> Path:
    d = res.diagram
    fig, (ax,) = file_axes(1, (7.5, 5.0), dpi=110)
    mesh = ax.pcolormesh(d.hm0_edges_m, d.te_edges_s, np.ma.masked_invalid(values),
                         cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label=label)
    for r in bins_rows(res):
        if r["status"] == "calm":
            continue
        x, y = 0.5 * (r["hm0_lo_m"] + r["hm0_hi_m"]), 0.5 * (r["te_lo_s"] + r["te_hi_s"])
        text, missing = annotate(r)
        if missing:
            ax.add_patch(_hatch(r))
        ax.text(x, y, text, ha="center", va="center", fontsize=7,
                color="k" if missing else "w")
    calm = next((b for b in d.bins if b.status == "calm"), None)
    note = f"calm (H_m0 < {d.calm_hm0_m:g} m): {calm.hours:.0f} h" if calm else "no calms"
    note += f"; breaking {d.hours_breaking:.0f} h, out of range {d.hours_out_of_range:.0f} h, "
    note += f"missing records {d.records_missing}"
    ax.set_xlabel("H_m0 (m)")
    ax.set_ylabel("T_e (s)")
    ax.set_title(f"{title}\n{note}", fontsize=9)
    return _save(fig, path)


def _hatch(r):
    from matplotlib.patches import Rectangle  # noqa: PLC0415
    return Rectangle((r["hm0_lo_m"], r["te_lo_s"]), r["hm0_hi_m"] - r["hm0_lo_m"],
                     r["te_hi_s"] - r["te_lo_s"], fill=False, hatch="///", lw=0.0)


def _scatter_png(res: SiteResult, out: Path) -> Path:
    def note(r):
        if r["status"] == "breaking":
            return f"{r['hours']:.0f} h\nbreaking", True
        return f"{r['hours']:.0f} h", False
    return _matrix_figure(res, out / "scatter.png", _grid(res, lambda r: r["hours"]),
                          "hours", note, "Scatter diagram: hours per bin")


def _speed_png(res: SiteResult, out: Path) -> Path:
    best = res.site_design

    def note(r):
        u = r["U_site_design_m_s"]
        if r["status"] == "breaking":
            return "breaking", True
        if not math.isfinite(u):
            status = best.statuses.get(r["key"], "not solved") if best else "no design"
            return status, True
        return f"{u:.3f}", False
    c = f"{best.c_t_N_m:.3g} N/m" if best else "none solved"
    return _matrix_figure(res, out / "speed_matrix.png",
                          _grid(res, lambda r: r["U_site_design_m_s"]), "U (m/s)", note,
                          f"Cruise speed per bin under the site design (c_t = {c})")


def _contribution_png(res: SiteResult, out: Path) -> Path:
    rows = [r for r in bins_rows(res) if r["status"] in ("sea", "calm")]
    rows.sort(key=lambda r: -(r["contribution_m_s"] if math.isfinite(r["contribution_m_s"])
                               else -1.0))
    fig, (ax,) = file_axes(1, (8.0, 4.0), dpi=110)
    x = np.arange(len(rows))
    vals = [r["contribution_m_s"] for r in rows]
    ok = [math.isfinite(v) for v in vals]
    ax.bar(x[ok], [v for v, k in zip(vals, ok) if k], color="C0")
    for xi, k in zip(x, ok):
        if not k:
            ax.text(xi, 0.0, "missing", rotation=90, ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x, [r["key"] for r in rows], rotation=90, fontsize=6)
    ax.set_ylabel("p_i U_i (m/s)")
    ax.set_title("Each bin's contribution to the site mean speed (site design)", fontsize=9)
    fig.subplots_adjust(bottom=0.25)
    path = out / "contribution.png"
    return _save(fig, path)


def _design_png(res: SiteResult, out: Path) -> Path:
    fig, (ax,) = file_axes(1, (7.5, 4.0), dpi=110)
    for d in res.designs:
        c = max(d.c_t_N_m, 1.0)
        if math.isfinite(d.site_mean_m_s):
            ax.plot(c, d.site_mean_m_s, "o", color="C1" if d is res.site_design else "C0")
        elif math.isfinite(d.site_mean_bound_m_s):  # at most this: a bound, drawn as one
            ax.plot(c, d.site_mean_bound_m_s, "v", color="C7", mfc="none")
        else:
            ax.annotate("not solved", (c, 0.0), rotation=90, fontsize=7, ha="center",
                        va="bottom")
    if any(not math.isfinite(d.site_mean_m_s) and math.isfinite(d.site_mean_bound_m_s)
           for d in res.designs):
        ax.plot([], [], "v", color="C7", mfc="none",
                label="at most (bins not solved: below the best)")
    if math.isfinite(res.adjustable_mean_m_s):
        ax.axhline(res.adjustable_mean_m_s, color="C2", ls="--",
                   label=f"adjustable spring {res.adjustable_mean_m_s:.4f} m/s")
    if res.site_design is not None:
        ax.plot([], [], "o", color="C1", label=f"site design {res.site_design.c_t_N_m:.3g} N/m")
    ax.set_xscale("log")
    ax.set_xlabel("spring c_t shared by every bin (N/m)")
    ax.set_ylabel("site mean speed (m/s)")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ax.set_title("Designs applied to the whole site", fontsize=9)
    path = out / "designs.png"
    return _save(fig, path)


def _irregular_png(res: SiteResult, out: Path) -> Path:
    """Per sea bin the regular speed and the irregular one (with its standard error), for the
    adjustable spring and the site design; a missing speed is labelled, never drawn as 0."""
    irr, best = res.irregular, res.site_design
    keys = [bin_key(i) for i in range(len(sea_bins(res.diagram)))]
    fig, axes = file_axes(2, (max(7.5, 0.28 * len(keys) + 2.0), 6.5), dpi=110)
    panels = (("adjustable spring (each bin its own c_t)", res.adjustable, irr.adjustable),
              (f"site design (c_t = {best.c_t_N_m:.3g} N/m)" if best else "site design (none)",
               best.speeds if best else {}, irr.site_design))
    x = np.arange(len(keys))
    for ax, (title, regular, f) in zip(axes, panels):
        for dx, vals, se, label, color in (
                (-0.2, [regular.get(k, math.nan) for k in keys], None, "regular (optimal "
                 "valve timing)", "C0"),
                (0.2, [f.speeds.get(k, math.nan) for k in keys],
                 [f.stderr.get(k, math.nan) for k in keys], "irregular (check valves)", "C1")):
            ok = np.array([math.isfinite(v) for v in vals], dtype=bool)
            err = None if se is None else np.array([s if math.isfinite(s) else 0.0
                                                    for s in se])[ok]
            ax.bar(x[ok] + dx, np.array(vals)[ok], width=0.4, color=color, label=label,
                   yerr=err, capsize=2 if err is not None else 0)
            for xi in x[~ok]:
                ax.text(xi + dx, 0.0, "missing", rotation=90, ha="center", va="bottom",
                        fontsize=6, color=color)
        ax.set_xticks(x, keys, rotation=90, fontsize=6)
        ax.set_ylabel("U (m/s)")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
    axes[0].figure.suptitle(f"Regular against irregular speed per bin ({irr.seeds} x "
                            f"{irr.duration_s:g} s per bin and spring)", fontsize=9)
    fig.subplots_adjust(hspace=0.55, bottom=0.12)
    return _save(fig, out / "irregular.png")


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.3f}" if math.isfinite(a) and math.isfinite(b) and b > 0 else "-"


def _irregular_lines(res: SiteResult) -> list[str]:
    """report.md's irregular section: the site figures beside the regular ones, then per bin
    the speeds and the irregular/regular ratio."""
    irr, rec = res.irregular, irregular_record(res)
    lines = ["## Irregular seas (check valves)", "",
             f"Each sea bin simulated in {irr.seeds} JONSWAP realisation"
             f"{'s' if irr.seeds > 1 else ''} (gamma {irr.gamma:g}, seeds 1..{irr.seeds}) of "
             f"{irr.duration_s:g} s after a {rec['ramp_s']:g} s ramp and a {rec['pilot_s']:g} s "
             "surge pilot: the whole tank with its check valves alone (gates open, no valve "
             "timing), the spring given (the bin's own, or the site design's), not re-tuned; "
             "start speed the bin's regular optimum. Calms at U = 0. A bin's U is the mean "
             "of its realisations ± its standard error (the records' own, or the "
             "realisations' scatter where larger); the ratio is irregular / regular.", "",
             "| spring | figure | site mean speed (m/s) | km/day | availability | bins "
             "missing |", "|---|---|---|---|---|---|"]
    for v, name in (("adjustable", "adjustable (each bin its own)"),
                    ("site_design", "site design")):
        for kind in ("regular", "irregular"):
            x = rec[v][kind]
            u = x["site_mean_speed_m_s"]
            a = x[AVAILABILITY_KEY]
            lines.append(f"| {name} | {kind} | {_fmt(math.nan if u is None else u)} | "
                         f"{_fmt(math.nan if u is None else u * 86.4, 1)} | "
                         f"{'-' if a is None else f'{100 * a:.1f} %'} | "
                         f"{', '.join(x['missing_bins']) or 'none'} |")
    lines += ["", f"Availability: the share of counted hours at or above "
              f"{AVAILABILITY_SPEED_M_S:g} m/s. Largest relative energy-balance error of a "
              f"record {irr.max_balance_error_rel:.1e}.", "",
              "| bin | H_m0 (m) | T_e (s) | p | U* regular | U irregular (adj.) | ratio | "
              "U regular (site) | U irregular (site) | ratio |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    best = res.site_design
    for i, b in enumerate(sea_bins(res.diagram)):
        k = bin_key(i)
        ua, ia = res.adjustable.get(k, math.nan), irr.adjustable.speeds.get(k, math.nan)
        us = best.speeds.get(k, math.nan) if best else math.nan
        is_ = irr.site_design.speeds.get(k, math.nan)

        def cell(u: float, f) -> str:
            if math.isfinite(u):
                return f"{u:.4f} ± {f.stderr.get(k, math.nan):.4f}"
            return f"missing ({f.statuses.get(k, 'not simulated')})"
        lines.append(f"| {k} | {b.hm0_m:.2f} | {b.te_s:.2f} | {b.probability:.4f} | "
                     f"{_fmt(ua)} | {cell(ia, irr.adjustable)} | {_ratio(ia, ua)} | "
                     f"{_fmt(us)} | {cell(is_, irr.site_design)} | {_ratio(is_, us)} |")
    return lines + [""]


def scatter_figure(diagram, path: Path, title: str = "Scatter diagram: hours per bin") -> Path:
    """The scatter diagram alone (hours per bin, breaking bins labelled), before any solve."""
    d = diagram
    fig, (ax,) = file_axes(1, (7.5, 5.0), dpi=110)
    m = np.ma.masked_equal(d.hours_matrix(), 0.0)
    mesh = ax.pcolormesh(d.hm0_edges_m, d.te_edges_s, m, cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label="hours")
    for b in d.bins:
        if b.status == "calm":
            continue
        x, y = 0.5 * (b.hm0_lo_m + b.hm0_hi_m), 0.5 * (b.te_lo_s + b.te_hi_s)
        ax.text(x, y, f"{b.hours:.0f}" + ("\nbreaking" if b.status == "breaking" else ""),
                ha="center", va="center", fontsize=6, color="w")
    calm = next((b for b in d.bins if b.status == "calm"), None)
    ax.set_title(f"{title}\ncalm {calm.hours if calm else 0:.0f} h, breaking "
                 f"{d.hours_breaking:.0f} h, out of range {d.hours_out_of_range:.0f} h, "
                 f"missing records {d.records_missing}; mean energy flux "
                 f"{d.mean_energy_flux_W_per_m / 1000:.2f} kW/m", fontsize=9)
    ax.set_xlabel("H_m0 (m)")
    ax.set_ylabel("T_e (s)")
    return _save(fig, path)


def _fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "not solved"


def _nlp_nozzle(res: SiteResult) -> bool:
    return "nozzle_radius" in (res.design_nlp or {}).get("design_variables", [])


def _nlp_line(res: SiteResult) -> str:
    """report.md's line of the multi-scenario NLP (design.json ``design_nlp``): its design
    and site mean beside the site design's, its status and the bins verified; or why it
    has no design."""
    r = res.design_nlp
    shared = "c_t and the nozzle radius" if _nlp_nozzle(res) else "c_t"
    head = (f"- Multi-scenario NLP ({shared} shared by linking rows, the valve timing free "
            "per bin, started from the site design)")
    if r.get("status") == "not run":
        return f"{head}: not run ({r.get('note', '')})."
    if not r.get("converged"):
        return (f"{head}: did not converge ({r['status']}, {r['iterations']} iterations): "
                "no design, not verified.")
    u, best = r["site_mean_speed_m_s"], res.site_design
    gain = "" if best is None or not math.isfinite(best.site_mean_m_s) else \
        f" ({100.0 * (u / best.site_mean_m_s - 1.0):+.3f} % on the site design's)"
    own = all(b.get("stack_is_own_optimum") for b in r["bins"].values())
    return (f"{head}: c_t = {r['c_t_N_m']:.4g} N/m, nozzle radius "
            f"{r['nozzle_radius_m']:.4g} m, site mean {u:.4f} m/s{gain}; {r['status']} in "
            f"{r['iterations']} iterations; {r['verified_bins']} of {len(r['bins'])} bins "
            f"verified by the simulator; every bin's timing its own optimum at that design: "
            f"{own} (design.json `design_nlp`, schedules in `design_nlp/`).")


def _schedules_line(best) -> str:
    """Where the site design's schedules are and how each bin was solved."""
    where = {"continuation": f"`{best.folder}/<bin>/`",
             "full solve": f"`{best.folder}/fallback-*/<bin>/`",
             "sweep": f"`{best.folder}/<bin>/`"}
    parts = [f"{n} by {m} in {where.get(m, '`' + best.folder + '`')}"
             for m, n in sorted(best.as_dict()["bins_solved_by"].items())]
    return ("- The site design's schedules, each verified by the simulator (`wave-ocp verify` "
            "checks one again): " + "; ".join(parts) + ".")


def site_report(res: SiteResult, out: Path) -> list[Path]:
    """The figures and ``report.md`` of a site study (returns their paths)."""
    figs = [_scatter_png(res, out), _speed_png(res, out), _contribution_png(res, out),
            _design_png(res, out)]
    if res.irregular is not None:
        figs.append(_irregular_png(res, out))
    d, best, ch = res.diagram, res.site_design, res.checks
    lines = [f"# Site study: {Path(res.record.source).name}", "",
             f"{d.hours_total:.0f} h of sea states ({d.records_missing} records missing), "
             f"{res.record.period_source}; {len(sea_bins(d))} sea bins of "
             f"{d.hm0_edges_m[1] - d.hm0_edges_m[0]:g} m x {d.te_edges_s[1] - d.te_edges_s[0]:g}"
             f" s; counted {d.hours_counted:.0f} h (calms included at U = 0), breaking "
             f"{d.hours_breaking:.0f} h, out of range {d.hours_out_of_range:.0f} h. Mean "
             f"energy flux {d.mean_energy_flux_W_per_m / 1000:.2f} kW/m.", "",
             "Each sea bin is met as its energy-equivalent regular wave (H_m0/sqrt 2 at T_e, "
             "head seas) and solved by the periodic OCP of the default boat, verified by the "
             "simulator. " + ("Only the spring is designed." if res.design_nlp is None else
                              "The outer search designs the spring; the multi-scenario NLP "
                              "below designs it too" + (" with the nozzle radius" if
                                                       _nlp_nozzle(res) else "") + "."), "",
             "| design | c_t (N/m) | site mean speed (m/s) | km/day | bins not solved |",
             "|---|---|---|---|---|",
             f"| adjustable spring (each bin its own) | per bin | "
             f"{_fmt(res.adjustable_mean_m_s)} | {_fmt(res.adjustable_mean_m_s * 86.4, 1)} "
             f"| {sum(not math.isfinite(u) for u in res.adjustable.values())} |"]
    for x in sorted(res.designs, key=lambda x: -(x.site_mean_m_s if math.isfinite(
            x.site_mean_m_s) else -1.0)):
        if not math.isfinite(x.site_mean_m_s) and math.isfinite(x.site_mean_bound_m_s):
            b = x.site_mean_bound_m_s
            lines.append(f"| {x.name} | {x.c_t_N_m:.3g} | at most {_fmt(b)} | at most "
                         f"{_fmt(b * 86.4, 1)} | {len(x.missing)} (below the best: not "
                         "solved) |")
            continue
        lines.append(f"| {x.name} | {x.c_t_N_m:.3g} | {_fmt(x.site_mean_m_s)} | "
                     f"{_fmt(x.site_mean_m_s * 86.4, 1)} | {len(x.missing)} |")
    lines += ["", "## Checks", ""]
    if best is None:
        lines.append("No design was solved in every bin: there is no site design.")
    else:
        lines += [f"- Site design c_t = {best.c_t_N_m:.3g} N/m: {_fmt(best.site_mean_m_s)} m/s "
                  f"= sum of p_i U_i in bins.csv.",
                  f"- At least every bin's own design applied to the whole site: "
                  f"{ch.get('site_at_least_every_bin_design')} (it gains "
                  f"{_fmt(ch.get('gain_over_worst_bin_design_pct') or math.nan, 2)} % over the "
                  "worst of them).",
                  f"- At most the adjustable spring: {ch.get('site_at_most_adjustable')}; "
                  f"an adjustable spring would buy "
                  f"{_fmt(ch.get('gap_to_adjustable_pct') or math.nan, 2)} %.",
                  _schedules_line(best)]
    if ch.get("bin_designs_by_bound"):
        lines.append("- Bins' designs shown at most (some bins not solved in full: their "
                     "solved bins' p U plus the others' free-spring U* stays below the site "
                     f"design): {', '.join(ch['bin_designs_by_bound'])}.")
    if ch.get("bin_designs_unsolved"):
        lines.append("- Bins' designs with bins not solved and no bound below the site design "
                     f"(not compared): {', '.join(ch['bin_designs_unsolved'])}.")
    from wave_actuator_ocp.ocp.verify import CONTENTS_TOL  # noqa: PLC0415
    for x in res.designs:  # a design without a figure: why its bins are missing
        if math.isfinite(x.site_mean_m_s) or math.isfinite(x.site_mean_bound_m_s):
            continue
        why: dict[str, int] = {}
        for k in x.missing:
            s = x.statuses.get(k, "not solved")
            s = "continuation stopped" if s.startswith("continuation stopped") else s
            why[s] = why.get(s, 0) + 1
        lines.append(f"- {x.name} ({x.c_t_N_m:.3g} N/m) has no site mean: "
                     + "; ".join(f"{n} bins {s}" for s, n in sorted(why.items(),
                                                                   key=lambda a: -a[1]))
                     + (". `hull_contents`: the orbit's tank holds more than "
                        f"{CONTENTS_TOL:.0%} of the hull body's mass less (or more) water than "
                        "the body was built with (its water at the spring's neutral), outside "
                        "the hull model"
                        if any("hull_contents" in s for s in why) else "") + ".")
    if ch.get("bins_local_free_spring"):
        lines.append("- Bins whose free-spring solve ended below a fixed spring (a local "
                     f"optimum there): {', '.join(ch['bins_local_free_spring'])}.")
    if res.design_nlp is not None:
        lines.append(_nlp_line(res))
    lines += [f"- Probabilities over the counted rows sum to {ch['probability_sum']:.12g}.",
              f"- Availability is the share of counted hours at or above "
              f"{AVAILABILITY_SPEED_M_S:g} m/s (design.json).", ""]
    if res.irregular is not None:
        lines += _irregular_lines(res)
    else:
        lines += ["The bins' irregular realisations were not simulated (`--no-irregular`).",
                  ""]
    lines += ["## Figures", ""] + [f"![{p.stem}]({p.name})" for p in figs] + [""]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(lines))
    return [*figs, path]


def write_site_files(res: SiteResult, out: str | Path) -> list[Path]:
    """scatter.csv, bins.csv, design.json, the figures and report.md (atomically, each)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scatter_cols = ("status", "hm0_lo_m", "hm0_hi_m", "te_lo_s", "te_hi_s", "hm0_m", "te_s",
                    "hours", "probability", "energy_flux_W_per_m", "records")
    scatter = [{c: getattr(b, c) for c in scatter_cols} for b in res.diagram.bins]
    for r in scatter:
        r["records"] = str(r["records"])
    files = [out / "scatter.csv", out / "bins.csv", out / "design.json"]
    write_text_atomic(files[0], csv_text(scatter, scatter_cols))
    write_text_atomic(files[1], csv_text(bins_rows(res), BIN_COLUMNS))
    write_text_atomic(files[2], json.dumps(design_record(res), indent=2, allow_nan=False))
    return files + site_report(res, out)


def default_record() -> Path:
    """The shipped buoy year (:data:`models.site.SHIPPED_RECORD`)."""
    from wave_actuator_ocp.models.site import SHIPPED_RECORD  # noqa: PLC0415
    return SHIPPED_RECORD



def site_study(record: SiteRecord | str | Path | None = None, out: str | Path = "site",
               settings: SiteSettings = SiteSettings(), workers: int | None = 1,
               dask: str | None = None, progress: bool = True,
               retry_failed: bool = False) -> SiteResult:
    """:func:`run_site_study` and :func:`write_site_files` into ``out`` (``wave-ocp site``);
    ``record`` None is the shipped buoy year."""
    from wave_actuator_ocp.models.errors import require_path  # noqa: PLC0415
    res = run_site_study(default_record() if record is None else record,
                         require_path("out", out), settings, workers, dask, progress,
                         retry_failed)
    write_site_files(res, out)
    return res
