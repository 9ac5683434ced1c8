"""The committed BEM databases (Capytaine-free): figures, limits, Haskind, plate integrals."""
from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.models.hull import bem_hull, heave_transfer, plate_transfer
from wave_actuator_ocp.models.hull_shapes import hull_shape, panel_mesh
from wave_actuator_ocp.models.hydro_database import (SHIPPED, excitation_forces,
                                                     load_database, radiation_coefficients,
                                                     shipped_path)
from wave_actuator_ocp.models.parameters import Water

W = Water()
RICHARDSON = 1.0 / (1.0 - 2.0 ** -0.5)  # error / change when the panel size shrinks by sqrt 2


def _resolved(db):
    return db.omega <= db.attrs["resolved_omega_max"]


def test_box_reproduces_the_audit_figures():
    """Item 6 of the issue: A33, B33 at 1.885 rad/s, rho g A_wp, resonance 2.8-3.1 rad/s."""
    db = load_database("box")
    a, b, *_ = radiation_coefficients(db, 1.885)
    assert abs(a / 17460.0 - 1.0) < 0.03
    assert abs(b / 19670.0 - 1.0) < 0.03
    assert abs(db.stiffness / 162028.0 - 1.0) < 0.03
    w = np.linspace(2.0, 4.0, 2001)
    a_w = np.array([radiation_coefficients(db, x)[0] for x in w])
    resonance = w[np.argmin(np.abs(db.stiffness - (db.mass + a_w) * w**2))]
    assert 2.8 * 0.97 <= resonance <= 3.1 * 1.03


@pytest.mark.parametrize("name", SHIPPED)
def test_units_and_hydrostatics(name):
    """c = rho g L B (N/m), m = rho L B d (kg), plate stiffness rho g A1: exact for a barge."""
    db = load_database(name)
    shape = hull_shape(name)
    assert db.stiffness == pytest.approx(W.density * W.gravity * shape.length * shape.beam,
                                         rel=1e-9)
    assert db.mass == pytest.approx(shape.mass(W), rel=1e-9)
    assert db.plate_stiffness == pytest.approx(W.density * W.gravity * 10.0, rel=1e-9)
    assert db.plate_area == pytest.approx(10.0, rel=1e-12)
    ds = xr.open_dataset(shipped_path(name))  # Capytaine's layout, readable by xarray
    assert list(ds["complex"].values) == ["re", "im"]
    assert "Heave" in list(ds["radiating_dof"].values)
    assert np.degrees(np.diff(np.sort(ds["wave_direction"].values))).max() <= 22.5 + 1e-9
    assert ds.attrs["capytaine_version"] and ds.attrs["panel_count"] > 0
    assert 0 < ds.attrs["doubling_max_change_added_mass"] < 0.05
    ds.close()


def test_default_hull_floats_at_the_papers_mass():
    db = load_database("default")
    from wave_actuator_ocp.models.parameters import Hull
    assert db.mass == pytest.approx(Hull().mass, rel=1e-5)


@pytest.mark.parametrize("name", SHIPPED)
def test_damping_is_non_negative(name):
    assert np.all(load_database(name).damping >= 0.0)


@pytest.mark.parametrize("name", SHIPPED)
def test_interpolation_in_omega(name):
    """Through the grid values; and its largest error, estimated by interpolating every other
    point (cubic: error ~ h^4, so 1/16 of that on the full grid), is below the BEM's own
    largest panel error (both relative to the largest value, resolved frequencies)."""
    db = load_database(name)
    for i in range(0, len(db.omega), 3):
        a, b, *_ = radiation_coefficients(db, db.omega[i])
        assert a == pytest.approx(db.added_mass[i], rel=1e-9)
        assert b == pytest.approx(db.damping[i], rel=1e-9, abs=1e-6)
    from scipy.interpolate import CubicSpline
    ok = _resolved(db)
    for values, key in ((db.added_mass, "added_mass"), (db.damping, "radiation_damping")):
        half = CubicSpline(db.omega[::2], values[::2])
        odd = slice(1, len(db.omega) - 1, 2)
        err = np.abs(half(db.omega[odd]) - values[odd]) / np.max(np.abs(values))
        err_full = err / 16.0
        panel = RICHARDSON * db.convergence[key][odd] * np.abs(values[odd]) / np.max(
            np.abs(values))
        sel = ok[odd]
        assert err_full[sel].max() <= panel[sel].max()


