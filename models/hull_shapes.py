"""Shipped hull shapes for the BEM hydrodynamics and their wetted-surface panel meshes.

Both shipped hulls are rectangular barges (wall-sided, flat-bottomed) with the tank plate
(5 x 2 m) centred on the bottom. The mesh is structured and conforming, with panel edges on the
plate's outline, so the plate is an exact set of bottom panels.

* ``box``      -- the paper's main dimensions L x B x d = 7.13 x 2.26 x 0.5 m as a box
  (displaces 8,258 kg, not the paper's 4,398 kg; kept for comparison with the audit).
* ``default``  -- the self-consistent hull: the paper's L, B and mass, and the draft of
  floating equilibrium d = m / (rho L B) = 0.2664 m (see docs/model.md for why the draft,
  not the mass, gives).
* ``default_tank`` -- the ``default`` hull and the tank's shell under it as one rigid body:
  a box of the plate's plan (5 x 2 m) hanging below the hull bottom, its bottom face the
  plate at its mean position (the spring's neutral, mid-stroke: the water height
  h_mean = H_t - z_n + h_0 = 0.45 m), wetted from below; meshed with 400 panels
  (``wave-ocp hydro --hull default_tank --panels 400``: the default's panel size). Its mass
  is the hull's, the mean tank water rho A1 h_mean and the plate's; the waterplane is
  the hull's (docs/model.md section 4c, "The tank in the hull's heave").

Capytaine-free: only numpy. :mod:`models.bem_solver` turns the mesh into a Capytaine body.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError, require_number
from .parameters import DEFAULT_PLATE_MASS, DEFAULT_TANK_HEADER, Hull, Tank, Water


@dataclass(frozen=True)
class HullShape:
    """A wall-sided barge with a flat bottom carrying the tank plate, optionally with the
    tank's shell below it as part of the same rigid body.

    Attributes
    ----------
    name : str
        Hull name (``box``, ``default``, ``default_tank``).
    length, beam, draft : float
        Waterline length, beam and draft of the hull, m.
    plate_length, plate_beam : float
        The tank plate on the bottom, centred, m.
    tank_depth : float
        Depth of the tank's shell below the hull bottom, m: the plate's mean position, where
        the shell's bottom face (the plate) is. 0: no shell, the plate is a patch of the hull
        bottom. The shell's water (rho A1 tank_depth) is carried by the body.
    plate_mass : float
        Mass of the plate carried by the body, kg (with a shell only; taken neutrally buoyant:
        its own volume, plate_mass / rho, is not meshed).
    """

    name: str
    length: float
    beam: float
    draft: float
    plate_length: float = Tank.length
    plate_beam: float = Tank.beam
    tank_depth: float = 0.0
    plate_mass: float = 0.0

    def __post_init__(self) -> None:
        require_number("tank_depth", self.tank_depth, 0.0, 10.0, False, "m")
        require_number("plate_mass", self.plate_mass, 0.0, 1e5, False, "kg")
        if self.tank_depth > 0.0 and not (self.plate_length < self.length
                                          and self.plate_beam < self.beam):
            raise InputError("plate_length, plate_beam", "inside the hull bottom (< L, < B) "
                             "for a tank shell", (self.plate_length, self.plate_beam))

    @property
    def plate_area(self) -> float:
        """A1 = L_t B_t, m^2."""
        return self.plate_length * self.plate_beam

    def hull_volume(self) -> float:
        """The hull's displaced volume L B d, m^3."""
        return self.length * self.beam * self.draft

    def hull_mass(self, water: Water = Water()) -> float:
        """The hull's floating-equilibrium mass rho L B d, kg (the shell's own mass in it)."""
        return water.density * self.hull_volume()

    def tank_water_mass(self, water: Water = Water()) -> float:
        """The water in the shell, rho A1 tank_depth, kg (0 without a shell)."""
        return water.density * self.plate_area * self.tank_depth

    def displaced_volume(self) -> float:
        """L B d plus the shell's A1 tank_depth and the plate's own plate_mass / rho, m^3
        (a neutrally buoyant plate; the water's density of :class:`Water`)."""
        return (self.hull_volume() + self.plate_area * self.tank_depth
                + self.plate_mass / Water().density)

    def mass(self, water: Water = Water()) -> float:
        """Floating-equilibrium mass, kg: rho L B d, plus the shell's water rho A1 tank_depth
        and the plate's mass (each carried by its own buoyancy, so the body floats at the
        hull's draft)."""
        return self.hull_mass(water) + self.tank_water_mass(water) + self.plate_mass

    def waterplane_area(self) -> float:
        """L B, m^2 (the shell is submerged: it adds none)."""
        return self.length * self.beam

    def wetted_area(self) -> float:
        """Bottom plus sides, and the shell's walls, m^2 (its bottom face replaces the hull
        bottom it covers)."""
        return (self.length * self.beam + 2.0 * (self.length + self.beam) * self.draft
                + 2.0 * (self.plate_length + self.plate_beam) * self.tank_depth)

    def hull(self, water: Water = Water()) -> Hull:
        """The :class:`Hull` record of this shape (mass, c = rho g A_wp, dimensions).

        ``added_mass`` and ``damping`` keep the paper's constants: they are only used by the
        ``paper`` hydrodynamics; the BEM hydrodynamics takes them from the database.
        """
        return Hull(mass=self.mass(water),
                    stiffness=water.density * water.gravity * self.waterplane_area(),
                    length=self.length, beam=self.beam, draft=self.draft)


