"""Typed, frozen, documented parameters (SI units throughout).

The sea state is not a boat parameter: its classes live in :mod:`models.waves`
(``SeaState`` here is :class:`models.waves.RegularWave` under its former name).

Values are the paper's Table 1 (hull, tank) and this project's defaults for the parts the paper
leaves open (discharge coefficient, form factor, ...), with their sources in docs/model.md §9.
Knots and degrees are converted at the edge: :func:`knots_to_m_s` is the one place a knot
becomes a metre per second.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import ClassVar

from .errors import InputError, from_mapping, require_number
from .waves import (BREAKING_STEEPNESS, FREQUENCY_RANGE, HEADING_RANGE,  # noqa: F401 (re-exported)
                    HEIGHT_RANGE, SPEED_RANGE, RegularWave, check_speed, deep_water_wavelength,
                    plate_pressure_factor)

KNOT_M_S = 1852.0 / 3600.0  # one knot in m/s
#: Plate-force models of :class:`Hull` (models/hull.py).
PLATE_FORCES = ("pressure", "hull")


def knots_to_m_s(knots: float) -> float:
    """Convert a speed in knots to m/s (``knots`` a number, not text)."""
    return require_number("knots", knots, -1e3, 1e3) * KNOT_M_S


def _check(obj, where: str, ranges: dict) -> None:
    """Validate the fields of a parameter dataclass: finite, inside its range (SI units)."""
    for name, (lo, hi, lo_open, unit) in ranges.items():
        value = getattr(obj, name)
        require_number(f"{where}.{name}", value, lo, hi, lo_open, unit)
        object.__setattr__(obj, name, float(value))


@dataclass(frozen=True)
class Water:
    """Sea water and gravity."""

    density: float = 1025.0  #: rho, kg/m^3
    gravity: float = 9.81  #: g, m/s^2 (the paper's wavelengths follow from 9.81)
    kinematic_viscosity: float = 1.19e-6  #: nu, m^2/s

    def __post_init__(self) -> None:
        _check(self, "water", {"density": (500.0, 2000.0, False, "kg/m^3"),
                               "gravity": (1.0, 30.0, False, "m/s^2"),
                               "kinematic_viscosity": (1e-8, 1e-2, False, "m^2/s")})


@dataclass(frozen=True)
class Hull:
    """Heave coefficients and main dimensions of the hull (paper Table 1, Eqs. 4-6).

    The paper's hull model (``kind`` ``paper``): constant added mass a, damping b and
    stiffness c at every frequency. It implements the hull protocol of :mod:`models.hull`
    (:class:`~models.hull.HullModel`); a hull model with other hydrodynamics derives from it
    (the fields below are what every model has) and overrides the protocol's methods.
    """

    #: The hull model's name: its key in the registry (:func:`models.hull.register_hull`),
    #: the ``kind`` of its record and the ``hydrodynamics`` a result names.
    kind: ClassVar[str] = "paper"

    mass: float = 4397.932  #: m, kg (displacement)
    added_mass: float = 607.377  #: a, kg (heave added mass, Eq. 4)
    damping: float = 2002.124  #: b, N s/m (= 2 * 0.2 * (m + a), Eq. 5)
    stiffness: float = 162194.42  #: c, N/m (= rho g A_wl, Eq. 6)
    length: float = 7.13  #: L, m (waterline length)
    beam: float = 2.26  #: B, m (waterline beam)
    draft: float = 0.5  #: d, m
    #: which force drives the tank plate: ``hull`` (the whole hull's wave force F_w = m z'',
    #: the original model) or ``pressure`` (the pressure integrated over the plate);
    #: see models/hull.py and docs/model.md
    plate_force: str = "hull"

    def __post_init__(self) -> None:
        if self.plate_force not in PLATE_FORCES:
            raise InputError("hull.plate_force", f"one of {', '.join(PLATE_FORCES)}",
                             self.plate_force)
        _check(self, "hull", {"mass": (0.0, 1e8, True, "kg"), "added_mass": (0.0, 1e8, False, "kg"),
                              "damping": (0.0, 1e9, False, "N s/m"),
                              "stiffness": (0.0, 1e10, True, "N/m"),
                              "length": (0.0, 500.0, True, "m"), "beam": (0.0, 100.0, True, "m"),
                              "draft": (0.0, 50.0, True, "m")})

    # -- the hull protocol (models/hull.py): the paper's constant coefficients ---------------
    def radiation(self, omega_e):
        """(added mass a (kg), damping b (N s/m)) at the encounter frequency ``omega_e``
        (rad/s): the constants."""
        return self.added_mass, self.damping

    def excitation(self, omega_e, omega=None, cos_heading=-1.0):
        """Heave wave force per unit amplitude Xh = c - a w_e^2 + i b w_e, N/m (Eq. 12's
        right side; F(t) = Im(Xh A0 e^{i theta})). Numeric (complex; numpy arrays too)."""
        a, b, c = self.added_mass, self.damping, self.stiffness
        return c - a * omega_e**2 + 1j * b * omega_e

    def heave_acceleration(self, z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e=None,
                           omega=None, cos_heading=-1.0):
        """z'' of Eq. 12, m/s^2: (a zeta'' + b (zeta' - z') + c (zeta - z)) / (m + a)."""
        return (self.added_mass * zeta_ddot + self.damping * (zeta_dot - z_dot)
                + self.stiffness * (zeta - z)) / (self.mass + self.added_mass)

    def plate_pressure(self, z, z_dot, z_ddot, zeta, zeta_dot, omega_e, omega=None,
                       cos_heading=-1.0, plate_length: float = 5.0, plate_beam: float = 2.0,
                       water: Water = Water()):
        """Pressure force on the tank plate, N: rho g A1 (F zeta - z), F the incident wave's
        Froude-Krylov factor at the draft (:func:`models.waves.plate_pressure_factor`; the
        paper's hull has no pressure field)."""
        w = omega_e if omega is None else omega
        fk = plate_pressure_factor(w, cos_heading, self.draft, plate_length, plate_beam,
                                   water.gravity)
        return water.density * water.gravity * plate_length * plate_beam * (fk * zeta - z)

    def resolved_omega_max(self) -> float | None:
        """Largest frequency the hydrodynamics resolve, rad/s: None (constants: no limit)."""
        return None

    def hydrodynamics_record(self) -> dict[str, str]:
        """``hydrodynamics`` (the kind), ``plate_force``, ``hull`` (the kind) and
        ``hull_database_sha256`` (empty: no database)."""
        return {"hydrodynamics": self.kind, "plate_force": self.plate_force,
                "hull": self.kind, "hull_database_sha256": ""}

    def record(self) -> dict:
        """The hull record of a result file: ``kind`` and every field."""
        return {"kind": self.kind, **asdict(self)}

    @classmethod
    def from_record(cls, record: dict, water: Water) -> "Hull":
        """The hull of a :meth:`record` (without ``kind``); :class:`InputError` naming
        ``hull.<key>`` for an unknown, missing or bad value."""
        return from_mapping(cls, record, "hull")

    @classmethod
    def from_hydrodynamics(cls, hull: str, sha256: str, plate_force: str,
                           water: Water) -> "Hull":
        """The hull a :meth:`hydrodynamics_record` names: this kind's defaults with
        ``plate_force``. ``hull`` must be the kind and ``sha256`` empty."""
        if hull != cls.kind or sha256 != "":
            raise InputError("hull", f"{cls.kind}, with no database hash, for the "
                             f"{cls.kind}'s hydrodynamics", hull)
        return cls(plate_force=plate_force)

    @classmethod
    def from_choice(cls, plate_force: str, hull: str, base: "Hull", water: Water) -> "Hull":
        """The hull of the choice ``--hydrodynamics <kind>``: ``base`` when it is of this
        kind (else this kind's defaults) with ``plate_force``; ``hull`` is not used."""
        return replace(base if base.kind == cls.kind else cls(), plate_force=plate_force)

    def waterplane_area(self, water: Water) -> float:
        """A_wl = c / (rho g), m^2."""
        return self.stiffness / (water.density * water.gravity)

    def displaced_volume(self, water: Water) -> float:
        """Displaced volume m / rho, m^3."""
        return self.mass / water.density

    def wetted_surface(self, water: Water) -> float:
        """Mumford's wetted surface S = 1.7 L d + V / d, m^2 (about 14.6 m^2)."""
        return 1.7 * self.length * self.draft + self.displaced_volume(water) / self.draft


#: Length of the thrust nozzle pipe of the default design, m (a short pipe through the hull).
NOZZLE_PIPE_LENGTH = 0.5
#: End correction of a pipe end opening into a large volume (flanged), in radii: the tank end
#: of the nozzle. The jet end has none (a free jet carries no radiation mass).
FLANGED_END_CORRECTION = 0.85


def geometric_nozzle_length(radius):
    """L_out of a nozzle of the default construction, m: the pipe plus the flanged tank end's
    correction, :data:`NOZZLE_PIPE_LENGTH` + :data:`FLANGED_END_CORRECTION` r (``radius`` in
    m; a float or a CasADi expression of a radius decided by the OCP)."""
    return NOZZLE_PIPE_LENGTH + FLANGED_END_CORRECTION * radius
#: Default plate mass, kg: a 5 m x 2 m stiffened aluminium plate (10 mm skin, ~270 kg, plus
#: stiffeners).
DEFAULT_PLATE_MASS = 300.0

#: Default tank header h_0, m: the water height above the plate at the top of its stroke.
#: The ports (nozzle and inlet) sit in the tank's top face and the plate stops one port
#: diameter below it (2 x the default 0.1 m nozzle radius), so that the water can still turn
#: into them; docs/model.md section 4c, "The plate's force balance, from both sides".
DEFAULT_TANK_HEADER = 0.2

#: Closure laws of a commanded valve with water columns (:attr:`Tank.valve_closure`).
VALVE_CLOSURES = ("instant", "at_rest")

#: The tank of the quasi-steady model (water columns, plate mass and tank-water inertia off,
#: spring neutral at z_t = 0): the paper's tank, the configuration before the hydraulic states
#: were added (:meth:`Boat.quasi_steady`, :meth:`Boat.paper`; ``--tank quasi-steady``). The
#: irregular-sea simulator and the horizon OCP take this tank only.
QUASI_STEADY = {"nozzle_length_m": 0.0, "inlet_length_m": 0.0, "plate_mass_kg": 0.0,
                "tank_water_inertia": False, "spring_neutral_m": 0.0}

#: Every hydraulic effect on, with the geometric values (nozzle pipe + end correction, an
#: inlet nozzle of the same length, a 300 kg plate, the water above the plate riding with the
#: hull over the default header, the spring centred mid-stroke): the defaults of
#: :class:`Tank` (the whole tank), restored on any tank by :meth:`Boat.with_water_columns`.
#: (The header h_0 is not in :data:`QUASI_STEADY`: without the tank-water inertia it has no
#: effect.)
WATER_COLUMNS = {"nozzle_length_m": None, "inlet_length_m": None,
                 "plate_mass_kg": DEFAULT_PLATE_MASS, "tank_water_inertia": True,
                 "tank_header_m": DEFAULT_TANK_HEADER, "spring_neutral_m": None}

#: The tank models a user chooses between (``--tank``, a study's ``[tank] model``): ``whole``
#: (every hydraulic effect: :class:`Tank`'s defaults) and ``quasi-steady`` (:data:`QUASI_STEADY`
#: applied first).
TANK_MODELS = ("whole", "quasi-steady")


def tank_model_changes(model: str, changes: dict | None = None) -> dict:
    """The tank field changes of the tank model ``model`` (:data:`TANK_MODELS`: ``whole``
    none, ``quasi-steady`` :data:`QUASI_STEADY`) with ``changes`` over them. A nozzle column
    given over the quasi-steady tank (``nozzle_length_m`` > 0) brings what :class:`Tank`'s
    defaults give a column: its inlet nozzle of the same construction (``inlet_length_m``
    None) and the spring centred mid-stroke (``spring_neutral_m`` None), each unless given.

    Examples
    --------
    >>> tank_model_changes("whole", {"plate_mass_kg": 0.0})
    {'plate_mass_kg': 0.0}
    >>> qs = tank_model_changes("quasi-steady", {"nozzle_length_m": 0.5})
    >>> qs["plate_mass_kg"], qs["inlet_length_m"], qs["spring_neutral_m"]
    (0.0, None, None)
    """
    if model not in TANK_MODELS:
        raise InputError("tank", " or ".join(TANK_MODELS), model)
    changes = dict(changes or {})
    if model == "whole":
        return changes
    out = {**QUASI_STEADY, **changes}
    nozzle = changes.get("nozzle_length_m")
    if isinstance(nozzle, (int, float)) and not isinstance(nozzle, bool) and nozzle > 0.0:
        for key in ("inlet_length_m", "spring_neutral_m"):
            if key not in changes:
                out[key] = None
    return out


@dataclass(frozen=True)
class Tank:
    """The wave actuator: plate, stroke, springs, damper, nozzle and inlet (Table 1, section 4).

    The defaults are the whole tank (:data:`WATER_COLUMNS`): the nozzle and inlet water
    columns at their geometric length, a :data:`DEFAULT_PLATE_MASS` plate, the tank water's
    inertia over the :data:`DEFAULT_TANK_HEADER` header and the spring centred mid-stroke.
    ``Tank(**QUASI_STEADY)`` is the paper's quasi-steady tank (docs/model.md section 4c).
    """

    length: float = 5.0  #: L_t, m
    beam: float = 2.0  #: B_t, m
    stroke: float = 0.5  #: H_t, m (plate travel, 0 <= z_t <= H_t)
    nozzle_radius: float = 0.1  #: r, m (outlet / thrust nozzle)
    damping: float = 20.0  #: b_t, N s/m
    stiffness: float = 20.0  #: c_t, N/m
    discharge_coefficient: float = 0.97  #: C_dis (section 2.4 gives 0.95-0.99)
    inlet_area: float | None = None  #: A_in, m^2; None means equal to the nozzle area
    #: L_out, m: effective length of the water column in the thrust nozzle, end correction
    #: included; None (the default) = the geometric value (:data:`NOZZLE_PIPE_LENGTH` + 0.85 r
    #: = 0.585 m), 0 = the quasi-steady orifice law (no nozzle inertia; with the inlet's, the
    #: plate mass and the tank water's inertia off too: :data:`QUASI_STEADY`; docs/model.md
    #: section 4c).
    nozzle_length_m: float | None = None
    #: L_in, m: effective water-column length of the inlet; None = the nozzle's (the paper's
    #: device has an inlet and an outlet nozzle of one radius: the inlet is taken as the same
    #: kind of nozzle, as its area is the nozzle's unless set). A bare hole in the hull bottom
    #: would be Rayleigh's pi r_in / 2.
    inlet_length_m: float | None = None
    #: m_p, kg: the plate's mass (needs the water-column states; 0 for the quasi-steady tank)
    plate_mass_kg: float = DEFAULT_PLATE_MASS
    #: the water above the plate rides with the hull, rho A1 h z'' (off for the quasi-steady
    #: tank)
    tank_water_inertia: bool = True
    #: h_0, m: the tank's header, the water height above the plate when the plate is at the
    #: top of its stroke (z_t = H_t); the water height is h = H_t - z_t + h_0 wherever the tank
    #: water's inertia enters (``tank_water_inertia``; the stroke stops stay at 0 and H_t).
    #: Default :data:`DEFAULT_TANK_HEADER` (one port diameter of the default nozzle).
    tank_header_m: float = DEFAULT_TANK_HEADER
    #: z_n, m: the spring's neutral plate position; None (the default) = mid-stroke H_t / 2
    #: when the nozzle has a water column (a stiff, tuned spring must not pin the plate to a
    #: stop), z_t = 0 for the quasi-steady tank (its spring force c_t z_t).
    spring_neutral_m: float | None = None
    #: The closure law: what a commanded closure does to a column that still flows (water
    #: columns only; not a causal valve law, simulation/laws.py, nor a phase rule,
    #: simulation/valves.py): ``"instant"`` (the default) stops it at once, its kinetic energy
    #: destroyed in the water hammer and booked as ``closure_loss``; ``"at_rest"`` holds the
    #: valve open until the column has stopped (no energy destroyed; docs/model.md section 4c).
    #: Set by ``--valve-closure`` (wave_ocp/common.py, cmd_sweep.py), the study key
    #: ``[tank] valve_closure`` (studies/study.py) or ``schedule.json`` (ocp/schedule_io.py);
    #: checked against :data:`VALVE_CLOSURES` here; read only through
    #: :attr:`closes_instantly`, by the regular-wave simulator (simulation/consistent.py: the
    #: jump of models/tank.py ``closure_jump`` at a valve event) and the OCP
    #: (ocp/transcription.py: the jump at a stage boundary; ocp/solve.py: stages that close at
    #: rest; ocp/optimize.py, ocp/polish.py: the at-rest fallback and polish). The whole path:
    #: docs/architecture.md, "The closure law's path".
    valve_closure: str = "instant"

    def __post_init__(self) -> None:
        _check(self, "tank", {"length": (0.0, 100.0, True, "m"), "beam": (0.0, 100.0, True, "m"),
                              "stroke": (0.0, 10.0, True, "m"),
                              "nozzle_radius": (0.0, 5.0, True, "m"),
                              "damping": (0.0, 1e9, False, "N s/m"),
                              "stiffness": (0.0, 1e9, False, "N/m"),
                              "discharge_coefficient": (1e-3, 1.0, False, "-"),
                              "plate_mass_kg": (0.0, 1e6, False, "kg"),
                              "tank_header_m": (0.0, 10.0, False, "m")})
        if self.inlet_area is not None:
            require_number("tank.inlet_area", self.inlet_area, 0.0, 100.0, True, "m^2")
        for name in ("nozzle_length_m", "inlet_length_m"):
            if getattr(self, name) is not None:
                require_number(name, getattr(self, name), 0.0, 100.0, False, "m")
        if not isinstance(self.tank_water_inertia, bool):
            raise InputError("tank_water_inertia", "true or false (on/off)",
                             self.tank_water_inertia)
        if self.valve_closure not in VALVE_CLOSURES:
            raise InputError("valve_closure", " or ".join(VALVE_CLOSURES), self.valve_closure)
        if self.spring_neutral_m is not None:
            require_number("spring_neutral_m", self.spring_neutral_m, 0.0, self.stroke, False,
                           "m")
        lo, li = self.nozzle_column_length, self.inlet_column_length
        if (lo > 0.0) != (li > 0.0):
            raise InputError("inlet_length_m", "0 together with nozzle_length_m (quasi-steady "
                             "flows) or > 0 together with it (water-column states); here "
                             f"nozzle_length_m = {lo:g}", li)
        if lo == 0.0 and self.plate_mass_kg > 0.0:
            raise InputError("plate_mass_kg", "0 when nozzle_length_m = inlet_length_m = 0 "
                             "(the plate mass needs the water-column states; for the "
                             "quasi-steady tank use Boat.quasi_steady() or Tank(**QUASI_STEADY), "
                             "--tank quasi-steady, [tank] model = \"quasi-steady\")",
                             self.plate_mass_kg)

    @property
    def plate_area(self) -> float:
        """A1 = L_t B_t, m^2."""
        return self.length * self.beam

    @property
    def nozzle_area(self) -> float:
        """A2 = pi r^2, m^2."""
        return math.pi * self.nozzle_radius**2

    @property
    def inlet_area_m2(self) -> float:
        """A_in, m^2 (the nozzle area unless set)."""
        return self.nozzle_area if self.inlet_area is None else self.inlet_area

    @property
    def nozzle_column_length(self) -> float:
        """L_out, m: the set nozzle length or its geometric default (pipe + 0.85 r)."""
        if self.nozzle_length_m is not None:
            return float(self.nozzle_length_m)
        return float(geometric_nozzle_length(self.nozzle_radius))

    @property
    def inlet_column_length(self) -> float:
        """L_in, m: the set inlet length or its default, the nozzle's (an inlet nozzle of the
        same construction; 0 for the quasi-steady tank)."""
        if self.inlet_length_m is not None:
            return float(self.inlet_length_m)
        return self.nozzle_column_length

    @property
    def inertial(self) -> bool:
        """True when the flows are states with inertance (L_out, L_in > 0)."""
        return self.nozzle_column_length > 0.0

    @property
    def closes_instantly(self) -> bool:
        """True when a commanded closure stops a flowing column at once (water columns with
        ``valve_closure = "instant"``); False for closures at rest or the quasi-steady tank."""
        return self.inertial and self.valve_closure == "instant"

    @property
    def spring_neutral(self) -> float:
        """z_n, m: neutral plate position of the spring (unless set: mid-stroke with water
        columns, 0 for the quasi-steady tank)."""
        if self.spring_neutral_m is not None:
            return float(self.spring_neutral_m)
        return 0.5 * self.stroke if self.nozzle_column_length > 0.0 else 0.0

    def hydraulics(self) -> dict:
        """The resolved water-column, plate-mass, tank-water (switch and header h_0, m) and
        spring-neutral parameters and the closure law (JSON form)."""
        return {"nozzle_length_m": self.nozzle_column_length,
                "inlet_length_m": self.inlet_column_length,
                "plate_mass_kg": float(self.plate_mass_kg),
                "tank_water_inertia": bool(self.tank_water_inertia),
                "spring_neutral_m": self.spring_neutral,
                "tank_header_m": float(self.tank_header_m),
                "valve_closure": self.valve_closure}


@dataclass(frozen=True)
class Resistance:
    """Calm-water resistance and surge inertia of the consistent variant (docs/model.md §4b)."""

    form_factor: float = 0.1  #: k_f, -
    residuary_coefficient: float = 0.0  #: C_R, - (on the waterplane area)
    surge_added_mass_fraction: float = 0.05  #: a_11 / m, -
    min_reynolds: float = 1.0e5  #: the ITTC-57 line is evaluated at Re >= this, -

    def __post_init__(self) -> None:
        _check(self, "resistance", {"form_factor": (0.0, 5.0, False, "-"),
                                    "residuary_coefficient": (0.0, 1.0, False, "-"),
                                    "surge_added_mass_fraction": (0.0, 5.0, False, "-"),
                                    "min_reynolds": (1.0, 1e9, False, "-")})


#: The members :class:`Boat` asks of its hull (the protocol itself, with every member, is
#: :class:`models.hull.HullModel`).
HULL_MEMBERS = ("kind", "mass", "radiation", "excitation", "heave_acceleration",
                "plate_pressure", "record")


def default_hull() -> "Hull":
    """The default boat's hull: the BEM database :data:`models.hull.DEFAULT_HULL` (the default
    hull and the tank's shell as one body) with the plate driven by the pressure
    (:func:`models.hull.bem_hull`; the database is read once, then cached by
    :func:`models.hydro_database.load_database`)."""
    from .hull import DEFAULT_HULL, bem_hull  # noqa: PLC0415 - models.hull imports this module
    return bem_hull(DEFAULT_HULL, plate_force="pressure")


@dataclass(frozen=True)
class Boat:
    """Everything the physics needs except the sea state: water, hull, tank, resistance.

    The defaults are the whole model: the BEM hull + tank body ``default_tank`` with the plate
    pressure (:func:`default_hull`) and the whole tank (:class:`Tank`'s defaults). :meth:`paper` is the
    paper's published model, one switch away: its constant-coefficient hull, the plate driven
    by the hull's force, the quasi-steady tank.
    """

    water: Water = field(default_factory=Water)
    hull: Hull = field(default_factory=default_hull)
    tank: Tank = field(default_factory=Tank)
    resistance: Resistance = field(default_factory=Resistance)

    def __post_init__(self) -> None:
        for name, cls in (("water", Water), ("tank", Tank), ("resistance", Resistance)):
            if not isinstance(getattr(self, name), cls):
                raise InputError(f"boat.{name}", f"a {cls.__name__}",
                                 type(getattr(self, name)).__name__)
        # a hull is whatever implements the hull protocol (models.hull.HullModel), checked
        # by its members: a registered hull need not derive from the paper's Hull
        if not all(hasattr(self.hull, m) for m in HULL_MEMBERS):
            raise InputError("boat.hull", "a hull model (models.hull.HullModel)",
                             type(self.hull).__name__)
        check_tank = getattr(self.hull, "check_tank", None)  # a body built around a tank
        if check_tank is not None:
            check_tank(self.tank)

    @classmethod
    def paper(cls, **fields) -> "Boat":
        """The paper's published model, one switch away: the paper's hull constants
        (:class:`Hull`, plate force ``hull``) and the quasi-steady tank
        (``Tank(**QUASI_STEADY)``); ``fields`` (``water``, ``resistance``) as for the class.

        Examples
        --------
        >>> boat = Boat.paper()
        >>> boat.hull.kind, boat.hull.plate_force, boat.tank.inertial
        ('paper', 'hull', False)
        """
        return cls(**{"hull": Hull(), "tank": Tank(**QUASI_STEADY), **fields})

    def with_tank(self, **changes: float | None) -> "Boat":
        """A copy with some tank fields replaced (e.g. ``stiffness=40.0``)."""
        return replace(self, tank=replace(self.tank, **changes))

    def quasi_steady(self) -> "Boat":
        """A copy with the quasi-steady tank (:data:`QUASI_STEADY`)."""
        return self.with_tank(**QUASI_STEADY)

    def with_water_columns(self) -> "Boat":
        """A copy with every hydraulic effect on, geometric values (:data:`WATER_COLUMNS`)."""
        return self.with_tank(**WATER_COLUMNS)

    def as_dict(self) -> dict:
        """Nested plain dict of every parameter (for JSON output)."""
        return asdict(self)


#: The regular wave of the sea-state interface (:mod:`models.waves`) under its former name.
SeaState = RegularWave
