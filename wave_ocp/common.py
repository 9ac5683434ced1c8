"""Arguments and look-ups shared by several sub-commands."""
from __future__ import annotations

import argparse

from wave_actuator_ocp.models import VARIANTS, Boat, SeaState, paper_case
from wave_actuator_ocp.models.errors import InputError, require_finite, require_path, \
    require_range
from wave_actuator_ocp.models.paper_cases import PaperCase
from wave_actuator_ocp.models.parameters import TANK_MODELS, VALVE_CLOSURES, check_speed, \
    tank_model_changes
from wave_actuator_ocp.models.waves import MAX_DURATION_S


#: The command-line arguments that are paths (``argparse`` name -> the option as typed).
PATH_ARGUMENTS = {"out": "out", "dir": "dir", "hull": "hull", "schedule": "schedule",
                  "study": "study", "policy_file": "policy-file"}


def check_path_arguments(args: argparse.Namespace) -> None:
    """Every path argument given to a sub-command through :func:`models.errors.require_path`
    (before the command runs: a name over 255 bytes is one line and exit code 2, never an
    ``OSError`` from deep inside)."""
    for attr, option in PATH_ARGUMENTS.items():
        value = getattr(args, attr, None)
        if value is not None:
            require_path(option, value)


def add_sea_state_arguments(p: argparse.ArgumentParser) -> None:
    """``--case N | --height H --frequency F [--heading DEG]``."""
    p.add_argument("--case", help="paper case 1-4 (sea state, tank coefficients, speed)")
    p.add_argument("--height", help="wave height H, m")
    p.add_argument("--frequency", help="wave frequency f, Hz")
    p.add_argument("--heading", default=None, help="wave heading, deg (180 = head seas)")


def add_model_argument(p: argparse.ArgumentParser, default: str) -> None:
    """``--model paper|consistent``."""
    p.add_argument("--model", default=default, help=f"variant: {' or '.join(VARIANTS)}")


def parse_model(value: str) -> str:
    """Validated variant name."""
    if value not in VARIANTS:
        raise InputError("model", f"one of {', '.join(VARIANTS)}", value)
    return value


def parse_float(field: str, value: object) -> float:
    """A finite float, or an InputError naming ``field``."""
    return require_finite(field, value)


def parse_speed(field: str, value: object) -> float:
    """A boat speed, m/s, in :data:`models.parameters.SPEED_RANGE` (ahead; 0 = rest)."""
    return check_speed(field, value)


def resolve_sea_state(args: argparse.Namespace) -> tuple[SeaState, Boat, PaperCase | None]:
    """Sea state and boat from ``--case`` or ``--height/--frequency/--heading``."""
    if args.case is not None:
        if args.height is not None or args.frequency is not None:
            raise InputError("case", "given alone, without --height/--frequency")
        case = paper_case(args.case)
        sea = case.sea
        if args.heading is not None:
            sea = SeaState(sea.height, sea.frequency_hz, parse_float("heading", args.heading))
        return sea, case.boat, case
    if args.height is None or args.frequency is None:
        raise InputError("height", "given together with --frequency (or use --case 1-4)")
    heading = 180.0 if args.heading is None else parse_float("heading", args.heading)
    sea = SeaState(parse_float("height", args.height), parse_float("frequency", args.frequency),
                   heading)
    return sea, Boat(), None


def add_spectrum_arguments(p: argparse.ArgumentParser, duration: bool = False) -> None:
    """``--spectrum jonswap|pm --hs M (--tp S | --te S) [--gamma G] [--seed N]
    [--components N]`` (and ``--duration S`` where the command has none of its own)."""
    g = p.add_argument_group("irregular sea (instead of --case / --height --frequency)")
    g.add_argument("--spectrum", help="jonswap or pm (Pierson-Moskowitz)")
    g.add_argument("--hs", help="significant wave height H_m0, m")
    g.add_argument("--tp", help="peak period T_p, s")
    g.add_argument("--te", help="energy period T_e, s (instead of --tp)")
    g.add_argument("--gamma", help="JONSWAP peak enhancement (default: IEC TS 62600-2 rule)")
    g.add_argument("--seed", help="seed of the random phases (default 0)")
    g.add_argument("--components", help="number of components (default: bins of 1/duration)")
    if duration:
        g.add_argument("--duration", help="record duration and repeat period, s (default 1200)")
    g.add_argument("--ramp", help="half-cosine ramp of the wave before the record, s "
                   "(default 60, the whole tank 20; excluded from the statistics)")
    g.add_argument("--pilot", help="pilot after the ramp with a reduced surge inertia, s "
                   "(default 120; excluded from the statistics)")
    g.add_argument("--max-unresolved-energy",
                   help="fraction of the sea's energy m0 a BEM hull may meet above the "
                   "frequencies its database resolves, at the start speed: those components "
                   "are cut and the fraction reported; more is refused (default 0.02, in [0, 1))")


