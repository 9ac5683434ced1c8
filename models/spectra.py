"""Sea states from wave spectra: JONSWAP and Pierson-Moskowitz, their moments in IEC names, and
their realisation as a sum of regular components behind the sea-state interface.

Spectrum (one-sided, m^2/Hz), the shape of Hasselmann et al. (1973) as IEC TS 62600-2 states it:

    S(f) = C f^-5 exp(-5/4 (f T_p)^-4) gamma^r(f),   r = exp(-(f T_p - 1)^2 / (2 sigma^2)),
    sigma = 0.07 (f <= 1/T_p), 0.09 (f > 1/T_p);   Pierson-Moskowitz: gamma = 1.

C is not the approximate 1 - 0.287 ln(gamma) of the literature: the discretised spectrum is
scaled so that its zeroth moment is exactly H_m0^2 / 16 (``hm0_m`` of the sea is the requested
one). gamma defaults to the rule IEC TS 62600-2 (Ed. 2, Annex C.2) gives (also MHKiT's and
WEC-Sim's default): 5 for T_p / sqrt(H_m0) <= 3.6, exp(5.75 - 1.15 T_p / sqrt(H_m0)) up to 5,
1 above (T_p in s, H_m0 in m).

Discretisation (:func:`discretise`): uniform bins of width df = 1 / T_r (T_r the repeat period,
by default the record duration, as WecOptTool does), components at the bin centres
f_i = n_i df (n_i integers) from f_min = 0.5 / T_p to f_max = 3 / T_p (cut-offs; the energy
outside is below 1.5 % for gamma >= 1 and is redistributed by the scaling), amplitudes
a_i = sqrt(2 S(f_i) df), phases uniform on [0, 2 pi) from ``numpy.random.default_rng(seed)``.
The elevation then repeats exactly every T_r and its variance over one repeat period is
sum a_i^2 / 2 = m0. With ``components`` N given instead, df = (f_max - f_min) / N and
T_r = 1 / df.

Where the realisation meets a hull whose hydrodynamics are resolved up to a frequency
omega_max only (a BEM database: :func:`models.hull.resolve_irregular`), ``resolved_cut`` =
(omega_max, U) keeps the components met at frequencies up to omega_max at the speed U (their
own omega_i and their encounter frequency omega_e,i(U)): the same components otherwise (the
phases are drawn for every bin, so the kept ones keep theirs; nothing is rescaled), and
:attr:`SpectralSea.energy_fraction_cut` is the fraction of m0 the cut ones carried. The
sea-state figures (H_m0, T_e, J) stay those of the spectrum; ``hm0_realised_m`` is that of the
components the boat meets.

Moments m_n = sum_i f_i^n S_i df; H_m0 = 4 sqrt(m0), T_e = m_-1 / m0, T_p = the shape's
T_p; deep-water energy flux J = rho g sum_i c_g,i S_i df with c_g,i = g / (4 pi f_i), which
equals rho g^2 H_m0^2 T_e / (64 pi).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from .errors import InputError, require_range
from .waves import FREQUENCY_RANGE, GRAVITY, GRAVITY_RANGE, HEIGHT_RANGE, SPEED_RANGE, \
    IrregularWave, Sea, WaveComponents

SPECTRA = ("jonswap", "pm")
#: Default cut-offs, multiples of the peak frequency 1 / T_p.
F_MIN_FACTOR, F_MAX_FACTOR = 0.5, 3.0
#: Default record (and repeat) duration: 20 minutes of sea state (IEC TS 62600-100).
DEFAULT_DURATION_S = 1200.0
MAX_DURATION_S = 1.0e6  #: longest record, s
MAX_COMPONENTS = 20000


def iec_gamma(hm0_m: float, tp_s: float) -> float:
    """JONSWAP peak enhancement gamma by the IEC TS 62600-2 rule (see the module text), -."""
    r = tp_s / math.sqrt(hm0_m)
    if r <= 3.6:
        return 5.0
    if r > 5.0:
        return 1.0
    return math.exp(5.75 - 1.15 * r)


def spectral_shape(f, tp_s: float, gamma: float) -> np.ndarray:
    """Unscaled S(f) / C = f^-5 exp(-5/4 (f T_p)^-4) gamma^r(f) at ``f`` (Hz), s^5 units."""
    f = np.asarray(f, dtype=float)
    fp = 1.0 / tp_s
    sigma = np.where(f <= fp, 0.07, 0.09)
    r = np.exp(-((f / fp - 1.0) ** 2) / (2.0 * sigma**2))
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = f**-5 * np.exp(-1.25 * (f / fp) ** -4) * gamma**r
    return np.where(f > 0.0, s, 0.0)


def energy_to_peak_period(gamma: float, band: tuple[float, float] = (F_MIN_FACTOR, F_MAX_FACTOR)
                          ) -> float:
    """T_e / T_p = m_-1 / m0 of the spectrum between ``band`` (multiples of 1 / T_p), -.

    The default band is the discretisation's, so a sea built from T_e has that T_e up to the
    binning; ``band=(0.05, 60)`` gives the continuous ratio (0.857 for gamma = 1).
    """
    def mom(n: int) -> float:
        lo, hi = band
        pts = [p for p in (0.9, 1.0, 1.1) if lo < p < hi]
        return quad(lambda x: x**n * float(spectral_shape(x, 1.0, gamma)), lo, hi,
                    points=pts, limit=400, epsabs=0.0, epsrel=1e-12)[0]
    return mom(-1) / mom(0)


@dataclass(frozen=True)
class Discretisation:
    """Uniform bins: centres ``frequency_hz`` (Hz), width ``df_hz`` (Hz), ``density`` S_i
    (m^2/Hz), ``repeat_period_s`` = 1 / df (s)."""

    frequency_hz: np.ndarray
    density: np.ndarray
    df_hz: float

    @property
    def repeat_period_s(self) -> float:
        return 1.0 / self.df_hz

    def moment(self, n: int) -> float:
        """m_n = sum f_i^n S_i df, m^2 Hz^n."""
        return float(np.sum(self.frequency_hz**n * self.density) * self.df_hz)

    @property
    def amplitude_m(self) -> np.ndarray:
        """a_i = sqrt(2 S_i df), m."""
        return np.sqrt(2.0 * self.density * self.df_hz)


def discretise(hm0_m: float, tp_s: float, gamma: float, repeat_period_s: float | None = None,
               components: int | None = None, f_min_factor: float = F_MIN_FACTOR,
               f_max_factor: float = F_MAX_FACTOR) -> Discretisation:
    """The spectrum on uniform bins, scaled to m0 = H_m0^2 / 16 (see the module text).

    Give ``repeat_period_s`` (df = 1 / T_r) or ``components`` (df = band / N), not both.
    """
    f_lo, f_hi = f_min_factor / tp_s, f_max_factor / tp_s
    if components is not None:
        df = (f_hi - f_lo) / components
        freq = (max(round(f_lo / df), 1) + np.arange(components)) * df  # on the df grid
    else:
        if repeat_period_s is None:
            raise InputError("components", "given, or a repeat period (duration)")
        df = 1.0 / repeat_period_s
        freq = np.arange(math.ceil(f_lo / df - 1e-9), math.floor(f_hi / df + 1e-9) + 1) * df
    if freq.size < 1:
        raise InputError("components", ">= 1 frequency bin between the cut-offs", freq.size)
    if freq.size > MAX_COMPONENTS:
        raise InputError("components", f"<= {MAX_COMPONENTS} (shorten the duration or give "
                         "--components)", freq.size)
    shape = spectral_shape(freq, tp_s, gamma)
    scale = hm0_m**2 / 16.0 / (float(np.sum(shape)) * df)
    return Discretisation(freq, scale * shape, df)


@dataclass(frozen=True)
class SpectralSea(Sea):
    """One realisation of a JONSWAP or Pierson-Moskowitz sea state (long-crested).

    Parameters
    ----------
    spectrum : {"jonswap", "pm"}
    hm0_m : float
        Significant wave height H_m0 = 4 sqrt(m0), m.
    tp_s : float
        Peak period T_p, s (use :meth:`from_energy_period` for T_e).
    gamma : float or None
        Peak enhancement (JONSWAP; None: IEC default); 1 for ``pm``.
    heading_deg : float
        Mean wave direction relative to the boat, deg (180 = head seas).
    seed : int
        Seed of the phases' ``numpy.random.default_rng``.
    duration_s : float
        Record duration, s; also the repeat period unless ``components`` is given.
    components : int or None
        Number of components N (None: as many as bins of width 1 / duration fit the band).
    resolved_cut : (float, float) or None
        (omega_max rad/s, U m/s): only the components met at frequencies up to omega_max at
        the speed U are kept (see the module text; :meth:`cut_to`). None: every component.
    """

    spectrum: str
    hm0_m: float
    tp_s: float
    gamma: float | None = None
    heading_deg: float = 180.0
    seed: int = 0
    duration_s: float = DEFAULT_DURATION_S
    components_n: int | None = None
    gravity: float = GRAVITY
    te_requested_s: float | None = field(default=None, compare=False)
    f_max_factor: float = F_MAX_FACTOR  #: upper cut-off, multiples of 1 / T_p
    resolved_cut: tuple[float, float] | None = None  #: (omega_max rad/s, U m/s) or None

    def __post_init__(self) -> None:
        if self.spectrum not in SPECTRA:
            raise InputError("spectrum", f"one of {', '.join(SPECTRA)}", self.spectrum)
        # the regular wave's ranges (models.waves): H in [1e-3, 30] m, periods 0.2-100 s
        require_range("hs", self.hm0_m, *HEIGHT_RANGE, unit="m")
        require_range("tp", self.tp_s, 1.0 / FREQUENCY_RANGE[1], 1.0 / FREQUENCY_RANGE[0],
                      unit="s")
        require_range("heading", self.heading_deg, -360.0, 360.0)
        require_range("duration", self.duration_s, 0.0, MAX_DURATION_S, True, "s")
        require_range("gravity", self.gravity, *GRAVITY_RANGE, unit="m/s^2")
        require_range("f_max_factor", self.f_max_factor, 1.5, 10.0)
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) \
                or self.seed < 0:
            raise InputError("seed", "an integer >= 0", self.seed)
        if self.components_n is not None:
            if not isinstance(self.components_n, (int, np.integer)) or \
                    not 1 <= self.components_n <= MAX_COMPONENTS:
                raise InputError("components", f"an integer in [1, {MAX_COMPONENTS}]",
                                 self.components_n)
        if self.spectrum == "pm":
            if self.gamma not in (None, 1.0):
                raise InputError("gamma", "1 (or not given) for the Pierson-Moskowitz spectrum",
                                 self.gamma)
            object.__setattr__(self, "gamma", 1.0)
        elif self.gamma is None:
            object.__setattr__(self, "gamma", iec_gamma(self.hm0_m, self.tp_s))
        else:
            require_range("gamma", self.gamma, 1.0, 20.0)
        if self.resolved_cut is not None:
            cut = self.resolved_cut
            if not isinstance(cut, (tuple, list)) or len(cut) != 2:
                raise InputError("resolved_cut", "a pair (omega_max rad/s, speed m/s)", cut)
            w = require_range("resolved_cut omega_max", cut[0], 0.0, 1e6, True, "rad/s")
            u = require_range("resolved_cut speed", cut[1], *SPEED_RANGE, unit="m/s")
            object.__setattr__(self, "resolved_cut", (w, u))
        # steepness: the significant steepness H_m0 / lambda_p stays below the breaking limit
        lam = self.gravity * self.tp_s**2 / (2.0 * math.pi)
        if self.hm0_m / lam >= 0.1:
            raise InputError("hs", f"such that H_m0 / lambda_p < 0.1 (here lambda_p = "
                             f"{lam:.3f} m, so H_m0 < {0.1 * lam:.3f} m)", self.hm0_m)

    @classmethod
    def from_energy_period(cls, spectrum: str, hm0_m: float, te_s: float,
                           gamma: float | None = None, **kw) -> "SpectralSea":
        """The sea whose continuous spectrum has energy period ``te_s`` (s).

        T_p = T_e / (T_e / T_p)(gamma); with the IEC gamma (which depends on T_p) the pair is
        solved by Brent's method. The discretised T_e differs from ``te_s`` by the bins and
        cut-offs (reported as ``te_s`` of :meth:`figures`, ``te_requested_s`` beside it).
        """
        require_range("te", te_s, 1.0 / FREQUENCY_RANGE[1], 1.0 / FREQUENCY_RANGE[0], unit="s")
        require_range("hs", hm0_m, *HEIGHT_RANGE, unit="m")
        band = (F_MIN_FACTOR, float(kw.get("f_max_factor", F_MAX_FACTOR)))
        if spectrum == "pm":
            return cls(spectrum, hm0_m, te_s / energy_to_peak_period(1.0, band), gamma,
                       te_requested_s=te_s, **kw)
        if gamma is not None:
            return cls(spectrum, hm0_m, te_s / energy_to_peak_period(gamma, band), gamma,
                       te_requested_s=te_s, **kw)

        def resid(tp: float) -> float:
            return tp * energy_to_peak_period(iec_gamma(hm0_m, tp), band) - te_s
        tp = brentq(resid, te_s, 1.3 * te_s, xtol=1e-12, rtol=1e-12)
        return cls(spectrum, hm0_m, tp, None, te_requested_s=te_s, **kw)

    @cached_property
    def discretisation(self) -> Discretisation:
        rep = None if self.components_n is not None else self.duration_s
        return discretise(self.hm0_m, self.tp_s, float(self.gamma), rep, self.components_n,
                          f_max_factor=self.f_max_factor)

    @cached_property
    def kept(self) -> np.ndarray:
        """True for the bins of :attr:`discretisation` the realisation keeps (all of them
        without ``resolved_cut``), -."""
        d = self.discretisation
        if self.resolved_cut is None:
            return np.ones(d.frequency_hz.size, dtype=bool)
        n = d.frequency_hz.size
        bins = WaveComponents(d.amplitude_m, d.frequency_hz, np.zeros(n),
                              np.full(n, float(self.heading_deg)), self.gravity)
        return bins.resolved(*self.resolved_cut)

    @property
    def energy_fraction_cut(self) -> float:
        """Fraction of the spectrum's m0 in the bins ``resolved_cut`` drops, - (0 without a
        cut): sum of S_i df over the dropped bins / m0."""
        d = self.discretisation
        return float(np.sum(d.density[~self.kept]) / np.sum(d.density))

    def cut_to(self, omega_max: float, speed: float) -> "SpectralSea":
        """This sea with only the components met at frequencies up to ``omega_max`` (rad/s)
        at ``speed`` (m/s): the same realisation otherwise (a cut made before is replaced)."""
        from dataclasses import replace  # noqa: PLC0415
        return replace(self, resolved_cut=(omega_max, speed))

    @cached_property
    def realisation(self) -> IrregularWave:
        """The components as an :class:`IrregularWave` (phases from the seed, drawn for every
        bin; only the :attr:`kept` ones)."""
        d = self.discretisation
        rng = np.random.default_rng(self.seed)
        phases = rng.uniform(0.0, 2.0 * math.pi, d.frequency_hz.size)
        keep = self.kept
        if not np.any(keep):
            w, u = self.resolved_cut
            raise InputError("sea", f"a sea with components met at frequencies up to {w:.4g} "
                             f"rad/s at U = {u:g} m/s", "none of them")
        return IrregularWave(d.amplitude_m[keep], d.frequency_hz[keep], phases[keep],
                             self.heading_deg, self.gravity, description=self.parameters())

    @property
    def components(self) -> WaveComponents:
        return self.realisation.components

    @property
    def te_s(self) -> float:
        """Energy period of the discretised spectrum m_-1 / m0, s."""
        d = self.discretisation
        return d.moment(-1) / d.moment(0)

    @property
    def hm0_spectral_m(self) -> float:
        """4 sqrt(m0) of the discretised spectrum, m (= ``hm0_m`` up to rounding)."""
        return 4.0 * math.sqrt(self.discretisation.moment(0))

    def energy_flux(self, density: float) -> float:
        """Deep-water J = rho g sum c_g,i S_i df, W/m (``density`` rho in kg/m^3)."""
        d = self.discretisation
        cg = self.gravity / (4.0 * math.pi * d.frequency_hz)
        return float(density * self.gravity * np.sum(cg * d.density) * d.df_hz)

    def hm0_realised(self, t0: float = 0.0, duration: float | None = None,
                     dt: float | None = None) -> float:
        """4 std(zeta) of the generated elevation at x = 0 over [t0, t0 + duration], m."""
        duration = self.duration_s if duration is None else duration
        fmax = float(np.max(self.discretisation.frequency_hz))
        dt = dt or 1.0 / (8.0 * fmax)
        t = t0 + np.arange(int(round(duration / dt))) * dt
        zeta = np.concatenate([self.elevation(c) for c in np.array_split(t, max(1, t.size // 4000))])
        return float(4.0 * np.std(zeta))

    def parameters(self) -> dict:
        """The inputs that regenerate this realisation (``components``: those it keeps; with
        a ``resolved_cut`` also ``resolved_omega_max_rad_s``, ``cut_at_speed_m_s``,
        ``components_cut`` and ``energy_fraction_cut``)."""
        out = {"spectrum": self.spectrum, "hm0_m": self.hm0_m, "tp_s": self.tp_s,
               "gamma": float(self.gamma), "heading_deg": self.heading_deg,
               "seed": int(self.seed), "components": int(np.sum(self.kept)),
               "components_requested": self.components_n, "duration_s": self.duration_s,
               "f_max_factor": self.f_max_factor}
        if self.resolved_cut is not None:
            out.update(resolved_omega_max_rad_s=self.resolved_cut[0],
                       cut_at_speed_m_s=self.resolved_cut[1],
                       components_cut=int(np.sum(~self.kept)),
                       energy_fraction_cut=self.energy_fraction_cut)
        return out

    def figures(self, density: float = 1025.0, hm0_realised: bool = True) -> dict:
        """IEC figures: hm0_m, tp_s, te_s, energy_flux_W_per_m, hm0_realised_m, and the
        discretisation (repeat period, cut-offs, df)."""
        d = self.discretisation
        out = {**self.parameters(), "te_s": self.te_s,
               "hm0_spectral_m": self.hm0_spectral_m,
               "energy_flux_W_per_m": self.energy_flux(density),
               "repeat_period_s": d.repeat_period_s, "df_hz": d.df_hz,
               "f_min_hz": float(d.frequency_hz[0]), "f_max_hz": float(d.frequency_hz[-1])}
        if self.te_requested_s is not None:
            out["te_requested_s"] = self.te_requested_s
        if hm0_realised:
            out["hm0_realised_m"] = self.hm0_realised()
        return out

    def as_dict(self) -> dict:
        return self.figures(hm0_realised=False)


def sea_from_dict(d: dict) -> SpectralSea:
    """Rebuild a :class:`SpectralSea` from :meth:`SpectralSea.parameters` (JSON)."""
    try:
        cut = None if d.get("cut_at_speed_m_s") is None else \
            (float(d["resolved_omega_max_rad_s"]), float(d["cut_at_speed_m_s"]))
        return SpectralSea(str(d["spectrum"]), float(d["hm0_m"]), float(d["tp_s"]),
                           float(d["gamma"]), float(d.get("heading_deg", 180.0)),
                           int(d["seed"]), float(d["duration_s"]),
                           None if d.get("components_requested") is None
                           else int(d["components_requested"]),
                           f_max_factor=float(d.get("f_max_factor", F_MAX_FACTOR)),
                           resolved_cut=cut)
    except KeyError as e:
        raise InputError(f"sea_state.{e.args[0]}", "present for an irregular sea") from None
    except (TypeError, ValueError):
        raise InputError("sea_state", "numbers for hm0_m, tp_s, gamma, seed, duration_s") \
            from None
