"""Heat maps of a sweep over (wave period T, wave height H), into given Axes or as PNG.

A study on a full grid (every (T, H) pair once) is drawn as cells (pcolormesh); breaking sea
states are hatched, failed solves grey. Any other set of sea states (e.g. the paper cases) is
drawn as labelled markers.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from wave_actuator_ocp.models.parameters import BREAKING_STEEPNESS, deep_water_wavelength

from .matrix import read_matrix

#: (column, title, unit, scale) of each heat map; file name = column + ".png"
MAPS = (
    ("cruise_speed_m_s", "optimal cruise speed (reached from rest)", "m/s", 1.0),
    ("c_t_N_m", "optimal spring stiffness c_t", "N/m", 1.0),
    ("capture_width_ratio", "capture width ratio P_abs / (J B)", "-", 1.0),
    ("gap_pct", "gap to the convex upper bound", "%", 1.0),
    ("branch_gap_pct", "gap to the bound on speeds reachable from rest", "%", 1.0),
)


#: Maps of a fixed-speed study (thrust/power objective): no cruise speed, no speed gaps.
FIXED_SPEED_MAPS = (
    ("mean_thrust_N", "best mean thrust at the fixed speed", "N", 1.0),
    ("absorbed_power_W", "absorbed plate power at the fixed speed", "W", 1.0),
    ("c_t_N_m", "optimal spring stiffness c_t", "N/m", 1.0),
    ("gap_pct", "gap to the convex upper bound", "%", 1.0),
)


def maps_for(rows: list[dict]) -> tuple:
    """The maps worth drawing: fixed-speed maps when no row has a cruise or periodic speed;
    a map without a single value is left out."""
    fixed = any(math.isfinite(_num(r.get("fixed_speed_m_s"))) for r in rows)
    chosen = FIXED_SPEED_MAPS if fixed else MAPS
    return tuple(m for m in chosen if any(math.isfinite(_num(r.get(m[0]))) for r in rows))


def _colorbar(fig, mappable, ax, values: np.ndarray, title: str, unit: str) -> None:
    """Colour bar labelled with the map's title and unit; a constant gets one tick at its
    value rather than a made-up scale."""
    finite = values[np.isfinite(values)]
    cb = fig.colorbar(mappable, ax=ax, label=f"{title} ({unit})")
    if finite.size and float(finite.max()) == float(finite.min()):
        v = float(finite[0])
        mappable.set_clim(v - 1.0, v + 1.0)
        cb.set_ticks([v])
        cb.set_ticklabels([f"{v:.4g} everywhere"])


def _num(v) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return math.nan
    return x


def _edges(c: np.ndarray) -> np.ndarray:
    if c.size == 1:
        return np.array([c[0] * 0.9, c[0] * 1.1])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def _grid(rows: list[dict]) -> tuple[np.ndarray, np.ndarray, dict] | None:
    ts = np.array(sorted({round(_num(r["T_s"]), 9) for r in rows}))
    hs = np.array(sorted({round(_num(r["H_m"]), 9) for r in rows}))
    cells = {(round(_num(r["T_s"]), 9), round(_num(r["H_m"]), 9)): r for r in rows}
    if len(cells) != len(rows) or len(cells) != ts.size * hs.size or ts.size * hs.size < 4:
        return None
    return ts, hs, cells


def _rows(matrix: Any) -> list[dict]:
    """Rows of a sweep: a list of row dicts, a ``matrix.csv`` path or a sweep directory."""
    if isinstance(matrix, (str, Path)):
        p = Path(matrix)
        return read_matrix(p / "matrix.csv" if p.is_dir() else p)
    return list(matrix)


def plot_heat_map(matrix: Any, column: str, ax: Any = None, title: str | None = None,
                  unit: str | None = None):
    """One column of a sweep over (wave period T, wave height H).

    Parameters
    ----------
    matrix : list of dict, str or Path
        The rows of ``matrix.csv`` (:func:`studies.matrix.read_matrix`), the file itself or the
        sweep's directory.
    column : str
        A numeric column of ``matrix.csv``, e.g. ``"cruise_speed_m_s"``.
    ax : matplotlib Axes or None
        Where to draw (None: a new figure). The colour bar goes next to it.
    title, unit : str, optional
        Default: those of :data:`MAPS` for its columns, else the column name and no unit.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> rows = [{"key": f"k{i}", "T_s": t, "H_m": h, "status": "optimal",
    ...          "cruise_speed_m_s": 0.2 * i}
    ...         for i, (t, h) in enumerate([(3, 1.0), (4, 1.0), (3, 1.5), (4, 1.5)])]
    >>> fig, ax = plt.subplots()
    >>> plot_heat_map(rows, "cruise_speed_m_s", ax=ax) is ax
    True
    """
    rows = _rows(matrix)
    known = {c: (t, u) for c, t, u, _ in MAPS + FIXED_SPEED_MAPS}
    title = title if title is not None else known.get(column, (column, ""))[0]
    unit = unit if unit is not None else known.get(column, ("", "-"))[1]
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(6.4, 4.6))
    fig = ax.figure
    g = _grid(rows)
    if g is not None:
        ts, hs, cells = g
        z = np.full((hs.size, ts.size), np.nan)
        for i, h in enumerate(hs):
            for j, t in enumerate(ts):
                z[i, j] = _num(cells[(t, h)].get(column))
        ax.set_facecolor("0.85")
        mesh = ax.pcolormesh(_edges(ts), _edges(hs), np.ma.masked_invalid(z), shading="flat",
                             cmap="viridis")
        _colorbar(fig, mesh, ax, z, title, unit)
        et, eh = _edges(ts), _edges(hs)
        for i, h in enumerate(hs):
            for j, t in enumerate(ts):
                st = cells[(t, h)].get("status")
                if st == "breaking":
                    ax.fill_between([et[j], et[j + 1]], eh[i], eh[i + 1], facecolor="none",
                                    edgecolor="0.4", hatch="///", linewidth=0)
                elif not math.isfinite(z[i, j]):
                    ax.text(t, h, "x", ha="center", va="center", color="0.3", fontsize=8)
        # breaking limit H = 0.1412 g T^2 / 2 pi
        tt = np.linspace(et[0], et[-1], 100)
        ax.plot(tt, BREAKING_STEEPNESS * deep_water_wavelength(1.0 / tt), "r--", lw=1,
                label="breaking limit")
        ax.set_xlim(et[0], et[-1])
        ax.set_ylim(eh[0], eh[-1])
        ax.legend(loc="lower right", fontsize=8)
    else:
        t = np.array([_num(r["T_s"]) for r in rows])
        h = np.array([_num(r["H_m"]) for r in rows])
        v = np.array([_num(r.get(column)) for r in rows])
        ok = np.isfinite(v)
        if (~ok).any():  # no value: grey markers (a masked colour array would warn)
            ax.scatter(t[~ok], h[~ok], s=160, color="0.85", edgecolors="k")
        if ok.any():
            sc = ax.scatter(t[ok], h[ok], c=v[ok], s=160, cmap="viridis", edgecolors="k")
            _colorbar(fig, sc, ax, v, title, unit)
        for r, ti, hi, vi in zip(rows, t, h, v):
            txt = f"{r.get('label') or r['key']}: {vi:.4g}" if math.isfinite(vi) \
                else f"{r.get('label') or r['key']}: {r.get('status')}"
            ax.annotate(txt, (ti, hi), textcoords="offset points", xytext=(8, 6 + 10 *
                        (sum(1 for q in rows[:rows.index(r)] if _num(q['T_s']) == ti))),
                        fontsize=8)
        ax.margins(0.25)
    ax.set_xlabel("wave period T (s)")
    ax.set_ylabel("wave height H (m)")
    ax.set_title(title)
    return ax


def heat_map(rows: list[dict], column: str, title: str, unit: str, path: Path) -> Path:
    """One PNG of ``column`` over (T, H) (:func:`plot_heat_map` on a bare figure)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6.4, 4.6), dpi=110)
    plot_heat_map(rows, column, fig.subplots(), title, unit)
    fig.tight_layout()
    fig.savefig(path)
    return path


def write_heat_maps(rows: list[dict], out_dir: Path) -> list[Path]:
    """The heat maps of :func:`maps_for` into ``out_dir``; returns their paths."""
    out_dir = Path(out_dir)
    return [heat_map(rows, col, title, unit, out_dir / f"{col}.png")
            for col, title, unit, _ in maps_for(rows)]
