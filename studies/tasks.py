"""One unit of sweep work and what a worker returns: shared by the sweep engine
(:mod:`studies.sweep`) and the workers (:mod:`studies.solver`, test fakes)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from .study import SeaPoint, Study


@dataclass(frozen=True)
class Task:
    """One sea state to solve, with the study settings and an optional warm start."""

    point: SeaPoint
    study: Study
    warm_start: Any = None
    warm_from: str = ""
    timeout_s: float | None = None  #: wall-time limit of the solve (None: no limit), s


@dataclass
class Outcome:
    """What a worker returns: the matrix row, files for the folder, warm-start data."""

    row: dict
    files: dict[str, bytes] = field(default_factory=dict)
    warm_start: Any = None


SolveOne = Callable[[Task], Outcome]


def base_row(p: SeaPoint) -> dict:
    """The sea-state columns of a row (H, f, T, heading, lambda, steepness, ...)."""
    return {"key": p.key, "label": p.label, "case": p.case, "H_m": p.height_m,
            "f_hz": p.frequency_hz, "T_s": p.period_s, "heading_deg": p.heading_deg,
            "wavelength_m": p.wavelength_m, "steepness": p.height_m / p.wavelength_m}


def breaking_row(p: SeaPoint) -> dict:
    """Row of a sea state beyond the breaking limit."""
    return {**base_row(p), "status": "breaking", "verified": False,
            "message": f"H/lambda = {p.height_m / p.wavelength_m:.4f} >= 0.1412"}
