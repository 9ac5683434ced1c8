"""The real per-sea-state work of a sweep: optimise, write, verify, bound, summarise as a row.

Runs inside a worker (any process or Dask worker): the files are written to a local scratch
directory and returned as bytes, so the sweep's driver writes them (atomically) into ``DIR``.
Warm starts travel between processes as :class:`studies.warm.WarmStart` (the relaxed NLP
solution and/or the switching-time polish with its stage structure, plain arrays) and are
stored as ``warm_start.npz``; a whole-tank sea state re-solves its neighbour's polish instead
of running the check-valve seed (:func:`ocp.starts.optimize_whole_tank`).
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.metrics import wave_power_figures
from wave_actuator_ocp.ocp.objectives import get_objective
from wave_actuator_ocp.ocp.result import OcpWarmStart

from .bound import BoundSettings, bound_for, no_bound_note
from .study import SeaPoint, Study
from .tasks import Outcome, Task
from .warm import WarmStart, check_stages

MAX_FILE_BYTES = 5_000_000
VERIFY_SURGE = False  #: the surge run of ``verify`` is left to ``wave-ocp verify`` (time)
#: Per-sea-state PNGs (solution.png, verification.png): off, the study report draws heat maps
#: (``wave-ocp optimize`` / ``wave-ocp verify`` on a folder draw them).
PLOTS = False


def boat_for(point: SeaPoint, study: Study) -> Boat:
    """The boat of a sea state: the study's hydrodynamics and nozzle, the point's b_t and
    initial c_t."""
    return Boat(hull=study.hull_model()).with_tank(damping=point.damping,
                                                   stiffness=point.stiffness,
                                                   nozzle_radius=study.nozzle_radius_m,
                                                   **study.tank_changes())


def config_for(study: Study):
    """The :class:`ocp.config.OcpConfig` of a study."""
    return study.config


def _signature(config) -> tuple:
    """What a warm start must have been solved with to be taken: the transcription."""
    return (config.variant, config.intervals, config.degree, config.scheme, config.objective)


def _fits(nlp, sol) -> bool:
    """True if ``sol``'s x and multipliers have the sizes of ``nlp``'s variables and rows."""
    return (np.size(sol.x) == nlp.n_x and np.size(sol.lam_x) == nlp.n_x
            and np.size(sol.lam_g) == nlp.n_g)


def _reads_polish(boat: Boat, config) -> bool:
    """True if :func:`ocp.optimize.optimize` takes a neighbour's polish for this boat: only
    the whole tank's starts do (:func:`ocp.starts.optimize_whole_tank`, run for a tank with
    water columns, a bang-bang polish and ``starts`` other than ``relaxed``)."""
    return bool(boat.tank.inertial and config.bangbang and config.starts != "relaxed")


class _ShimWarm(OcpWarmStart):
    """The :class:`ocp.result.OcpWarmStart` of a neighbour's :class:`WarmStart`: its relaxed
    solution is handed out for the relaxed NLP of its structure when that NLP has been built
    in this process (by the solve asking for it; never built here, as the whole tank's starts
    do not ask), if the sizes fit."""

    def __init__(self, relaxed_structure: tuple, relaxed: Any = None, polish_nlp: Any = None,
                 polish: Any = None) -> None:
        super().__init__(relaxed=relaxed, polish_nlp=polish_nlp, polish=polish)
        self._relaxed_structure = relaxed_structure

    def relaxed_for(self, nlp):
        """The relaxed solution if ``nlp`` is the cached relaxed NLP of its structure."""
        from wave_actuator_ocp.ocp.transcription import cached_nlp
        if self.relaxed is None or nlp is not cached_nlp(*self._relaxed_structure):
            return None
        return self.relaxed if _fits(nlp, self.relaxed) else None


class _WarmShim:
    """Looks like an OptimizationResult to :func:`ocp.optimize.optimize` (its ``warm``).

    ``polish`` (with its stage structure ``polish_stages``) is taken only where it is read
    (:func:`_reads_polish`): the polish NLP of those stages is built (about 1 s in a fresh
    process, then cached; :func:`ocp.transcription.get_polish_nlp` with no mesh reuse, so
    the layout is the neighbour's) and the solution dropped if its sizes do not fit it.
    """

    def __init__(self, boat: Boat, config, relaxed: Any = None, polish: Any = None,
                 polish_stages: tuple | None = None) -> None:
        from wave_actuator_ocp.ocp.points import point_model
        from wave_actuator_ocp.ocp.transcription import get_polish_nlp
        model = point_model(boat, config.variant)
        structure = (model, ((config.intervals, None),), config.degree, config.scheme,
                     config.objective, False)
        pnlp = None
        if polish is not None and polish_stages is not None and _reads_polish(boat, config):
            pnlp = get_polish_nlp(model, polish_stages, config.degree, config.scheme,
                                  config.objective, fraction=0.0)
            if not _fits(pnlp, polish):
                pnlp = None
        self.warm = _ShimWarm(structure, relaxed, pnlp, polish if pnlp is not None else None)

    @property
    def empty(self) -> bool:
        """True if nothing in it can be used."""
        return self.warm.relaxed is None and self.warm.polish is None


def _warm_for(task: Task, boat: Boat, config) -> Any:
    """The warm start from a neighbour (None: a cold start): its relaxed solution (x and
    multipliers) for the relaxed NLP and, for the whole tank, its switching-time polish for
    the polish NLP of its stage structure (:func:`ocp.starts.optimize_whole_tank` re-solves
    it for this sea first). Refused: another transcription (:func:`_signature`), the paper
    variant, a polish whose stage structure is invalid (:func:`studies.warm.check_stages`;
    the relaxed part is still taken)."""
    w = task.warm_start
    if not isinstance(w, WarmStart) or w.nlp_signature != _signature(config) \
            or config.variant != "consistent":
        return None
    polish, stages = w.polish, None
    if polish is not None:
        try:
            stages = check_stages("polish_stages", w.polish_stages)
        except InputError:
            polish = None
    if w.relaxed is None and polish is None:
        return None
    shim = _WarmShim(boat, config, w.relaxed, polish, stages)
    return None if shim.empty else shim


def _export_warm(key: str, result: Any, config) -> WarmStart | None:
    """The warm start a solved sea state leaves its neighbours: its relaxed optimum and its
    final polish with the polish NLP's stage structure, each when there is one (None when
    there is neither, or the result is not an OCP's)."""
    warm = getattr(result, "warm", None)
    if not isinstance(warm, OcpWarmStart):
        return None
    relaxed, polish, stages = warm.relaxed, warm.polish, None
    if polish is not None:
        try:
            stages = check_stages("polish_stages", tuple(warm.polish_nlp.stages))
        except (InputError, AttributeError, TypeError):  # no NLP, or not a valve structure
            polish = None
    if relaxed is None and polish is None:
        return None
    return WarmStart(key, _signature(config), _strip(relaxed), _strip(polish), stages)


def _strip(sol: Any) -> Any:
    """A Solution without its ``extra`` (not plain data); anything else as it is."""
    if sol is None:
        return None
    try:
        return replace(sol, extra={})
    except TypeError:
        return sol


def _bound(boat: Boat, sea: SeaState, study: Study, achieved_speed: float) -> dict:
    """Bound columns (NaN for the paper variant)."""
    nan = math.nan
    out = {"upper_bound_speed_m_s": nan, "upper_bound_branch_speed_m_s": nan,
           "upper_bound_thrust_N": nan, "bound_stroke_use": nan}
    config = study.config
    if config.variant != "consistent":
        return out
    from .bound import bound_applies
    if not bound_applies(boat)[0]:  # not a bound for this tank model: none is reported
        return out
    bound = bound_for(get_objective(config.objective))
    if bound is None or (bound.at_fixed_speed and not math.isfinite(achieved_speed)):
        return out  # no bound for this objective (solve_one says so) / no speed to bound at
    r_max = config.nozzle_bounds[1] if config.optimize_nozzle else study.nozzle_radius_m
    st = BoundSettings(config.c_t_bounds[1], r_max, config.speed_bounds)
    b = bound.compute(boat, sea, achieved_speed, st)
    if bound.at_fixed_speed:
        # the column holds the bound of the objective's quantity (thrust N or power W)
        out.update(upper_bound_thrust_N=bound.value(b), bound_stroke_use=b.stroke_use)
    else:
        out.update(upper_bound_speed_m_s=b.speed_m_s, upper_bound_branch_speed_m_s=
                   b.branch_speed_m_s, upper_bound_thrust_N=b.thrust_N,
                   bound_stroke_use=b.stroke_use)
    return out


def _gap(ub: float, val: float) -> float:
    if not (math.isfinite(ub) and math.isfinite(val)) or ub <= 0:
        return math.nan
    return 100.0 * (ub - val) / ub


def _read_files(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir())
            if p.is_file() and p.stat().st_size <= MAX_FILE_BYTES}


