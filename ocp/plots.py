"""Figures of an optimisation and of its verification, drawn into given Axes.

Every function takes ``ax`` (the Axes to draw into; None: a new pyplot figure, so a notebook
shows it inline) and returns the Axes. No backend is chosen here; files are written from bare
figures (:func:`simulation.plots.file_axes`).
"""
from __future__ import annotations

import textwrap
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

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import wave_actuator_ocp as wao
    >>> res = wao.optimize(wao.paper_case(2), intervals=20)
    >>> fig, axes = plt.subplots(4, 1, sharex=True)
    >>> drawn = wao.plot_solution(res, axes)
    >>> fig, ax = plt.subplots()
    >>> wao.plot_solution(res, ax)[0] is ax  # one Axes: the valve openings only
    True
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
    # openings are 0 or 1: drawn at their values, told apart by colour, width and dash
    a0.step(ph, uo, where="post", label="outlet (optimum)", color="C0", lw=3, alpha=0.6)
    if consistent:
        a0.step(ph, ui, where="post", label="inlet (optimum)", color="C1", lw=1.5)
    a0.step(ph, (ph < 180.0).astype(float), where="post", ls="--", color="C2",
            label="outlet (paper rule)")
    if consistent:
        a0.step(ph, (ph >= 180.0).astype(float), where="post", ls=":", color="C3",
                label="inlet (paper rule)")
    a0.set_ylabel("opening (0 shut, 1 open)")
    a0.set_ylim(-0.1, 1.45)
    a0.set_yticks([0.0, 1.0])
    a0.legend(fontsize=7, ncol=4 if consistent else 2, loc="upper center")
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
        for a, key, scale, unit in ((axs[1], "zt", 1.0, "plate position z_t (m)"),
                                    (axs[2], "p", 1e-3, "tank pressure p (kPa)"),
                                    (axs[3], "thrust", 1.0, "thrust T (N)")):
            a.plot(tr["phase_deg"], tr[key] * scale, label="optimum")
            if base:
                bph = np.degrees(TWO_PI * base["time_s"] / base["period_s"])
                a.plot(bph, base[key] * scale, ls="--", alpha=0.7, label="paper rule")
            a.set_ylabel(unit)
        axs[3].legend(fontsize=7)
    else:
        axs[1].plot(tr["phase_deg"], tr["F_net"], label="F_w - c_t H_t")
        axs[1].plot(tr["phase_deg"], tr["F_r"], label="F_r")
        axs[1].set_ylabel("plate and jet force (N)")
        axs[1].legend(fontsize=7)
        axs[2].plot(tr["phase_deg"], tr["V_drag"])
        axs[2].set_ylabel("drag speed V_drag (m/s)")
    axs[-1].set_xlabel("wave phase (deg)")
    return axs


def _plate_position_note(ax: Any, check: dict) -> bool:
    """Stroke limits and what the ``zt_range`` check claims, in the z_t panel; True when the
    plate's mean position is not determined (c_t = 0), so the curves' heights may differ."""
    stroke = check.get("stroke_m")
    if stroke is not None:
        for y in (0.0, float(stroke)):
            ax.axhline(y, color="0.6", ls=":", lw=0.8)
    free = check.get("c_t_N_m") == 0.0
    note = textwrap.fill(check.get("note") or "the position is not compared", 100)
    ax.set_title(("plate position z_t: its height is not compared" if free else
                  "plate position z_t (dotted: the stroke)") + "\n" + note, fontsize=7.5)
    return free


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

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import wave_actuator_ocp as wao
    >>> res = wao.optimize(wao.paper_case(2), intervals=20)
    >>> fig, axes = plt.subplots(2, 1)
    >>> len(wao.plot_verification(wao.verify(res, surge=False), axes))
    2
    """
    v = verification
    title = f"verify: {'passed' if v.passed else 'FAILED'} (tolerance {v.tolerance:g})"
    if v.period is None:
        axs = panel_axes(ax, 1, (6, 3))
        c = v.checks["crest_mean_drag_speed"]
        j = v.checks["crest_mean_jet_force"]
        axs[0].bar(["V_drag predicted", "V_drag re-evaluated"],
                   [c["predicted_m_s"], c["simulated_m_s"]], color=["C0", "C1"])
        axs[0].set_ylabel("crest-mean V_drag (m/s)")
        axs[0].set_title(f"{title}\npaper variant; crest-mean F_r {j['predicted_N']:.4g} N "
                         f"predicted, {j['simulated_N']:.4g} N re-evaluated", fontsize=8)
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
    axs[0].set_ylabel("thrust T (N)")
    axs[0].set_xlabel("wave phase (deg)")
    axs[0].legend(fontsize=7)
    free = _plate_position_note(axs[1], v.checks.get("zt_range", {}))
    axs[1].set_ylabel("plate position z_t (m)")
    axs[1].set_xlabel("wave phase (deg)")
    axs[0].set_title(title + ("; z_t: within the stroke only, its position not compared"
                              if free else ""), fontsize=9)
    if n == 3:
        ts, us = v.surge
        axs[2].plot(ts, us, label="surge simulation")
        reach = v.checks.get("reach")
        axs[2].axhline(v.checks["surge"]["cruise_speed_m_s"], ls="--", color="k",
                       label="periodic equilibrium U*" if reach else
                       "fixed speed of the objective")
        if reach:
            axs[2].axhline(reach["reached_speed_m_s"], ls=":", color="C3",
                           label="end of the averaged surge")
        axs[2].set_xlabel("time (s)")
        axs[2].set_ylabel("speed (m/s)")
        axs[2].legend(fontsize=7)
    return axs
