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

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

from wave_actuator_ocp.models import Boat, PaperCase, Sea
from wave_actuator_ocp.models.errors import (InputError, check_bool, check_choice, check_int,
                                             require_number, require_path)
# MAX_DURATION_S (exported): the longest simulated time simulate() accepts, s; the validation
# layer's constant, the command line's, a study's and a result file's limit too.
from wave_actuator_ocp.models.waves import MAX_DURATION_S, SPEED_RANGE, as_regular
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.objectives import get_objective
from wave_actuator_ocp.ocp.result import OptimizationResult
from wave_actuator_ocp.ocp.schedule_io import SchedulePair
from wave_actuator_ocp.ocp.verify import Verification
from wave_actuator_ocp.result_dir import run_scope
from wave_actuator_ocp.simulation.result import SimulationResult
from wave_actuator_ocp.simulation.valves import PhaseSchedule

__all__ = ["simulate", "optimize", "verify", "sweep", "read_schedule", "case_boat",
           "default_boat",
           "MAX_DURATION_S", "MAX_SAMPLES"]

#: Most time samples :func:`simulate` keeps (``duration_s / sample_dt``). The consistent
#: variant records 43 output series of 8-byte floats per sample (the paper variant 22): 2e6
#: samples are ~0.7 GB. 36000 s at the default 0.02 s step are 1.8e6.
MAX_SAMPLES = 2_000_000
#: The options :func:`simulate` passes on, per variant (the simulators' keywords).
SIMULATE_OPTIONS = {"consistent": ("hold_speed", "sample_dt", "zt0", "initial",
                                   "periodic_tol", "rtol"),
                    "paper": ("sample_dt", "counted_cycles", "reading", "drag_area"),
                    "irregular": ("hold_speed", "ramp_s", "pilot_s", "dt", "zt0",
                                  "max_unresolved_energy")}
#: The options :func:`optimize` passes on for an irregular sea (the non-causal optimum: the
#: whole tank's :func:`ocp.noncausal_tank.non_causal_tank`, the quasi-steady tank's
#: :func:`ocp.noncausal.non_causal_optimum`) instead of :class:`OcpConfig` fields; ``tank``
#: chooses between them.
IRREGULAR_OPTIMIZE_OPTIONS = ("tank", "start_policy", "speed_m_s", "duration_s", "ramp_s",
                              "pilot_s", "window_s", "overlap_s", "iterations", "max_iter",
                              "max_unresolved_energy")


def _speed(field: str, value: object) -> float:
    """A boat speed, m/s: a number (not text) in :data:`models.waves.SPEED_RANGE`."""
    return require_number(field, value, *SPEED_RANGE, unit="m/s")


def _hull_names(hydrodynamics: str | None, plate_force: str | None, hull: str | None,
                variant: str) -> dict[str, str | None]:
    """The hull options of :func:`default_boat` / :func:`case_boat` checked (names or None)."""
    from wave_actuator_ocp.models import VARIANTS
    check_choice("variant", variant, VARIANTS)
    given = {"hydrodynamics": hydrodynamics, "plate_force": plate_force, "hull": hull}
    for key, value in given.items():
        if value is not None and not isinstance(value, str):
            raise InputError(key, "a name (text) or None", type(value).__name__)
    return given


def _with_hull(base: Boat, given: dict[str, str | None], variant: str) -> Boat:
    """``base`` with the hull of the hydrodynamics choice ``given`` (the command line's
    :func:`hydro_args.choice_of` and :func:`hydro_args.boat_with_hydro`)."""
    from .hydro_args import boat_with_hydro, choice_of
    return boat_with_hydro(base, choice_of(given, variant))


