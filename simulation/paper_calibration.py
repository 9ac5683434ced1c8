"""Calibration of the paper's drag area on Case 2 and prediction of Cases 1, 3, 4
(docs/model.md §4a).

C = c_d A_wl + c_f A_wt (m^2) enters only V_drag = sqrt(2 F_r / (rho C)) (Eq. 26), so the
cruise speed scales as C^(-1/2) and the calibration is closed-form: one run at C = 1 m^2 gives
C_2 = (U_unit / 6.098)^2. c_f is the ITTC-57 line at each case's forcing speed and A_wt the
Mumford wetted surface, so c_d is the one calibrated number. Nothing else is fitted.
"""
from __future__ import annotations

import math

import sys
from dataclasses import dataclass, field
from functools import lru_cache

from scipy.optimize import brentq

from wave_actuator_ocp.models.paper_cases import PAPER_CASES, PaperCase
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.resistance import friction_coefficient

from .paper import PaperReading, PaperResult, simulate_paper

CALIBRATION_CASE = 2
MAX_FIXED_POINT = 12  #: bracketing steps (x1.5) of the ``forcing = cruise`` fixed point
DIVERGED_SPEED = 40.0  #: m/s; no fixed point below this is reported as not converged
MIN_FIXED_POINT_SPEED = 0.05  #: m/s; the lower end of the bracket search


def friction_area(boat: Boat, speed: float) -> float:
    """c_f A_wt, m^2: ITTC-57 at speed (m/s) times the Mumford wetted surface."""
    return float(friction_coefficient(boat, speed)) * boat.hull.wetted_surface(boat.water)


def drag_area(boat: Boat, c_d: float, speed: float) -> float:
    """C = c_d A_wl + c_f(speed) A_wt, m^2."""
    return c_d * boat.hull.waterplane_area(boat.water) + friction_area(boat, speed)


@dataclass(frozen=True)
class Calibration:
    """c_d from Case 2's published cruise speed under one reading."""

    c_d: float  #: form-drag coefficient on A_wl, -
    drag_area_case2: float  #: C of Case 2, m^2
    friction_area_case2: float  #: c_f A_wt at Case 2's forcing speed, m^2
    forcing_speed_case2: float  #: m/s
    target_m_s: float  #: 6.098


def _forcing_speed(case: PaperCase, reading: PaperReading) -> float:
    if reading.forcing == "cruise" and case.number == CALIBRATION_CASE:
        return case.cruise_speed_m_s  # self-consistent by construction once calibrated
    return case.initial_speed


def _run(case: PaperCase, reading: PaperReading, speed0: float, area: float) -> PaperResult:
    """One run; a non-positive C (c_d calibrated below -c_f A_wt / A_wl) runs at C = 1 m^2
    (only V_drag depends on C) and the caller reports no cruise speed."""
    return simulate_paper(case.paper_boat, case.sea, reading, speed0,
                          drag_area=area if area > 0.0 else 1.0,
                          counted_cycles=case.counted_cycles)


@lru_cache(maxsize=64)
def calibrate(reading: PaperReading = PaperReading()) -> Calibration:
    """Closed-form calibration of c_d on Case 2 (one run at C = 1 m^2)."""
    case = PAPER_CASES[CALIBRATION_CASE]
    u0 = _forcing_speed(case, reading)
    unit = _run(case, reading, u0, 1.0).cruise_speed
    boat = case.paper_boat
    c2 = (unit / case.cruise_speed_m_s) ** 2
    fa = friction_area(boat, case.initial_speed)
    c_d = (c2 - fa) / boat.hull.waterplane_area(boat.water)
    return Calibration(c_d, c2, fa, u0, case.cruise_speed_m_s)


def drag_area_for(boat: Boat, speed0: float, reading: PaperReading | None = None) -> float:
    """C for any run: c_d calibrated on Case 2 under ``reading``, c_f at ``speed0``, m^2."""
    return drag_area(boat, calibrate(reading or PaperReading()).c_d, speed0)


