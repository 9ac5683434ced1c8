"""Per-cycle comparison plots of the reproduction (model vs Tables 3-6)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from wave_actuator_ocp.simulation.paper_calibration import CaseRun
from wave_actuator_ocp.simulation.plots import file_axes, save_figure

from .reproduce_data import case_label, cycle_rows

_PANELS = (("P_W", "P_paper_W", "P (Eq. 30), kW", 1e-3),
           ("Pc_W", "Pc_paper_W", "P_c (Eq. 31), kW", 1e-3),
           ("mean_V_drag_m_s", "mean_V_drag_paper_m_s", "Mean V_drag (Eq. 29), m/s", 1.0))


def plot_cycles(run: CaseRun, path: Path) -> None:
    """Three panels (P, P_c, Mean V_drag) per cycle, model against the paper."""
    rows = cycle_rows(run)
    cyc = np.array([r["cycle"] for r in rows])
    fig, axes = file_axes(3, (7.0, 8.0))
    for ax, (mk, pk, title, s) in zip(axes, _PANELS):
        ax.plot(cyc, [r[pk] * s for r in rows], "s--", color="tab:orange", label="paper")
        ax.plot(cyc, [r[mk] * s for r in rows], "o-", color="tab:blue", label="model")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("cycle (wave crest)")
    axes[-1].set_xticks(cyc)
    fig.suptitle(case_label(run.case) + "\nmodel: paper variant, best reading, C from Case 2",
                 fontsize=9)
    save_figure(fig, path, dpi=110)


def plot_timeseries(run: CaseRun, path: Path) -> None:
    """Wave and hull heave, F_w and F_r, z_t over time (cf. the paper's Figs. 11-14)."""
    r = run.result
    t, o = r.t, r.outputs
    fig, axes = file_axes(3, (8.0, 7.0))
    axes[0].plot(t, o["zeta"], color="tab:orange", label="wave elevation zeta")
    axes[0].plot(t, o["z"], color="tab:blue", label="hull heave z")
    axes[0].set_ylabel("elevation (m)")
    axes[1].plot(t, o["Fw"] * 1e-3, label="plate force F_w")
    axes[1].plot(t, o["F_r"] * 1e-3, label="jet force F_r (Eq. 22)")
    axes[1].set_ylabel("force (kN)")
    axes[2].plot(t, o["zt"], color="tab:green", label="plate position z_t")
    axes[2].set_ylabel("plate position z_t (m)")
    axes[2].set_xlabel("time t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        # legends above the axes, never over the curves
        ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, fontsize=7,
                  frameon=False, borderaxespad=0.1)
    fig.suptitle(f"paper variant (best reading, C calibrated on Case 2): "
                 f"{case_label(run.case)}", fontsize=9)
    save_figure(fig, path, dpi=110)