def _verify(d: Path, tolerance: float, surge: bool) -> dict:
    """verify()'s report of the folder ``d`` (checks, passed)."""
    from wave_actuator_ocp.ocp.verify import verify
    return verify(d, tolerance, surge=surge, plot=PLOTS)


def _verdict(rep: dict) -> dict:
    """Row columns from a verification report: status, verified, errors, reach."""
    from wave_actuator_ocp.ocp.verify import counted
    checks = rep.get("checks", {})
    errs = [float(c["rel_error"]) for k, c in checks.items()
            if k != "reach" and counted(c) and isinstance(c.get("rel_error"), (int, float))
            and math.isfinite(c["rel_error"])]
    failed = [k for k, c in checks.items() if counted(c) and not c.get("ok", True)
              and k != "reach"]
    speed = float(checks.get("cruise_speed", {}).get("simulated_m_s", math.nan))
    row = {"verified": not failed, "verify_error": max(errs) if errs else math.nan,
           "simulated_speed_m_s": speed,
           "message": "verification failed: " + ", ".join(failed) if failed else ""}
    reach = checks.get("reach")
    if failed:
        row["status"] = "unverified"
    elif reach is not None and not reach.get("ok"):
        row["status"] = reach["status"]
        row["reached_speed_m_s"] = reach["reached_speed_m_s"]
        row["message"] = ("not a cruise speed: " + str(reach.get("note", "")))[:300]
    else:
        row["status"] = "optimal"
        if reach is not None:
            row["reached_speed_m_s"] = reach["reached_speed_m_s"]
    return row


