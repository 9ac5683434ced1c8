"""Warm starts of a sweep and their file form: plain arrays, never pickles.

A :class:`WarmStart` (a neighbour's relaxed NLP solution: x and the multipliers) is stored
as ``warm_start.npz`` (numeric arrays plus one JSON text array; read with
``allow_pickle=False``); any other warm start a custom ``solve_one`` returns must be plain JSON
and is stored as ``warm_start.json``. A file that cannot be read back whole -- not a zip, a
missing or damaged array or key, a value of the wrong kind, an object array (never unpickled)
-- is ignored: :func:`decode` gives None (a cold start) and says why on stderr.
"""
from __future__ import annotations

import io
import json
import math
import sys
import zipfile
from dataclasses import dataclass
from typing import Any

import numpy as np

from wave_actuator_ocp.models.errors import InputError

NPZ_FILE, JSON_FILE = "warm_start.npz", "warm_start.json"
_ARRAYS = ("x", "lam_x", "lam_g", "p")
_SCALARS = ("f", "status", "success", "iterations", "solve_time_s", "max_constraint_violation")


@dataclass
class WarmStart:
    """Warm start from a neighbour: its relaxed solution (x, multipliers). The polish is
    warm-started from the sea state's own relaxed optimum, so ``polish`` and
    ``polish_stages`` stay None."""

    key: str
    nlp_signature: tuple
    relaxed: Any  #: ocp.transcription.Solution without its 'extra'
    polish: Any = None  #: unused (always None)
    polish_stages: tuple | None = None  #: unused (always None)


def encode(warm: Any) -> tuple[str, bytes]:
    """(file name, bytes) of a warm start (TypeError if it is neither a WarmStart nor JSON)."""
    if isinstance(warm, WarmStart):
        sol = warm.relaxed
        meta = {"key": warm.key, "nlp_signature": list(warm.nlp_signature),
                **{k: _plain(getattr(sol, k)) for k in _SCALARS}}
        buf = io.BytesIO()
        np.savez(buf, meta=np.array(json.dumps(meta)),
                 **{k: np.asarray(getattr(sol, k), dtype=float) for k in _ARRAYS})
        return NPZ_FILE, buf.getvalue()
    return JSON_FILE, json.dumps(warm).encode()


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
        missing = [k for k in ("meta", *_ARRAYS) if k not in z.files]
        if missing:
            raise InputError(f"{name} {missing[0]}", "an array of the warm start")
        meta = loads_json(str(z["meta"]), f"{name} meta")
        arrays = {k: np.array(z[k], dtype=float) for k in _ARRAYS}
    require_object(f"{name} meta", meta, ("key", "nlp_signature", *_SCALARS))
    for k, v in arrays.items():
        if v.ndim != 1 or not np.all(np.isfinite(v)):
            raise InputError(f"{name} {k}", "a 1-D array of finite numbers", v.shape)
    if not isinstance(meta["nlp_signature"], list):
        raise InputError(f"{name} meta.nlp_signature", "a list", meta["nlp_signature"])
    from wave_actuator_ocp.ocp.transcription import Solution
    sol = Solution(**arrays, **{k: meta[k] for k in _SCALARS})
    sig = tuple(meta["nlp_signature"])
    return WarmStart(require_text(f"{name} meta.key", meta["key"]), sig, sol)


def _plain(v: Any) -> Any:
    if isinstance(v, (np.generic,)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else v
    return v