@dataclass
class CaseRun:
    """One case under one reading, with the calibrated drag area."""

    case: PaperCase
    result: PaperResult
    drag_area: float  #: m^2
    forcing_speed: float  #: speed at which omega_e is evaluated, m/s
    converged: bool = True  #: the ``cruise`` fixed point (always True for ``initial``)
    iterations: int = 1
    history: list[float] = field(default_factory=list)  #: forcing speeds tried, m/s

    @property
    def valid_area(self) -> bool:
        """False when the calibrated c_d gives C <= 0 for this case (no cruise speed)."""
        return self.drag_area > 0.0

    @property
    def cruise_speed(self) -> float:
        """Mean of the per-cycle Mean V_drag, m/s (NaN when C <= 0)."""
        return self.result.cruise_speed if self.valid_area else float("nan")

    @property
    def cruise_error_pct(self) -> float:
        """(model - paper) / paper, %."""
        return 100.0 * (self.cruise_speed / self.case.cruise_speed_m_s - 1.0)

    @property
    def eta_error_pts(self) -> float:
        """model - paper efficiency, percentage points."""
        return 100.0 * self.result.eta - self.case.efficiency_pct


def run_case(case: PaperCase, reading: PaperReading, cal: Calibration) -> CaseRun:
    """Predict one case; under ``forcing = cruise`` solve U = cruise(U) for the forcing speed."""
    boat = case.paper_boat
    area = drag_area(boat, cal.c_d, case.initial_speed)  # c_f at the case's initial speed
    u = _forcing_speed(case, reading)
    res = _run(case, reading, u, area)
    if reading.forcing == "initial" or case.number == CALIBRATION_CASE or area <= 0.0:
        return CaseRun(case, res, area, u, reading.forcing == "initial" or area > 0.0, 1, [u])
    return _fixed_point(case, reading, area, u, res)


def _fixed_point(case: PaperCase, reading: PaperReading, area: float, u0: float,
                 res0: PaperResult) -> CaseRun:
    """Bracket g(U) = cruise(U) - U from the initial speed, then Brent (xtol 1e-3 m/s)."""
    runs: dict[float, PaperResult] = {u0: res0}

    def g(u: float) -> float:
        if u not in runs:
            runs[u] = _run(case, reading, u, area)
        return runs[u].cruise_speed - u

    lo, g_lo = u0, g(u0)
    step = 1.5 if g_lo > 0 else 1.0 / 1.5
    hi, g_hi = lo, g_lo
    for _ in range(MAX_FIXED_POINT):
        hi = lo * step
        if not MIN_FIXED_POINT_SPEED < hi < DIVERGED_SPEED:
            break
        g_hi = g(hi)
        if g_hi * g_lo <= 0.0:
            break
        lo, g_lo = hi, g_hi
    ok = g_hi * g_lo <= 0.0
    if ok:
        u = brentq(g, min(lo, hi), max(lo, hi), xtol=1e-3, maxiter=30)
        g(u)
    else:
        u = hi if abs(g_hi) < abs(g_lo) else lo
    return CaseRun(case, runs[u], area, u, ok, len(runs), list(runs))


@dataclass
class Reproduction:
    """All four cases under one reading."""

    reading: PaperReading
    calibration: Calibration
    runs: dict[int, CaseRun]


def reproduce(reading: PaperReading = PaperReading(), progress: bool = False,
              label: str = "") -> Reproduction:
    """Calibrate on Case 2 and run Cases 1-4 under ``reading``."""
    if progress:
        print(f"reproduce: paper variant, reading '{label or 'best'}': calibrating the drag "
              "area C on Case 2", file=sys.stderr)
    cal = calibrate(reading)
    runs = {}
    for n, case in PAPER_CASES.items():
        runs[n] = run_case(case, reading, cal)
        if progress:
            r = runs[n]
            if math.isfinite(r.cruise_speed):
                what = (f"cruise speed {r.cruise_speed:.3f} m/s against the paper's "
                        f"{case.cruise_speed_m_s:g} m/s ({r.cruise_error_pct:+.1f} %), "
                        f"eta {100 * r.result.eta:.1f} %")
            else:
                what = "no cruise speed under this reading (no crest with a jet)"
            print(f"reproduce:   case {n} ('{label or 'best'}'): {what}", file=sys.stderr)
    return Reproduction(reading, cal, runs)
