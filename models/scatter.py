"""A site's scatter diagram: its sea states binned in H_m0 and T_e, each bin's occurrence and
energy flux, with what is not binned counted and named.

Bins are the cells of ``hm0_edges`` (m) x ``te_edges`` (s), closed below and open above
(``lo <= x < hi``; the last edge of each axis closed). Defaults (:data:`HM0_STEP_M`,
:data:`TE_STEP_S`): 0.5 m from 0 and 1 s from 0 up to the record's largest values. A record
falls in exactly one of

* a **calm**: H_m0 below ``calm_hm0_m`` (default :data:`CALM_HM0_M`), a sea too small to drive
  the boat; counted, in its own row (``status = "calm"``), its speed 0 by definition;
* a **bin** (``status = "sea"``, or ``"breaking"`` where the bin's energy-equivalent regular
  wave, H = H_m0 / sqrt 2 and T = T_e, is at or beyond the breaking steepness
  H / lambda = 0.1412: no regular-wave optimum there; not counted);
* **out of range**: outside the edges (user-given edges); not counted.

The probabilities are the bins' hours over the counted hours (calms and sea bins), so they
sum to 1 over the counted rows; the hours not counted (breaking, out of range) and the
records missing from the file are reported beside them, never dropped silently.

Each bin's representative sea state keeps its energy: H_m0 = sqrt(mean H_m0^2) and
T_e = sum H_m0^2 T_e / sum H_m0^2 over its records (hours-weighted), so that its energy flux
J = rho g^2 H_m0^2 T_e / (64 pi) times its hours is exactly the sum of its records' — the
site's mean energy flux from the bins equals the record's (tested).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .errors import InputError, require_range
from .parameters import BREAKING_STEEPNESS, deep_water_wavelength
from .site import HM0_MAX_M, PERIOD_MAX_S, SiteRecord, energy_flux

HM0_STEP_M = 0.5  #: default H_m0 bin width, m
TE_STEP_S = 1.0  #: default T_e bin width, s
CALM_HM0_M = 0.1  #: default calm threshold on H_m0, m
MAX_BINS = 400  #: most bins along one axis


@dataclass(frozen=True)
class SiteBin:
    """One row of the scatter diagram (a bin or the calms).

    ``hm0_lo_m``/``hm0_hi_m``, ``te_lo_s``/``te_hi_s`` its edges; ``hm0_m``, ``te_s`` its
    representative sea state (module text); ``hours`` (h), ``probability`` (-, over the
    counted hours; 0 where not counted); ``energy_flux_W_per_m`` J at the representative sea
    state; ``status`` ``sea``, ``calm`` or ``breaking``; ``records`` how many records it holds.
    """

    hm0_lo_m: float
    hm0_hi_m: float
    te_lo_s: float
    te_hi_s: float
    hm0_m: float
    te_s: float
    hours: float
    probability: float
    energy_flux_W_per_m: float
    status: str
    records: int

    @property
    def counted(self) -> bool:
        """True for the rows whose probabilities sum to 1 (sea bins and calms)."""
        return self.status in ("sea", "calm")

    @property
    def regular_height_m(self) -> float:
        """The energy-equivalent regular wave's height H_m0 / sqrt 2 (same J at T = T_e), m."""
        return self.hm0_m / math.sqrt(2.0)


@dataclass(frozen=True)
class ScatterDiagram:
    """The binned site: rows, edges and the hours that were not binned (module text)."""

    bins: tuple[SiteBin, ...]
    hm0_edges_m: np.ndarray
    te_edges_s: np.ndarray
    calm_hm0_m: float
    hours_total: float  #: every record's hours (missing excluded), h
    hours_counted: float  #: calms and sea bins, h
    hours_breaking: float
    hours_out_of_range: float
    records_missing: int
    mean_energy_flux_W_per_m: float  #: over the counted hours, from the bins, W/m
    record_mean_energy_flux_W_per_m: float  #: over the same hours, from the records, W/m

    def hours_matrix(self) -> np.ndarray:
        """Hours per bin as a (T_e bins, H_m0 bins) array (calms not included), h."""
        m = np.zeros((self.te_edges_s.size - 1, self.hm0_edges_m.size - 1))
        for b in self.bins:
            if b.status == "calm":
                continue
            i = int(np.searchsorted(self.te_edges_s, b.te_lo_s + 1e-12, "right")) - 1
            j = int(np.searchsorted(self.hm0_edges_m, b.hm0_lo_m + 1e-12, "right")) - 1
            m[i, j] = b.hours
        return m


def default_edges(values: np.ndarray, step: float) -> np.ndarray:
    """Edges 0, step, ... up to the first edge above max(values)."""
    top = float(np.max(values)) if np.size(values) else step
    n = max(1, int(math.floor(top / step)) + 1)
    return np.arange(n + 1) * step


