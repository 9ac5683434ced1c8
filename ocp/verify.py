"""Independent check of an exported schedule (or of an optimisation result in memory).

The consistent variant is re-simulated with :mod:`simulation.consistent` (exact orifice law,
events at stops and valve switches; not the collocation equations): the periodic steady state
at the stored speed (mean thrust against R(U), absorbed power, z_t range), the cruise speed
the schedule really gives, and the surge ODE from the initial speed. The paper variant's
crest-mean drag speed is re-evaluated on a fine phase grid (:mod:`ocp.paper_eval`).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wave_actuator_ocp.jsonio import json_default
from wave_actuator_ocp.models import SeaState
from wave_actuator_ocp.models.parameters import Tank, check_speed
from wave_actuator_ocp.models.resistance import resistance

from .objectives import get_objective
from .schedule_io import SchedulePair, read_schedule, schedule_json, schedule_rows

DEFAULT_INITIAL_SPEED = 0.0  #: start of the surge when schedule.json names none: rest, m/s
SETTLE_TOL = 1e-3  #: relative speed change over the last 10 % of the surge run, -


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-12)


SURGE_MAX_S = 3000.0  #: longest surge run, s (a run that has not settled is extended to it)
#: A surge run that has not settled is compared by its extrapolated end only when it spans at
#: least this many linearised time constants (Aitken's extrapolation from the last three
#: tenths of a run of 1-2 time constants misses by tens of per cent); shorter, the reach check
#: (the periodic map from the start speed) decides.
SURGE_MIN_TIME_CONSTANTS = 3.0
#: Largest change of the tank's water, as a share of the hull body's mass, between the
#: orbit's mean plate position and the spring's neutral, for a hull whose BEM body holds the
#: tank's water at the neutral (``hull_contents``): 5 % moves the body's heave natural
#: frequency by about 2.5 %; beyond it the one-way hull model (the hull's motion computed for
#: the body as built) no longer describes the boat.
CONTENTS_TOL = 0.05


def _window_means(t: np.ndarray, u: np.ndarray, duration: float) -> list[float]:
    """Means of the speed over the last three tenths of the run, oldest first."""
    return [float(np.mean(u[(t >= a * duration) & (t < b * duration + 1e-9)]))
            for a, b in ((0.7, 0.8), (0.8, 0.9), (0.9, 1.0))]


def _asymptote(m: list[float]) -> float | None:
    """Aitken's extrapolation of three window means of an exponential approach (the linearised
    surge near a stable equilibrium); None unless they converge geometrically."""
    d1, d2 = m[1] - m[0], m[2] - m[1]
    if d1 == 0.0 or d2 == 0.0 or d1 * d2 < 0.0 or abs(d2) >= abs(d1):
        return None
    return m[2] - d2 * d2 / (d2 - d1)


def _surge(pair: SchedulePair, u0: float, target: float) -> dict:
    """Time-domain surge run from ``u0`` (m/s): 8 linearised time constants at ``target``
    (120-1500 s), extended once (to at most :data:`SURGE_MAX_S`) while the speed still
    changes. ``final_speed_m_s`` is the last period's mean, ``asymptote_m_s`` its Aitken
    extrapolation from the last three tenths (the approach to a stable equilibrium is
    exponential), which the check compares when it exists."""
    from wave_actuator_ocp.simulation.consistent import simulate
    r = float(resistance(pair.boat, max(target, 1e-3)))
    mass = pair.boat.hull.mass * (1.0 + pair.boat.resistance.surge_added_mass_fraction)
    tau = mass * max(target, 1e-3) / max(2.0 * r, 1e-9)  # linearised time constant, s
    duration = float(np.clip(8.0 * tau, 120.0, 1500.0))
    while True:
        sim = simulate(pair.boat, pair.sea, pair.schedule, speed=u0, duration=duration,
                       sample_dt=max(0.05, duration / 6000.0))
        t, speed = sim.t, sim.outputs["speed"]
        last = sim.summary.get("last_period", {})
        final = float(last.get("speed_mean_m_s", speed[-1]))
        means = _window_means(t, speed, duration)
        change = abs(means[2] - means[1]) / max(abs(final), 1e-9)  # drift of the last tenths
        if change < SETTLE_TOL or duration >= SURGE_MAX_S:
            break
        duration = SURGE_MAX_S
    asym = _asymptote(means)
    return {"initial_speed_m_s": u0, "duration_s": duration, "final_speed_m_s": final,
            "asymptote_m_s": asym, "settled": change < SETTLE_TOL,
            "late_relative_change": change, "time_constant_s": tau, "t": t, "speed": speed}


def _cruise_root(pair: SchedulePair, u: float, net_u: float, zt0: float | None = None
                 ) -> tuple[float, str]:
    """The simulator's cruise speed nearest the predicted ``u`` (m/s): the root of
    mean T(U) - R(U) bracketed between u (where it is ``net_u``) and u (1 +- frac) for frac
    = 0.001 %, 0.1 %, 2 %, 20 % (Brent), else the lowest root. Brent's method runs on
    sgn(T) sqrt|T| - sqrt(R): the same roots and signs, almost linear in U."""
    from scipy.optimize import brentq

    from wave_actuator_ocp.simulation.consistent import periodic_steady_state

    from .baseline import rule_cruise_speed

    def root_fn(v: float) -> float:
        # means are exact quadratures: a coarse sample grid is enough here
        st = periodic_steady_state(pair.boat, pair.sea, v, pair.schedule, samples=16, zt0=zt0)
        t, r = st.means["thrust"], float(resistance(pair.boat, v))
        return math.copysign(math.sqrt(abs(t)), t) - math.sqrt(max(r, 0.0))

    if net_u == 0.0:
        return float(u), "bracketed"
    r_u = float(resistance(pair.boat, u))
    t_u = net_u + r_u
    f_u = math.copysign(math.sqrt(abs(t_u)), t_u) - math.sqrt(max(r_u, 0.0))
    for frac in (1e-5, 1e-3, 0.02, 0.2):
        v = u * (1.0 + frac) if net_u > 0.0 else u * (1.0 - frac)
        try:
            f_v = root_fn(v)
        except Exception:  # noqa: BLE001 - an unreachable speed is just no bracket
            continue
        if f_v * f_u < 0.0 or f_v == 0.0:
            lo, hi = sorted((u, v))
            return float(brentq(root_fn, lo, hi, xtol=1e-8 * u, rtol=1e-10)), "bracketed"
    return float(rule_cruise_speed(pair.boat, pair.sea, pair.schedule)[0]), "lowest root"


def carries_tank(boat) -> bool:
    """True for a hull whose BEM body was built with the tank (``tank_depth_m`` in its
    database) under a tank whose water's inertia is on: where :func:`hull_contents` applies."""
    depth = getattr(getattr(boat.hull, "db", None), "attrs", {}).get("tank_depth_m")
    return depth is not None and bool(boat.tank.tank_water_inertia)


