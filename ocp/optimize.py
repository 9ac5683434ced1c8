"""Periodic optimal valve timing, spring and nozzle for one sea state.

:func:`optimize` runs, for the consistent variant, the whole tank's starts
(:mod:`ocp.starts`: the check-valve seed and its polish, the relaxed start where needed) or,
for the quasi-steady tank, the relaxed start (:mod:`ocp.relaxed_start`: the paper rule's
baseline, the relaxed collocated OCP, its bang-bang timing and the switching-time polish);
the paper variant is :mod:`ocp.paper_ocp`. :func:`write_outputs` writes the result files.
"""
from __future__ import annotations

from pathlib import Path

from wave_actuator_ocp.models import Boat, Sea, regular_wave
from wave_actuator_ocp.models.hull import check_resolved

from .baseline import rule_cruise_speed
from .config import OcpConfig
from .objectives import get_objective
from .paper_ocp import optimize_paper
from .relaxed_start import optimize_relaxed
from .result import OptimizationResult, open_arcs, timing_dicts
from .starts import optimize_whole_tank

__all__ = ["optimize", "write_outputs", "OptimizationResult", "open_arcs", "timing_dicts",
           "rule_cruise_speed"]


def optimize(boat: Boat, sea: Sea, config: OcpConfig,
             warm_start: OptimizationResult | None = None) -> OptimizationResult:
    """Optimise the valve timing (and c_t, optionally the nozzle) for ``sea`` (a one-component
    sea: the periodic OCP is phase-locked to one wave).

    A BEM hull must resolve the wave at the fixed speed, or at the lowest speed of a free one
    (:func:`models.hull.check_resolved`; else :class:`InputError` before any work); a free
    speed is bounded by the speed up to which it does (:func:`ocp.solve.scalar_decisions`).
    """
    sea = regular_wave(sea)
    fixed = config.variant == "paper" or get_objective(config.objective).fixed_speed
    check_resolved(boat.hull, sea,
                   [config.fixed_speed_m_s if fixed else config.speed_bounds[0]])
    if config.variant == "paper":
        return optimize_paper(boat, sea, config, warm_start)
    return optimize_consistent(boat, sea, config, warm_start)


def optimize_consistent(boat: Boat, sea: Sea, config: OcpConfig,
                        warm_start: OptimizationResult | None = None) -> OptimizationResult:
    """The consistent variant. With water columns (the whole tank) and a bang-bang result
    wanted, the starts of :func:`ocp.starts.optimize_whole_tank` (the check-valve seed, then
    the relaxed collocation where needed); otherwise :func:`optimize_relaxed`."""
    if boat.tank.inertial and config.bangbang and config.starts != "relaxed":
        return optimize_whole_tank(boat, sea, config, warm_start)
    return optimize_relaxed(boat, sea, config, warm_start)


def write_outputs(result: OptimizationResult, out_dir: str | Path, plot: bool = True
                  ) -> list[Path]:
    """schedule.csv, schedule.json, solution.csv and (with ``plot``) solution.png in
    ``out_dir``; a failed optimisation writes only ``failed.json`` (never an optimal
    schedule). Sweeps pass ``plot=False``: their report draws the heat maps instead."""
    from .report import write_result_files
    return write_result_files(result, Path(out_dir), plot=plot)
