"""What each hydraulic effect does: the optimum with each effect off and on.

Configurations (each with c_t fixed at 0 and with c_t optimised within the OCP's bounds):

* ``quasi-steady``   every effect off (the model before the water-column states);
* ``columns``        nozzle and inlet water columns (default lengths), nothing else;
* ``tank water``     the tank water riding with the hull, quasi-steady flows (the spring
  centred mid-stroke, where the hull + tank body holds the plate);
* ``columns + plate`` water columns and the plate mass (a plate mass needs the columns);
* ``all``            every effect on (the default tank, with its header);
* ``all, bare hull`` every effect on, the hull's heave without the tank (the BEM database
  ``default``: the one-way coupling, the tank's reaction on the hull left out; the plate a
  patch of the hull bottom; docs/model.md section 4c);
* ``all, bare hull, no header`` the same without water above the plate at the top of its
  stroke (the body's shell holds the header: a tank without one is another geometry).

Every row but the bare hull's heaves with the boat's hull (the default: the hull + tank body
``default_tank``). A row's ``hull`` swaps the BEM database (the plate force kept; a hull that
is not a BEM database is refused).

Writes ``ablation.csv`` (one row per configuration and c_t mode), ``ablation.png`` (bars) and
``report.md``. The OCP is solved with a coarse mesh and a capped iteration count (it is a
comparison of effects; a solve that does not converge is reported as such, not as a speed).
"""
from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass
from pathlib import Path

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.parameters import QUASI_STEADY
from wave_actuator_ocp.models.waves import Sea

#: A configuration's spring neutral at mid-stroke, H_t / 2, whatever the tank's flows (the
#: quasi-steady tank's own default is z_n = 0).
MID_STROKE = "mid-stroke"
#: (label, tank changes applied to the quasi-steady tank)
CONFIGURATIONS: tuple[tuple[str, dict], ...] = (
    ("quasi-steady", {}),
    ("columns", {"nozzle_length_m": None, "inlet_length_m": None}),
    ("columns, closure at rest", {"nozzle_length_m": None, "inlet_length_m": None,
                                  "valve_closure": "at_rest"}),
    ("tank water", {"tank_water_inertia": True, "spring_neutral_m": MID_STROKE}),
    ("columns + plate", {"nozzle_length_m": None, "inlet_length_m": None,
                         "plate_mass_kg": None}),
    ("all", {"nozzle_length_m": None, "inlet_length_m": None, "plate_mass_kg": None,
             "tank_water_inertia": True, "spring_neutral_m": None}),
    ("all, bare hull", {"nozzle_length_m": None, "inlet_length_m": None,
                        "plate_mass_kg": None, "tank_water_inertia": True,
                        "spring_neutral_m": None, "hull": "default"}),
    ("all, bare hull, no header", {"nozzle_length_m": None, "inlet_length_m": None,
                                   "plate_mass_kg": None, "tank_water_inertia": True,
                                   "spring_neutral_m": None, "tank_header_m": 0.0,
                                   "hull": "default"}),
)
#: The one key of a configuration that is not a tank field: the BEM database the row's hull
#: heaves with (its plate force the boat's).
HULL_KEY = "hull"
COLUMNS = ("configuration", "c_t_mode", "status", "cruise_speed_m_s", "periodic_speed_m_s",
           "c_t_N_m",
           "stroke_used_m", "absorbed_power_W", "iterations", "wall_time_s")


@dataclass(frozen=True)
class AblationSettings:
    """Mesh and iteration cap of the ablation's solves."""

    intervals: int = 60
    max_iter: int = 1000  #: the c_t-optimised "all" row at 40 intervals takes ~210
    c_t_max: float = 5.0e7  #: N/m
    #: wall-time limit of one row (solve and verification), s; a row past it is ``timeout``
    #: (the c_t = 0 "all" row, reached by continuation, took 200-300 s on a shared machine)
    row_time_limit_s: float | None = 60.0
    #: the labels of :data:`CONFIGURATIONS` solved (None: every one)
    configurations: tuple[str, ...] | None = None

    def selected(self) -> tuple[tuple[str, dict], ...]:
        """The configurations solved, in :data:`CONFIGURATIONS` order."""
        if self.configurations is None:
            return CONFIGURATIONS
        unknown = set(self.configurations) - {c for c, _ in CONFIGURATIONS}
        if unknown:
            raise ValueError(f"unknown ablation configurations: {sorted(unknown)}")
        return tuple(c for c in CONFIGURATIONS if c[0] in self.configurations)


