"""JSON of results: the one ``default`` hook for numpy values (no pickle anywhere), and the one
guarded reader of every file the toolkit reads back (JSON, TOML and CSV text).

Reading is bounded before anything is built from a file: at most :data:`MAX_JSON_BYTES`
(JSON, TOML) or :data:`MAX_TEXT_BYTES` (CSV) bytes, UTF-8 text (a byte-order mark is
accepted), nesting at most :data:`MAX_DEPTH` deep, integers of at most
:data:`MAX_INT_DIGITS` digits, no key given twice and a table/object at the top. Every defect
is one :class:`~wave_actuator_ocp.models.errors.InputError` naming the file.
"""
from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from wave_actuator_ocp.models.errors import InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 only
    import tomli as tomllib

MAX_JSON_BYTES = 64 * 2**20  #: largest JSON or TOML file read back, bytes (64 MiB)
MAX_TEXT_BYTES = 256 * 2**20  #: largest CSV file read back, bytes (256 MiB)
MAX_DEPTH = 64  #: deepest nesting of objects/arrays (tables/arrays in TOML) read back
MAX_INT_DIGITS = 100  #: longest integer literal read back, decimal digits


def json_default(o: Any) -> Any:
    """``json.dumps(..., default=json_default)``: numpy scalars become Python numbers, arrays
    lists, paths strings; anything else a float if it has one, else its ``str``."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    try:
        return float(o)
    except (TypeError, ValueError):
        return str(o)


def plain(o: Any) -> Any:
    """Nested dicts/lists with numpy scalars and arrays turned into Python numbers/lists."""
    if isinstance(o, dict):
        return {str(k): plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [plain(v) for v in o]
    if isinstance(o, np.ndarray):
        return plain(o.tolist())
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    return o


# ------------------------------------------------------------------------ guarded reading
def read_bytes(path: str | Path, field: str | None = None,
               max_bytes: int = MAX_JSON_BYTES) -> bytes:
    """The bytes of the file ``path`` (at most ``max_bytes``); ``field`` (default: the file's
    name) names it in the :class:`InputError` of a missing, unreadable or oversized file."""
    p = Path(path)
    name = field or p.name
    try:
        with p.open("rb") as fh:
            data = fh.read(max_bytes + 1)
    except FileNotFoundError:
        raise InputError(name, "an existing file", str(p)) from None
    except IsADirectoryError:
        raise InputError(name, "a file (this is a directory)", str(p)) from None
    except OSError as exc:
        raise InputError(name, "a readable file", f"{p}: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise InputError(name, f"a file of at most {max_bytes} bytes", str(p))
    return data


def decode_text(data: bytes, field: str) -> str:
    """UTF-8 ``data`` as text (a leading byte-order mark dropped)."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        bad = exc.object[exc.start]  # the undecodable byte (exc.start: after any BOM)
        at = exc.start + (3 if data.startswith(b"\xef\xbb\xbf") else 0)
        raise InputError(field, "UTF-8 text", f"byte {at} is 0x{bad:02x}") from None


