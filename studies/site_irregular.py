"""The site study's irregular figure: every counted sea bin met as irregular realisations of
its sea state, the boat's check valves alone, with a spring given (not re-tuned).

Per sea bin (:func:`run_irregular`) the whole tank of the default boat (the site study's) is
simulated event by event (:func:`simulation.irregular_record.simulate_record`, ``policy``
None: both gates open, the check valves alone) in ``seeds`` realisations (seeds 1, 2, ...) of
the bin's JONSWAP sea, H_m0 and T_e of the bin with the site settings' gamma
(:meth:`models.spectra.SpectralSea.from_energy_period`, repeat period = record length), each
a record of ``duration_s`` s after the simulator's start-up ramp (:data:`RAMP_S`) and its
pilot (:data:`PILOT_S`, which settles the surge first), head seas, with two springs:

* ``adjustable``: the bin's own spring c_t,i* of the regular study (the adjustable figure);
* ``site_design``: the site design's spring.

Both start from the bin's regular optimum U_i* (the adjustable figure; :data:`START_SPEED_M_S`
where it has none). The spring is not re-tuned to the irregular sea, and the valves are not
timed: the figure is what the regular study's springs give when the boat meets the real sea
with its check valves.

A bin's figure is the mean of its realisations' mean speeds (distance / record length), and
its standard error sqrt(sum se_k^2) / n from the records' own standard errors (the
realisations are independent) or, with more than one realisation, their scatter
s / sqrt(n) where that is larger: on the shipped year's bins the scatter of three 600 s
realisations was 2-15 times the records' own standard errors, so one realisation's standard
error understates how far another seed may land. One realisation that fails (an exception, a
timeout, a speed that is not finite) makes the bin's figure NaN with the status named
(``seed k: error: ...``, ``seed k: timeout``, ``seed k: failed``); a bin whose spring is unknown (no adjustable spring, no site
design) is NaN too (``no spring: ...``). A site mean over bins with one missing is NaN and
names them (:func:`studies.site.site_mean`).

Files: one JSON file per sea bin, ``OUT/irregular/<bin>.json``, written atomically when the
bin's realisations are done. It holds every realisation with what it was simulated with (sea
state, gamma, record length, seed, spring, start speed, ramp, pilot). A resumed study keeps the
realisations whose settings match the present ones and simulates the others again — a file
from other settings (another record length, more seeds, another site design) is redone, not
refused, and the progress line says so; failed realisations are kept (their NaN) unless
``retry_failed``. The simulations run on the study's workers
(:func:`studies.executors.open_executor`) with a progress line and an ETA per bin.
"""
from __future__ import annotations

import json
import math
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wave_actuator_ocp import limits
from wave_actuator_ocp.jsonio import read_json_or_none
from wave_actuator_ocp.limits import TaskTimeout, time_limit
from wave_actuator_ocp.result_dir import atomic_write, hold_lock, run_scope
from wave_actuator_ocp.simulation.irregular_record import TANK_PILOT_S, TANK_RAMP_S, \
    simulate_record

from .executors import default_workers, open_executor
from .site_bins import bin_key, sea_bins, site_mean
from .progress import Progress, fmt_duration

if TYPE_CHECKING:  # pragma: no cover
    from wave_actuator_ocp.models.scatter import ScatterDiagram

    from .study import SeaPoint, Study

#: Folder of the per-bin files under the site study's output.
FOLDER = "irregular"
#: The two springs of a bin's figure, in the files' and the columns' order.
VARIANTS = ("adjustable", "site_design")
#: The spectrum of a bin's sea (the shape the buoy periods were converted with).
SPECTRUM = "jonswap"
#: Start speed where a bin has no regular optimum, m/s.
START_SPEED_M_S = 0.05
#: Start-up ramp and surge pilot of each record, s (the whole tank simulator's defaults,
#: excluded from the statistics).
RAMP_S, PILOT_S = TANK_RAMP_S, TANK_PILOT_S
#: Typical wall time per simulated second of the whole tank with its check valves, s/s (a
#: 600 s record with its ramp and pilot, 740 s simulated: 3.1 s mean over the shipped year's
#: 68 records on one loaded core, 3.9-7.9 s for the steepest bins), rounded up.
TYPICAL_WALL_PER_SIM_S = 0.006
#: Version of the per-bin file.
FORMAT = 1
#: What a realisation's figures depend on (:meth:`Job.identity`): a kept one matches in all.
IDENTITY_FIELDS = ("spectrum", "hm0_m", "te_s", "gamma", "seed", "duration_s", "c_t_N_m",
                   "start_speed_m_s", "ramp_s", "pilot_s", "policy")


