"""One boat for a site: the scatter diagram's sea states solved with the spring free per bin
(an adjustable spring) and with one spring shared by every bin (a fixed design).

The question a builder brings: for my site, which spring, what mean speed over the year, and
what does a fixed spring cost against an adjustable one? Each counted bin of the site's
scatter diagram (:mod:`models.scatter`) is met as its energy-equivalent regular wave,
H = H_m0 / sqrt 2 at T = T_e (the same energy flux), head seas, and solved as every regular
sea state is (the periodic OCP of the default boat with its starts, verified by the
simulator, a sweep: resumable, warm-started from solved neighbours, on processes or Dask):

* **adjustable**: c_t free per bin: U_i* and c_t,i*;
* **a design** c: every bin with the spring fixed at c (N/m), the valve timing free per bin:
  U_i(c); the site's mean speed f(c) = sum_i p_i U_i(c), calms counted at U = 0. By default
  (``inner`` ``continuation``) each bin's polished OCP is continued in c_t from its own
  optimum and verified, a bin it does not reach solved in full
  (:mod:`studies.site_continuation`); ``inner`` ``sweep`` solves every bin in full at every
  design (a sweep under ``designs/``);
* **the site design**: the best f over the designs evaluated — a bounded Brent search over
  log10 c between the bins' own springs (widened by :data:`SEARCH_MARGIN_DECADES`), plus every
  bin's own spring applied to the whole site, plus the most frequent bin's; designs are
  springs a builder could order, c rounded to :data:`DESIGN_DIGITS` significant digits. The
  site design's f is then at least every bin's design applied to the whole site (they are
  among the candidates), and at most the adjustable mean (a fixed spring is one point of each
  bin's free-spring problem): :func:`run_site_study` checks both and reports the gaps, never
  hides a violation (a bin's free-spring solve that ended below a fixed one is a local
  optimum of that bin, named in the report).

**The irregular figure** (:mod:`studies.site_irregular`, ``irregular``, on by default): every
counted sea bin is then simulated in irregular realisations of its sea state (JONSWAP with the
bin's H_m0 and T_e and the settings' gamma; ``irregular_seeds`` realisations, seeds 1, 2, ...,
each a record of ``irregular_duration_s`` s after a 20 s ramp and a 120 s surge pilot), the whole
tank of the same boat with its check valves alone (both gates open: no valve timing), once with
the bin's own spring c_t,i* (the adjustable figure) and once with the site design's spring,
each given, not re-tuned to the irregular sea, starting from the bin's regular U_i*. A bin's
figure is the mean of its realisations' mean speeds with their standard error; the site mean,
range and availability follow as for the regular figures (calms at 0). A realisation that
fails leaves its bin without a figure (NaN, its status named) and the site mean NaN with the
bin listed. The regular figures are each bin's optimum timing of the valves in the
energy-equivalent regular wave; the irregular ones what the same springs give the check-valve
boat in the real sea: their ratio per bin is reported, not a claim about either alone.

A design whose bins are not all solved (a failed or timed-out solve, a speed the boat does
not reach) has no site mean (NaN) and is listed with the bins that are missing; it is never
the site design. Calms are counted with U = 0; breaking bins and bins outside the given edges
are not counted (:mod:`models.scatter`) and their hours are reported.

The spring is the design variable of the outer search; the nozzle radius and the spring's
neutral stay the boat's there. **The multi-scenario NLP** (:mod:`studies.site_nlp`,
``design_nlp``, off by default) then stacks every bin's polished OCP of the site design into
one NLP with c_t shared by linking rows (and the nozzle radius too with ``design_nozzle``),
the valve timing free per bin, sum_i p_i U_i maximised, warm from the site design's solves;
each bin's schedule at its design is verified by the simulator (``design_nlp/<key>/``) and
the result is design.json's ``design_nlp`` and a line of report.md, beside the site design
(which it does not replace). The spring's neutral is not designed: the default hull (the
BEM body built for the tank's water at the neutral, ``default_tank``) refuses another.
Files (:func:`run_site_study`): ``scatter.csv``, ``bins.csv``, ``design.json``,
``report.md`` and its figures (:mod:`studies.site_report`), the sweep under
``adjustable/``, the designs under ``continuation/c_t_<c>/`` (or with ``inner`` ``sweep`` the
sweeps under ``designs/c_t_<c>/``), the irregular realisations, one file per bin,
under ``irregular/``, and the NLP's schedules under ``design_nlp/``.
"""
from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from wave_actuator_ocp.models.errors import InputError, check_int, check_number
from wave_actuator_ocp.models.scatter import CALM_HM0_M, ScatterDiagram, \
    default_edges, scatter_diagram
from wave_actuator_ocp.models.site import DEFAULT_GAMMA, SiteRecord, read_site

from .site_bins import bin_key, sea_bins, site_mean
from .study import SeaPoint, Study

if TYPE_CHECKING:  # pragma: no cover
    from .site_irregular import IrregularResult

