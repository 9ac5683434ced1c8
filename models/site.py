"""A site's sea states from a buoy's record or an occurrence table, in IEC TS 62600-101 names.

Two formats are read, each strictly (a defect is one :class:`~models.errors.InputError` naming
the file, the line and the field):

* **NDBC standard meteorological files** (:func:`read_ndbc_stdmet`; a buoy's yearly
  ``<station>h<year>.txt``, plain or gzipped): whitespace columns under a header line
  ``#YY MM DD hh mm ... WVHT DPD APD ...`` (``YY``, ``YYYY`` or ``#YY``; a second ``#yr mo ...``
  units line is skipped). ``WVHT`` is the significant wave height H_m0 (m), ``DPD`` the
  dominant (peak) period T_p (s), ``APD`` the average period (s), which NDBC computes from the
  spectrum as sqrt(m0 / m2), i.e. the mean zero-crossing period T_m02 (T_z). A missing value
  is ``MM`` or the all-nines code (``99.0``, ``99.00``, ``999``); a record missing H_m0 or the
  period used is counted in :attr:`SiteRecord.missing` and dropped from the record.
* **Occurrence tables** (:func:`read_occurrence_table`): CSV with ``hm0_m``, ``te_s`` or
  ``tp_s``, and ``hours`` or ``probability`` (one sea state a row).

**Periods.** The site study works in the energy period T_e = m_-1 / m0, the period of the
energy flux J = rho g^2 H_m0^2 T_e / (64 pi) (deep water). A buoy's T_p or T_m02 is turned
into T_e through the ratio of the assumed spectral shape (the JONSWAP shape of
:mod:`models.spectra`, whose moments are integrated, :func:`period_ratio`):

    T_e = (T_e / T_p)(gamma) T_p,        T_e = (T_e / T_p)(gamma) / (T_m02 / T_p)(gamma) T_m02.

With gamma = 3.3 the first ratio is 0.902, the value IEC TS 62600-101 recommends when only
T_p is known (0.9 for JONSWAP gamma = 3.3; 0.857 for Pierson-Moskowitz, gamma = 1). The
default is the buoy's T_p with gamma = 3.3; ``period="apd"`` uses T_m02 instead (less noisy
than the peak period of a bimodal sea, more sensitive to the spectrum's tail).
"""
from __future__ import annotations

import csv
import gzip
import io
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import InputError, require_path, require_range

#: The shipped buoy year: NDBC station 44005 (Gulf of Maine), 2012, hourly
#: (models/data/README.md).
SHIPPED_RECORD = Path(__file__).resolve().parent / "data" / "ndbc_44005h2012.txt.gz"
#: JONSWAP peak enhancement assumed when converting a buoy's periods (IEC TS 62600-101), -.
DEFAULT_GAMMA = 3.3
GAMMA_RANGE = (1.0, 10.0)
#: Which buoy period is converted to T_e: the dominant (peak) period or the average one.
PERIODS = ("dpd", "apd")
#: Largest plausible H_m0 (m) and period (s) of a record; beyond them a value is refused.
HM0_MAX_M, PERIOD_MAX_S = 30.0, 40.0
#: Most rows a record may have (a century of half-hourly records).
MAX_ROWS = 2_000_000
#: Spectrum band integrated for the period ratios, multiples of 1 / T_p (the continuous
#: spectrum: its moments up to m2 converge to < 1e-4 there).
RATIO_BAND = (0.05, 60.0)


@dataclass(frozen=True)
class SiteRecord:
    """Sea states at a site, each with the hours it represents.

    ``hm0_m`` (m) and ``te_s`` (s, the energy period) per sea state; ``hours`` the time each
    stands for (h; a buoy's record: the sampling interval, a table: its hours, or its
    probability times 8766 h); ``time`` the records' times (``numpy.datetime64``, None for a
    table); ``missing`` the records dropped for a missing value; ``period_source`` how T_e was
    obtained; ``gamma`` the spectral shape assumed for that; ``source`` the file.
    """

    hm0_m: np.ndarray
    te_s: np.ndarray
    hours: np.ndarray
    time: np.ndarray | None
    missing: int
    period_source: str
    gamma: float
    source: str

    @property
    def total_hours(self) -> float:
        """Hours of sea states held (missing records excluded), h."""
        return float(np.sum(self.hours))

    @property
    def energy_flux_W_per_m(self) -> np.ndarray:
        """Deep-water energy flux of each sea state, rho g^2 H_m0^2 T_e / (64 pi), W/m."""
        return energy_flux(self.hm0_m, self.te_s)

    @property
    def mean_energy_flux_W_per_m(self) -> float:
        """The site's mean energy flux: J weighted by the hours, W/m."""
        return float(np.sum(self.energy_flux_W_per_m * self.hours) / self.total_hours)


