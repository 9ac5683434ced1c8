"""The schedule pair of docs/model.md §7: ``schedule.csv`` + ``schedule.json``, written and read.

Reading validates strictly; every defect raises :class:`models.errors.InputError` (one line at
the CLI): a missing file, column or key, a non-numeric or NaN value, an opening outside [0, 1],
a time that does not start at 0 or does not increase, a phase that disagrees with the time, or
a period that disagrees with the sea state's encounter period at the stored speed.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.parameters import QUASI_STEADY, VALVE_CLOSURES
from wave_actuator_ocp.models import Boat, Hull, Resistance, SeaState, Water
from wave_actuator_ocp.models.hull import bem_hull, hydrodynamics_record
from wave_actuator_ocp.jsonio import json_default
from wave_actuator_ocp.models.errors import InputError, from_mapping, require_finite, \
    require_range
from wave_actuator_ocp.simulation.valves import TWO_PI, PhaseSchedule

CSV_NAME, JSON_NAME = "schedule.csv", "schedule.json"
COLUMNS = ("time_s", "phase_deg", "outlet_open", "inlet_open")
PARAM_KEYS = ("c_t", "b_t", "nozzle_radius_m", "inlet_area_m2", "discharge_coefficient",
              "plate_area_m2", "stroke_m", "form_factor", "residuary_coefficient")
TOP_KEYS = ("model", "sea_state", "parameters", "cruise_speed_m_s", "period_s", "timing",
            "metrics", "solver")
SEA_KEYS = ("height_m", "frequency_hz", "heading_deg")
PERIOD_RTOL = 1e-6  #: allowed relative mismatch of period_s and 2 pi / omega_e(U)
PHASE_TOL_DEG = 1e-4


@dataclass
class SchedulePair:
    """A validated schedule pair: everything :mod:`ocp.verify` needs."""

    model: str
    sea: SeaState
    boat: Boat
    speed: float  #: cruise speed (consistent) or forcing speed (paper), m/s
    encounter_speed: float  #: the speed that sets the encounter period, m/s
    period_s: float
    schedule: PhaseSchedule
    rows: np.ndarray  #: (n, 4) as in the CSV
    data: dict  #: the JSON


def boat_parameters(boat: Boat) -> dict:
    """The ``parameters`` block of docs/model.md §7 (plus the tank beam and the inlet tie)."""
    t, r = boat.tank, boat.resistance
    return {"c_t": t.stiffness, "b_t": t.damping, "nozzle_radius_m": t.nozzle_radius,
            "inlet_area_m2": t.inlet_area_m2, "inlet_tied_to_nozzle": t.inlet_area is None,
            "discharge_coefficient": t.discharge_coefficient, "plate_area_m2": t.plate_area,
            "plate_beam_m": t.beam, "stroke_m": t.stroke, "form_factor": r.form_factor,
            "residuary_coefficient": r.residuary_coefficient,
            "surge_added_mass_fraction": r.surge_added_mass_fraction,
            "min_reynolds": r.min_reynolds, **hydrodynamics_record(boat.hull),
            **t.hydraulics()}


def schedule_rows(schedule: PhaseSchedule, period_s: float, samples: int) -> np.ndarray:
    """Rows (time_s, phase_deg, outlet, inlet): a uniform grid merged with the breakpoints."""
    grid = np.linspace(0.0, TWO_PI, samples, endpoint=False)
    ph = np.unique(np.concatenate([grid, np.asarray(schedule.start)]))
    keep = np.concatenate([[True], np.diff(ph) > 1e-12])
    ph = ph[keep]
    uo, ui = schedule.sample(ph + 0.0)
    # a breakpoint's own row must carry the new value: sample() is right-continuous
    return np.column_stack([ph / TWO_PI * period_s, np.degrees(ph), uo, ui])


def write_schedule(out_dir: Path, schedule: PhaseSchedule, data: dict, samples: int = 360
                   ) -> tuple[Path, Path]:
    """Write the pair; ``data`` is the JSON content (must hold the keys of docs/model.md §7)."""
    missing = [k for k in TOP_KEYS if k not in data]
    if missing:
        raise ValueError(f"schedule.json content lacks {missing}")
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = schedule_rows(schedule, float(data["period_s"]), samples)
    pc, pj = out_dir / CSV_NAME, out_dir / JSON_NAME
    with pc.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([f"{r[0]:.12g}", f"{r[1]:.12g}", f"{r[2]:.12g}", f"{r[3]:.12g}"])
    pj.write_text(json.dumps(data, indent=2, default=json_default) + "\n")
    return pc, pj


def _key(d: dict, key: str, where: str):
    if not isinstance(d, dict) or key not in d:
        raise InputError(f"{where}{key}", f"a key of {JSON_NAME}")
    return d[key]


def _num(d: dict, key: str, where: str) -> float:
    """A JSON number (not text, not a boolean), finite."""
    v = _key(d, key, where)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{where}{key}", "a number", v)
    return require_finite(f"{where}{key}", v)


def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(rows, file line number of each row); a UTF-8 byte-order mark (Excel) is accepted."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(CSV_NAME, "UTF-8 text", f"byte {exc.start}") from None
    except OSError as exc:
        raise InputError(CSV_NAME, "a readable file", f"{path}: {exc.strerror}") from None
    import io
    with io.StringIO(text, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise InputError(CSV_NAME, "non-empty, with header " + ",".join(COLUMNS)) from None
        for c in COLUMNS:
            if c not in header:
                raise InputError(f"{CSV_NAME} column {c}", "present in the header")
        idx = [header.index(c) for c in COLUMNS]
        rows, lines = [], []
        for row in reader:
            n = reader.line_num
            if not row or all(not x.strip() for x in row):
                continue
            lines.append(n)
            if len(row) < len(header):
                    raise InputError(f"{CSV_NAME} line {n}", f"{len(header)} fields", len(row))
            rows.append([require_finite(f"{CSV_NAME} line {n} {COLUMNS[j]}", row[i])
                         for j, i in enumerate(idx)])
    if not rows:
        raise InputError(CSV_NAME, "at least one data row")
    return np.array(rows, dtype=float), np.array(lines)


def _hull(data: dict, water: Water) -> Hull:
    """The hull record: the paper's constants, or a BEM database (by name or path, its hash
    checked against the one the schedule was computed with)."""
    if not isinstance(data["hull"], dict) or "database" not in data["hull"]:
        return from_mapping(Hull, data["hull"], "hull")
    h = dict(data["hull"])
    sha = h.get("database_sha256")
    if not isinstance(sha, str) or not isinstance(h["database"], str):
        raise InputError("hull.database_sha256", "the hash of the hull's database", sha)
    return bem_hull(h["database"], water, expected_sha256=sha,
                    plate_force=str(h.get("plate_force", "pressure")))


def _boat(data: dict) -> Boat:
    prm = _key(data, "parameters", "")
    if not isinstance(prm, dict):
        raise InputError("parameters", "a JSON object", prm)
    vals = {k: _num(prm, k, "parameters.") for k in PARAM_KEYS}
    base = Boat()
    water = from_mapping(Water, data["water"], "water") if "water" in data else base.water
    hull = _hull(data, water) if "hull" in data else base.hull

    def opt(key: str, default: float) -> float:
        return _num({key: prm.get(key, default)}, key, "parameters.")
    res = from_mapping(Resistance, {
        "form_factor": vals["form_factor"],
        "residuary_coefficient": vals["residuary_coefficient"],
        "surge_added_mass_fraction": opt("surge_added_mass_fraction",
                                         base.resistance.surge_added_mass_fraction),
        "min_reynolds": opt("min_reynolds", base.resistance.min_reynolds)}, "parameters")
    beam = require_range("parameters.plate_beam_m",
                         _num({"plate_beam_m": prm.get("plate_beam_m", base.tank.beam)},
                              "plate_beam_m", "parameters."), 0.0, 100.0, True, "m")
    r = vals["nozzle_radius_m"]
    tied = prm.get("inlet_tied_to_nozzle")
    if tied is not None and not isinstance(tied, bool):
        raise InputError("parameters.inlet_tied_to_nozzle", "true or false", tied)
    if tied is None:
        tied = abs(vals["inlet_area_m2"] - math.pi * r * r) <= 1e-12
    boat = Boat(water=water, hull=hull, resistance=res)
    tank = {"length": vals["plate_area_m2"] / beam, "beam": beam, "stroke": vals["stroke_m"],
            "nozzle_radius": r, "damping": vals["b_t"], "stiffness": vals["c_t"],
            "discharge_coefficient": vals["discharge_coefficient"],
            "inlet_area": None if tied else vals["inlet_area_m2"]}
    # files written before the water-column states hold none of these: quasi-steady tank
    for k, old in QUASI_STEADY.items():
        v = prm.get(k, old)
        if k == "tank_water_inertia":
            if not isinstance(v, bool):
                raise InputError(f"parameters.{k}", "true or false", v)
            tank[k] = v
        else:
            tank[k] = require_finite(f"parameters.{k}", v)
    # files written before the closure law was a parameter closed valves at rest
    closure = prm.get("valve_closure", "at_rest")
    if closure not in VALVE_CLOSURES:
        raise InputError("parameters.valve_closure", " or ".join(VALVE_CLOSURES), closure)
    tank["valve_closure"] = closure
    names = {"length": "plate_area_m2", "stroke": "stroke_m", "nozzle_radius": "nozzle_radius_m",
             "damping": "b_t", "stiffness": "c_t", "inlet_area": "inlet_area_m2"}
    try:
        return boat.with_tank(**tank)
    except InputError as exc:
        key = exc.field.split(".")[-1]
        raise InputError(f"parameters.{names.get(key, key)}", exc.allowed, exc.value) from None


def _check_rows(rows: np.ndarray, period: float | None, lines: np.ndarray) -> None:
    """Openings in [0, 1]; time from 0, strictly increasing, below the period. Messages give
    the file's line number (the header is line 1)."""
    t, _, uo, ui = rows.T
    for name, v in (("outlet_open", uo), ("inlet_open", ui)):
        bad = np.flatnonzero((v < 0.0) | (v > 1.0))
        if bad.size:
            raise InputError(f"{CSV_NAME} line {lines[bad[0]]} {name}", "in [0, 1]",
                             v[bad[0]])
    if abs(t[0]) > 1e-9 * (period or max(abs(t[-1]), 1.0)):
        raise InputError(f"{CSV_NAME} line {lines[0]} time_s",
                         "0 (a period starting at theta = 0)",
                         t[0])
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        raise InputError(f"{CSV_NAME} line {lines[bad[0] + 1]} time_s", "strictly increasing",
                         t[bad[0] + 1])
    if period is not None and t[-1] >= period:
        raise InputError(f"{CSV_NAME} line {lines[-1]} time_s", f"< period_s = {period:.9g} s",
                         t[-1])


