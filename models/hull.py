"""Heave of the hull in a regular wave and the force on the tank plate: the hydrodynamics seam.

Every function here takes the boat's ``hull``, a hull model: an object of the hull protocol
(:class:`HullModel`). Two are built in:

* :class:`~models.parameters.Hull` (kind ``paper``) -- the paper's constants (Eqs. 2, 8, 12):
  (m + a) z'' + b z' + c z = a zeta'' + b zeta' + c zeta.
* :class:`BemHull` (kind ``bem``) -- a BEM database (``wave-ocp hydro``, Capytaine):
  (m + A33(w_e)) z'' + B33(w_e) z' + c z = Im(Xh A0 e^{i theta}),
  Xh = conj(X3(w, beta)) (Capytaine's e^{-i w t} turned into the model's wave
  zeta = Im(A0 e^{i theta}); docs/model.md). Radiation is taken at the encounter frequency
  w_e, the excitation at the wave's own frequency w (the wave's shape along the hull is set
  by its wavenumber k = w^2/g), beta = the heading phi (180 deg = head seas).

Steady state: z = Im(H A0 e^{i theta}) with :func:`heave_transfer` H. The hull is driven by
the wave only; the heave equation has no tank term. The default BEM database
(:data:`DEFAULT_HULL`, ``default_tank``) is the hull and the tank's shell as one body, carrying
the tank's water and plate in its mass, so the tank's reaction is in the heave but for the
plate's motion relative to the hull (docs/model.md section 4c); the bare hulls keep the
one-way coupling, hull to tank.

The plate force (what drives the tank; :func:`plate_force`) is either ``hull`` -- the whole
hull's wave force F_w = m z'' -- or ``pressure`` -- the pressure integrated over the plate:
incident + diffracted + radiated pressure plus the hydrostatic change of its submergence,
-rho g A1 z (the static pressure at rest balances the tank's static pressure).

The hull protocol
-----------------
A hull model is a frozen dataclass derived from :class:`~models.parameters.Hull` (whose
fields -- ``mass``, ``stiffness``, ``length``, ``beam``, ``draft``, ``plate_force`` -- every
model has, and whose geometry -- waterplane area, wetted surface -- the resistance uses) that
overrides the members of :class:`HullModel`:

kind : ClassVar[str]
    Its name: the key it is registered under (:func:`register_hull`), the ``kind`` of its
    record, the ``hydrodynamics`` a result names (:func:`hydrodynamics_name`) and the value of
    ``--hydrodynamics`` / a study's ``hydrodynamics`` that selects it (:func:`hull_for`).
radiation(omega_e) -> (A33, B33)
    Heave added mass (kg) and damping (N s/m) at the encounter frequency (rad/s).
excitation(omega_e, omega=None, cos_heading=-1.0) -> complex
    Heave wave force per unit amplitude Xh, N/m: F(t) = Im(Xh A0 e^{i theta}). Numeric.
heave_acceleration(z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e, omega, cos_heading)
    z'' of the heave equation, m/s^2 (floats or CasADi expressions: the OCP and the
    simulators differentiate it).
plate_pressure(z, z_dot, z_ddot, zeta, zeta_dot, omega_e, omega, cos_heading, ...)
    The plate force of the ``pressure`` model, N (floats or CasADi expressions; the plate's
    ``plate_length``, ``plate_beam`` (m) and the ``water`` follow); the
    ``hull`` model, m z'', is the same for every hull (:func:`plate_force`).
resolved_omega_max() -> float or None
    Largest wave or encounter frequency (rad/s) the hydrodynamics resolve; None: no limit.
hydrodynamics_record() -> dict
    ``hydrodynamics`` (the kind), ``plate_force``, ``hull`` (a database's name or path; the
    kind without one) and ``hull_database_sha256`` (empty without a database): what every
    result file records (:func:`hydrodynamics_record`).
record() -> dict
    The full record of schedule.json's ``hull``: ``kind`` and every field.
from_record(record, water) : classmethod
    The hull of a :meth:`HullModel.record` without its ``kind`` (validated:
    :class:`InputError` naming ``hull.<key>``).
from_hydrodynamics(hull, sha256, plate_force, water) : classmethod
    The hull a :meth:`HullModel.hydrodynamics_record` names (validated likewise).
from_choice(plate_force, hull, base, water) : classmethod
    The hull of the choice ``--hydrodynamics KIND --plate-force ... --hull NAME`` (``base``:
    the boat's hull, kept when it is of this kind).

Every reader dispatches through the registry: :func:`hull_from_record` (schedule.json's
``hull``, by its ``kind``; a record written before there was one is ``bem`` when it names a
database, else ``paper``), :func:`hull_from_hydrodynamics` (a result's ``hydrodynamics``)
and :func:`hull_for` (a choice). A new hull model is one class and one
``register_hull(kind, cls)`` (docs/architecture.md, "A new hull model").
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, fields
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from .errors import InputError, from_mapping, require_range
from .parameters import PLATE_FORCES, Hull, Water


@runtime_checkable
class HullModel(Protocol):
    """The hull protocol: what the simulators, the OCP and the file readers ask of a hull
    (the members are described in the module text)."""

    kind: ClassVar[str]
    mass: float  #: m, kg
    stiffness: float  #: c, N/m (hydrostatic heave stiffness)
    length: float  #: waterline length, m
    beam: float  #: waterline beam, m
    draft: float  #: m
    plate_force: str  #: one of :data:`models.parameters.PLATE_FORCES`

    def radiation(self, omega_e): ...

    def excitation(self, omega_e, omega=None, cos_heading=-1.0): ...

    def heave_acceleration(self, z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e=None,
                           omega=None, cos_heading=-1.0): ...

    def plate_pressure(self, z, z_dot, z_ddot, zeta, zeta_dot, omega_e, omega=None,
                       cos_heading=-1.0, plate_length: float = 5.0,
                       plate_beam: float = 2.0, water: Water = Water()): ...

    def resolved_omega_max(self) -> float | None: ...

    def hydrodynamics_record(self) -> dict[str, str]: ...

    def record(self) -> dict: ...

    @classmethod
    def from_record(cls, record: dict, water: Water) -> "HullModel": ...

    @classmethod
    def from_hydrodynamics(cls, hull: str, sha256: str, plate_force: str,
                           water: Water) -> "HullModel": ...

    @classmethod
    def from_choice(cls, plate_force: str, hull: str, base: Hull,
                    water: Water) -> "HullModel": ...


#: The members of :class:`HullModel` a registered class must have (its attributes, then its
#: methods, in their order above).
HULL_PROTOCOL = (*HullModel.__annotations__,
                 *(name for name, v in vars(HullModel).items() if not name.startswith("_")
                   and (callable(v) or isinstance(v, classmethod))))
#: Keys of a result's hydrodynamics record (:func:`hydrodynamics_record`).
HYDRODYNAMICS_KEYS = ("hydrodynamics", "plate_force", "hull", "hull_database_sha256")
_HULLS: dict[str, type] = {}


def register_hull(kind: str, cls: type) -> type:
    """Register the hull model ``cls`` under ``kind`` (its ``kind`` attribute); returns it.

    Raises :class:`TypeError` when ``cls`` lacks a member of :data:`HULL_PROTOCOL`, and
    :class:`ValueError` when ``kind`` is not an identifier, is not ``cls.kind``, or is
    already another class's.
    """
    if not isinstance(kind, str) or not kind.isidentifier():
        raise ValueError(f"a hull kind is an identifier, not {kind!r}")
    missing = [m for m in HULL_PROTOCOL if not hasattr(cls, m)]
    if missing:
        raise TypeError(f"{getattr(cls, '__name__', cls)} is not a hull model: it lacks "
                        f"{', '.join(missing)} (models.hull.HullModel)")
    if cls.kind != kind:
        raise ValueError(f"{cls.__name__}.kind is {cls.kind!r}, not {kind!r}")
    old = _HULLS.get(kind)
    if old is not None and old is not cls:
        raise ValueError(f"hull kind {kind!r} is already {old.__name__}")
    _HULLS[kind] = cls
    return cls


def hull_kinds() -> tuple[str, ...]:
    """The registered hull kinds (the valid ``hydrodynamics``), sorted."""
    return tuple(sorted(_HULLS))


def hull_class(kind: object, field: str = "hydrodynamics") -> type:
    """The hull model registered under ``kind``; :class:`InputError` naming ``field``."""
    if not isinstance(kind, str) or kind not in _HULLS:
        raise InputError(field, f"one of {', '.join(hull_kinds())}", kind)
    return _HULLS[kind]


@dataclass(frozen=True)
class BemHull(Hull):
    """A hull whose heave hydrodynamics come from a BEM database (kind ``bem``).

    ``mass``, ``stiffness`` and the dimensions are the database's (floating equilibrium);
    ``added_mass`` / ``damping`` are 0 and unused (A33, B33 come from the database).

    Attributes
    ----------
    database : str
        Shipped hull name (``default``, ``box``) or path of a ``.nc`` database.
    database_sha256 : str
        Hash of the database file (checked when a schedule is read back).
    """

    kind: ClassVar[str] = "bem"

    plate_force: str = "pressure"
    database: str = "default"
    database_sha256: str = ""

    @property
    def db(self):
        """The :class:`~models.hydro_database.HydroDatabase`."""
        from .hydro_database import load_database  # noqa: PLC0415
        return load_database(self.database)

    def wetted_surface(self, water: Water) -> float:
        """Wetted surface S (m^2): Mumford's of the hull. A hull + tank-shell body's database
        (attribute ``hull_mass_kg``) carries the tank's water and plate in ``mass``: there S is
        Mumford's for the hull's own displacement plus the shell's four walls,
        2 (L_p + B_p) tank_depth (its bottom, the plate, replaces the hull bottom it covers),
        all at the hull's friction coefficient (models/resistance.py)."""
        a = self.db.attrs
        hull_mass = a.get("hull_mass_kg")
        if hull_mass is None:
            return super().wetted_surface(water)
        walls = 2.0 * (float(a["plate_length_m"]) + float(a["plate_beam_m"])) \
            * float(a["tank_depth_m"])
        return 1.7 * self.length * self.draft + float(hull_mass) / water.density / self.draft \
            + walls

    def check_tank(self, tank) -> None:
        """A hull + tank-shell body was computed for one tank: where the tank water's inertia
        is on, the water height above the plate at the spring's neutral,
        h_n = H_t - z_n + h_0, must be the shell's depth (``tank_depth_m``; else
        :class:`InputError` naming the tank). The plate area is checked with the plate force;
        a tank model with another plate mass (the ablation's rows) changes the plate's
        equation, not the body's mass."""
        depth = self.db.attrs.get("tank_depth_m")
        if depth is None or not tank.tank_water_inertia:
            return
        h_n = tank.stroke - tank.spring_neutral + tank.tank_header_m
        if abs(h_n - float(depth)) > 1e-6:
            raise InputError("tank", f"the tank built into the hull {self.database!r}: water "
                             f"height H_t - z_n + h_0 = {float(depth):g} m above the plate "
                             "at the spring's neutral (the hull 'default', the bare hull, "
                             "takes any tank)", f"{h_n:g} m")

    def radiation(self, omega_e):
        """(A33 (kg), B33 (N s/m)) at the encounter frequency ``omega_e`` (rad/s)."""
        from .hydro_database import radiation_coefficients  # noqa: PLC0415
        a, b, *_ = radiation_coefficients(self.db, omega_e)
        return a, b

    def excitation(self, omega_e, omega=None, cos_heading=-1.0):
        """Xh = conj(X3(omega, beta)), N/m; ``omega`` defaults to ``omega_e`` (zero speed).
        Numeric only (complex)."""
        from .hydro_database import excitation_forces  # noqa: PLC0415
        w = omega_e if omega is None else omega
        x3, _, _ = excitation_forces(self.db, w, cos_heading)
        return np.conj(x3) if np.ndim(x3) else complex(np.conj(x3))

    def heave_acceleration(self, z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e=None,
                           omega=None, cos_heading=-1.0):
        """z'' = (Im(Xh A0 e^{i theta}) - B33 z' - c z) / (m + A33), m/s^2. The excitation is
        written with zeta = A0 sin theta and zeta' = w_e A0 cos theta as Re(X3) zeta -
        Im(X3) zeta' / w_e, so ``omega_e`` (and ``omega``, ``cos_heading``) must be given."""
        if omega_e is None:
            raise ValueError("BEM hydrodynamics need omega_e")
        force = self._wave_force(0, zeta, zeta_dot, omega_e, omega, cos_heading)
        a, b = self.radiation(omega_e)
        return (force - b * z_dot - self.stiffness * z) / (self.mass + a)

    def _wave_force(self, which: int, zeta, zeta_dot, omega_e, omega, cos_heading):
        """Re(X) zeta - Im(X) zeta'/w_e for X = X3 (0), plate (1) or bottom (2) excitation."""
        from .hydro_database import excitation_forces  # noqa: PLC0415
        w = omega_e if omega is None else omega
        forces = excitation_forces(self.db, w, cos_heading)
        x = forces[which]
        if isinstance(x, tuple):
            re_x, im_x = x
        else:
            re_x, im_x = x.real, x.imag
        return re_x * zeta - im_x * zeta_dot / omega_e

    def plate_pressure(self, z, z_dot, z_ddot, zeta, zeta_dot, omega_e, omega=None,
                       cos_heading=-1.0, plate_length: float = 5.0, plate_beam: float = 2.0,
                       water: Water = Water()):
        """Re(P) zeta - Im(P) zeta'/w_e - rho g A1 z - A_p(w_e) z'' - B_p(w_e) z', N (P the
        plate's incident + diffracted force per unit amplitude, A_p, B_p its radiated force
        per unit heave, all from the database, whose plate must be the tank's)."""
        from .hydro_database import radiation_coefficients  # noqa: PLC0415
        db = self.db
        if abs(plate_length * plate_beam - db.plate_area) > 1e-6 * db.plate_area:
            raise InputError("tank plate area", f"the database's plate ({db.plate_area:g} "
                             "m^2) with BEM plate pressure", plate_length * plate_beam)
        _, _, a_p, b_p, _, _ = radiation_coefficients(db, omega_e)
        return (self._wave_force(1, zeta, zeta_dot, omega_e, omega, cos_heading)
                - db.plate_stiffness * z - a_p * z_ddot - b_p * z_dot)

    def resolved_omega_max(self) -> float:
        """The database's :func:`~models.hydro_database.resolved_omega_max`, rad/s."""
        from .hydro_database import resolved_omega_max as database_limit  # noqa: PLC0415
        return database_limit(self.db)

    def hydrodynamics_record(self) -> dict[str, str]:
        """``bem``, ``plate_force``, the database's name or path and its hash."""
        return {"hydrodynamics": self.kind, "plate_force": self.plate_force,
                "hull": self.database, "hull_database_sha256": self.database_sha256}

    @classmethod
    def from_record(cls, record: dict, water: Water) -> "BemHull":
        """The BEM hull of a record: every field given, the database (by name or path) the
        one whose hash the record holds, and the record's figures the database's (to
        :data:`HULL_RTOL`)."""
        from wave_actuator_ocp.jsonio import require_object, require_text  # noqa: PLC0415
        require_object("hull", record, BEM_HULL_KEYS)
        name = require_text("hull.database", record["database"])
        sha = record["database_sha256"]
        if not isinstance(sha, str) or not _SHA256.fullmatch(sha):
            raise InputError("hull.database_sha256", "the SHA-256 (64 hex digits) of the "
                             "hull's database", sha)
        pf = require_text("hull.plate_force", record["plate_force"], PLATE_FORCES)
        # types and ranges as for any hull, then the figures against the database
        from_mapping(Hull, {k: record[k] for k in (*HULL_NUMBERS, "plate_force")}, "hull")
        hull = bem_hull(name, water, expected_sha256=sha, plate_force=pf)
        for k, unit in HULL_NUMBERS.items():
            want, got = float(getattr(hull, k)), float(record[k])
            if not abs(got - want) <= HULL_RTOL * abs(want):
                why = ("0 (a BEM hull's radiation comes from its database)" if want == 0.0
                       else f"{want:.10g} {unit}, the {k} of the database {name!r} it names")
                raise InputError(f"hull.{k}", why, got)
        return hull

    @classmethod
    def from_hydrodynamics(cls, hull: str, sha256: str, plate_force: str,
                           water: Water) -> "BemHull":
        """The database ``hull`` (name or path) whose hash is ``sha256``."""
        if not _SHA256.fullmatch(sha256):
            raise InputError("hull_database_sha256", "the SHA-256 (64 hex digits) of the "
                             "hull's database", sha256)
        return bem_hull(hull, water, expected_sha256=sha256, plate_force=plate_force)

    @classmethod
    def from_choice(cls, plate_force: str, hull: str, base: Hull, water: Water) -> "BemHull":
        """The database of ``hull`` (a shipped name or a ``.nc`` file)."""
        return bem_hull(hull, water, plate_force=plate_force)


