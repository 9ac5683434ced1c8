"""Input validation errors shared by the whole toolkit."""
from __future__ import annotations

import math


class InputError(ValueError):
    """Bad user input: names the offending field and the allowed range.

    The CLI turns it into a single line on stderr and exit code 2.
    """

    def __init__(self, field: str, allowed: str, value: object | None = None) -> None:
        self.field = field
        self.allowed = allowed
        self.value = value
        got = "" if value is None else f" (got {value!r})"
        super().__init__(f"{field}: must be {allowed}{got}")


def require_finite(field: str, value: object) -> float:
    """Return ``value`` as a float or raise :class:`InputError` if non-numeric/NaN/inf."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(field, "a finite number", value) from None
    if not math.isfinite(x):
        raise InputError(field, "a finite number", value)
    return x


def require_positive(field: str, value: object) -> float:
    """Return ``value`` as a float, raising unless it is finite and > 0."""
    x = require_finite(field, value)
    if x <= 0.0:
        raise InputError(field, "> 0", value)
    return x


def require_range(field: str, value: object, lo: float, hi: float) -> float:
    """Return ``value`` as a float, raising unless lo <= value <= hi."""
    x = require_finite(field, value)
    if not lo <= x <= hi:
        raise InputError(field, f"in [{lo:g}, {hi:g}]", value)
    return x


# -- typed checks shared by every entry (TOML, CLI, Python API); ``key`` names the field ------
def check_number(key: str, v: object, lo: float, hi: float, lo_open: bool = False) -> float:
    """A finite int/float (not bool) in [lo, hi] (``lo_open``: (lo, hi]) as a float."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(key, "a finite number", v)
    if v > hi or v < lo or (lo_open and v == lo):
        br = "(" if lo_open else "["
        raise InputError(key, f"in {br}{lo:g}, {hi:g}]", v)
    return float(v)


def check_int(key: str, v: object, lo: int, hi: int) -> int:
    """An int (not bool) in [lo, hi]."""
    if isinstance(v, bool) or not isinstance(v, int):
        raise InputError(key, "an integer", v)
    if not lo <= v <= hi:
        raise InputError(key, f"an integer in [{lo}, {hi}]", v)
    return v


def check_choice(key: str, v: object, options: tuple[str, ...]) -> str:
    """One of ``options``."""
    if v not in options:
        raise InputError(key, f"one of {', '.join(options)}", v)
    return v  # type: ignore[return-value]


def check_bool(key: str, v: object) -> bool:
    """True or False (no truthy stand-ins)."""
    if not isinstance(v, bool):
        raise InputError(key, "true or false", v)
    return v


def check_pair(key: str, v: object, lo: float, hi: float, lo_open: bool = False
               ) -> tuple[float, float]:
    """An ordered pair [a, b] of numbers in [lo, hi] (elements named ``key[0]``, ``key[1]``)."""
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise InputError(key, "a list [lo, hi]", v)
    a, b = (check_number(f"{key}[{i}]", x, lo, hi, lo_open) for i, x in enumerate(v))
    if a > b:
        raise InputError(key, "ordered, lo <= hi", v)
    return a, b