def read_schedule_csv(path: str | Path) -> PhaseSchedule:
    """A ``schedule.csv`` alone as a :class:`PhaseSchedule` (its phase column; the period is
    implied by time/phase and must be the same on every row)."""
    p = Path(path)
    if not p.is_file():
        raise InputError(str(p), "an existing schedule.csv")
    rows, lines = _read_csv(p)
    _check_rows(rows, None, lines)
    t, ph = rows[:, 0], rows[:, 1]
    if abs(ph[0]) > PHASE_TOL_DEG or np.any(np.diff(ph) <= 0.0) or ph[-1] >= 360.0:
        raise InputError(f"{CSV_NAME} phase_deg", "strictly increasing from 0 to below 360")
    if len(t) > 1:
        periods = 360.0 * t[1:] / ph[1:]
        if np.ptp(periods) > 1e-6 * np.mean(periods):
            raise InputError(f"{CSV_NAME} phase_deg", "proportional to time_s (one period)")
    return PhaseSchedule.from_arrays(np.radians(ph), rows[:, 2], rows[:, 3])


def read_schedule(out_dir: str | Path) -> SchedulePair:
    """Read and validate the pair in ``out_dir``."""
    d = Path(out_dir)
    pc, pj = d / CSV_NAME, d / JSON_NAME
    for p in (pc, pj):
        if not p.is_file():
            raise InputError(str(p), "an existing file (run `wave-ocp optimize --out DIR`)")
    try:
        data = json.loads(pj.read_bytes().decode("utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise InputError(JSON_NAME, "UTF-8 text", f"byte {exc.start}") from None
    except RecursionError:
        raise InputError(JSON_NAME, "JSON nested less deeply") from None
    except json.JSONDecodeError as exc:
        raise InputError(JSON_NAME, f"valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise InputError(JSON_NAME, "a JSON object")
    for k in TOP_KEYS:
        _key(data, k, "")
    model = data["model"]
    if not isinstance(model, str) or model not in ("consistent", "paper"):
        raise InputError("model", "consistent or paper", model)
    ss = _key(data, "sea_state", "")
    sea = SeaState(*(_num(ss, k, "sea_state.") for k in SEA_KEYS))
    boat = _boat(data)
    speed = _num(data, "cruise_speed_m_s", "")
    enc = _num({"encounter_speed_m_s": data.get("encounter_speed_m_s", speed)},
               "encounter_speed_m_s", "")
    period = _num(data, "period_s", "")
    expected = sea.encounter_period(enc)
    if not abs(period - expected) <= PERIOD_RTOL * expected:
        raise InputError("period_s", f"the encounter period {expected:.9g} s of the sea state "
                         f"at {enc:.6g} m/s", period)
    rows, lines = _read_csv(pc)
    _check_rows(rows, period, lines)
    t, ph, uo, ui = rows.T
    expect_ph = np.degrees(TWO_PI * t / period)
    dev = np.abs((ph - expect_ph + 180.0) % 360.0 - 180.0)
    if np.any(dev > PHASE_TOL_DEG):
        i = int(np.argmax(dev))
        raise InputError(f"{CSV_NAME} line {lines[i]} phase_deg",
                         f"360 time_s / period_s = {expect_ph[i]:.6f} (period disagrees with "
                         "the sea state)", ph[i])
    sched = PhaseSchedule.from_arrays(TWO_PI * t / period, uo, ui)
    return SchedulePair(model, sea, boat, speed, enc, period, sched, rows, data)


#: Units of the keys of schedule.json that do not carry them in their name.
UNITS = {"c_t": "N/m", "b_t": "N s/m", "discharge_coefficient": "-", "form_factor": "-",
         "residuary_coefficient": "-", "surge_added_mass_fraction": "-", "min_reynolds": "-",
         "period_s": "s", "status": "optimal | capped | unreachable | unstable (see README)"}


def schedule_json(result, samples_note: str = "") -> dict:
    """The JSON content for an :class:`ocp.optimize.OptimizationResult`. ``status`` is
    :func:`ocp.reach.outcome_status`; ``initial_speed_m_s`` the stated start of the surge
    (0 = rest) from which the cruise speed must be reached."""
    from .reach import outcome_status
    boat = result.boat
    d = {
        "model": result.variant, "objective": result.objective,
        "sea_state": result.sea.as_dict(), "parameters": boat_parameters(boat),
        "hull": asdict(boat.hull), "water": asdict(boat.water),
        "cruise_speed_m_s": result.cruise_speed_m_s,
        "encounter_speed_m_s": result.metrics.get("encounter_speed_m_s",
                                                  result.cruise_speed_m_s),
        "period_s": result.period_s, "timing": result.timing,
        "initial_speed_m_s": result.initial_speed if result.initial_speed is not None
        else 0.0,
        "status": outcome_status(result),
        "periodic_speed_m_s": result.cruise_speed_m_s,
        "units": UNITS,
        "metrics": {"mean_thrust_N": result.mean_thrust_N, "resistance_N": result.resistance_N,
                    "absorbed_power_W": result.absorbed_power_W, **result.metrics},
        "objective_value": {"relaxed": result.relaxed_objective,
                            "bang_bang": result.bangbang_objective,
                            "paper_rule": result.baseline_objective},
        "baseline": {"rule": "paper (outlet open on the crest, inlet in the trough)",
                     "cruise_speed_m_s": result.baseline_speed_m_s},
        "solver": {k: result.solver[k] for k in ("status", "iterations", "solve_time_s",
                                                 "max_constraint_violation")}
        | {"success": result.success, "stages": result.solver.get("stages", []),
           "build_time_s": result.build_time_s, "scheme": result.config.scheme,
           "degree": result.config.degree, "intervals": result.config.intervals},
        "optimized": {"c_t": True, "nozzle_radius": bool(result.config.optimize_nozzle
                                                         and result.variant == "consistent"),
                      "c_t_bounds": list(result.config.c_t_bounds),
                      "nozzle_bounds_m": list(result.config.nozzle_bounds)},
    }
    if samples_note:
        d["note"] = samples_note
    return d