#: Fields of a BEM hull record (:class:`BemHull`), every one required.
BEM_HULL_KEYS = tuple(f.name for f in fields(BemHull))
#: The figures of a hull record, with their units.
HULL_NUMBERS = {"mass": "kg", "added_mass": "kg", "damping": "N s/m", "stiffness": "N/m",
                "length": "m", "beam": "m", "draft": "m"}
#: Allowed relative mismatch of a BEM hull record's figures and its database's (both are
#: written at full precision: a round trip is exact).
HULL_RTOL = 1e-9
_SHA256 = re.compile(r"^[0-9a-f]{64}$")

register_hull("paper", Hull)
register_hull("bem", BemHull)


#: The default boat's hull: the default hull and the tank's shell under it, one rigid body
#: (docs/model.md section 4c); ``default`` is the bare hull, the tank's reaction left out.
DEFAULT_HULL = "default_tank"


def bem_hull(database: str = DEFAULT_HULL, water: Water = Water(),
             expected_sha256: str | None = None, plate_force: str = "pressure") -> BemHull:
    """The :class:`BemHull` of a shipped hull name or database file.

    Raises :class:`InputError` when ``expected_sha256`` is given and differs.
    """
    from .hydro_database import load_database  # noqa: PLC0415
    db = load_database(database)
    if expected_sha256 and expected_sha256 != db.sha256:
        raise InputError("hull.database_sha256", f"the hash of {database} ({db.sha256})",
                         expected_sha256)
    rho, g = float(db.attrs.get("rho", water.density)), float(db.attrs.get("g", water.gravity))
    if abs(rho - water.density) > 1e-9 or abs(g - water.gravity) > 1e-9:
        raise InputError("hull", f"a database computed for rho = {water.density}, "
                         f"g = {water.gravity}", f"{database} (rho {rho}, g {g})")
    name = database if isinstance(database, str) else str(database)  # a pathlib.Path too
    return BemHull(mass=db.mass, added_mass=0.0, damping=0.0, stiffness=db.stiffness,
                   length=float(db.attrs["hull_length_m"]),
                   beam=float(db.attrs["hull_beam_m"]), draft=db.draft,
                   plate_force=plate_force, database=name, database_sha256=db.sha256)


