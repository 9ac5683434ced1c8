"""Sweeps over spectral sea states (H_m0, T_e or T_p): a causal valve law simulated in each.

The study (the ``[sea]`` table of a study TOML) is :mod:`studies.spectral_study`. Each sea
state is simulated in every realisation by :func:`simulation.irregular_record.simulate_record`
with the study's tank: the whole tank (the default boat's: water columns, plate mass, tank
water) event by event, or ``tank = "quasi-steady"`` on the fixed-step simulator. The law keeps
its default parameters, or (``tune_evals`` > 0) is tuned per sea state by
:func:`simulation.tuning.tune_policy` -- with the whole tank the spring c_t with it -- and
then simulated, with the tuned spring, in every realisation. Its row names the ``tank`` and
the spring ``c_t_N_m`` it ran with and holds the mean speed over the realisations with its
standard error, the IEC figures (``hm0_m``, ``te_s``, ``tp_s``, ``energy_flux_W_per_m``), the
mean absorbed power and the capture width ``capture_width_m`` = P / J with ``capture_width_ratio`` = P / (J B). Statuses:
``simulated`` (every realisation ran), ``breaking`` (H_m0 / lambda_p >= 0.1, not simulated),
``error`` (exception, see ``message``; also a sea state with more than the study's
``max_unresolved_energy`` of its m0 met above the frequencies a BEM hull resolves at the start
speed), ``timeout`` (past the wall-time limit). A BEM hull meets each realisation cut to that
range (:func:`models.hull.resolve_irregular`); the row's ``energy_fraction_cut`` says how much
of m0 went, ``left_resolved_range`` whether a realisation's mean speed took the boat past the
speed up to which the kept components are resolved. Sea states run on local processes or Dask
as regular sweeps do. Results go through :class:`studies.store.ResultStore`: atomic
per-state folders, kill-safe resume; the study's settings hold the tank (its model and every
field), so a folder of one tank's rows is never resumed with another.
"""
from __future__ import annotations

import json
import math
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

from wave_actuator_ocp.jsonio import json_default
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.result_dir import TMP_PREFIX, run_scope

from .matrix import atomic_write, to_csv
from .spectral_study import SpectralPoint, SpectralStudy, parse_spectral_study, \
    spectral_study
from .store import ResultStore

#: Columns of a spectral sweep's matrix.csv. ``H_m`` = H_m0 and ``T_s`` = the requested T_e
#: (the heat maps' axes); ``te_s`` is that of the discretised spectrum (bins and cut-offs).
SPECTRAL_COLUMNS = (
    "key", "spectrum", "hm0_m", "te_s", "tp_s", "gamma", "heading_deg", "H_m", "T_s",
    "status", "policy", "tank", "c_t_N_m", "realisations", "components", "duration_s",
    "mean_speed_m_s",
    "mean_speed_stderr_m_s", "energy_flux_W_per_m", "absorbed_power_W", "capture_width_m",
    "capture_width_ratio", "characteristic_width_m", "hm0_realised_m", "energy_fraction_cut",
    "left_resolved_range", "wall_time_s", "message",
)


# --------------------------------------------------------------------------- one sea state
def base_row(p: SpectralPoint) -> dict:
    """The sea-state columns known before simulating."""
    return {"key": p.key, "spectrum": p.spectrum, "heading_deg": p.heading_deg,
            "hm0_m": p.hm0_m, "H_m": p.hm0_m,
            ("te_s" if p.period_kind == "te" else "tp_s"): p.period_s,
            "T_s": p.period_s if p.period_kind == "te" else math.nan}


def record_summary(boat, sea, cut, policy, sim: dict) -> dict:
    """The summary of ``policy`` in ``sea`` (already as the hull meets it, ``cut`` the cut
    made) from :data:`simulation.irregular.DEFAULT_SPEED_M_S` with ``boat``'s tank
    (:func:`simulation.irregular_record.simulate_record`, the record settings ``sim``); the
    whole tank's gets the resolved-range keys the fixed-step simulator's has
    (:func:`models.hull.resolved_range_report`), as ``wave-ocp simulate`` gives them."""
    from wave_actuator_ocp.models.hull import resolved_range_report  # noqa: PLC0415
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S  # noqa: PLC0415
    from wave_actuator_ocp.simulation.irregular_record import simulate_record  # noqa: PLC0415
    s = simulate_record(boat, sea, policy, speed=DEFAULT_SPEED_M_S, **sim).summary
    if boat.tank.inertial:
        s.update(resolved_range_report(boat.hull, sea, cut, s["mean_speed_m_s"]))
    return s


