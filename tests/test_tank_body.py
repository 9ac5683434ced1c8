"""The hull + tank-shell body ``default_tank`` (Capytaine-free): the shipped database, its
mass budget, its long-wave limit and Haskind check, and the one-way remainder
(docs/model.md section 4c, "The tank in the hull's heave")."""
from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from wave_actuator_ocp.models.hull import bem_hull, heave_transfer, plate_transfer
from wave_actuator_ocp.models.hull_shapes import hull_shape, panel_mesh
from wave_actuator_ocp.models.hydro_database import (excitation_forces, load_database,
                                                     radiation_coefficients)
from wave_actuator_ocp.models.parameters import Tank, Water
from wave_actuator_ocp.models.tank_reaction import carried_tank, remainder_force

W = Water()
RICHARDSON = 1.0 / (1.0 - 2.0 ** -0.5)  # error / change when the panel size shrinks by sqrt 2
NAME = "default_tank"


@pytest.fixture(scope="module")
def body():
    return bem_hull(NAME, plate_force="pressure")


def test_shipped_database_reads_and_validates(body):
    """`bem_hull("default_tank")` reads the shipped NETCDF3 file (xarray + scipy only), with
    the hull's waterplane and draft, the plate (10 m^2) as the shell's bottom face and the
    provenance of a `wave-ocp hydro` run with its panel-doubling changes."""
    from importlib import resources
    path = resources.files("wave_actuator_ocp.models") / "data" / f"{NAME}.nc"
    assert path.read_bytes()[:4] == b"CDF\x02"  # NETCDF3, 64-bit offsets
    db = body.db
    shape = hull_shape(NAME)
    assert body.database == NAME and body.database_sha256 == db.sha256
    assert body.stiffness == pytest.approx(W.density * W.gravity * shape.length * shape.beam,
                                           rel=1e-9)
    assert body.draft == pytest.approx(load_database("default").draft, rel=1e-12)
    assert db.plate_area == pytest.approx(10.0, rel=1e-12)
    assert db.plate_stiffness == pytest.approx(W.density * W.gravity * 10.0, rel=1e-9)
    assert db.attrs["plate_depth_m"] == pytest.approx(shape.draft + shape.tank_depth)
    assert db.attrs["panel_count"] == panel_mesh(shape, 400).panel_count
    for key in ("added_mass", "radiation_damping", "excitation_force"):
        assert 0.0 < db.attrs[f"doubling_max_change_{key}"] < 0.05
    assert 5.0 < db.attrs["resolved_omega_max"] < 6.0
    assert np.all(db.damping >= 0.0)


def test_mass_is_hull_water_and_plate_and_it_floats_at_the_hulls_draft(body):
    """m = m_hull + rho A1 h_mean + m_p with h_mean = H_t - z_n + h_0 (the plate mid-stroke),
    and the body displaces that mass at the hull's draft: the meshed volume (divergence
    theorem over the wetted panels, the waterplane at z = 0 adding none) is the hull's and
    the shell's, and the neutrally buoyant plate displaces m_p / rho of its own."""
    t = Tank()
    h_mean = t.stroke - t.spring_neutral + t.tank_header_m
    m_hull = load_database("default").mass
    water = W.density * t.plate_area * h_mean
    assert body.mass == pytest.approx(m_hull + water + t.plate_mass_kg, rel=1e-12)
    assert carried_tank(body) == pytest.approx((t.plate_mass_kg, h_mean), rel=1e-12)
    mesh = panel_mesh(hull_shape(NAME), 400)
    v = mesh.vertices[mesh.faces]
    area_normal = 0.5 * np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 1])
    volume = float(np.sum(v.mean(axis=1)[:, 2] * area_normal[:, 2]))
    assert W.density * volume + t.plate_mass_kg == pytest.approx(body.mass, rel=1e-12)
    assert volume == pytest.approx(m_hull / W.density + t.plate_area * h_mean, rel=1e-12)


def test_mesh_is_conforming_and_outward():
    """The shell's walls join the hull bottom on the plate's outline: below the waterline
    every panel edge is shared by exactly two panels; normals point into the water; the
    panel areas are the wetted area (the hull's, plus the shell's walls)."""
    shape = hull_shape(NAME)
    mesh = panel_mesh(shape, 400)
    assert mesh.areas().sum() == pytest.approx(shape.wetted_area(), rel=1e-12)
    assert mesh.areas()[mesh.plate].sum() == pytest.approx(10.0, rel=1e-12)
    edges = Counter()
    for f in mesh.faces:
        for i in range(4):
            edges[tuple(sorted((f[i], f[(i + 1) % 4])))] += 1
    z = mesh.vertices[:, 2]
    open_edges = [e for e, n in edges.items() if n != 2 and not (z[e[0]] == 0 == z[e[1]])]
    assert open_edges == []
    v = mesh.vertices[mesh.faces]
    normal = np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 1])
    assert np.all(np.sum(normal * v.mean(axis=1), axis=1) > 0)
    plate_z = v[mesh.plate][:, :, 2]
    assert np.allclose(plate_z, -(shape.draft + shape.tank_depth), atol=1e-12)