@pytest.mark.parametrize("name", SHIPPED)
def test_low_frequency_limit(name):
    """omega -> 0: RAO -> 1 and the plate feels only hydrostatics, rho g A1 (zeta - z) -> 0;
    the plate's wave force per unit amplitude -> rho g A1."""
    hull = bem_hull(name)
    db = hull.db
    ws = db.omega[:4]
    rao = np.array([heave_transfer(hull, w) for w in ws])
    assert abs(rao[0] - 1.0) < 2e-3
    assert np.all(np.diff(np.abs(rao - 1.0)) > 0)  # approaches 1 as omega falls
    plate = np.array([plate_transfer(hull, "pressure", w) for w in ws]) / db.plate_stiffness
    assert abs(plate[0]) < 0.03 and np.all(np.diff(np.abs(plate)) > 0)
    p0 = db.plate_excitation[0, -1] / db.plate_stiffness
    kd = db.omega[0] ** 2 / W.gravity * db.draft
    assert abs(p0 - 1.0) < 0.05 and abs(p0.imag) < 10 * kd


@pytest.mark.parametrize("name", SHIPPED)
def test_haskind_relation(name):
    """Deep water: B33 = omega^3 / (4 pi rho g^3) int_0^{2 pi} |X3|^2 d beta, within the BEM
    error estimated from the change at twice the panels (Richardson, first order)."""
    db = load_database(name)
    # the database keeps beta in [0, pi]; the hull is symmetric port/starboard, so the full
    # circle is that half twice (trapezoid on the 22.5 deg grid, ends once)
    x2 = np.abs(db.excitation) ** 2
    dbeta = db.heading[1] - db.heading[0]
    integral = 2.0 * dbeta * (x2[:, 1:-1].sum(axis=1) + 0.5 * (x2[:, 0] + x2[:, -1]))
    haskind = db.omega**3 / (4 * math.pi * W.density * W.gravity**3) * integral
    resid = haskind / db.damping - 1.0
    tol = RICHARDSON * (db.convergence["radiation_damping"]
                        + 2.0 * db.convergence["excitation_force"])
    ok = _resolved(db)
    assert ok.sum() >= 20
    assert np.all(np.abs(resid[ok]) <= tol[ok]), (resid[ok], tol[ok])


@pytest.mark.parametrize("name", SHIPPED)
def test_bottom_panels_carry_the_whole_heave_force(name):
    """Wall-sided hulls: the sides have no vertical normal, so the pressure over every bottom
    panel is the hull's heave force; the plate formula over the bottom gives m z''."""
    db = load_database(name)
    scale = np.max(np.abs(db.excitation))
    assert np.max(np.abs(db.bottom_excitation - db.excitation)) < 1e-9 * scale
    assert np.max(np.abs(db.bottom_added_mass - db.added_mass)) < 1e-9 * db.added_mass.max()
    assert np.max(np.abs(db.bottom_damping - db.damping)) < 1e-9 * db.damping.max()
    assert db.bottom_stiffness == pytest.approx(db.stiffness, rel=1e-9)
    hull = bem_hull(name)
    for w in (0.8, 1.885, 2.6, 4.0):
        h = heave_transfer(hull, w)
        a, b, _, _, ab, bb = radiation_coefficients(db, w)
        xb = np.conj(excitation_forces(db, w, -1.0)[2])
        total = -db.mass * w**2 * h
        bottom = xb - db.bottom_stiffness * h + (w**2 * ab - 1j * w * bb) * h
        assert abs(bottom - total) < 1e-9 * scale
        assert abs(plate_transfer(hull, "hull", w) - total) < 1e-9 * abs(total)


def test_plate_is_a_fraction_of_the_bottom():
    """The 5 x 2 m plate covers 10 of 16.1 m^2: its hydrostatic and long-wave forces scale."""
    db = load_database("box")
    assert db.plate_stiffness / db.stiffness == pytest.approx(10.0 / (7.13 * 2.26), rel=1e-9)
    assert 0.5 < abs(db.plate_excitation[0, -1] / db.excitation[0, -1]) < 0.7


