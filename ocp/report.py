"""Result files of an optimisation: the schedule pair, solution.csv and solution.png."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from wave_actuator_ocp.simulation.valves import TWO_PI

from .schedule_io import _json_default, schedule_json, write_schedule

CONSISTENT_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "zt", "u_out", "u_in", "p", "w",
                      "Q_out", "Q_in", "V_j", "zt_dot", "Fw", "thrust", "plate_power",
                      "V_out", "V_in")
PAPER_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "gate", "Fw", "F_net", "F_r", "V_drag")


def write_solution_csv(path: Path, traj: dict, columns: tuple[str, ...]) -> None:
    """One row per collocation point over the period."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for i in range(len(traj["time_s"])):
            w.writerow([f"{float(traj[c][i]):.10g}" for c in columns])


def plot_solution(path: Path, result) -> None:
    """Valves, z_t, p and thrust over the period (consistent), against the paper rule."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr, base = result.trajectory, result.baseline_trajectory
    ph = np.linspace(0.0, 360.0, 1441)
    uo, ui = result.schedule.sample(np.radians(ph))
    if result.variant == "consistent":
        fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
        ax[0].step(ph, uo, where="post", label="outlet (optimum)", color="C0")
        ax[0].step(ph, ui + 0.02, where="post", label="inlet (optimum)", color="C1")
        ax[0].step(ph, (ph < 180.0).astype(float) - 0.02, where="post", ls="--", color="C0",
                   alpha=0.5, label="outlet (paper rule)")
        ax[0].step(ph, (ph >= 180.0).astype(float) + 0.04, where="post", ls="--", color="C1",
                   alpha=0.5, label="inlet (paper rule)")
        ax[0].set_ylabel("opening")
        ax[0].legend(fontsize=7, ncol=2)
        for a, key, scale, unit in ((ax[1], "zt", 1.0, "z_t (m)"),
                                    (ax[2], "p", 1e-3, "p (kPa)"),
                                    (ax[3], "thrust", 1.0, "thrust (N)")):
            a.plot(tr["phase_deg"], tr[key] * scale, label="optimum")
            if base:
                bph = np.degrees(TWO_PI * base["time_s"] / base["period_s"])
                a.plot(bph, base[key] * scale, ls="--", alpha=0.7, label="paper rule")
            a.set_ylabel(unit)
        ax[3].legend(fontsize=7)
        ax[0].set_title(f"{result.sea.height:g} m, {result.sea.frequency_hz:g} Hz: "
                        f"U = {result.cruise_speed:.4f} m/s (paper rule "
                        f"{result.baseline_speed:.4f} m/s), c_t = {result.c_t:.1f} N/m, "
                        f"r = {result.nozzle_radius:.3f} m", fontsize=9)
    else:
        fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        ax[0].step(ph, uo, where="post", label="outlet (optimum)")
        ax[0].step(ph, (ph < 180.0).astype(float) - 0.02, where="post", ls="--",
                   label="outlet (paper rule)")
        ax[0].legend(fontsize=7)
        ax[1].plot(tr["phase_deg"], tr["F_net"], label="F_w - c_t H_t")
        ax[1].plot(tr["phase_deg"], tr["F_r"], label="F_r")
        ax[1].set_ylabel("force (N)")
        ax[1].legend(fontsize=7)
        ax[2].plot(tr["phase_deg"], tr["V_drag"])
        ax[2].set_ylabel("V_drag (m/s)")
        ax[0].set_title(f"paper variant: crest-mean V_drag {result.cruise_speed:.4f} m/s "
                        f"(paper rule {result.baseline_speed:.4f} m/s)", fontsize=9)
    ax[-1].set_xlabel("wave phase (deg)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_result_files(result, out_dir: Path, plot: bool = True) -> list[Path]:
    """Everything for a converged result (``solution.png`` only with ``plot``);
    ``failed.json`` alone otherwise."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if not result.success or result.schedule is None:
        p = out_dir / "failed.json"
        p.write_text(json.dumps(result.to_json_dict(), indent=2, default=_json_default) + "\n")
        return [p]
    data = schedule_json(result)
    pc, pj = write_schedule(out_dir, result.schedule, data, samples=result.config.intervals)
    ps = out_dir / "solution.csv"
    cols = CONSISTENT_COLUMNS if result.variant == "consistent" else PAPER_COLUMNS
    write_solution_csv(ps, result.trajectory, cols)
    if not plot:
        return [pc, pj, ps]
    pp = out_dir / "solution.png"
    plot_solution(pp, result)
    return [pc, pj, ps, pp]