def start_up(args: argparse.Namespace) -> dict:
    """The irregular-sea run settings: ``ramp_s`` and ``pilot_s`` of ``--ramp`` / ``--pilot``
    and ``max_unresolved_energy`` of ``--max-unresolved-energy`` (defaults where not given):
    keywords of :func:`simulation.irregular.simulate_irregular` and its callers."""
    from wave_actuator_ocp.models.hull import DEFAULT_MAX_UNRESOLVED_ENERGY, \
        check_max_unresolved_energy
    from wave_actuator_ocp.simulation.irregular import DEFAULT_PILOT_S, DEFAULT_RAMP_S
    out = {}
    for key, name, default in (("ramp_s", "ramp", DEFAULT_RAMP_S),
                               ("pilot_s", "pilot", DEFAULT_PILOT_S)):
        v = getattr(args, name, None)
        val = default if v is None else parse_float(name, v)
        if not 0.0 <= val <= 3600.0:
            raise InputError(name, "in [0, 3600] s", v)
        out[key] = val
    v = getattr(args, "max_unresolved_energy", None)
    out["max_unresolved_energy"] = DEFAULT_MAX_UNRESOLVED_ENERGY if v is None else \
        check_max_unresolved_energy(v, "max-unresolved-energy")
    return out


def sea_as_met(boat: Boat, sea, speed: float, sim: dict):
    """``sea`` as ``boat``'s hull meets it from ``speed`` (m/s): cut to the frequencies a BEM
    database resolves (:func:`models.hull.resolve_irregular` with ``sim``'s
    ``max_unresolved_energy``), with a one-line note on stdout when components are cut; an
    :class:`InputError` (exit 2) before any work when they carry more than the option allows."""
    return sea_and_cut(boat, sea, speed, sim)[0]


def range_note(summary: dict) -> str | None:
    """One line when a run's mean speed took the boat past the speed up to which the sea's
    kept components are met resolved (``left_resolved_range``), else None."""
    if not summary.get("left_resolved_range"):
        return None
    rr = summary.get("resolved_range", {})
    frac = rr.get("energy_fraction_unresolved_at_mean_speed", float("nan"))
    return (f"note: the mean speed {summary['mean_speed_m_s']:.4g} m/s is above "
            f"{summary['resolved_speed_max_m_s']:.4g} m/s, up to which the hull database "
            f"resolves every component kept; {100 * frac:.3g} % of m0 is met unresolved at the "
            f"mean speed (left_resolved_range in summary.json)")


def _int(field: str, value: object, lo: int, hi: int) -> int:
    try:
        v = int(str(value))
    except ValueError:
        raise InputError(field, f"an integer in [{lo}, {hi}]", value) from None
    if not lo <= v <= hi:
        raise InputError(field, f"an integer in [{lo}, {hi}]", value)
    return v


