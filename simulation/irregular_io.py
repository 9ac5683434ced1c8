"""Files of an irregular-sea result: ``sea.csv`` (the realisation's components), the summary,
the convergence of the mean speed with the record length (data and plot).

``sea.csv`` columns: ``frequency_hz, amplitude_m, phase_rad, direction_deg``, one row per
component, full float precision; the elevation at the boat travelling x along its course is
zeta(t, x) = sum a sin(2 pi f t - k x cos(direction) + phase), k = (2 pi f)^2 / g, g = 9.81 m/s^2,
direction 180 deg = head seas (:mod:`models.waves`).

Every file read back (``sea.csv``, ``summary.json``, a time-series ``schedule.csv`` /
``schedule.json``, ``policy.json``) goes through the guarded reader of
:mod:`wave_actuator_ocp.jsonio` and is validated field by field: a missing or unknown key, a
value of the wrong type or outside its range is one :class:`InputError` naming the file and the
field. The settings a re-simulation is run with are bounded by the CLI's own limits
(:data:`MAX_DURATION_S`, :data:`MAX_START_UP_S`, :data:`DT_RANGE_S`, :data:`MAX_STEPS`), so no
file can ask for an unbounded allocation.

Either simulator's result is written the same way: the fixed-step one's
(:class:`simulation.irregular.IrregularResult`) and the whole tank's event-driven one
(:class:`simulation.irregular_tank.IrregularTankResult`). For the latter, summary.json's
``initial_speed_m_s`` is the run's start speed (as the fixed-step simulator's: the speed a
re-simulation starts from), the speed at the record's start is ``record_start_speed_m_s``, and
the convergence of the mean speed is that of its samples over the record
(:func:`speed_record`). ``tank_parameters`` (every :class:`models.parameters.Tank` field) is the
tank the record was run with.
"""
from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from wave_actuator_ocp.jsonio import key_of, read_csv_table, read_json, require_flag, \
    require_json_number, require_object, require_text
from wave_actuator_ocp.models.errors import InputError, require_number, require_range
from wave_actuator_ocp.models.waves import FREQUENCY_RANGE, HEIGHT_RANGE, MAX_DURATION_S, \
    IrregularWave, WaveComponents, check_speed

from .irregular import RESOLVED_RECORD_KEYS, IrregularResult, TimeSchedule, mean_and_stderr

SEA_COLUMNS = ("frequency_hz", "amplitude_m", "phase_rad", "direction_deg")
TIME_COLUMNS = ("time_s", "outlet_open", "inlet_open")
MAX_START_UP_S = 3600.0  #: longest ramp or pilot read back, s (``--ramp``/``--pilot``'s limit)
DT_RANGE_S = (1e-4, 0.05)  #: step of a re-simulation, s (the simulator's default is <= 0.05 s)
#: Most steps (ramp + pilot + record) / dt of a re-simulation: its records hold some 30
#: 8-byte floats a step, so at most about 2.4 GB.
MAX_STEPS = 10**7
MAX_SEA_COMPONENTS = 20000  #: most rows of a sea.csv (the spectra's own limit)
#: Keys of a causal law's record (policy.json, --policy-file) beside ``policy``.
POLICY_FILE_KEYS = ("parameters", "sea_state", "mean_speed_m_s", "mean_speed_stderr_m_s",
                    "mean_speed_volume_balanced_m_s", "cruise_speed_m_s",
                    "cruise_speed_stderr_m_s", "realisation_speeds_m_s",
                    "default_parameters_speed_m_s", "tuning", "c_t_N_per_m",
                    "realised_events", "realised_events_reason", *RESOLVED_RECORD_KEYS)
#: The settings of a re-simulation in summary.json / a time-series schedule.json.
RUN_KEYS = ("initial_speed_m_s", "ramp_s", "pilot_s", "dt_s")
#: summary.json (:func:`simulation.irregular.simulate_irregular`'s summary + convergence):
#: the keys ``verify`` reads, then the reported ones (numbers or null, objects, a list).
SUMMARY_KEYS = ("model", "sea", "policy", "hydrodynamics", "hold_speed", "duration_s",
                "mean_speed_m_s", *RUN_KEYS)
