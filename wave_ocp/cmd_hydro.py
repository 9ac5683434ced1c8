"""``wave-ocp hydro --hull NAME --out FILE``: heave hydrodynamic database from Capytaine."""
from __future__ import annotations

import argparse

from .common import parse_float

NAME = "hydro"
HELP = ("compute a hull's heave hydrodynamics and tank-plate pressure forces with the BEM "
        "solver Capytaine (extra 'bem'); writes a NetCDF database in Capytaine's layout")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the command."""
    p.add_argument("--hull", required=True, help="hull name: box, default or default_tank (the hull with the tank's shell; --panels 400 for the shipped file)")
    p.add_argument("--out", required=True, help="output NetCDF file")
    p.add_argument("--panels", default="320", help="target hull panel count (default 320)")
    p.add_argument("--frequencies", default="0.3,8,40",
                   help="LO,HI,N: N evenly spaced omega in [LO, HI] rad/s (default 0.3,8,40)")
    p.add_argument("--no-convergence", action="store_true",
                   help="skip the run at twice the panels (no doubling_change_* attributes)")


def _frequencies(text: str) -> tuple[float, float, int]:
    from wave_actuator_ocp.models.errors import InputError
    parts = str(text).split(",")
    if len(parts) != 3:
        raise InputError("frequencies", "LO,HI,N (three comma-separated numbers)", text)
    lo, hi = parse_float("frequencies", parts[0]), parse_float("frequencies", parts[1])
    n = parse_float("frequencies", parts[2])
    if n != int(n):
        raise InputError("frequencies", "LO,HI,N with an integer N", text)
    return lo, hi, int(n)


def _out_file(text: str):
    """``--out`` as a Path: a file (not a directory) whose folder can be created and written."""
    from pathlib import Path

    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.result_dir import prepare_out
    p = Path(text)
    if str(text).strip() == "" or p.is_dir():
        raise InputError("out", "a file name for the NetCDF database (not a directory)", text)
    prepare_out(p.parent if str(p.parent) else ".")
    return p


def run(args: argparse.Namespace) -> int:
    """Solve and write; prints the headline figures."""
    from wave_actuator_ocp.models.bem_solver import (compute_database, resonance_estimate,
                                                     write_database)
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.models.hull_shapes import hull_shape
    shape = hull_shape(args.hull)
    out = _out_file(args.out)  # before the solve: a bad --out fails at once
    panels = parse_float("panels", args.panels)
    if panels != int(panels):
        raise InputError("panels", "an integer in [8, 20000]", args.panels)
    ds = compute_database(shape, panels=int(panels), frequencies=_frequencies(args.frequencies),
                          convergence=not args.no_convergence)
    write_database(ds, out)
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    a = ds["added_mass"].sel(sel).interp(omega=1.885)
    b = ds["radiation_damping"].sel(sel).interp(omega=1.885)
    c = float(ds["hydrostatic_stiffness"].sel(sel))
    print(f"hull {shape.name}: {ds.attrs['panel_count']} panels, "
          f"{ds.sizes['omega']} frequencies x {ds.sizes['wave_direction']} headings in "
          f"{ds.attrs['solve_time_s']:.1f} s")
    print(f"A33(1.885) = {float(a):.0f} kg, B33(1.885) = {float(b):.0f} N s/m, "
          f"rho g A_wp = {c:.0f} N/m, heave resonance {resonance_estimate(ds):.3f} rad/s")
    for key in ("added_mass", "radiation_damping", "excitation_force",
                "plate_excitation_force"):
        name = f"doubling_max_change_{key}"
        if name in ds.attrs:
            print(f"{key}: change at {ds.attrs['doubling_panel_count']} panels "
                  f"{100 * ds.attrs[name]:.2f} % (max over omega, of the largest value)")
    print(f"wrote {args.out}")
    return 0