def hull_for(hydrodynamics: str = "bem", plate_force: str = "pressure",
             hull: str = DEFAULT_HULL, base: Hull = Hull(), water: Water = Water()) -> Hull:
    """The hull object of a hydrodynamics choice: the registered kind ``hydrodynamics``'s
    ``from_choice``.

    ``paper``: ``base`` (the paper's constants) with ``plate_force``; ``bem``: the database of
    ``hull`` (a shipped name or a ``.nc`` file) with ``plate_force``.
    """
    check_plate_force(plate_force)
    return hull_class(hydrodynamics).from_choice(plate_force, hull, base, water)


def hull_from_record(record: object, water: Water = Water()) -> Hull:
    """The hull of schedule.json's ``hull`` record (:meth:`HullModel.record`), validated by
    the class its ``kind`` names. A record without ``kind`` (written before there was one)
    is ``bem`` when it holds ``database`` or ``database_sha256``, else ``paper``."""
    if not isinstance(record, dict):
        raise InputError("hull", "a JSON object (the hull record)", record)
    if "kind" in record:
        kind = record["kind"]
    else:
        kind = "bem" if ("database" in record or "database_sha256" in record) else "paper"
    cls = hull_class(kind, "hull.kind")
    return cls.from_record({k: v for k, v in record.items() if k != "kind"}, water)


