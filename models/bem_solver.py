"""Hydrodynamic database of a hull from the BEM solver Capytaine (optional extra ``bem``).

:func:`compute_database` meshes a :class:`~models.hull_shapes.HullShape`, solves the heave
radiation problem and the diffraction problems at every heading with Capytaine, and returns
the dataset in Capytaine's own layout (``capytaine.assemble_dataset`` via
``BEMSolver.fill_dataset``): ``added_mass``, ``radiation_damping`` over (``omega``,
``influenced_dof``, ``radiating_dof``), ``excitation_force``, ``Froude_Krylov_force``,
``diffraction_force`` over (``omega``, ``wave_direction``, ``influenced_dof``) and
``hydrostatic_stiffness``, ``inertia_matrix``. The body has three dofs, all heave
translations: ``Heave`` (the whole hull), ``Plate`` (the tank plate's panels only) and
``Bottom`` (every flat-bottom panel); only ``Heave`` radiates, so the ``Plate`` and ``Bottom``
rows are the pressures integrated over those panels in exactly Capytaine's convention. A
shape with a tank shell (``tank_depth`` > 0, ``default_tank``) is the hull and the shell as
one rigid body; its ``Plate`` is the shell's bottom face and ``Bottom`` every downward-facing
panel (the hull bottom around the shell and the shell's bottom). Two variables are added:
``plate_excitation_force(omega, wave_direction)`` (incident + diffracted pressure over the
plate per unit wave amplitude) and ``plate_radiation_force(omega)``
(radiated pressure over the plate per unit heave amplitude, = omega^2 A_p + i omega B_p).

Capytaine's time convention is Re(X e^{-i omega t}); the model converts (docs/model.md).
Capytaine is imported only here, and only when called.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .errors import InputError
from .hull_shapes import HullShape, PanelMesh, panel_mesh
from .parameters import Water

#: Frequency grid of the shipped databases, rad/s (lo, hi, count).
DEFAULT_FREQUENCIES = (0.3, 8.0, 40)
#: Headings of the shipped databases: every 22.5 deg over the full circle.
DEFAULT_HEADINGS_DEG = tuple(np.arange(0.0, 360.0, 22.5))
#: Panels of the shipped databases (the audit's 320-panel resolution).
DEFAULT_PANELS = 320
DOFS = ("Heave", "Plate", "Bottom")
#: Capytaine's boundary integral equation: ``direct`` (source + dipole) satisfies the Haskind
#: relation to ~0.1 % at low frequency on the 320-panel box, ``indirect`` only to ~1.5 %.
BIE_METHOD = "direct"


def _capytaine():
    try:
        import capytaine as cpt  # noqa: PLC0415
    except ImportError:
        raise InputError("hydro", "Capytaine installed (pip install -e '.[bem]')",
                         "capytaine missing") from None
    return cpt


def _body(cpt, shape: HullShape, mesh: PanelMesh, water: Water):
    from capytaine.bodies.dofs import DofOnSubmesh  # noqa: PLC0415

    heave = cpt.rigid_body_dofs(only=["Heave"])["Heave"]
    hull = cpt.Mesh(mesh.vertices, mesh.faces, name=f"{shape.name}_hull")
    lid = cpt.Mesh(mesh.lid_vertices, mesh.lid_faces, name=f"{shape.name}_lid")
    dofs = {"Heave": heave, "Plate": DofOnSubmesh(heave, mesh.plate),
            "Bottom": DofOnSubmesh(heave, mesh.bottom)}
    com = (0.0, 0.0, -0.5 * shape.draft)
    body = cpt.FloatingBody(hull, lid_mesh=lid, dofs=dofs, center_of_mass=com,
                            mass=shape.mass(water), name=shape.name)
    rigid = cpt.FloatingBody(hull, dofs=cpt.rigid_body_dofs(only=["Heave"]),
                             center_of_mass=com, mass=shape.mass(water))
    return body, rigid


def _hydrostatics(rigid, mesh: PanelMesh, water: Water):
    """Heave stiffness per dof: Capytaine's for Heave, rho g (projected area) for the others."""
    import xarray as xr  # noqa: PLC0415

    rho, g = water.density, water.gravity
    c_heave = float(rigid.compute_hydrostatic_stiffness(rho=rho, g=g).values.squeeze())
    areas = mesh.areas()
    c = np.array([[c_heave], [rho * g * areas[mesh.plate].sum()],
                  [rho * g * areas[mesh.bottom].sum()]])
    m = np.array([[rigid.mass], [0.0], [0.0]])
    coords = {"influenced_dof": list(DOFS), "radiating_dof": ["Heave"]}
    dims = ("influenced_dof", "radiating_dof")
    return (xr.DataArray(c, dims=dims, coords=coords),
            xr.DataArray(m, dims=dims, coords=coords))


