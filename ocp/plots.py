"""Figures of an optimisation and of its verification, drawn into given Axes.

Every function takes ``ax`` (the Axes to draw into; None: a new pyplot figure, so a notebook
shows it inline) and returns the Axes. No backend is chosen here; files are written from bare
figures (:func:`simulation.plots.file_axes`).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from wave_actuator_ocp.simulation.plots import panel_axes
from wave_actuator_ocp.simulation.valves import TWO_PI


def plot_solution(result, ax: Any = None) -> np.ndarray:
    """The optimum over one period against the paper rule.

    Parameters
    ----------
    result : OptimizationResult
        A converged optimisation (it must have a schedule).
    ax : matplotlib Axes, sequence of Axes or None
        One Axes: the valve openings only. A sequence: 4 Axes (consistent variant: openings,
        z_t, p, thrust) or 3 (paper variant: gate, forces, V_drag). None: a new figure.

    Returns
    -------
    numpy.ndarray of Axes
        The Axes drawn into.
    """
    if result.schedule is None:
        raise ValueError(f"no schedule to plot (status {result.status})")
    consistent = result.variant == "consistent"
    n = 4 if consistent else 3
    single = ax is not None and not np.iterable(ax)
    axs = np.array([ax], dtype=object) if single else \
        panel_axes(ax, n, (8, 9) if consistent else (8, 7))
    tr, base = result.trajectory, result.baseline_trajectory
    ph = np.linspace(0.0, 360.0, 1441)
    uo, ui = result.schedule.sample(np.radians(ph))
    a0 = axs[0]
    a0.step(ph, uo, where="post", label="outlet (optimum)", color="C0")
    if consistent:
        a0.step(ph, ui + 0.02, where="post", label="inlet (optimum)", color="C1")
    a0.step(ph, (ph < 180.0).astype(float) - 0.02, where="post", ls="--", color="C0",
            alpha=0.5, label="outlet (paper rule)")
    if consistent:
        a0.step(ph, (ph >= 180.0).astype(float) + 0.04, where="post", ls="--", color="C1",
                alpha=0.5, label="inlet (paper rule)")
    a0.set_ylabel("opening")
    a0.legend(fontsize=7, ncol=2 if consistent else 1)
    if consistent:
        a0.set_title(f"{result.sea.height:g} m, {result.sea.frequency_hz:g} Hz: "
                     f"U = {result.cruise_speed_m_s:.4f} m/s (paper rule "
                     f"{result.baseline_speed_m_s:.4f} m/s), c_t = {result.c_t:.1f} N/m, "
                     f"r = {result.nozzle_radius_m:.3f} m", fontsize=9)
    else:
        a0.set_title(f"paper variant: crest-mean V_drag {result.cruise_speed_m_s:.4f} m/s "
                     f"(paper rule {result.baseline_speed_m_s:.4f} m/s)", fontsize=9)
    if single:
        a0.set_xlabel("wave phase (deg)")
        return axs
    if consistent:
        for a, key, scale, unit in ((axs[1], "zt", 1.0, "z_t (m)"),
                                    (axs[2], "p", 1e-3, "p (kPa)"),
                                    (axs[3], "thrust", 1.0, "thrust (N)")):
            a.plot(tr["phase_deg"], tr[key] * scale, label="optimum")
            if base:
                bph = np.degrees(TWO_PI * base["time_s"] / base["period_s"])
                a.plot(bph, base[key] * scale, ls="--", alpha=0.7, label="paper rule")
            a.set_ylabel(unit)
        axs[3].legend(fontsize=7)
    else:
        axs[1].plot(tr["phase_deg"], tr["F_net"], label="F_w - c_t H_t")
        axs[1].plot(tr["phase_deg"], tr["F_r"], label="F_r")
        axs[1].set_ylabel("force (N)")
        axs[1].legend(fontsize=7)
        axs[2].plot(tr["phase_deg"], tr["V_drag"])
        axs[2].set_ylabel("V_drag (m/s)")
    axs[-1].set_xlabel("wave phase (deg)")
    return axs


def plot_verification(verification, ax: Any = None) -> np.ndarray:
    """The forward simulation of a verified schedule against the collocated prediction.

    Parameters
    ----------
    verification : Verification
        From :func:`wave_actuator_ocp.verify`.
    ax : matplotlib Axes, sequence of Axes or None
        Consistent variant: 2 Axes (thrust, z_t over the period) or 3 with the surge run;
        paper variant: 1 Axes (predicted and re-evaluated crest-mean V_drag). None: a new
        figure.

    Returns
    -------
    numpy.ndarray of Axes
    """
    v = verification
    title = f"verify: {'passed' if v.passed else 'FAILED'} (tolerance {v.tolerance:g})"
    if v.period is None:
        axs = panel_axes(ax, 1, (6, 3))
        c = v.checks["crest_mean_drag_speed"]
        axs[0].bar(["predicted", "re-evaluated"], [c["predicted_m_s"], c["simulated_m_s"]])
        axs[0].set_ylabel("crest-mean V_drag (m/s)")
        axs[0].set_title(title, fontsize=9)
        return axs
    n = 3 if v.surge is not None else 2
    axs = panel_axes(ax, n, (8, 2.6 * n), sharex=False)
    t, out = v.period
    ph = 360.0 * t / t[-1]
    pred = v.predicted
    axs[0].plot(ph, out["thrust"], label="forward simulation")
    axs[1].plot(ph, out["zt"], label="forward simulation")
    if pred:
        axs[0].plot(pred["phase_deg"], pred["thrust"], "--", label="collocation")
        axs[1].plot(pred["phase_deg"], pred["zt"], "--", label="collocation")
    axs[0].set_ylabel("thrust (N)")
    axs[1].set_ylabel("z_t (m)")
    axs[1].set_xlabel("wave phase (deg)")
    axs[0].legend(fontsize=7)
    axs[0].set_title(title, fontsize=9)
    if n == 3:
        ts, us = v.surge
        axs[2].plot(ts, us)
        axs[2].axhline(v.checks["surge"]["cruise_speed_m_s"], ls="--", color="k")
        axs[2].set_xlabel("time (s)")
        axs[2].set_ylabel("speed (m/s)")
    return axs