@pytest.mark.parametrize("name", SHIPPED)
def test_panel_mesh_geometry(name):
    shape = hull_shape(name)
    mesh = panel_mesh(shape, 320)
    assert mesh.areas().sum() == pytest.approx(shape.wetted_area(), rel=1e-12)
    assert mesh.areas()[mesh.plate].sum() == pytest.approx(10.0, rel=1e-12)
    assert abs(mesh.panel_count - 320) < 20
    v = mesh.vertices[mesh.faces]
    normal = np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 1])
    centre = v.mean(axis=1)
    assert np.all(np.sum(normal * centre, axis=1) > 0)  # outward from the hull's centre


def test_paper_plate_pressure_is_froude_krylov_plus_hydrostatics():
    """Paper hydrodynamics, plate-force 'pressure': rho g A1 (e^{-kd} sinc zeta - z)."""
    case = PAPER_CASES[3]
    hull = case.paper_boat.hull
    w = case.sea.omega
    g = plate_transfer(hull, "pressure", w)
    k = w**2 / W.gravity
    fk = math.exp(-k * hull.draft) * np.sinc(0.5 * k * 5.0 / math.pi)
    assert g == pytest.approx(W.density * W.gravity * 10.0 * (fk - heave_transfer(hull, w)),
                              rel=1e-12)


@pytest.mark.slow
def test_capytaine_recomputes_the_box_database(tmp_path):
    """With Capytaine installed: three frequencies of the box at the committed resolution
    reproduce the committed database."""
    pytest.importorskip("capytaine")
    from wave_actuator_ocp.models.bem_solver import compute_database, write_database
    db = load_database("box")
    idx = [4, 8, 12]
    ws = db.omega[idx]
    # a grid whose points include those three: same spacing, from omega[4] to omega[12]
    ds = compute_database(hull_shape("box"), panels=320,
                          frequencies=(float(ws[0]), float(ws[-1]), 9), convergence=False)
    write_database(ds, tmp_path / "box.nc")
    new = xr.open_dataset(tmp_path / "box.nc")
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    a = new["added_mass"].sel(sel).values[[0, 4, 8]]
    assert np.allclose(a, db.added_mass[idx], rtol=1e-6)
    b = new["radiation_damping"].sel(sel).values[[0, 4, 8]]
    assert np.allclose(b, db.damping[idx], rtol=1e-6)


#: The bare hulls: the closed form is a wall-sided hull's flat bottom (the hull + tank body's
#: shell is another geometry)
BARE = tuple(n for n in SHIPPED if n != "default_tank")


@pytest.mark.parametrize("name", BARE)
def test_froude_krylov_is_the_closed_form(name):
    """The incident wave's pressure over a flat bottom at depth d, per unit amplitude:
    rho g e^{-kd} B L sinc(k L cos(beta)/2) sinc(k B sin(beta)/2), real (the hull is centred on
    the origin); over the plate the same with its L_t, B_t. Panel-centre quadrature of
    e^{i k x}: relative error <= (k h)^2 / 24 with h the panel length."""
    ds = xr.open_dataset(shipped_path(name))
    shape = hull_shape(name)
    fk = ds["Froude_Krylov_force"].sel(complex="re") + 1j * ds["Froude_Krylov_force"].sel(
        complex="im")
    k = ds["omega"].values ** 2 / W.gravity
    h = ds.attrs["largest_panel_size_m"] * math.sqrt(2.0)
    for beta in (math.pi, 0.5 * math.pi):
        c, s = math.cos(beta), math.sin(beta)
        for dof, (length, beam) in (("Heave", (shape.length, shape.beam)),
                                    ("Plate", (shape.plate_length, shape.plate_beam))):
            exact = (W.density * W.gravity * np.exp(-k * shape.draft) * length * beam
                     * np.sinc(k * length * c / 2 / math.pi) * np.sinc(k * beam * s / 2 / math.pi))
            got = fk.sel(influenced_dof=dof).sel(wave_direction=beta, method="nearest").values
            ok = _resolved(load_database(name))
            tol = (k * h) ** 2 / 24 * W.density * W.gravity * length * beam + 1e-9
            assert np.all(np.abs(got - exact)[ok] <= tol[ok]), (dof, beta)
    ds.close()