def energy_flux(hm0_m, te_s, density: float = 1025.0, gravity: float = 9.81) -> np.ndarray:
    """Deep-water wave energy flux J = rho g^2 H_m0^2 T_e / (64 pi), W/m.

    Parameters
    ----------
    hm0_m : array_like
        Significant wave height H_m0, m.
    te_s : array_like
        Energy period T_e, s.
    density : float
        Sea water density rho, kg/m^3.
    gravity : float
        g, m/s^2.
    """
    h, t = np.asarray(hm0_m, dtype=float), np.asarray(te_s, dtype=float)
    return density * gravity**2 * h**2 * t / (64.0 * math.pi)


@lru_cache(maxsize=32)
def period_ratio(name: str, gamma: float) -> float:
    """A period of the JONSWAP shape over its peak period T_p, by its moments (-).

    ``name``: ``"te"`` (T_e = m_-1 / m0), ``"tm02"`` (T_z = sqrt(m0 / m2)) or ``"tm01"``
    (m0 / m1), over :data:`RATIO_BAND` (the continuous spectrum); ``gamma`` the peak
    enhancement (1 = Pierson-Moskowitz).
    """
    from scipy.integrate import quad  # noqa: PLC0415

    from .spectra import spectral_shape  # noqa: PLC0415
    g = require_range("gamma", gamma, *GAMMA_RANGE)
    lo, hi = RATIO_BAND

    def mom(n: int) -> float:
        return quad(lambda x: x**n * float(spectral_shape(x, 1.0, g)), lo, hi,
                    points=[0.9, 1.0, 1.1], limit=400, epsabs=0.0, epsrel=1e-12)[0]
    if name == "te":
        return mom(-1) / mom(0)
    if name == "tm02":
        return math.sqrt(mom(0) / mom(2))
    if name == "tm01":
        return mom(0) / mom(1)
    raise InputError("period", "one of te, tm02, tm01", name)


def energy_period(period_s, kind: str, gamma: float = DEFAULT_GAMMA) -> np.ndarray:
    """T_e (s) from a buoy's ``kind`` of period (``"tp"`` the peak, ``"tm02"`` the mean
    zero-crossing period; s) under the JONSWAP shape with ``gamma`` (module text)."""
    t = np.asarray(period_s, dtype=float)
    if kind == "tp":
        return t * period_ratio("te", gamma)
    if kind == "tm02":
        return t * period_ratio("te", gamma) / period_ratio("tm02", gamma)
    raise InputError("period", "tp or tm02", kind)


def _open_text(path: Path, field: str) -> str:
    """The text of ``path`` (gunzipped if it ends in .gz), or InputError naming ``field``."""
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError(field, "an existing file", str(path)) from None
    except IsADirectoryError:
        raise InputError(field, "a file, not a directory", str(path)) from None
    except OSError as exc:
        raise InputError(field, f"a readable file ({exc.strerror})", str(path)) from None
    if path.suffix == ".gz" or raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError):
            raise InputError(field, "a readable gzip file", str(path)) from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(field, "a text file (UTF-8)", str(path)) from None


#: NDBC's missing-value codes besides ``MM``: nines before the point (99.0, 99.00, 999, 9999.0).
MISSING_CODES = (99.0, 999.0, 9999.0)


def _missing(text: str) -> bool:
    """True for NDBC's missing-value codes (``MM``, :data:`MISSING_CODES`)."""
    if text == "MM":
        return True
    try:
        return float(text) in MISSING_CODES
    except ValueError:
        return False