def resolve_spectral_sea(args: argparse.Namespace, default_duration: float = 1200.0):
    """The :class:`SpectralSea` of ``--spectrum ...``, or None when no spectrum is given."""
    from wave_actuator_ocp.models.spectra import MAX_COMPONENTS, SPECTRA, SpectralSea
    keys = ("hs", "tp", "te", "gamma", "seed", "components", "max_unresolved_energy")
    if getattr(args, "spectrum", None) is None:
        given = [k for k in keys if getattr(args, k, None) is not None]
        if given:
            raise InputError(given[0].replace("_", "-"),
                             "given together with --spectrum jonswap|pm")
        return None
    if args.spectrum not in SPECTRA:
        raise InputError("spectrum", f"one of {', '.join(SPECTRA)}", args.spectrum)
    for k in ("case", "height", "frequency"):
        if getattr(args, k, None) is not None:
            raise InputError(k, "not given with --spectrum (an irregular sea)")
    if args.hs is None:
        raise InputError("hs", "given with --spectrum (significant wave height, m)")
    if (args.tp is None) == (args.te is None):
        raise InputError("tp", "given, or --te instead (exactly one of them)")
    hs = parse_float("hs", args.hs)
    gamma = None if args.gamma is None else parse_float("gamma", args.gamma)
    seed = 0 if args.seed is None else _int("seed", args.seed, 0, 2**63 - 1)
    comps = None if args.components is None else _int("components", args.components, 1,
                                                      MAX_COMPONENTS)
    dur = getattr(args, "duration", None)
    duration = default_duration if dur is None else parse_float("duration", dur)
    if not 0 < duration <= MAX_DURATION_S:
        raise InputError("duration", f"in (0, {MAX_DURATION_S:g}] s", dur)
    heading = 180.0 if getattr(args, "heading", None) is None else \
        parse_float("heading", args.heading)
    kw = dict(heading_deg=heading, seed=seed, duration_s=duration, components_n=comps)
    if args.te is not None:
        return SpectralSea.from_energy_period(args.spectrum, hs, parse_float("te", args.te),
                                              gamma, **kw)
    return SpectralSea(args.spectrum, hs, parse_float("tp", args.tp), gamma, **kw)


def add_policy_arguments(p: argparse.ArgumentParser) -> None:
    """``--policy NAME`` and ``--policy-file policy.json``."""
    from wave_actuator_ocp.simulation.laws import POLICIES
    p.add_argument("--policy", help=f"valve law: {' | '.join(POLICIES)}")
    p.add_argument("--policy-file", help="a policy.json with tuned parameters")


def add_hydraulics_arguments(p: argparse.ArgumentParser, optimise: bool) -> None:
    """The tank model, then water columns, plate mass, tank-water inertia and header, spring
    (and its bounds when optimising) over it."""
    p.add_argument("--tank", default=None,
                   help="tank model: whole (every hydraulic effect; default) or quasi-steady "
                        "(the paper's tank: no water columns, plate mass or tank-water "
                        "inertia; the only one of the paper variant; an irregular sea or a "
                        "causal law runs it on the fixed-step simulator, the whole tank on the "
                        "event-driven one), applied before the options below")
    p.add_argument("--nozzle-length", default=None,
                   help="effective water-column length of the nozzle incl. end correction, m "
                        "(default 0.585 = a 0.5 m pipe + 0.85 r; 0 = quasi-steady flows)")
    p.add_argument("--inlet-length", default=None,
                   help="effective water-column length of the inlet, m (default: the "
                        "nozzle's, an inlet nozzle of the same construction; a bare hole in the "
                        "hull bottom is pi r_in / 2 = 0.157 m)")
    p.add_argument("--plate-mass", default=None, help="plate mass, kg (default 300, a 5 x 2 m "
                   "stiffened aluminium plate; needs a nozzle column)")
    p.add_argument("--tank-water-inertia", default=None,
                   help="on|off: the water above the plate rides with the hull (default on)")
    p.add_argument("--tank-header", default=None,
                   help="tank header h_0, m: the water height above the plate at the top of "
                        "its stroke; the water height is H_t - z_t + h_0 (default 0.2 = one "
                        "port diameter; matters with --tank-water-inertia on)")
    p.add_argument("--spring-neutral", default=None,
                   help="spring neutral plate position z_n, m (default mid-stroke with a nozzle "
                        "column, else 0)")
    p.add_argument("--valve-closure", default=None,
                   help="instant|at-rest: a commanded closure stops a flowing column at once "
                        "(its kinetic energy lost in the water hammer; default) or waits for "
                        "it to stop")
    p.add_argument("--spring-stiffness", default=None,
                   help="spring stiffness c_t, N/m" + (" (fixes c_t instead of optimising it)"
                                                       if optimise else ""))
    if optimise:
        p.add_argument("--c-t-bounds", default=None,
                       help="bounds LO,HI of the optimised c_t, N/m (default 0,5e7)")


