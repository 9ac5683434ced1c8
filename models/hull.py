"""Heave of the hull in a regular wave and the force on the tank plate: the hydrodynamics seam.

Every function takes the boat's ``hull``, which is the hydrodynamics object:

* :class:`~models.parameters.Hull` -- the paper's constants (Eqs. 2, 8, 12):
  (m + a) z'' + b z' + c z = a zeta'' + b zeta' + c zeta.
* :class:`BemHull` -- a BEM database (``wave-ocp hydro``, Capytaine):
  (m + A33(w_e)) z'' + B33(w_e) z' + c z = Im(Xh A0 e^{i theta}),
  Xh = conj(X3(w, beta)) (Capytaine's e^{-i w t} turned into the model's wave
  zeta = Im(A0 e^{i theta}); docs/model.md). Radiation is taken at the encounter frequency
  w_e, the excitation at the wave's own frequency w (the wave's shape along the hull is set
  by its wavenumber k = w^2/g), beta = the heading phi (180 deg = head seas).

Steady state: z = Im(H A0 e^{i theta}) with :func:`heave_transfer` H. The hull is driven by
the wave only: the tank's plate is massless and inside the hull, so the heave equation has no
tank term (the coupling is one-way, hull to tank).

The plate force (what drives the tank; :func:`plate_force`) is either ``hull`` -- the whole
hull's wave force F_w = m z'' -- or ``pressure`` -- the pressure integrated over the plate:
incident + diffracted + radiated pressure plus the hydrostatic change of its submergence,
-rho g A1 z (the static pressure at rest balances the tank's static pressure).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from .errors import InputError
from .parameters import PLATE_FORCES, Hull, Water
#: Valid hydrodynamics.
HYDRODYNAMICS = ("bem", "paper")


@dataclass(frozen=True)
class BemHull(Hull):
    """A hull whose heave hydrodynamics come from a BEM database.

    ``mass``, ``stiffness`` and the dimensions are the database's (floating equilibrium);
    ``added_mass`` / ``damping`` are 0 and unused (A33, B33 come from the database).

    Attributes
    ----------
    database : str
        Shipped hull name (``default``, ``box``) or path of a ``.nc`` database.
    database_sha256 : str
        Hash of the database file (checked when a schedule is read back).
    """

    plate_force: str = "pressure"
    database: str = "default"
    database_sha256: str = ""

    @property
    def db(self):
        """The :class:`~models.hydro_database.HydroDatabase`."""
        from .hydro_database import load_database  # noqa: PLC0415
        return load_database(self.database)


def bem_hull(database: str = "default", water: Water = Water(),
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
             hull: str = "default", base: Hull = Hull(), water: Water = Water()) -> Hull:
    """The hull object of a hydrodynamics choice.

    ``paper``: ``base`` (the paper's constants) with ``plate_force``; ``bem``: the database of
    ``hull`` (a shipped name or a ``.nc`` file) with ``plate_force``.
    """
    check_plate_force(plate_force)
    if hydrodynamics == "paper":
        base = Hull() if isinstance(base, BemHull) else base
        return replace(base, plate_force=plate_force)
    if hydrodynamics == "bem":
        return bem_hull(hull, water, plate_force=plate_force)
    raise InputError("hydrodynamics", f"one of {', '.join(HYDRODYNAMICS)}", hydrodynamics)


def hydrodynamics_name(hull: Hull) -> str:
    """``bem`` or ``paper``."""
    return "bem" if isinstance(hull, BemHull) else "paper"


def hydrodynamics_record(hull: Hull) -> dict[str, str]:
    """What a result file records about the hydrodynamics: ``hydrodynamics``, ``plate_force``,
    ``hull`` (database name or path; ``paper`` for the paper's constants) and
    ``hull_database_sha256`` (empty for the paper's constants)."""
    bem = isinstance(hull, BemHull)
    return {"hydrodynamics": hydrodynamics_name(hull), "plate_force": hull.plate_force,
            "hull": hull.database if bem else "paper",
            "hull_database_sha256": hull.database_sha256 if bem else ""}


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
    rad/s (``inf`` for the paper's constants)."""
    if not isinstance(hull, BemHull):
        return math.inf
    from .hydro_database import resolved_omega_max as database_limit  # noqa: PLC0415
    return database_limit(hull.db)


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
    where = f"the hull database '{hull.database}' resolves (omega, omega_e <= {w_max:.4g} rad/s)"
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
    ``cut_at_speed_m_s``). A sea with nothing to cut comes back unchanged with 0.
    """
    from .waves import IrregularWave  # noqa: PLC0415
    w_max = resolved_omega_max(hull)
    c = sea.components
    we = c.omega - c.wavenumber * float(speed) * c.cos_direction
    keep = (c.omega <= w_max) & (we <= w_max)
    if np.all(keep):
        return sea, 0.0
    if not np.any(keep):
        raise InputError("sea", f"a sea with components the hull database '{hull.database}' "
                         f"resolves (omega, omega_e <= {w_max:.4g} rad/s)",
                         f"omega_e >= {float(np.min(we)):.4g} rad/s at U = {speed:g} m/s")
    var = c.amplitude_m**2
    fraction = float(var[~keep].sum() / var.sum())
    desc = dict(sea.as_dict()) if hasattr(sea, "as_dict") else {}
    desc.update(resolved_omega_max_rad_s=w_max, energy_fraction_cut=fraction,
                cut_at_speed_m_s=float(speed), components_cut=int((~keep).sum()))
    heading = c.direction_deg[keep]
    cut = IrregularWave(c.amplitude_m[keep], c.frequency_hz[keep], c.phase_rad[keep],
                        float(heading[0]) if np.all(heading == heading[0]) else heading,
                        c.gravity, description=desc)
    return cut, fraction


def _is_symbolic(*values) -> bool:
    return any(isinstance(v, (ca.SX, ca.MX)) for v in values)


def radiation(hull: Hull, omega_e):
    """(A33 (kg), B33 (N s/m)) at the encounter frequency (paper: the constants a, b)."""
    if not isinstance(hull, BemHull):
        return hull.added_mass, hull.damping
    from .hydro_database import radiation_coefficients  # noqa: PLC0415
    a, b, *_ = radiation_coefficients(hull.db, omega_e)
    return a, b


def excitation(hull: Hull, omega_e, omega=None, cos_heading=-1.0):
    """Heave wave force per unit amplitude in the model's convention, N/m.

    F(t) = Im(Xh A0 e^{i theta}). Paper: Xh = c - a w_e^2 + i b w_e (Eq. 12's right side);
    BEM: Xh = conj(X3(omega, beta)). ``omega`` defaults to ``omega_e`` (zero speed).
    Numeric only (complex).
    """
    if not isinstance(hull, BemHull):
        a, b, c = hull.added_mass, hull.damping, hull.stiffness
        return c - a * omega_e**2 + 1j * b * omega_e
    from .hydro_database import excitation_forces  # noqa: PLC0415
    w = omega_e if omega is None else omega
    x3, _, _ = excitation_forces(hull.db, w, cos_heading)
    return np.conj(x3) if np.ndim(x3) else complex(np.conj(x3))


def heave_acceleration(hull: Hull, z, z_dot, zeta, zeta_dot, zeta_ddot, omega_e=None,
                       omega=None, cos_heading=-1.0):
    """z'' of the heave equation, m/s^2 (floats or CasADi expressions).

    Paper: Eq. 12. BEM: the excitation Im(Xh A0 e^{i theta}) is written with zeta = A0 sin
    theta and zeta' = w_e A0 cos theta as Re(X3) zeta - Im(X3) zeta' / w_e, so ``omega_e`` (and
    ``omega``, ``cos_heading`` for the excitation) must be given.
    """
    if not isinstance(hull, BemHull):
        return (hull.added_mass * zeta_ddot + hull.damping * (zeta_dot - z_dot)
                + hull.stiffness * (zeta - z)) / (hull.mass + hull.added_mass)
    if omega_e is None:
        raise ValueError("BEM hydrodynamics need omega_e")
    force = _wave_force(hull, 0, zeta, zeta_dot, omega_e, omega, cos_heading)
    a, b = radiation(hull, omega_e)
    return (force - b * z_dot - hull.stiffness * z) / (hull.mass + a)


def _wave_force(hull: BemHull, which: int, zeta, zeta_dot, omega_e, omega, cos_heading):
    """Re(X) zeta - Im(X) zeta'/w_e for X = X3 (0), plate (1) or bottom (2) excitation."""
    from .hydro_database import excitation_forces  # noqa: PLC0415
    w = omega_e if omega is None else omega
    forces = excitation_forces(hull.db, w, cos_heading)
    x = forces[which]
    if isinstance(x, tuple):
        re, im = x
    else:
        re, im = x.real, x.imag
    return re * zeta - im * zeta_dot / omega_e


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


def _plate_fk_factor(hull: Hull, omega, cos_heading, plate_length, plate_beam, gravity):
    """e^{-k d} sinc(k L_t cos(beta)/2) sinc(k B_t sin(beta)/2): the incident wave's dynamic
    pressure averaged over a flat plate at the draft (paper hydrodynamics), -."""
    k = omega**2 / gravity
    sin_h = ca.sqrt(ca.fmax(1.0 - cos_heading**2, 0.0)) if _is_symbolic(cos_heading) \
        else math.sqrt(max(1.0 - float(cos_heading)**2, 0.0))

    def sinc(x):
        if _is_symbolic(x, omega):
            return ca.if_else(ca.fabs(x) < 1e-8, 1.0 - x * x / 6.0, ca.sin(x) / x)
        return float(np.sinc(float(x) / math.pi))

    exp = ca.exp if _is_symbolic(omega) else math.exp
    return (exp(-k * hull.draft) * sinc(0.5 * k * plate_length * cos_heading)
            * sinc(0.5 * k * plate_beam * sin_h))


def plate_force(hull: Hull, mode: str | None, z, z_dot, z_ddot, zeta, zeta_dot, omega_e,
                omega=None, cos_heading=-1.0, plate_length: float = 5.0,
                plate_beam: float = 2.0, water: Water = Water()):
    """Wave-induced upward force on the tank plate, N (floats or CasADi expressions).

    ``mode`` None takes ``hull.plate_force``.

    ``hull``: F_w = m z'' (the whole hull's wave force). ``pressure``:
    BEM -- Re(P) zeta - Im(P) zeta'/w_e - rho g A1 z - A_p(w_e) z'' - B_p(w_e) z'
    (P the plate's incident + diffracted force per unit amplitude, A_p, B_p its radiated
    force per unit heave, all from the database); paper -- rho g A1 (F zeta - z) with
    F = e^{-kd} sinc(k L_t cos(beta)/2) sinc(k B_t sin(beta)/2) (Froude-Krylov of the
    incident wave only: the paper's hull has no pressure field).
    """
    mode = hull.plate_force if mode is None else mode
    if mode == "hull":
        return hull.mass * z_ddot
    if mode != "pressure":
        raise InputError("plate_force", f"one of {', '.join(PLATE_FORCES)}", mode)
    w = omega_e if omega is None else omega
    rho_g = water.density * water.gravity
    if not isinstance(hull, BemHull):
        area = plate_length * plate_beam
        fk = _plate_fk_factor(hull, w, cos_heading, plate_length, plate_beam, water.gravity)
        return rho_g * area * (fk * zeta - z)
    from .hydro_database import radiation_coefficients  # noqa: PLC0415
    db = hull.db
    if abs(plate_length * plate_beam - db.plate_area) > 1e-6 * db.plate_area:
        raise InputError("tank plate area", f"the database's plate ({db.plate_area:g} m^2) "
                         "with BEM plate pressure", plate_length * plate_beam)
    _, _, a_p, b_p, _, _ = radiation_coefficients(db, omega_e)
    return (_wave_force(hull, 1, zeta, zeta_dot, omega_e, omega, cos_heading)
            - db.plate_stiffness * z - a_p * z_ddot - b_p * z_dot)


def plate_transfer(hull: Hull, mode: str | None, omega_e: float, omega: float | None = None,
                   cos_heading: float = -1.0, plate_length: float = 5.0,
                   plate_beam: float = 2.0, water: Water = Water()) -> complex:
    """Complex plate force per unit wave amplitude (N/m): F = Im(G A0 e^{i theta})."""
    h = heave_transfer(hull, omega_e, omega, cos_heading)
    we = omega_e
    # evaluate the linear plate_force on the phasors (zeta = 1, zeta' = i w_e, z = h ...)
    return complex(plate_force(hull, mode, h, 1j * we * h, -(we**2) * h, 1.0, 1j * we, we,
                               omega, cos_heading, plate_length, plate_beam, water))