def read_ndbc_stdmet(path: str | Path, period: str = "dpd", gamma: float = DEFAULT_GAMMA
                     ) -> SiteRecord:
    """A buoy's standard meteorological file as a :class:`SiteRecord` (module text).

    Parameters
    ----------
    path : str or pathlib.Path
        The NDBC file (``.txt`` or ``.txt.gz``).
    period : {"dpd", "apd"}
        The buoy period turned into T_e: the dominant period (T_p) or the average one (T_m02).
    gamma : float
        JONSWAP peak enhancement assumed for that conversion, -.

    Returns
    -------
    SiteRecord
        One sea state per valid record, each standing for the median interval between
        records (h); records with a missing H_m0 or period are counted in ``missing``.
    """
    p = require_path("record", path)
    if period not in PERIODS:
        raise InputError("period", f"one of {', '.join(PERIODS)}", period)
    g = require_range("gamma", gamma, *GAMMA_RANGE)
    lines = _open_text(p, "record").splitlines()
    header_at = next((i for i, ln in enumerate(lines) if ln.strip()), None)
    if header_at is None:
        raise InputError(f"{p.name}", "an NDBC standard meteorological file (it is empty)")
    names = lines[header_at].lstrip("#").split()
    year = next((n for n in ("YY", "YYYY") if n in names), None)
    need = ("MM", "DD", "hh", "WVHT", "DPD" if period == "dpd" else "APD")
    absent = [n for n in need if n not in names] + ([] if year else ["YY"])
    if absent:
        raise InputError(f"{p.name} line {header_at + 1}",
                         "an NDBC standard meteorological header (#YY MM DD hh mm ... WVHT "
                         f"DPD APD ...; missing {', '.join(absent)})", lines[header_at][:60])
    col = {n: names.index(n) for n in names}
    has_min = "mm" in col
    t_col = col["DPD" if period == "dpd" else "APD"]
    times, hm0, per = [], [], []
    missing = 0
    for i, ln in enumerate(lines[header_at + 1:], start=header_at + 2):
        if not ln.strip() or ln.lstrip().startswith("#"):
            continue  # the units line, or a blank one
        if len(times) + missing >= MAX_ROWS:
            raise InputError(f"{p.name}", f"at most {MAX_ROWS} records")
        cells = ln.split()
        if len(cells) != len(names):
            raise InputError(f"{p.name} line {i}", f"{len(names)} columns as in the header",
                             len(cells))
        h_txt, t_txt = cells[col["WVHT"]], cells[t_col]
        try:
            yy, mo, dd, hh = (int(cells[col[n]]) for n in (year, "MM", "DD", "hh"))
            mi = int(cells[col["mm"]]) if has_min else 0
        except ValueError:
            raise InputError(f"{p.name} line {i}", "integer date and time fields",
                             " ".join(cells[:5])) from None
        if yy < 100:  # two-digit years of the files before 1999
            yy += 1900
        try:
            when = np.datetime64(f"{yy:04d}-{mo:02d}-{dd:02d}T{hh:02d}:{mi:02d}", "s")
        except ValueError:
            raise InputError(f"{p.name} line {i}", "a valid date and time",
                             " ".join(cells[:5])) from None
        if _missing(h_txt) or _missing(t_txt):
            missing += 1
            continue
        h = _cell_number(p.name, i, "WVHT", h_txt, 0.0, HM0_MAX_M, "m")
        t = _cell_number(p.name, i, names[t_col], t_txt, 0.0, PERIOD_MAX_S, "s")
        if h == 0.0 or t == 0.0:  # a flat sea: no period to speak of
            h, t = 0.0, max(t, 1.0)
        times.append(when)
        hm0.append(h)
        per.append(t)
    if not times:
        raise InputError(f"{p.name}", "at least one record with WVHT and the period",
                         f"{missing} missing")
    time = np.array(times, dtype="datetime64[s]")
    if np.any(np.diff(time) <= np.timedelta64(0, "s")):
        k = int(np.argmax(np.diff(time) <= np.timedelta64(0, "s")))
        raise InputError(f"{p.name}", "records in increasing time", str(time[k + 1]))
    step_h = _interval_hours(time)
    te = energy_period(per, "tp" if period == "dpd" else "tm02", g)
    src = "DPD (peak period T_p)" if period == "dpd" else "APD (mean period T_m02)"
    return SiteRecord(np.array(hm0), te, np.full(len(times), step_h), time, missing,
                      f"T_e from {src}, JONSWAP gamma = {g:g}", g, str(p))


def _interval_hours(time: np.ndarray) -> float:
    """The hours one record stands for: the median interval between records (1 h for one)."""
    if time.size < 2:
        return 1.0
    return float(np.median(np.diff(time).astype("timedelta64[s]").astype(float))) / 3600.0


