"""Result files of an optimisation: the schedule pair, solution.csv and solution.png."""
from __future__ import annotations

import csv
import json
from pathlib import Path

from wave_actuator_ocp.jsonio import json_default
from wave_actuator_ocp.simulation.plots import file_axes, save_figure

from .plots import plot_solution
from .schedule_io import schedule_json, write_schedule

CONSISTENT_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "zt", "u_out", "u_in", "p", "w",
                      "Q_out", "Q_in", "V_j", "zt_dot", "Fw", "thrust", "plate_power")
PAPER_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "gate", "Fw", "F_net", "F_r", "V_drag")


def write_solution_csv(path: Path, traj: dict, columns: tuple[str, ...]) -> None:
    """One row per collocation point over the period."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for i in range(len(traj["time_s"])):
            w.writerow([f"{float(traj[c][i]):.10g}" for c in columns])


def write_solution_png(path: Path, result) -> Path:
    """solution.png: :func:`ocp.plots.plot_solution` on a bare figure (no backend chosen)."""
    consistent = result.variant == "consistent"
    fig, axs = file_axes(4 if consistent else 3, (8, 9) if consistent else (8, 7), dpi=110)
    plot_solution(result, axs)
    return save_figure(fig, path, dpi=110)


def write_result_files(result, out_dir: Path, plot: bool = True) -> list[Path]:
    """Everything for a converged result (``solution.png`` only with ``plot``);
    ``failed.json`` alone otherwise."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if not result.success or result.schedule is None:
        p = out_dir / "failed.json"
        p.write_text(json.dumps(result.to_json_dict(), indent=2, default=json_default) + "\n")
        return [p]
    data = schedule_json(result)
    pc, pj = write_schedule(out_dir, result.schedule, data, samples=result.config.intervals)
    ps = out_dir / "solution.csv"
    cols = CONSISTENT_COLUMNS if result.variant == "consistent" else PAPER_COLUMNS
    write_solution_csv(ps, result.trajectory, cols)
    if not plot:
        return [pc, pj, ps]
    pp = out_dir / "solution.png"
    write_solution_png(pp, result)
    return [pc, pj, ps, pp]