@dataclass(frozen=True)
class Job:
    """One realisation to simulate: the bin's sea (H_m0 m, T_e s, gamma, seed, record length
    s), the spring c_t (N/m), the start speed (m/s), the wall-time limit (s); ``point`` and
    ``study`` give the boat (:func:`studies.solver.boat_for`)."""

    key: str
    hm0_m: float
    te_s: float
    gamma: float
    seed: int
    duration_s: float
    c_t_N_m: float
    start_speed_m_s: float
    timeout_s: float | None
    point: "SeaPoint"
    study: "Study"

    def identity(self) -> dict:
        """What the realisation's figures depend on (a kept one must match it exactly)."""
        return {"spectrum": SPECTRUM, "hm0_m": self.hm0_m, "te_s": self.te_s,
                "gamma": self.gamma, "seed": self.seed, "duration_s": self.duration_s,
                "c_t_N_m": self.c_t_N_m, "start_speed_m_s": self.start_speed_m_s,
                "ramp_s": RAMP_S, "pilot_s": PILOT_S, "policy": "check valves"}


def _ident_key(identity: dict) -> str:
    return json.dumps(identity, sort_keys=True)


def simulate_job(job: Job) -> dict:
    """Simulate one realisation (worker entry; never raises): its identity, ``status``
    (``ok``, ``failed``, ``timeout``, ``error: ...``), the mean speed and its standard error
    (m/s, NaN unless ok), the capture width (m), the energy audit's relative balance error
    and the wall time (s)."""
    from wave_actuator_ocp.models.spectra import SpectralSea  # noqa: PLC0415

    from .solver import boat_for  # noqa: PLC0415
    t0 = time.perf_counter()
    out: dict[str, Any] = {**job.identity(), "status": "error", "mean_speed_m_s": math.nan,
                           "mean_speed_stderr_m_s": math.nan, "capture_width_m": math.nan,
                           "balance_error_rel": math.nan, "message": ""}
    try:
        with time_limit(job.timeout_s):
            boat = boat_for(job.point, job.study).with_tank(stiffness=job.c_t_N_m)
            sea = SpectralSea.from_energy_period(SPECTRUM, job.hm0_m, job.te_s,
                                                 gamma=job.gamma, seed=job.seed,
                                                 duration_s=job.duration_s)
            res = simulate_record(boat, sea, None, speed=job.start_speed_m_s,
                                  duration=job.duration_s, ramp_s=RAMP_S, pilot_s=PILOT_S)
        s = res.summary
        u = _float(s.get("mean_speed_m_s"))
        out.update(status="ok" if math.isfinite(u) else "failed", mean_speed_m_s=u,
                   mean_speed_stderr_m_s=_float(s.get("mean_speed_stderr_m_s")),
                   capture_width_m=_float(s.get("capture_width_m")),
                   balance_error_rel=_float((s.get("energy_audit") or {})
                                            .get("balance_error_rel")))
        if not math.isfinite(u):
            out["message"] = f"mean speed {u!r}"
    except TaskTimeout as exc:
        out.update(status="timeout", message=str(exc)[:300])
    except Exception as exc:  # noqa: BLE001 - a failed realisation is a record, not a crash
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        out.update(status=f"error: {type(exc).__name__}", message=tb[:300])
    out["wall_time_s"] = time.perf_counter() - t0
    if job.timeout_s and out["wall_time_s"] >= job.timeout_s and out["status"] != "ok":
        out["status"] = "timeout"
    return out


def _float(v: object) -> float:
    try:
        return float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


@dataclass
class Figures:
    """One spring kind's irregular figure over the sea bins (bin key -> value)."""

    name: str
    speeds: dict[str, float] = field(default_factory=dict)  #: mean speed, m/s (NaN: none)
    stderr: dict[str, float] = field(default_factory=dict)  #: its standard error, m/s
    statuses: dict[str, str] = field(default_factory=dict)
    springs: dict[str, float] = field(default_factory=dict)  #: c_t, N/m
    site_mean_m_s: float = math.nan
    missing: list[str] = field(default_factory=list)


