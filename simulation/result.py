"""Containers for simulation output and their CSV form."""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class SimulationResult:
    """Samples of a forward simulation.

    ``t`` (s) and ``outputs`` (name -> samples, units in models.dynamics.OUTPUT_UNITS, plus the
    states ``z``, ``z_dot``, ``zt``, ``theta``, ``speed`` and openings ``u_out``, ``u_in``);
    ``events`` is a list of (time s, kind); ``summary`` holds metrics and the energy audit.
    """

    variant: str
    t: np.ndarray
    outputs: dict[str, np.ndarray]
    events: list[tuple[float, str]] = field(default_factory=list)
    summary: dict = field(default_factory=dict)

    def write_csv(self, path: Path, columns: list[tuple[str, str]]) -> None:
        """Write ``time_s`` and the (header, output-name) ``columns`` to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(["time_s"] + [h for h, _ in columns])
            data = np.column_stack([self.t] + [self.outputs[n] for _, n in columns])
            for row in data:
                w.writerow([f"{v:.9g}" for v in row])
