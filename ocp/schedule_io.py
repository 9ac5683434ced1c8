"""The schedule pair of docs/model.md §7: ``schedule.csv`` + ``schedule.json``, written and read.

Reading validates strictly; every defect raises :class:`models.errors.InputError` (one line at
the CLI) naming the file and the field: a missing file, column or key, an unknown key, a value
of the wrong type (text where a number belongs) or outside its range, a non-numeric or NaN
value, an opening outside [0, 1], a time that does not start at 0 or does not increase, a phase
that disagrees with the time, a period that disagrees with the sea state's encounter period at
the stored speed, a hull record that disagrees with the BEM database it names, a ``metrics``
block without the figures its variant is verified against, or a ``timing`` list that is not
the open intervals of ``schedule.csv``. The JSON goes through the guarded reader of
:mod:`wave_actuator_ocp.jsonio` (size, nesting, integer length, UTF-8).

An on/off schedule also gets ``events.csv`` (:mod:`simulation.events`: one row per open
interval, ``valve,open_s,close_s,open_deg,close_deg``) and an ``events`` block in
schedule.json (the file, the period, the phase reference); a schedule with fractional
openings gets ``"events": null`` and ``events_reason``. Reading the pair reads events.csv
too when it is there (or the JSON names it) and refuses, naming both files, events that are
not the open intervals of ``schedule.csv``.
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
from wave_actuator_ocp.models.hull import hull_from_record, hydrodynamics_record
from wave_actuator_ocp.models.waves import check_speed
from wave_actuator_ocp.jsonio import json_default, read_csv_table, read_json, \
    require_flag, require_json_number, require_object, require_text
from wave_actuator_ocp.models.errors import InputError, check_int, from_mapping, \
    require_finite, require_number, require_range
from wave_actuator_ocp.simulation.events import EVENTS_NAME, NOT_ON_OFF, PERIODIC_COLUMNS, \
    PHASE_REFERENCE, compare_events, events_csv_text, periodic_events, read_events_csv
from wave_actuator_ocp.simulation.valves import TWO_PI, PhaseSchedule

CSV_NAME, JSON_NAME = "schedule.csv", "schedule.json"
COLUMNS = ("time_s", "phase_deg", "outlet_open", "inlet_open")
PARAM_KEYS = ("c_t", "b_t", "nozzle_radius_m", "inlet_area_m2", "discharge_coefficient",
              "plate_area_m2", "stroke_m", "form_factor", "residuary_coefficient")
#: Keys of ``parameters`` a file may hold beside :data:`PARAM_KEYS`.
PARAM_OPTIONAL = ("inlet_tied_to_nozzle", "plate_beam_m", "surge_added_mass_fraction",
                  "min_reynolds", "hydrodynamics", "plate_force", "hull",
                  "hull_database_sha256", *QUASI_STEADY, "tank_header_m", "valve_closure")
TOP_KEYS = ("model", "sea_state", "parameters", "cruise_speed_m_s", "period_s", "timing",
            "metrics", "solver")
#: Keys of schedule.json a file may hold beside :data:`TOP_KEYS` (:func:`schedule_json`).
TOP_OPTIONAL = ("objective", "hull", "water", "encounter_speed_m_s", "initial_speed_m_s",
                "status", "periodic_speed_m_s", "units", "objective_value", "baseline",
                "optimized", "note", "events", "events_reason")
SEA_KEYS = ("height_m", "frequency_hz", "heading_deg")
SOLVER_KEYS = ("status", "iterations", "solve_time_s", "max_constraint_violation")
TIMING_KEYS = ("valve", "open_deg", "close_deg", "open_s", "close_s")
#: The ``events`` block of schedule.json (:func:`events_block`).
EVENTS_KEYS = ("file", "columns", "period_s", "phase_reference", "open_while")
#: The figures ``verify`` compares with, per variant: (key, lo, hi, unit); the consistent
#: variant's absorbed power may be stored as ``plate_power_W`` (older files).
METRICS = {"consistent": (("mean_thrust_N", -1e9, 1e9, "N"),),
           "paper": (("drag_area_m2", 0.0, 1e4, "m^2"), ("crest_mean_F_r_N", -1e9, 1e9, "N"))}
METRICS_OPTIONAL = (("absorbed_power_W", -1e12, 1e12, "W"), ("plate_power_W", -1e12, 1e12, "W"),
                    ("zt_min_m", -1e3, 1e3, "m"), ("zt_max_m", -1e3, 1e3, "m"))
PERIOD_RTOL = 1e-6  #: allowed relative mismatch of period_s and 2 pi / omega_e(U)
PHASE_TOL_DEG = 1e-4
#: Allowed mismatch of the ``timing`` list and schedule.csv, relative to the period: the CSV
#: holds 12 significant digits (an error <= 5e-12 of the period), the JSON full precision.
TIMING_RTOL = 1e-9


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


def events_block(period_s: float) -> dict:
    """schedule.json's ``events``: what events.csv holds and how its times are referenced."""
    return {"file": EVENTS_NAME, "columns": list(PERIODIC_COLUMNS), "period_s": period_s,
            "phase_reference": PHASE_REFERENCE,
            "open_while": "open_s <= t mod period_s < close_s (period_s: the encounter "
                          "period; an interval through theta = 0 is two rows)"}


