"""Arguments and look-ups shared by several sub-commands."""
from __future__ import annotations

import argparse

from wave_actuator_ocp.models import VARIANTS, Boat, SeaState, paper_case
from wave_actuator_ocp.models.errors import InputError, require_finite
from wave_actuator_ocp.models.paper_cases import PaperCase
from wave_actuator_ocp.models.parameters import check_speed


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


def add_hydraulics_arguments(p: argparse.ArgumentParser, optimise: bool) -> None:
    """Water columns, plate mass, tank-water inertia, spring (and its bounds when optimising)."""
    p.add_argument("--nozzle-length", default=None,
                   help="effective water-column length of the nozzle incl. end correction, m "
                        "(default 0.5 m pipe + 0.85 r; 0 = quasi-steady flows, inlet too)")
    p.add_argument("--inlet-length", default=None,
                   help="effective water-column length of the inlet, m (default pi r_in / 2)")
    p.add_argument("--plate-mass", default=None, help="plate mass, kg (default 300)")
    p.add_argument("--tank-water-inertia", default=None,
                   help="on|off: the water above the plate rides with the hull (default on)")
    p.add_argument("--spring-neutral", default=None,
                   help="spring neutral plate position z_n, m (default mid-stroke)")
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
                      tank_water_inertia=None, spring_neutral=None, spring_stiffness=None
                      ) -> dict:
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
    if spring_stiffness is not None:
        ch["stiffness"] = require_finite("spring-stiffness", spring_stiffness)
    return ch


def apply_hydraulics(args: argparse.Namespace, boat: Boat) -> Boat:
    """``boat`` with the hydraulic CLI options applied (validated by :class:`Tank`)."""
    ch = hydraulic_changes(args.nozzle_length, args.inlet_length, args.plate_mass,
                           args.tank_water_inertia, args.spring_neutral, args.spring_stiffness)
    return boat.with_tank(**ch) if ch else boat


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