def configured_boat(boat: Boat, changes: dict) -> Boat:
    """``boat`` with the quasi-steady tank plus ``changes`` (None = the field's default); a
    :data:`HULL_KEY` change swaps the BEM hull's database (the plate force kept; a hull that
    is not a BEM database is an :class:`InputError`)."""
    from wave_actuator_ocp.models.parameters import DEFAULT_PLATE_MASS
    changes = dict(changes)
    database = changes.pop(HULL_KEY, None)
    defaults = {"nozzle_length_m": None, "inlet_length_m": None,
                "plate_mass_kg": DEFAULT_PLATE_MASS, "spring_neutral_m": None}
    tank = dict(QUASI_STEADY)
    if changes.get("spring_neutral_m", 0.0) is None or "nozzle_length_m" in changes:
        tank["spring_neutral_m"] = None  # a stiff spring centres the plate (mid-stroke)
    for k, v in changes.items():
        tank[k] = defaults[k] if v is None else boat.tank.stroke / 2 if v == MID_STROKE else v
    if database is not None:  # the hull first: a body hull takes only its own tank
        boat = with_database(boat, database)
    return boat.with_tank(**tank)


def with_database(boat: Boat, database: str) -> Boat:
    """``boat`` with its BEM hull's database replaced by ``database`` (plate force kept)."""
    from dataclasses import replace

    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.models.hull import bem_hull, hydrodynamics_name
    if hydrodynamics_name(boat.hull) != "bem":
        raise InputError("hydrodynamics", f"bem for the hull {database!r}",
                         hydrodynamics_name(boat.hull))
    return replace(boat, hull=bem_hull(database, boat.water,
                                       plate_force=boat.hull.plate_force))