def write_schedule(out_dir: Path, schedule: PhaseSchedule, data: dict, samples: int = 360
                   ) -> tuple[Path, Path]:
    """Write the pair (and, for an on/off schedule, ``events.csv``); ``data`` is the JSON
    content (must hold the keys of docs/model.md §7).

    Its ``timing`` is written as the open intervals of ``schedule`` itself
    (:func:`ocp.result.timing_dicts`), so the files say the same; ``events`` is
    :func:`events_block`, or null with ``events_reason`` when an opening is fractional."""
    from wave_actuator_ocp.simulation.valves import timing_dicts
    missing = [k for k in TOP_KEYS if k not in data]
    if missing:
        raise ValueError(f"schedule.json content lacks {missing}")
    out_dir.mkdir(parents=True, exist_ok=True)
    period = float(data["period_s"])
    data = {**data, "timing": timing_dicts(schedule, period)}
    events = periodic_events(schedule, period)
    data.pop("events_reason", None)
    if events is None:  # no on/off schedule: no events file (nor a stale one)
        data.update(events=None, events_reason=NOT_ON_OFF)
        (out_dir / EVENTS_NAME).unlink(missing_ok=True)
    else:
        data["events"] = events_block(period)
        (out_dir / EVENTS_NAME).write_text(events_csv_text(events, periodic=True))
    rows = schedule_rows(schedule, period, samples)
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
    header, table, lines = read_csv_table(path, CSV_NAME, COLUMNS)
    idx = [header.index(c) for c in COLUMNS]
    rows = [[require_finite(f"{CSV_NAME} line {n} {COLUMNS[j]}", row[i])
             for j, i in enumerate(idx)] for row, n in zip(table, lines)]
    if not rows:
        raise InputError(CSV_NAME, "at least one data row")
    return np.array(rows, dtype=float), np.array(lines)


def read_solution_csv(path: str | Path) -> dict | None:
    """phase_deg, thrust and zt of a ``solution.csv`` (the collocated prediction drawn beside
    the re-simulation): None if absent or of the paper variant (no such columns); a file that
    is not UTF-8 CSV or holds a value that is not a finite number is refused (InputError
    naming ``solution.csv``, the line and the column)."""
    p = Path(path)
    if not p.is_file():
        return None
    name = p.name
    want = {"phase_deg": "phase_deg", "thrust": "thrust_N", "zt": "zt_m"}
    try:
        header, table, lines = read_csv_table(p, name, tuple(want.values()))
    except InputError as exc:
        if exc.field.startswith(f"{name} column"):
            return None  # the paper variant's solution.csv: nothing to draw
        raise
    if not table:
        return None
    cols = {k: header.index(v) for k, v in want.items()}
    return {k: np.array([require_finite(f"{name} line {n} {want[k]}", row[i])
                         for row, n in zip(table, lines)]) for k, i in cols.items()}


def _hull(rec: object, water: Water) -> Hull:
    """The hull record, read by the hull model its ``kind`` names
    (:func:`models.hull.hull_from_record`: the paper's constants, or a BEM database whose
    hash is the one the schedule was computed with and whose figures are the record's)."""
    return hull_from_record(rec, water)


def _check_hydrodynamics(prm: dict, hull: Hull) -> None:
    """The hydrodynamics keys of ``parameters`` (when given) are the hull record's."""
    for k, want in hydrodynamics_record(hull).items():
        if k in prm and prm[k] != want:
            raise InputError(f"parameters.{k}", f"{want!r} (as the hull record says)", prm[k])