def read_text(path: str | Path, field: str | None = None,
              max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of the file ``path`` (CSV), at most ``max_bytes``; a NUL character is
    refused (no text file of the toolkit holds one)."""
    name = field or Path(path).name
    text = decode_text(read_bytes(path, name, max_bytes), name)
    if "\0" in text:
        raise InputError(name, "text without NUL characters", f"NUL at {text.index(chr(0))}")
    return text


def read_csv_table(path: str | Path, name: str, columns: tuple[str, ...]
                   ) -> tuple[list[str], list[list[str]], list[int]]:
    """(header, rows, file line of each row) of the CSV file ``path`` read through
    :func:`read_text` (size, UTF-8, no NUL); ``name`` names the file in the errors. Blank
    rows are skipped; every name in ``columns`` must be in the header (each column named
    once) and every row exactly as long as the header."""
    text = read_text(path, name)
    with io.StringIO(text, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise InputError(name, "non-empty, with header " + ",".join(columns)) from None
        except csv.Error as exc:
            raise InputError(name, "CSV text", f"line 1: {exc}") from None
        for c in columns:
            if c not in header:
                raise InputError(f"{name} column {c}", "present in the header")
        if len(set(header)) != len(header):
            raise InputError(f"{name} header", "each column named once", ",".join(header))
        rows, lines = [], []
        try:
            for row in reader:
                n = reader.line_num
                if not row or all(not x.strip() for x in row):
                    continue
                if len(row) != len(header):
                    raise InputError(f"{name} line {n}", f"{len(header)} fields", len(row))
                rows.append(row)
                lines.append(n)
        except csv.Error as exc:
            raise InputError(name, "CSV text", f"line {reader.line_num}: {exc}") from None
    return header, rows, lines


class _LongInt(ValueError):
    """An integer literal longer than :data:`MAX_INT_DIGITS`."""


class _Duplicate(ValueError):
    """A key given twice in one object."""


def _parse_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _LongInt(len(text.lstrip("-")))
    return int(text)


def _pairs(pairs: list[tuple[str, Any]]) -> dict:
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise _Duplicate(k)
        out[k] = v
    return out


def loads_json(text: str, field: str, object_only: bool = True) -> Any:
    """The JSON object in ``text`` (guarded as in the module text); ``field`` names the file.
    ``object_only=False`` takes any JSON value at the top (a custom warm start)."""
    try:
        data = json.loads(text, parse_int=_parse_int, object_pairs_hook=_pairs)
    except _LongInt as exc:
        raise InputError(field, f"integers of at most {MAX_INT_DIGITS} digits",
                         f"{exc.args[0]} digits") from None
    except _Duplicate as exc:
        raise InputError(field, "an object with each key given once", exc.args[0]) from None
    except RecursionError:
        raise InputError(field, f"JSON nested at most {MAX_DEPTH} deep") from None
    except json.JSONDecodeError as exc:
        raise InputError(field, f"valid JSON ({exc.msg} at line {exc.lineno} column "
                         f"{exc.colno})") from None
    return _checked_tree(data, field, "a JSON object {...}" if object_only else None)


def read_json(path: str | Path, field: str | None = None,
              max_bytes: int = MAX_JSON_BYTES) -> dict:
    """The JSON object of the file ``path``, read through every guard of the module text;
    ``field`` (default: the file's name) names the file in the errors."""
    name = field or Path(path).name
    return loads_json(decode_text(read_bytes(path, name, max_bytes), name), name)


def read_json_or_none(path: str | Path, max_bytes: int = MAX_JSON_BYTES) -> dict | None:
    """The JSON object of the toolkit's own bookkeeping file ``path`` (run.json, row.json,
    study.json, a lock's holder), or None when it is missing or damaged in any way (through
    the guards of :func:`read_json`: a deep, huge or non-UTF-8 file is damaged, not a crash)."""
    try:
        return read_json(path, max_bytes=max_bytes)
    except (OSError, InputError):
        return None


def read_toml(path: str | Path, field: str | None = None,
              max_bytes: int = MAX_JSON_BYTES) -> dict:
    """The table of the TOML file ``path``, read through the guards of :func:`read_json`;
    ``field`` (default: the file's name) names it, every error's value holds the path.
    (``tomllib`` has no integer hook: a literal over Python's own 4300-digit limit is caught
    as it converts, shorter ones are checked after parsing.)"""
    p = Path(path)
    name = field or p.name
    try:
        text = decode_text(read_bytes(p, name, max_bytes), name)
        try:
            doc = tomllib.loads(text)
        except RecursionError:
            raise InputError(name, f"TOML nested at most {MAX_DEPTH} deep") from None
        except tomllib.TOMLDecodeError as exc:
            raise InputError(name, f"valid TOML ({exc})") from None
        except ValueError:  # int() of a literal over sys.get_int_max_str_digits()
            raise InputError(name, f"integers of at most {MAX_INT_DIGITS} digits") from None
        return _checked_tree(doc, name, "a TOML table")
    except InputError as exc:
        shown = str(p) if exc.value is None or exc.value == str(p) else f"{p}: {exc.value}"
        raise InputError(exc.field, exc.allowed, shown) from None


def _checked_tree(data: Any, field: str, top: str | None) -> Any:
    """``data`` if it is a dict (any value for ``top`` None) nested at most :data:`MAX_DEPTH`
    deep whose integers have at most :data:`MAX_INT_DIGITS` digits (walked without
    recursion)."""
    if top is not None and not isinstance(data, dict):
        raise InputError(field, f"{top} at the top", type(data).__name__)
    # 10**MAX_INT_DIGITS has MAX_INT_DIGITS + 1 digits
    limit = 10**MAX_INT_DIGITS
    stack: list[tuple[Any, int]] = [([data], 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise InputError(field, f"nested at most {MAX_DEPTH} deep", f"depth {depth}")
        items = node.values() if isinstance(node, dict) else node
        for v in items:
            if isinstance(v, (dict, list)):
                stack.append((v, depth + 1))
            elif isinstance(v, int) and not isinstance(v, bool) and abs(v) >= limit:
                raise InputError(field, f"integers of at most {MAX_INT_DIGITS} digits",
                                 f"{len(str(abs(v)))} digits")
    return data


# ------------------------------------------------------------------- fields of a record
def key_of(where: str, key: str) -> str:
    """The name of ``key`` inside the record ``where`` (``where.key``; ``key`` at the top)."""
    return f"{where}.{key}" if where else key


def require_object(where: str, value: object, required: tuple[str, ...] = (),
                   optional: tuple[str, ...] = (), closed: bool = True) -> dict:
    """``value`` if it is a JSON object holding every ``required`` key and (``closed``) no key
    outside ``required`` + ``optional``; :class:`InputError` naming the key otherwise."""
    if not isinstance(value, dict):
        raise InputError(where or "top level", "a JSON object {...}",
                         type(value).__name__ if isinstance(value, (list, dict)) else value)
    for k in required:
        if k not in value:
            raise InputError(key_of(where, k), "given (a required key)")
    if closed:
        known = (*required, *optional)
        for k in value:
            if k not in known:
                raise InputError(key_of(where, str(k)), f"a known key (one of: "
                                 f"{', '.join(known)})", "unknown key")
    return value


def require_text(where: str, value: object, choices: tuple[str, ...] | None = None,
                 max_len: int = 4096) -> str:
    """A JSON string (one of ``choices`` when given) of at most ``max_len`` characters."""
    if choices is not None:
        if not isinstance(value, str) or value not in choices:
            raise InputError(where, f"one of {', '.join(choices)}", value)
        return value
    if not isinstance(value, str) or len(value) > max_len:
        raise InputError(where, f"text of at most {max_len} characters", value)
    return value


def require_flag(where: str, value: object) -> bool:
    """A JSON ``true`` or ``false``."""
    if not isinstance(value, bool):
        raise InputError(where, "true or false", value)
    return value


def require_json_number(where: str, value: object) -> float:
    """A JSON number of any value (NaN included: a figure of a record that is reported, not
    computed with); text, booleans, lists and objects are refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(where, "a number", value)
    return float(value)