def hull_contents(boat, zt_mean: float) -> dict | None:
    """The ``hull_contents`` check: the tank water the orbit holds against the hull body's.

    A BEM body built with the tank (``tank_depth_m`` in its database) holds the tank's water
    at the spring's neutral z_n; an orbit whose mean plate position ``zt_mean`` (m) is z_n + d
    holds rho A1 d less (kg). That change must stay within :data:`CONTENTS_TOL` of the body's
    mass: the hull's motion is computed for the body as built (the one-way coupling). None
    for a hull without a tank or a tank without its water's inertia."""
    if not carries_tank(boat):
        return None
    tank = boat.tank
    d = float(zt_mean) - tank.spring_neutral
    dm = boat.water.density * tank.plate_area * d
    share = abs(dm) / float(boat.hull.mass)
    return {"mean_zt_m": float(zt_mean), "spring_neutral_m": tank.spring_neutral,
            "water_change_kg": -dm, "body_mass_kg": float(boat.hull.mass),
            "rel_error": share, "ok": bool(share <= CONTENTS_TOL),
            "note": "the tank water the orbit holds, against the hull body's (its water at "
                    f"the spring's neutral); at most {CONTENTS_TOL:.0%} of the body's mass"}


def zt_note(tank: Tank) -> str:
    """What the ``zt_range`` check asserts for ``tank``: the plate stays within its stroke;
    its position is not compared with the prediction.

    With c_t = 0 the plate has no restoring force; unless the tank water above the plate
    rides with the hull (its mass depends on z_t), nothing in the equations depends on z_t
    between the stops, so a periodic orbit shifted within the stroke is one too: the mean
    plate position is not determined (simulation and collocation may settle at different
    heights, e.g. mid-stroke and on a stop)."""
    if tank.stiffness == 0.0:
        how = ("only weakly determined (through the tank water above the plate)"
               if tank.tank_water_inertia else
               "not determined (any shift within the stroke is an orbit too)")
        return (f"c_t = 0: the mean plate position of a periodic orbit is {how}; only the "
                "range within the stroke is checked, the position is not compared")
    return "the range within the stroke is checked; the position is not compared"


