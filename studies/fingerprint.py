"""Fingerprint of the code that produced a result (``make run`` and sweeps compare it)."""
from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

LIBRARIES = ("casadi", "numpy", "scipy", "cvxpy", "highspy", "matplotlib")


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 (16 hex digits) of every source and study file of the package and of the
    versions of the numerical libraries the results depend on."""
    import importlib
    import importlib.metadata as md
    h = hashlib.sha256()
    for name in ("wave_actuator_ocp", "wave_actuator_ocp.models", "wave_actuator_ocp.ocp",
                 "wave_actuator_ocp.simulation", "wave_actuator_ocp.studies"):
        root = Path(importlib.import_module(name).__file__).parent
        for f in sorted(list(root.glob("*.py")) + list(root.glob("*.toml"))):
            h.update(f"{name}/{f.name}\0".encode())
            h.update(f.read_bytes())
    for lib in LIBRARIES:
        try:
            h.update(f"{lib}={md.version(lib)}\0".encode())
        except md.PackageNotFoundError:
            h.update(f"{lib}=absent\0".encode())
    return h.hexdigest()[:16]