def _solve(cpt, shape, panels, omegas, headings_deg, water, radiation_only=False):
    import xarray as xr  # noqa: PLC0415

    mesh = panel_mesh(shape, panels)
    body, rigid = _body(cpt, shape, mesh, water)
    coords = {"omega": np.asarray(omegas, float), "radiating_dof": ["Heave"],
              "rho": water.density, "g": water.gravity, "water_depth": np.inf}
    if not radiation_only:
        coords["wave_direction"] = np.radians(np.asarray(headings_deg, float))
    solver = cpt.BEMSolver(method=BIE_METHOD)
    ds = solver.fill_dataset(xr.Dataset(coords=coords), body, progress_bar=False)
    return ds, mesh, rigid


def _relative_change(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _pointwise_change(coarse, fine):
    """|coarse - fine| / |fine| per omega (max over the other dims, relative per point)."""
    diff = abs(coarse - fine) / abs(fine)
    other = [d for d in diff.dims if d != "omega"]
    return diff.max(dim=other) if other else diff


def compute_database(shape: HullShape, *, panels: int = DEFAULT_PANELS,
                     frequencies: tuple[float, float, int] = DEFAULT_FREQUENCIES,
                     headings_deg=DEFAULT_HEADINGS_DEG, water: Water = Water(),
                     convergence: bool = True):
    """Solve the heave hydrodynamics of ``shape`` and return the database (complex values).

    Parameters
    ----------
    shape : HullShape
        The hull.
    panels : int
        Target number of hull panels (the mesh has about this many).
    frequencies : (float, float, int)
        omega from lo to hi (rad/s), count points, evenly spaced.
    headings_deg : sequence of float
        Wave directions beta (deg; 0 = waves travelling towards +x, the bow; 180 = head seas).
    water : Water
        rho, g.
    convergence : bool
        Also solve with twice the panels and record the change of A33, B33 and X3 (max over
        omega and headings, relative to the largest value) in the attributes.

    Returns
    -------
    xarray.Dataset
        Capytaine's layout plus ``plate_excitation_force``, ``plate_radiation_force``,
        ``hydrostatic_stiffness``, ``inertia_matrix`` and provenance attributes.
    """
    lo, hi, n = frequencies
    if not (0.0 < lo < hi <= 50.0 and 2 <= int(n) <= 400):
        raise InputError("frequencies", "LO,HI,N with 0 < LO < HI <= 50 rad/s and "
                         "2 <= N <= 400", f"{lo},{hi},{n}")
    panel_mesh(shape, panels)  # validates the panel count before Capytaine is needed
    cpt = _capytaine()
    omegas = np.linspace(lo, hi, int(n))
    t0 = time.perf_counter()
    ds, mesh, rigid = _solve(cpt, shape, panels, omegas, headings_deg, water)
    elapsed = time.perf_counter() - t0
    stiffness, inertia = _hydrostatics(rigid, mesh, water)
    ds["hydrostatic_stiffness"] = stiffness
    ds["inertia_matrix"] = inertia
    ds["plate_excitation_force"] = ds["excitation_force"].sel(influenced_dof="Plate",
                                                              drop=True)
    w = ds["omega"]
    a_p = ds["added_mass"].sel(influenced_dof="Plate", radiating_dof="Heave", drop=True)
    b_p = ds["radiation_damping"].sel(influenced_dof="Plate", radiating_dof="Heave",
                                      drop=True)
    ds["plate_radiation_force"] = w**2 * a_p + 1j * w * b_p
    ds["plate_excitation_force"].attrs = {
        "long_name": "incident + diffracted pressure force on the tank plate per unit wave "
                     "amplitude, upward positive, Capytaine convention Re(X exp(-i omega t))",
        "units": "N/m"}
    ds["plate_radiation_force"].attrs = {
        "long_name": "radiated pressure force on the tank plate per unit heave amplitude "
                     "(omega^2 A_p + i omega B_p), Capytaine convention", "units": "N/m"}
    areas = mesh.areas()
    attrs = {
        "title": f"heave hydrodynamics of hull '{shape.name}'",
        "hull": shape.name, "hull_length_m": shape.length, "hull_beam_m": shape.beam,
        "hull_draft_m": shape.draft, "mass_kg": shape.mass(water),
        "plate_length_m": shape.plate_length, "plate_beam_m": shape.plate_beam,
        "plate_area_m2": float(areas[mesh.plate].sum()),
        "mesh": "structured wall-sided barge, quadrilateral panels, edges on the plate "
                "outline, waterplane lid against irregular frequencies",
        **_tank_attributes(shape, water),
        "panel_count": mesh.panel_count, "plate_panel_count": int(mesh.plate.sum()),
        "lid_panel_count": int(len(mesh.lid_faces)),
        "rho": water.density, "g": water.gravity, "water_depth": "infinite",
        "solve_time_s": round(elapsed, 3),
        "generator": "wave-ocp hydro",
        "bie_method": BIE_METHOD,
        "largest_panel_size_m": float(np.sqrt(areas.max())),
        "resolved_omega_max": float(np.sqrt(2 * np.pi * water.gravity
                                            / (8 * np.sqrt(areas.max())))),
    }
    if convergence:
        fine, fine_mesh, _ = _solve(cpt, shape, 2 * panels, omegas, headings_deg, water)
        sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
        ds["doubling_change_added_mass"] = _pointwise_change(
            ds["added_mass"].sel(sel, drop=True), fine["added_mass"].sel(sel, drop=True))
        ds["doubling_change_radiation_damping"] = _pointwise_change(
            ds["radiation_damping"].sel(sel, drop=True),
            fine["radiation_damping"].sel(sel, drop=True))
        x_c = ds["excitation_force"].sel(influenced_dof="Heave", drop=True)
        x_f = fine["excitation_force"].sel(influenced_dof="Heave", drop=True)
        ds["doubling_change_excitation_force"] = (
            abs(x_c - x_f).max(dim="wave_direction") / abs(x_f).max(dim="wave_direction"))
        for key in ("added_mass", "radiation_damping", "excitation_force"):
            ds[f"doubling_change_{key}"].attrs = {
                "long_name": f"relative change of the heave {key} at "
                             f"{fine_mesh.panel_count} panels, per omega (excitation: largest "
                             "change over the headings / largest modulus)", "units": "1"}
        attrs.update({
            "doubling_panel_count": fine_mesh.panel_count,
            "doubling_max_change_added_mass": _relative_change(ds["added_mass"].sel(sel),
                                                           fine["added_mass"].sel(sel)),
            "doubling_max_change_radiation_damping": _relative_change(
                ds["radiation_damping"].sel(sel), fine["radiation_damping"].sel(sel)),
            "doubling_max_change_excitation_force": _relative_change(
                ds["excitation_force"].sel(influenced_dof="Heave"),
                fine["excitation_force"].sel(influenced_dof="Heave")),
            "doubling_max_change_plate_excitation_force": _relative_change(
                ds["excitation_force"].sel(influenced_dof="Plate"),
                fine["excitation_force"].sel(influenced_dof="Plate")),
        })
    ds.attrs.update(attrs)
    return ds


def _tank_attributes(shape: HullShape, water: Water) -> dict:
    """Attributes of a hull + tank-shell body (none for a bare hull): the mass budget."""
    if shape.tank_depth <= 0.0:
        return {}
    return {
        "mesh": "structured wall-sided barge with the tank's shell below it (one rigid body: "
                "the shell's walls on the plate outline, its bottom face the plate at its mean "
                "position), quadrilateral panels, waterplane lid against irregular frequencies",
        "hull_mass_kg": shape.hull_mass(water),
        "tank_depth_m": shape.tank_depth,
        "tank_water_mass_kg": shape.tank_water_mass(water),
        "plate_mass_kg": shape.plate_mass,
        "plate_depth_m": shape.draft + shape.tank_depth,
        "mass_budget": "mass = hull (rho L B d, the shell's own mass in it) + the shell's "
                       "water (rho A1 tank_depth) + the plate (neutrally buoyant, its own "
                       "volume not meshed): the body floats at the hull's draft",
    }


def write_database(ds, path) -> None:
    """Write ``ds`` as NetCDF, complex values split the way Capytaine's writer does.

    Written as NETCDF3 (64-bit offsets) through scipy, so that reading it needs xarray and
    scipy only (no HDF5 library): every value in the database is a float, a string or a
    split complex, all of which NETCDF3 stores. Atomic: written beside and renamed.
    """
    import os  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    from capytaine.io.xarray import separate_complex_values  # noqa: PLC0415

    out = separate_complex_values(ds)
    out["radiating_dof"] = out["radiating_dof"].astype("str")
    out["influenced_dof"] = out["influenced_dof"].astype("str")
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    out.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")
    os.replace(tmp, path)


def resonance_estimate(ds) -> float:
    """omega where c - (m + A33) omega^2 crosses zero on the grid, rad/s (nan if none)."""
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    w = ds["omega"].values
    a = ds["added_mass"].sel(sel).values
    c = float(ds["hydrostatic_stiffness"].sel(sel))
    m = float(ds["inertia_matrix"].sel(sel))
    f = c - (m + a) * w**2
    idx = np.nonzero(np.diff(np.sign(f)))[0]
    if len(idx) == 0:
        return math.nan
    i = idx[0]
    return float(w[i] - f[i] * (w[i + 1] - w[i]) / (f[i + 1] - f[i]))