def hull_from_hydrodynamics(record: object, where: str = "hydrodynamics",
                            water: Water = Water()) -> Hull:
    """The hull a result's hydrodynamics record (:func:`hydrodynamics_record`) names, read
    by the class its ``hydrodynamics`` names; fields are named inside ``where``."""
    from wave_actuator_ocp.jsonio import key_of, require_object, require_text  # noqa: PLC0415
    rec = require_object(where, record, HYDRODYNAMICS_KEYS)
    kind = require_text(key_of(where, "hydrodynamics"), rec["hydrodynamics"], hull_kinds())
    pf = require_text(key_of(where, "plate_force"), rec["plate_force"], PLATE_FORCES)
    name = require_text(key_of(where, "hull"), rec["hull"])
    sha = require_text(key_of(where, "hull_database_sha256"), rec["hull_database_sha256"])
    try:
        return hull_class(kind).from_hydrodynamics(name, sha, pf, water)
    except InputError as exc:
        if exc.field.startswith(where):
            raise
        key = exc.field.split(".")[-1]
        key = {"database_sha256": "hull_database_sha256"}.get(key, key)
        raise InputError(key_of(where, key), exc.allowed, exc.value) from None


def hydrodynamics_name(hull: Hull) -> str:
    """The hull model's kind (``bem``, ``paper``, or a registered one)."""
    return hull.kind


