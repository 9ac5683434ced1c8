"""Maps of a sweep over (wave period T, wave height H), into given Axes or as PNG.

A study on a full grid of at least 2 x 2 sea states (every (T, H) pair once) is drawn as
cells (pcolormesh); breaking sea states are hatched, failed solves grey. Sea states at one
height (or one period), e.g. the paper cases, are a profile: the value against T (or H), one
labelled marker each. Any other set is labelled markers over (T, H). A column with one value
everywhere is written out in the plot instead of a colour scale.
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


def _colorbar(fig, mappable, ax, title: str, unit: str) -> None:
    """Colour bar labelled with the map's quantity and unit."""
    cb = fig.colorbar(mappable, ax=ax, label=_quantity(title, unit))
    cb.formatter.set_powerlimits((-3, 4))  # tiny ratios: a "1e-5" offset, not 0.00001 ticks
    cb.update_ticks()


def _quantity(title: str, unit: str) -> str:
    """An axis label: the quantity, then its unit in parentheses."""
    return f"{title} ({unit})"


def constant_value(values: np.ndarray) -> float | None:
    """The common value of the finite ``values`` when they are all equal (to 1e-9 of their
    size), else None (also when none is finite)."""
    finite = np.asarray(values, float)
    finite = finite[np.isfinite(finite)]
    if not finite.size:
        return None
    lo, hi = float(finite.min()), float(finite.max())
    return lo if hi - lo <= 1e-9 * max(1.0, abs(hi)) else None


def _say_constant(ax, title: str, unit: str, value: float) -> None:
    """A constant column written out in the plot instead of a colour scale."""
    ax.text(0.5, 0.97, f"{title} = {value:.4g} {unit} everywhere", transform=ax.transAxes,
            ha="center", va="top", fontsize=9,
            bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85,
                  "edgecolor": "0.5"}, gid="constant-value")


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
    """(T values, H values, {(T, H): row}) when the rows fill a grid of at least 2 x 2, every
    (T, H) pair once; else None (no heat map: too few values on one axis, or gaps)."""
    ts = np.array(sorted({round(_num(r["T_s"]), 9) for r in rows}))
    hs = np.array(sorted({round(_num(r["H_m"]), 9) for r in rows}))
    cells = {(round(_num(r["T_s"]), 9), round(_num(r["H_m"]), 9)): r for r in rows}
    if len(cells) != len(rows) or len(cells) != ts.size * hs.size or ts.size < 2 \
            or hs.size < 2:
        return None
    return ts, hs, cells


def _rows(matrix: Any) -> list[dict]:
    """Rows of a sweep: a list of row dicts, a ``matrix.csv`` path or a sweep directory."""
    if isinstance(matrix, (str, Path)):
        from wave_actuator_ocp.models.errors import require_path  # noqa: PLC0415
        p = require_path("matrix", matrix)
        return read_matrix(p / "matrix.csv" if p.is_dir() else p)
    return list(matrix)


