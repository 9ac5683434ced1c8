"""``--hydrodynamics bem|paper``, ``--plate-force pressure|hull``, ``--hull NAME|FILE``: the
hull's hydrodynamics and the force on the tank plate (models/hull.py, docs/model.md).

Defaults: ``bem``, ``pressure``, ``default`` for the consistent variant (or a study file's
values); the paper variant is the published model and takes ``paper`` / ``hull`` only.
"""
from __future__ import annotations

import argparse
from dataclasses import replace

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import DEFAULT_HULL, hull_for

DEFAULTS = {"hydrodynamics": "bem", "plate_force": "pressure", "hull": DEFAULT_HULL}
PAPER_VARIANT = {"hydrodynamics": "paper", "plate_force": "hull", "hull": "default"}


def add_hydro_arguments(p: argparse.ArgumentParser) -> None:
    """The three options (unset: see the module text)."""
    p.add_argument("--hydrodynamics", default=None,
                   help="hull hydrodynamics: bem (BEM database; default) or paper (the "
                        "paper's constants a, b, c)")
    p.add_argument("--plate-force", dest="plate_force", default=None,
                   help="force on the tank plate: pressure (the pressure integrated over the "
                        "plate; default) or hull (the whole hull's force F_w = m z'')")
    p.add_argument("--hull", default=None,
                   help="BEM hull: default_tank (the default: the paper's L, B, m with the "
                        "tank's shell under it, one body), default (the bare hull: the tank's "
                        "reaction left out), box, or a .nc database written by `wave-ocp hydro`")


def hydro_choice(args: argparse.Namespace, variant: str = "consistent",
                 base: dict | None = None) -> dict[str, str]:
    """The effective choice: given options over ``base`` (a study's) over the defaults."""
    return choice_of({k: getattr(args, k, None) for k in DEFAULTS}, variant, base)


def choice_of(given: dict[str, str | None], variant: str = "consistent",
              base: dict | None = None) -> dict[str, str]:
    """The effective choice of ``given`` (``hydrodynamics``, ``plate_force``, ``hull``; None:
    not given) over ``base`` over the defaults (the paper variant: :data:`PAPER_VARIANT`
    only). The command line and the Python API (:func:`api.default_boat`,
    :func:`api.case_boat`) both use it."""
    if variant == "paper":
        for k, v in given.items():
            if v is not None and v != PAPER_VARIANT[k]:
                raise InputError(k.replace("_", "-"), f"{PAPER_VARIANT[k]} with --model paper "
                                 "(the paper variant is the published model)", v)
        return dict(PAPER_VARIANT)
    out = {**DEFAULTS, **(base or {})}
    out.update({k: v for k, v in given.items() if v is not None})
    return out


def boat_with_hydro(boat: Boat, choice: dict[str, str]) -> Boat:
    """``boat`` with the hull of ``choice`` (validated: one-line InputError)."""
    hull = hull_for(choice["hydrodynamics"], choice["plate_force"], choice["hull"],
                    boat.hull, boat.water)
    return replace(boat, hull=hull)
