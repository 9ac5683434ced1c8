"""``wave-ocp optimize --spectrum ... [--policy schedule]`` with the whole tank: the
non-causal optimum over the realisation with water columns (not wired yet; the quasi-steady
tank's is :func:`wave_ocp.horizon_cli.optimize_horizon`, ``--tank quasi-steady``)."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Callable

from wave_actuator_ocp.models.errors import InputError


def optimize_noncausal_tank(args: argparse.Namespace, sea, boat, out: Path,
                            get_start: Callable[[], tuple]) -> int:
    """The whole tank's non-causal optimum over ``sea`` (already cut to the hull's resolved
    range) for ``boat`` (``boat.tank.inertial``), written into ``out`` (prepared and locked for
    ``optimize``).

    Parameters
    ----------
    args : argparse.Namespace
        The ``optimize`` options (``--window``, ``--overlap``, ``--fixed-point-iterations``,
        ``--max-iter``, ``--ramp``, ``--pilot``, ...).
    sea : Sea
        The realisation as the hull meets it from the start speed.
    boat : Boat
        The boat with the whole tank and the tank options applied.
    out : Path
        The output directory.
    get_start : callable
        Called once the options are validated: (start law :class:`simulation.laws.Policy`,
        where it comes from (text), the boat with the start law's spring c_t (tuned, or the
        ``--policy-file``'s)).

    Returns
    -------
    int
        The exit code. For now always an :class:`InputError` (exit 2, one line).
    """
    raise InputError("policy", "a causal law (--policy check-valve|latching|pressure-lead|"
                     "paper-rule) or --tank quasi-steady: the whole tank's non-causal optimum "
                     "is not yet wired", "schedule")