def check_edges(name: str, edges, hi: float, unit: str) -> np.ndarray:
    """Bin edges: at least two, finite, strictly increasing, in [0, hi], at most MAX_BINS."""
    e = np.asarray(edges, dtype=float).ravel()
    if e.size < 2 or e.size > MAX_BINS + 1:
        raise InputError(name, f"2 to {MAX_BINS + 1} edges", e.size)
    for x in e:
        require_range(name, x, 0.0, hi, unit=unit)
    if np.any(np.diff(e) <= 0):
        raise InputError(name, "strictly increasing edges", list(map(float, e))[:8])
    return e


def _index(x: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Bin index of each x (lo <= x < hi; the last edge closed), -1 outside."""
    k = np.searchsorted(edges, x, side="right") - 1
    k = np.where(x == edges[-1], edges.size - 2, k)
    return np.where((x < edges[0]) | (x > edges[-1]), -1, k)


def _breaking(hm0: float, te: float) -> bool:
    """Is the energy-equivalent regular wave (H_m0 / sqrt 2, T_e) breaking?"""
    return (hm0 / math.sqrt(2.0)) / deep_water_wavelength(1.0 / te) >= BREAKING_STEEPNESS


def _representative(h: np.ndarray, t: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """(H_m0, T_e) of a bin keeping its energy flux (module text)."""
    e = np.sum(w * h**2)
    if e <= 0:
        return float(np.sqrt(np.sum(w * h**2) / np.sum(w))), float(np.sum(w * t) / np.sum(w))
    return float(math.sqrt(e / np.sum(w))), float(np.sum(w * h**2 * t) / e)


def scatter_diagram(record: SiteRecord, hm0_edges=None, te_edges=None,
                    calm_hm0_m: float = CALM_HM0_M) -> ScatterDiagram:
    """The scatter diagram of ``record`` (module text).

    Parameters
    ----------
    record : SiteRecord
        The site's sea states with their hours.
    hm0_edges : array_like, optional
        H_m0 bin edges, m (default: every :data:`HM0_STEP_M` from 0).
    te_edges : array_like, optional
        T_e bin edges, s (default: every :data:`TE_STEP_S` from 0).
    calm_hm0_m : float
        Sea states below this H_m0 are calms, m.
    """
    calm = require_range("calm_hm0_m", calm_hm0_m, 0.0, 5.0, unit="m")
    h, t, w = record.hm0_m, record.te_s, record.hours
    he = default_edges(h, HM0_STEP_M) if hm0_edges is None else \
        check_edges("hm0_edges", hm0_edges, HM0_MAX_M, "m")
    te = default_edges(t, TE_STEP_S) if te_edges is None else \
        check_edges("te_edges", te_edges, PERIOD_MAX_S, "s")
    is_calm = h < calm
    i_h, i_t = _index(h, he), _index(t, te)
    inside = ~is_calm & (i_h >= 0) & (i_t >= 0)
    hours_out = float(np.sum(w[~is_calm & ~inside]))
    rows: list[SiteBin] = []
    if np.any(is_calm):
        hc, tc = _representative(h[is_calm], t[is_calm], w[is_calm])
        rows.append(SiteBin(0.0, calm, float(np.min(t[is_calm])), float(np.max(t[is_calm])),
                            hc, tc, float(np.sum(w[is_calm])), 0.0,
                            float(energy_flux(hc, tc)), "calm", int(np.sum(is_calm))))
    flat = np.where(inside, i_t * (he.size - 1) + i_h, -1)
    counted_records = is_calm.copy()
    for key in np.unique(flat[flat >= 0]):
        sel = flat == key
        jt, jh = divmod(int(key), he.size - 1)
        hr, tr = _representative(h[sel], t[sel], w[sel])
        status = "breaking" if _breaking(hr, tr) else "sea"
        if status == "sea":
            counted_records |= sel
        rows.append(SiteBin(float(he[jh]), float(he[jh + 1]), float(te[jt]),
                            float(te[jt + 1]), hr, tr, float(np.sum(w[sel])), 0.0,
                            float(energy_flux(hr, tr)), status, int(np.sum(sel))))
    counted = sum(r.hours for r in rows if r.counted)
    hours_breaking = sum(r.hours for r in rows if r.status == "breaking")
    rows = [replace(r, probability=r.hours / counted) if r.counted else r for r in rows]
    if counted > 0:
        j_bins = sum(r.probability * r.energy_flux_W_per_m for r in rows if r.counted)
        c = counted_records
        j_rec = float(np.sum(energy_flux(h[c], t[c]) * w[c]) / np.sum(w[c]))
    else:
        j_bins = j_rec = math.nan
    return ScatterDiagram(tuple(rows), he, te, calm, record.total_hours, counted,
                          hours_breaking, hours_out, record.missing, j_bins, j_rec)