def hydrodynamics_record(hull: Hull) -> dict[str, str]:
    """What a result file records about the hydrodynamics: ``hydrodynamics``, ``plate_force``,
    ``hull`` (database name or path; ``paper`` for the paper's constants) and
    ``hull_database_sha256`` (empty for the paper's constants)."""
    return hull.hydrodynamics_record()


def hull_label(hull: Hull) -> str:
    """The hull's name in a message: its database's name or path (the kind without one)."""
    return hull.hydrodynamics_record()["hull"]


def check_plate_force(value: str) -> str:
    """Validated plate-force model name."""
    if value not in PLATE_FORCES:
        raise InputError("plate_force", f"one of {', '.join(PLATE_FORCES)}", value)
    return value


# -- the frequencies a hull's hydrodynamics resolve ------------------------------------------
# A BEM database is computed on panels of a finite size; above the frequency whose wavelength
# spans eight of its largest panels (``resolved_omega_max``, models/bem_solver.py) its figures
# are not resolved (the shipped databases' Haskind residual grows from a few % to 30-120 %
# there), and above its last grid frequency the interpolants only hold the end value. Every
# path where a sea state meets a hull (the periodic OCP, the simulators) asks these functions
# first; the paper's constant coefficients have no such limit.

def resolved_omega_max(hull: Hull) -> float:
    """Largest wave or encounter frequency at which ``hull``'s hydrodynamics are resolved,
    rad/s (``inf`` for the paper's constants): :meth:`HullModel.resolved_omega_max`, None
    read as no limit."""
    w_max = hull.resolved_omega_max()
    return math.inf if w_max is None else float(w_max)


def resolved_speed_max(hull: Hull, sea) -> float:
    """Largest speed U (m/s) at which every component of ``sea`` is met at a resolved
    frequency: omega_i and omega_e,i(U) = omega_i - k_i U cos(beta_i) all <=
    :func:`resolved_omega_max`.

    ``inf`` when no component's encounter frequency rises with U (beam and following seas,
    or the paper's constants); ``-inf`` when a component's own frequency is already above the
    limit (nothing is resolved at any speed).
    """
    w_max = resolved_omega_max(hull)
    if not math.isfinite(w_max):
        return math.inf
    c = sea.components
    if float(np.max(c.omega)) > w_max:
        return -math.inf
    rate = -c.wavenumber * c.cos_direction  # d omega_e / dU, rad/s per m/s
    rising = rate > 1e-12
    if not np.any(rising):
        return math.inf
    return float(np.min((w_max - c.omega[rising]) / rate[rising]))


