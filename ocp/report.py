"""Result files of an optimisation: the schedule pair, solution.csv and solution.png."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from wave_actuator_ocp.simulation.valves import TWO_PI

from .schedule_io import _json_default, schedule_json, write_schedule

CONSISTENT_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "zt", "u_out", "u_in", "p", "w",
                      "Q_out", "Q_in", "V_j", "zt_dot", "Fw", "thrust", "plate_power")
PAPER_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "gate", "Fw", "F_net", "F_r", "V_drag")


#: Units of the trajectory's states and controls (outputs: models.dynamics.OUTPUT_UNITS).
STATE_UNITS = {"z": "m", "z_dot": "m/s", "zt": "m", "u_out": "-", "u_in": "-", "gate": "-"}


def column_header(name: str) -> str:
    """``zt`` -> ``zt_m``: a solution.csv column with its unit in the name."""
    from wave_actuator_ocp.models.dynamics import OUTPUT_UNITS
    if name in ("time_s", "phase_deg"):
        return name
    if name in ("u_out", "u_in", "gate"):
        return {"u_out": "outlet_open", "u_in": "inlet_open", "gate": "outlet_open"}[name]
    unit = STATE_UNITS.get(name) or OUTPUT_UNITS.get(name, "")
    suffix = unit.replace("^", "").replace("/", "_").replace(" ", "_")
    return f"{name}_{suffix}" if suffix else name


def write_solution_csv(path: Path, traj: dict, columns: tuple[str, ...]) -> None:
    """One row per collocation point over the period; headers carry units (``zt_m``)."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow([column_header(c) for c in columns])
        for i in range(len(traj["time_s"])):
            w.writerow([f"{float(traj[c][i]):.10g}" for c in columns])


def plot_solution(path: Path, result) -> None:
    """Valves, z_t, p and thrust over the period (consistent), against the paper rule."""
    from matplotlib.figure import Figure

    tr, base = result.trajectory, result.baseline_trajectory
    ph = np.linspace(0.0, 360.0, 1441)
    uo, ui = result.schedule.sample(np.radians(ph))
    if result.variant == "consistent":
        fig = Figure(figsize=(8, 9))
        ax = fig.subplots(4, 1, sharex=True)
        # openings are 0 or 1: the curves are drawn at their values, told apart by colour,
        # width and dash (no offsets)
        ax[0].step(ph, uo, where="post", label="outlet (optimum)", color="C0", lw=3,
                   alpha=0.6)
        ax[0].step(ph, ui, where="post", label="inlet (optimum)", color="C1", lw=1.5)
        ax[0].step(ph, (ph < 180.0).astype(float), where="post", ls="--", color="C2",
                   label="outlet (paper rule)")
        ax[0].step(ph, (ph >= 180.0).astype(float), where="post", ls=":", color="C3",
                   label="inlet (paper rule)")
        ax[0].set_ylabel("opening (0 shut, 1 open)")
        ax[0].set_ylim(-0.1, 1.45)
        ax[0].set_yticks([0.0, 1.0])
        ax[0].legend(fontsize=7, ncol=4, loc="upper center")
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
        fig = Figure(figsize=(8, 7))
        ax = fig.subplots(3, 1, sharex=True)
        ax[0].step(ph, uo, where="post", label="outlet (optimum)", lw=3, alpha=0.6)
        ax[0].step(ph, (ph < 180.0).astype(float), where="post", ls="--",
                   label="outlet (paper rule)")
        ax[0].set_ylabel("opening (0 shut, 1 open)")
        ax[0].set_ylim(-0.1, 1.45)
        ax[0].set_yticks([0.0, 1.0])
        ax[0].legend(fontsize=7, ncol=2, loc="upper center")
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


def write_result_files(result, out_dir: Path, plot: bool = True) -> list[Path]:
    """Everything for a converged result (``solution.png`` only with ``plot``);
    ``failed.json`` alone otherwise. The directory is written as one run
    (:func:`wave_actuator_ocp.result_dir.staged_run`): no file of an earlier run survives."""
    from wave_actuator_ocp.result_dir import staged_run
    with staged_run(out_dir, "optimize") as tmp:
        names = _write_into(result, tmp, plot)
    return [Path(out_dir) / n for n in names]


def _write_into(result, out_dir: Path, plot: bool) -> list[str]:
    if not result.success or result.schedule is None:
        p = out_dir / "failed.json"
        p.write_text(json.dumps(result.to_json_dict(), indent=2, default=_json_default) + "\n")
        return [p.name]
    data = schedule_json(result)
    pc, pj = write_schedule(out_dir, result.schedule, data, samples=result.config.intervals)
    ps = out_dir / "solution.csv"
    cols = CONSISTENT_COLUMNS if result.variant == "consistent" else PAPER_COLUMNS
    write_solution_csv(ps, result.trajectory, cols)
    if not plot:
        return [pc.name, pj.name, ps.name]
    pp = out_dir / "solution.png"
    plot_solution(pp, result)
    return [pc.name, pj.name, ps.name, pp.name]