SUMMARY_NUMBERS = ("pilot_inertia_divisor", "pilot_plate_gain", "record_start_s",
                   "record_start_speed_m_s", "distance_m", "events_per_s", "segments",
                   "transfer_refreshes", "forcing_evaluations", "seed",
                   "zt_record_start_m", "zt_record_end_m", "stored_volume_change_m3",
                   "stored_volume_thrust_N", "mean_speed_volume_balanced_m_s", "steps",
                   "mean_speed_stderr_m_s", "speed_autocorrelation_time_s", "speed_std_m_s",
                   "final_speed_m_s", "absorbed_power_W", "capture_width_m",
                   "capture_width_ratio", "characteristic_width_m", "valve_switches",
                   "chunk_passes_mean", "chunks_not_converged", "wall_time_s",
                   "energy_fraction_cut", "resolved_speed_max_m_s")
SUMMARY_OBJECTS = ("sea_state", "means", "energy_audit", "convergence", "resolved_range",
                   "events", "tank_parameters")
#: The ``model`` of a summary.json: the fixed-step simulator's, the whole tank's.
SUMMARY_MODELS = ("consistent", "consistent (water columns, irregular sea)")
#: A time-series schedule.json (:func:`wave_ocp.horizon_cli.optimize_horizon`).
SERIES_KEYS = ("kind", "hydrodynamics", "cruise_speed_m_s", "stored_volume_change_m3",
               "record_s", *RUN_KEYS)
SERIES_OPTIONAL = ("model", "sea_state", "cruise_speed_stderr_m_s", "status", "start_policy",
                   "duration_s", "degree", "solver", "events", "events_reason", "tank",
                   "tank_parameters", *RESOLVED_RECORD_KEYS)
#: The ``events`` block of a time-series schedule.json (:func:`series_events_record`).
SERIES_EVENTS_KEYS = ("file", "columns", "end_s", "open_while")


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically, with the umask's mode (the toolkit's one atomic
    writer, :func:`wave_actuator_ocp.result_dir.atomic_write`)."""
    from wave_actuator_ocp.result_dir import atomic_write
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, text)


def sea_csv_text(comps: WaveComponents) -> str:
    """The components as ``sea.csv`` text (repr precision: the sea rebuilds exactly)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SEA_COLUMNS)
    for row in zip(comps.frequency_hz, comps.amplitude_m, comps.phase_rad, comps.direction_deg):
        w.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


def _csv_columns(path: Path, name: str, columns: tuple[str, ...]
                 ) -> tuple[dict[str, list[str]], list[int]]:
    """{column: cells} and the file line of each row of a CSV file read back (guarded)."""
    header, rows, lines = read_csv_table(path, name, columns)
    if not rows:
        raise InputError(name, "at least one data row", str(path))
    return {c: [r[header.index(c)] for r in rows] for c in columns}, lines


def read_sea_csv(path: str | Path) -> IrregularWave:
    """The :class:`IrregularWave` of a ``sea.csv``; every number validated (line and column
    named): f in the wave range, 0 <= a <= 30 m, a finite phase, |direction| <= 360 deg, at
    most :data:`MAX_SEA_COMPONENTS` rows."""
    path = Path(path)
    name = path.name
    cols, lines = _csv_columns(path, name, SEA_COLUMNS)
    if len(lines) > MAX_SEA_COMPONENTS:
        raise InputError(name, f"at most {MAX_SEA_COMPONENTS} components (rows)", len(lines))
    ranges = {"frequency_hz": (*FREQUENCY_RANGE, "Hz"), "amplitude_m": (0.0, HEIGHT_RANGE[1], "m"),
              "phase_rad": (-1e6, 1e6, "rad"), "direction_deg": (-360.0, 360.0, "deg")}
    vals = {c: [require_range(f"{name} line {n} {c}", v, *ranges[c][:2], unit=ranges[c][2])
                for v, n in zip(cols[c], lines)] for c in SEA_COLUMNS}
    try:
        return IrregularWave(vals["amplitude_m"], vals["frequency_hz"], vals["phase_rad"],
                             vals["direction_deg"])
    except InputError as exc:
        raise InputError(f"{name} {exc.field}", exc.allowed, exc.value) from None