@dataclass
class IrregularResult:
    """The irregular figures of a site: per spring kind, the record length (s), the number
    of realisations, the JONSWAP gamma, the realisations simulated in this run and kept from
    an earlier one, the bins redone (their file was from other settings), the largest
    energy-audit balance error (relative), the wall time (s)."""

    duration_s: float
    seeds: int
    gamma: float
    adjustable: Figures
    site_design: Figures
    simulated: int
    kept: int
    redone_bins: list[str]
    max_balance_error_rel: float
    wall_time_s: float

    def figures(self, variant: str) -> Figures:
        return self.adjustable if variant == "adjustable" else self.site_design


def _combine(reals: list[dict]) -> tuple[float, float, str, float]:
    """(mean speed, standard error, status, seed spread) of a bin's realisations, m/s: NaN
    and the first failure's status when one failed. The standard error is the records' own
    combined, sqrt(sum se_k^2) / n, or with n > 1 the realisations' scatter s / sqrt(n) where
    that is larger (the seed spread, returned too)."""
    bad = [r for r in reals if r["status"] != "ok"]
    if bad:
        r = bad[0]
        status = f"seed {r['seed']}: {r['status']}"
        return math.nan, math.nan, status + (f" ({r['message']})" if r.get("message") else ""), \
            math.nan
    n = len(reals)
    u = [r["mean_speed_m_s"] for r in reals]
    mean = sum(u) / n
    own = math.sqrt(sum(r["mean_speed_stderr_m_s"] ** 2 for r in reals)) / n
    spread = math.sqrt(sum((x - mean) ** 2 for x in u) / (n - 1) / n) if n > 1 else math.nan
    return mean, (max(own, spread) if n > 1 else own), "ok", spread


def _bin_jobs(key: str, b, point, study, springs: dict[str, float], start: float,
              duration_s: float, seeds: int, gamma: float, timeout_s: float | None
              ) -> dict[str, list[Job]]:
    """Per spring kind with a spring, the bin's realisations."""
    return {v: [Job(key, float(b.hm0_m), float(b.te_s), float(gamma), s, float(duration_s),
                    float(c), float(start), timeout_s, point, study)
                for s in range(1, seeds + 1)]
            for v, c in springs.items() if math.isfinite(c) and c > 0}


def _read_kept(path: Path, retry_failed: bool) -> tuple[dict[str, dict], bool]:
    """The realisations of a bin's earlier file by identity (failed ones dropped with
    ``retry_failed``), and whether the file was there."""
    old = read_json_or_none(path)
    if not isinstance(old, dict) or old.get("format") != FORMAT:
        return {}, path.exists()
    kept = {}
    for r in old.get("realisations", []):
        if not isinstance(r, dict) or (retry_failed and r.get("status") != "ok"):
            continue
        ident = {k: r.get(k) for k in IDENTITY_FIELDS}
        kept[_ident_key(ident)] = {**r, "mean_speed_m_s": _float(r.get("mean_speed_m_s")),
                                   "mean_speed_stderr_m_s":
                                       _float(r.get("mean_speed_stderr_m_s"))}
    return kept, True


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json_safe(v) for v in x]
    return x


def _bin_record(key: str, b, jobs: dict[str, list[Job]], done: dict[str, dict],
                springs: dict[str, float], why: dict[str, str]) -> dict:
    """A bin's file: its sea state, per spring kind the figure and its realisations."""
    variants, reals = {}, []
    for v in VARIANTS:
        if v not in jobs:
            variants[v] = {"c_t_N_m": springs.get(v, math.nan), "status": why[v],
                           "mean_speed_m_s": math.nan, "mean_speed_stderr_m_s": math.nan}
            continue
        rs = [done[_ident_key(j.identity())] for j in jobs[v]]
        mean, se, status, spread = _combine(rs)
        variants[v] = {"c_t_N_m": jobs[v][0].c_t_N_m, "start_speed_m_s":
                       jobs[v][0].start_speed_m_s, "status": status, "mean_speed_m_s": mean,
                       "mean_speed_stderr_m_s": se, "seed_spread_stderr_m_s": spread,
                       "seeds": [j.seed for j in jobs[v]]}
        reals += [r for r in rs if r not in reals]
    return _json_safe({"format": FORMAT, "key": key, "hm0_m": b.hm0_m, "te_s": b.te_s,
                       "probability": b.probability, "variants": variants,
                       "realisations": reals})