def parse_on_off(field: str, value: str) -> bool:
    """'on'/'off' (also true/false, 1/0) as a bool, else an InputError naming ``field``."""
    v = str(value).strip().lower()
    if v in ("on", "true", "1", "yes"):
        return True
    if v in ("off", "false", "0", "no"):
        return False
    raise InputError(field, "on or off", value)


def parse_bounds(field: str, value: str) -> tuple[float, float]:
    """'LO,HI' as two floats 0 <= LO <= HI."""
    parts = str(value).split(",")
    if len(parts) != 2:
        raise InputError(field, "two numbers LO,HI", value)
    lo, hi = (require_finite(field, v) for v in parts)
    if not 0.0 <= lo <= hi:
        raise InputError(field, "0 <= LO <= HI", value)
    return lo, hi


def hydraulic_changes(nozzle_length=None, inlet_length=None, plate_mass=None,
                      tank_water_inertia=None, spring_neutral=None, spring_stiffness=None,
                      valve_closure=None, tank_header=None) -> dict:
    """Tank field changes from the hydraulic options (strings or numbers; None = default).

    A nozzle length of 0 (quasi-steady flows) also zeroes the inlet length and the plate mass
    unless they are given."""
    ch: dict = {}
    if nozzle_length is not None:
        ch["nozzle_length_m"] = require_finite("nozzle-length", nozzle_length)
        if ch["nozzle_length_m"] == 0.0:
            ch.setdefault("inlet_length_m", 0.0)
            ch.setdefault("plate_mass_kg", 0.0)
    if inlet_length is not None:
        ch["inlet_length_m"] = require_finite("inlet-length", inlet_length)
    if plate_mass is not None:
        ch["plate_mass_kg"] = require_finite("plate-mass", plate_mass)
    if tank_water_inertia is not None:
        ch["tank_water_inertia"] = tank_water_inertia if isinstance(tank_water_inertia, bool) \
            else parse_on_off("tank-water-inertia", tank_water_inertia)
    if spring_neutral is not None:
        ch["spring_neutral_m"] = require_finite("spring-neutral", spring_neutral)
    if tank_header is not None:
        ch["tank_header_m"] = require_range("tank-header", tank_header, 0.0, 10.0, unit="m")
    if spring_stiffness is not None:
        ch["stiffness"] = require_finite("spring-stiffness", spring_stiffness)
    if valve_closure is not None:
        ch["valve_closure"] = parse_closure("valve-closure", valve_closure)
    return ch


def parse_closure(field: str, value: str) -> str:
    """'instant' or 'at-rest' (also at_rest) as the :attr:`Tank.valve_closure` value."""
    v = str(value).strip().lower().replace("-", "_")
    if v not in VALVE_CLOSURES:
        raise InputError(field, "instant or at-rest", value)
    return v


#: The paper variant in the tank options' messages: it takes the quasi-steady tank only (its
#: equations have no water columns).
PAPER_VARIANT_TANK = "the paper variant"


def parse_tank_model(field: str, value: object) -> str:
    """``whole`` or ``quasi-steady`` (also quasi_steady) as a tank model
    (:data:`models.parameters.TANK_MODELS`), else an InputError naming ``field``."""
    v = str(value).strip().lower().replace("_", "-")
    if v not in TANK_MODELS:
        raise InputError(field, " or ".join(TANK_MODELS), value)
    return v


def apply_hydraulics(args: argparse.Namespace, boat: Boat,
                     quasi_steady_only: str | None = None) -> Boat:
    """``boat`` with the tank CLI options applied (validated by :class:`Tank`): ``--tank
    quasi-steady`` (:data:`models.parameters.QUASI_STEADY`) first, then the hydraulic options
    (:func:`models.parameters.tank_model_changes`).

    ``quasi_steady_only`` names the part that takes the quasi-steady tank only (the paper
    variant): there the quasi-steady tank is the default, and ``--tank whole``
    or an option that needs the water columns is refused (one line, exit 2;
    :func:`models.dynamics.require_quasi_steady_tank`)."""
    given = getattr(args, "tank", None)
    model = None if given is None else parse_tank_model("tank", given)
    if quasi_steady_only is not None:
        if model == "whole":
            raise InputError("tank", f"quasi-steady for {quasi_steady_only} (it takes the "
                             "quasi-steady tank only: no water columns)", given)
        model = "quasi-steady"
    ch = hydraulic_changes(args.nozzle_length, args.inlet_length, args.plate_mass,
                           args.tank_water_inertia, args.spring_neutral, args.spring_stiffness,
                           args.valve_closure, args.tank_header)
    ch = tank_model_changes(model or "whole", ch)  # QUASI_STEADY first for quasi-steady
    boat = boat.with_tank(**ch) if ch else boat
    if quasi_steady_only is not None:
        from wave_actuator_ocp.models.dynamics import require_quasi_steady_tank
        require_quasi_steady_tank(boat.tank, quasi_steady_only)
    return boat