def speed_record(res) -> tuple[np.ndarray, float]:
    """(speeds over the record, m/s; their spacing, s) of either simulator's result: the
    fixed-step one's every step, the whole tank's samples from ``summary['record_start_s']``
    on (their mean differs from the exact mean speed, distance / duration, by the sampling's
    quadrature error only)."""
    if isinstance(res, IrregularResult):
        return res.speed_window, float(res.dt)
    t0 = float(res.summary.get("record_start_s", 0.0))
    keep = res.t >= t0 - 1e-9 * max(1.0, abs(t0))
    t = res.t[keep]
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    return np.asarray(res.outputs["speed"])[keep], dt


def convergence(res, points: int = 40) -> dict[str, list[float]]:
    """Running mean speed and its standard error against the record length (s), of either
    simulator's result (:func:`speed_record`)."""
    u, dt = speed_record(res)
    n = u.size
    lengths = np.unique(np.geomspace(max(16, n // 200), n, points).astype(int))
    mean, se = [], []
    for m in lengths:
        mu, s, _ = mean_and_stderr(u[:m])
        mean.append(mu)
        se.append(s)
    return {"record_length_s": [float(m * dt) for m in lengths], "mean_speed_m_s": mean,
            "stderr_m_s": se}


def plot_mean_convergence(res, ax=None):
    """Running mean speed with a +-2 standard error band against the record length; returns
    the Axes (drawn into ``ax`` if given)."""
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(7, 4))
    c = convergence(res)
    x = np.array(c["record_length_s"])
    m, s = np.array(c["mean_speed_m_s"]), np.array(c["stderr_m_s"])
    ax.fill_between(x, m - 2 * s, m + 2 * s, alpha=0.25, color="tab:blue", label="± 2 s.e.")
    ax.plot(x, m, color="tab:blue", label="running mean speed")
    ax.axhline(res.summary["mean_speed_m_s"], color="k", lw=0.8, ls="--",
               label="mean over the record")
    ax.set_xscale("log")
    ax.set_xlabel("record length after ramp and pilot (s)")
    ax.set_ylabel("mean speed (m/s)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    return ax


def _plain(o):
    """Nested JSON values with numpy scalars/arrays as Python ones and NaN/inf as None."""
    if isinstance(o, dict):
        return {str(k): _plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_plain(v) for v in o]
    if isinstance(o, np.ndarray):
        return _plain(o.tolist())
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def write_json(path: Path, data: dict) -> None:
    """Atomic JSON (NaN written as null)."""
    write_text_atomic(path, json.dumps(_plain(data), indent=2, allow_nan=False))


def summary_record(res, tank=None) -> dict:
    """summary.json of either simulator's result (module text): its summary, the convergence
    data and, with ``tank`` (:class:`models.parameters.Tank`), ``tank_parameters``."""
    from dataclasses import asdict
    summary = dict(res.summary)
    if not isinstance(res, IrregularResult):  # the whole tank's (event-driven) result
        summary.setdefault("sea", "irregular")
        summary["record_start_speed_m_s"] = summary.get("initial_speed_m_s")
        summary["initial_speed_m_s"] = float(res.outputs["speed"][0])  # the state at t = 0
    if tank is not None:
        summary["tank_parameters"] = asdict(tank)
    summary["convergence"] = convergence(res)
    return summary


def write_irregular_outputs(res, comps: WaveComponents, out: Path, plot: bool = True,
                            tank=None) -> list[Path]:
    """sea.csv, summary.json (:func:`summary_record`, with the convergence data and
    ``tank``'s parameters), timeseries.csv, convergence.png, of either simulator's result."""
    out = Path(out)
    files = [out / "sea.csv", out / "summary.json", out / "timeseries.csv"]
    write_text_atomic(files[0], sea_csv_text(comps))
    write_json(files[1], summary_record(res, tank))
    names = [("zeta_m", "zeta"), ("z_m", "z"), ("zt_m", "zt"), ("Fw_N", "Fw"), ("p_Pa", "p"),
             ("Q_out_m3_s", "Q_out"), ("Q_in_m3_s", "Q_in"), ("thrust_N", "thrust"),
             ("resistance_N", "resistance"), ("speed_m_s", "speed"), ("x_m", "x"),
             ("outlet_open", "u_out"), ("inlet_open", "u_in")]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["time_s"] + [h for h, _ in names])
    data = np.column_stack([res.t] + [res.outputs[n] for _, n in names])
    for row in data:
        w.writerow([f"{v:.9g}" for v in row])
    write_text_atomic(files[2], buf.getvalue())
    if plot:
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4))
        plot_mean_convergence(res, ax)
        fig.tight_layout()
        fig.savefig(out / "convergence.png", dpi=110)
        plt.close(fig)
        files.append(out / "convergence.png")
    return files