def simulate_state(p: SpectralPoint, study: SpectralStudy) -> tuple[dict, dict[str, bytes]]:
    """Simulate sea state ``p`` in every realisation with the study's tank (the law tuned
    first when ``study.tune_evals``: with the whole tank its spring too); returns its row and
    its files."""
    from wave_actuator_ocp.models.hull import resolve_irregular  # noqa: PLC0415
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S, RESOLVED_KEYS, \
        _capture_width  # noqa: PLC0415
    from wave_actuator_ocp.simulation.irregular_io import sea_csv_text  # noqa: PLC0415
    from wave_actuator_ocp.simulation.laws import Policy  # noqa: PLC0415
    boat = study.boat()
    try:
        seas = [p.sea(s, study.duration_s, study.components) for s in study.seeds]
    except InputError as exc:
        if "lambda_p" not in exc.allowed:
            raise
        return {**base_row(p), "status": "breaking", "message": str(exc)[:300]}, {}
    # None: the simulator's own ramp and pilot (the whole tank's or the fixed-step one's)
    sim = {"ramp_s": study.ramp_s, "pilot_s": study.pilot_s,
           "max_unresolved_energy": study.max_unresolved_energy}
    # the realisations as the hull meets them from the start speed (sea_seed<N>.csv too)
    met = [resolve_irregular(boat.hull, sea, DEFAULT_SPEED_M_S, study.max_unresolved_energy)
           for sea in seas]
    seas = [sea for sea, _ in met]
    policy = Policy.make(study.policy)
    tuning = None
    if study.tune_evals:
        from wave_actuator_ocp.simulation.tuning import tune_policy  # noqa: PLC0415
        tuning = tune_policy(boat, seas[0], study.policy, count=len(seas),
                             duration_s=study.duration_s, max_evals=study.tune_evals, **sim)
        policy = tuning.policy
        boat = tuning.boat_for(boat)  # the tuned spring (the whole tank's; else the boat's)
    summaries = [record_summary(boat, sea, cut, policy, sim) for sea, cut in met]
    n = len(summaries)
    speeds = [s["mean_speed_m_s"] for s in summaries]
    ses = [s["mean_speed_stderr_m_s"] for s in summaries]
    power = sum(s["absorbed_power_W"] for s in summaries) / n
    fig = summaries[0]["sea_state"]  # the spectrum's figures: the same in every realisation
    row = {**base_row(p), "status": "simulated", "policy": study.policy, "tank": study.tank,
           "c_t_N_m": float(boat.tank.stiffness), "realisations": n,
           "components": fig.get("components"), "duration_s": study.duration_s,
           "te_s": fig["te_s"], "tp_s": fig["tp_s"],
           "T_s": p.period_s if p.period_kind == "te" else fig["te_s"],
           "gamma": fig.get("gamma"),
           "mean_speed_m_s": sum(speeds) / n,
           "mean_speed_stderr_m_s": math.sqrt(sum(se * se for se in ses)) / n,
           "energy_flux_W_per_m": fig["energy_flux_W_per_m"],
           "hm0_realised_m": sum(s["sea_state"]["hm0_realised_m"] for s in summaries) / n,
           **_capture_width(power, fig, boat)}
    if "energy_fraction_cut" in summaries[0]:  # a BEM hull (the same bins in every one)
        row["energy_fraction_cut"] = max(s["energy_fraction_cut"] for s in summaries)
        row["left_resolved_range"] = any(s["left_resolved_range"] for s in summaries)
    detail = {"row": row, "tank": summaries[0]["tank"], "tank_parameters": asdict(boat.tank),
              "policy": policy.as_dict(),
              "tuning": None if tuning is None else tuning.as_dict(),
              "realisations": [{k: s[k] for k in ("sea_state", "mean_speed_m_s",
                                                  "mean_speed_stderr_m_s", "absorbed_power_W",
                                                  "capture_width_m", "capture_width_ratio",
                                                  "energy_audit", "duration_s", "ramp_s",
                                                  "pilot_s") + RESOLVED_KEYS if k in s}
                             for s in summaries]}
    files = {"summary.json": json.dumps(detail, indent=1, default=json_default).encode()}
    for seed, sea in zip(study.seeds, seas):
        files[f"sea_seed{seed}.csv"] = sea_csv_text(sea.components).encode()
    return row, files


# --------------------------------------------------------------------------- the sweep
@dataclass
class SpectralSummary:
    """What :func:`run_spectral_sweep` did."""

    out_dir: Path
    total: int
    reused: int
    solved: int
    statuses: dict[str, int]
    wall_time_s: float