def irregular_boat(args: argparse.Namespace, boat: Boat, where: str) -> Boat:
    """The boat of an irregular sea or a causal law (``where``): ``boat`` with the tank
    options applied (:func:`apply_hydraulics`: the whole tank by default, ``--tank
    quasi-steady`` the paper's); prints the one ``tank: ...`` line (:func:`tank_line`).

    A tank that has no water columns must be exactly the quasi-steady one (the fixed-step
    simulator's; :func:`models.dynamics.require_quasi_steady_tank`), else one line, exit 2."""
    boat = apply_hydraulics(args, boat) if hasattr(args, "nozzle_length") else boat
    if not boat.tank.inertial:
        from wave_actuator_ocp.models.dynamics import require_quasi_steady_tank
        require_quasi_steady_tank(boat.tank, where)
    print(f"tank: {tank_line(boat)}", flush=True)
    return boat


def tank_line(boat: Boat) -> str:
    """What an irregular-sea run says of its tank: the whole tank's water columns (m), plate
    mass (kg), tank water and closure law, or the quasi-steady tank
    (:data:`models.dynamics.IRREGULAR_TANK`)."""
    if not boat.tank.inertial:
        from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
        return IRREGULAR_TANK
    h = boat.tank.hydraulics()
    return (f"whole (water columns L_out = {h['nozzle_length_m']:.4g} m, L_in = "
            f"{h['inlet_length_m']:.4g} m, plate mass {h['plate_mass_kg']:.4g} kg, tank water "
            f"{'on' if h['tank_water_inertia'] else 'off'}, closure "
            f"{h['valve_closure'].replace('_', '-')}; the event-driven whole-tank simulator)")


def record_settings(args: argparse.Namespace, boat: Boat) -> dict:
    """:func:`start_up` for ``boat``'s tank: the keywords of
    :func:`simulation.irregular_record.simulate_record` (and the tuner). With the whole tank a
    ramp or pilot not given is None: the event-driven simulator's own default
    (:data:`simulation.irregular_record.TANK_RAMP_S`, ``TANK_PILOT_S``)."""
    sim = start_up(args)
    if boat.tank.inertial:
        for key, name in (("ramp_s", "ramp"), ("pilot_s", "pilot")):
            if getattr(args, name, None) is None:
                sim[key] = None
    return sim


def sea_and_cut(boat: Boat, sea, speed: float, sim: dict):
    """(``sea`` as ``boat``'s hull meets it from ``speed`` m/s, the cut made or None):
    :func:`sea_as_met` with the :class:`models.hull.ResolvedCut` kept for the record."""
    from wave_actuator_ocp.models.hull import resolve_irregular
    met, cut = resolve_irregular(boat.hull, sea, speed, sim["max_unresolved_energy"])
    if cut is not None and cut.components_cut:
        print(cut.note(), flush=True)
    return met, cut


def run_record(boat: Boat, sea, policy, speed: float, sim: dict, cut=None,
               duration: float | None = None, hold_speed: bool = False):
    """One irregular-sea record of either tank (:func:`simulation.irregular_record.
    simulate_record`) of ``sea`` (already met: :func:`sea_and_cut`) under ``policy`` from
    ``speed`` (m/s) for ``duration`` s (default the sea's); the whole tank's summary gets the
    resolved-range keys of ``cut`` (:func:`models.hull.resolved_range_report`), as the
    fixed-step simulator's has them."""
    from wave_actuator_ocp.simulation.irregular_record import simulate_record
    res = simulate_record(boat, sea, policy, speed=speed, duration=duration,
                          ramp_s=sim.get("ramp_s"), pilot_s=sim.get("pilot_s"),
                          max_unresolved_energy=sim["max_unresolved_energy"],
                          hold_speed=hold_speed)
    if boat.tank.inertial:
        from wave_actuator_ocp.models.hull import resolved_range_report
        res.summary.update(resolved_range_report(boat.hull, sea, cut,
                                                 res.summary["mean_speed_m_s"]))
    return res