def read_time_schedule(path: str | Path) -> TimeSchedule:
    """A time-series ``schedule.csv`` (``time_s, phase_deg`` empty, ``outlet_open,
    inlet_open``) as a :class:`TimeSchedule`; a directory means its schedule.csv. Every value
    is validated (line and column named): times from 0, strictly increasing, at most
    :data:`MAX_DURATION_S` + 2 :data:`MAX_START_UP_S`; openings in [0, 1]."""
    path = Path(path)
    if path.is_dir():
        path = path / "schedule.csv"
    name = path.name
    cols, lines = _csv_columns(path, name, TIME_COLUMNS)
    t_max = MAX_DURATION_S + 2.0 * MAX_START_UP_S
    lim = {"time_s": (0.0, t_max), "outlet_open": (0.0, 1.0), "inlet_open": (0.0, 1.0)}
    t, o, i = (np.array([require_range(f"{name} line {n} {c}", v, *lim[c])
                         for v, n in zip(cols[c], lines)]) for c in TIME_COLUMNS)
    if t[0] != 0.0:
        raise InputError(f"{name} line {lines[0]} time_s", "0 (the series starts at t = 0)",
                         t[0])
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        raise InputError(f"{name} line {lines[bad[0] + 1]} time_s", "strictly increasing",
                         t[bad[0] + 1])
    return TimeSchedule(t, o, i)


def time_schedule_of_events(events, end_s: float | None = None) -> TimeSchedule:
    """The 0/1 :class:`TimeSchedule` that opens each valve over its ``events``
    (:class:`simulation.events.Event`, times on the realisation's clock, s): rows at 0 and at
    every open/close instant (before ``end_s`` when given), each valve open while
    ``open_s <= t < close_s``."""
    cuts = [0.0] + [x for e in events for x in (e.open_s, e.close_s)]
    t = np.unique(np.array(cuts, dtype=float))
    if end_s is not None:
        t = t[(t < end_s) | (t == 0.0)]

    def opening(valve: str) -> np.ndarray:
        mine = [(e.open_s, e.close_s) for e in events if e.valve == valve]
        return np.array([float(any(a <= x < b for a, b in mine)) for x in t])
    return TimeSchedule(t, opening("outlet"), opening("inlet"))


def read_time_events(path: str | Path) -> TimeSchedule:
    """A time-series ``events.csv`` (``valve,open_s,close_s`` on the realisation's clock,
    :mod:`simulation.events`; validated by its guarded reader, times at most
    :data:`MAX_DURATION_S` + 2 :data:`MAX_START_UP_S`) as the :class:`TimeSchedule` it runs."""
    from .events import read_events_table
    rows = read_events_table(path, False, MAX_DURATION_S + 2.0 * MAX_START_UP_S)
    return time_schedule_of_events([e for e, _ in rows])


def read_any_time_schedule(path: str | Path) -> TimeSchedule:
    """A time-series ``schedule.csv`` (:func:`read_time_schedule`; a directory means its
    schedule.csv) or ``events.csv`` (:func:`read_time_events`), by the file's name."""
    from .events import EVENTS_NAME
    p = Path(path)
    if p.name == EVENTS_NAME and not p.is_dir():
        return read_time_events(p)
    return read_time_schedule(p)