def plot_heat_map(matrix: Any, column: str, ax: Any = None, title: str | None = None,
                  unit: str | None = None):
    """One column of a sweep over (wave period T, wave height H).

    A full grid of at least 2 x 2 sea states is a heat map (cells; breaking sea states
    hatched, failed solves grey). One wave height (or one period) is a profile: the value
    against T (or H), one labelled marker per sea state (e.g. the paper cases). Any other set
    is labelled markers over (T, H), coloured by the value. A column with one value
    everywhere is written out ("... = 20 N/m everywhere") rather than given a colour scale.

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
    g = _grid(rows)
    if g is not None:
        _draw_grid(ax, g, column, title, unit)
        ax.set_title(title)
        return ax
    n_t = len({round(_num(r["T_s"]), 9) for r in rows})
    n_h = len({round(_num(r["H_m"]), 9) for r in rows})
    if n_h == 1 or n_t == 1:
        _draw_profile(ax, rows, column, title, unit, "T_s" if n_h == 1 else "H_m")
    else:
        _draw_markers(ax, rows, column, title, unit)
        ax.set_title(title)
    return ax


def _draw_grid(ax, grid: tuple, column: str, title: str, unit: str) -> None:
    """Cells of a full (T, H) grid, breaking cells hatched, failed ones marked x."""
    ts, hs, cells = grid
    z = np.full((hs.size, ts.size), np.nan)
    for i, h in enumerate(hs):
        for j, t in enumerate(ts):
            z[i, j] = _num(cells[(t, h)].get(column))
    et, eh = _edges(ts), _edges(hs)
    ax.set_facecolor("0.85")
    const = constant_value(z)
    if const is None:
        mesh = ax.pcolormesh(et, eh, np.ma.masked_invalid(z), shading="flat", cmap="viridis")
        _colorbar(ax.figure, mesh, ax, title, unit)
    else:  # one colour for the solved cells and the value in words, no colour scale
        from matplotlib.colors import ListedColormap
        ax.pcolormesh(et, eh, np.ma.masked_invalid(z), shading="flat",
                      cmap=ListedColormap(["#bcd7ea"]))
        _say_constant(ax, title, unit, const)
    for i, h in enumerate(hs):
        for j, t in enumerate(ts):
            st = cells[(t, h)].get("status")
            if st == "breaking":
                ax.fill_between([et[j], et[j + 1]], eh[i], eh[i + 1], facecolor="none",
                                edgecolor="0.4", hatch="///", linewidth=0)
            elif not math.isfinite(z[i, j]):
                ax.text(t, h, "x", ha="center", va="center", color="0.3", fontsize=8)
    # breaking limit H = 0.1412 g T^2 / 2 pi, where it crosses the drawn grid
    tt = np.linspace(et[0], et[-1], 100)
    hb = BREAKING_STEEPNESS * deep_water_wavelength(1.0 / tt)
    if np.any((hb > eh[0]) & (hb < eh[-1])):
        ax.plot(tt, hb, "r--", lw=1, label="breaking limit")
        ax.legend(loc="lower right", fontsize=8)
    ax.set_xlim(et[0], et[-1])
    ax.set_ylim(eh[0], eh[-1])
    ax.set_xlabel("wave period T (s)")
    ax.set_ylabel("wave height H (m)")


def _name(row: dict) -> str:
    return str(row.get("label") or row.get("key"))


def _side(xi: float, xs: np.ndarray) -> tuple[float, str]:
    """(offset in points, alignment) of a marker's label: to the right of the marker, or to
    its left in the right half of the markers' span (so that no label leaves the axes)."""
    lo, hi = float(np.nanmin(xs)), float(np.nanmax(xs))
    return (-8.0, "right") if hi > lo and xi > 0.5 * (lo + hi) else (8.0, "left")


def _label_blocks(xs: np.ndarray, vs: np.ndarray, names: list[str]
                  ) -> list[tuple[float, float, str]]:
    """(x, y, text) of the markers' labels ``name: value``. Markers at one x whose values lie
    within 8 % of the values' span of each other share one block of lines (highest value
    first) at the highest of them, so that their labels cannot overlap."""
    finite = vs[np.isfinite(vs)]
    span = float(finite.max() - finite.min()) if finite.size else 0.0
    gap = 0.08 * span if span > 0.0 else math.inf
    blocks: list[tuple[float, float, str]] = []
    for xk in sorted({round(float(x), 9) for x in xs}):
        at = sorted((float(v), n) for x, v, n in zip(xs, vs, names) if round(float(x), 9) == xk)
        group = [at[0]]
        for item in at[1:] + [None]:
            if item is not None and item[0] - group[-1][0] <= gap:
                group.append(item)
                continue
            top = group[-1][0]
            lines = "\n".join(f"{n}: {v:.4g}" for v, n in reversed(group))
            blocks.append((xk, top, lines))
            group = [item] if item is not None else []
    return blocks


def _stack(seen: dict, key: tuple) -> int:
    """How many labels were already put at ``key`` (and count this one)."""
    seen[key] = seen.get(key, 0) + 1
    return seen[key] - 1


