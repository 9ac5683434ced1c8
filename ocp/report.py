"""Result files of an optimisation: the schedule pair (with events.csv for an on/off
schedule), solution.csv and solution.png."""
from __future__ import annotations

import csv
import json
from pathlib import Path

from wave_actuator_ocp.jsonio import json_default
from wave_actuator_ocp.simulation.events import EVENTS_NAME
from wave_actuator_ocp.simulation.plots import file_axes

from .plots import plot_solution
from .schedule_io import schedule_json, write_schedule

CONSISTENT_COLUMNS = ("time_s", "phase_deg", "z", "z_dot", "zt", "u_out", "u_in", "p", "w",
                      "Q_out", "Q_in", "V_j", "zt_dot", "Fw", "thrust", "plate_power",
                      "V_out", "V_in")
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


#: Margins of solution.png (inches: left, right, bottom, top) and the gap between panels
#: (fraction of a panel's height): fixed, as tight_layout chooses them for these panels (it
#: measures every tick label, about half of the figure's drawing time).
PNG_MARGINS_IN, PNG_HSPACE = (0.8, 0.16, 0.5, 0.32), 0.1


def write_solution_png(path: Path, result) -> Path:
    """solution.png: :func:`ocp.plots.plot_solution` on a bare figure (no backend chosen),
    laid out with :data:`PNG_MARGINS_IN`, written with fast (lossless) PNG compression."""
    consistent = result.variant == "consistent"
    width, height = (8, 9) if consistent else (8, 7)
    fig, axs = file_axes(4 if consistent else 3, (width, height), dpi=110)
    plot_solution(result, axs)
    left, right, bottom, top = PNG_MARGINS_IN
    fig.subplots_adjust(left=left / width, right=1.0 - right / width, bottom=bottom / height,
                        top=1.0 - top / height, hspace=PNG_HSPACE)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # PNG is lossless at any level; level 1 encodes in about 1/4 less time than the default 6
    fig.savefig(path, dpi=110, pil_kwargs={"compress_level": 1})
    return path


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
        p.write_text(json.dumps(result.to_json_dict(), indent=2, default=json_default) + "\n")
        return [p.name]
    data = schedule_json(result)
    pc, pj = write_schedule(out_dir, result.schedule, data, samples=result.config.intervals)
    names = [pc.name, pj.name]
    if (out_dir / EVENTS_NAME).is_file():  # an on/off schedule's controller file
        names.append(EVENTS_NAME)
    ps = out_dir / "solution.csv"
    cols = CONSISTENT_COLUMNS if result.variant == "consistent" else PAPER_COLUMNS
    write_solution_csv(ps, result.trajectory, cols)
    names.append(ps.name)
    if plot:
        pp = out_dir / "solution.png"
        write_solution_png(pp, result)
        names.append(pp.name)
    return names
