"""The paper's four cases under the paper's and the BEM hydrodynamics, side by side.

Reads two finished sweeps of the paper cases (one per hydrodynamics, same OCP settings),
adds the heave RAO and the plate force (amplitude, phase of its peak) at each optimum's
encounter frequency, and writes ``hydrodynamics.md`` with the comparison, a short explanation
drawn from the numbers, and the plot of A33, B33, |X3| and the RAO against frequency
(:mod:`studies.hydro_plots`).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from wave_actuator_ocp.models.hull import (heave_transfer, hydrodynamics_name,
                                           plate_transfer)
from wave_actuator_ocp.models.paper_cases import PAPER_CASES
from wave_actuator_ocp.models.parameters import Boat

from .hydro_plots import case_marks, hydro_curves, plot_hydrodynamics, write_curves
from .matrix import SOLVED, atomic_write, read_matrix


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _timing(path: Path) -> dict[str, tuple[float, float]]:
    """{valve: (open_deg, close_deg)} of the first interval of each valve in schedule.json."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    out: dict[str, tuple[float, float]] = {}
    for t in data.get("timing", []):
        out.setdefault(t["valve"], (float(t["open_deg"]), float(t["close_deg"])))
    return out


def hydro_point(boat: Boat, case: int, speed: float) -> dict[str, float]:
    """RAO and plate force (per the boat's plate-force model) of paper case ``case`` at
    ``speed`` (m/s): |z/zeta|, the plate force amplitude (N) and the wave phase (deg) at which
    it peaks (crest at 90 deg, trough at 270 deg)."""
    sea = PAPER_CASES[case].sea
    u = speed if math.isfinite(speed) else 0.0
    we = sea.encounter_frequency(u)
    hull = boat.hull
    rao = heave_transfer(hull, we, sea.omega, sea.cos_heading)
    g = plate_transfer(hull, None, we, sea.omega, sea.cos_heading, boat.tank.length,
                       boat.tank.beam, boat.water) * sea.amplitude
    peak = (90.0 - math.degrees(math.atan2(g.imag, g.real))) % 360.0
    return {"omega_e": we, "rao": abs(rao), "plate_force_N": abs(g), "plate_peak_deg": peak}


def comparison_rows(sweeps: dict[str, tuple[Path, Boat]]) -> list[dict]:
    """One row per (case, hydrodynamics label) from the sweeps' matrices and schedules."""
    rows = []
    for label, (out_dir, boat) in sweeps.items():
        for r in read_matrix(Path(out_dir) / "matrix.csv"):
            if r.get("case") in (None, ""):
                continue
            n = int(r["case"])
            u = _num(r.get("cruise_speed_m_s"))
            row = {"case": n, "hydrodynamics": label, "status": r["status"],
                   "verified": r.get("verified"), "cruise_speed": u,
                   "rule_speed": _num(r.get("baseline_speed_m_s")), "c_t": _num(r.get("c_t")),
                   "solve_time_s": _num(r.get("solve_time_s")),
                   **hydro_point(boat, n, u if r["status"] in SOLVED else math.nan)}
            row["timing"] = _timing(Path(out_dir) / r["key"] / "schedule.json")
            rows.append(row)
    rows.sort(key=lambda x: (x["case"], x["hydrodynamics"]))
    return rows


def _f(x: float, fmt: str) -> str:
    return "" if not math.isfinite(x) else format(x, fmt)


def _valve(t: dict, name: str) -> str:
    return "" if name not in t else f"{t[name][0]:.0f}–{t[name][1]:.0f}°"