def _boat(data: dict) -> Boat:
    prm = require_object("parameters", data["parameters"], PARAM_KEYS, PARAM_OPTIONAL)
    vals = {k: _num(prm, k, "parameters.") for k in PARAM_KEYS}
    # files written before the hull and water records were kept hold the paper's boat
    base = Boat.paper()
    water = from_mapping(Water, data["water"], "water") if "water" in data else base.water
    hull = _hull(data["hull"], water) if "hull" in data else base.hull
    _check_hydrodynamics(prm, hull)

    def opt(key: str, default: float) -> float:
        return _num({key: prm.get(key, default)}, key, "parameters.")
    res = from_mapping(Resistance, {
        "form_factor": vals["form_factor"],
        "residuary_coefficient": vals["residuary_coefficient"],
        "surge_added_mass_fraction": opt("surge_added_mass_fraction",
                                         base.resistance.surge_added_mass_fraction),
        "min_reynolds": opt("min_reynolds", base.resistance.min_reynolds)}, "parameters")
    beam = require_range("parameters.plate_beam_m", opt("plate_beam_m", base.tank.beam),
                         0.0, 100.0, True, "m")
    r = vals["nozzle_radius_m"]
    tied = prm.get("inlet_tied_to_nozzle")
    if tied is not None:
        require_flag("parameters.inlet_tied_to_nozzle", tied)
    else:
        tied = abs(vals["inlet_area_m2"] - math.pi * r * r) <= 1e-12
    boat = Boat(water=water, hull=hull, resistance=res)
    tank = {"length": vals["plate_area_m2"] / beam, "beam": beam, "stroke": vals["stroke_m"],
            "nozzle_radius": r, "damping": vals["b_t"], "stiffness": vals["c_t"],
            "discharge_coefficient": vals["discharge_coefficient"],
            "inlet_area": None if tied else vals["inlet_area_m2"]}
    # files written before the water-column states hold none of these: quasi-steady tank
    for k, old in QUASI_STEADY.items():
        if k == "tank_water_inertia":
            tank[k] = require_flag(f"parameters.{k}", prm.get(k, old))
        else:
            tank[k] = opt(k, old)
    # files written before the tank header was a parameter had an implicit header of 0 (the
    # water height H_t - z_t): a missing key reads as 0.0, not as today's default, so that an
    # old schedule re-verifies as it was computed
    tank["tank_header_m"] = opt("tank_header_m", 0.0)
    # files written before the closure law was a parameter closed valves at rest
    tank["valve_closure"] = require_text("parameters.valve_closure",
                                         prm.get("valve_closure", "at_rest"), VALVE_CLOSURES)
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


def _sea(ss: object) -> SeaState:
    """The ``sea_state`` block (its phase too: a file with a phase is read with it)."""
    ss = require_object("sea_state", ss, SEA_KEYS, ("phase_rad",))
    vals = [_num(ss, k, "sea_state.") for k in SEA_KEYS]
    phase = _num(ss, "phase_rad", "sea_state.") if "phase_rad" in ss else 0.0
    try:
        return SeaState(*vals, phase_rad=phase)
    except InputError as exc:
        key = {"height": "height_m", "frequency": "frequency_hz", "heading": "heading_deg",
               "phase": "phase_rad"}.get(exc.field, exc.field)
        raise InputError(f"sea_state.{key}", exc.allowed, exc.value) from None


def _metrics(m: object, model: str) -> dict:
    """The ``metrics`` block: an object holding, as numbers in range, the figures ``verify``
    compares with for ``model`` (:data:`METRICS`, :data:`METRICS_OPTIONAL` where given);
    its other figures are the record's and are not read."""
    m = require_object("metrics", m, closed=False)
    for k, lo, hi, unit in METRICS[model]:
        if k not in m:
            raise InputError(f"metrics.{k}", f"given (a number in [{lo:g}, {hi:g}] {unit}: "
                             f"the {model} variant is verified against it)")
        require_number(f"metrics.{k}", m[k], lo, hi, k == "drag_area_m2", unit)
    for k, lo, hi, unit in METRICS_OPTIONAL:
        if k in m:
            require_number(f"metrics.{k}", m[k], lo, hi, unit=unit)
    if model == "consistent" and "absorbed_power_W" not in m and "plate_power_W" not in m:
        raise InputError("metrics.absorbed_power_W", "given (a number, W: the consistent "
                         "variant is verified against it)")
    return m