def verify_consistent(pair: SchedulePair, tolerance: float, surge: bool = True) -> dict:
    """Checks of a consistent-variant schedule."""
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    d, m = pair.data, pair.data["metrics"]
    # the speed objective's schedule is a cruise speed; a fixed-speed one's is not
    cruise = not get_objective(d.get("objective", "speed")).fixed_speed
    u = pair.speed
    from .reach import orbit_start_zt
    # a hull that carries the tank: the orbit the optimum claims is searched where it is
    # claimed, and hull_contents judges it; else from the launch position (module text)
    zt0 = orbit_start_zt(m, pair.boat.tank.stroke) if carries_tank(pair.boat) else None
    st = periodic_steady_state(pair.boat, pair.sea, u, pair.schedule, zt0=zt0)
    thrust, drag = st.means["thrust"], float(resistance(pair.boat, u))
    power = st.means["plate_power"]
    zt = st.outputs["zt"]
    pred_t = float(m["mean_thrust_N"])
    pred_p = float(m.get("absorbed_power_W", m.get("plate_power_W", float("nan"))))
    checks = {
        "periodic_steady_state": {"ok": bool(st.converged),
                                  "residual": st.periodicity_residual,
                                  "periods": st.periods_used},
        "mean_thrust": {"simulated_N": thrust, "predicted_N": pred_t,
                        "rel_error": _rel(thrust, pred_t)},
        "absorbed_power": {"simulated_W": power, "predicted_W": pred_p,
                           "rel_error": _rel(power, pred_p)},
        "zt_range": {"simulated_m": [float(zt.min()), float(zt.max())],
                     "predicted_m": [m.get("zt_min_m"), m.get("zt_max_m")],
                     "stroke_m": pair.boat.tank.stroke,
                     "ok": bool(zt.min() >= -1e-9 and zt.max() <= pair.boat.tank.stroke + 1e-9)},
        "energy_balance": {"rel_error": st.audit["balance_error_rel"],
                           "ok": bool(st.audit["balance_error_rel"] < 1e-3)},
    }
    checks["zt_range"].update(c_t_N_m=pair.boat.tank.stiffness, note=zt_note(pair.boat.tank))
    contents = hull_contents(pair.boat, float(np.mean(zt)))
    if contents is not None:
        checks["hull_contents"] = contents
    if not cruise:  # fixed speed: T need not equal R, so thrust is compared only
        checks["mean_thrust"]["note"] = "at the fixed speed (not a cruise speed)"
    for k in ("mean_thrust", "absorbed_power"):
        checks[k]["ok"] = bool(checks[k]["rel_error"] <= tolerance)
    out = {"speed_m_s": u, "resistance_N": drag, "checks": checks}
    if cruise:
        tr = _rel(thrust, drag)
        checks["thrust_vs_resistance"] = {"simulated_thrust_N": thrust, "resistance_N": drag,
                                          "rel_error": tr, "ok": bool(tr <= tolerance)}
        us, how = _cruise_root(pair, u, thrust - drag, zt0)
        ce = _rel(us, u)
        checks["cruise_speed"] = {"simulated_m_s": us, "predicted_m_s": u, "method": how,
                                  "rel_error": ce, "ok": bool(ce <= tolerance)}
    u0 = check_speed("initial_speed_m_s", d.get("initial_speed_m_s", DEFAULT_INITIAL_SPEED))
    outside = contents is not None and not contents["ok"]
    if outside:  # the boat as launched is not this body: reach and surge are not assessed
        note = "not assessed: the orbit is outside the hull model (hull_contents)"
        if cruise:
            checks["reach"] = {"ok": None, "counted": False, "note": note}
        if surge:
            checks["surge"] = {"ok": None, "counted": False, "note": note}
        surge = False
    if cruise and not outside:
        from .reach import assess_reach
        target = checks["cruise_speed"]["simulated_m_s"]
        rc = assess_reach(pair.boat, pair.sea, pair.schedule, target, u0)  # as launched
        checks["reach"] = {**rc.as_dict(), "rel_error": _rel(rc.reached_speed_m_s, target),
                           "ok": bool(rc.reachable),
                           "note": "cruise speed: stable and reached from the start" if
                           rc.reachable else rc.describe()}
    if surge:
        target = checks.get("cruise_speed", {}).get("simulated_m_s", u)
        ends = checks.get("reach", {}).get("reached_speed_m_s", target)
        sg = _surge(pair, u0, ends if ends > 0.0 else target)  # the boat as launched
        end = sg["asymptote_m_s"] if sg["asymptote_m_s"] is not None else sg["final_speed_m_s"]
        se = _rel(end, target)
        checks["surge"] = {k: v for k, v in sg.items() if k not in ("t", "speed")}
        long_enough = sg["duration_s"] >= SURGE_MIN_TIME_CONSTANTS * sg["time_constant_s"]
        decided = bool(sg["settled"]) or (sg["asymptote_m_s"] is not None and long_enough)
        counts = decided and cruise
        note = None
        if not cruise:
            note = "a fixed-speed objective: the boat need not hold this speed"
        elif not decided and not long_enough:
            note = (f"the run ({sg['duration_s']:.0f} s) is shorter than "
                    f"{SURGE_MIN_TIME_CONSTANTS:g} time constants "
                    f"({SURGE_MIN_TIME_CONSTANTS * sg['time_constant_s']:.0f} s) and had not "
                    "settled: not compared (the reach check decides)")
        elif not decided:
            note = "the speed was still changing at the end of the run"
        elif not sg["settled"]:
            note = "still approaching: its extrapolated end is compared"
        checks["surge"].update(cruise_speed_m_s=target, rel_error=se, counted=counts,
                               ok=bool(se <= tolerance) if counts else None, note=note)
        out["_surge_series"] = (sg["t"], sg["speed"])
    out["_period"] = (st.t, st.outputs)
    return out