def local_if_below_rule(row: dict, result) -> dict:
    """``row`` (a verdict) with an ``optimal`` status turned ``local`` when the paper rule,
    which the NLP could have taken, cruises faster (``metrics['below_paper_rule']``)."""
    if row.get("status") == "optimal" and result.metrics.get("below_paper_rule"):
        row = {**row, "status": "local",
               "message": (f"a local optimum: the paper rule cruises at "
                           f"{result.baseline_speed_m_s:.4g} m/s")}
    return row


def _mark_schedule(d: Path, rep: dict, status: str) -> None:
    """Write the sweep's verdict (status, reach from rest) into the folder's schedule.json."""
    import json
    p = d / "schedule.json"
    data = json.loads(p.read_text())
    data["status"] = status
    if "reach" in rep.get("checks", {}):
        data.setdefault("metrics", {})["reach"] = {
            k: v for k, v in rep["checks"]["reach"].items() if k not in ("ok", "note")}
    p.write_text(json.dumps(data, indent=2) + "\n")


def solve_one(task: Task) -> Outcome:
    """Optimise, write, verify and bound one sea state (the sweep's default worker)."""
    from wave_actuator_ocp.ocp.optimize import optimize, write_outputs
    p, study = task.point, task.study
    boat = boat_for(p, study)
    sea = SeaState(p.height_m, p.frequency_hz, p.heading_deg)
    config = config_for(study)
    result = optimize(boat, sea, config, warm_start=_warm_for(task, boat, config))
    figs = wave_power_figures(boat, sea)
    row: dict[str, Any] = {
        "status": result.status, "verified": False,
        "baseline_speed_m_s": result.baseline_speed_m_s,
        "incident_power_beam_W": figs["incident_power_beam_W"],
        "heave_limit_W": figs["heave_capture_limit_W"],
        "solve_time_s": result.solve_time_s, "iterations": float(result.iterations),
        "max_constraint_violation": result.max_constraint_violation,
    }
    with tempfile.TemporaryDirectory(prefix="wave-sweep-") as tmp:
        d = Path(tmp)
        write_outputs(result, d, plot=PLOTS)
        if result.success:
            free = not get_objective(study.objective).fixed_speed  # a cruise speed
            speed_obj = free and study.model == "consistent"
            row.update({"c_t_N_m": result.c_t, "nozzle_radius_m": result.nozzle_radius_m,
                        "mean_thrust_N": result.mean_thrust_N,
                        "resistance_N": result.resistance_N,
                        "absorbed_power_W": result.absorbed_power_W,
                        "capture_width_ratio": result.absorbed_power_W
                        / figs["incident_power_beam_W"]})
            if speed_obj:
                row["periodic_speed_m_s"] = result.cruise_speed_m_s
            elif not free:
                row["fixed_speed_m_s"] = result.cruise_speed_m_s
            else:  # paper variant: its crest-mean drag speed
                row["cruise_speed_m_s"] = result.cruise_speed_m_s
            rep = _verify(d, study.tolerance, VERIFY_SURGE)
            row.update(local_if_below_rule(_verdict(rep), result))
            if speed_obj and row["status"] == "optimal":
                row["cruise_speed_m_s"] = result.cruise_speed_m_s
            if not row["verified"] and not speed_obj:
                row["status"] = "unverified"
            if not free and result.mean_thrust_N < result.resistance_N:
                row["message"] = (row.get("message", "") + f" fixed speed not held: mean "
                                  f"thrust {result.mean_thrust_N:.4g} N < R "
                                  f"{result.resistance_N:.4g} N").strip()
            _mark_schedule(d, rep, row["status"])
        files = _read_files(d)
    u = row.get("cruise_speed_m_s", math.nan)
    objective = get_objective(config.objective)
    fixed_u = config.speed if config.speed is not None else result.cruise_speed_m_s
    row.update(_bound(boat, sea, study, fixed_u if objective.fixed_speed else u))
    if bound_for(objective) is None:  # say so: no gap, and not another objective's bound
        if config.variant == "consistent":
            row["message"] = "; ".join(m for m in (row.get("message", ""),
                                                   no_bound_note(objective)) if m)
    elif not objective.fixed_speed:
        # no cruise speed (a periodic optimum the boat does not reach): no gap
        row["gap_pct"] = _gap(row["upper_bound_speed_m_s"], u)
        row["branch_gap_pct"] = _gap(row["upper_bound_branch_speed_m_s"], u)
    elif result.success:
        row["gap_pct"] = _gap(row["upper_bound_thrust_N"], getattr(result, objective.bounded))
    warm = _export_warm(p.key, result, config) if result.success else None
    return Outcome({k: (float(v) if isinstance(v, np.floating) else v) for k, v in row.items()},
                   files, warm)