def _intercept(omega: np.ndarray, values: np.ndarray) -> float:
    """values(omega) = c0 + c2 omega^2 + c4 omega^4 through three points: c0."""
    a = np.vstack([np.ones_like(omega), omega**2, omega**4]).T
    return float(np.linalg.solve(a, values)[0])


def test_long_wave_limit_of_the_heave_excitation(body):
    """omega -> 0: X3 -> rho g A_wp. The fully submerged shell adds nothing there: the
    difference from the bare hull's X3, 1.3e-3 of rho g A_wp at the lowest grid frequency,
    shrinks as omega^2 and extrapolates to zero. Extrapolation: the quadratic in omega^2
    through the three lowest frequencies; its own error, the spread between the fits of
    degree 1 to 3 in omega^2 (4e-4), sets the tolerances."""
    db, bare = body.db, load_database("default")
    c = db.stiffness
    w = db.omega[:3]
    assert np.allclose(w, bare.omega[:3])
    for j in range(len(db.heading)):
        assert _intercept(w, db.excitation[:3, j].real / c) == pytest.approx(1.0, abs=1.5e-3)
        diff = (db.excitation[:3, j] - bare.excitation[:3, j]).real / c
        assert abs(diff[0]) > 1e-3
        assert abs(_intercept(w, diff)) < 4e-4
    assert abs(db.excitation[0, -1].imag / c) < 1e-3
    rao = np.array([heave_transfer(body, x) for x in db.omega[:4]])
    assert abs(rao[0] - 1.0) < 3e-3 and np.all(np.diff(np.abs(rao - 1.0)) > 0)
    plate = np.array([plate_transfer(body, "pressure", x) for x in db.omega[:4]])
    assert np.all(np.abs(plate / db.plate_stiffness) < 0.05)
    assert np.all(np.diff(np.abs(plate)) > 0)


def test_downward_panels_carry_the_whole_heave_force(body):
    """The hull's and the shell's walls are vertical: the hull bottom around the shell plus
    the shell's bottom carry the whole heave force, and the plate formula over them gives the
    body's m z''."""
    db = body.db
    scale = np.max(np.abs(db.excitation))
    assert np.max(np.abs(db.bottom_excitation - db.excitation)) < 1e-9 * scale
    assert np.max(np.abs(db.bottom_added_mass - db.added_mass)) < 1e-9 * db.added_mass.max()
    for w in (0.8, 1.885, 2.6):
        h = heave_transfer(body, w)
        _, _, _, _, ab, bb = radiation_coefficients(db, w)
        xb = np.conj(excitation_forces(db, w, -1.0)[2])
        bottom = xb - db.bottom_stiffness * h + (w**2 * ab - 1j * w * bb) * h
        assert abs(bottom + db.mass * w**2 * h) < 1e-9 * scale


def _rigid_outputs(boat, n: int = 65) -> dict[str, np.ndarray]:
    """Outputs of a plate held at the spring's neutral while the hull heaves harmonically."""
    t, rho = boat.tank, boat.water.density
    theta = np.linspace(0.0, 2.0 * math.pi, n)
    z_dd = -2.0 * np.sin(theta)
    h = t.stroke - t.spring_neutral + t.tank_header_m
    f_i = (t.plate_mass_kg + rho * t.plate_area * h) * z_dd
    zero = np.zeros(n)
    return {"z_ddot": z_dd, "z_dot": 2.0 * np.cos(theta), "F_inertial": f_i, "a_out": zero,
            "a_in": zero, "zt": np.full(n, t.spring_neutral), "zt_dot": zero, "p": zero,
            "Fw": f_i, "spring_power": zero}


@pytest.mark.parametrize("plate_mass", [0.0, 300.0])
def test_remainder_vanishes_for_a_rigid_plate_the_body_carries(body, plate_mass):
    """A plate held at its mean position (h = h_mean, z_t'' = 0) whose mass the body carries
    (m_pc = m_p; m_p = 0 included) leaves no remainder; a plate mass the body does not carry
    leaves exactly (m_p - m_pc) z''."""
    from dataclasses import replace

    from wave_actuator_ocp.models import Boat
    boat = replace(Boat(), hull=body).with_water_columns().with_tank(plate_mass_kg=plate_mass)
    out = _rigid_outputs(boat)
    h_mean = carried_tank(body)[1]
    r = remainder_force(boat, out, carried=(plate_mass, h_mean))
    scale = np.max(np.abs(out["F_inertial"]))
    assert np.max(np.abs(r["total"])) < 1e-12 * scale
    r = remainder_force(boat, out, carried=(plate_mass + 100.0, h_mean))
    assert np.allclose(r["total"], -100.0 * out["z_ddot"], rtol=0, atol=1e-9 * scale)