def verify_paper(pair: SchedulePair, tolerance: float) -> dict:
    """Checks of a paper-variant schedule (crest-mean V_drag and F_r, exact evaluation)."""
    from .paper_eval import crest_mean_drag_speed, crest_mean_jet_force
    m = pair.data["metrics"]
    area = float(m["drag_area_m2"])
    v = crest_mean_drag_speed(pair.boat, pair.sea, pair.encounter_speed, area, pair.schedule)
    f = crest_mean_jet_force(pair.boat, pair.sea, pair.encounter_speed, area, pair.schedule)
    checks = {"crest_mean_drag_speed": {"simulated_m_s": v, "predicted_m_s": pair.speed,
                                        "rel_error": _rel(v, pair.speed)},
              "crest_mean_jet_force": {"simulated_N": f,
                                       "predicted_N": float(m["crest_mean_F_r_N"]),
                                       "rel_error": _rel(f, float(m["crest_mean_F_r_N"]))}}
    for c in checks.values():
        c["ok"] = bool(c["rel_error"] <= tolerance)
    checks["paper_simulation"] = _paper_simulation(pair, area, tolerance)
    return {"speed_m_s": pair.speed, "checks": checks}


def _paper_simulation(pair: SchedulePair, area: float, tolerance: float) -> dict:
    """The paper simulator (its best reading gates the outlet on zeta > 0 and F_net > 0, the
    exported timing) run until the plate rests on its stop: the last crest's Mean V_drag."""
    from wave_actuator_ocp.simulation.paper import simulate_paper
    res = simulate_paper(pair.boat, pair.sea, speed0=pair.encounter_speed, duration=90.0,
                         drag_area=area)
    last = res.cycles[-1]
    on_stop = last.zt_end_m >= pair.boat.tank.stroke * (1.0 - 1e-9)
    err = _rel(last.mean_V_drag_m_s, pair.speed)
    return {"simulated_m_s": last.mean_V_drag_m_s, "predicted_m_s": pair.speed,
            "crest": last.cycle, "plate_on_stop": bool(on_stop), "rel_error": err,
            "counted": bool(on_stop), "ok": bool(err <= tolerance) if on_stop else None,
            "note": None if on_stop else "the plate is not on its stop at the last crest"}