def default_boat(hydrodynamics: str | None = None, plate_force: str | None = None,
                 hull: str | None = None, variant: str = "consistent") -> Boat:
    """The boat of a bare sea, as ``wave-ocp optimize|simulate --height H --frequency F``
    builds it.

    The consistent variant: ``Boat()`` (the BEM database ``default`` with the plate driven by
    the pressure, the whole tank) with the hull of the hydrodynamics choice
    (``--hydrodynamics``, ``--plate-force``, ``--hull``; by default ``Boat()`` itself). The
    paper variant: the published model, :meth:`Boat.paper` (the paper's constants, the hull's
    force on the plate, the quasi-steady tank: the paper's equations have no water columns),
    which takes no other hull. :func:`simulate` and :func:`optimize` use it for a sea given
    without a boat; :func:`case_boat` is the same with a case's tank.

    Parameters
    ----------
    hydrodynamics, plate_force, hull : str, optional
        ``--hydrodynamics``, ``--plate-force`` and ``--hull`` (None: the default).
    variant : {"consistent", "paper"}
        The model variant the boat is for.

    Returns
    -------
    Boat

    Examples
    --------
    >>> import wave_actuator_ocp as wao
    >>> boat = wao.default_boat()
    >>> boat == wao.Boat(), boat.hull.plate_force, boat.tank.inertial
    (True, 'pressure', True)
    >>> wao.default_boat(variant="paper") == wao.Boat.paper()
    True
    """
    given = _hull_names(hydrodynamics, plate_force, hull, variant)
    return _with_hull(Boat.paper() if variant == "paper" else Boat(), given, variant)


def case_boat(case: PaperCase, hydrodynamics: str | None = None,
              plate_force: str | None = None, hull: str | None = None, *,
              variant: str = "consistent") -> Boat:
    """The boat of a paper case as ``wave-ocp optimize|simulate --case N`` builds it.

    :func:`default_boat` (same arguments, same hull) with the case's tank: b_t and c_t of
    :attr:`PaperCase.boat` (the whole tank; the paper variant: :attr:`PaperCase.paper_boat`'s
    quasi-steady tank). With the default choice it is ``case.boat`` (``case.paper_boat`` for
    the paper variant). :func:`simulate` and :func:`optimize` use it for a case given without
    a boat.

    Parameters
    ----------
    case : PaperCase
        One of the paper's cases (:func:`models.paper_case`).
    hydrodynamics, plate_force, hull : str, optional
        ``--hydrodynamics``, ``--plate-force`` and ``--hull`` (None: the default).
    variant : {"consistent", "paper"}
        The model variant the boat is for.

    Returns
    -------
    Boat

    Examples
    --------
    >>> import wave_actuator_ocp as wao
    >>> case = wao.paper_case(2)
    >>> boat = wao.case_boat(case)
    >>> boat == case.boat, boat.hull.plate_force, boat.tank.stiffness
    (True, 'pressure', 20.0)
    >>> wao.case_boat(case, variant="paper") == case.paper_boat
    True
    """
    if not isinstance(case, PaperCase):
        raise InputError("case", "a PaperCase (wave_actuator_ocp.paper_case(1..4))",
                         type(case).__name__)
    given = _hull_names(hydrodynamics, plate_force, hull, variant)
    boat = default_boat(**given, variant=variant)
    # the case's tank on the variant's default boat: the hull of default_boat is built from
    # that boat's hull and water, which PaperCase.boat / paper_boat share (they change b_t
    # and c_t only)
    tank = case.paper_boat.tank if variant == "paper" else case.boat.tank
    return replace(boat, tank=tank)


