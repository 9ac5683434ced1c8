"""``wave-ocp reproduce``: the paper's four cases in the ``paper`` variant, C calibrated on Case 2.

Writes ``table7.csv``, ``cycles_case{N}.csv``, ``cycles_case{N}.png``, ``timeseries_case{N}.png``,
``reproduce.json`` and ``report.md`` (tables, reading, alternatives, energy audits, consistent
variant) to the output directory. Nothing is tuned to the tables except c_d on Case 2.
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, fields
from pathlib import Path

from wave_actuator_ocp.models.hull import heave_transfer
from wave_actuator_ocp.models.paper_cases import PAPER_CASES
from wave_actuator_ocp.simulation.paper import OPTIONS, PaperReading
from wave_actuator_ocp.simulation.paper_calibration import Reproduction, reproduce

from . import reproduce_data as data
from .reproduce_plots import plot_cycles, plot_timeseries

_MEANING = {
    "force": "F_w driving the plate: m(zeta''-z'') instantaneous / Eq. 12 / crest mean (Eq. 27)",
    "outlet": "outlet open while zeta > 0 and F_w - c_t z_t > 0 / whenever F_w - c_t z_t > 0",
    "closed_plate": "plate while the outlet is closed: holds / refilled each trough",
    "stop": "z_t in [0, H_t] with F_r kept on the stop / F_r = 0 there / no stroke limit",
    "cycles": "counted cycles: last N crests starting before 30 s / all of them",
    "normalise": "t of Eqs. 30-31: t_s = 0.02 s (50 Hz sample sums) / crest duration",
    "mean_window": "Eq. 29 window from the crest start: crest / encounter period / 1/f",
    "hull_start": "hull at t = 0: harmonic steady state / at rest",
    "forcing": "omega_e at the initial speed / at the predicted cruise speed (fixed point)",
}


def _f(x: float, nd: int = 1) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def _g(x: float) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.4g}"


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + \
        ["| " + " | ".join(r) + " |" for r in rows]


def _reading_section(best: Reproduction) -> list[str]:
    rd, cal = best.reading, best.calibration
    boat = PAPER_CASES[2].paper_boat
    rows = [[f"`{k}`", f"`{getattr(rd, k)}`", " / ".join(f"`{v}`" for v in OPTIONS[k]),
             _MEANING[k]] for k in OPTIONS]
    return ["## 1. The reading used (docs/model.md §4a, best reading)", "",
            *_table(["option", "value", "choices", "meaning"], rows), "",
            f"t_s = {rd.sample_time} s. Calibration on Case 2 (closed form, V_drag ~ C^-1/2): "
            f"C = {cal.drag_area_case2:.5f} m^2 = c_d A_wl + c_f A_wt with "
            f"A_wl = {boat.hull.waterplane_area(boat.water):.3f} m^2, "
            f"A_wt = {boat.hull.wetted_surface(boat.water):.3f} m^2 (Mumford), "
            f"c_f A_wt = {cal.friction_area_case2:.5f} m^2 (ITTC-57 at "
            f"{cal.forcing_speed_case2:.3f} m/s), so **c_d = {cal.c_d:.5f}**. "
            "c_f is taken at each case's initial speed; nothing else is fitted.", ""]


def _table7_section(best: Reproduction) -> list[str]:
    rows = [[str(r["case"]), _f(r["cruise_speed_paper_m_s"], 3), _f(r["cruise_speed_model_m_s"], 3),
             _f(r["cruise_speed_error_pct"]), _f(r["eta_paper_pct"]), _f(r["eta_model_pct"]),
             _f(r["eta_error_pts"])] for r in data.table7_rows(best)]
    return ["## 2. Table 7 (cruise speed and efficiency)", "",
            *_table(["case", "cruise paper (m/s)", "cruise model (m/s)", "error (%)",
                     "eta paper (%)", "eta model (%)", "error (pts)"], rows), "",
            "Case 2 matches by construction (it calibrates C); Cases 1, 3 and 4 are "
            "predictions. eta = sum P_c / sum P over the counted cycles.", ""]


def _cycles_section(best: Reproduction) -> list[str]:
    out = ["## 3. Per-cycle results (Tables 3-6)", "",
           "Printed lumped columns (Case 1 cycles 12-15, Case 2 cycles 10-11) are repeated "
           "over their span.", ""]
    for n, run in best.runs.items():
        rows = []
        for r in data.cycle_rows(run):
            ep = 100 * (r["P_W"] / r["P_paper_W"] - 1)
            epc = 100 * (r["Pc_W"] / r["Pc_paper_W"] - 1)
            rows.append([str(r["cycle"]), _f(r["t_start_s"], 2), _f(r["P_W"] / 1e3, 2),
                         _f(r["P_paper_W"] / 1e3, 2), _f(ep), _f(r["Pc_W"] / 1e3, 2),
                         _f(r["Pc_paper_W"] / 1e3, 2), _f(epc), _f(r["mean_V_drag_m_s"], 3),
                         _f(r["mean_V_drag_paper_m_s"], 3)])
        out += [f"### {data.case_label(run.case)}", "",
                *_table(["cycle", "t_A (s)", "P (kW)", "P paper", "err %", "P_c (kW)",
                         "P_c paper", "err %", "V_drag (m/s)", "V_drag paper"], rows), "",
                f"![cycles, case {n}](cycles_case{n}.png)", ""]
    return out


def _alt_row(res: data.Residuals) -> list[str]:
    c = res.cruise_error_pct
    e = res.eta_error_pts
    pm = res.P_mean_abs_pct
    return [f"`{res.label}`", _f(res.c_d, 5), *(_f(c[n]) for n in (1, 3, 4)),
            *(_f(e[n]) for n in (1, 2, 3, 4)), *(_f(pm[n]) for n in (1, 2, 3, 4)),
            *(_f(res.Pc_mean_abs_pct[n]) for n in (2, 3, 4)),
            "".join("y" if res.Pc_rising[n] else "n" for n in (2, 3, 4))]


def _alternatives_section(best_res: data.Residuals, alts: list[data.Residuals]) -> list[str]:
    head = ["reading", "c_d", "cruise err C1 %", "C3 %", "C4 %", "eta err C1 pts", "C2", "C3",
            "C4", "P mean abs err C1 %", "C2", "C3", "C4", "P_c mean abs err C2 %", "C3",
            "C4", "P_c rising C2-C4"]
    notes = [f"- `{a.label}`: {n}" for a in alts for n in a.notes]
    return ["## 4. Each alternative reading and its effect on the residuals", "",
            "One option changed at a time from the best reading, C recalibrated on Case 2 "
            "each time (so Case 2's cruise error is 0 in every row). Errors are model minus "
            "paper; P and P_c errors are per cycle, averaged over the cycles.", "",
            *_table(head, [_alt_row(best_res)] + [_alt_row(a) for a in alts]), "",
            "Per-cycle P errors of the best reading, max |error| over the cycles: "
            + ", ".join(f"Case {n} {_f(best_res.P_max_abs_pct[n])} %" for n in (1, 2, 3, 4))
            + "; error of the cycle-mean P: "
            + ", ".join(f"Case {n} {_f(best_res.P_mean_error_pct[n])} %" for n in (1, 2, 3, 4))
            + ".", "", *(notes + [""] if notes else [])]


def _audit_section(best: Reproduction, cons: dict | str) -> list[str]:
    rows = []
    for n, run in best.runs.items():
        a = data.paper_audit(run)
        rows.append([str(n), _f(a["incident_power_beam_W"] / 1e3, 2), _f(a["mean_P_W"] / 1e3, 2),
                     _f(a["P_over_incident_beam"], 2), _f(a["mean_Pc_W"] / 1e3, 2),
                     _f(a["plate_work_J"] / len(run.result.cycles), 1),
                     _f(a["jet_over_plate"], 1), _f(a["area_ratio_A1_over_A2"], 1),
                     _f(a["jet_over_plate_with_stop"], 1)])
    out = ["## 5. Energy audit", "", "### Paper variant (best reading, counted crests)", "",
           *_table(["case", "J B (kW)", "mean P (kW)", "P / (J B)", "mean P_c (kW)",
                    "plate work per crest (J)", "jet energy / plate work (plate moving)",
                    "A1/A2", "jet energy / plate work (incl. stop)"], rows), "",
           "The jet power rho A2 V_r^3 / 2 = F_r V_r with V_r = (A1/A2) z_t' and F_r close to "
           "F_w, so while the plate moves the jet carries about A1/A2 times the work done on "
           "the plate: the paper variant creates energy. With F_r kept on the stop the jet "
           "keeps blowing with the plate at rest (last column). The paper's P (Eq. 30 over "
           "t_s) exceeds the incident wave power across the beam J B several times.", ""]
    out += ["### Consistent variant (docs/model.md §4b, paper's valve rule, at its cruise "
            "speed)", ""]
    if isinstance(cons, str):
        return out + [cons, ""]
    rows = []
    for n, c in cons.items():
        if "error" in c:
            rows.append([str(n), c["error"]] + [""] * 6)
            continue
        m = c["means"]
        rows.append([str(n), _g(c["speed_m_s"]), _g(c["mean_thrust_N"]),
                     _g(m.get("plate_power", math.nan)), _g(m.get("jet_power", math.nan)),
                     _g(c["jet_over_plate"]), f"{c['balance_error_rel']:.2e}",
                     _f(c["incident_power_beam_W"] / 1e3, 2)])
    out += [*_table(["case", "cruise speed (m/s)", "mean thrust (N)", "plate power (W)",
                     "jet power (W)", "jet / plate", "balance error (rel.)", "J B (kW)"],
                    rows), ""]
    speeds = [c.get("speed_m_s", math.nan) for c in cons.values()]
    if all(s < 0.05 for s in speeds):
        out += ["Under the paper's valve rule the consistent variant hardly moves the boat: "
                "its F_w (Eq. 12, = m z'') is negative over most of the crest when the hull "
                "heaves in phase with the wave (compare the `force=hydro` row of section 4), "
                "so the outlet opens onto a tank under suction and the inlet onto one under "
                "pressure; the check valves then pass almost nothing.", ""]
    return out


def _speed_section(best: Reproduction, cons: dict | str) -> list[str]:
    rows = []
    for n, run in best.runs.items():
        cs = "unavailable" if isinstance(cons, str) else \
            _f(cons[n].get("speed_m_s", math.nan), 4)
        rows.append([str(n), _f(run.case.cruise_speed_m_s, 3), _f(run.cruise_speed, 3), cs])
    return ["## 6. Cruise speed, the same four sea states", "",
            *_table(["case", "paper (Table 7)", "paper variant (this model)",
                     "consistent variant"], rows), ""]


def _findings(best: Reproduction, best_res: data.Residuals, alts: list[data.Residuals],
              pub: dict) -> list[str]:
    r1 = best.runs[1].result
    case1, case2 = best.runs[1].case, best.runs[2].case
    p1 = sum(c.P_W for c in r1.cycles) / sum(col.P_W for _, col in case1.per_cycle())
    gain = abs(heave_transfer(case1.paper_boat.hull, r1.summary["encounter_frequency_rad_s"]))
    every = [best_res] + alts
    within = [a.label for a in every
              if all(abs(a.cruise_error_pct[n]) < 10.0 for n in (1, 3, 4))]
    p1_alts = ", ".join(f"`{a.label}` {_f(a.P_mean_error_pct[1])} %" for a in alts
                        if a.label.startswith("force="))
    p2 = [c.P_W for c in case2.columns]
    return ["## 7. What is and is not reproduced", "",
            "- Case 2's cruise speed is matched by the calibration of c_d alone. The predicted "
            "cruise speeds are off by "
            + ", ".join(f"{_f(best_res.cruise_error_pct[n])} % (Case {n})" for n in (1, 3, 4))
            + (f"; readings with all three within 10 %: {', '.join(within)}." if within else
               f"; none of the {len(every)} readings run brings all three within 10 %."),
            "- Per-cycle P of Cases 2-4: mean |error| "
            + ", ".join(f"{_f(best_res.P_mean_abs_pct[n])} %" for n in (2, 3, 4))
            + " (cycle-mean P "
            + ", ".join(f"{_f(best_res.P_mean_error_pct[n])} %" for n in (2, 3, 4))
            + "). The model's P is the same every crest (the hull is in steady state and "
            f"does not feel the plate), while the printed P of Case 2 goes from "
            f"{p2[0] / 1e3:.1f} kW to {max(p2) / 1e3:.1f} kW.",
            f"- Case 1's cycle-mean P is {p1:.2f} times the printed one: at omega_e = "
            f"{r1.summary['encounter_frequency_rad_s']:.3f} rad/s the hull's heave response "
            f"|H| is {gain:.2f}, so the relative motion zeta - z is large. Other F_w readings "
            f"give cycle-mean P errors of {p1_alts or 'n/a'} for Case 1.",
            "- P_c rises over the cycles: "
            + ", ".join(f"Case {n} {'yes' if best_res.Pc_rising[n] else 'no'}"
                        for n in (2, 3, 4)) + "; the plate holds between crests, so z_t "
            "accumulates crest after crest until the stop.",
            "- Table 7 against Tables 3-6: the cruise speed is the mean of the printed "
            "columns (" + ", ".join(f"{pub[n]['cruise_mean_of_columns']:.4f}" for n in pub)
            + " m/s); eta is the ratio of the column sums for Cases 3 and 4 ("
            + ", ".join(f"{pub[n]['eta_sum_columns_pct']:.2f} %" for n in (3, 4))
            + ") but not for Cases 1 and 2 ("
            + ", ".join(f"{pub[n]['eta_sum_columns_pct']:.2f} % or "
                        f"{pub[n]['eta_sum_per_cycle_pct']:.2f} %" for n in (1, 2))
            + " against 63.3 % and 67.9 %).", ""]


def run(out: Path, with_alternatives: bool = True, with_consistent: bool = True,
        progress: bool = True) -> dict:
    """Write every reproduction artefact to ``out``; returns the numbers as a dict."""
    t0 = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    best = reproduce(PaperReading(), progress=progress, label="best")
    best_res = data.residuals("best (default)", best)
    data.write_csv(out / "table7.csv", data.TABLE7_COLUMNS, data.table7_rows(best))
    for n, r in best.runs.items():
        data.write_csv(out / f"cycles_case{n}.csv", data.CYCLE_COLUMNS, data.cycle_rows(r))
        plot_cycles(r, out / f"cycles_case{n}.png")
        plot_timeseries(r, out / f"timeseries_case{n}.png")
    alts = [a for a, _ in data.run_alternatives(progress)] if with_alternatives else []
    cons = data.consistent_cruise(progress) if with_consistent else \
        "consistent variant not run (--no-consistent)"
    pub = data.published_consistency()
    elapsed = time.perf_counter() - t0
    lines = ["# Reproduction of Anh et al. (2025), Tables 3-7, in the `paper` variant", "",
             "C = c_d A_wl + c_f A_wt calibrated on Case 2; Cases 1, 3 and 4 predicted. "
             "Where the paper is not reproduced the residuals are shown as they are.", "",
             *_reading_section(best), *_table7_section(best), *_cycles_section(best),
             *(_alternatives_section(best_res, alts) if with_alternatives else []),
             *_audit_section(best, cons), *_speed_section(best, cons),
             *_findings(best, best_res, alts, pub), f"Run time: {elapsed:.1f} s.", ""]
    (out / "report.md").write_text("\n".join(lines))
    summary = {"reading": best.reading.as_dict(), "calibration": asdict(best.calibration),
               "table7": data.table7_rows(best), "residuals": asdict(best_res),
               "alternatives": [asdict(a) for a in alts],
               "paper_audit": {n: data.paper_audit(r) for n, r in best.runs.items()},
               "consistent": cons, "published_checks": pub, "run_time_s": elapsed}
    (out / "reproduce.json").write_text(json.dumps(summary, indent=1, default=_json))
    if progress:
        print(f"reproduce: done in {elapsed:.1f} s", file=sys.stderr)
    return summary


def _json(o: object) -> object:
    if hasattr(o, "item"):
        return o.item()
    if hasattr(o, "__dataclass_fields__"):
        return {f.name: getattr(o, f.name) for f in fields(o)}
    return str(o)