# ---------------------------------------------------------------------- JSON records
def _in_file(name: str, fn, *args):
    """``fn(*args)`` with the fields of its InputError prefixed by the file's ``name``."""
    try:
        return fn(*args)
    except InputError as exc:
        if exc.field == name or exc.field.startswith(f"{name} "):
            raise
        raise InputError(f"{name} {exc.field}", exc.allowed, exc.value) from None


def hull_of_record(rec: object, where: str = "hydrodynamics"):
    """The hull a result's ``hydrodynamics`` record names (:func:`models.hull.
    hydrodynamics_record`), read by the hull model its ``hydrodynamics`` names
    (:func:`models.hull.hull_from_hydrodynamics`): the paper's constants, or a BEM database
    whose hash is the recorded one."""
    from wave_actuator_ocp.models.hull import hull_from_hydrodynamics
    return hull_from_hydrodynamics(rec, where)


def policy_of_record(rec: object, where: str = "", closed: bool = False):
    """The :class:`simulation.laws.Policy` of a record ``{"policy": name, "parameters":
    {...}}``: a known law and JSON numbers within its parameters' ranges."""
    from .laws import LAWS, Policy
    rec = require_object(where, rec, ("policy",), POLICY_FILE_KEYS,
                         closed=closed)
    name = require_text(key_of(where, "policy"), rec["policy"], tuple(LAWS))
    params = rec.get("parameters", {})
    pw = key_of(where, "parameters")
    require_object(pw, params, closed=False)
    for k, v in params.items():
        require_json_number(f"{pw}.{k}", v)
    try:
        return Policy.make(name, params)
    except InputError as exc:
        key = exc.field.removeprefix("policy parameter ")
        raise InputError(f"{pw}.{key}", exc.allowed, exc.value) from None


def read_policy_file(path: str | Path):
    """A causal law from its record (``policy.json`` or a ``--policy-file``): ``policy`` and
    ``parameters`` as :func:`policy_of_record`, beside them only the keys the toolkit writes
    (:data:`POLICY_FILE_KEYS`)."""
    path = Path(path)
    if path.is_dir():
        path = path / "policy.json"
    name = path.name
    data = read_json(path, name)
    return _in_file(name, policy_of_record, data, "", True)


def policy_file_c_t(path: str | Path) -> float | None:
    """The spring ``c_t_N_per_m`` (N/m) a causal law's record names (the one it was tuned or
    run with), None when it names none; read and validated as :func:`read_policy_file`, the
    value a finite number in the tank's range [0, 1e9] N/m."""
    path = Path(path)
    if path.is_dir():
        path = path / "policy.json"
    data = read_json(path, path.name)
    _in_file(path.name, policy_of_record, data, "", True)
    if data.get("c_t_N_per_m") is None:
        return None
    return require_number(f"{path.name} c_t_N_per_m", data["c_t_N_per_m"], 0.0, 1e9,
                          unit="N/m")


def tank_of_record(rec: object, where: str = "tank_parameters"):
    """The :class:`models.parameters.Tank` of a ``tank_parameters`` record (every field;
    an unknown, missing or bad value is one InputError naming ``where.key``)."""
    from dataclasses import fields

    from wave_actuator_ocp.models.errors import from_mapping
    from wave_actuator_ocp.models.parameters import Tank
    require_object(where, rec, tuple(f.name for f in fields(Tank)))
    return from_mapping(Tank, rec, where)


