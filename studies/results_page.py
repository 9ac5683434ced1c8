"""``results/results.md``: the main job's measurements as a page of the documentation site.

The main job (``make run``) writes this MyST Markdown fragment beside its report; ``make docs``
copies it and the figures it links to into ``docs/_generated/`` and the results page includes
it (docs/conf.py). The fragment states when it was measured, on what (cores, Python and the
numerical libraries' versions) and by which command, then gives the headline table per hull
model, the comparison of the two hydrodynamics, the reproduction of the paper's Table 7, the
ablation of the hydraulic effects per case and the figures the run drew. Every figure in it
comes from the rows handed to :func:`results_page`; nothing is typed in by hand.
"""
from __future__ import annotations

import csv
import math
import os
import platform
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from .matrix import atomic_write

#: The file name of the fragment in the main job's output folder.
PAGE = "results.md"
#: Libraries whose versions the figures depend on (reported beside them).
LIBRARIES = ("wave-actuator-ocp", "casadi", "numpy", "scipy", "matplotlib")


def machine_facts() -> dict[str, str]:
    """What the figures were measured on: cores, platform, Python and library versions.

    Returns
    -------
    dict[str, str]
        ``{"cores": ..., "platform": ..., "python": ..., <library>: <version>, ...}``;
        a library that is not installed is reported as ``"not installed"``.
    """
    facts = {"cores": str(os.cpu_count() or "unknown"),
             "platform": f"{platform.system()} {platform.machine()}",
             "python": platform.python_version()}
    for lib in LIBRARIES:
        try:
            facts[lib] = metadata.version(lib)
        except metadata.PackageNotFoundError:
            facts[lib] = "not installed"
    return facts


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _f(v, fmt: str = ".4f") -> str:
    """``v`` formatted, or an empty cell when it is missing or not finite."""
    x = _num(v)
    return format(x, fmt) if math.isfinite(x) else ""


def _cell(v) -> str:
    """A table cell: text with the characters a Markdown table reads escaped."""
    return str("" if v is None else v).replace("|", "\\|").replace("\n", " ")


def _table(head: tuple[str, ...], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            *("| " + " | ".join(_cell(c) for c in r) + " |" for r in rows)]


def headline_table(rows: list[dict]) -> list[str]:
    """One row per paper case of a sweep's ``matrix.csv`` rows (speeds in m/s)."""
    head = ("case", "status", "verified", "optimum U* (m/s)", "paper rule U (m/s)",
            "bound from rest (m/s)", "gap (%)", "c_t* (N/m)")
    return _table(head, [[r.get("label") or r.get("key", ""), r.get("status", ""),
                          "yes" if r.get("verified") else "no", _f(r.get("cruise_speed_m_s")),
                          _f(r.get("baseline_speed_m_s")),
                          _f(r.get("upper_bound_branch_speed_m_s")),
                          _f(r.get("branch_gap_pct"), ".2f"), _f(r.get("c_t_N_m"), ".4g")]
                         for r in rows])


def _valve(timing: dict, name: str) -> str:
    t = timing.get(name)
    return "" if not t else f"{_num(t[0]):.0f}–{_num(t[1]):.0f}°"


def hydro_table(rows: list[dict]) -> list[str]:
    """The paper cases under both hydrodynamics (rows of ``hydro_compare.comparison_rows``)."""
    head = ("case", "hydrodynamics", "status", "RAO at ω_e", "plate force (kN)", "U* (m/s)",
            "paper rule U (m/s)", "outlet open", "inlet open")
    return _table(head, [[str(r.get("case", "")), r.get("hydrodynamics", ""),
                          r.get("status", ""), _f(r.get("rao"), ".3f"),
                          _f(_num(r.get("plate_force_N")) / 1e3, ".2f"),
                          _f(r.get("cruise_speed")), _f(r.get("rule_speed")),
                          _valve(r.get("timing") or {}, "outlet"),
                          _valve(r.get("timing") or {}, "inlet")] for r in rows])


def table7_table(rows: list[dict]) -> list[str]:
    """The reproduction's Table 7 (rows of ``reproduce/table7.csv``)."""
    head = ("case", "cruise, paper (m/s)", "cruise, paper variant (m/s)", "error (%)",
            "η paper (%)", "η model (%)")
    return _table(head, [[str(r.get("case", "")), _f(r.get("cruise_speed_paper_m_s"), ".3f"),
                          _f(r.get("cruise_speed_model_m_s"), ".3f"),
                          _f(r.get("cruise_speed_error_pct"), "+.1f"),
                          _f(r.get("eta_paper_pct"), ".1f"), _f(r.get("eta_model_pct"), ".1f")]
                         for r in rows])


def ablation_table(rows: list[dict]) -> list[str]:
    """One paper case's ablation (rows of ``ablation/case{N}/ablation.csv``)."""
    head = ("configuration", "c_t", "status", "U* (m/s)", "periodic U (m/s)", "c_t* (N/m)")
    return _table(head, [[r.get("configuration", ""), r.get("c_t_mode", ""),
                          r.get("status", ""), _f(r.get("cruise_speed_m_s")),
                          _f(r.get("periodic_speed_m_s")), _f(r.get("c_t_N_m"), ".3g")]
                         for r in rows])