def _sea_and_boat(sea: Sea | PaperCase, boat: Boat | None, variant: str = "consistent"
                  ) -> tuple[Sea, Boat, PaperCase | None]:
    """The sea, the boat (default: :func:`case_boat` of a case, else :func:`default_boat`)
    and the case (None for a sea given as such); any :class:`Sea` is accepted (the caller
    sends it to the regular or the irregular path, :func:`models.waves.as_regular`)."""
    if boat is not None and not isinstance(boat, Boat):
        raise InputError("boat", "a Boat (or None: the boat the command line builds, "
                         "case_boat of a case, else default_boat)", type(boat).__name__)
    if isinstance(sea, PaperCase):
        return sea.sea, boat if boat is not None else case_boat(sea, variant=variant), sea
    if not isinstance(sea, Sea):
        raise InputError("sea", "a sea state (RegularWave, IrregularWave, a spectrum's "
                         "SpectralSea, any Sea) or a paper case", type(sea).__name__)
    return sea, boat if boat is not None else default_boat(variant=variant), None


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
             duration_s: float | None = None, **options: Any) -> SimulationResult:
    """Forward simulation of one sea state in time.

    Parameters
    ----------
    sea : RegularWave, IrregularWave, SpectralSea, any Sea, or PaperCase
        The sea state (a paper case brings its boat and initial speed). A sea of one
        component runs the regular-wave simulators; a sea of several components (an
        :class:`IrregularWave`, a spectrum's :class:`~models.spectra.SpectralSea`, any
        :class:`Sea`) runs an irregular-sea simulator
        (:func:`simulation.irregular_record.simulate_record`, as ``wave-ocp simulate
        --spectrum``): consistent variant; the whole tank event by event
        (:mod:`simulation.irregular_tank`), the quasi-steady tank on the fixed-step simulator.
    boat : Boat, optional
        Default for a paper case: :func:`case_boat`, the boat ``wave-ocp simulate --case N``
        builds (``case.boat``: the BEM hull with the plate pressure, the whole tank with the
        case's b_t, c_t; the paper variant: ``case.paper_boat``). For a sea:
        :func:`default_boat`, the boat ``wave-ocp simulate --height H --frequency F`` builds
        (``Boat()``; the paper variant: ``Boat.paper()``), in an irregular sea too (its
        summary's ``tank`` says which). The paper's published model is ``Boat.paper()`` (``case.paper_boat`` for a case):
        pass it to use it.
    schedule : PhaseSchedule, OptimizationResult, SchedulePair, str or Path, optional
        The valve timing over the wave phase (a result's or pair's schedule, a directory
        holding ``schedule.csv``, or the file); default the paper rule (outlet open on the
        crest, inlet in the trough). Consistent variant only. In an irregular sea: a causal
        law (:class:`simulation.laws.Policy`, or its name), a time-series schedule
        (:class:`simulation.irregular.TimeSchedule`, or its ``schedule.csv``); default the
        paper rule (``Policy.make("paper-rule")``). A Policy or a TimeSchedule runs the
        irregular-sea simulator in a regular wave too (``wave-ocp simulate --policy``).
    model : {"consistent", "paper"}
        The variant.
    speed_m_s : float, optional
        Initial speed U0 (the case's initial speed, else 1.0 m/s; an irregular sea:
        :data:`simulation.irregular.DEFAULT_SPEED_M_S`, 0.5 m/s, as the command line).
    duration_s : float, optional
        Simulated time, s, in (0, :data:`MAX_DURATION_S`], and at most :data:`MAX_SAMPLES`
        samples of ``sample_dt``. Default 30 s; an irregular sea: its record (a spectrum's
        ``duration_s``, else 1200 s) after the ramp and the pilot.
    **options
        Passed on to :func:`simulation.consistent.simulate` (``hold_speed`` (bool),
        ``sample_dt`` (s), ``zt0`` (m), ``initial`` (``"steady"``/``"rest"``),
        ``periodic_tol``, ``rtol``) or :func:`simulation.paper.simulate_paper`
        (``sample_dt``, ``counted_cycles``, ``reading``, ``drag_area`` (m^2)), or in an
        irregular sea :func:`simulation.irregular.simulate_irregular` (``hold_speed``,
        ``ramp_s``, ``pilot_s``, ``dt`` (s), ``zt0`` (m), ``max_unresolved_energy``).

    A BEM hull must resolve the wave at ``speed_m_s`` (:func:`models.hull.check_resolved`).

    Returns
    -------
    SimulationResult
        ``t`` (s), ``outputs`` (name -> samples) and ``summary`` (means, energy audit,
        periodic steady state, final speed; an irregular sea's
        :class:`~simulation.irregular.IrregularResult`: mean speed and its standard error).

    Examples
    --------
    >>> import wave_actuator_ocp as wao
    >>> sim = wao.simulate(wao.paper_case(2), duration_s=5.0)
    >>> float(sim.t[-1]), sorted(sim.outputs)[:3]
    (5.0, ['F_inertial', 'F_net', 'Fw'])
    """
    check_choice("model", model, ("consistent", "paper"))
    given = boat
    sea, boat, case = _sea_and_boat(sea, boat, model)
    regular = as_regular(sea)
    if regular is None or _is_causal(schedule):
        if model != "consistent":
            raise InputError("model", "consistent for an irregular sea or a causal law", model)
        return _simulate_irregular(sea, boat, schedule, speed_m_s, duration_s, options)
    sea = regular
    if speed_m_s is None:
        speed_m_s = case.initial_speed if case is not None else 1.0
    speed_m_s = _speed("speed_m_s", speed_m_s)
    duration_s = require_number("duration_s", 30.0 if duration_s is None else duration_s,
                                0.0, MAX_DURATION_S, True, "s")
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