#: Default bin sizes of the site study: 1 m x 2 s (IEC TS 62600-101's 0.5 m x 1 s are
#: ``hm0_step_m=0.5, te_step_s=1.0``: four times the solves).
HM0_STEP_M, TE_STEP_S = 1.0, 2.0
#: A design is a spring rounded to this many significant digits (N/m).
DESIGN_DIGITS = 3
#: The design search spans the bins' own springs widened by this, decades of c_t.
SEARCH_MARGIN_DECADES = 0.3
#: Tolerance of the design search, decades of c_t (4.7 %: near its optimum the site mean is
#: flat in c_t, 0.07 % lower 5 % away on a test site).
SEARCH_XATOL_DECADES = 0.02
#: The search's value of a design that is not solved in every bin (-U, m/s: below any speed).
UNSOLVED_PENALTY = 1.0e3
#: Most evaluations of the design search (each a sweep over every sea bin).
SEARCH_MAX_EVALUATIONS = 12
#: The paper's spring (its Table 1), N/m: the paper's design applied to the site.
PAPER_SPRING_N_M = 20.0
#: Speed of the availability figure: the share of the counted hours at or above it, m/s.
AVAILABILITY_SPEED_M_S = 0.1
#: A bin's speed U_i(c) above its free-spring optimum U_i* by more than this (relative; the
#: polish's tolerance with a margin) is a local optimum of the free-spring solve.
LOCAL_RTOL = 1e-4
#: Record length of each irregular realisation of a bin (after its ramp and pilot), s, and
#: the range allowed.
IRREGULAR_DURATION_S = 600.0
IRREGULAR_DURATION_RANGE_S = (60.0, 7200.0)
#: How a design's bins are solved (:class:`SiteSettings` ``inner``).
INNER_SOLVES = ("continuation", "sweep")
#: Range of the number of irregular realisations per bin and spring.
IRREGULAR_SEEDS_RANGE = (1, 20)