SWEEP_ROW = "row.json"  #: marks a sweep's sea-state folder (studies/store.py)
RERUN_NAME = "verification_rerun"  #: report name of a re-verification inside a sweep folder


def counted(check: dict) -> bool:
    """Whether a check counts towards ``passed`` (a check that could not be decided, such as
    a surge run that had not settled, is reported but does not count)."""
    return bool(check.get("counted", True))


@dataclass
class Verification:
    """Outcome of :func:`verify_pair`: every check's figures and whether all passed.

    ``checks`` maps a check's name to its figures (``simulated_*``, ``predicted_*``,
    ``rel_error``, ``ok``, ``counted``: a check that could not be decided, such as a surge run
    still changing at its end, is reported with ``counted`` false and does not enter
    ``passed``); ``status`` is the schedule's own status (``optimal``, ``unreachable``, ...);
    ``period`` is the simulated periodic state (t s, outputs) and ``surge`` the surge run
    (t s, speed m/s) of the consistent variant (None otherwise); ``predicted`` the collocated
    trajectory (phase_deg, thrust, zt) when known.
    """

    model: str
    tolerance: float
    speed_m_s: float
    checks: dict
    passed: bool
    sea: SeaState
    resistance_N: float | None = None
    status: str = "optimal"
    period: tuple | None = field(default=None, repr=False)
    surge: tuple | None = field(default=None, repr=False)
    predicted: dict | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        failed = [k for k, c in self.checks.items() if counted(c) and not c.get("ok", True)]
        return (f"Verification({self.model}, {'passed' if self.passed else 'FAILED'}, "
                f"tolerance {self.tolerance:g}, {len(self.checks)} checks"
                + (f", failed: {', '.join(failed)})" if failed else ")"))

    def as_dict(self) -> dict:
        """The content of verification.json."""
        out: dict = {"speed_m_s": self.speed_m_s}
        if self.resistance_N is not None:
            out["resistance_N"] = self.resistance_N
        out.update(checks=self.checks, model=self.model, tolerance=self.tolerance,
                   sea_state=self.sea.as_dict(), passed=self.passed, status=self.status)
        return out

    def write(self, out_dir: str | Path, plot: bool = True) -> list[Path]:
        """verification.json and (with ``plot``) verification.png in ``out_dir``, added to the
        directory's run (:mod:`wave_actuator_ocp.result_dir`). In a sweep's sea-state folder
        the sweep's own verification.json (which matrix.csv summarises) is left alone: the
        files are ``verification_rerun.json`` / ``.png``."""
        from wave_actuator_ocp.result_dir import add_to_run
        d = Path(out_dir)
        d.mkdir(parents=True, exist_ok=True)
        name = report_name(d)
        files = {f"{name}.json": (json.dumps(self.as_dict(), indent=2, default=json_default)
                                  + "\n").encode()}
        if plot:
            files[f"{name}.png"] = _png_bytes(self)
        return add_to_run(d, files)