def results_page(rows: list[dict], paper_rows: list[dict], *, command: str,
                 facts: dict[str, str], date: str, hydro: list[dict] | None = None,
                 table7: list[dict] | None = None,
                 ablation: dict[int, list[dict]] | None = None,
                 figures: list[tuple[str, str]] | None = None,
                 timings: dict[str, float] | None = None) -> str:
    """The results fragment (MyST Markdown; its headings start at level 2).

    Parameters
    ----------
    rows, paper_rows : list[dict]
        ``matrix.csv`` rows of the paper cases, BEM hydrodynamics and the paper's.
    command : str
        The command that produced them.
    facts : dict[str, str]
        What they were measured on (:func:`machine_facts`).
    date : str
        When (UTC).
    hydro, table7 : list[dict], optional
        Rows of the hydrodynamics comparison and of the reproduction's Table 7.
    ablation : dict[int, list[dict]], optional
        The ablation rows per paper case.
    figures : list[tuple[str, str]], optional
        (caption, path relative to the fragment) of each figure to show.
    timings : dict[str, float], optional
        Wall time of each part of the run, s.

    Returns
    -------
    str
        The page.
    """
    libs = ", ".join(f"{k} {v}" for k, v in facts.items()
                     if k not in ("cores", "platform", "python"))
    lines = ["## Measured by the main job", "",
             "```{admonition} " + f"Measured {date}", ":class: important", "",
             f"Regenerated by `{command}` (`make run`) on {facts.get('cores', '?')} cores "
             f"({facts.get('platform', '?')}), Python {facts.get('python', '?')}, {libs}. "
             "Everything in this section comes from that run; `make run` then `make docs` "
             "measures it again.", "```", ""]
    if timings:
        lines += ["Wall time of each part: " + ", ".join(
            f"{k} {v:.1f} s" for k, v in timings.items()) + " (parts whose code and inputs "
            "were unchanged are reused, not rerun).", ""]
    lines += ["### Optimal valve timing per paper case, BEM hydrodynamics", "",
              "Consistent variant, the default hull's BEM database with the pressure on the "
              "plate; each optimum re-simulated (`verified`) and bounded by the convex "
              "relaxation over the speeds reachable from rest.", "", *headline_table(rows), "",
              "### Optimal valve timing per paper case, the paper's hydrodynamics", "",
              "The same study with the paper's a, b, c and the plate driven by the hull's "
              "force.", "", *headline_table(paper_rows), ""]
    if hydro:
        lines += ["### The two hydrodynamics side by side", "",
                  "RAO |z/ζ| and plate force amplitude at the optimum's encounter frequency; "
                  "valve windows in wave phase θ (crest at 90°).", "", *hydro_table(hydro), ""]
    if table7:
        lines += ["### Reproduction of the paper's Table 7", "",
                  "The `paper` variant with C calibrated on Case 2.", "",
                  *table7_table(table7), ""]
    for n, case_rows in sorted((ablation or {}).items()):
        lines += [f"### Ablation of the hydraulic effects, Case {n}", "",
                  "The paper's hydrodynamics with the hull force; U* only for status "
                  "`optimal`.", "", *ablation_table(case_rows), ""]
    if figures:
        lines += ["### Figures of the run", ""]
        for caption, path in figures:
            lines += [f"![{caption}]({path})", "", f"*{caption}* (`{path}`)", ""]
    return "\n".join(lines)


def _csv_rows(path: Path) -> list[dict]:
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))
    except OSError:
        return []


#: (caption, path under the main job's folder) of the figures the fragment shows, if drawn.
FIGURES = (("A33, B33, |X3| and the RAO against frequency, paper constants dashed",
            "hydrodynamics.png"),
           *((f"Ablation of the hydraulic effects, Case {n}", f"ablation/case{n}/ablation.png")
             for n in (1, 2, 3, 4)),
           *((f"Reproduction, per-cycle results of Case {n}", f"reproduce/cycles_case{n}.png")
             for n in (1, 2, 3, 4)))


def write_results_page(out: str | Path, rows: list[dict], paper_rows: list[dict], *,
                       command: str, hydro: list[dict] | None = None,
                       ablation_cases: tuple[int, ...] = (1, 2, 3, 4),
                       timings: dict[str, float] | None = None) -> Path:
    """Write ``out/results.md`` atomically from the rows and the files under ``out``.

    The reproduction's ``reproduce/table7.csv``, each case's ``ablation/case{N}/ablation.csv``
    and the figures of :data:`FIGURES` are read from ``out`` where they exist.

    Returns
    -------
    Path
        The fragment written.
    """
    out = Path(out)
    ablation = {n: r for n in ablation_cases
                if (r := _csv_rows(out / f"ablation/case{n}/ablation.csv"))}
    figures = [(c, p) for c, p in FIGURES if (out / p).is_file()]
    date = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    text = results_page(rows, paper_rows, command=command, facts=machine_facts(), date=date,
                        hydro=hydro, table7=_csv_rows(out / "reproduce/table7.csv"),
                        ablation=ablation, figures=figures, timings=timings)
    path = out / PAGE
    atomic_write(path, text)
    return path