def spring_of_policy_file(args: argparse.Namespace, boat: Boat) -> Boat:
    """``boat`` with the spring c_t a ``--policy-file`` names (``c_t_N_per_m``: the one the
    law was tuned or run with), unless ``--spring-stiffness`` fixes it or the file names none."""
    if getattr(args, "policy_file", None) is None or \
            getattr(args, "spring_stiffness", None) is not None:
        return boat
    from wave_actuator_ocp.simulation.irregular_io import policy_file_c_t
    c_t = policy_file_c_t(args.policy_file)
    return boat if c_t is None else boat.with_tank(stiffness=c_t)


def spring_of_schedule_file(args: argparse.Namespace, boat: Boat) -> Boat:
    """``boat`` with the spring of the whole-tank ``schedule.json`` beside a ``--schedule``
    file (its ``tank_parameters.stiffness``: the spring the schedule was optimised for),
    unless ``--spring-stiffness`` fixes it, the tank is not the whole tank or no such record
    is there; one printed line says so when it is applied."""
    sched = getattr(args, "schedule", None)
    if sched is None or getattr(args, "spring_stiffness", None) is not None \
            or not boat.tank.inertial:
        return boat
    from pathlib import Path

    from wave_actuator_ocp.jsonio import read_json_or_none
    p = Path(sched)
    rec = read_json_or_none((p if p.is_dir() else p.parent) / "schedule.json")
    tank = rec.get("tank_parameters") if isinstance(rec, dict) else None
    c = tank.get("stiffness") if isinstance(tank, dict) else None
    if c is None:
        return boat
    c = require_finite("schedule.json tank_parameters.stiffness", c)
    if c < 0:
        raise InputError("schedule.json tank_parameters.stiffness", ">= 0 N/m", c)
    print(f"spring c_t = {c:.6g} N/m, the schedule's (its schedule.json; "
          "--spring-stiffness overrides it)", flush=True)
    return boat.with_tank(stiffness=c)


#: The sea-state figures that make a realisation: a time-series schedule made in a sea that
#: differs in any of them was made for other waves.
REALISATION_KEYS = ("spectrum", "hm0_m", "tp_s", "gamma", "seed", "duration_s", "heading_deg")


def schedule_sea_note(args: argparse.Namespace, sea) -> str | None:
    """One line when a ``--schedule`` time series was made for another realisation than
    ``sea`` (its ``schedule.json``'s ``sea_state`` differs in :data:`REALISATION_KEYS`): a
    non-causal schedule fits its own waves only. None otherwise or without a record."""
    sched = getattr(args, "schedule", None)
    figures = getattr(sea, "figures", None)
    if sched is None or figures is None:
        return None
    from pathlib import Path

    from wave_actuator_ocp.jsonio import read_json_or_none
    p = Path(sched)
    rec = read_json_or_none((p if p.is_dir() else p.parent) / "schedule.json")
    made = rec.get("sea_state") if isinstance(rec, dict) else None
    if not isinstance(made, dict):
        return None
    now = figures(1025.0)
    differ = [k for k in REALISATION_KEYS if k in made and k in now and made[k] != now[k]]
    if not differ:
        return None
    shown = ", ".join(f"{k} {made[k]} (now {now[k]})" for k in differ)
    return (f"note: the schedule was made for another realisation ({shown}); a time series "
            "fits the waves it was made for only")


def c_t_bounds(args: argparse.Namespace, default: tuple[float, float]) -> tuple[float, float]:
    """c_t bounds: fixed by --spring-stiffness, else --c-t-bounds, else ``default``."""
    if args.spring_stiffness is not None:
        c = require_finite("spring-stiffness", args.spring_stiffness)
        if c < 0:
            raise InputError("spring-stiffness", ">= 0 N/m", args.spring_stiffness)
        return (c, c)
    if getattr(args, "c_t_bounds", None) is not None:
        return parse_bounds("c-t-bounds", args.c_t_bounds)
    return default