def check_resolved(hull: Hull, sea, speeds, field: str = "sea") -> None:
    """Raise :class:`InputError` (one line naming ``field``, the limit and the value) unless
    every component of ``sea`` is met at a frequency ``hull`` resolves at each speed in
    ``speeds`` (m/s): its own frequency omega (the excitation's) and its encounter frequency
    omega_e (the radiation's) <= :func:`resolved_omega_max`.

    An irregular sea whose short components are met above the limit can be cut there
    (:func:`cut_to_resolved`, which reports the energy fraction it removes).
    """
    w_max = resolved_omega_max(hull)
    if not math.isfinite(w_max):
        return
    c = sea.components
    where = (f"the hull database '{hull_label(hull)}' resolves "
             f"(omega, omega_e <= {w_max:.4g} rad/s)")
    irregular = c.size > 1
    hint = "; or cut the spectrum there" if irregular else ""
    w = float(np.max(c.omega))
    if w > w_max:
        raise InputError(field, f"a sea whose frequencies {where}{hint}",
                         f"omega = {w:.4g} rad/s")
    u_max = resolved_speed_max(hull, sea)
    for u in speeds:
        u = float(u)
        if u > u_max:
            we = float(np.max(c.omega - c.wavenumber * u * c.cos_direction))
            raise InputError(field, f"met at encounter frequencies {where}: speeds up to "
                             f"{max(u_max, 0.0):.4g} m/s{hint}",
                             f"omega_e = {we:.4g} rad/s at U = {u:g} m/s")


def cut_to_resolved(hull: Hull, sea, speed: float):
    """``sea`` without the components ``hull`` does not resolve at ``speed`` (m/s), and the
    fraction of the sea's variance (its energy) they carried, -.

    The kept components are the sea's own (amplitudes, frequencies, phases, directions: the
    same realisation, not rescaled), as an :class:`~models.waves.IrregularWave` whose
    ``description`` records the cut (``resolved_omega_max_rad_s``, ``energy_fraction_cut``,
    ``cut_at_speed_m_s``; a sea cut before keeps its fraction of the sea it came from in
    ``energy_fraction_cut``). A sea with nothing to cut comes back unchanged with 0. A
    spectrum is cut by :func:`resolve_irregular` (which keeps it a spectrum).
    """
    from .waves import IrregularWave  # noqa: PLC0415
    w_max = resolved_omega_max(hull)
    c = sea.components
    we = c.omega - c.wavenumber * float(speed) * c.cos_direction
    keep = (c.omega <= w_max) & (we <= w_max)
    if np.all(keep):
        return sea, 0.0
    if not np.any(keep):
        raise InputError("sea", f"a sea with components the hull database "
                         f"'{hull_label(hull)}' resolves (omega, omega_e <= {w_max:.4g} rad/s)",
                         f"omega_e >= {float(np.min(we)):.4g} rad/s at U = {speed:g} m/s")
    var = c.amplitude_m**2
    fraction = float(var[~keep].sum() / var.sum())
    desc = dict(sea.as_dict()) if hasattr(sea, "as_dict") else {}
    before = float(desc.get("energy_fraction_cut", 0.0))  # a sea cut before: of its origin
    desc.update(resolved_omega_max_rad_s=w_max,
                energy_fraction_cut=(1.0 - (1.0 - before) * (1.0 - fraction) if before
                                     else fraction),
                cut_at_speed_m_s=float(speed),
                components_cut=int(desc.get("components_cut", 0)) + int((~keep).sum()))
    heading = c.direction_deg[keep]
    cut = IrregularWave(c.amplitude_m[keep], c.frequency_hz[keep], c.phase_rad[keep],
                        float(heading[0]) if np.all(heading == heading[0]) else heading,
                        c.gravity, description=desc)
    return cut, fraction


#: Default of ``max_unresolved_energy``: the fraction of a sea's m0 that may lie outside the
#: range the hull resolves, and is then cut (:func:`resolve_irregular`).
DEFAULT_MAX_UNRESOLVED_ENERGY = 0.02
#: Name of the option where it is given (the command line's --max-unresolved-energy).
UNRESOLVED_OPTION = "max_unresolved_energy"


def check_max_unresolved_energy(value: object, field: str = UNRESOLVED_OPTION) -> float:
    """``max_unresolved_energy``: a fraction of the sea's m0 in [0, 1), -."""
    x = require_range(field, value, 0.0, 1.0)
    if not x < 1.0:
        raise InputError(field, "in [0, 1) (a fraction of the sea's energy m0)", value)
    return x


@dataclass(frozen=True)
class ResolvedCut:
    """What :func:`resolve_irregular` did to a sea: the components dropped at ``speed_m_s``
    because ``hull`` does not resolve them, and the fraction of the sea's m0 they carried."""

    omega_max_rad_s: float  #: the hull's :func:`resolved_omega_max`, rad/s
    speed_m_s: float  #: the speed the cut was made at, m/s
    energy_fraction_cut: float  #: of the sea's (the spectrum's) m0, -
    components_cut: int
    max_unresolved_energy: float  #: the option's value, -
    hull: str  #: the database's name or path

    def as_dict(self) -> dict:
        """Plain JSON: ``omega_max_rad_s``, ``cut_at_speed_m_s``, ``energy_fraction_cut``,
        ``components_cut``, ``max_unresolved_energy``."""
        return {"omega_max_rad_s": self.omega_max_rad_s, "cut_at_speed_m_s": self.speed_m_s,
                "energy_fraction_cut": self.energy_fraction_cut,
                "components_cut": self.components_cut,
                "max_unresolved_energy": self.max_unresolved_energy}

    def note(self) -> str:
        """One line for the command line (``note: ...``)."""
        return (f"note: cut {100 * self.energy_fraction_cut:.3g} % of the sea's energy (m0), "
                f"{self.components_cut} components met above {self.omega_max_rad_s:.4g} rad/s "
                f"at {self.speed_m_s:g} m/s, which the hull database '{self.hull}' does not "
                f"resolve (--max-unresolved-energy {self.max_unresolved_energy:g} allows up to "
                f"{100 * self.max_unresolved_energy:g} %)")


