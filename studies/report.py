"""``DIR/report.md`` of a sweep: status counts, heat maps, and one table row per sea state with
the absorbed power beside the incident power over the beam J B and the heave limit J lambda/2pi.
"""
from __future__ import annotations

import math
from pathlib import Path

from .matrix import SOLVED, atomic_write, read_matrix
from .plots import maps_for, write_heat_maps
from .study import Study


def _f(v, fmt: str = ".4g") -> str:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return "" if v is None else str(v)
    return "" if math.isnan(x) else format(x, fmt)


def _table(rows: list[dict]) -> list[str]:
    fixed = any(math.isfinite(float(r.get("fixed_speed_m_s", math.nan))) for r in rows)
    if fixed:
        return _fixed_table(rows)
    head = ("sea state", "H (m)", "f (Hz)", "T (s)", "status", "U* (m/s)", "U periodic (m/s)",
            "U reached (m/s)", "U rule (m/s)",
            "U bound (m/s)", "U bound, from rest (m/s)", "gap (%)", "c_t (N/m)", "r (m)",
            "P_abs (W)", "J B (W)", "J λ/2π (W)", "P_abs/(J B)")
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        out.append("| " + " | ".join([
            str(r.get("label") or r["key"]), _f(r["H_m"]), _f(r["f_hz"]), _f(r["T_s"], ".3g"),
            str(r["status"]), _f(r.get("cruise_speed_m_s")), _f(r.get("periodic_speed_m_s")),
            _f(r.get("reached_speed_m_s")), _f(r.get("baseline_speed_m_s")),
            _f(r.get("upper_bound_speed_m_s")), _f(r.get("upper_bound_branch_speed_m_s")),
            _f(r.get("gap_pct"), ".2f"), _f(r.get("c_t_N_m"), ".3g"),
            _f(r.get("nozzle_radius_m"), ".3g"), _f(r.get("absorbed_power_W")),
            _f(r.get("incident_power_beam_W")), _f(r.get("heave_limit_W")),
            _f(r.get("capture_width_ratio"), ".3g")]) + " |")
    return out


def _fixed_table(rows: list[dict]) -> list[str]:
    """Table of a fixed-speed study (thrust/power objective): no cruise speed in it."""
    head = ("sea state", "H (m)", "f (Hz)", "status", "fixed U (m/s)", "mean T (N)",
            "R(U) (N)", "T - R (N)", "T bound (N)", "P_abs (W)", "c_t (N/m)", "note")
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        t, res = float(r.get("mean_thrust_N", math.nan)), float(r.get("resistance_N", math.nan))
        note = "speed not held (T < R)" if t < res else ("speed held" if t >= res else "")
        out.append("| " + " | ".join([
            str(r.get("label") or r["key"]), _f(r["H_m"]), _f(r["f_hz"]), str(r["status"]),
            _f(r.get("fixed_speed_m_s")), _f(t), _f(res), _f(t - res),
            _f(r.get("upper_bound_thrust_N")), _f(r.get("absorbed_power_W")),
            _f(r.get("c_t_N_m"), ".3g"), note]) + " |")
    return out


def _notes(rows: list[dict]) -> list[str]:
    solved = [r for r in rows if r["status"] in SOLVED]
    notes = []
    gaps = [float(r["gap_pct"]) for r in solved if math.isfinite(float(r.get("gap_pct",
                                                                              math.nan)))]
    if gaps:
        notes.append(f"- Gap to the bound: median {sorted(gaps)[len(gaps) // 2]:.2f} %, "
                     f"max {max(gaps):.2f} % over {len(gaps)} solved sea states.")
    split = [r for r in solved
             if float(r.get("upper_bound_speed_m_s", math.nan))
             > float(r.get("upper_bound_branch_speed_m_s", math.nan)) + 1e-6]
    if split:
        notes.append(
            f"- {len(split)} sea state(s) ({', '.join(str(r.get('label') or r['key']) for r in split[:6])}"
            f"{', ...' if len(split) > 6 else ''}) have a second, disconnected band of speeds "
            "where the bound admits T >= R (the encounter frequency meets the lightly damped "
            "heave resonance, omega_e ~ sqrt(c/(m+a)) = 5.69 rad/s): the global bound lies "
            "there, the 'from rest' column bounds the first band, which the optimum occupies.")
    return notes


def write_report(out_dir: str | Path, study: Study | None = None) -> Path:
    """Heat maps and ``report.md`` from ``DIR/matrix.csv``; returns the report's path."""
    d = Path(out_dir)
    rows = read_matrix(d / "matrix.csv")
    write_heat_maps(rows, d)
    counts: dict[str, int] = {}
    for r in rows:
        counts[str(r["status"])] = counts.get(str(r["status"]), 0) + 1
    lines = [f"# Sweep report: {study.name if study else d.name}", ""]
    if study is not None:
        if study.description:
            lines += [study.description, ""]
        s = study.settings()
        lines += ["Settings: " + ", ".join(f"{k} = {v}" for k, v in s.items()), ""]
    lines += ["Statuses: " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())), "",
              "`optimal` = solved and verified by forward simulation (speed objective: a "
              "cruise speed, a stable equilibrium T(U) = R(U) reached from rest); "
              "`unreachable`/`unstable` = solved and verified as a periodic equilibrium, "
              "but the boat does not get there from rest / does not stay there (U periodic "
              "and U reached columns); `unverified` = solved, verification beyond "
              "tolerance; `breaking` = H/λ ≥ 0.1412, not solved; any other status is the "
              "solver's (no schedule written).", ""]
    lines += ["## Heat maps over (T, H)", ""]
    lines += [f"![{title}]({col}.png)" for col, title, _, _ in maps_for(rows)] + [""]
    lines += ["## Per sea state", "",
              "U* is the exported bang-bang optimum, U rule the paper's valve rule in the same "
              "variant, U bound the convex upper bound (studies/bound.py) and gap = "
              "(U bound − U*)/U bound. Absorbed power is the mean plate power F_w z_t'.", ""]
    lines += _table(rows) + [""]
    notes = _notes(rows)
    if study is not None and study.model == "consistent":
        from wave_actuator_ocp.ocp.objectives import get_objective
        from .bound import bound_applies, bound_for, no_bound_note
        from .solver import boat_for
        ok, why = bound_applies(boat_for(study.sea_points[0], study))
        objective = get_objective(study.objective)
        if not ok:
            notes.append(f"- No upper bound is reported: the convex relaxation of "
                         f"studies/bound.py is not a bound for this tank model ({why}).")
        elif bound_for(objective) is None:
            notes.append(f"- No upper bound is reported: {no_bound_note(objective)}.")
    if notes:
        lines += ["## Notes", ""] + notes + [""]
    lines += ["Files: `matrix.csv` (long form, one row per sea state), one folder per sea "
              "state with `schedule.csv`/`schedule.json`, `solution.*`, `verification.*`.", ""]
    path = d / "report.md"
    atomic_write(path, "\n".join(lines))
    return path
