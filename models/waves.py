"""Sea states at the boat: one interface, a regular wave and a sum of regular components.

Every sea state is a sum of long-crested deep-water components (:class:`WaveComponents`);
the elevation at the boat, whose travelled distance along its course is x (m), is

    zeta(t, x) = sum_i a_i sin(theta_i),   theta_i = omega_i t - k_i x cos(beta_i) + phi_i,

with omega_i = 2 pi f_i, k_i = omega_i^2 / g (deep water) and beta_i the heading (180 deg =
head seas, the component travels against the boat). With x' = U the encounter frequency of a
component is theta_i' = omega_i - k_i U cos(beta_i) (Eq. 11). A :class:`RegularWave` is the
one-component sea a = H / 2, phi = 0; an :class:`IrregularWave` holds any set of components
(a spectrum realisation, :mod:`models.spectra`).

The regular-wave model (the periodic OCP, the bound, the regular-wave simulators) works on
:func:`regular_wave` of a sea state, which exists for a one-component sea; everything else
takes the components. The CasADi expressions at the bottom take symbols or floats alike.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Sequence

import casadi as ca
import numpy as np

from .errors import InputError, require_finite, require_number, require_range

#: Breaking limit of deep-water regular waves, H / lambda (section 2.2).
BREAKING_STEEPNESS = 0.1412
#: g of the sea-state classes, m/s^2 (the paper's wavelengths follow from 9.81).
GRAVITY = 9.81

#: Accepted ranges of a regular sea state and a boat speed (every entry point checks these).
HEIGHT_RANGE = (1e-3, 30.0)  #: wave height H, m
FREQUENCY_RANGE = (0.01, 5.0)  #: wave frequency f, Hz (periods 0.2-100 s)
HEADING_RANGE = (-360.0, 360.0)  #: deg
SPEED_RANGE = (0.0, 30.0)  #: boat speed U, m/s (ahead; 0 = rest)
GRAVITY_RANGE = (1.0, 30.0)  #: m/s^2
#: Longest simulated time (record) an entry point accepts, s: the command line's --duration,
#: the Python API's duration_s, a study's duration_s and a result file read back.
MAX_DURATION_S = 36000.0


def check_speed(field: str, value: object) -> float:
    """A boat speed in :data:`SPEED_RANGE` (m/s)."""
    return require_range(field, value, *SPEED_RANGE, unit="m/s")


def deep_water_wavelength(frequency_hz: float, gravity: float = GRAVITY) -> float:
    """lambda = g / (2 pi f^2) = 2 pi / k with k = omega^2 / g, m."""
    return gravity / (2.0 * math.pi * frequency_hz**2)


@dataclass(frozen=True)
class WaveComponents:
    """The components of a sea state as arrays (one entry per component).

    ``amplitude_m`` a_i (m), ``frequency_hz`` f_i (Hz), ``phase_rad`` phi_i (rad),
    ``direction_deg`` beta_i (deg, 180 = head seas); elevation convention in the module text.
    """

    amplitude_m: np.ndarray
    frequency_hz: np.ndarray
    phase_rad: np.ndarray
    direction_deg: np.ndarray
    gravity: float = GRAVITY

    @property
    def size(self) -> int:
        """Number of components."""
        return int(self.amplitude_m.size)

    @property
    def omega(self) -> np.ndarray:
        """omega_i = 2 pi f_i, rad/s."""
        return 2.0 * np.pi * self.frequency_hz

    @property
    def wavenumber(self) -> np.ndarray:
        """Deep-water k_i = omega_i^2 / g, rad/m."""
        return self.omega**2 / self.gravity

    @property
    def cos_direction(self) -> np.ndarray:
        """cos(beta_i), -."""
        return np.cos(np.radians(self.direction_deg))

    def encounter_frequency(self, speed: float) -> np.ndarray:
        """omega_e,i = omega_i - k_i U cos(beta_i), rad/s (may be <= 0 for following seas)."""
        return self.omega - self.wavenumber * speed * self.cos_direction

    def resolved(self, omega_max: float, speed: float) -> np.ndarray:
        """True where component i is met at frequencies up to ``omega_max`` (rad/s) at the
        speed U = ``speed`` (m/s): its own omega_i (the excitation's) and its encounter
        frequency omega_e,i(U) (the radiation's) both <= ``omega_max``."""
        return (self.omega <= omega_max) & (self.encounter_frequency(speed) <= omega_max)

    def phases(self, t, x) -> np.ndarray:
        """theta_i(t, x) = omega_i t - k_i x cos(beta_i) + phi_i, rad; shape (n, len(t))."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        x = np.broadcast_to(np.asarray(x, dtype=float), t.shape)
        return (self.omega[:, None] * t[None, :]
                - (self.wavenumber * self.cos_direction)[:, None] * x[None, :]
                + self.phase_rad[:, None])

    def elevation(self, t, x=0.0) -> np.ndarray:
        """zeta(t, x) = sum_i a_i sin(theta_i), m, at times ``t`` (s), distances ``x`` (m)."""
        return self.amplitude_m @ np.sin(self.phases(t, x))


class Sea(ABC):
    """A sea state: what the simulators and the OCP accept.

    Implementations give their components (:attr:`components`), their JSON description
    (:meth:`as_dict`) and the gravity g they were built with.
    """

    gravity: float

    @property
    @abstractmethod
    def components(self) -> WaveComponents:
        """The sea's components (arrays)."""

    @abstractmethod
    def as_dict(self) -> dict:
        """Plain-JSON description, enough to rebuild the sea."""

    @property
    def n_components(self) -> int:
        """Number of components (1 for a regular wave)."""
        return self.components.size

    def elevation(self, t, x=0.0) -> np.ndarray:
        """zeta(t, x), m (convention in :mod:`models.waves`)."""
        return self.components.elevation(t, x)


@dataclass(frozen=True)
class RegularWave(Sea):
    """A regular deep-water wave: height H (m), frequency f (Hz), heading (deg, 180 = head seas).

    Validated on construction: H in [1e-3, 30] m, f in [0.01, 5] Hz, heading in
    [-360, 360] deg, H / lambda < 0.1412. ``phase_rad`` phi is the
    wave phase at t = 0, x = 0 (0: zeta = A0 sin(omega_e t) at the boat).
    """

    height_m: float  #: H, m (crest to trough)
    frequency_hz: float  #: f, Hz
    heading_deg: float = 180.0  #: phi, deg (180 = head seas)
    gravity: float = GRAVITY  #: g, m/s^2
    phase_rad: float = 0.0  #: wave phase at t = 0, rad

    def __post_init__(self) -> None:
        for name, attr, rng, unit in (("height", "height_m", HEIGHT_RANGE, "m"),
                                      ("frequency", "frequency_hz", FREQUENCY_RANGE, "Hz"),
                                      ("heading", "heading_deg", HEADING_RANGE, "deg"),
                                      ("gravity", "gravity", GRAVITY_RANGE, "m/s^2")):
            x = require_number(name, getattr(self, attr), *rng, unit=unit)
            object.__setattr__(self, attr, x)
        object.__setattr__(self, "phase_rad", require_finite("phase", self.phase_rad))
        steep = self.steepness
        if steep >= BREAKING_STEEPNESS:
            raise InputError(
                "height",
                f"such that H/lambda < {BREAKING_STEEPNESS} (breaking limit; here lambda = "
                f"{self.wavelength:.3f} m, so H < {BREAKING_STEEPNESS * self.wavelength:.3f} m)",
                self.height_m,
            )

    @property
    def height(self) -> float:
        """H, m (the same as :attr:`height_m`)."""
        return self.height_m

    @property
    def amplitude(self) -> float:
        """A0 = H / 2, m."""
        return 0.5 * self.height_m

    @property
    def omega(self) -> float:
        """Wave angular frequency omega = 2 pi f, rad/s."""
        return 2.0 * math.pi * self.frequency_hz

    @property
    def wavenumber(self) -> float:
        """Deep-water wavenumber k = omega^2 / g, rad/m."""
        return self.omega**2 / self.gravity

    @property
    def wavelength(self) -> float:
        """lambda = 2 pi / k, m."""
        return deep_water_wavelength(self.frequency_hz, self.gravity)

    @property
    def steepness(self) -> float:
        """H / lambda, -."""
        return self.height_m / self.wavelength

    @property
    def cos_heading(self) -> float:
        """cos(phi), -."""
        return math.cos(math.radians(self.heading_deg))

    @property
    def components(self) -> WaveComponents:
        """The one component a = H / 2, f, phi, heading."""
        return WaveComponents(np.array([self.amplitude]), np.array([self.frequency_hz]),
                              np.array([self.phase_rad]), np.array([self.heading_deg]),
                              self.gravity)

    def encounter_frequency(self, speed: float) -> float:
        """omega_e = omega - k U cos(phi), rad/s (Eq. 11); raises if omega_e <= 0."""
        speed = check_speed("speed", speed)
        we = self.omega - self.wavenumber * speed * self.cos_heading
        if not we > 0.0:
            raise InputError(
                "speed",
                f"such that the encounter frequency is > 0 (a following sea overtaken by the "
                f"boat; here omega_e = {we:.4g} rad/s at U = {speed:g} m/s)",
                speed,
            )
        return we

    def encounter_period(self, speed: float) -> float:
        """T_e = 2 pi / omega_e, s."""
        return 2.0 * math.pi / self.encounter_frequency(speed)

    def as_dict(self) -> dict:
        """JSON form: height_m, frequency_hz, heading_deg (and phase_rad when not 0)."""
        out = {"height_m": self.height_m, "frequency_hz": self.frequency_hz,
               "heading_deg": self.heading_deg}
        if self.phase_rad != 0.0:
            out["phase_rad"] = self.phase_rad
        return out


def _as_tuple(name: str, values: object, n: int | None = None) -> tuple[float, ...]:
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise InputError(name, "a sequence of finite numbers", values) from None
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise InputError(name, "a non-empty sequence of finite numbers", values)
    if n is not None and arr.size not in (1, n):
        raise InputError(name, f"one value or {n} values (one per component)", arr.size)
    if n is not None and arr.size == 1:
        arr = np.full(n, arr[0])
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class IrregularWave(Sea):
    """A sum of regular deep-water components (e.g. one realisation of a spectrum).

    Parameters
    ----------
    amplitudes_m : sequence of float
        a_i >= 0, m.
    frequencies_hz : sequence of float
        f_i > 0, Hz.
    phases_rad : sequence of float
        phi_i, rad.
    heading_deg : float or sequence of float
        beta_i, deg (180 = head seas); one value for a long-crested sea.
    gravity : float
        g, m/s^2.
    description : dict
        What produced the components (spectrum name, H_m0, T_p, seed, ...), kept in
        :meth:`as_dict`.
    """

    amplitudes_m: Sequence[float]
    frequencies_hz: Sequence[float]
    phases_rad: Sequence[float]
    heading_deg: float | Sequence[float] = 180.0
    gravity: float = GRAVITY
    description: dict = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        amp = _as_tuple("amplitudes_m", self.amplitudes_m)
        n = len(amp)
        freq = _as_tuple("frequencies_hz", self.frequencies_hz, n)
        if len(freq) != n or len(_as_tuple("phases_rad", self.phases_rad)) != n:
            raise InputError("components", "amplitudes, frequencies and phases of equal length",
                             n)
        phase = _as_tuple("phases_rad", self.phases_rad, n)
        head = _as_tuple("heading_deg", self.heading_deg, n)
        if min(amp) < 0.0:
            raise InputError("amplitudes_m", ">= 0", min(amp))
        bad = [f for f in freq if not FREQUENCY_RANGE[0] <= f <= FREQUENCY_RANGE[1]]
        if bad:
            raise InputError("frequencies_hz", f"in [{FREQUENCY_RANGE[0]:g}, "
                             f"{FREQUENCY_RANGE[1]:g}] Hz", bad[0])
        if max(amp) > HEIGHT_RANGE[1]:
            raise InputError("amplitudes_m", f"<= {HEIGHT_RANGE[1]:g} m", max(amp))
        if max(abs(h) for h in head) > 360.0:
            raise InputError("heading_deg", "in [-360, 360]", head)
        require_range("gravity", self.gravity, *GRAVITY_RANGE, unit="m/s^2")
        object.__setattr__(self, "amplitudes_m", amp)
        object.__setattr__(self, "frequencies_hz", freq)
        object.__setattr__(self, "phases_rad", phase)
        object.__setattr__(self, "heading_deg", head if len(set(head)) > 1 else head[0])

    @property
    def components(self) -> WaveComponents:
        n = len(self.amplitudes_m)
        head = np.broadcast_to(np.asarray(self.heading_deg, dtype=float), (n,)).copy()
        return WaveComponents(np.array(self.amplitudes_m), np.array(self.frequencies_hz),
                              np.array(self.phases_rad), head, self.gravity)

    def as_dict(self) -> dict:
        """The description plus the number of components (the components go to sea.csv)."""
        return {**self.description, "components": len(self.amplitudes_m)}


def regular_wave(sea: Sea) -> RegularWave:
    """The :class:`RegularWave` of a one-component sea (itself for a regular wave).

    Raises :class:`InputError` for a sea of several components: the regular-wave paths
    (periodic OCP, bound, phase-locked simulators) need one frequency.
    """
    if isinstance(sea, RegularWave):
        return sea
    if not isinstance(sea, Sea):
        raise InputError("sea", "a sea state (RegularWave, IrregularWave, ...)", type(sea).__name__)
    c = sea.components
    if c.size != 1:
        raise InputError("sea", "a regular wave (one component) for this computation; an "
                         "irregular sea goes to the irregular-sea simulator", c.size)
    return RegularWave(2.0 * float(c.amplitude_m[0]), float(c.frequency_hz[0]),
                       float(c.direction_deg[0]), c.gravity, float(c.phase_rad[0]))


def as_regular(sea: Sea) -> RegularWave | None:
    """The one dispatch between the two paths of every entry point that takes a sea.

    The :class:`RegularWave` of a one-component sea (the periodic OCP, the bound, the
    phase-locked simulators: :func:`regular_wave`), or None for a sea of several components,
    which goes to the irregular-sea simulator and the non-causal optimum (they need only
    :attr:`Sea.components`). A new sea-state type subclasses :class:`Sea` and is routed here
    (docs/architecture.md, "A new sea-state type").
    """
    if not isinstance(sea, Sea):
        raise InputError("sea", "a sea state (RegularWave, IrregularWave, ...)", type(sea).__name__)
    return regular_wave(sea) if sea.components.size == 1 else None


def encounter_frequency(omega, k, speed, cos_heading):
    """omega_e = omega - k U cos(phi), rad/s (Eq. 11, deep water)."""
    return omega - k * speed * cos_heading


def wave_kinematics(theta, amplitude, omega_e):
    """(zeta, zeta', zeta'') in m, m/s, m/s^2 at wave phase ``theta`` (rad).

    The encounter frequency is treated as quasi-steady (theta'' = 0); with surge it changes
    over tens of periods, so the neglected term k cos(phi) U' A0 cos(theta) is tiny.
    """
    s, c = ca.sin(theta), ca.cos(theta)
    return amplitude * s, omega_e * amplitude * c, -(omega_e**2) * amplitude * s


def _is_symbolic(*values) -> bool:
    return any(isinstance(v, (ca.SX, ca.MX)) for v in values)


def plate_pressure_factor(omega, cos_heading, depth: float, length: float, beam: float,
                          gravity: float = GRAVITY):
    """The incident wave's dynamic pressure averaged over a flat horizontal plate, as a
    fraction of rho g zeta, -: e^{-k d} sinc(k L cos(beta)/2) sinc(k B sin(beta)/2).

    Parameters
    ----------
    omega : float or casadi.SX
        The wave's own frequency, rad/s (k = omega^2 / g, deep water).
    cos_heading : float or casadi.SX
        cos(beta), beta the heading (180 deg = head seas).
    depth : float
        Depth of the plate below the still water level, m.
    length, beam : float
        The plate's length (along the hull) and beam, m.
    gravity : float
        g, m/s^2.
    """
    k = omega**2 / gravity
    sin_h = ca.sqrt(ca.fmax(1.0 - cos_heading**2, 0.0)) if _is_symbolic(cos_heading) \
        else math.sqrt(max(1.0 - float(cos_heading)**2, 0.0))

    def sinc(x):
        if _is_symbolic(x, omega):
            return ca.if_else(ca.fabs(x) < 1e-8, 1.0 - x * x / 6.0, ca.sin(x) / x)
        return float(np.sinc(float(x) / math.pi))

    exp = ca.exp if _is_symbolic(omega) else math.exp
    return (exp(-k * depth) * sinc(0.5 * k * length * cos_heading)
            * sinc(0.5 * k * beam * sin_h))
