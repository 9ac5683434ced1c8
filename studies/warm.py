"""Warm starts of a sweep and their file form: plain arrays, never pickles.

A :class:`WarmStart` (a neighbour's relaxed and/or switching-time polish NLP solution: x and
the multipliers, and the polish NLP's stage structure) is stored as ``warm_start.npz``
(numeric arrays plus one JSON text array; read with ``allow_pickle=False``); any other warm
start a custom ``solve_one`` returns must be plain JSON and is stored as ``warm_start.json``.
A file that cannot be read back whole -- not a zip, a missing or damaged array or key, a value
of the wrong kind, an object array (never unpickled), an invalid stage structure -- is
ignored: :func:`decode` gives None (a cold start) and says why on stderr.

Layout of ``warm_start.npz``: ``meta`` (JSON: ``key``, ``nlp_signature``, ``parts``, the
relaxed solve's scalars at the top, the polish's under ``polish``, ``polish_stages``), the
relaxed arrays ``x``, ``lam_x``, ``lam_g``, ``p`` and the polish arrays ``polish_x``,
``polish_lam_x``, ``polish_lam_g``, ``polish_p``. A file without ``parts`` (written before
the polish was carried) holds the relaxed solution only.
"""
from __future__ import annotations

import io
import json
import math
import numbers
import sys
import zipfile
from dataclasses import dataclass
from typing import Any

import numpy as np

from wave_actuator_ocp.models.errors import InputError

NPZ_FILE, JSON_FILE = "warm_start.npz", "warm_start.json"
_ARRAYS = ("x", "lam_x", "lam_g", "p")
_SCALARS = ("f", "status", "success", "iterations", "solve_time_s", "max_constraint_violation")
PARTS = ("relaxed", "polish")  #: the solutions a warm start may carry
_PREFIX = {"relaxed": "", "polish": "polish_"}  #: array name prefix of each part
#: Total collocation intervals of a polish stage structure a warm start may carry (the
#: transcription's range of ``intervals``, with room for a finer polish mesh).
STAGE_INTERVALS = (4, 4000)
MAX_STAGES = 1000  #: stages of a polish structure a warm start may carry


@dataclass
class WarmStart:
    """Warm start from a neighbour: its relaxed solution and/or its switching-time polish
    (x, multipliers) with the polish NLP's stage structure (either solution may be None,
    not both).

    ``polish_stages`` is ``((intervals, (u_out, u_in)), ...)``: per stage its number of
    collocation intervals and its fixed openings (0 or 1), as
    :attr:`ocp.transcription.PeriodicNlp.stages`; the receiving process rebuilds (or finds
    cached) the polish NLP of that structure (:func:`ocp.transcription.get_polish_nlp`).
    """

    key: str
    nlp_signature: tuple
    relaxed: Any = None  #: ocp.transcription.Solution without its 'extra', or None
    polish: Any = None  #: ocp.transcription.Solution without its 'extra', or None
    polish_stages: tuple | None = None  #: the polish NLP's stages (with ``polish``)

    def parts(self) -> tuple[str, ...]:
        """The solutions carried, in :data:`PARTS` order."""
        return tuple(k for k in PARTS if getattr(self, k) is not None)


def check_stages(field: str, stages: Any) -> tuple:
    """A polish stage structure as ``((int, (float, float)), ...)``; :class:`InputError`
    naming the field unless every stage has a whole number of intervals >= 1 and openings
    (u_out, u_in) of 0 or 1, and the intervals total within :data:`STAGE_INTERVALS`."""
    from wave_actuator_ocp.models.errors import check_int
    if not isinstance(stages, (list, tuple)) or not 1 <= len(stages) <= MAX_STAGES:
        raise InputError(field, f"a list of 1 to {MAX_STAGES} stages "
                         "[intervals, [u_out, u_in]]", type(stages).__name__)
    out = []
    for i, st in enumerate(stages):
        where = f"{field}[{i}]"
        if not isinstance(st, (list, tuple)) or len(st) != 2 \
                or not isinstance(st[1], (list, tuple)) or len(st[1]) != 2:
            raise InputError(where, "a stage [intervals, [u_out, u_in]]", st)
        n = check_int(f"{where} intervals", st[0], 1, STAGE_INTERVALS[1])
        u = []
        for j, v in enumerate(st[1]):
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or v not in (0, 1):
                raise InputError(f"{where} openings[{j}]", "0 or 1", v)
            u.append(float(v))
        out.append((n, tuple(u)))
    total = sum(n for n, _ in out)
    lo, hi = STAGE_INTERVALS
    if not lo <= total <= hi:
        raise InputError(f"{field} intervals", f"a total in [{lo}, {hi}]", total)
    return tuple(out)