@dataclass(frozen=True)
class SiteSettings:
    """The site study's settings (validated; every number through :mod:`models.errors`).

    ``hm0_step_m`` (m), ``te_step_s`` (s) bin sizes; ``calm_hm0_m`` (m) the calm threshold;
    ``period`` the buoy period read (``dpd`` T_p or ``apd`` T_m02) and ``gamma`` the JONSWAP
    shape turning it into T_e; ``intervals`` of the periodic OCP; ``c_t_max`` (N/m) the
    spring's upper bound; ``timeout_s`` (s) per solve; ``paper_design`` whether the paper's
    spring (20 N/m) is applied to the site too (a soft spring's orbits are slow);
    ``irregular`` whether the bins' irregular realisations are simulated (module text),
    ``irregular_duration_s`` (s) the record length of each, ``irregular_seeds`` how many per
    bin and spring; ``design_nlp`` whether the multi-scenario NLP is solved from the site
    design (:mod:`studies.site_nlp`), ``design_nozzle`` whether it shares and designs the
    nozzle radius too (the NLP is then solved whatever ``design_nlp`` says); ``inner`` how
    a design's bins are solved: ``continuation`` (default) each bin's polished OCP continued
    in c_t from its own optimum and verified (:mod:`studies.site_continuation`, under
    ``continuation/``), ``sweep`` a full solve of every bin (a sweep under ``designs/``).
    None of the last three changes the adjustable sweep (:data:`RESUMABLE_SETTINGS`).
    """

    hm0_step_m: float = HM0_STEP_M
    te_step_s: float = TE_STEP_S
    calm_hm0_m: float = CALM_HM0_M
    period: str = "dpd"
    gamma: float = DEFAULT_GAMMA
    intervals: int = 40
    c_t_max: float = 5.0e7
    timeout_s: float = 300.0
    paper_design: bool = True
    irregular: bool = True
    irregular_duration_s: float = IRREGULAR_DURATION_S
    irregular_seeds: int = 1
    design_nlp: bool = False
    design_nozzle: bool = False
    inner: str = "continuation"

    def __post_init__(self) -> None:
        check_number("hm0_step_m", self.hm0_step_m, 0.05, 10.0)
        check_number("te_step_s", self.te_step_s, 0.1, 20.0)
        check_number("calm_hm0_m", self.calm_hm0_m, 0.0, 5.0)
        check_int("intervals", self.intervals, 8, 400)
        if self.intervals % 2:
            raise InputError("intervals", "even", self.intervals)
        check_number("c_t_max", self.c_t_max, 1.0, 1e10)
        check_number("timeout_s", self.timeout_s, 1.0, 1e6)
        if not isinstance(self.paper_design, bool):
            raise InputError("paper_design", "true or false", self.paper_design)
        if not isinstance(self.irregular, bool):
            raise InputError("irregular", "true or false", self.irregular)
        check_number("irregular_duration_s", self.irregular_duration_s,
                     *IRREGULAR_DURATION_RANGE_S)
        check_int("irregular_seeds", self.irregular_seeds, *IRREGULAR_SEEDS_RANGE)
        for name in ("design_nlp", "design_nozzle"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(name, "true or false", getattr(self, name))
        if self.inner not in INNER_SOLVES:
            raise InputError("inner", " or ".join(INNER_SOLVES), self.inner)

    @property
    def runs_nlp(self) -> bool:
        """True if the multi-scenario NLP is solved (``design_nlp`` or ``design_nozzle``)."""
        return self.design_nlp or self.design_nozzle


@dataclass
class Design:
    """One spring applied to the whole site: its bins' speeds and the site's figures."""

    name: str
    c_t_N_m: float
    speeds: dict[str, float]  #: bin key -> U_i(c), m/s (NaN: not solved)
    statuses: dict[str, str]
    site_mean_m_s: float = math.nan
    missing: list[str] = field(default_factory=list)
    #: bin key -> how it was solved (``continuation``, ``full solve``, ``sweep``)
    methods: dict[str, str] = field(default_factory=dict)
    #: the folder of the bins' schedules (relative to the study's)
    folder: str = ""
    #: a design left unsolved in some bins because it cannot beat the best design: the site
    #: mean it would have at most (its solved bins' p U plus the others' free-spring U*, m/s)
    site_mean_bound_m_s: float = math.nan

    def as_dict(self) -> dict:
        counts: dict[str, int] = {}
        for m in self.methods.values():
            counts[m] = counts.get(m, 0) + 1
        return {"name": self.name, "c_t_N_m": self.c_t_N_m,
                "site_mean_speed_m_s": _num(self.site_mean_m_s),
                "range_km_per_day": _num(self.site_mean_m_s * 86.4),
                "missing_bins": self.missing, "folder": self.folder,
                "bins_solved_by": counts,
                "site_mean_upper_bound_m_s": _num(self.site_mean_bound_m_s)}


def _num(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def design_spring(c: float) -> float:
    """A spring a builder orders: ``c`` (N/m) to :data:`DESIGN_DIGITS` significant digits."""
    if not c > 0:
        return float(c)
    return float(f"{c:.{DESIGN_DIGITS - 1}e}")


def design_folder(out: Path, c: float) -> Path:
    """The sweep folder of the design ``c`` (N/m, a :func:`design_spring`) under ``out``."""
    return Path(out) / "designs" / f"c_t_{c:.{DESIGN_DIGITS - 1}e}"


def bin_study(diagram: ScatterDiagram, settings: SiteSettings, c_t: float | None,
              name: str, keys: set[str] | None = None) -> Study:
    """The regular-wave study of the sea bins (those of ``keys`` only, when given): each its
    energy-equivalent regular wave (H_m0 / sqrt 2, f = 1 / T_e, head seas); the spring free
    in [0, c_t_max] (``c_t`` None) or fixed at ``c_t`` (N/m)."""
    points = tuple(SeaPoint(height_m=b.regular_height_m, frequency_hz=1.0 / b.te_s,
                            label=bin_key(i), digits=6)
                   for i, b in enumerate(sea_bins(diagram))
                   if keys is None or bin_key(i) in keys)
    if not points:
        raise InputError("record", "at least one sea bin that is not calm, breaking or out "
                         "of range")
    bounds = [0.0, settings.c_t_max] if c_t is None else [c_t, c_t]
    return Study(name=name, sea_points=points).with_overrides(
        intervals=settings.intervals, c_t_bounds=bounds)


def _solved_speeds(rows: list[dict]) -> tuple[dict[str, float], dict[str, str], dict]:
    """(speed, status, c_t) per key of a sweep's rows: the cruise speed of an ``optimal``,
    verified row, else NaN."""
    speeds, statuses, springs = {}, {}, {}
    for r in rows:
        ok = r["status"] == "optimal" and bool(r["verified"])
        speeds[r["key"]] = float(r["cruise_speed_m_s"]) if ok else math.nan
        statuses[r["key"]] = r["status"] if ok or r["status"] != "optimal" else "unverified"
        springs[r["key"]] = float(r["c_t_N_m"]) if ok else math.nan
    return speeds, statuses, springs


class _Runner:
    """Runs (or resumes) the sweeps of a site study and keeps the designs evaluated."""

    def __init__(self, diagram: ScatterDiagram, settings: SiteSettings, out: Path,
                 workers: int | None, dask: str | None, progress: bool,
                 retry_failed: bool = False) -> None:
        self.diagram, self.settings, self.out = diagram, settings, out
        self.workers, self.dask, self.progress = workers, dask, progress
        self.retry_failed = retry_failed
        self.designs: dict[float, Design] = {}
        self.solve_s = 0.0
        #: the bins' continuation in c_t (``inner`` continuation; set after the adjustable
        #: sweep) and the executor its checks run on (opened at its first design)
        self.continuation = None
        self.tolerance = 0.0
        #: bin key -> its free-spring optimum U_i* (m/s; the bound of a dominated design)
        self.free: dict[str, float] = {}
        self._stack = contextlib.ExitStack()
        self._executor = None
        #: designs the study may evaluate (the search's most, the bins', the most frequent
        #: bin's, the paper's) and the wall times of those solved this run, s
        self.planned = SEARCH_MAX_EVALUATIONS + len(sea_bins(diagram)) + 1 \
            + int(settings.paper_design)
        self._solved_s: list[float] = []

    def _eta(self, n: int) -> str:
        """``, ETA at most ...`` from the designs solved this run (their mean wall time)
        times the designs that may remain after the ``n``-th; empty before the first."""
        if not self._solved_s:
            return ""
        left = max(self.planned, n) - n + 1
        eta = left * sum(self._solved_s) / len(self._solved_s)
        return f", ETA at most {eta / 60.0:.0f} min"

    def close(self) -> None:
        """Stop the executor of the continued designs' checks."""
        self._stack.close()
        self._executor = None

    def executor(self):
        from .executors import open_executor  # noqa: PLC0415
        if self._executor is None:
            self._executor, _ = self._stack.enter_context(open_executor(self.workers,
                                                                        self.dask))
        return self._executor

    def sweep(self, study: Study, folder: Path) -> list[dict]:
        from .matrix import read_matrix  # noqa: PLC0415
        from .sweep import run_sweep  # noqa: PLC0415
        t0 = time.perf_counter()
        run_sweep(study, folder, workers=self.workers, dask=self.dask,
                  progress=self.progress, timeout_s=self.settings.timeout_s,
                  retry_failed=self.retry_failed)
        self.solve_s += time.perf_counter() - t0
        return read_matrix(folder / "matrix.csv")

    def design(self, c: float, name: str, may_bound: bool = False,
               fallback: bool = True) -> Design:
        """The design ``c`` (N/m) evaluated (or read back); ``may_bound``: bins the
        continuation does not reach are not solved in full when the design cannot beat the
        best one so far (:meth:`_dominated`); ``fallback`` False: never solved in full
        (they stay unsolved, their statuses kept)."""
        c = design_spring(c)
        if c in self.designs:
            d = self.designs[c]
            if name not in d.name.split(", "):
                d.name = f"{d.name}, {name}"
            return d
        if self.progress:
            n = len(self.designs) + 1
            print(f"site: design {n} of at most {max(self.planned, n)}: c_t = {c:.3g} N/m "
                  f"({name}), {len(sea_bins(self.diagram))} bins{self._eta(n)}", flush=True)
        t0 = time.perf_counter()
        if self.continuation is not None:
            from .site_continuation import design_folder as continued  # noqa: PLC0415
            speeds, statuses, methods, solved_now, bound = self._continued(c, may_bound,
                                                                           fallback)
            folder = continued(self.out, c, DESIGN_DIGITS)
        else:
            folder = design_folder(self.out, c)
            rows = self.sweep(bin_study(self.diagram, self.settings, c, "site_design"),
                              folder)
            speeds, statuses, _ = _solved_speeds(rows)
            methods, solved_now, bound = {k: "sweep" for k in speeds}, True, math.nan
        if solved_now:  # not read back: counts in the ETA
            self._solved_s.append(time.perf_counter() - t0)
        mean, missing = site_mean(self.diagram, speeds)
        d = Design(name, c, speeds, statuses, mean, missing, methods,
                   str(folder.relative_to(self.out)), bound)
        self.designs[c] = d
        return d


    def _add_starts(self, folder: Path) -> None:
        """The polishes of the verified full solves in the sweep ``folder`` (a design's
        fallback): starts of the continuation for later designs."""
        from .matrix import read_matrix  # noqa: PLC0415
        from .site_nlp import folder_problems  # noqa: PLC0415
        if not (folder / "matrix.csv").is_file():
            return
        ok = {r["key"] for r in read_matrix(folder / "matrix.csv")
              if r["status"] == "optimal" and bool(r["verified"])}
        study = bin_study(self.diagram, self.settings, None, "site_adjustable")
        problems, _ = folder_problems(self.diagram, study, folder, False)
        for pb in problems:
            if pb.key in ok:
                self.continuation.add(pb)

    def _full_solves(self, c: float, folder: Path, bins: dict[str, dict],
                     keys: set[str]) -> None:
        """The bins ``keys`` of the design ``c`` solved in full (a sweep of them,
        :func:`studies.site_continuation.fallback_folder`), their entries of ``bins``
        replaced (the earlier attempt kept under ``before``); each solve a start of the
        continuation for later designs."""
        from . import site_continuation as sc  # noqa: PLC0415
        from .matrix import read_matrix  # noqa: PLC0415
        done: dict[str, tuple[float, str, str]] = {}  # solved in full before, at this design
        for old in sc.fallback_folders(folder):
            if (old / "matrix.csv").is_file():
                sp, st, _ = _solved_speeds(read_matrix(old / "matrix.csv"))
                done.update({k: (sp[k], st[k], old.name) for k in sp
                             if k in keys and math.isfinite(sp[k])})
        todo = set(keys) - set(done)
        if todo:
            where = sc.fallback_folder(folder, todo)
            rows = self.sweep(bin_study(self.diagram, self.settings, c, "site_design", todo),
                              where)
            self._add_starts(where)
            sp, st, _ = _solved_speeds(rows)
            done.update({k: (sp.get(k, math.nan), st.get(k, "not solved"), where.name)
                         for k in todo})
        method = sc.FULL_SOLVE
        for k in keys:
            before = {x: v for x, v in bins[k].items() if x != "before"}
            u, status, name = done[k]
            bins[k] = {"U_m_s": _num(u), "status": status, "method": method, "folder": name,
                       "before": before}

    def bound_unsolved(self) -> None:
        """Each bin's design left without a site mean (bins whose solves failed or were not
        checked) gets the most it could reach (:meth:`_dominated`) when that is below the best
        design's site mean: it cannot be the site design whatever its missing bins give."""
        for d in self.designs.values():
            if math.isfinite(d.site_mean_m_s) or math.isfinite(d.site_mean_bound_m_s) \
                    or "bin" not in d.name:
                continue
            bins = {k: {"U_m_s": u if math.isfinite(u) else None} for k, u in d.speeds.items()}
            d.site_mean_bound_m_s = self._dominated(d.c_t_N_m, bins)

    def _dominated(self, c: float, bins: dict[str, dict]) -> float:
        """The most the design ``c`` could reach, when that is below the best design's site
        mean so far (else NaN): its bins' speeds where they are solved, each other bin's
        free-spring optimum U_i* (the adjustable figure, the best found for it: no fixed
        spring did better in any design evaluated) elsewhere, calms at 0."""
        best = max((d.site_mean_m_s for d in self.designs.values()
                    if math.isfinite(d.site_mean_m_s)), default=math.nan)
        if not math.isfinite(best):
            return math.nan
        total = 0.0
        for i, b in enumerate(sea_bins(self.diagram)):
            k = bin_key(i)
            u = bins[k]["U_m_s"]
            if u is None:
                found = [d.speeds.get(k, math.nan) for d in self.designs.values()]
                u = max([self.free.get(k, math.nan)] + [x for x in found if math.isfinite(x)])
            if not math.isfinite(u):
                return math.nan
            total += b.probability * u
        return total if total < best else math.nan

    def _continued(self, c: float, may_bound: bool = False, fallback: bool = True
                   ) -> tuple[dict[str, float], dict[str, str], dict[str, str], bool, float]:
        """(speed, status, method) per bin of the design ``c`` by continuation, whether
        it was solved now and the bound of a dominated design (:meth:`_dominated`; NaN)
        (:mod:`studies.site_continuation`): read from its record, else solved, the bins it
        did not give solved in full by a sweep of them, and the record written."""
        from . import site_continuation as sc  # noqa: PLC0415
        folder = sc.design_folder(self.out, c, DESIGN_DIGITS)
        rec = sc.read_record(folder)
        keys = [bin_key(i) for i in range(len(sea_bins(self.diagram)))]
        redo = rec is None or set(rec["bins"]) != set(keys) or (
            self.retry_failed and any(v.get("U_m_s") is None for v in rec["bins"].values()))
        if redo:
            t0 = time.perf_counter()
            bins = sc.continue_design(self.continuation, keys, c, folder, self.tolerance,
                                      self.executor(), self.settings.timeout_s)
            failed = {k for k, v in bins.items() if v["U_m_s"] is None}
            bound = self._dominated(c, bins) if failed and may_bound else math.nan
            if math.isfinite(bound):
                if self.progress:
                    print(f"site: c_t = {c:.3g} N/m: {len(failed)} bins not given by the "
                          f"continuation; not solved in full: the design reaches at most "
                          f"{bound:.5f} m/s, below the best so far", flush=True)
                for k in failed:
                    bins[k] = {"U_m_s": None, "status": "dominated", "method": "continuation",
                               "before": bins[k]}
                failed = set()
            if failed and fallback:
                if self.progress:
                    print(f"site: c_t = {c:.3g} N/m: {len(failed)} bins not given by the "
                          f"continuation ({', '.join(sorted(failed))}), solved in full",
                          flush=True)
                self._full_solves(c, folder, bins, failed)
            self.solve_s += time.perf_counter() - t0
            sc.write_record(folder, c, bins, time.perf_counter() - t0, bound)
            rec = sc.read_record(folder)
            if self.progress:
                done = sum(v["U_m_s"] is not None for v in bins.values())
                print(f"site: c_t = {c:.3g} N/m: {done}/{len(keys)} bins verified in "
                      f"{time.perf_counter() - t0:.0f} s", flush=True)
        speeds = {k: math.nan if v.get("U_m_s") is None else float(v["U_m_s"])
                  for k, v in rec["bins"].items()}
        statuses = {k: _status_with_checks(v) for k, v in rec["bins"].items()}
        methods = {k: str(v.get("method", "continuation")) for k, v in rec["bins"].items()}
        bound = rec.get("site_mean_upper_bound_m_s")
        return speeds, statuses, methods, redo, math.nan if bound is None else float(bound)


def _status_with_checks(rec: dict) -> str:
    """A continued bin's status, an unverified one with the checks it failed
    (``unverified (hull_contents, mean_thrust)``)."""
    status = str(rec.get("status", "not solved"))
    msg = str(rec.get("message", ""))
    prefix = "verification failed: "
    if status == "unverified" and msg.startswith(prefix):
        return f"unverified ({msg[len(prefix):]})"
    return status


@dataclass
class SiteResult:
    """A site study: the diagram, the adjustable spring's bins, every design evaluated."""

    record: SiteRecord
    diagram: ScatterDiagram
    adjustable: dict[str, float]  #: bin key -> U_i*, m/s
    adjustable_springs: dict[str, float]  #: bin key -> c_t,i*, N/m
    adjustable_statuses: dict[str, str]
    adjustable_mean_m_s: float
    designs: list[Design]
    site_design: Design | None
    most_frequent: Design | None
    checks: dict
    wall_time_s: float
    #: The bins' irregular figures (:mod:`studies.site_irregular`; None: not simulated)
    irregular: "IrregularResult | None" = None
    #: design.json's ``design_nlp`` (:func:`studies.site_nlp.site_design_nlp`; None: not run)
    design_nlp: dict | None = None

    def design_named(self, name: str) -> Design | None:
        return next((d for d in self.designs if name in d.name.split(", ")), None)


def _search(runner: _Runner, lo: float, hi: float) -> None:
    """Bounded Brent search of f over log10 c in [lo, hi] (a design that is not solved
    everywhere counts as -inf)."""
    from scipy.optimize import minimize_scalar  # noqa: PLC0415

    def neg(logc: float) -> float:  # a design not solved everywhere: worse than any speed
        d = runner.design(10.0 ** logc, "search")
        return -d.site_mean_m_s if math.isfinite(d.site_mean_m_s) else UNSOLVED_PENALTY
    if hi - lo < 1e-9:
        neg(lo)
        return
    minimize_scalar(neg, bounds=(lo, hi), method="bounded",
                    options={"xatol": SEARCH_XATOL_DECADES, "maxiter": SEARCH_MAX_EVALUATIONS})


def run_site_study(record: SiteRecord | str | Path, out: str | Path,
                   settings: SiteSettings = SiteSettings(), workers: int | None = 1,
                   dask: str | None = None, progress: bool = True,
                   retry_failed: bool = False) -> SiteResult:
    """The site study of ``record`` (module text) into ``out``; resumes what is there.

    Parameters
    ----------
    record : SiteRecord or path
        The site (a buoy's NDBC file or an occurrence table, :func:`models.site.read_site`).
    out : path
        Output folder (the sweeps under it are resumed on a second run).
    settings : SiteSettings
        Bins, periods, OCP intervals, spring bound, time limit per solve.
    workers, dask
        Where the sweeps run (:func:`studies.sweep.run_sweep`).
    retry_failed : bool
        Solve again the bins whose solve failed or timed out in an earlier run (a resumed
        study keeps them otherwise, as a sweep does), and simulate again their irregular
        realisations that failed.
    """
    t0 = time.perf_counter()
    if not isinstance(settings, SiteSettings):
        raise InputError("settings", "a SiteSettings", type(settings).__name__)
    if not isinstance(record, SiteRecord):
        record = read_site(record, settings.period, settings.gamma)
    he = default_edges(record.hm0_m, settings.hm0_step_m)
    te = default_edges(record.te_s, settings.te_step_s)
    diagram = scatter_diagram(record, he, te, settings.calm_hm0_m)
    out = Path(out)
    from .executors import check_executor  # noqa: PLC0415
    check_executor(workers, dask)  # before the folder is claimed
    from wave_actuator_ocp.result_dir import hold_lock, run_scope  # noqa: PLC0415
    with run_scope():
        claim_site_folder(out, diagram, settings)
        hold_lock(out, "site study")  # one run per folder: a second is refused (one line)
        return _run(record, diagram, settings, out, workers, dask, progress, retry_failed, t0)


def _run(record: SiteRecord, diagram: ScatterDiagram, settings: SiteSettings, out: Path,
         workers: int | None, dask: str | None, progress: bool, retry_failed: bool,
         t0: float) -> SiteResult:
    runner = _Runner(diagram, settings, out, workers, dask, progress, retry_failed)
    if progress:
        print(f"site: {len(sea_bins(diagram))} sea bins, {record.total_hours:.0f} h "
              f"({diagram.hours_counted:.0f} h counted); the adjustable spring first",
              flush=True)
    adjustable_study = bin_study(diagram, settings, None, "site_adjustable")
    try:
        return _designs(runner, record, diagram, adjustable_study, t0)
    finally:
        runner.close()


def _designs(runner: _Runner, record: SiteRecord, diagram: ScatterDiagram,
             adjustable_study: Study, t0: float) -> SiteResult:
    """The adjustable sweep, the designs, the NLP and the irregular figures of a site study
    (:func:`run_site_study`)."""
    settings, out, progress = runner.settings, runner.out, runner.progress
    workers, dask, retry_failed = runner.workers, runner.dask, runner.retry_failed
    rows = runner.sweep(adjustable_study, out / "adjustable")
    adj, adj_status, adj_c = _solved_speeds(rows)
    adj_mean, _ = site_mean(diagram, adj)
    bins = sea_bins(diagram)
    if settings.inner == "continuation":
        from .site_continuation import SpringContinuation  # noqa: PLC0415
        from .site_nlp import folder_problems  # noqa: PLC0415
        problems, _ = folder_problems(diagram, adjustable_study, out / "adjustable", False)
        solved = {k for k, u in adj.items() if math.isfinite(u)}
        runner.continuation = SpringContinuation([pb for pb in problems if pb.key in solved])
        runner.tolerance = adjustable_study.tolerance
        from .site_continuation import FOLDER, fallback_folders  # noqa: PLC0415
        for d in sorted((out / FOLDER).glob("c_t_*")) if (out / FOLDER).is_dir() else []:
            for where in fallback_folders(d):  # an earlier run's full solves: starts too
                runner._add_starts(where)
        runner.free = dict(adj)
    own = [c for c in adj_c.values() if math.isfinite(c) and c > 0]
    if own:
        lo = math.log10(min(own)) - SEARCH_MARGIN_DECADES
        hi = min(math.log10(max(own)) + SEARCH_MARGIN_DECADES, math.log10(settings.c_t_max))
        _search(runner, lo, hi)
    for i, _ in enumerate(bins):  # every bin's own spring, applied to the whole site
        c = adj_c[bin_key(i)]
        if math.isfinite(c) and c > 0:
            runner.design(c, f"{bin_key(i)}'s design", may_bound=True)
    frequent = max(range(len(bins)), key=lambda i: bins[i].hours)
    c_freq = adj_c[bin_key(frequent)]
    most = runner.design(c_freq, "most frequent bin's design") if math.isfinite(c_freq) \
        and c_freq > 0 else None
    if settings.paper_design:
        # its continued schedules are checked, its misses not solved in full: a spring
        # this soft has slow orbits (a check ~90 s, a full solve to the time limit)
        runner.design(PAPER_SPRING_N_M, "the paper's design", fallback=False)
    runner.bound_unsolved()
    designs = sorted(runner.designs.values(), key=lambda d: d.c_t_N_m)
    # the adjustable spring's speed of a bin is the best found for it: a fixed spring that beat
    # the free-spring solve is a spring the adjustable boat may choose (that solve was a local
    # optimum, named in the checks)
    free = dict(adj)
    for k in adj:
        for d in designs:
            u = d.speeds.get(k, math.nan)
            if math.isfinite(u) and (not math.isfinite(adj[k]) or u > adj[k]):
                adj[k], adj_c[k], adj_status[k] = u, d.c_t_N_m, "optimal"
    adj_mean, _ = site_mean(diagram, adj)
    solved = [d for d in designs if math.isfinite(d.site_mean_m_s)]
    best = max(solved, key=lambda d: d.site_mean_m_s) if solved else None
    if best is not None and "site design" not in best.name:
        best.name = f"site design, {best.name}"
    checks = _checks(diagram, free, adj, adj_mean, designs, best)
    runner.close()
    nlp = None
    if settings.runs_nlp:
        from .site_nlp import site_design_nlp  # noqa: PLC0415
        c_best = None if best is None else best.c_t_N_m
        starts = None
        if runner.continuation is not None and c_best is not None:
            starts = _continued_problems(runner.continuation,
                                         [bin_key(i) for i in range(len(bins))], c_best,
                                         settings.design_nozzle)
        nlp = site_design_nlp(diagram, adjustable_study, out, c_best,
                              None if c_best is None else design_folder(out, c_best),
                              settings.design_nozzle, progress, starts)
    irregular = None
    if settings.irregular:
        from .site_irregular import run_irregular  # noqa: PLC0415
        irregular = run_irregular(diagram, out, adjustable_study, adj, adj_c, adj_status,
                                  None if best is None else best.c_t_N_m,
                                  settings.irregular_duration_s, settings.irregular_seeds,
                                  settings.gamma, settings.timeout_s, workers, dask, progress,
                                  retry_failed)
    return SiteResult(record, diagram, adj, adj_c, adj_status, adj_mean, designs, best, most,
                      checks, time.perf_counter() - t0, irregular, nlp)


def _continued_problems(cont, keys: list[str], c: float, design_nozzle: bool):
    """(the bins' problems at the spring ``c`` (N/m) from the continuation, the bins it does
    not give): the multi-scenario NLP's start (the radius free in the OCP's nozzle bounds when
    ``design_nozzle``)."""
    from dataclasses import replace  # noqa: PLC0415

    from .site_nlp import bin_problem  # noqa: PLC0415
    problems, missing = [], []
    for key in keys:
        sol, info = cont.solve(key, c)
        pb = info.get("problem")
        if sol is None:
            missing.append(key)
        elif design_nozzle:
            problems.append(bin_problem(key, pb.probability, pb.boat, pb.sea, pb.config, pb.nlp,
                                        sol, pb.decisions.c_t_bounds,
                                        pb.config.nozzle_bounds))
        else:
            problems.append(replace(pb, sol=sol))
    return problems, missing


#: The file that names the site a study's folder holds (its digest): a rerun of another
#: record or other bin/solver settings into it is refused instead of resumed.
SITE_FILE = "site.json"
#: Settings that do not change what a folder's solves are (a rerun may change them).
RESUMABLE_SETTINGS = ("timeout_s", "paper_design", "irregular", "irregular_duration_s",
                      "irregular_seeds", "design_nlp", "design_nozzle", "inner")


def site_digest(diagram: ScatterDiagram, settings: SiteSettings) -> str:
    """SHA-256 of the counted bins (edges, representatives, hours) and the settings that
    define the solves."""
    import hashlib
    import json
    from dataclasses import asdict
    bins = [[b.status, b.hm0_lo_m, b.hm0_hi_m, b.te_lo_s, b.te_hi_s, b.hm0_m, b.te_s, b.hours]
            for b in diagram.bins]
    st = {k: v for k, v in asdict(settings).items() if k not in RESUMABLE_SETTINGS}
    text = json.dumps({"bins": bins, "settings": st}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def claim_site_folder(out: Path, diagram: ScatterDiagram, settings: SiteSettings) -> None:
    """Write :data:`SITE_FILE` into a new folder; refuse (InputError) a folder that holds
    another site's, or another command's results (a ``run.json``)."""
    import json
    from wave_actuator_ocp.jsonio import read_json_or_none
    from wave_actuator_ocp.result_dir import atomic_write
    digest = site_digest(diagram, settings)
    path = out / SITE_FILE
    old = read_json_or_none(path) if path.exists() else None
    if old is not None:
        if old.get("digest") != digest:
            raise InputError("out", "a new folder or one of this site record and these bin "
                             "and solver settings (it holds another site's study)", str(out))
        return
    if (out / "run.json").exists():
        raise InputError("out", "a new folder or a site study's (it holds another "
                         "command's run)", str(out))
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(path, json.dumps({"kind": "site study", "digest": digest}, indent=1) + "\n")


def _checks(diagram: ScatterDiagram, free: dict[str, float], adj: dict[str, float],
            adj_mean: float, designs: list[Design], best: Design | None) -> dict:
    """The site study's claims, each measured: the site design at least every bin's design,
    at most the adjustable spring; bins whose free-spring solve (``free``) ended below a fixed
    spring (a local optimum; the adjustable figure ``adj`` takes the better)."""
    bin_designs = [d for d in designs if "design" in d.name and "bin" in d.name]
    local = sorted({k for d in designs for k, u in d.speeds.items()
                    if math.isfinite(u) and math.isfinite(free.get(k, math.nan))
                    and u > free[k] * (1.0 + LOCAL_RTOL)})
    out = {"probability_sum": sum(b.probability for b in diagram.bins if b.counted),
           "bins_local_free_spring": local}
    if best is not None:
        others = [d.site_mean_m_s if math.isfinite(d.site_mean_m_s) else d.site_mean_bound_m_s
                  for d in bin_designs]
        others = [u for u in others if math.isfinite(u)]
        out["site_at_least_every_bin_design"] = all(best.site_mean_m_s >= u for u in others)
        out["bin_designs_by_bound"] = sorted(d.name for d in bin_designs
                                             if not math.isfinite(d.site_mean_m_s)
                                             and math.isfinite(d.site_mean_bound_m_s))
        out["bin_designs_unsolved"] = sorted(d.name for d in bin_designs
                                             if not math.isfinite(d.site_mean_m_s)
                                             and not math.isfinite(d.site_mean_bound_m_s))
        out["site_at_most_adjustable"] = bool(math.isfinite(adj_mean)
                                              and best.site_mean_m_s
                                              <= adj_mean * (1.0 + LOCAL_RTOL))
        out["gap_to_adjustable_pct"] = _num(100.0 * (adj_mean / best.site_mean_m_s - 1.0))
        solved = [d.site_mean_m_s for d in bin_designs if math.isfinite(d.site_mean_m_s)]
        worst = min(solved) if solved else math.nan  # of the site means (a bound is no figure)
        out["gain_over_worst_bin_design_pct"] = _num(100.0 * (best.site_mean_m_s / worst - 1.0))
    return out


# the files as data: studies.site_files (bins.csv's rows, design.json's record)
__all__ = ["SiteSettings", "SiteResult", "Design", "run_site_study", "site_mean", "bin_study",
           "design_spring", "design_folder"]
