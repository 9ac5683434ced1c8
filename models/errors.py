"""Input validation errors shared by the whole toolkit."""
from __future__ import annotations

import math
import numbers
import os
from pathlib import Path


class InputError(ValueError):
    """Bad user input: names the offending field and the allowed range.

    The CLI turns it into a single line on stderr and exit code 2.
    """

    def __init__(self, field: str, allowed: str, value: object | None = None) -> None:
        self.field = field
        self.allowed = allowed
        self.value = value
        got = "" if value is None else f" (got {_shown(value)})"
        super().__init__(f"{field}: must be {allowed}{got}")


def _shown(value: object) -> str:
    """A value as a user typed it: numbers plainly (never ``np.float64(1.5)``), text quoted."""
    try:
        import numpy as np
        if isinstance(value, np.generic):
            value = value.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (bool, int)):
        return str(value)
    text = value if isinstance(value, str) else repr(value)
    # a long value keeps its start and its end (a path's file name is at its end)
    return repr(text) if len(text) <= 80 else repr(text[:36] + "..." + text[-41:])


def require_finite(field: str, value: object) -> float:
    """Return ``value`` as a float or raise :class:`InputError` if non-numeric/NaN/inf."""
    if isinstance(value, bool):
        raise InputError(field, "a finite number", value)
    try:
        x = float(value.strip() if isinstance(value, str) else value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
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


def require_range(field: str, value: object, lo: float, hi: float, lo_open: bool = False,
                  unit: str = "") -> float:
    """Return ``value`` as a float, raising unless lo <= value <= hi (lo < value with
    ``lo_open``)."""
    x = require_finite(field, value)
    if not (lo < x if lo_open else lo <= x) or not x <= hi:
        br = "(" if lo_open else "["
        raise InputError(field, f"in {br}{lo:g}, {hi:g}]{' ' + unit if unit else ''}", value)
    return x


def require_number(field: str, value: object, lo: float, hi: float, lo_open: bool = False,
                   unit: str = "") -> float:
    """As :func:`require_range`, but only for an int or float (a JSON/TOML/API value: the
    text "1025" or a boolean is not a number here)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(field, "a number", value)
    return require_range(field, value, lo, hi, lo_open, unit)


def require_int(field: str, value: object, lo: int, hi: int) -> int:
    """Return ``value`` as an int (an integral number or its text), raising unless in
    [lo, hi]."""
    allowed = f"an integer in [{lo}, {hi}]"
    if isinstance(value, bool):
        raise InputError(field, allowed, value)
    if isinstance(value, str):
        try:
            n = int(value.strip())
        except ValueError:
            raise InputError(field, allowed, value) from None
    elif isinstance(value, numbers.Integral):  # int or a numpy integer
        n = int(value)
    elif isinstance(value, numbers.Real) and float(value).is_integer():
        n = int(value)
    else:
        raise InputError(field, allowed, value)
    if not lo <= n <= hi:
        raise InputError(field, allowed, value)
    return n


def from_mapping(cls, data: object, where: str):
    """Build the frozen dataclass ``cls`` from a JSON/TOML table ``data``: an unknown key, a
    missing required one or a bad value raises :class:`InputError` naming ``where.key``
    (the class validates its values in ``__post_init__``, with field names prefixed by
    ``where``)."""
    from dataclasses import MISSING, fields
    if not isinstance(data, dict):
        raise InputError(where, "a table/object of named values", data)
    names = [f.name for f in fields(cls)]
    for k in data:
        if k not in names:
            raise InputError(f"{where}.{k}", f"a known key (one of: {', '.join(names)})",
                             "unknown key")
    for f in fields(cls):
        if f.name not in data and f.default is MISSING and f.default_factory is MISSING:
            raise InputError(f"{where}.{f.name}", "given")
    for k, v in data.items():
        if isinstance(v, (dict, list)):
            raise InputError(f"{where}.{k}", "a number", v)
    try:
        return cls(**data)
    except InputError as exc:
        if exc.field.startswith(where + "."):
            raise
        raise InputError(f"{where}.{exc.field.split('.')[-1]}", exc.allowed,
                         exc.value) from None
# -- typed checks shared by every entry (TOML, CLI, Python API); ``key`` names the field ------
def check_number(key: str, v: object, lo: float, hi: float, lo_open: bool = False) -> float:
    """A finite int/float (not bool; numpy's numbers too) in [lo, hi] (``lo_open``: (lo, hi])
    as a float."""
    if isinstance(v, (bool, np_bool())) or not isinstance(v, numbers.Real) \
            or not math.isfinite(v):
        raise InputError(key, "a finite number", v)
    if v > hi or v < lo or (lo_open and v == lo):
        br = "(" if lo_open else "["
        raise InputError(key, f"in {br}{lo:g}, {hi:g}]", v)
    return float(v)


def check_int(key: str, v: object, lo: int, hi: int) -> int:
    """An int (not bool; a numpy integer too) in [lo, hi], as a Python int."""
    if isinstance(v, (bool, np_bool())) or not isinstance(v, numbers.Integral):
        raise InputError(key, "an integer", v)
    if not lo <= v <= hi:
        raise InputError(key, f"an integer in [{lo}, {hi}]", v)
    return int(v)


def check_choice(key: str, v: object, options: tuple[str, ...]) -> str:
    """One of ``options``."""
    if v not in options:
        raise InputError(key, f"one of {', '.join(options)}", v)
    return v  # type: ignore[return-value]


def check_bool(key: str, v: object) -> bool:
    """True or False (no truthy stand-ins)."""
    if not isinstance(v, (bool, np_bool())):
        raise InputError(key, "true or false", v)
    return bool(v)


def check_pair(key: str, v: object, lo: float, hi: float, lo_open: bool = False
               ) -> tuple[float, float]:
    """An ordered pair [a, b] of numbers in [lo, hi] (elements named ``key[0]``, ``key[1]``)."""
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise InputError(key, "a list [lo, hi]", v)
    a, b = (check_number(f"{key}[{i}]", x, lo, hi, lo_open) for i, x in enumerate(v))
    if a > b:
        raise InputError(key, "ordered, lo <= hi", v)
    return a, b


def np_bool() -> type:
    """numpy's boolean scalar type (``numpy.bool_``): a truth value, never a number."""
    import numpy as np  # noqa: PLC0415
    return np.bool_


# -- paths: every path a user gives (CLI, TOML, Python API) ----------------------------------
#: Longest name of one path component, bytes (NAME_MAX of Linux and macOS file systems).
NAME_MAX_BYTES = 255
#: Longest whole path, bytes (PATH_MAX of Linux, less its terminating NUL).
PATH_MAX_BYTES = 4095


def require_path(field: str, value: object) -> Path:
    """``value`` (text or an ``os.PathLike``) as a :class:`~pathlib.Path`, or
    :class:`InputError` naming ``field``.

    Refused: anything but text or a path object, an empty path, a NUL character, a name over
    :data:`NAME_MAX_BYTES` or a path over :data:`PATH_MAX_BYTES` (the ``ENAMETOOLONG`` of the
    file system, caught before anything is read or created), and any other error the file
    system gives when asked about the path (a loop of links, no permission to look), except
    that it does not exist (yet): whether it must exist is for its reader to say.
    """
    if isinstance(value, (str, os.PathLike)) and not isinstance(value, bytes):
        text = os.fspath(value)
    else:
        raise InputError(field, "a path (text or a pathlib.Path)",
                         value if isinstance(value, (int, float)) else type(value).__name__)
    if not isinstance(text, str) or not text.strip():
        raise InputError(field, "a non-empty path", text)
    if "\0" in text:
        raise InputError(field, "a path without NUL characters", text)
    try:
        raw = os.fsencode(text)
    except UnicodeError:
        raise InputError(field, "a path the file system can encode", text) from None
    if len(raw) > PATH_MAX_BYTES or max(len(p) for p in raw.split(b"/")) > NAME_MAX_BYTES:
        raise InputError(field, f"a path whose names are at most {NAME_MAX_BYTES} bytes "
                         f"each ({PATH_MAX_BYTES} bytes in all)", text)
    try:
        os.stat(text)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as exc:
        raise InputError(field, "a path the file system accepts",
                         f"{text}: {exc.strerror or exc}") from None
    return Path(text)