def encode(warm: Any) -> tuple[str, bytes]:
    """(file name, bytes) of a warm start (TypeError if it is neither a WarmStart nor JSON;
    ValueError for a WarmStart without a solution or with a polish but no valid stages)."""
    if not isinstance(warm, WarmStart):
        return JSON_FILE, json.dumps(warm).encode()
    parts = warm.parts()
    if not parts:
        raise ValueError("a WarmStart with neither a relaxed nor a polish solution")
    meta: dict[str, Any] = {"key": warm.key, "nlp_signature": list(warm.nlp_signature),
                            "parts": list(parts)}
    arrays: dict[str, np.ndarray] = {}
    for part in parts:
        sol = getattr(warm, part)
        scalars = {k: _plain(getattr(sol, k)) for k in _SCALARS}
        if part == "relaxed":
            meta.update(scalars)  # at the top, as files holding the relaxed part only
        else:
            meta[part] = scalars
        arrays.update({_PREFIX[part] + k: np.asarray(getattr(sol, k), dtype=float)
                       for k in _ARRAYS})
    if warm.polish is not None:
        try:
            stages = check_stages("polish_stages", warm.polish_stages)
        except InputError as exc:
            raise ValueError(str(exc)) from None
        meta["polish_stages"] = [[n, list(u)] for n, u in stages]
    buf = io.BytesIO()
    np.savez(buf, meta=np.array(json.dumps(meta)), **arrays)
    return NPZ_FILE, buf.getvalue()


def decode(name: str, data: bytes, source: str = "") -> Any:
    """Inverse of :func:`encode`; None (a cold start) if the bytes are not a whole warm start,
    with one ``warning:`` line on stderr naming ``source`` (default ``name``) and the defect."""
    try:
        return _decode(name, data)
    except (InputError, ValueError, KeyError, TypeError, OSError, EOFError, RecursionError,
            zipfile.BadZipFile) as exc:
        why = exc if isinstance(exc, InputError) else f"{type(exc).__name__}: {exc}"
        print(f"warning: {source or name} is not a readable warm start ({str(why)[:200]}); "
              "starting cold", file=sys.stderr)
        return None


def _decode(name: str, data: bytes) -> Any:
    """:func:`decode`, raising on any defect."""
    from wave_actuator_ocp.jsonio import decode_text, loads_json, require_object, require_text
    if name == JSON_FILE:
        return loads_json(decode_text(data, name), name, object_only=False)
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        if "meta" not in z.files:
            raise InputError(f"{name} meta", "an array of the warm start")
        meta = loads_json(str(z["meta"]), f"{name} meta")
        parts = _parts(name, meta)
        wanted = [_PREFIX[part] + k for part in parts for k in _ARRAYS]
        missing = [k for k in wanted if k not in z.files]
        if missing:
            raise InputError(f"{name} {missing[0]}", "an array of the warm start")
        arrays = {k: np.array(z[k], dtype=float) for k in wanted}
    required = ["key", "nlp_signature"]
    if "relaxed" in parts:
        required += _SCALARS
    if "polish" in parts:
        required += ["polish", "polish_stages"]
    require_object(f"{name} meta", meta, tuple(required), ("parts",))
    if not isinstance(meta["nlp_signature"], list):
        raise InputError(f"{name} meta.nlp_signature", "a list", meta["nlp_signature"])
    sols = {}
    for part in parts:
        scal = meta if part == "relaxed" else require_object(
            f"{name} meta.polish", meta["polish"], _SCALARS)
        sols[part] = _solution(f"{name} {_PREFIX[part]}",
                               {k: arrays[_PREFIX[part] + k] for k in _ARRAYS}, scal)
    stages = check_stages(f"{name} meta.polish_stages", meta["polish_stages"]) \
        if "polish" in parts else None
    return WarmStart(require_text(f"{name} meta.key", meta["key"]),
                     tuple(meta["nlp_signature"]), sols.get("relaxed"), sols.get("polish"),
                     stages)


def _parts(name: str, meta: Any) -> tuple[str, ...]:
    """The parts a file's meta says it holds (``relaxed`` in a file without ``parts``)."""
    if not isinstance(meta, dict):
        raise InputError(f"{name} meta", "a JSON object {...}", type(meta).__name__)
    parts = meta.get("parts", ["relaxed"])
    if not isinstance(parts, list) or not parts \
            or not all(isinstance(p, str) and p in PARTS for p in parts) \
            or len(set(parts)) != len(parts):
        raise InputError(f"{name} meta.parts", "a list of distinct parts, one or more of "
                         + ", ".join(PARTS), parts)
    return tuple(p for p in PARTS if p in parts)


def _solution(where: str, arrays: dict[str, np.ndarray], meta: dict):
    """An :class:`ocp.transcription.Solution` from checked arrays and scalars."""
    for k, v in arrays.items():
        if v.ndim != 1 or not np.all(np.isfinite(v)):
            raise InputError(f"{where}{k}", "a 1-D array of finite numbers", v.shape)
    if arrays["lam_x"].size != arrays["x"].size:
        raise InputError(f"{where}lam_x", f"{arrays['x'].size} values (one per x)",
                         arrays["lam_x"].size)
    for k in ("f", "solve_time_s", "max_constraint_violation"):  # NaN is stored as null
        v = meta[k]
        if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real)):
            raise InputError(f"{where}{k}", "a number or null", v)
    from wave_actuator_ocp.jsonio import require_flag, require_text
    from wave_actuator_ocp.models.errors import check_int
    require_text(f"{where}status", meta["status"], max_len=200)
    require_flag(f"{where}success", meta["success"])
    check_int(f"{where}iterations", meta["iterations"], 0, 10**9)
    from wave_actuator_ocp.ocp.transcription import Solution
    return Solution(**arrays, **{k: meta[k] for k in _SCALARS})


def _plain(v: Any) -> Any:
    if isinstance(v, (np.generic,)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else v
    return v
