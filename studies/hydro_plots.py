"""The hull's heave hydrodynamics against frequency: BEM databases vs the paper's constants.

:func:`hydro_curves` tabulates A33, B33, |X3| (head seas) and the zero-speed heave RAO of each
shipped database and of the paper's constants (a, b, c; excitation c - a w^2 + i b w);
:func:`plot_hydrodynamics` draws them (paper as lines) into one PNG, :func:`write_curves` a CSV.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.hull import (bem_hull, excitation, heave_transfer,
                                           plate_transfer, radiation)
from wave_actuator_ocp.models.hydro_database import SHIPPED
from wave_actuator_ocp.models.parameters import Hull

COLUMNS = ("A33_kg", "B33_N_s_per_m", "X3_N_per_m", "RAO", "plate_force_N_per_m")


def hydro_curves(omega: np.ndarray | None = None,
                 hulls: tuple[str, ...] = SHIPPED) -> dict[str, dict[str, np.ndarray]]:
    """{'paper' | hull name: {column: values over omega}} at zero speed, head seas.

    ``plate_force_N_per_m`` is the plate's force amplitude per metre of wave amplitude
    (``pressure`` model; for the paper's hull: Froude-Krylov + hydrostatics).
    """
    w = np.linspace(0.3, 6.0, 115) if omega is None else np.asarray(omega, float)
    sets = {"paper": Hull()}
    sets.update({name: bem_hull(name) for name in hulls})
    out: dict[str, dict[str, np.ndarray]] = {}
    for name, hull in sets.items():
        rows = []
        for x in w:
            a, b = radiation(hull, x)
            rows.append((float(a), float(b), abs(excitation(hull, x)),
                         abs(heave_transfer(hull, x)), abs(plate_transfer(hull, "pressure", x))))
        arr = np.asarray(rows)
        out[name] = {"omega_rad_s": w, **{c: arr[:, i] for i, c in enumerate(COLUMNS)}}
    return out


def write_curves(curves: dict, path: str | Path) -> Path:
    """One CSV row per (set, omega)."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["hydrodynamics", "omega_rad_s", *COLUMNS])
        for name, cols in curves.items():
            for i, w in enumerate(cols["omega_rad_s"]):
                wr.writerow([name, f"{w:.6g}", *(f"{cols[c][i]:.6g}" for c in COLUMNS)])
    return path


#: (column, panel title, axis label with its unit) of the four panels
PANELS = (("A33_kg", "heave added mass A33", "added mass A33 (kg)"),
          ("B33_N_s_per_m", "heave radiation damping B33", "radiation damping B33 (N s/m)"),
          ("X3_N_per_m", "heave excitation |X3| (head seas)",
           "excitation |X3| per wave amplitude (N/m)"),
          ("RAO", "heave RAO |z / zeta| (zero speed)", "heave RAO |z / zeta| (m/m)"))


def plot_hydrodynamics(path: str | Path, curves: dict | None = None,
                       marks: dict[str, float] | None = None) -> Path:
    """A33, B33, |X3| and |RAO| against omega; the paper's constants as lines.

    ``marks``: optional {label: omega} drawn as vertical lines (e.g. the cases' frequencies).
    """
    from matplotlib.figure import Figure  # noqa: PLC0415
    from matplotlib.transforms import blended_transform_factory  # noqa: PLC0415

    curves = hydro_curves() if curves is None else curves
    fig = Figure(figsize=(10, 7.4), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    for ax, (col, title, label) in zip(axes.ravel(), PANELS):
        for name, c in curves.items():
            style = {"color": "k", "ls": "--", "lw": 1.2} if name == "paper" else {"lw": 1.6}
            legend = "paper constants" if name == "paper" else f"BEM, hull '{name}'"
            ax.plot(c["omega_rad_s"], c[col], label=legend, **style)
        if col == "RAO":
            ax.set_yscale("log")
        top = blended_transform_factory(ax.transData, ax.transAxes)
        for mark, w in (marks or {}).items():
            ax.axvline(w, color="0.7", lw=0.8)
            ax.text(w, 0.98, mark, rotation=90, va="top", ha="right", fontsize=7,
                    color="0.4", transform=top)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("wave frequency omega (rad/s)")
    handles, names = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, names, fontsize=8, loc="outside lower center", ncol=len(names))
    from .plots import png_file  # noqa: PLC0415
    return png_file(fig, path, dpi=110)


def case_marks() -> dict[str, float]:
    """The paper's three wave frequencies as plot marks."""
    return {f"{f} Hz": 2 * math.pi * f for f in (0.2, 0.3, 0.4)}