def _explain(rows: list[dict]) -> list[str]:
    by = {}
    for r in rows:
        by.setdefault(r["case"], {})[r["hydrodynamics"]] = r
    labels = sorted({r["hydrodynamics"] for r in rows})
    if len(labels) != 2:
        return []
    p, b = ("paper", "bem") if "paper" in labels else labels
    lines = ["", "What changed and why:", ""]
    ratios = [by[n][b]["cruise_speed"] / by[n][p]["cruise_speed"] for n in sorted(by)
              if p in by[n] and b in by[n] and by[n][p]["cruise_speed"] > 0]
    raos = ", ".join(f"{by[n][p]['rao']:.2f} → {by[n][b]['rao']:.2f}" for n in sorted(by)
                     if p in by[n] and b in by[n])
    forces = ", ".join(f"{by[n][p]['plate_force_N'] / 1e3:.1f} → "
                       f"{by[n][b]['plate_force_N'] / 1e3:.1f} kN" for n in sorted(by)
                       if p in by[n] and b in by[n])
    peaks = ", ".join(f"{by[n][p]['plate_peak_deg']:.0f}° → {by[n][b]['plate_peak_deg']:.0f}°"
                      for n in sorted(by) if p in by[n] and b in by[n])
    from wave_actuator_ocp.models.hull import bem_hull, radiation  # noqa: PLC0415
    from wave_actuator_ocp.models.parameters import Hull  # noqa: PLC0415
    a_b, b_b = radiation(bem_hull("default"), 1.885)
    lines.append(f"- The BEM hull moves much less than the paper's: |z/ζ| at the optimum's "
                 f"encounter frequency {raos} (cases in order). At 0.3 Hz its added mass is "
                 f"{a_b / Hull().added_mass:.0f}× the paper's a and its radiation damping "
                 f"{b_b / Hull().damping:.0f}× b, so the heave resonance moves from 5.69 rad/s "
                 "(3.5 % damping) to about 3.1 rad/s (20 %); the hull no longer overshoots "
                 "the wave below resonance.")
    lines.append(f"- The tank plate feels the pressure on its 10 m², not the whole hull's "
                 f"force: amplitude {forces}; the phase of its peak {peaks} "
                 "(crest 90°, trough 270°).")

    def where(r: dict) -> str:
        t = r["timing"].get("outlet")
        if not t:
            return "?"
        mid = (t[0] + ((t[1] - t[0]) % 360.0) / 2.0) % 360.0
        return "crest" if 0.0 <= mid < 180.0 else "trough"

    opens = ", ".join(f"{where(by[n][p])} → {where(by[n][b])}" for n in sorted(by)
                      if p in by[n] and b in by[n])
    lines.append(f"- The optimiser follows the plate force: the outlet is open around {opens} "
                 "(the half-period in which the plate is pushed in). Under the paper's "
                 "hydrodynamics the overshooting hull (|z/ζ| > 1) rises out of the water at "
                 "the crest, so F_w = m z'' pushes the plate in the trough. Under BEM the "
                 "plate feels the wave's pressure on it (reduced by e^{-kd} and averaged over "
                 "5 m, plus diffraction) minus the hydrostatic loss ρ g A1 z of the rising "
                 "hull and the radiated pressure: where the hull follows the wave closely "
                 "the loss wins and the plate is pushed in the trough; where the hull lags "
                 "or barely moves the wave's pressure wins and the plate is pushed under the "
                 "crest, as the paper's valve rule assumes.")
    if ratios:
        lines.append(f"- The cruise speed changes by a factor {min(ratios):.2f}–"
                     f"{max(ratios):.2f}: the thrust grows with the plate force and the "
                     "plate force per metre of wave is smaller under BEM pressure; the "
                     "default hull's shallower draft (0.266 m, floating equilibrium) also "
                     "raises the wetted surface and so the resistance.")
    return lines


def write_comparison(out: str | Path, sweeps: dict[str, tuple[Path, Boat]],
                     plot: bool = True) -> Path:
    """Write ``out/hydrodynamics.md`` (+ ``hydrodynamics.png``, ``hydrodynamics.csv``)."""
    out = Path(out)
    rows = comparison_rows(sweeps)
    head = ("case", "hydrodynamics", "status", "|z/ζ| at ω_e", "plate force (kN)",
            "plate force peak (θ)", "U* (m/s)", "paper rule U (m/s)", "c_t* (N/m)",
            "outlet open", "inlet open", "solve (s)")
    lines = ["# The paper cases under the paper's and the BEM hydrodynamics", "",
             "Same OCP and verification; `paper` = the paper's a, b, c with the plate driven "
             "by the hull's force F_w = m z''; `bem` = the default hull's BEM database with "
             "the pressure on the plate (docs/model.md). RAO and plate force at the "
             "optimum's encounter frequency (wave phase θ, crest at 90°).", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join([
            str(r["case"]), r["hydrodynamics"], str(r["status"]), _f(r["rao"], ".3f"),
            _f(r["plate_force_N"] / 1e3, ".2f"), _f(r["plate_peak_deg"], ".0f") + "°",
            _f(r["cruise_speed"], ".4f"), _f(r["rule_speed"], ".4f"), _f(r["c_t"], ".3g"),
            _valve(r["timing"], "outlet"), _valve(r["timing"], "inlet"),
            _f(r["solve_time_s"], ".1f")]) + " |")
    lines += _explain(rows)
    if plot:
        curves = hydro_curves()
        write_curves(curves, out / "hydrodynamics.csv")
        plot_hydrodynamics(out / "hydrodynamics.png", curves, case_marks())
        lines += ["", "![A33, B33, |X3| and RAO against frequency](hydrodynamics.png)",
                  "", "Paper constants dashed; data in `hydrodynamics.csv`."]
    path = out / "hydrodynamics.md"
    atomic_write(path, "\n".join(lines) + "\n")
    return path


def label_of(boat: Boat) -> str:
    """``paper`` or ``bem`` (the hydrodynamics of ``boat``)."""
    return hydrodynamics_name(boat.hull)