def _is_causal(schedule: Any) -> bool:
    """True for a causal law or a time-series schedule (the irregular-sea simulator runs
    them, in a regular sea too)."""
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    from wave_actuator_ocp.simulation.laws import Policy
    return isinstance(schedule, (Policy, TimeSchedule))


def _irregular_policy(schedule: Any):
    """The valve law of an irregular-sea simulation: a Policy (or a law's name), a
    TimeSchedule (or its schedule.csv); None: the paper rule."""
    from wave_actuator_ocp.simulation.irregular import TimeSchedule
    from wave_actuator_ocp.simulation.laws import POLICIES, Policy
    if schedule is None:
        return Policy.make("paper-rule")
    if isinstance(schedule, (Policy, TimeSchedule)):
        return schedule
    if isinstance(schedule, str) and schedule in POLICIES and schedule != "schedule":
        return Policy.make(schedule)
    if isinstance(schedule, (str, Path)):
        from wave_actuator_ocp.simulation.irregular_io import read_time_schedule
        p = require_path("schedule", schedule)
        return read_time_schedule(p / "schedule.csv" if p.is_dir() else p)
    raise InputError("schedule", "in an irregular sea: a Policy, a law's name, a "
                     "TimeSchedule or a time-series schedule.csv (a PhaseSchedule needs one "
                     "wave period)", type(schedule).__name__)


def _irregular_options(options: dict[str, Any]) -> dict[str, Any]:
    """The irregular-sea simulator's options checked (the command line's ranges)."""
    known = SIMULATE_OPTIONS["irregular"]
    for k in options:
        if k not in known:
            raise TypeError(f"simulate() got an unexpected keyword argument {k!r} (an "
                            f"irregular sea takes: {', '.join(known)})")
    out = dict(options)
    if "hold_speed" in out:
        out["hold_speed"] = check_bool("hold_speed", out["hold_speed"])
    for key in ("ramp_s", "pilot_s"):
        if out.get(key) is not None:
            out[key] = require_number(key, out[key], 0.0, 3600.0, unit="s")
    if out.get("dt") is not None:
        out["dt"] = require_number("dt", out["dt"], 0.0, 10.0, True, "s")
    if out.get("zt0") is not None:
        out["zt0"] = require_number("zt0", out["zt0"], 0.0, 1e3, unit="m")
    if out.get("max_unresolved_energy") is not None:
        from wave_actuator_ocp.models.hull import check_max_unresolved_energy
        out["max_unresolved_energy"] = check_max_unresolved_energy(
            out["max_unresolved_energy"], "max_unresolved_energy")
    return {k: v for k, v in out.items() if v is not None}


def _irregular_run(sea: Sea, speed_m_s: float | None, duration_s: float | None
                   ) -> tuple[float, float]:
    """Start speed (m/s; default the command line's 0.5) and record (s; default the sea's
    ``duration_s``, else 1200) of an irregular-sea run, checked."""
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S
    speed = _speed("speed_m_s", DEFAULT_SPEED_M_S if speed_m_s is None else speed_m_s)
    if duration_s is None:
        duration_s = float(getattr(sea, "duration_s", None) or 1200.0)
    return speed, require_number("duration_s", duration_s, 0.0, MAX_DURATION_S, True, "s")


def _simulate_irregular(sea: Sea, boat: Boat, schedule: Any, speed_m_s: float | None,
                        duration_s: float | None, options: dict[str, Any]) -> SimulationResult:
    """:func:`simulate` in a sea of several components (``wave-ocp simulate --spectrum``):
    the boat's tank as it is (the whole tank event by event, the quasi-steady one on the
    fixed-step simulator; :func:`simulation.irregular_record.simulate_record`)."""
    from wave_actuator_ocp.simulation.irregular_record import simulate_record
    speed, duration = _irregular_run(sea, speed_m_s, duration_s)
    options = _irregular_options(options)
    if boat.tank.inertial and "zt0" in options:
        raise InputError("zt0", "not an option of the whole tank (its plate starts at the "
                         "spring's neutral)", options["zt0"])
    return simulate_record(boat, sea, _irregular_policy(schedule), speed=speed,
                           duration=duration, **options)