@dataclass
class _BinPlan:
    """A bin's work: its row, per spring kind its realisations, the springs (N/m), why a
    kind has none, the realisations left to simulate, whether a file was there."""

    bin: Any
    jobs: dict[str, list[Job]]
    springs: dict[str, float]
    why: dict[str, str]
    todo: list[Job]
    existed: bool


def _plan_line(n_bins: int, kept_bins: int, todo: int, duration_s: float, seeds: int,
               slots: int) -> str:
    per = TYPICAL_WALL_PER_SIM_S * (duration_s + RAMP_S + PILOT_S)
    n = max(1, min(slots, todo))
    head = (f"site: irregular seas, check valves: {n_bins} sea bins x 2 springs x {seeds} "
            f"realisation{'s' if seeds > 1 else ''} of {duration_s:g} s")
    if kept_bins:
        head += f" ({kept_bins} bins kept from before)"
    if not todo:
        return head + ": nothing to simulate"
    return (f"{head}: {todo} to simulate, about {fmt_duration(todo * per / n)} ({todo} x "
            f"~{per:.2g} s / {n} worker{'s' if n > 1 else ''})")


@run_scope()
def run_irregular(diagram: "ScatterDiagram", out: str | Path, study: "Study",
                  adjustable: dict[str, float], adjustable_springs: dict[str, float],
                  adjustable_statuses: dict[str, str], site_spring: float | None,
                  duration_s: float, seeds: int, gamma: float, timeout_s: float | None = None,
                  workers: int | None = 1, dask: str | None = None, progress: bool = True,
                  retry_failed: bool = False) -> IrregularResult:
    """The irregular figures of the site's sea bins (module text) into ``out/irregular/``.

    Parameters
    ----------
    diagram : ScatterDiagram
        The site's bins (:func:`studies.site.sea_bins` in order, keys ``bin000`` ...).
    out : path
        The site study's folder.
    study : Study
        The regular study of the bins (its boat; :func:`studies.site.bin_study`).
    adjustable, adjustable_springs, adjustable_statuses : dict
        Per bin key the regular optimum U_i* (m/s, the start speed), c_t,i* (N/m) and its
        status.
    site_spring : float or None
        The site design's c_t, N/m (None: no site design).
    duration_s : float
        Record length of each realisation after its ramp and pilot, s.
    seeds : int
        Realisations per bin and spring (seeds 1 .. seeds).
    gamma : float
        JONSWAP peak enhancement of the bins' seas, -.
    timeout_s : float or None
        Wall-time limit per realisation, s.
    workers, dask
        Where the realisations run (:func:`studies.executors.open_executor`).
    retry_failed : bool
        Simulate again the realisations that failed in an earlier run (kept otherwise).
    """
    t0 = time.perf_counter()
    folder = Path(out) / FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    hold_lock(folder, "site irregular")
    bins = sea_bins(diagram)
    points = {p.key: p for p in study.sea_points}
    plans, done, redone, kept_bins = {}, {}, [], 0
    for i, b in enumerate(bins):
        key = bin_key(i)
        springs = {"adjustable": adjustable_springs.get(key, math.nan),
                   "site_design": math.nan if site_spring is None else float(site_spring)}
        why = {"adjustable": "no spring: the regular solve is "
                             f"{adjustable_statuses.get(key, 'missing')}",
               "site_design": "no spring: no site design"}
        u0 = adjustable.get(key, math.nan)
        start = u0 if math.isfinite(u0) and u0 > 0 else START_SPEED_M_S
        jobs = _bin_jobs(key, b, points[key], study, springs, start, duration_s, seeds,
                         gamma, timeout_s)
        kept, existed = _read_kept(folder / f"{key}.json", retry_failed)
        need = {_ident_key(j.identity()): j for js in jobs.values() for j in js}
        for ident in need:
            if ident in kept:
                done[ident] = kept[ident]
        todo = [j for ident, j in need.items() if ident not in kept]
        if existed and todo:
            redone.append(key)
        elif existed:
            kept_bins += 1
        plans[key] = _BinPlan(b, jobs, springs, why, todo, existed)
    n_todo = sum(len(p.todo) for p in plans.values())
    results = _simulate_all(plans, done, folder, workers, dask, progress, n_todo, kept_bins,
                            duration_s, seeds)
    figs = {v: Figures(v) for v in VARIANTS}
    worst = 0.0
    for key, rec in results.items():
        for v in VARIANTS:
            x = rec["variants"][v]
            figs[v].speeds[key] = _float(x["mean_speed_m_s"])
            figs[v].stderr[key] = _float(x["mean_speed_stderr_m_s"])
            figs[v].statuses[key] = x["status"]
            figs[v].springs[key] = _float(x["c_t_N_m"])
        for r in rec["realisations"]:
            e = _float(r.get("balance_error_rel"))
            worst = max(worst, abs(e)) if math.isfinite(e) else worst
    for f in figs.values():
        f.site_mean_m_s, f.missing = site_mean(diagram, f.speeds)
    return IrregularResult(duration_s, seeds, gamma, figs["adjustable"], figs["site_design"],
                           n_todo, len(done) - n_todo, redone, worst, time.perf_counter() - t0)