def _record_blocks(data: dict) -> None:
    """The reported blocks (``solver``, ``units``, ...): of the types the writer gives."""
    sv = require_object("solver", data["solver"], SOLVER_KEYS, closed=False)
    require_text("solver.status", sv["status"])
    check_int("solver.iterations", sv["iterations"], 0, 10**9)
    for k in ("solve_time_s", "max_constraint_violation"):
        require_json_number(f"solver.{k}", sv[k])
    for k in ("units", "objective_value", "baseline", "optimized"):
        if k in data:
            require_object(k, data[k], closed=False)
    for k in ("status", "note"):
        if k in data:
            require_text(k, data[k])
    if "periodic_speed_m_s" in data:
        require_json_number("periodic_speed_m_s", data["periodic_speed_m_s"])


def _content(data: dict) -> tuple[str, SeaState, Boat, float, float, float]:
    """Validated (model, sea, boat, speed, encounter speed, period) of schedule.json's content;
    fields are named inside the JSON (``read_schedule`` adds the file's name)."""
    from .objectives import objectives_for
    require_object("", data, TOP_KEYS, TOP_OPTIONAL)
    model = require_text("model", data["model"], ("consistent", "paper"))
    require_text("objective", data.get("objective", "speed"), objectives_for(model))
    _metrics(data["metrics"], model)
    _record_blocks(data)
    sea = _sea(data["sea_state"])
    boat = _boat(data)
    speed = _num(data, "cruise_speed_m_s", "")
    enc = _num({"encounter_speed_m_s": data.get("encounter_speed_m_s", speed)},
               "encounter_speed_m_s", "")
    if "initial_speed_m_s" in data:
        check_speed("initial_speed_m_s", _num(data, "initial_speed_m_s", ""))
    period = _num(data, "period_s", "")
    expected = sea.encounter_period(enc)
    if not abs(period - expected) <= PERIOD_RTOL * expected:
        raise InputError("period_s", f"the encounter period {expected:.9g} s of the sea state "
                         f"at {enc:.6g} m/s", period)
    timing = data["timing"]
    if not isinstance(timing, list):
        raise InputError("timing", "a list of open intervals", timing)
    for i, t in enumerate(timing):
        w = f"timing[{i}]"
        require_object(w, t, TIMING_KEYS)
        require_text(f"{w}.valve", t["valve"], ("outlet", "inlet"))
        for k in TIMING_KEYS[1:]:
            require_number(f"{w}.{k}", t[k], -1e12, 1e12)
    _events_record(data, period)
    return model, sea, boat, speed, enc, period


def _events_record(data: dict, period: float) -> None:
    """The ``events`` block (absent in files written before it: nothing to check), null with
    a text ``events_reason``, or :func:`events_block`'s object for this period."""
    if "events_reason" in data:
        require_text("events_reason", data["events_reason"])
    ev = data.get("events")
    if ev is None:
        return
    ev = require_object("events", ev, EVENTS_KEYS)
    require_text("events.file", ev["file"], (EVENTS_NAME,))
    if ev["columns"] != list(PERIODIC_COLUMNS):
        raise InputError("events.columns", str(list(PERIODIC_COLUMNS)), ev["columns"])
    for k in ("phase_reference", "open_while"):
        require_text(f"events.{k}", ev[k])
    p = require_number("events.period_s", ev["period_s"], 0.0, 1e12, True, "s")
    if not abs(p - period) <= PERIOD_RTOL * period:
        raise InputError("events.period_s", f"period_s = {period:.9g} s", p)


def _check_events(d: Path, data: dict, sched: PhaseSchedule, period: float) -> None:
    """events.csv, when there or named by schedule.json, holds the open intervals of
    schedule.csv (to :data:`simulation.events.RTOL` of the period), else InputError naming
    both files."""
    pe = d / EVENTS_NAME
    named = isinstance(data.get("events"), dict)
    if not pe.is_file():
        if named:
            raise InputError(str(pe), f"an existing file ({JSON_NAME} events names it)")
        return
    if "events" in data and not named:
        raise InputError(EVENTS_NAME, f"absent ({JSON_NAME} says events: null, "
                         f"{data.get('events_reason', 'no on/off schedule')})", str(pe))
    want = periodic_events(sched, period)
    if want is None:
        raise InputError(EVENTS_NAME, f"absent ({CSV_NAME} has fractional openings: "
                         f"{NOT_ON_OFF})", str(pe))
    got = periodic_events(read_events_csv(pe, period), period)
    compare_events(got, want, period, EVENTS_NAME, f"{CSV_NAME} and {JSON_NAME} timing")