def optimize(sea: Sea | PaperCase, boat: Boat | None = None, config: OcpConfig | None = None,
             *, warm_start: OptimizationResult | None = None,
             initial_speed_m_s: float | None = None, cap_search: bool = True,
             **options: Any) -> OptimizationResult:
    """Periodic optimal valve timing (and spring c_t, optionally the nozzle) for one sea state.

    Parameters
    ----------
    sea : RegularWave, IrregularWave, SpectralSea, any Sea, or PaperCase
        The sea state. A paper case brings its boat, and its initial speed as the fixed speed
        of the thrust/power objectives and the paper variant (as ``wave-ocp optimize --case``).
        A sea of several components (an :class:`IrregularWave`, a spectrum's
        :class:`~models.spectra.SpectralSea`, any :class:`Sea`) gets the non-causal optimum
        over its realisation instead, as ``wave-ocp optimize --spectrum``: with the whole
        tank (the default boat's) :func:`ocp.noncausal_tank.non_causal_tank` (on/off
        switching on a 0.1 s grid, event-driven re-simulation), with ``tank="quasi-steady"``
        (or a boat given with the quasi-steady tank) the horizon OCP
        :func:`ocp.noncausal.non_causal_optimum` on the fixed-step simulator. ``config`` and
        ``warm_start`` are not taken; the options are ``tank`` (``"whole"`` or
        ``"quasi-steady"``, as ``--tank``; None: the boat's), ``start_policy`` (a
        :class:`simulation.laws.Policy` or a law's name, default ``"check-valve"`` with its
        default parameters and the boat's spring -- the command line tunes it, and with the
        whole tank the spring, first), ``speed_m_s`` (start, default 0.5 m/s),
        ``duration_s`` (horizon, default the sea's record, else 1200 s), ``ramp_s``,
        ``pilot_s`` (default each tank's own: :data:`simulation.irregular_record.TANK_RAMP_S`,
        ``TANK_PILOT_S`` for the whole tank), ``window_s``, ``overlap_s``, ``iterations``,
        ``max_iter`` and ``max_unresolved_energy``.
    boat : Boat, optional
        Default for a paper case: :func:`case_boat`, the boat ``wave-ocp optimize --case N``
        builds (``case.boat``: the BEM hull with the plate pressure, the whole tank with the
        case's b_t, c_t; the paper variant: ``case.paper_boat``), so
        ``optimize(paper_case(N))`` is ``wave-ocp optimize --case N``. For a sea:
        :func:`default_boat`, the boat ``wave-ocp optimize --height H --frequency F`` builds
        (``Boat()``; the paper variant: ``Boat.paper()``), so ``optimize(sea)`` is that
        command; an irregular sea's too (the whole tank; ``tank="quasi-steady"``:
        ``boat.quasi_steady()``, the paper's tank over the same boat). A boat without water
        columns must have exactly the quasi-steady tank (else one line naming ``tank``).
        ``boat=Boat.paper()`` (a case:
        ``boat=case.paper_boat``) is the paper's published model (its hydrodynamics, the
        plate driven by the hull's force, the quasi-steady tank).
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
        speed bound, :func:`ocp.reach.search_reachable`, :data:`ocp.reach.CAP_STEPS` more
        solves) and return the best cruise speed found (``outcome`` ``capped``,
        ``metrics['speed_cap']`` naming the uncapped optimum) if there is one. Default True,
        as ``wave-ocp optimize`` (``--no-cap-search`` is False): a speed the boat cannot
        reach is not reported as its cruise speed when a reachable one exists.
    **options
        Fields of :class:`OcpConfig` replacing those of ``config`` (``objective="thrust"``,
        ``intervals=60``, ``optimize_nozzle=True``, ...).

    Returns
    -------
    OptimizationResult or NonCausalResult
        ``status`` says whether IPOPT converged; only then is ``schedule`` the optimum.
        ``outcome`` is ``optimal`` only if, in addition (speed objective), the optimum is a
        cruise speed: stable and reached from the start (else ``unreachable``/``unstable``,
        with ``metrics['reach']``). An irregular sea: the whole tank's
        :class:`ocp.noncausal_tank.NonCausalTankResult` or the quasi-steady tank's
        :class:`ocp.noncausal.NonCausalResult`, as data (time-series ``schedule``, its
        re-simulation ``result``, the start law's ``causal``, the ``windows``; ``as_dict()``
        the solver's record). Its ``status`` is ``"optimal"`` only when every window's NLP
        converged; otherwise ``success`` is False and ``status`` (``"not converged: ..."``)
        names the windows that failed, which keep the start law.

    Examples
    --------
    >>> import wave_actuator_ocp as wao
    >>> case = wao.paper_case(2)  # case.boat: the BEM hull, the whole tank
    >>> res = wao.optimize(case, intervals=20)
    >>> res.status, round(res.cruise_speed_m_s, 2), res.boat.tank.inertial
    ('Solve_Succeeded', 0.24, True)
    >>> paper = wao.optimize(case, case.paper_boat, intervals=20)  # the published model
    >>> paper.status, round(paper.cruise_speed_m_s, 2), paper.boat.tank.inertial
    ('Solve_Succeeded', 0.68, False)
    """
    return optimize_request(sea, boat, config, warm_start=warm_start,
                            initial_speed_m_s=initial_speed_m_s, cap_search=cap_search,
                            **options).run()