def _run_settings(d: dict, duration_key: str) -> dict:
    """The re-simulation settings of a record: speed, duration, ramp, pilot, step (bounded:
    :data:`MAX_DURATION_S`, :data:`MAX_START_UP_S`, :data:`DT_RANGE_S`, :data:`MAX_STEPS`)."""
    out = {"speed": check_speed("initial_speed_m_s", _number(d, "initial_speed_m_s")),
           "duration": require_range(duration_key, _number(d, duration_key), 0.0,
                                     MAX_DURATION_S, True, "s"),
           "ramp_s": require_range("ramp_s", _number(d, "ramp_s"), 0.0, MAX_START_UP_S,
                                   unit="s"),
           "pilot_s": require_range("pilot_s", _number(d, "pilot_s"), 0.0, MAX_START_UP_S,
                                    unit="s"),
           "dt": require_range("dt_s", _number(d, "dt_s"), *DT_RANGE_S, unit="s")}
    steps = (out["ramp_s"] + out["pilot_s"] + out["duration"]) / out["dt"]
    if steps > MAX_STEPS:
        raise InputError("dt_s", f"a step that makes at most {MAX_STEPS:.0e} steps of "
                         f"ramp + pilot + {duration_key}", out["dt"])
    return out


def _number(d: dict, key: str, lo: float = -1e12, hi: float = 1e12) -> float:
    return require_number(key, d[key], lo, hi)


def _summary(data: dict) -> tuple[dict, object, object]:
    d = require_object("", data, SUMMARY_KEYS, SUMMARY_NUMBERS + SUMMARY_OBJECTS
                       + ("zt_range_m", "left_resolved_range", "tank"))
    if "tank" in d:
        require_text("tank", d["tank"])
    if "left_resolved_range" in d:
        require_flag("left_resolved_range", d["left_resolved_range"])
    require_text("model", d["model"], SUMMARY_MODELS)
    require_text("sea", d["sea"], ("irregular",))
    run = _run_settings(d, "duration_s")
    run["hold_speed"] = require_flag("hold_speed", d["hold_speed"])
    _number(d, "mean_speed_m_s", -100.0, 100.0)
    for k in SUMMARY_NUMBERS:
        if k in d and d[k] is not None:
            require_json_number(k, d[k])
    for k in SUMMARY_OBJECTS:
        if k in d:
            require_object(k, d[k], closed=False)
    if "zt_range_m" in d and not isinstance(d["zt_range_m"], list):
        raise InputError("zt_range_m", "a list [min, max]", d["zt_range_m"])
    return run, hull_of_record(d["hydrodynamics"]), policy_of_record(d["policy"], "policy")


def read_summary(path: str | Path) -> tuple[dict, dict, object, object]:
    """(data, re-simulation settings, hull, policy) of a causal law's ``summary.json``,
    validated (see the module text)."""
    path = Path(path)
    data = read_json(path, path.name)
    run, hull, pol = _in_file(path.name, _summary, data)
    return data, run, hull, pol


def _series(data: dict) -> tuple[dict, object, object]:
    d = require_object("", data, SERIES_KEYS, SERIES_OPTIONAL)
    kind = require_text("kind", d["kind"])
    if not kind.startswith("non-causal"):
        raise InputError("kind", "non-causal time series over the realisation", kind)
    if "model" in d:
        require_text("model", d["model"], ("consistent",))
    run = _run_settings(d, "record_s")
    _number(d, "cruise_speed_m_s", -100.0, 100.0)
    _number(d, "stored_volume_change_m3")
    for k in ("cruise_speed_stderr_m_s", "duration_s", "energy_fraction_cut",
              "resolved_speed_max_m_s"):
        if k in d and d[k] is not None:
            require_json_number(k, d[k])
    if "left_resolved_range" in d:
        require_flag("left_resolved_range", d["left_resolved_range"])
    for k in ("sea_state", "solver"):
        if k in d:
            require_object(k, d[k], closed=False)
    if "status" in d:
        require_text("status", d["status"])
    for k in ("events_reason", "tank"):
        if k in d:
            require_text(k, d[k])
    if d.get("events") is not None:
        ev = require_object("events", d["events"], SERIES_EVENTS_KEYS)
        require_text("events.file", ev["file"], ("events.csv",))
        require_text("events.open_while", ev["open_while"])
        _number(ev, "end_s", 0.0, MAX_DURATION_S + 2.0 * MAX_START_UP_S)
    if "degree" in d:
        from wave_actuator_ocp.models.errors import check_int
        check_int("degree", d["degree"], 1, 9)
    start = None
    if d.get("start_policy"):
        start = policy_of_record(d["start_policy"], "start_policy")
    return run, hull_of_record(d["hydrodynamics"]), start


