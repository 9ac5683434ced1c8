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