@dataclass(frozen=True)
class OptimizeRequest:
    """One checked :func:`optimize` call, not yet solved (:func:`optimize_request`): the
    command line makes its output directory between the checks and the solve.

    ``fixed``: the speed is given (thrust/power objectives, paper variant), not optimised;
    ``start_m_s``: the start the cruise speed must be reached from (m/s), judged when not
    ``fixed``; ``irregular``: the non-causal optimum's keywords (a sea of several components;
    ``whole_tank`` chooses :func:`ocp.noncausal_tank.non_causal_tank` over
    :func:`ocp.noncausal.non_causal_optimum`), else None.
    """

    sea: Sea
    boat: Boat
    config: OcpConfig | None
    case: PaperCase | None
    fixed: bool
    start_m_s: float
    cap_search: bool
    warm_start: OptimizationResult | None = None
    irregular: dict | None = None

    def run(self, on_unreachable: Callable[[OptimizationResult], None] | None = None):
        """Solve; judge the reach (speed objective) and, with ``cap_search``, search below an
        unreachable optimum (``on_unreachable(first)`` is called before that search)."""
        if self.irregular is not None:
            kw = dict(self.irregular)
            start = kw.pop("start_policy")
            if kw.pop("whole_tank"):
                from wave_actuator_ocp.ocp.noncausal_tank import non_causal_tank
                return non_causal_tank(self.boat, self.sea, start, **kw)
            from wave_actuator_ocp.ocp.noncausal import non_causal_optimum
            return non_causal_optimum(self.boat, self.sea, start, **kw)
        from wave_actuator_ocp.ocp.optimize import optimize as run
        from wave_actuator_ocp.ocp.reach import judge_result, search_reachable
        res = run(self.boat, self.sea, self.config, self.warm_start)  # checks the hull first
        if self.fixed:
            res.initial_speed = self.case.initial_speed if self.case is not None else None
            return res
        res.initial_speed = self.start_m_s
        verdict = judge_result(res, self.start_m_s)
        if verdict is not None and not verdict.reachable:
            if on_unreachable is not None:
                on_unreachable(res)
            if self.cap_search:
                res = search_reachable(run, self.boat, self.sea, self.config, res,
                                       self.start_m_s) or res
        return res


def optimize_request(sea: Sea | PaperCase, boat: Boat | None = None,
                     config: OcpConfig | None = None, *,
                     warm_start: OptimizationResult | None = None,
                     initial_speed_m_s: float | None = None, cap_search: bool = True,
                     **options: Any) -> OptimizeRequest:
    """The arguments of :func:`optimize` checked and its defaults resolved (nothing solved):
    the one implementation behind :func:`optimize` and ``wave-ocp optimize``."""
    cfg0 = config if isinstance(config, OcpConfig) else OcpConfig()
    variant = options.get("variant", cfg0.variant)
    sea, boat, case = _sea_and_boat(sea, boat, variant if isinstance(variant, str)
                                    else "consistent")
    if config is not None and not isinstance(config, OcpConfig):
        raise InputError("config", "an OcpConfig (or None: OcpConfig())", type(config).__name__)
    if warm_start is not None and not isinstance(warm_start, OptimizationResult):
        raise InputError("warm_start", "an OptimizationResult (or None)",
                         type(warm_start).__name__)
    cap_search = check_bool("cap_search", cap_search)
    regular = as_regular(sea)
    if regular is None:  # the boat's tank (the default boat's: whole) unless ``tank`` says
        return _irregular_request(sea, boat, config, warm_start, initial_speed_m_s, options)
    sea = regular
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
    if start is None:
        start = case.initial_speed if case is not None else 0.0
    return OptimizeRequest(sea, boat, cfg, case, fixed, start, cap_search, warm_start)