def _default_draft() -> float:
    h, w = Hull(), Water()
    return h.mass / (w.density * h.length * h.beam)


def _default_tank_depth() -> float:
    """h_mean = H_t - z_n + h_0 with the spring neutral mid-stroke (z_n = H_t / 2), m."""
    return Tank.stroke - 0.5 * Tank.stroke + DEFAULT_TANK_HEADER


HULL_SHAPES = {
    "box": HullShape("box", Hull.length, Hull.beam, Hull.draft),
    "default": HullShape("default", Hull.length, Hull.beam, round(_default_draft(), 6)),
    "default_tank": HullShape("default_tank", Hull.length, Hull.beam,
                              round(_default_draft(), 6), tank_depth=_default_tank_depth(),
                              plate_mass=DEFAULT_PLATE_MASS),
}


def hull_shape(name: str) -> HullShape:
    """The shipped hull ``name``; one-line :class:`InputError` otherwise."""
    try:
        return HULL_SHAPES[name]
    except KeyError:
        raise InputError("hull", f"one of {sorted(HULL_SHAPES)}", name) from None


def _segments(breaks: list[float], size: float) -> np.ndarray:
    """Node coordinates over consecutive segments, each split into ~size-long cells."""
    nodes = [breaks[0]]
    for a, b in zip(breaks[:-1], breaks[1:]):
        n = max(1, int(round((b - a) / size)))
        nodes.extend(np.linspace(a, b, n + 1)[1:])
    return np.asarray(nodes)


@dataclass(frozen=True)
class PanelMesh:
    """Quadrilateral panels of the wetted surface (normals out of the hull, into the water).

    Attributes
    ----------
    vertices : ndarray (n, 3)
        m.
    faces : ndarray (p, 4)
        Vertex indices, counter-clockwise seen from the water.
    plate : ndarray (p,) of bool
        Panels of the tank plate.
    bottom : ndarray (p,) of bool
        Panels of the flat bottom (plate included).
    lid_vertices, lid_faces :
        Waterplane panels at z = 0 (Capytaine's lid, removes irregular frequencies).
    """

    vertices: np.ndarray
    faces: np.ndarray
    plate: np.ndarray
    bottom: np.ndarray
    lid_vertices: np.ndarray
    lid_faces: np.ndarray

    @property
    def panel_count(self) -> int:
        """Number of hull panels (lid excluded)."""
        return len(self.faces)

    def areas(self) -> np.ndarray:
        """Panel areas, m^2 (exact for planar quadrilaterals)."""
        v = self.vertices[self.faces]
        return 0.5 * np.linalg.norm(np.cross(v[:, 2] - v[:, 0], v[:, 3] - v[:, 1]), axis=1)