def report_name(d: Path) -> str:
    """``verification``, or ``verification_rerun`` in a sweep's sea-state folder."""
    return RERUN_NAME if (Path(d) / SWEEP_ROW).is_file() else "verification"


def _check_tolerance(tolerance: float) -> None:
    from wave_actuator_ocp.models.errors import require_range
    require_range("tolerance", tolerance, 0.0, 1.0, True)


def verify_pair(pair: SchedulePair, tolerance: float = 0.01, surge: bool = True,
                predicted: dict | None = None) -> Verification:
    """Every check of a schedule pair (read from files, or :func:`pair_from_result`)."""
    _check_tolerance(tolerance)
    rep = verify_consistent(pair, tolerance, surge) if pair.model == "consistent" \
        else verify_paper(pair, tolerance)
    for c in rep["checks"].values():
        c.setdefault("counted", True)
        if c["counted"]:
            c["ok"] = bool(c.get("ok", True))
    return Verification(
        model=pair.model, tolerance=tolerance, speed_m_s=rep["speed_m_s"],
        checks=rep["checks"],
        passed=all(c["ok"] for c in rep["checks"].values() if counted(c)),
        sea=pair.sea, resistance_N=rep.get("resistance_N"),
        status=str(pair.data.get("status", "optimal")), period=rep.get("_period"),
        surge=rep.get("_surge_series"), predicted=predicted)


def pair_from_result(result) -> SchedulePair:
    """The schedule pair an :class:`ocp.result.OptimizationResult` would write, in memory
    (its exact schedule rather than the CSV's 12 digits)."""
    if not result.success or result.schedule is None:
        raise ValueError(f"no schedule to verify: the optimisation did not converge "
                         f"(status {result.status})")
    data = schedule_json(result)
    rows = schedule_rows(result.schedule, result.period_s, result.config.intervals)
    return SchedulePair(result.variant, result.sea, result.boat, result.cruise_speed_m_s,
                        float(data["encounter_speed_m_s"]), result.period_s, result.schedule,
                        rows, data)


def verify(out_dir: str | Path, tolerance: float = 0.01, surge: bool = True,
           plot: bool = True) -> dict:
    """Verify the pair in ``out_dir``; writes verification.json and (with ``plot``)
    verification.png (``verification_rerun.*`` in a sweep's folder, :meth:`Verification.write`);
    returns the JSON content plus ``file``, the report's path."""
    from wave_actuator_ocp.models.errors import InputError
    from wave_actuator_ocp.result_dir import is_incomplete
    _check_tolerance(tolerance)
    d = Path(out_dir)
    if not d.is_dir():
        raise InputError("dir", "an existing directory written by `wave-ocp optimize`", str(d))
    if is_incomplete(d):
        raise InputError("dir", "a complete result directory (an interrupted write left it "
                         "incomplete; run `wave-ocp optimize` again)", str(d))
    if (d / "failed.json").is_file() and not (d / "schedule.json").is_file():
        raise InputError("dir", "a directory with a schedule (its optimisation failed: see "
                         "failed.json)", str(d))
    v = verify_pair(read_schedule(d), tolerance, surge, solution_csv(d / "solution.csv"))
    v.write(d, plot=plot)
    return {**v.as_dict(), "file": str(d / f"{report_name(d)}.json")}


def _png_bytes(v: Verification) -> bytes:
    import io

    from wave_actuator_ocp.simulation.plots import file_axes

    from .plots import plot_verification
    n = 1 if v.period is None else (3 if v.surge is not None else 2)
    fig, axs = file_axes(n, (6, 3.4) if n == 1 else (8, 2.7 * n), sharex=False)
    plot_verification(v, axs)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def solution_csv(path: Path) -> dict | None:
    """phase_deg, thrust and zt of a solution.csv (None if absent or of the paper variant;
    a damaged one is refused: :func:`ocp.schedule_io.read_solution_csv`)."""
    from .schedule_io import read_solution_csv
    return read_solution_csv(path)
