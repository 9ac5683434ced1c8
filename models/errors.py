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
