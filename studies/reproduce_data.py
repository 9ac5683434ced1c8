"""Numbers behind the reproduction report: tables, residuals of each reading, energy audits."""
from __future__ import annotations

import csv
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.metrics import wave_power_figures
from wave_actuator_ocp.models.paper_cases import PAPER_CASES, PaperCase
from wave_actuator_ocp.simulation.paper import alternatives
from wave_actuator_ocp.simulation.paper_calibration import CaseRun, Reproduction, reproduce

TABLE7_COLUMNS = ("case", "cruise_speed_paper_m_s", "cruise_speed_model_m_s",
                  "cruise_speed_error_pct", "eta_paper_pct", "eta_model_pct", "eta_error_pts")
CYCLE_COLUMNS = ("cycle", "t_start_s", "P_W", "Pc_W", "mean_V_drag_m_s", "P_paper_W",
                 "Pc_paper_W", "mean_V_drag_paper_m_s")
P_CASES = (2, 3, 4)  #: the cases whose per-cycle P the best reading reproduces


def table7_rows(rep: Reproduction) -> list[dict]:
    """One row per case in :data:`TABLE7_COLUMNS` order."""
    rows = []
    for n, r in rep.runs.items():
        rows.append({"case": n, "cruise_speed_paper_m_s": r.case.cruise_speed_m_s,
                     "cruise_speed_model_m_s": r.cruise_speed,
                     "cruise_speed_error_pct": r.cruise_error_pct,
                     "eta_paper_pct": r.case.efficiency_pct, "eta_model_pct": 100 * r.result.eta,
                     "eta_error_pts": r.eta_error_pts})
    return rows


def cycle_rows(run: CaseRun) -> list[dict]:
    """Per-cycle model and paper values (a lumped printed column repeated over its span).

    When the run counts fewer cycles than the table, the model's cycles are aligned with the
    table's last ones; unmatched entries are NaN.
    """
    paper = run.case.per_cycle()
    model = run.result.cycles
    off = len(paper) - len(model)
    rows = []
    for k in range(max(len(paper), len(model))):
        mc = model[k - off] if 0 <= k - off < len(model) else None
        pc = paper[k][1] if k < len(paper) else None
        rows.append({
            "cycle": k + 1,
            "t_start_s": mc.t_start_s if mc else math.nan,
            "P_W": mc.P_W if mc else math.nan, "Pc_W": mc.Pc_W if mc else math.nan,
            "mean_V_drag_m_s": mc.mean_V_drag_m_s if mc and run.valid_area else math.nan,
            "P_paper_W": pc.P_W if pc else math.nan, "Pc_paper_W": pc.Pc_W if pc else math.nan,
            "mean_V_drag_paper_m_s": pc.mean_V_drag_m_s if pc else math.nan})
    return rows