def _draw_profile(ax, rows: list[dict], column: str, title: str, unit: str,
                  along: str) -> None:
    """The value against T (one wave height) or H (one period): one labelled marker per
    sea state; a sea state without a value is an x on the axis, labelled with its status."""
    from matplotlib.transforms import blended_transform_factory
    x = np.array([_num(r[along]) for r in rows])
    v = np.array([_num(r.get(column)) for r in rows])
    ok = np.isfinite(v)
    order = np.argsort(x[ok], kind="stable")
    xs, vs = x[ok][order], v[ok][order]
    if ok.any():
        if np.unique(np.round(xs, 9)).size == xs.size and xs.size > 1:
            ax.plot(xs, vs, "-", color="0.6", lw=1, zorder=1)  # one value per T: a line
        ax.plot(xs, vs, "o", color="C0", ms=8, mec="k", zorder=2, label=title)
    for xi, vi, text in _label_blocks(x[ok], v[ok], [_name(r) for r, o in zip(rows, ok) if o]):
        dx, ha = _side(xi, x)
        ax.annotate(text, (xi, vi), textcoords="offset points", xytext=(dx, 5), fontsize=8,
                    ha=ha, va="top" if "\n" in text else "bottom")
    seen: dict = {}
    on_axis = blended_transform_factory(ax.transData, ax.transAxes)
    for r, xi, vi in zip(rows, x, v):
        if not math.isfinite(vi):
            k = _stack(seen, (round(xi, 9), "none"))
            ax.plot([xi], [0.04], "x", color="0.4", ms=8, transform=on_axis)
            ax.text(xi, 0.08 + 0.06 * k, f"{_name(r)}: {r.get('status')}", transform=on_axis,
                    fontsize=8, color="0.3", ha=_side(xi, x)[1])
    const = constant_value(v)
    if const is not None:
        half = 0.5 * max(1.0, abs(const))
        ax.set_ylim(const - half, const + half)
        _say_constant(ax, title, unit, const)
    ax.margins(x=0.2, y=0.25)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useOffset=False)
    fixed = rows[0]["H_m" if along == "T_s" else "T_s"]
    ax.set_xlabel("wave period T (s)" if along == "T_s" else "wave height H (m)")
    ax.set_ylabel(_quantity(title, unit))
    ax.set_title(f"{title}\nat {'H' if along == 'T_s' else 'T'} = {_num(fixed):.4g} "
                 f"{'m' if along == 'T_s' else 's'} (one sea state per marker)", fontsize=10)
    ax.grid(alpha=0.3)


def _draw_markers(ax, rows: list[dict], column: str, title: str, unit: str) -> None:
    """Labelled markers over (T, H) coloured by the value (scattered sea states)."""
    t = np.array([_num(r["T_s"]) for r in rows])
    h = np.array([_num(r["H_m"]) for r in rows])
    v = np.array([_num(r.get(column)) for r in rows])
    ok = np.isfinite(v)
    if (~ok).any():  # no value: grey markers (a masked colour array would warn)
        ax.scatter(t[~ok], h[~ok], s=160, color="0.85", edgecolors="k")
    const = constant_value(v)
    if ok.any() and const is None:
        sc = ax.scatter(t[ok], h[ok], c=v[ok], s=160, cmap="viridis", edgecolors="k")
        _colorbar(ax.figure, sc, ax, title, unit)
    elif ok.any():
        ax.scatter(t[ok], h[ok], s=160, color="#bcd7ea", edgecolors="k")
        _say_constant(ax, title, unit, const)
    seen: dict = {}
    for r, ti, hi, vi in zip(rows, t, h, v):
        txt = f"{_name(r)}: {vi:.4g}" if math.isfinite(vi) else f"{_name(r)}: {r.get('status')}"
        k = _stack(seen, (round(ti, 9), round(hi, 9)))
        dx, ha = _side(ti, t)
        ax.annotate(txt, (ti, hi), textcoords="offset points", xytext=(dx, 6 + 10 * k),
                    fontsize=8, ha=ha)
    ax.margins(0.25)
    ax.set_xlabel("wave period T (s)")
    ax.set_ylabel("wave height H (m)")


def heat_map(rows: list[dict], column: str, title: str, unit: str, path: Path) -> Path:
    """One PNG of ``column`` over (T, H) (:func:`plot_heat_map` on a bare figure), written
    atomically."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6.4, 4.6), dpi=110, layout="constrained")
    plot_heat_map(rows, column, fig.subplots(), title, unit)
    return png_file(fig, path)


def png_file(fig, path: Path, dpi: float | None = None) -> Path:
    """Write ``fig`` as a PNG to ``path`` atomically (never a half-written file)."""
    import io

    from wave_actuator_ocp.result_dir import atomic_write
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    path = Path(path)
    atomic_write(path, buf.getvalue(), fsync=False)
    return path


def write_heat_maps(rows: list[dict], out_dir: Path) -> list[Path]:
    """The heat maps of :func:`maps_for` into ``out_dir``; returns their paths."""
    out_dir = Path(out_dir)
    return [heat_map(rows, col, title, unit, out_dir / f"{col}.png")
            for col, title, unit, _ in maps_for(rows)]