def resolve_irregular(hull: Hull, sea, speed: float,
                      max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY,
                      field: str = "sea"):
    """``sea`` as ``hull`` meets it at ``speed`` (m/s), and the :class:`ResolvedCut` made
    (None for a hull without a limit: the paper's constants, whose ``sea`` comes back as is).

    The components met above :func:`resolved_omega_max` (their own omega or their encounter
    frequency at ``speed``) are cut when they carry at most ``max_unresolved_energy`` of the
    sea's m0 -- the same realisation otherwise, not rescaled; a spectrum
    (:class:`~models.spectra.SpectralSea`) stays one (:meth:`~models.spectra.SpectralSea.
    cut_to`, the fraction of the spectrum's m0) -- and the sea is refused
    (:class:`InputError` naming ``field``, one line) when they carry more. A regular wave
    (one component) is refused by :func:`check_resolved` when it is not resolved.
    """
    from .waves import check_speed  # noqa: PLC0415
    limit = check_max_unresolved_energy(max_unresolved_energy)
    speed = check_speed("speed", speed)
    w_max = resolved_omega_max(hull)
    if not math.isfinite(w_max):
        return sea, None
    if sea.components.size == 1:
        check_resolved(hull, sea, [speed], field)
        return sea, ResolvedCut(w_max, speed, 0.0, 0, limit, hull_label(hull))
    if hasattr(sea, "cut_to"):  # a spectrum: cut its discretisation, keep it a spectrum
        cut = sea.cut_to(w_max, speed)
        fraction, dropped = cut.energy_fraction_cut, int(np.sum(~cut.kept))
        we = sea.components.encounter_frequency(speed)
    else:
        c = sea.components
        keep = c.resolved(w_max, speed)
        var = c.amplitude_m**2
        fraction = float(var[~keep].sum() / var.sum()) if np.any(~keep) else 0.0
        dropped, we = int(np.sum(~keep)), c.encounter_frequency(speed)
        cut = None
    if fraction > limit:
        raise InputError(field, f"a sea with at most {limit:g} ({100 * limit:g} %) of its "
                         f"energy m0 met above the frequencies the hull database "
                         f"'{hull_label(hull)}' resolves (omega, omega_e <= {w_max:.4g} "
                         f"rad/s) at U = {speed:g} m/s; raise --max-unresolved-energy "
                         f"({UNRESOLVED_OPTION}) to cut more",
                         f"{100 * fraction:.3g} % of m0 outside, omega_e up to "
                         f"{float(np.max(we)):.4g} rad/s")
    if cut is None:  # a sea cut before keeps its fraction of the sea it came from
        cut = cut_to_resolved(hull, sea, speed)[0]
        fraction = float(cut.as_dict().get("energy_fraction_cut", fraction))
    return cut, ResolvedCut(w_max, speed, fraction, dropped, limit, hull_label(hull))


def resolved_range_report(hull: Hull, sea, cut: "ResolvedCut | None",
                          mean_speed: float) -> dict:
    """What a run's summary says about the range ``hull`` resolves, after a run in ``sea``
    (the sea as met, after ``cut``) at the mean speed ``mean_speed`` (m/s): ``{}`` for a hull
    without a limit, else ``energy_fraction_cut``, ``resolved_speed_max_m_s`` (the speed up
    to which every kept component is met resolved), ``left_resolved_range`` (the mean speed
    above it) and ``resolved_range`` (the cut, and ``energy_fraction_unresolved_at_mean_speed``:
    the fraction of the kept components' m0 met unresolved at the mean speed)."""
    if cut is None:
        return {}
    u_res = resolved_speed_max(hull, sea)
    c = sea.components
    var = c.amplitude_m**2
    out_at_mean = ~c.resolved(cut.omega_max_rad_s, max(float(mean_speed), 0.0))
    frac_mean = float(var[out_at_mean].sum() / var.sum()) if var.sum() > 0 else 0.0
    left = bool(math.isfinite(mean_speed) and mean_speed > u_res)
    return {"energy_fraction_cut": cut.energy_fraction_cut,
            "resolved_speed_max_m_s": u_res, "left_resolved_range": left,
            "resolved_range": {**cut.as_dict(),
                               "energy_fraction_unresolved_at_mean_speed": frac_mean}}


def radiation(hull: Hull, omega_e):
    """(A33 (kg), B33 (N s/m)) at the encounter frequency (paper: the constants a, b):
    :meth:`HullModel.radiation`."""
    return hull.radiation(omega_e)