def run_ablation(boat: Boat, sea: Sea, out_dir: str | Path,
                 settings: AblationSettings = AblationSettings(),
                 start_speed: float = 0.0, progress: bool = False,
                 workers: int = 1) -> list[dict]:
    """Solve every configuration and c_t mode; write the files; return the rows.

    A row's speed, c_t*, stroke and power are given only when IPOPT converged and the periodic
    optimum is a cruise speed reached from ``start_speed`` (m/s; :mod:`ocp.reach`); otherwise
    its status says why (IPOPT's status, ``unreachable``, ``unstable``) and the figures are NaN.
    With ``progress`` each row prints one line when it is done; with ``workers`` > 1 the rows
    are solved that many at a time in worker processes (:func:`studies.executors.worker_pool`).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    specs = [(label, changes, mode, bounds) for label, changes in settings.selected()
             for mode, bounds in (("0", (0.0, 0.0)), ("optimised", (0.0, settings.c_t_max)))]
    rows: list[dict | None] = [None] * len(specs)
    done = 0

    def record(i: int, row: dict) -> None:
        nonlocal done
        rows[i], done = row, done + 1
        if progress:
            u = row["cruise_speed_m_s"]
            fig = f"U* = {u:.4f} m/s, c_t* = {row['c_t_N_m']:.3g} N/m" \
                if u == u else "no cruise speed"
            print(f"  [{done}/{len(specs)}] {row['configuration']}, c_t {row['c_t_mode']}: "
                  f"{row['status']}, {fig} ({row['wall_time_s']:.1f} s)", flush=True)

    if workers > 1 and len(specs) > 1:
        from concurrent.futures import as_completed

        from .executors import worker_pool
        with worker_pool(min(workers, len(specs))) as ex:
            futures = {ex.submit(ablation_row, boat, sea, *spec, settings, start_speed): i
                       for i, spec in enumerate(specs)}
            for f in as_completed(futures):
                record(futures[f], f.result())
    else:
        for i, spec in enumerate(specs):
            record(i, ablation_row(boat, sea, *spec, settings, start_speed))
    _write_csv(out / "ablation.csv", rows)
    _plot(out / "ablation.png", rows, sea, boat, settings)
    _report(out / "report.md", rows, sea, settings)
    return rows


def ablation_row(boat: Boat, sea: Sea, label: str, changes: dict, mode: str,
                 bounds: tuple[float, float], settings: AblationSettings,
                 start_speed: float = 0.0) -> dict:
    """One row: the configuration ``label`` (tank ``changes`` over the quasi-steady tank) with
    c_t in ``bounds`` (N/m; ``mode`` ``0`` or ``optimised``), solved within the row's time
    limit; its figures (:func:`result_row`) or a labelled failure."""
    from wave_actuator_ocp.limits import TaskTimeout, time_limit
    from wave_actuator_ocp.ocp.config import OcpConfig
    from wave_actuator_ocp.ocp.optimize import optimize
    t0 = time.perf_counter()
    limit = settings.row_time_limit_s
    try:
        with time_limit(limit):
            b = configured_boat(boat, changes).with_tank(stiffness=bounds[0])
            cfg = OcpConfig(intervals=settings.intervals, max_iter=settings.max_iter,
                            c_t_bounds=bounds)
            row = result_row(optimize(b, sea, cfg), start_speed)
    except TaskTimeout:
        row = failed_row("timeout")
    except Exception as exc:  # noqa: BLE001 - a failed row is a row, not a crash
        row = failed_row(error_status(exc))
    wall = time.perf_counter() - t0
    if limit is not None and wall >= limit and row["status"] != "optimal":
        row["status"] = "timeout"  # past the limit without a figure
    row.update(configuration=label, c_t_mode=mode, wall_time_s=wall)
    return row


def error_status(exc: BaseException) -> str:
    """The status of a row whose solve raised ``exc``: ``error: <type>: <message>`` (short,
    one line)."""
    text = " ".join(str(exc).split())
    name = "" if isinstance(exc, RuntimeError) and text else f"{type(exc).__name__}: "
    return f"error: {name}{text}"[:60]


def failed_row(status: str) -> dict:
    """A row without figures (NaN) and the given status."""
    return {"status": status, "cruise_speed_m_s": math.nan, "periodic_speed_m_s": math.nan,
            "c_t_N_m": math.nan, "stroke_used_m": math.nan, "absorbed_power_W": math.nan,
            "iterations": 0}


def verdict(res, start_speed: float = 0.0) -> dict:
    """The sweep's verdict (:func:`studies.solver._verdict`) on a converged result: ``verify``
    re-simulates the schedule (no surge run) and judges its reach from ``start_speed`` (m/s);
    ``status`` is ``optimal``, ``unverified`` (the simulator does not reproduce the optimum)
    the reach status (``unreachable``, ``unstable``) or ``local`` (below the paper rule)."""
    from wave_actuator_ocp.ocp.verify import pair_from_result, verify_pair
    from .solver import _verdict, local_if_below_rule
    res.initial_speed = start_speed
    check = verify_pair(pair_from_result(res), surge=False)
    return local_if_below_rule(_verdict({"checks": check.checks}), res)


def result_row(res, start_speed: float = 0.0) -> dict:
    """The figures of one ablation solve (an :class:`ocp.optimize.OptimizationResult`): the
    cruise speed and the rest only for an ``optimal`` verdict (converged, reproduced by the
    simulator and a cruise speed reached from ``start_speed``, :func:`verdict`);
    ``periodic_speed_m_s`` is the converged periodic optimum (T = R) whatever the verdict,
    NaN when IPOPT did not converge."""
    converged = bool(res.success and res.schedule is not None)
    status = verdict(res, start_speed)["status"] if converged else str(res.status)
    ok = status == "optimal"
    traj = res.trajectory
    return {"status": status,
            "cruise_speed_m_s": res.cruise_speed_m_s if ok else math.nan,
            "periodic_speed_m_s": res.cruise_speed_m_s if converged else math.nan,
            "c_t_N_m": res.c_t if ok else math.nan,
            "stroke_used_m": float(traj["zt"].max() - traj["zt"].min()) if ok else math.nan,
            "absorbed_power_W": res.absorbed_power_W if ok else math.nan,
            "iterations": res.iterations}


def _write_csv(path: Path, rows: list[dict]) -> None:
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([f"{r[c]:.6g}" if isinstance(r[c], float) else r[c] for c in COLUMNS])
    tmp.replace(path)


#: Short words for the statuses written on the placeholder bars.
_SHORT_STATUS = {"Maximum_Iterations_Exceeded": "max. iterations",
                 "Infeasible_Problem_Detected": "infeasible"}


def _status_word(status: str) -> str:
    """A status short enough to be written along a bar."""
    if status.startswith("error"):
        return "error"
    return _SHORT_STATUS.get(status, status.replace("_", " ")[:20])


def _plot_title(sea: Sea | None, boat: Boat | None,
                settings: AblationSettings | None) -> str:
    """What the chart shows: the quantity, the sea state and the model."""
    lines = ["Ablation of the hydraulic effects: cruise speed U* reached from the start"]
    if sea is not None:
        head = getattr(sea, "heading_deg", None)
        lines.append(f"regular wave H = {sea.height:g} m, f = {sea.frequency_hz:g} Hz"
                     + ("" if head is None else f", heading {head:g} deg"))
    what = []
    model = "consistent model"
    if boat is not None:
        from wave_actuator_ocp.models.hull import hydrodynamics_name
        model += (f", {hydrodynamics_name(boat.hull)} hydrodynamics, plate force "
                  f"{boat.hull.plate_force}")
    what.append(model)
    if settings is not None:
        what.append(f"{settings.intervals} intervals")
    return "\n".join(lines + ["; ".join(what)])


def _plot(path: Path, rows: list[dict], sea: Sea | None = None, boat: Boat | None = None,
          settings: AblationSettings | None = None):
    """Bars of the cruise speed per configuration and c_t mode, written to ``path``; returns
    the (bare) Figure. A row without a figure (timeout, unverified, not converged, ...) is a
    hatched grey placeholder over the full height with its status written on it, never a
    missing bar that would read as zero speed. The title names the sea state and model."""
    import textwrap

    from matplotlib.figure import Figure
    from matplotlib.patches import Patch, Rectangle
    from matplotlib.transforms import blended_transform_factory
    labels = [c for c, _ in CONFIGURATIONS if any(r["configuration"] == c for r in rows)]
    fig = Figure(figsize=(7.6, 4.6), layout="constrained")
    ax = fig.add_subplot()
    column = blended_transform_factory(ax.transData, ax.transAxes)  # x data, y 0..1
    width = 0.38
    def shown(r: dict) -> bool:
        v = r["cruise_speed_m_s"]
        return r["status"] == "optimal" and isinstance(v, float) and math.isfinite(v)

    top = max([r["cruise_speed_m_s"] for r in rows if shown(r)], default=1.0)
    for k, (mode, name) in enumerate((("0", "c_t = 0"), ("optimised", "c_t optimised"))):
        for i, c in enumerate(labels):
            row = next(r for r in rows if r["configuration"] == c and r["c_t_mode"] == mode)
            x, v = i + (k - 0.5) * width, row["cruise_speed_m_s"]
            if shown(row):
                ax.bar(x, v, width, color=f"C{k}", label=name)
                ax.text(x, v, f"{v:.3g}", ha="center", va="bottom", fontsize=7)
            else:  # the full height, so that it cannot be read as a speed
                ax.add_patch(Rectangle((x - 0.5 * width, 0.0), width, 1.0, transform=column,
                                       facecolor="0.92", edgecolor="0.55", hatch="//",
                                       linewidth=0.8))
                ax.text(x, 0.5, _status_word(str(row["status"])), transform=column,
                        rotation=90, ha="center", va="center", fontsize=8, color="0.15",
                        bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.0})
    handles, names = ax.get_legend_handles_labels()
    first = {n: h for h, n in zip(handles, names)}  # one entry per c_t mode
    handles, names = list(first.values()), list(first)
    if any(r["status"] != "optimal" for r in rows):
        handles.append(Patch(facecolor="0.92", edgecolor="0.55", hatch="//"))
        names.append("no figure claimed (status written)")
    fig.legend(handles, names, fontsize=8, loc="outside lower center", ncol=3)
    ax.set_xticks(range(len(labels)), [textwrap.fill(c, 14) for c in labels], fontsize=8)
    ax.set_ylabel("cruise speed U* (m/s)")
    ax.set_ylim(0.0, 1.3 * top)
    ax.set_title(_plot_title(sea, boat, settings), fontsize=9)
    from .plots import png_file
    png_file(fig, path, dpi=120)
    return fig


def _fmt(v) -> str:
    return "—" if isinstance(v, float) and math.isnan(v) else (f"{v:.4g}" if isinstance(
        v, float) else str(v))


#: What a status other than ``optimal`` means, for the report.
STATUS_NOTES = {
    "unreachable": "IPOPT converged, but the boat does not reach the periodic optimum from "
                   "the start speed (T < R somewhere on the way): not a cruise speed",
    "unstable": "IPOPT converged, but the periodic optimum is an unstable equilibrium "
                "(dT/dU >= dR/dU): not a cruise speed",
    "unverified": "IPOPT converged, but the event-driven simulator does not reproduce the "
                  "optimum within 1 % (`wave-ocp verify`): no figure is claimed",
    "local": "IPOPT converged on a cruise speed below the paper rule's, which the NLP could "
             "have taken: a local optimum, not the optimum",
    "Maximum_Iterations_Exceeded": "IPOPT stopped at the iteration limit",
    "timeout": "the row (solve and verification) ran past its wall-time limit "
               "(`AblationSettings.row_time_limit_s`)",
    "Infeasible_Problem_Detected": "IPOPT found no feasible point (in the relaxed problem or "
                                   "the bang-bang polish)",
}


def _limit_text(settings: AblationSettings) -> str:
    lim = settings.row_time_limit_s
    return "no time limit" if lim is None else f"{lim:g} s"


def _report(path: Path, rows: list[dict], sea: Sea,
            settings: AblationSettings = AblationSettings()) -> None:
    lines = ["# Ablation of the hydraulic effects", "",
             f"Sea state: H = {sea.height:g} m, f = {sea.frequency_hz:g} Hz; "
             f"{settings.intervals} collocation intervals, at most {settings.max_iter} IPOPT "
             f"iterations per solve and {_limit_text(settings)} per row. Each row is the periodic optimum (relaxed + bang-bang "
             "polish) with the effect on. U*, c_t*, stroke and P_abs are given only for status "
             "`optimal` (converged, re-simulated by `verify` within 1 % and a cruise speed "
             "reached from the start); `—` = no figure "
             "is claimed, the status says why. `periodic U` is a converged periodic optimum "
             "(T = R) whether or not the boat reaches it. With water columns a commanded "
             "closure stops a flowing column at once (its kinetic energy lost in the water "
             "hammer) unless the configuration says `closure at rest` (the valve then waits "
             "for the column to stop).", "",
             "| configuration | c_t | status | U* (m/s) | periodic U (m/s) | c_t* (N/m) | "
             "stroke used (m) | P_abs (W) |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['c_t_mode']} | {r['status']} | "
                     f"{_fmt(r['cruise_speed_m_s'])} | {_fmt(r['periodic_speed_m_s'])} | "
                     f"{_fmt(r['c_t_N_m'])} | {_fmt(r['stroke_used_m'])} | "
                     f"{_fmt(r['absorbed_power_W'])} |")
    bad = sorted({r["status"] for r in rows if r["status"] != "optimal"})
    if bad:
        n_bad = sum(r["status"] != "optimal" for r in rows)
        lines += ["", f"{n_bad} of {len(rows)} rows are not optimal figures:"]
        for st in bad:
            which = ", ".join(f"{r['configuration']} (c_t {r['c_t_mode']})" for r in rows
                              if r["status"] == st)
            note = STATUS_NOTES.get(st, "the solve failed" if st.startswith("error")
                                    else "IPOPT did not converge")
            lines.append(f"- `{st}`: {which}. {note}.")
        lines += ["", "The water-column OCP does not yet converge in every configuration "
                  "(ocp/README.md, \"Water columns: what the OCP finds\"); those rows are "
                  "left empty rather than filled with a speed the solver did not establish."]
    lines += ["", "![cruise speed per configuration](ablation.png)", ""]
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