def read_series_record(path: str | Path) -> tuple[dict, dict, object, object]:
    """(data, re-simulation settings, hull, start law or None) of a non-causal time-series
    ``schedule.json``, validated (see the module text)."""
    path = Path(path)
    data = read_json(path, path.name)
    run, hull, start = _in_file(path.name, _series, data)
    return data, run, hull, start


def series_events_record(schedule: TimeSchedule, end_s: float) -> tuple[str | None, dict]:
    """(events.csv text or None, the keys of schedule.json that say so) of a time-series
    schedule run until ``end_s`` (s): an on/off series gets the file and an ``events`` block,
    one with fractional (relaxed) openings ``"events": null`` and ``events_reason``
    (:data:`simulation.events.NOT_ON_OFF`)."""
    from .events import EVENTS_NAME, NOT_ON_OFF, TIME_COLUMNS, events_csv_text, series_events
    ev = series_events(schedule.time_s, schedule.outlet, schedule.inlet, end_s)
    if ev is None:
        return None, {"events": None, "events_reason": NOT_ON_OFF}
    return events_csv_text(ev, periodic=False), {"events": {
        "file": EVENTS_NAME, "columns": list(TIME_COLUMNS), "end_s": float(end_s),
        "open_while": "open_s <= t < close_s, t on the realisation's clock (ramp and pilot "
                      "included), s"}}


def realised_schedule_files(res) -> tuple[dict[str, str], dict]:
    """({file name: text}, policy.json keys) of the openings a causal law commanded in a
    whole-tank record (``res.schedule``, :class:`simulation.irregular_tank.
    IrregularTankResult`): ``schedule.csv`` (a time series) always, ``events.csv`` when every
    opening is 0 or 1 (:func:`series_events_record`, until the record's end), and
    ``realised_events`` (its block, or null with ``realised_events_reason``). Nothing for a
    result without a realised schedule."""
    sched = getattr(res, "schedule", None)
    if sched is None:
        return {}, {}
    end_s = float(res.summary["record_start_s"]) + float(res.summary["duration_s"])
    text, keys = series_events_record(sched, end_s)
    files = {"schedule.csv": time_schedule_csv_text(sched)}
    if text is not None:
        files["events.csv"] = text
    return files, {"realised_events": keys["events"],
                   **({"realised_events_reason": keys["events_reason"]}
                      if "events_reason" in keys else {})}


def check_series_events(d: Path, data: dict, schedule: TimeSchedule) -> None:
    """A time-series directory's events.csv, when there or named by schedule.json, holds the
    on/off intervals of its schedule.csv (to :data:`simulation.events.RTOL` of the run), else
    InputError naming both files."""
    from .events import EVENTS_NAME, compare_events, read_events_table, series_events
    pe = Path(d) / EVENTS_NAME
    block = data.get("events")
    if not pe.is_file():
        if isinstance(block, dict):
            raise InputError(str(pe), "an existing file (schedule.json events names it)")
        return
    if block is None:
        raise InputError(EVENTS_NAME, "absent (schedule.json says events: null, "
                         f"{data.get('events_reason', 'no on/off schedule')})", str(pe))
    end = float(block["end_s"])
    want = series_events(schedule.time_s, schedule.outlet, schedule.inlet, end)
    if want is None:
        raise InputError(EVENTS_NAME, "absent (schedule.csv has fractional openings)", str(pe))
    got = [e for e, _ in read_events_table(pe, False, end)]
    compare_events(got, want, end, EVENTS_NAME, "schedule.csv")


def time_schedule_csv_text(schedule: TimeSchedule) -> str:
    """``time_s,phase_deg,outlet_open,inlet_open`` rows, ``phase_deg`` empty (a time series)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["time_s", "phase_deg", "outlet_open", "inlet_open"])
    for t, o, i in zip(schedule.time_s, schedule.outlet, schedule.inlet):
        w.writerow([repr(float(t)), "", repr(float(o)), repr(float(i))])
    return buf.getvalue()