class SpectralStore(ResultStore):
    """The results directory (:class:`studies.store.ResultStore`) with the spectral columns
    in ``matrix.csv``."""

    def write_matrix(self) -> None:
        """Rewrite ``matrix.csv`` from the committed rows, in study order."""
        big = len(self.order)
        rows = sorted(self.rows.values(),
                      key=lambda r: (self.order.get(r["key"], big), r["key"]))
        atomic_write(self.dir / "matrix.csv", to_csv(rows, SPECTRAL_COLUMNS))

    def map_columns(self) -> tuple[str, ...]:
        """Columns of the spectral report's heat maps (``<column>.png``)."""
        return tuple(m[0] for m in MAPS)


def spectral_task(simulate: Callable, p: SpectralPoint, study: SpectralStudy,
                  timeout_s: float | None = None) -> tuple[dict, dict[str, bytes]]:
    """Worker entry: (row, files) of one sea state; an exception is an ``error`` row, a run
    past ``timeout_s`` (s; local runs) a ``timeout`` row."""
    from .sweep import TaskTimeout, time_limit
    t = time.perf_counter()
    try:
        with time_limit(timeout_s):
            row, files = simulate(p, study)
    except TaskTimeout as exc:
        row, files = {**base_row(p), "status": "timeout", "message": str(exc)}, {}
    except Exception as exc:  # noqa: BLE001 - a failed sea state is a row, not a crash
        msg = traceback.format_exception_only(type(exc), exc)[-1].strip()
        row, files = {**base_row(p), "status": "error", "message": msg[:300]}, {}
    row["key"] = p.key
    row["wall_time_s"] = time.perf_counter() - t
    return row, files


@run_scope()  # out_dir is locked for the run (studies/store.py)
def run_spectral_sweep(study: SpectralStudy, out_dir: str | Path, retry_failed: bool = False,
                       simulate: Callable = simulate_state,
                       store_cls: type[SpectralStore] = SpectralStore,
                       progress: bool = True, workers: int | None = 1, dask: str | None = None,
                       timeout_s: float | None = None) -> SpectralSummary:
    """Simulate every sea state of ``study`` into ``out_dir`` (resumable).

    Finished sea states are kept (``error`` and ``timeout`` rows too, unless
    ``retry_failed``); each new one is committed atomically as soon as it is done.
    ``simulate(point, study) -> (row, files)`` does the work (a module-level function when
    ``workers`` > 1 or with ``dask``: it runs in other processes); ``store_cls`` is the result
    store (crash tests subclass it). ``workers``/``dask`` choose the executor as for regular
    sweeps (:func:`studies.executors.open_executor`); ``timeout_s`` limits each sea state.
    """
    from concurrent.futures import FIRST_COMPLETED, wait

    from .executors import check_executor, open_executor
    t0 = time.perf_counter()
    check_executor(workers, dask)  # before anything is written
    store = store_cls(out_dir, study)
    done = store.open()
    keep = {k for k, r in done.items()
            if not (retry_failed and r.get("status") in ("error", "timeout"))}
    todo = [p for p in study.sea_points if p.key not in keep]
    reused, solved, total = len(study.sea_points) - len(todo), 0, len(study.sea_points)
    if todo:
        with open_executor(workers, dask) as (ex, slots):
            queue, running = list(todo), {}
            while queue or running:
                while queue and len(running) < slots:
                    p = queue.pop(0)
                    running[ex.submit(spectral_task, simulate, p, study, timeout_s)] = p
                finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
                for fut in finished:
                    p = running.pop(fut)
                    try:
                        row, files = fut.result()
                    except Exception as exc:  # noqa: BLE001 - worker lost, pickling, ...
                        row = {**base_row(p), "key": p.key, "status": "error",
                               "message": f"{type(exc).__name__}: {exc}"[:300]}
                        files = {}
                    store.commit(p.key, row, files)
                    solved += 1
                    if progress:
                        sp = row.get("mean_speed_m_s")
                        extra = f" {sp:.4f} m/s" if isinstance(sp, float) else ""
                        print(f"[{reused + solved}/{total}] {p.key}: {row['status']}{extra}",
                              flush=True)
    statuses: dict[str, int] = {}
    for r in store.rows.values():
        statuses[str(r.get("status"))] = statuses.get(str(r.get("status")), 0) + 1
    return SpectralSummary(Path(out_dir), total, reused, solved, statuses,
                           time.perf_counter() - t0)


# --------------------------------------------------------------------------- report
MAPS = (("mean_speed_m_s", "mean speed", "m/s"),
        ("capture_width_m", "capture width", "m"),
        ("capture_width_ratio", "capture width ratio", "-"))