def _cell_number(name: str, line: int, col: str, text: str, lo: float, hi: float,
                 unit: str) -> float:
    """One cell as a number in [lo, hi], or InputError naming the file, line and column."""
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{name} line {line} {col}", "a finite number", text) from None
    if not (math.isfinite(x) and lo <= x <= hi):
        raise InputError(f"{name} line {line} {col}", f"in [{lo:g}, {hi:g}] {unit}", text)
    return x


#: Hours in an average year (365.25 days), h: a probability table's unit of occurrence.
YEAR_HOURS = 8766.0


def read_occurrence_table(path: str | Path, gamma: float = DEFAULT_GAMMA) -> SiteRecord:
    """An occurrence table (CSV: ``hm0_m``, ``te_s`` or ``tp_s``, ``hours`` or
    ``probability``) as a :class:`SiteRecord`; ``tp_s`` is turned into T_e with the JONSWAP
    ``gamma`` (module text), probabilities into hours of an average year (8766 h; they must
    sum to 1 within 1e-6)."""
    p = require_path("record", path)
    g = require_range("gamma", gamma, *GAMMA_RANGE)
    text = _open_text(p, "record")
    reader = csv.DictReader(io.StringIO(text))
    cols = [c.strip() for c in (reader.fieldnames or [])]
    dup = sorted({c for c in cols if cols.count(c) > 1})
    if dup:
        raise InputError(f"{p.name} line 1", "each column once", ",".join(dup))
    period = [c for c in ("te_s", "tp_s") if c in cols]
    weight = [c for c in ("hours", "probability") if c in cols]
    if "hm0_m" not in cols or len(period) != 1 or len(weight) != 1:
        raise InputError(f"{p.name} line 1", "the columns hm0_m, exactly one of te_s and tp_s, "
                         "and exactly one of hours and probability", ",".join(cols)[:80])
    period, weight = period[0], weight[0]
    rows = []
    for i, row in enumerate(reader, start=2):
        if len(rows) >= MAX_ROWS:
            raise InputError(f"{p.name}", f"at most {MAX_ROWS} rows")
        if None in row or any(v is None for v in row.values()):  # too many or too few cells
            n = len(row) - 1 + len(row[None]) if None in row else \
                sum(v is not None for v in row.values())
            raise InputError(f"{p.name} line {i}", f"{len(cols)} columns as in the header", n)
        row = {k.strip(): v.strip() for k, v in row.items()}
        h = _cell_number(p.name, i, "hm0_m", row["hm0_m"], 0.0, HM0_MAX_M, "m")
        t = _cell_number(p.name, i, period, row[period], 0.0, PERIOD_MAX_S, "s")
        if t == 0.0:
            raise InputError(f"{p.name} line {i} {period}", f"in (0, {PERIOD_MAX_S:g}] s",
                             row[period])
        w = _cell_number(p.name, i, weight, row[weight], 0.0,
                         1.0 if weight == "probability" else 1e7, "" if weight ==
                         "probability" else "h")
        rows.append((h, t, w))
    if not rows:
        raise InputError(f"{p.name}", "at least one sea state")
    h, t, w = (np.array(c) for c in zip(*rows))
    if weight == "probability":
        if abs(float(np.sum(w)) - 1.0) > 1e-6:
            raise InputError(f"{p.name} probability", "summing to 1 (within 1e-6)",
                             float(np.sum(w)))
        w = w * YEAR_HOURS
    if not np.sum(w) > 0:
        raise InputError(f"{p.name} {weight}", "a positive total", float(np.sum(w)))
    te = t if period == "te_s" else energy_period(t, "tp", g)
    src = "T_e given" if period == "te_s" else f"T_e from T_p, JONSWAP gamma = {g:g}"
    return SiteRecord(h, te, w, None, 0, src, g, str(p))


def read_site(path: str | Path, period: str = "dpd", gamma: float = DEFAULT_GAMMA
              ) -> SiteRecord:
    """A site record by its format: a ``.csv`` occurrence table, else an NDBC file."""
    p = require_path("record", path)
    if p.name.lower().endswith(".csv"):
        return read_occurrence_table(p, gamma)
    return read_ndbc_stdmet(p, period, gamma)