def _check_timing(timing: list[dict], sched: PhaseSchedule, period: float) -> None:
    """schedule.json's ``timing`` is the open intervals of schedule.csv (to
    :data:`TIMING_RTOL` of the period), else InputError naming both files."""
    from wave_actuator_ocp.simulation.valves import timing_dicts
    want = timing_dicts(sched, period)
    if [t["valve"] for t in timing] != [t["valve"] for t in want]:
        shown = ", ".join(f"{t['valve']} {t['open_deg']:.6g}-{t['close_deg']:.6g} deg"
                          for t in want) or "none"
        raise InputError(f"{JSON_NAME} timing", f"the open intervals of {CSV_NAME} ({shown})",
                         ", ".join(f"{t['valve']} {t['open_deg']:.6g}-{t['close_deg']:.6g} deg"
                                   for t in timing) or "none")
    for i, (got, ref) in enumerate(zip(timing, want)):
        for k in TIMING_KEYS[1:]:
            deg = k.endswith("_deg")
            tol = TIMING_RTOL * (360.0 if deg else period)
            if not abs(float(got[k]) - ref[k]) <= tol:
                what = "opens" if k.startswith("open") else "closes"
                raise InputError(f"{JSON_NAME} timing[{i}].{k}",
                                 f"{ref[k]:.9g} {'deg' if deg else 's'}, where the "
                                 f"{ref['valve']} {what} in {CSV_NAME} (to {tol:.1e})", got[k])


def read_schedule(out_dir: str | Path) -> SchedulePair:
    """Read and validate the pair in ``out_dir`` (see the module text)."""
    d = Path(out_dir)
    pc, pj = d / CSV_NAME, d / JSON_NAME
    for p in (pc, pj):
        if not p.is_file():
            raise InputError(str(p), "an existing file (run `wave-ocp optimize --out DIR`)")
    data = read_json(pj, JSON_NAME)
    try:
        model, sea, boat, speed, enc, period = _content(data)
    except InputError as exc:
        raise InputError(f"{JSON_NAME} {exc.field}", exc.allowed, exc.value) from None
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
    _check_timing(data["timing"], sched, period)
    _check_events(d, data, sched, period)
    return SchedulePair(model, sea, boat, speed, enc, period, sched, rows, data)


def read_events(path: str | Path) -> SchedulePair:
    """An ``events.csv`` with its ``schedule.json`` beside it: the pair whose schedule is the
    one the events run (the JSON validated as by :func:`read_schedule`; ``schedule.csv`` is
    not read, so an edited events file is simulated as it is)."""
    pe = Path(path)
    pj = pe.parent / JSON_NAME
    for p in (pe, pj):
        if not p.is_file():
            raise InputError(str(p), f"an existing file ({EVENTS_NAME} with its {JSON_NAME} "
                             "beside it, as `wave-ocp optimize` writes them)")
    data = read_json(pj, JSON_NAME)
    try:
        model, sea, boat, speed, enc, period = _content(data)
    except InputError as exc:
        raise InputError(f"{JSON_NAME} {exc.field}", exc.allowed, exc.value) from None
    sched = read_events_csv(pe, period)
    return SchedulePair(model, sea, boat, speed, enc, period, sched,
                        schedule_rows(sched, period, 360), data)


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
        "hull": boat.hull.record(), "water": asdict(boat.water),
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
                     "cruise_speed_m_s": result.baseline_speed_m_s}
        | ({"c_t_N_per_m": result.metrics["paper_rule_c_t_N_per_m"]}
           if "paper_rule_c_t_N_per_m" in result.metrics else {}),
        "solver": {k: result.solver[k] for k in ("status", "iterations", "solve_time_s",
                                                 "max_constraint_violation")}
        | {"success": result.success, "stages": result.solver.get("stages", []),
           "build_time_s": result.build_time_s, "scheme": result.config.scheme,
           "degree": result.config.degree, "intervals": result.config.intervals}
        | ({"ipopt_options": dict(result.config.solver_options)}
           if result.config.solver_options else {})
        | ({"starts": result.solver["starts"], "start_kept": result.solver.get("start_kept")}
           if "starts" in result.solver else {}),
        "optimized": {"c_t": True, "nozzle_radius": bool(result.config.optimize_nozzle
                                                         and result.variant == "consistent"),
                      "c_t_bounds": list(result.config.c_t_bounds),
                      "nozzle_bounds_m": list(result.config.nozzle_bounds)},
    }
    if samples_note:
        d["note"] = samples_note
    return d
