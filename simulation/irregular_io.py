"""Files of an irregular-sea result: ``sea.csv`` (the realisation's components), the summary,
the convergence of the mean speed with the record length (data and plot).

``sea.csv`` columns: ``frequency_hz, amplitude_m, phase_rad, direction_deg``, one row per
component, full float precision; the elevation at the boat travelling x along its course is
zeta(t, x) = sum a sin(2 pi f t - k x cos(direction) + phase), k = (2 pi f)^2 / g, g = 9.81 m/s^2,
direction 180 deg = head seas (:mod:`models.waves`).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.waves import IrregularWave, WaveComponents

from .irregular import IrregularResult, TimeSchedule, mean_and_stderr

SEA_COLUMNS = ("frequency_hz", "amplitude_m", "phase_rad", "direction_deg")


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary sibling and ``os.replace``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def sea_csv_text(comps: WaveComponents) -> str:
    """The components as ``sea.csv`` text (repr precision: the sea rebuilds exactly)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SEA_COLUMNS)
    for row in zip(comps.frequency_hz, comps.amplitude_m, comps.phase_rad, comps.direction_deg):
        w.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


def read_sea_csv(path: str | Path) -> IrregularWave:
    """The :class:`IrregularWave` of a ``sea.csv``; every number validated."""
    path = Path(path)
    try:
        rows = list(csv.DictReader(path.read_text().splitlines()))
    except OSError as e:
        raise InputError("sea.csv", "a readable file", str(path)) from e
    if not rows or any(c not in rows[0] for c in SEA_COLUMNS):
        raise InputError("sea.csv", f"columns {', '.join(SEA_COLUMNS)} and >= 1 row", str(path))
    cols = {}
    for c in SEA_COLUMNS:
        try:
            cols[c] = [float(r[c]) for r in rows]
        except (TypeError, ValueError):
            raise InputError(f"sea.csv {c}", "numbers in every row", str(path)) from None
    return IrregularWave(cols["amplitude_m"], cols["frequency_hz"], cols["phase_rad"],
                         cols["direction_deg"])


def convergence(res: IrregularResult, points: int = 40) -> dict[str, list[float]]:
    """Running mean speed and its standard error against the record length (s)."""
    u = res.speed_window
    n = u.size
    lengths = np.unique(np.geomspace(max(16, n // 200), n, points).astype(int))
    mean, se = [], []
    for m in lengths:
        mu, s, _ = mean_and_stderr(u[:m])
        mean.append(mu)
        se.append(s)
    return {"record_length_s": [float(m * res.dt) for m in lengths], "mean_speed_m_s": mean,
            "stderr_m_s": se}


def plot_mean_convergence(res: IrregularResult, ax=None):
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


def write_irregular_outputs(res: IrregularResult, comps: WaveComponents, out: Path,
                            plot: bool = True) -> list[Path]:
    """sea.csv, summary.json (with the convergence data), timeseries.csv, convergence.png."""
    out = Path(out)
    files = [out / "sea.csv", out / "summary.json", out / "timeseries.csv"]
    write_text_atomic(files[0], sea_csv_text(comps))
    summary = dict(res.summary)
    summary["convergence"] = convergence(res)
    write_json(files[1], summary)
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
    inlet_open``) as a :class:`TimeSchedule`; a directory means its schedule.csv."""
    path = Path(path)
    if path.is_dir():
        path = path / "schedule.csv"
    try:
        rows = list(csv.DictReader(path.read_text().splitlines()))
    except OSError as e:
        raise InputError("schedule", "a readable schedule.csv", str(path)) from e
    need = ("time_s", "outlet_open", "inlet_open")
    if not rows or any(c not in rows[0] for c in need):
        raise InputError("schedule", f"columns {', '.join(need)} and >= 1 row", str(path))
    try:
        t, o, i = (np.array([float(r[c]) for r in rows]) for c in need)
    except (TypeError, ValueError):
        raise InputError("schedule", "numbers in time_s, outlet_open, inlet_open", str(path)) \
            from None
    return TimeSchedule(t, o, i)


def time_schedule_csv_text(schedule: TimeSchedule) -> str:
    """``time_s,phase_deg,outlet_open,inlet_open`` rows, ``phase_deg`` empty (a time series)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["time_s", "phase_deg", "outlet_open", "inlet_open"])
    for t, o, i in zip(schedule.time_s, schedule.outlet, schedule.inlet):
        w.writerow([repr(float(t)), "", repr(float(o)), repr(float(i))])
    return buf.getvalue()