def _simulate_all(plans: dict[str, _BinPlan], done: dict[str, dict], folder: Path, workers: int | None,
                  dask: str | None, progress: bool, n_todo: int, kept_bins: int,
                  duration_s: float, seeds: int) -> dict[str, dict]:
    """Run the realisations left (as many in flight as the executor has slots), write each
    bin's file once its realisations are done; returns every bin's record by key."""
    records: dict[str, dict] = {}
    left = {key: {_ident_key(j.identity()) for j in p.todo} for key, p in plans.items()}
    queue = [(key, j) for key, p in plans.items() for j in p.todo]
    prog = None

    def finish(key: str) -> None:
        plan = plans[key]
        jobs, todo, existed = plan.jobs, plan.todo, plan.existed
        rec = _bin_record(key, plan.bin, jobs, done, plan.springs, plan.why)
        path = folder / f"{key}.json"
        if todo or not existed or read_json_or_none(path) != rec:  # e.g. fewer seeds now
            atomic_write(path, json.dumps(rec, indent=2, allow_nan=False))
        records[key] = rec
        if prog is not None and todo:
            n_need = len({_ident_key(j.identity()) for js in jobs.values() for j in js})
            redone = (f" ({n_need - len(todo)} of {n_need} realisations kept; the file's "
                      "settings differ, the others redone)") if existed else ""
            prog.update(key, _status_word(rec), _detail(rec) + redone)

    for key in [k for k, s in left.items() if not s]:  # nothing to simulate
        finish(key)
    if progress:
        print(_plan_line(len(plans), kept_bins, n_todo, duration_s, seeds,
                         default_workers() if workers is None else workers), flush=True)
        if queue:
            prog = Progress(len(plans), len(records))
    if queue:
        with open_executor(workers, dask) as (ex, slots):
            running: dict = {}
            while queue or running:
                limits.check()
                while queue and len(running) < slots:
                    key, job = queue.pop(0)
                    running[ex.submit(simulate_job, job)] = (key, job)
                finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
                for fut in finished:
                    key, job = running.pop(fut)
                    try:
                        r = fut.result()
                    except Exception as exc:  # noqa: BLE001 - a lost worker, pickling, ...
                        r = {**job.identity(), "status": f"error: {type(exc).__name__}",
                             "message": f"{exc}"[:300], "mean_speed_m_s": math.nan,
                             "mean_speed_stderr_m_s": math.nan}
                    ident = _ident_key(job.identity())
                    done[ident] = r
                    left[key].discard(ident)
                    if not left[key]:
                        finish(key)
    if prog is not None:
        prog.close()
    return {key: records[key] for key in plans}


def _status_word(rec: dict) -> str:
    sts = [rec["variants"][v]["status"] for v in VARIANTS]
    return "ok" if all(s == "ok" for s in sts) else "missing"


def _detail(rec: dict) -> str:
    parts = []
    for v, short in zip(VARIANTS, ("adjustable", "site")):
        x = rec["variants"][v]
        u = _float(x["mean_speed_m_s"])
        parts.append(f"{short} U={u:.4g} m/s" if math.isfinite(u) else f"{short} {x['status']}")
    return ", ".join(parts)


__all__ = ["run_irregular", "simulate_job", "IrregularResult", "Figures", "Job", "FOLDER",
           "VARIANTS", "START_SPEED_M_S"]
