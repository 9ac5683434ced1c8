"""Warm starts of a sweep and their file form: plain arrays, never pickles.

A :class:`WarmStart` (a neighbour's relaxed NLP solution: x and the multipliers) is stored
as ``warm_start.npz`` (numeric arrays plus one JSON text array; read with
``allow_pickle=False``); any other warm start a custom ``solve_one`` returns must be plain JSON
and is stored as ``warm_start.json``. A file that does not parse is ignored (a cold start).
"""
from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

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


def decode(name: str, data: bytes) -> Any:
    """Inverse of :func:`encode`; None if the bytes do not parse."""
    try:
        if name == JSON_FILE:
            return json.loads(data.decode())
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: np.array(z[k], dtype=float) for k in _ARRAYS}
    except (ValueError, KeyError, OSError, UnicodeDecodeError, EOFError):
        return None
    from wave_actuator_ocp.ocp.transcription import Solution
    sol = Solution(**arrays, **{k: meta[k] for k in _SCALARS})
    sig = tuple(meta["nlp_signature"])
    return WarmStart(str(meta["key"]), sig, sol)


def _plain(v: Any) -> Any:
    if isinstance(v, (np.generic,)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else v
    return v