def write_csv(path: Path, columns: tuple[str, ...], rows: list[dict]) -> None:
    """CSV with a header; floats with 6 significant digits beyond the point as needed."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([r[c] if isinstance(r[c], int) else f"{r[c]:.6g}" for c in columns])


def _pct(model: np.ndarray, paper: np.ndarray) -> np.ndarray:
    return 100.0 * (model / paper - 1.0)


@dataclass
class Residuals:
    """What one reading achieves against Tables 3-7."""

    label: str
    c_d: float
    cruise_error_pct: dict[int, float]
    eta_error_pts: dict[int, float]
    P_mean_abs_pct: dict[int, float]  #: mean |per-cycle P error|
    P_max_abs_pct: dict[int, float]
    P_mean_error_pct: dict[int, float]  #: error of the cycle-mean P
    Pc_mean_abs_pct: dict[int, float]
    Pc_rising: dict[int, bool]  #: P_c non-decreasing over the cycles and rising overall
    notes: list[str]


def residuals(label: str, rep: Reproduction) -> Residuals:
    """Residuals of one reading (cycles compared on the common, last-aligned cycles)."""
    cr, ee, pma, pmx, pme, pcm, rise, notes = {}, {}, {}, {}, {}, {}, {}, []
    for n, r in rep.runs.items():
        rows = [x for x in cycle_rows(r) if not math.isnan(x["P_W"])
                and not math.isnan(x["P_paper_W"])]
        p = np.array([x["P_W"] for x in rows])
        pp = np.array([x["P_paper_W"] for x in rows])
        pc = np.array([x["Pc_W"] for x in rows])
        pcp = np.array([x["Pc_paper_W"] for x in rows])
        err = _pct(p, pp)
        cr[n], ee[n] = r.cruise_error_pct, r.eta_error_pts
        pma[n], pmx[n] = float(np.mean(np.abs(err))), float(np.max(np.abs(err)))
        pme[n] = float(100.0 * (p.mean() / pp.mean() - 1.0))
        pcm[n] = float(np.mean(np.abs(_pct(pc, pcp))))
        d = np.diff(pc)
        rise[n] = bool(pc[-1] > pc[0] * 1.01 and np.all(d >= -1e-6 * np.max(np.abs(pc))))
        if not r.valid_area:
            notes.append(f"case {n}: calibrated C = {r.drag_area:.4g} m^2 <= 0, no cruise speed")
        if not r.converged:
            notes.append(f"case {n}: omega_e(U) fixed point not converged "
                         f"(forcing speeds {', '.join(f'{u:.2f}' for u in r.history)} m/s)")
        if len(r.result.cycles) < r.case.counted_cycles:
            notes.append(f"case {n}: only {len(r.result.cycles)} crests before 30 s")
    return Residuals(label, rep.calibration.c_d, cr, ee, pma, pmx, pme, pcm, rise, notes)


def run_alternatives(progress: bool = True) -> list[tuple[Residuals, Reproduction]]:
    """Every single-option departure from the best reading, recalibrated on Case 2 each time."""
    out = []
    for label, rd in alternatives():
        rep = reproduce(rd, progress=progress, label=label)
        out.append((residuals(label, rep), rep))
    return out


def paper_audit(run: CaseRun) -> dict[str, float]:
    """The paper variant's energy audit of one case (see simulation.paper.energy_audit)."""
    return run.result.summary["energy_audit"]


def consistent_cruise(progress: bool = True) -> dict[int, dict] | str:
    """The consistent variant's cruise speed and audit per case, or why it is unavailable."""
    try:
        from wave_actuator_ocp.simulation.consistent import cruise_speed  # lazy: separate module
    except Exception as exc:  # noqa: BLE001 - report any import failure
        return f"consistent variant unavailable ({type(exc).__name__}: {exc})"
    out: dict[int, dict] = {}
    for n, case in PAPER_CASES.items():
        try:
            res = cruise_speed(case.paper_boat, case.sea)
            means, audit = res.state.means, res.state.audit
            plate = means.get("plate_power", math.nan)
            out[n] = {"speed_m_s": res.speed, "mean_thrust_N": res.mean_thrust,
                      "resistance_N": res.resistance, "means": dict(means),
                      "jet_over_plate": means.get("jet_power", math.nan) / plate
                      if plate else math.nan,
                      "balance_error_rel": audit.get("balance_error_rel", math.nan),
                      **wave_power_figures(case.paper_boat, case.sea)}
        except Exception as exc:  # noqa: BLE001 - a failing case is reported, not fatal
            out[n] = {"error": f"{type(exc).__name__}: {exc}"}
        if progress:
            got = out[n].get("speed_m_s")
            what = f"cruise speed {got:.4g} m/s" if isinstance(got, float) else \
                f"no cruise speed ({out[n].get('error')})"
            print(f"reproduce: consistent variant, paper valve rule, case {n}: {what}",
                  file=sys.stderr)
    return out


def published_consistency() -> dict[int, dict[str, float]]:
    """Checks on the printed tables: Table 7 vs the means and sums of Tables 3-6."""
    out = {}
    for n, c in PAPER_CASES.items():
        cols = c.columns
        per = c.per_cycle()
        out[n] = {
            "cruise_mean_of_columns": float(np.mean([x.mean_V_drag_m_s for x in cols])),
            "cruise_mean_per_cycle": float(np.mean([x.mean_V_drag_m_s for _, x in per])),
            "eta_sum_columns_pct": 100 * sum(x.Pc_W for x in cols) / sum(x.P_W for x in cols),
            "eta_sum_per_cycle_pct": 100 * sum(x.Pc_W for _, x in per)
            / sum(x.P_W for _, x in per),
        }
    return out


def case_label(case: PaperCase) -> str:
    """"Case N (f Hz, b_t/c_t, U0)" for captions."""
    return (f"Case {case.number} (f = {case.frequency_hz} Hz, b_t = {case.tank_damping:g} N s/m, "
            f"c_t = {case.tank_stiffness:g} N/m, U0 = {case.initial_speed:.3f} m/s)")