def panel_mesh(shape: HullShape, panels: int) -> PanelMesh:
    """Structured mesh of ``shape``'s wetted surface with about ``panels`` panels.

    Each stretch between the plate's and the hull's edges gets round(length / h) cells (at
    least one); the panel size h is the one, near sqrt(wetted area / panels), whose count is
    closest to ``panels``. With a tank shell (``tank_depth`` > 0) the hull bottom over the
    plate's outline is the shell's top face, inside the body and not wetted; the shell's four
    walls (on the plate's outline, from the hull bottom down to the plate) and its bottom face
    (the plate, at z = -(d + tank_depth)) are, and the walls' top edges are the bottom's
    nodes, so the mesh stays conforming.
    """
    if not 8 <= panels <= 20000:
        raise InputError("panels", "an integer in [8, 20000]", panels)
    hl, hb, d = 0.5 * shape.length, 0.5 * shape.beam, shape.draft
    pl, pb = 0.5 * shape.plate_length, 0.5 * shape.plate_beam
    t = shape.tank_depth
    xb = [-hl, -pl, pl, hl] if pl < hl else [-hl, hl]
    yb = [-hb, -pb, pb, hb] if pb < hb else [-hb, hb]

    def grids(h: float):
        zt = _segments([-d - t, -d], h) if t > 0.0 else np.array([-d])
        return _segments(xb, h), _segments(yb, h), _segments([-d, 0.0], h), zt

    def count(h: float) -> int:
        xs, ys, zs, zt = grids(h)
        nx, ny, nz, nt = len(xs) - 1, len(ys) - 1, len(zs) - 1, len(zt) - 1
        ix = int(np.sum(np.abs(0.5 * (xs[:-1] + xs[1:])) < pl))
        iy = int(np.sum(np.abs(0.5 * (ys[:-1] + ys[1:])) < pb))
        return nx * ny + 2 * (nx + ny) * nz + 2 * (ix + iy) * nt

    h0 = math.sqrt(shape.wetted_area() / panels)
    h = min((h0 * s for s in np.linspace(0.7, 1.6, 181)), key=lambda v: abs(count(v) - panels))
    xs, ys, zs, zt = grids(h)
    verts: list[tuple[float, float, float]] = []
    index: dict[tuple[float, float, float], int] = {}

    def vid(p: tuple[float, float, float]) -> int:
        key = tuple(round(c, 12) for c in p)
        if key not in index:
            index[key] = len(verts)
            verts.append(key)
        return index[key]

    faces, plate, bottom = [], [], []

    def quad(p0, p1, p2, p3, on_plate=False, on_bottom=False):
        faces.append([vid(p0), vid(p1), vid(p2), vid(p3)])
        plate.append(on_plate)
        bottom.append(on_bottom)

    # bottom, normal -z: seen from below, counter-clockwise is (x0,y0)->(x0,y1)->(x1,y1)->(x1,y0)
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            x0, x1, y0, y1 = xs[i], xs[i + 1], ys[j], ys[j + 1]
            xm, ym = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
            inside = abs(xm) < pl and abs(ym) < pb
            zb = -d - t if inside else -d  # over the plate: the shell's bottom face
            quad((x0, y0, zb), (x0, y1, zb), (x1, y1, zb), (x1, y0, zb), inside, True)
    _side_walls(quad, xs, ys, zs, hl, hb)
    if t > 0.0:  # the shell's walls on the plate's outline, below the hull bottom
        inner_x = xs[(xs >= -pl - 1e-12) & (xs <= pl + 1e-12)]
        inner_y = ys[(ys >= -pb - 1e-12) & (ys <= pb + 1e-12)]
        _side_walls(quad, inner_x, inner_y, zt, pl, pb)
    lid_v, lid_f = [], []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            n = len(lid_v)
            lid_v += [(xs[i], ys[j], 0.0), (xs[i + 1], ys[j], 0.0), (xs[i + 1], ys[j + 1], 0.0),
                      (xs[i], ys[j + 1], 0.0)]
            lid_f.append([n, n + 1, n + 2, n + 3])
    return PanelMesh(np.asarray(verts), np.asarray(faces), np.asarray(plate),
                     np.asarray(bottom), np.asarray(lid_v), np.asarray(lid_f))


def _side_walls(quad, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, hl: float,
                hb: float) -> None:
    """The four vertical walls of the box |x| <= hl, |y| <= hb between the heights ``zs`` (m),
    normals outward (counter-clockwise seen from the water)."""
    for i in range(len(xs) - 1):  # sides y = -hb (normal -y) and y = +hb (normal +y)
        for k in range(len(zs) - 1):
            x0, x1, z0, z1 = xs[i], xs[i + 1], zs[k], zs[k + 1]
            quad((x0, -hb, z0), (x1, -hb, z0), (x1, -hb, z1), (x0, -hb, z1))
            quad((x0, hb, z0), (x0, hb, z1), (x1, hb, z1), (x1, hb, z0))
    for j in range(len(ys) - 1):  # ends x = -hl (normal -x) and x = +hl (normal +x)
        for k in range(len(zs) - 1):
            y0, y1, z0, z1 = ys[j], ys[j + 1], zs[k], zs[k + 1]
            quad((-hl, y0, z0), (-hl, y0, z1), (-hl, y1, z1), (-hl, y1, z0))
            quad((hl, y0, z0), (hl, y1, z0), (hl, y1, z1), (hl, y0, z1))