def excitation(hull: Hull, omega_e, omega=None, cos_heading=-1.0):
    """Heave wave force per unit amplitude in the model's convention, N/m
    (:meth:`HullModel.excitation`).

    F(t) = Im(Xh A0 e^{i theta}). Paper: Xh = c - a w_e^2 + i b w_e (Eq. 12's right side);
    BEM: Xh = conj(X3(omega, beta)). ``omega`` defaults to ``omega_e`` (zero speed).
    Numeric only (complex).
    """
    return hull.excitation(omega_e, omega, cos_heading)


def heave_acceleration(hull: Hull, z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e=None,
                       omega=None, cos_heading=-1.0):
    """z'' of the heave equation, m/s^2 (floats or CasADi expressions):
    :meth:`HullModel.heave_acceleration`.

    Paper: Eq. 12. BEM: the excitation Im(Xh A0 e^{i theta}) is written with zeta = A0 sin
    theta and zeta' = w_e A0 cos theta as Re(X3) zeta - Im(X3) zeta' / w_e, so ``omega_e`` (and
    ``omega``, ``cos_heading`` for the excitation) must be given.
    """
    return hull.heave_acceleration(z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e, omega,
                                   cos_heading)


def heave_transfer(hull: Hull, omega_e: float, omega: float | None = None,
                   cos_heading: float = -1.0) -> complex:
    """Complex heave RAO H (-): z = Im(H A0 e^{i theta}) in steady state.

    Floats, or numpy arrays (one value per component, e.g. of an irregular sea).

    Paper: H = (c - a w^2 + i b w) / (c - (m+a) w^2 + i b w), w = w_e.
    BEM: H = conj(X3(omega, beta)) / (c - (m + A33) w_e^2 + i B33 w_e).
    """
    m, c, w = hull.mass, hull.stiffness, omega_e
    a, b = radiation(hull, w)
    return excitation(hull, w, omega, cos_heading) / (c - (m + a) * w**2 + 1j * b * w)


def heave_phasor(hull: Hull, amplitude: float, omega_e: float, omega: float | None = None,
                 cos_heading: float = -1.0) -> complex:
    """Complex heave amplitude H A0 (m): z = Im(H A0 e^{i theta}) in steady state."""
    return heave_transfer(hull, omega_e, omega, cos_heading) * amplitude


def steady_heave(hull: Hull, amplitude: float, omega_e: float, theta,
                 omega: float | None = None, cos_heading: float = -1.0):
    """(z, z', z'') of the harmonic steady state z = Im(H A0 e^{i theta}); m, m/s, m/s^2."""
    h = heave_phasor(hull, amplitude, omega_e, omega, cos_heading)
    e = np.exp(1j * np.asarray(theta, dtype=float))
    return (np.imag(h * e), np.imag(1j * omega_e * h * e), np.imag(-(omega_e**2) * h * e))


def plate_force(hull: Hull, mode: str | None, z, z_dot, z_ddot, zeta, zeta_dot, omega_e,
                omega=None, cos_heading=-1.0, plate_length: float = 5.0,
                plate_beam: float = 2.0, water: Water = Water()):
    """Wave-induced upward force on the tank plate, N (floats or CasADi expressions).

    ``mode`` None takes ``hull.plate_force``.

    ``hull``: F_w = m z'' (the whole hull's wave force), for every hull model. ``pressure``:
    :meth:`HullModel.plate_pressure` -- BEM: Re(P) zeta - Im(P) zeta'/w_e - rho g A1 z -
    A_p(w_e) z'' - B_p(w_e) z' (P the plate's incident + diffracted force per unit amplitude,
    A_p, B_p its radiated force per unit heave, all from the database); paper:
    rho g A1 (F zeta - z) with F = e^{-kd} sinc(k L_t cos(beta)/2) sinc(k B_t sin(beta)/2)
    (Froude-Krylov of the incident wave only: the paper's hull has no pressure field).
    """
    mode = hull.plate_force if mode is None else mode
    if mode == "hull":
        return hull.mass * z_ddot
    if mode != "pressure":
        raise InputError("plate_force", f"one of {', '.join(PLATE_FORCES)}", mode)
    return hull.plate_pressure(z, z_dot, z_ddot, zeta, zeta_dot, omega_e, omega, cos_heading,
                               plate_length, plate_beam, water)


def plate_transfer(hull: Hull, mode: str | None, omega_e: float, omega: float | None = None,
                   cos_heading: float = -1.0, plate_length: float = 5.0,
                   plate_beam: float = 2.0, water: Water = Water()) -> complex:
    """Complex plate force per unit wave amplitude (N/m): F = Im(G A0 e^{i theta})."""
    h = heave_transfer(hull, omega_e, omega, cos_heading)
    we = omega_e
    # evaluate the linear plate_force on the phasors (zeta = 1, zeta' = i w_e, z = h ...)
    return complex(plate_force(hull, mode, h, 1j * we * h, -(we**2) * h, 1.0, 1j * we, we,
                               omega, cos_heading, plate_length, plate_beam, water))