def _irregular_request(sea: Sea, boat: Boat, config, warm_start, initial_speed_m_s,
                       options: dict[str, Any]) -> OptimizeRequest:
    """:func:`optimize_request` for a sea of several components: the non-causal optimum of
    the whole tank (a boat with water columns) or of the quasi-steady tank."""
    from wave_actuator_ocp.simulation.laws import LAWS, Policy
    for name, value in (("config", config), ("warm_start", warm_start),
                        ("initial_speed_m_s", initial_speed_m_s)):
        if value is not None:
            raise InputError(name, "None for an irregular sea (the non-causal optimum; "
                             "speed_m_s is its start)", type(value).__name__)
    for k in options:
        if k not in IRREGULAR_OPTIMIZE_OPTIONS:
            raise TypeError(f"optimize() got an unexpected keyword argument {k!r} (an "
                            f"irregular sea takes: {', '.join(IRREGULAR_OPTIMIZE_OPTIONS)})")
    kw = dict(options)
    boat = _irregular_tank(boat, kw.pop("tank", None))
    start = kw.pop("start_policy", "check-valve")
    if isinstance(start, str):
        check_choice("start_policy", start, tuple(LAWS))
        start = Policy.make(start)
    elif not isinstance(start, Policy):
        raise InputError("start_policy", "a Policy or a law's name", type(start).__name__)
    speed, duration = _irregular_run(sea, kw.pop("speed_m_s", None), kw.pop("duration_s", None))
    sim = _irregular_options({k: kw.pop(k) for k in ("ramp_s", "pilot_s",
                                                     "max_unresolved_energy") if k in kw})
    for key, lo, hi in (("window_s", 1.0, 3600.0), ("overlap_s", 0.0, 600.0)):
        if kw.get(key) is not None:
            kw[key] = require_number(key, kw[key], lo, hi, unit="s")
    if kw.get("iterations") is not None:
        kw["iterations"] = check_int("iterations", kw["iterations"], 1, 50)
    if kw.get("max_iter") is not None:
        kw["max_iter"] = check_int("max_iter", kw["max_iter"], 1, 100000)
    whole = bool(boat.tank.inertial)
    if whole:  # the whole tank's start-up: that of every whole-tank record
        from wave_actuator_ocp.simulation.irregular_record import TANK_PILOT_S, TANK_RAMP_S
        sim.setdefault("ramp_s", TANK_RAMP_S)
        sim.setdefault("pilot_s", TANK_PILOT_S)
    irregular = {"start_policy": start, "speed": speed, "duration": duration, **sim,
                 **{k: v for k, v in kw.items() if v is not None}, "whole_tank": whole}
    return OptimizeRequest(sea, boat, None, None, False, speed, False, None, irregular)


def _irregular_tank(boat: Boat, tank: Any) -> Boat:
    """``boat`` for the non-causal optimum with ``tank`` (:data:`models.parameters.
    TANK_MODELS`, the command line's ``--tank`` words; None: the boat's own): ``quasi-steady``
    is ``boat.quasi_steady()``; ``whole`` needs water columns. A tank without water columns
    must be exactly the quasi-steady one (:func:`models.dynamics.require_quasi_steady_tank`)."""
    from wave_actuator_ocp.models.dynamics import require_quasi_steady_tank
    from wave_actuator_ocp.models.parameters import TANK_MODELS
    if tank is not None:
        check_choice("tank", tank, TANK_MODELS)
        if tank == "quasi-steady":
            boat = boat.quasi_steady()
        elif not boat.tank.inertial:
            raise InputError("tank", "quasi-steady (or None) for a boat without water columns "
                             "(the whole tank needs them)", tank)
    if not boat.tank.inertial:
        require_quasi_steady_tank(boat.tank, "an irregular sea (the non-causal optimum)")
    return boat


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
        with a ``[sea]`` table: a causal law simulated in irregular seas, with the whole tank
        by default and ``tank="quasi-steady"`` the quasi-steady one), a study TOML file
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