def test_remainder_on_an_orbit_is_the_plates_relative_motion(body):
    """Case 2's periodic orbit with every effect on and the hull + tank body (c_t = 5e6 N/m,
    check valves, 0.4 m/s): the remainder is its parts' sum, (m_p - m_pc) z'' +
    rho A1 (h - h_c) z'' + m_p z_t'', and under 5 % of F_omit (the stiff spring keeps the plate
    within millimetres of its mean)."""
    from dataclasses import replace

    from wave_actuator_ocp.api import case_boat
    from wave_actuator_ocp.models.paper_cases import paper_case
    from wave_actuator_ocp.models.tank_reaction import half_range, omitted_force
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    from wave_actuator_ocp.simulation.tank_reaction import CHECK_VALVES
    case = paper_case(2)
    boat = replace(case_boat(case), hull=body).with_water_columns().with_tank(stiffness=5e6)
    st = periodic_steady_state(boat, case.sea, 0.4, CHECK_VALVES)
    assert st.converged
    r = remainder_force(boat, st.outputs)
    parts = r["plate"] + r["water"] + r["relative"]
    omit = omitted_force(boat, st.outputs)["total"]
    assert np.max(np.abs(r["total"] - parts)) < 1e-9 * np.max(np.abs(omit))
    assert np.max(np.abs(r["plate"])) == 0.0  # the body carries the tank's own plate mass
    assert half_range(r["total"]) < 0.05 * half_range(omit)


def test_the_default_boat_heaves_the_body_and_the_ablation_keeps_the_bare_hull():
    """The default boat's hull is the hull + tank body; the ablation's "all, bare hull" row is
    the "all" tank on the bare hull (the one-way coupling), the plate force kept; every row
    fits the body's tank (the water height at the spring's neutral, or no tank water) or runs
    on the bare hull; a hull that is not a BEM database is refused."""
    from wave_actuator_ocp.models import PAPER_CASES, Boat
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.studies.ablation import CONFIGURATIONS, configured_boat
    rows = dict(CONFIGURATIONS)
    boat = PAPER_CASES[2].boat
    assert Boat().hull.database == NAME and boat.hull.database == NAME
    bare = configured_boat(boat, rows["all, bare hull"])
    everything = configured_boat(boat, rows["all"])
    assert bare.tank == everything.tank
    assert bare.hull.database == "default" and everything.hull.database == NAME
    assert bare.hull.plate_force == boat.hull.plate_force
    for label, changes in CONFIGURATIONS:
        configured_boat(boat, changes)  # none is refused
    with pytest.raises(InputError, match="hydrodynamics"):
        configured_boat(Boat.paper(), rows["all, bare hull"])


def test_a_tank_the_body_was_not_built_for_is_refused_in_one_line():
    """The body holds the water height H_t - z_n + h_0 = 0.45 m at the spring's neutral:
    another header, neutral or stroke with the tank water on is an InputError naming the
    tank; without the tank water (the quasi-steady tank) any is taken."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.models.parameters import QUASI_STEADY
    for change in ({"tank_header_m": 0.0}, {"spring_neutral_m": 0.1}, {"stroke": 0.6}):
        with pytest.raises(InputError) as e:
            Boat().with_tank(**change)
        assert e.value.field == "tank" and "0.45 m" in e.value.allowed
    Boat().with_tank(**QUASI_STEADY)
    Boat().with_tank(**QUASI_STEADY, tank_header_m=0.0)
    Boat(hull=bem_hull("default")).with_tank(tank_header_m=0.0)  # the bare hull takes any


def test_the_body_adds_its_shell_walls_to_the_wetted_surface():
    """S of the body = the bare hull's Mumford S + the shell's walls 2 (L_p + B_p) depth."""
    from wave_actuator_ocp.models.parameters import Water
    body, bare = bem_hull(NAME), bem_hull("default")
    walls = 2.0 * (5.0 + 2.0) * 0.45
    assert body.wetted_surface(Water()) == pytest.approx(bare.wetted_surface(Water()) + walls,
                                                         rel=1e-9)


@pytest.mark.slow
def test_capytaine_recomputes_the_shipped_body(tmp_path):
    """With Capytaine installed: three frequencies of `default_tank` at the committed
    resolution (400 panels) reproduce the committed database, plate force included."""
    pytest.importorskip("capytaine")
    import xarray as xr

    from wave_actuator_ocp.models.bem_solver import compute_database, write_database
    db = bem_hull(NAME).db
    idx = [4, 8, 12]
    ws = db.omega[idx]
    ds = compute_database(hull_shape(NAME), panels=400,
                          frequencies=(float(ws[0]), float(ws[-1]), 9), convergence=False)
    write_database(ds, tmp_path / "body.nc")
    new = xr.open_dataset(tmp_path / "body.nc")
    sel = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
    assert np.allclose(new["added_mass"].sel(sel).values[[0, 4, 8]], db.added_mass[idx],
                       rtol=1e-6)
    assert np.allclose(new["radiation_damping"].sel(sel).values[[0, 4, 8]], db.damping[idx],
                       rtol=1e-6)
    plate = new["plate_excitation_force"].sel(complex="re").transpose(
        "omega", "wave_direction").values[[0, 4, 8], 0]
    assert np.allclose(plate, db.plate_excitation[idx, 0].real, rtol=1e-6)
    assert new.attrs["mass_kg"] == pytest.approx(db.mass, rel=1e-12)
