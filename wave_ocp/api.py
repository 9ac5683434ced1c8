"""The library entry points: simulate, optimise, verify and sweep from Python.

These are thin, documented front doors to :mod:`simulation`, :mod:`ocp` and :mod:`studies`.
Every argument is checked here before any work, through the one validation layer
(:class:`InputError` naming the argument, its allowed range and the value; a keyword a function
does not take is a :class:`TypeError` naming it): numbers must be numbers (``int``, ``float``
or numpy's; not text, not booleans), flags real booleans, paths paths
(:func:`models.errors.require_path`). All values are SI (m, s, N, W, rad, Hz) with the unit in
the keyword where it is not obvious.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from wave_actuator_ocp.models import Boat, PaperCase, Sea
from wave_actuator_ocp.models.errors import (InputError, check_bool, check_choice, check_int,
                                             require_number, require_path)
# MAX_DURATION_S (exported): the longest simulated time simulate() accepts, s; the validation
# layer's constant, the command line's, a study's and a result file's limit too.
from wave_actuator_ocp.models.waves import MAX_DURATION_S, SPEED_RANGE
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.objectives import get_objective
from wave_actuator_ocp.ocp.result import OptimizationResult
from wave_actuator_ocp.ocp.schedule_io import SchedulePair
from wave_actuator_ocp.ocp.verify import Verification
from wave_actuator_ocp.result_dir import run_scope
from wave_actuator_ocp.simulation.result import SimulationResult
from wave_actuator_ocp.simulation.valves import PhaseSchedule

__all__ = ["simulate", "optimize", "verify", "sweep", "read_schedule", "MAX_DURATION_S",
           "MAX_SAMPLES"]

#: Most time samples :func:`simulate` keeps (``duration_s / sample_dt``). The consistent
#: variant records 43 output series of 8-byte floats per sample (the paper variant 22): 2e6
#: samples are ~0.7 GB. 36000 s at the default 0.02 s step are 1.8e6.
MAX_SAMPLES = 2_000_000
#: The options :func:`simulate` passes on, per variant (the simulators' keywords).
SIMULATE_OPTIONS = {"consistent": ("hold_speed", "sample_dt", "zt0", "initial",
                                   "periodic_tol", "rtol"),
                    "paper": ("sample_dt", "counted_cycles", "reading", "drag_area")}


def _speed(field: str, value: object) -> float:
    """A boat speed, m/s: a number (not text) in :data:`models.waves.SPEED_RANGE`."""
    return require_number(field, value, *SPEED_RANGE, unit="m/s")


def _sea_and_boat(sea: Sea | PaperCase, boat: Boat | None) -> tuple[Sea, Boat, PaperCase | None]:
    if boat is not None and not isinstance(boat, Boat):
        raise InputError("boat", "a Boat (or None: the paper's boat, or the case's)",
                         type(boat).__name__)
    if isinstance(sea, PaperCase):
        return sea.sea, boat if boat is not None else sea.boat, sea
    if not isinstance(sea, Sea):
        raise InputError("sea", "a RegularWave (or a paper case)", type(sea).__name__)
    return sea, boat if boat is not None else Boat(), None


def _simulate_options(model: str, duration: float, options: dict[str, Any]) -> dict[str, Any]:
    """``options`` checked: known to the variant's simulator, each of its type and range, and
    no more than :data:`MAX_SAMPLES` samples."""
    known = SIMULATE_OPTIONS[model]
    for k in options:
        if k not in known:
            raise TypeError(f"simulate() got an unexpected keyword argument {k!r} (the "
                            f"{model} variant takes: {', '.join(known)})")
    out = dict(options)
    if "hold_speed" in out:
        out["hold_speed"] = check_bool("hold_speed", out["hold_speed"])
    dt = require_number("sample_dt", out.get("sample_dt", 0.02), 0.0, duration, True, "s")
    if duration / dt > MAX_SAMPLES:
        raise InputError("duration_s", f"at most {MAX_SAMPLES} samples of sample_dt = {dt:g} s "
                         f"(<= {MAX_SAMPLES * dt:g} s; memory)", duration)
    if "sample_dt" in out:
        out["sample_dt"] = dt
    for key, lo, hi in (("periodic_tol", 0.0, 1.0), ("rtol", 0.0, 1e-2), ("drag_area", 0.0, 1e3)):
        if out.get(key) is not None:
            out[key] = require_number(key, out[key], lo, hi, True)
    if out.get("zt0") is not None:
        out["zt0"] = require_number("zt0", out["zt0"], 0.0, 1e3, unit="m")
    if "initial" in out:
        check_choice("initial", out["initial"], ("steady", "rest"))
    if out.get("counted_cycles") is not None:
        out["counted_cycles"] = check_int("counted_cycles", out["counted_cycles"], 1, 100000)
    if out.get("reading") is not None:
        from wave_actuator_ocp.simulation.paper_reading import PaperReading
        if not isinstance(out["reading"], PaperReading):
            raise InputError("reading", "a PaperReading (or None)", type(out["reading"]).__name__)
    return out


def _schedule(schedule: Any) -> PhaseSchedule:
    """A PhaseSchedule from a schedule, a result, a pair, a directory or a schedule.csv."""
    if schedule is None:
        return PhaseSchedule.paper_rule()
    if isinstance(schedule, PhaseSchedule):
        return schedule
    if isinstance(schedule, (OptimizationResult, SchedulePair)):
        if schedule.schedule is None:
            raise InputError("schedule", "a converged optimisation (it has no schedule)")
        return schedule.schedule
    if isinstance(schedule, (str, Path)):
        from wave_actuator_ocp.ocp.schedule_io import read_schedule_csv
        p = require_path("schedule", schedule)
        return read_schedule_csv(p / "schedule.csv" if p.is_dir() else p)
    raise InputError("schedule", "a PhaseSchedule, an OptimizationResult, a schedule pair or "
                     "a path", type(schedule).__name__)


def simulate(sea: Sea | PaperCase, boat: Boat | None = None, schedule: Any = None, *,
             model: str = "consistent", speed_m_s: float | None = None,
             duration_s: float = 30.0, **options: Any) -> SimulationResult:
    """Forward simulation of one sea state in time.

    Parameters
    ----------
    sea : RegularWave or PaperCase
        The sea state (a paper case brings its boat and initial speed).
    boat : Boat, optional
        Default: the paper's boat (or the case's): the paper's hydrodynamics with the plate
        driven by the hull's force. ``Boat(hull=hull_for("bem", "pressure"))`` is the BEM
        hull with the plate pressure, the command line's default (docs/model.md §3).
    schedule : PhaseSchedule, OptimizationResult, SchedulePair, str or Path, optional
        The valve timing over the wave phase (a result's or pair's schedule, a directory
        holding ``schedule.csv``, or the file); default the paper rule (outlet open on the
        crest, inlet in the trough). Consistent variant only.
    model : {"consistent", "paper"}
        The variant.
    speed_m_s : float, optional
        Initial speed U0 (the case's initial speed, else 1.0 m/s).
    duration_s : float
        Simulated time, s, in (0, :data:`MAX_DURATION_S`], and at most :data:`MAX_SAMPLES`
        samples of ``sample_dt``.
    **options
        Passed on to :func:`simulation.consistent.simulate` (``hold_speed`` (bool),
        ``sample_dt`` (s), ``zt0`` (m), ``initial`` (``"steady"``/``"rest"``),
        ``periodic_tol``, ``rtol``) or :func:`simulation.paper.simulate_paper`
        (``sample_dt``, ``counted_cycles``, ``reading``, ``drag_area`` (m^2)).

    A BEM hull must resolve the wave at ``speed_m_s`` (:func:`models.hull.check_resolved`).

    Returns
    -------
    SimulationResult
        ``t`` (s), ``outputs`` (name -> samples) and ``summary`` (means, energy audit,
        periodic steady state, final speed).

    Examples
    --------
    >>> import wave_actuator_ocp as wao
    >>> sim = wao.simulate(wao.paper_case(2), duration_s=5.0)
    >>> float(sim.t[-1]), sorted(sim.outputs)[:3]
    (5.0, ['F_inertial', 'F_net', 'Fw'])
    """
    check_choice("model", model, ("consistent", "paper"))
    sea, boat, case = _sea_and_boat(sea, boat)
    if speed_m_s is None:
        speed_m_s = case.initial_speed if case is not None else 1.0
    speed_m_s = _speed("speed_m_s", speed_m_s)
    duration_s = require_number("duration_s", duration_s, 0.0, MAX_DURATION_S, True, "s")
    options = _simulate_options(model, duration_s, options)
    if model == "consistent":
        from wave_actuator_ocp.simulation.consistent import simulate as run
        return run(boat, sea, _schedule(schedule), speed=speed_m_s, duration=duration_s,
                   **options)
    if model == "paper":
        if schedule is not None:
            raise InputError("schedule", "None for the paper variant (it has its own rule)")
        from wave_actuator_ocp.simulation.paper import simulate_paper
        options.setdefault("counted_cycles", case.counted_cycles if case else None)
        return simulate_paper(boat, sea, speed0=speed_m_s, duration=duration_s, **options)
    raise AssertionError(model)  # pragma: no cover - checked above


def optimize(sea: Sea | PaperCase, boat: Boat | None = None, config: OcpConfig | None = None,
             *, warm_start: OptimizationResult | None = None,
             initial_speed_m_s: float | None = None, cap_search: bool = False,
             **options: Any) -> OptimizationResult:
    """Periodic optimal valve timing (and spring c_t, optionally the nozzle) for one sea state.

    Parameters
    ----------
    sea : RegularWave or PaperCase
        The sea state. A paper case brings its boat, and its initial speed as the fixed speed
        of the thrust/power objectives and the paper variant (as ``wave-ocp optimize --case``).
    boat : Boat, optional
        Default: the paper's boat (or the case's): the paper's hydrodynamics with the plate
        driven by the hull's force. ``Boat(hull=hull_for("bem", "pressure"))`` is the BEM
        hull with the plate pressure, the command line's default (docs/model.md §3).
    config : OcpConfig, optional
        What to optimise and how; default ``OcpConfig()`` (consistent variant, cruise speed).
    warm_start : OptimizationResult, optional
        A neighbouring sea state's result on the same NLP (fewer iterations).
    initial_speed_m_s : float, optional
        The start (m/s) from which the periodic optimum must be reached to be a cruise speed
        (speed objective, consistent variant; :mod:`ocp.reach`). Default: the case's initial
        speed, else 0 (rest).
    cap_search : bool
        When the periodic optimum is not a cruise speed, search below it (bisection on the
        speed bound, :func:`ocp.reach.search_reachable`, as ``wave-ocp optimize`` does) and
        return the best cruise speed found (``outcome`` ``capped``) if there is one.
    **options
        Fields of :class:`OcpConfig` replacing those of ``config`` (``objective="thrust"``,
        ``intervals=60``, ``optimize_nozzle=True``, ...).

    Returns
    -------
    OptimizationResult
        ``status`` says whether IPOPT converged; only then is ``schedule`` the optimum.
        ``outcome`` is ``optimal`` only if, in addition (speed objective), the optimum is a
        cruise speed: stable and reached from the start (else ``unreachable``/``unstable``,
        with ``metrics['reach']``).

    Examples
    --------
    >>> import wave_actuator_ocp as wao
    >>> case = wao.paper_case(2)  # the quasi-steady tank (no water columns)
    >>> res = wao.optimize(case, case.boat.quasi_steady(), intervals=20)
    >>> res.status, round(res.cruise_speed_m_s, 2)
    ('Solve_Succeeded', 0.68)
    """
    sea, boat, case = _sea_and_boat(sea, boat)
    if config is not None and not isinstance(config, OcpConfig):
        raise InputError("config", "an OcpConfig (or None: OcpConfig())", type(config).__name__)
    if warm_start is not None and not isinstance(warm_start, OptimizationResult):
        raise InputError("warm_start", "an OptimizationResult (or None)",
                         type(warm_start).__name__)
    cap_search = check_bool("cap_search", cap_search)
    start = None if initial_speed_m_s is None else _speed("initial_speed_m_s",
                                                          initial_speed_m_s)
    cfg = (config or OcpConfig()).with_(**options) if options else (config or OcpConfig())
    fixed = cfg.variant == "paper" or get_objective(cfg.objective).fixed_speed
    if case is not None and fixed and cfg.speed is None:
        cfg = cfg.with_(speed=case.initial_speed)
    if fixed:
        sea.encounter_frequency(cfg.fixed_speed_m_s)  # rejects omega_e <= 0
    if start is not None and not fixed:  # the reach check simulates from there
        from wave_actuator_ocp.models.hull import check_resolved
        check_resolved(boat.hull, sea, [start], "initial_speed_m_s")
    from wave_actuator_ocp.ocp.optimize import optimize as run
    res = run(boat, sea, cfg, warm_start)  # checks first that the hull resolves the sea
    if case is not None:
        res.initial_speed = case.initial_speed
    if not fixed:
        from wave_actuator_ocp.ocp.reach import judge_result
        start = start if start is not None else (case.initial_speed if case else 0.0)
        res.initial_speed = start
        verdict = judge_result(res, start)
        if cap_search and verdict is not None and not verdict.reachable:
            from wave_actuator_ocp.ocp.reach import search_reachable
            res = search_reachable(run, boat, sea, cfg, res, start) or res
    return res


def verify(result_or_dir: OptimizationResult | str | Path, tolerance: float = 0.01,
           surge: bool = True) -> Verification:
    """Check a schedule by forward simulation (not the collocation equations).

    Parameters
    ----------
    result_or_dir : OptimizationResult, str or Path
        A converged result in memory, or a directory holding ``schedule.csv`` and
        ``schedule.json`` (``result.write(dir)``, ``wave-ocp optimize --out dir``).
    tolerance : float
        Largest relative error a check accepts, -.
    surge : bool
        Also run the surge ODE from the initial speed (consistent variant; the slowest check).

    Returns
    -------
    Verification
        ``passed`` and ``checks`` (each check's simulated and predicted figures, relative
        error and ``ok``). Nothing is written; ``Verification.write(dir)`` writes
        ``verification.json`` and ``.png``.

    Examples
    --------
    >>> import tempfile
    >>> import wave_actuator_ocp as wao
    >>> res = wao.optimize(wao.paper_case(2), intervals=20)
    >>> check = wao.verify(res, surge=False)
    >>> check.passed, check.checks["cruise_speed"]["rel_error"] < 1e-3
    (True, True)
    >>> with tempfile.TemporaryDirectory() as out:
    ...     files = res.write(out, plot=False)
    ...     print(wao.verify(out, surge=False).passed)
    True
    """
    from wave_actuator_ocp.ocp.verify import pair_from_result, verify_pair
    tolerance = require_number("tolerance", tolerance, 0.0, 1.0, True)
    surge = check_bool("surge", surge)
    if isinstance(result_or_dir, OptimizationResult):
        res = result_or_dir
        pred = {k: res.trajectory[k] for k in ("phase_deg", "thrust", "zt")} \
            if res.variant == "consistent" else None
        return verify_pair(pair_from_result(res), tolerance, surge, pred)
    if not isinstance(result_or_dir, (str, Path)):
        raise InputError("result_or_dir", "an OptimizationResult or a directory",
                         type(result_or_dir).__name__)
    from wave_actuator_ocp.ocp.schedule_io import read_schedule as read
    from wave_actuator_ocp.ocp.verify import solution_csv
    d = require_path("result_or_dir", result_or_dir)
    return verify_pair(read(d), tolerance, surge, solution_csv(d / "solution.csv"))


def read_schedule(out_dir: str | Path) -> SchedulePair:
    """Read and validate the schedule pair in ``out_dir``.

    Returns
    -------
    SchedulePair
        ``model``, ``sea``, ``boat`` (with the optimised c_t and nozzle), ``speed`` (m/s),
        ``period_s``, ``schedule`` (a PhaseSchedule) and ``data`` (the JSON).

    Examples
    --------
    >>> import tempfile
    >>> import wave_actuator_ocp as wao
    >>> res = wao.optimize(wao.paper_case(2), intervals=20)
    >>> with tempfile.TemporaryDirectory() as out:
    ...     _ = res.write(out, plot=False)
    ...     pair = wao.read_schedule(out)
    >>> pair.model, pair.period_s == res.period_s
    ('consistent', True)
    """
    from wave_actuator_ocp.ocp.schedule_io import read_schedule as read
    return read(require_path("out_dir", out_dir))


@run_scope()  # out_dir stays locked until the report is written
def sweep(study: Any, out_dir: str | Path, *, report: bool = True, **options: Any):
    """Optimise every sea state of a study into ``out_dir`` (resumable: rerun to continue).

    Parameters
    ----------
    study : Study, SpectralStudy, str or Path
        A :class:`studies.study.Study` (e.g. from :func:`study_from_grid`), a
        :class:`studies.spectral.SpectralStudy` (from :func:`spectral_study`, or a TOML file
        with a ``[sea]`` table: a causal law simulated in irregular seas), a study TOML file
        or the name of one shipped with the package (``"paper_cases"``, ``"regular_grid"``).
    out_dir : str or Path
        One folder per sea state, ``matrix.csv`` (one row each) and, with ``report``, heat
        maps and ``report.md``.
    report : bool
        Write the heat maps and ``report.md`` afterwards.
    **options
        Passed on to :func:`studies.sweep.run_sweep` (``workers``, default 1: this process;
        ``dask``, ``retry_failed``, ``progress``, ``timeout_s``), or for a spectral study to
        :func:`studies.spectral.run_spectral_sweep` (``workers``, ``dask``, ``retry_failed``,
        ``progress``, ``timeout_s``). ``workers`` is an integer in [1, 512], ``dask`` an
        address (text), ``retry_failed`` and ``progress`` booleans, ``timeout_s`` None or a
        number of seconds in [0, 1e7] (0: none).

    Returns
    -------
    SweepSummary or SpectralSummary
        Counts of sea states (total, kept from before, solved now), statuses, wall time.

    Examples
    --------
    A 2 x 2 grid (``examples/sweep_heat_map.py`` runs it; a few seconds)::

        study = wao.study_from_grid([1.0, 1.5], [0.25, 0.3], intervals=40)
        summary = wao.sweep(study, "grid")
        wao.plot_heat_map("grid", "cruise_speed_m_s")
    """
    from wave_actuator_ocp.result_dir import prepare_out
    from wave_actuator_ocp.studies.spectral import SpectralStudy
    from wave_actuator_ocp.studies.study import Study, load_study
    from wave_actuator_ocp.studies.sweep import run_sweep
    if not isinstance(study, (Study, SpectralStudy)):
        if not isinstance(study, (str, Path)):
            raise InputError("study", "a Study, a SpectralStudy, a study TOML file or the "
                             "name of a shipped one", type(study).__name__)
        require_path("study", study)
    report = check_bool("report", report)
    options = _sweep_options(options)
    out = require_path("out_dir", out_dir)
    st = study if isinstance(study, (Study, SpectralStudy)) else load_study(study)
    out_dir = prepare_out(out, field="out_dir")  # a file, an unwritable place: InputError
    if isinstance(st, SpectralStudy):
        from wave_actuator_ocp.studies.spectral import run_spectral_sweep, \
            write_spectral_report
        summary = run_spectral_sweep(st, out_dir, **options)
        if report:
            write_spectral_report(out_dir, st)
        return summary
    options.setdefault("workers", 1)
    summary = run_sweep(st, out_dir, **options)
    if report:
        from wave_actuator_ocp.studies.report import write_report
        write_report(out_dir, st)
    return summary


def _sweep_options(options: dict[str, Any]) -> dict[str, Any]:
    """The documented options of :func:`sweep` checked (the command line's ranges); other
    keywords go on to the sweep engine unchanged (test hooks)."""
    out = dict(options)
    if out.get("workers") is not None:
        out["workers"] = check_int("workers", out["workers"], 1, 512)
    if out.get("dask") is not None and not isinstance(out["dask"], str):
        raise InputError("dask", "a scheduler address (text) or 'local'",
                         type(out["dask"]).__name__)
    for key in ("retry_failed", "progress"):
        if key in out:
            out[key] = check_bool(key, out[key])
    if out.get("timeout_s") is not None:
        t = require_number("timeout_s", out["timeout_s"], 0.0, 1e7, unit="s")
        out["timeout_s"] = t or None
    return out