def write_spectral_report(out_dir: str | Path, study: SpectralStudy) -> Path:
    """Heat maps over (T_e, H_m0) (studies/plots.py) and ``report.md`` with the capture-width
    matrix; returns the report's path."""
    out = Path(out_dir)
    rows = _read_rows(out / "matrix.csv")
    lines = [f"# Spectral sweep `{study.name}`", "",
             f"{len(rows)} sea states ({study.sea_points[0].spectrum}), policy "
             f"`{study.policy}`{_tuned_note(study)}, {_TANK_NOTE[study.tank]}, "
             f"{len(study.seeds)} realisation(s) of {study.duration_s:g} s each. Capture width "
             "= mean absorbed power / energy flux J (IEC TS 62600-100); ratio = width / beam.",
             ""]
    figs = _heat_maps(out, rows)
    lines += [f"![{c}]({f})" for c, f in figs] + [""]
    lines += _cw_matrix(rows)
    lines += ["", "| key | status | H_m0 (m) | T_e (s) | T_p (s) | J (W/m) | P (W) | "
              "mean speed (m/s) | stderr (m/s) | capture width (m) | c_t (N/m) |",
              "|" + "---|" * 11]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r.get(c)) for c in (
            "key", "status", "hm0_m", "te_s", "tp_s", "energy_flux_W_per_m",
            "absorbed_power_W", "mean_speed_m_s", "mean_speed_stderr_m_s",
            "capture_width_m", "c_t_N_m")) + " |")
    path = out / "report.md"
    atomic_write(path, "\n".join(lines) + "\n")
    return path


#: What the report says of the study's tank.
_TANK_NOTE = {"whole": "the whole tank (water columns, plate mass, tank water; event by event)",
              "quasi-steady": "the quasi-steady tank (fixed-step simulator)"}


def _tuned_note(study: SpectralStudy) -> str:
    if not study.tune_evals:
        return ""
    spring = " with the spring c_t" if study.tank == "whole" else ""
    return f" (tuned per sea state{spring}, {study.tune_evals} simulation sets)"


def _read_rows(path: Path) -> list[dict]:
    import csv  # noqa: PLC0415
    text = {"key", "spectrum", "status", "policy", "tank", "message"}
    flags = {"left_resolved_range"}

    def cell(k: str, v: str):
        if k in text:
            return v
        if k in flags:
            return v == "true" if v else None
        return float(v) if v else math.nan
    with open(path, newline="") as fh:
        return [{k: cell(k, v) for k, v in r.items()} for r in csv.DictReader(fh)]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return "" if v is None else str(v)


def _cw_matrix(rows: list[dict]) -> list[str]:
    """The capture-width matrix (m): H_m0 down, T_e across (MHKiT's layout)."""
    ts = sorted({r["T_s"] for r in rows if math.isfinite(r["T_s"])})
    hs = sorted({r["hm0_m"] for r in rows})
    cell = {(r["hm0_m"], r["T_s"]): r.get("capture_width_m", math.nan) for r in rows}
    out = ["## Capture-width matrix, capture_width_m (m)", "",
           "Columns: the requested T_e (the discretised spectrum's T_e is in the table below).",
           "",
           "| H_m0 (m) \\ T_e (s) | " + " | ".join(f"{t:.3f}" for t in ts) + " |",
           "|" + "---|" * (len(ts) + 1)]
    for h in hs:
        out.append(f"| {h:.3f} | " + " | ".join(_fmt(cell.get((h, t), math.nan)) for t in ts)
                   + " |")
    return out


def _heat_maps(out: Path, rows: list[dict]) -> list[tuple[str, str]]:
    """PNG heat maps of :data:`MAPS` (only when the states fill a grid of >= 2 x 2)."""
    import matplotlib.pyplot as plt  # noqa: PLC0415
    from .plots import _grid, plot_heat_map  # noqa: PLC0415
    finite = [r for r in rows if math.isfinite(r.get("T_s", math.nan))]
    if len(finite) != len(rows) or _grid(rows) is None:
        return []
    made = []
    for col, title, unit in MAPS:
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        try:
            plot_heat_map(rows, col, ax=ax, title=title, unit=unit)
            for line in list(ax.lines):  # the regular-wave breaking line does not apply
                line.remove()
            if ax.get_legend() is not None:
                ax.get_legend().remove()
            ax.set_xlabel("energy period T_e (s)")
            ax.set_ylabel("significant wave height H_m0 (m)")
            name = f"{col}.png"
            fig.savefig(out / f"{TMP_PREFIX}{name}", dpi=110)
            (out / f"{TMP_PREFIX}{name}").replace(out / name)
            made.append((col, name))
        finally:
            plt.close(fig)
    return made


__all__ = ["SPECTRAL_COLUMNS", "SpectralPoint", "SpectralStudy", "SpectralStore",
           "SpectralSummary", "parse_spectral_study", "run_spectral_sweep", "simulate_state",
           "spectral_study", "write_spectral_report"]
