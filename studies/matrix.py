"""``matrix.csv``: one row per sea state, long form, written atomically.

Statuses: ``optimal`` (solved and verified; for the speed objective a cruise speed: stable and
reached from rest, ocp/reach.py), ``unreachable`` / ``unstable`` (solved, but the periodic
optimum ``periodic_speed_m_s`` is not reached from rest / not stable: ``reached_speed_m_s`` is
where the boat ends up, ``cruise_speed_m_s`` stays empty), ``unverified`` (solved, verification
beyond tolerance), ``breaking`` (H/lambda >= 0.1412, not solved), a solver status such as
``Maximum_Iterations_Exceeded`` (failed solve, no schedule), ``timeout`` (past the per-sea-state
wall-time limit) or ``error`` (exception, see ``message``). Units are in the column names; empty cells are missing values.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any, Iterable

from wave_actuator_ocp.result_dir import atomic_write  # noqa: F401 (the one atomic write)

#: Columns of matrix.csv, in order.
COLUMNS = (
    "key", "label", "case", "H_m", "f_hz", "T_s", "heading_deg", "wavelength_m", "steepness",
    "status", "verified", "cruise_speed_m_s", "periodic_speed_m_s", "reached_speed_m_s",
    "fixed_speed_m_s", "baseline_speed_m_s", "c_t_N_m", "nozzle_radius_m",
    "mean_thrust_N", "resistance_N", "absorbed_power_W", "incident_power_beam_W",
    "heave_limit_W", "capture_width_ratio", "upper_bound_speed_m_s",
    "upper_bound_branch_speed_m_s", "upper_bound_thrust_N", "gap_pct", "branch_gap_pct",
    "bound_stroke_use", "verify_error", "simulated_speed_m_s", "solve_time_s", "iterations",
    "max_constraint_violation", "warm_started", "wall_time_s", "message",
)
NUMERIC = frozenset(COLUMNS) - {"key", "label", "status", "verified", "warm_started",
                                "message", "case"}
SOLVED = ("optimal", "unverified", "unreachable", "unstable", "capped", "local")  #: converged, schedule written


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.10g}"
    return str(v).replace("\n", " ")


def to_csv(rows: Iterable[dict], columns: tuple[str, ...] = COLUMNS) -> str:
    """CSV text of ``rows`` (dicts keyed by ``columns``, default :data:`COLUMNS`; unknown
    keys are ignored)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    return buf.getvalue()




def write_matrix(path: Path, rows: Iterable[dict]) -> None:
    """Rewrite ``matrix.csv`` atomically with ``rows``."""
    atomic_write(path, to_csv(rows))


def parse_cell(column: str, text: str) -> Any:
    """Inverse of the CSV formatting for one cell."""
    if text == "":
        return math.nan if column in NUMERIC else None
    if column in NUMERIC:
        return float(text)
    if column in ("verified", "warm_started"):
        return text == "true"
    if column == "case":
        return int(text)
    return text


def read_matrix(path: Path) -> list[dict]:
    """Rows of a ``matrix.csv`` with typed cells (floats, bools, NaN for empty)."""
    from wave_actuator_ocp.models.errors import InputError, require_path  # noqa: PLC0415
    path = require_path("matrix", path)
    if not path.is_file():
        raise InputError("matrix", "an existing matrix.csv (written by a sweep)", str(path))
    with open(path, newline="") as fh:
        return [{k: parse_cell(k, v) for k, v in r.items()} for r in csv.DictReader(fh)]
