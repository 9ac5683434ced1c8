"""``wave-ocp optimize --spectrum ...`` (default ``--policy schedule``): the non-causal optimum
over the realisation, exported as a time-series schedule, and its verification."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.errors import InputError

#: Collocation intervals per encounter period at the spectral peak (the scaling benchmark).
INTERVALS_PER_PERIOD = 40


def peak_encounter_period(sea, speed: float) -> float:
    """2 pi / omega_e of the most energetic component at ``speed`` (m/s), s."""
    c = sea.components
    i = int(np.argmax(c.amplitude_m))
    we = c.omega[i] - c.wavenumber[i] * c.cos_direction[i] * speed
    return 2.0 * math.pi / abs(we)


def optimize_horizon(args: argparse.Namespace, sea, boat, out: Path, get_start) -> int:
    """The non-causal optimum with surge (:mod:`ocp.noncausal`) from the causal law
    ``get_start()`` returns (a :class:`simulation.laws.Policy` and where it comes from, called
    once the options are validated);
    writes schedule.csv / schedule.json / sea.csv / summary.json (the re-simulation) when
    every window's NLP converged, failed.json (exit 1) otherwise; events.csv only for a
    series whose openings are all 0 or 1 (else ``"events": null`` and ``events_reason`` in
    schedule.json)."""
    from wave_actuator_ocp.ocp.noncausal import ITERATIONS, OVERLAP_S, WINDOW_S, \
        non_causal_optimum
    from wave_actuator_ocp.simulation.irregular_io import (series_events_record,
                                                           time_schedule_csv_text,
                                                           write_irregular_outputs, write_json,
                                                           write_text_atomic)

    from wave_actuator_ocp.simulation.irregular import resolved_record

    from .common import range_note, start_up
    horizon = float(getattr(sea, "duration_s", 0.0) or 0.0)
    if not horizon > 0:
        raise InputError("duration", "> 0 s (the horizon)", horizon)
    sim = start_up(args)
    window, overlap, iters, max_iter = window_options(args, WINDOW_S, OVERLAP_S, ITERATIONS)
    start, how = get_start()
    print(f"start law {start.name} {start.as_dict()['parameters']} {how}")

    progress = window_progress
    nc = non_causal_optimum(boat, sea, start, duration=horizon, window_s=window,
                            overlap_s=overlap, iterations=iters, max_iter=max_iter,
                            progress=progress, **sim)
    res, causal = nc.result.summary, nc.causal.summary
    from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
    from wave_actuator_ocp.models.hull import hydrodynamics_record
    data = {
        "model": "consistent", "kind": "non-causal time series over the realisation",
        "hydrodynamics": hydrodynamics_record(boat.hull), "tank": IRREGULAR_TANK,
        "sea_state": res["sea_state"],
        "cruise_speed_m_s": res["mean_speed_m_s"],
        "cruise_speed_stderr_m_s": res["mean_speed_stderr_m_s"],
        "status": nc.status,
        "start_policy": {**start.as_dict(), "mean_speed_m_s": causal["mean_speed_m_s"],
                         "mean_speed_stderr_m_s": causal["mean_speed_stderr_m_s"],
                         "stored_volume_change_m3": causal["stored_volume_change_m3"]},
        "stored_volume_change_m3": res["stored_volume_change_m3"],
        "initial_speed_m_s": res["initial_speed_m_s"], "duration_s": horizon,
        "record_s": res["duration_s"], "ramp_s": res["ramp_s"], "pilot_s": res["pilot_s"],
        "dt_s": res["dt_s"], "degree": 3, "solver": nc.as_dict(), **resolved_record(res),
    }
    from wave_actuator_ocp.result_dir import staged_run
    summary_line = non_causal_summary_line(nc, data["solver"]["solves"])
    if not nc.success:
        return write_failed(out, sea, data, nc.status, summary_line)
    end_s = max(float(nc.schedule.time_s[-1]),
                res["ramp_s"] + res["pilot_s"] + res["duration_s"])
    events_text, events_keys = series_events_record(nc.schedule, end_s)
    data.update(events_keys)
    with staged_run(out, "optimize") as tmp:
        write_irregular_outputs(nc.result, sea.components, tmp)
        write_text_atomic(tmp / "schedule.csv", time_schedule_csv_text(nc.schedule))
        if events_text is not None:  # an on/off series: the controller's file
            write_text_atomic(tmp / "events.csv", events_text)
        write_json(tmp / "schedule.json", data)
    print(f"non-causal optimum over {horizon:g} s: {summary_line}")
    if range_note(res):
        print(range_note(res))
    print(f"wrote {out / 'schedule.csv'}, {out / 'schedule.json'}, {out / 'sea.csv'}, "
          f"{out / 'summary.json'}"
          + (f", {out / 'events.csv'}" if events_text is not None else
             f"; no events.csv ({data['events_reason']})"))
    return 0


def window_options(args, window_s: float, overlap_s: float, iterations: int
                   ) -> tuple[float, float, int, int]:
    """(window s, overlap s, fixed-point tries, IPOPT iterations) of a non-causal optimum:
    ``--window``, ``--overlap``, ``--fixed-point-iterations``, ``--max-iter`` validated, the
    given defaults where not set (the IPOPT limit 500)."""
    from .common import _int
    window = _opt_float(args, "window", window_s, 1.0, 3600.0, " s")
    overlap = _opt_float(args, "overlap", overlap_s, 0.0, 600.0, " s")
    iters = int(_opt_float(args, "fixed_point_iterations", iterations, 1, 50))
    mi = getattr(args, "max_iter", None)
    return window, overlap, iters, 500 if mi is None else _int("max-iter", mi, 1, 100000)


def window_progress(i: int, n: int, rep) -> None:
    """A non-causal optimum's progress line after window ``i`` of ``n`` (the first, every
    tenth and the last)."""
    if i == 1 or i == n or i % 10 == 0:
        print(f"  window {i}/{n} at {rep.start_s:.1f} s: {len(rep.tries)} tries, kept "
              f"{'the start law' if rep.accepted == 0 else 'try %d' % rep.accepted}",
              flush=True)


def non_causal_summary_line(nc, solves: int, grid: str = "") -> str:
    """The one line a non-causal optimum ``nc`` (either tank's result) ends with: its mean
    speed, the start law's, the windows, the NLP solves (``solves``) and the times."""
    res, causal = nc.result.summary, nc.causal.summary
    return (f"mean speed with surge {res['mean_speed_m_s']:.4f} +- "
            f"{res['mean_speed_stderr_m_s']:.4f} m/s (start law "
            f"{causal['mean_speed_m_s']:.4f} +- {causal['mean_speed_stderr_m_s']:.4f} "
            f"m/s, same realisation and record); {len(nc.windows)} windows of "
            f"{nc.window_steps * nc.dt:.1f} s + {nc.overlap_steps * nc.dt:.1f} s{grid}, "
            f"{solves} NLP solves ({nc.solve_time_s:.0f} s, build "
            f"{nc.build_time_s:.0f} s), {nc.wall_time_s:.0f} s in all")


def write_failed(out: Path, sea, data: dict, status: str, summary_line: str) -> int:
    """A non-causal optimum whose window NLPs did not all converge: sea.csv and failed.json
    (``data``) written, no schedule; the status and ``summary_line`` printed; exit code 1."""
    from wave_actuator_ocp.result_dir import staged_run
    from wave_actuator_ocp.simulation.irregular_io import sea_csv_text, write_json, \
        write_text_atomic
    with staged_run(out, "optimize") as tmp:
        write_text_atomic(tmp / "sea.csv", sea_csv_text(sea.components))
        write_json(tmp / "failed.json", data)
    print(f"{status}: no schedule written; see {out / 'failed.json'}")
    print(summary_line)
    return 1


def _opt_float(args, name: str, default: float, lo: float, hi: float, unit: str = "") -> float:
    from .common import parse_float
    v = getattr(args, name, None)
    val = default if v is None else parse_float(name.replace("_", "-"), v)
    if not lo <= val <= hi:
        raise InputError(name.replace("_", "-"), f"in [{lo:g}, {hi:g}]{unit}", v)
    return float(val)


def boat_of_record(rec, where: str = "hydrodynamics", tank=None) -> "Boat":
    """The default boat with the hull a result file records (``hydrodynamics`` block,
    validated: :func:`simulation.irregular_io.hull_of_record`) and the tank of its
    ``tank_parameters`` record (:func:`simulation.irregular_io.tank_of_record`), or, for a
    record that has none (written before the whole tank ran irregular seas), the quasi-steady
    tank."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.simulation.irregular_io import hull_of_record, tank_of_record
    boat = Boat(hull=hull_of_record(rec, where))
    if tank is None:
        return boat.quasi_steady()
    from dataclasses import replace
    return replace(boat, tank=tank_of_record(tank, "summary.json tank_parameters"))


def is_policy_dir(out_dir) -> bool:
    """True for a directory holding a causal law's policy.json with its sea.csv."""
    d = Path(out_dir)
    return (d / "policy.json").is_file() and (d / "sea.csv").is_file() and \
        (d / "summary.json").is_file()


def verify_policy(out: Path, tolerance: float = 0.01) -> dict:
    """Re-simulate a causal law (policy.json) in its realisation rebuilt from sea.csv, with the
    record's settings and tank (summary.json) and the spring policy.json names
    (``c_t_N_per_m``): the mean speed must be the recorded one. The law of summary.json must
    be policy.json's (else both files are named).

    The quasi-steady tank's record is compared within ``tolerance`` (relative); the whole
    tank's by :func:`_verify_policy_tank`, within its integrator's tolerance."""
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.irregular_io import policy_file_c_t, read_policy_file, \
        read_sea_csv, read_summary
    summ, run, _, recorded = read_summary(out / "summary.json")
    pol = read_policy_file(out / "policy.json")
    if pol.name != recorded.name or not np.allclose(pol.values, recorded.values, rtol=1e-12,
                                                    atol=0.0):
        raise InputError("policy.json", f"the law summary.json was simulated with "
                         f"({recorded.as_dict()})", pol.as_dict())
    sea = read_sea_csv(out / "sea.csv")
    boat = boat_of_record(summ["hydrodynamics"], tank=summ.get("tank_parameters"))
    c_t = policy_file_c_t(out / "policy.json")
    spring = {"policy_json_N_per_m": c_t, "summary_json_N_per_m": boat.tank.stiffness,
              "rel_error": 0.0 if c_t is None else
              abs(c_t - boat.tank.stiffness) / max(abs(boat.tank.stiffness), 1e-12)}
    spring["ok"] = bool(spring["rel_error"] <= 1e-12)
    if c_t is not None:
        boat = boat.with_tank(stiffness=c_t)  # the law's spring: what is verified
    if boat.tank.inertial:
        return _verify_policy_tank(out, summ, run, boat, sea, pol, spring)
    res = simulate_irregular(boat, sea, pol, speed=run["speed"], duration=run["duration"],
                             hold_speed=run["hold_speed"], ramp_s=run["ramp_s"],
                             pilot_s=run["pilot_s"], dt=run["dt"])
    u, ref = res.summary["mean_speed_m_s"], float(summ["mean_speed_m_s"])
    err = abs(u - ref) / max(abs(ref), 1e-9)
    checks = {"mean_speed": {"simulated_m_s": u, "recorded_m_s": ref, "rel_error": err,
                             "stderr_m_s": res.summary["mean_speed_stderr_m_s"],
                             "ok": bool(err <= tolerance)}}
    if c_t is not None:
        checks["spring"] = spring
    passed = all(c["ok"] for c in checks.values())
    return {"passed": passed, "tolerance": tolerance, "checks": checks}


def integrator_tolerance(*summaries: dict) -> float:
    """The relative tolerance a whole-tank re-simulation is compared within: the integrator's
    ``rtol`` (:data:`simulation.consistent.RTOL`) per segment, the segments' errors added
    (each DOP853 segment starts from a state its predecessor reached to ``rtol``), over the
    most segments any of the runs (``summaries``) took."""
    from wave_actuator_ocp.simulation.consistent import RTOL
    segs = [float(s.get("segments", 1) or 1) for s in summaries]
    return RTOL * max([1.0, *segs])


def _events_check(got_path: Path, want, end_s: float, other: str) -> dict:
    """A check that the events file ``got_path`` holds the open intervals ``want``
    (:class:`simulation.events.Event`) to :data:`simulation.events.RTOL` of ``end_s``:
    ``rel_error`` the largest instant's difference / ``end_s`` (1 where the intervals do not
    pair up; the first difference named in ``note``)."""
    from wave_actuator_ocp.simulation.events import RTOL, compare_events, read_events_table
    got = [e for e, _ in read_events_table(got_path, False, None)]
    check = {"intervals_file": len(got), "intervals_simulated": len(want)}
    try:
        compare_events(got, want, end_s, got_path.name, other)
    except InputError as exc:
        return {**check, "rel_error": 1.0, "ok": False, "note": str(exc)}
    diff = max([0.0] + [max(abs(a.open_s - b.open_s), abs(a.close_s - b.close_s))
                        for a, b in zip(sorted(got, key=lambda e: (e.open_s, e.valve)),
                                        sorted(want, key=lambda e: (e.open_s, e.valve)))])
    err = diff / max(end_s, 1e-12)
    return {**check, "rel_error": err, "ok": bool(err <= RTOL)}


def _verify_policy_tank(out: Path, summ: dict, run: dict, boat, sea, pol,
                        spring: dict) -> dict:
    """The whole tank's causal-law record re-simulated (:func:`verify_policy`): the law with
    the record's spring and settings must give the recorded mean speed and command the
    openings of schedule.csv and events.csv (when there); events.csv replayed as a time
    schedule is reported beside them (not counted: replayed, a check valve that closes as its
    flow grazes zero before a commanded closure can close after it instead, a water hammer the
    law's run did not have; in a regular wave that moves the mean speed by some 1e-4, far less
    than its standard error), each within :func:`integrator_tolerance` (the events to
    :data:`simulation.events.RTOL` of the run)."""
    from wave_actuator_ocp.simulation.events import EVENTS_NAME, series_events
    from wave_actuator_ocp.simulation.irregular_io import read_time_events, \
        read_time_schedule
    from wave_actuator_ocp.simulation.irregular_record import simulate_record
    kw = dict(speed=run["speed"], duration=run["duration"], hold_speed=run["hold_speed"],
              ramp_s=run["ramp_s"], pilot_s=run["pilot_s"], dt=run["dt"])
    law_run = simulate_record(boat, sea, pol, **kw)
    s = law_run.summary
    end_s = float(s["record_start_s"]) + float(s["duration_s"])
    ref = float(summ["mean_speed_m_s"])
    ev_path = out / EVENTS_NAME
    from wave_actuator_ocp.jsonio import read_json
    block = read_json(out / "policy.json", "policy.json").get("realised_events")  # read above
    if isinstance(block, dict) and not ev_path.is_file():
        raise InputError(str(ev_path), "an existing file (policy.json realised_events names it)")
    sched_path = out / "schedule.csv"
    if not sched_path.is_file():
        raise InputError(str(sched_path), "an existing file (a whole-tank law's record: the "
                         "openings it commanded)")
    replay = None
    if ev_path.is_file():
        replay = simulate_record(boat, sea, read_time_events(ev_path), **kw)
    tol = integrator_tolerance(s, summ, *([replay.summary] if replay is not None else []))

    def speed_check(u: float, se: float) -> dict:
        err = abs(u - ref) / max(abs(ref), 1e-9)
        return {"simulated_m_s": u, "recorded_m_s": ref, "stderr_m_s": se, "rel_error": err,
                "ok": bool(err <= tol)}
    checks = {"mean_speed": speed_check(s["mean_speed_m_s"], s["mean_speed_stderr_m_s"]),
              "spring": spring}
    rs = law_run.schedule
    want = series_events(rs.time_s, rs.outlet, rs.inlet, end_s)
    written = read_time_schedule(sched_path)
    got = series_events(written.time_s, written.outlet, written.inlet, end_s)
    if want is not None and got is not None:
        from wave_actuator_ocp.simulation.events import compare_events
        try:
            compare_events(got, want, end_s, "schedule.csv", "the re-simulated law")
            checks["schedule_csv"] = {"rel_error": 0.0, "ok": True}
        except InputError as exc:
            checks["schedule_csv"] = {"rel_error": 1.0, "ok": False, "note": str(exc)}
    else:  # fractional openings: the rows themselves
        same = written.time_s.shape == rs.time_s.shape and \
            np.allclose(written.time_s, rs.time_s, rtol=0.0, atol=1e-9 * end_s) and \
            np.allclose(written.outlet, rs.outlet, rtol=0.0, atol=1e-12) and \
            np.allclose(written.inlet, rs.inlet, rtol=0.0, atol=1e-12)
        checks["schedule_csv"] = {"rel_error": 0.0 if same else 1.0, "ok": bool(same)}
    if replay is not None:
        if want is None:
            raise InputError(EVENTS_NAME, "absent (the law's openings are not all 0 or 1)",
                             str(ev_path))
        checks["events_csv"] = _events_check(ev_path, want, end_s, "the re-simulated law")
        rp = replay.summary
        replayed = speed_check(rp["mean_speed_m_s"], rp["mean_speed_stderr_m_s"])
        se = abs(replayed["simulated_m_s"] - ref) / max(s["mean_speed_stderr_m_s"], 1e-300)
        checks["events_replayed"] = {
            **replayed, "difference_in_stderr": se, "counted": False,
            "note": f"events.csv run as a time schedule, {se:.2g} standard errors from the "
                    "record; not counted: its segments are not the law's, and a check valve "
                    "whose flow stops near a commanded closure can move by more than rtol"}
    passed = all(c["ok"] for c in checks.values() if c.get("counted", True))
    return {"passed": passed, "tolerance": tol,
            "tolerance_basis": "integrator rtol x segments (simulation/consistent.py RTOL); "
                               "the events to simulation/events.py RTOL of the run",
            "checks": checks}


def is_time_series(out_dir) -> bool:
    """True for a directory holding a non-causal time-series schedule (schedule.json kind).
    A schedule.json that does not pass the guarded reader (:func:`jsonio.read_json`) is
    refused here (InputError naming it)."""
    from wave_actuator_ocp.jsonio import read_json
    p = Path(out_dir) / "schedule.json"
    if not p.is_file():
        return False
    kind = read_json(p).get("kind", "")
    return isinstance(kind, str) and kind.startswith("non-causal")


def verify_horizon(out: Path, tolerance: float = 0.01) -> dict:
    """Re-simulate a non-causal schedule with surge in its realisation (rebuilt from sea.csv)
    with the record's settings and hull: the mean speed must be the recorded cruise speed
    within ``tolerance`` (relative), and the stored volume change the recorded one (within
    ``tolerance`` of the tank's volume A1 H_t). The start law is re-simulated beside it
    (reported: the optimum is at least as fast)."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.irregular_io import check_series_events, read_sea_csv, \
        read_series_record, read_time_schedule
    data, run, hull, start = read_series_record(out / "schedule.json")
    sea = read_sea_csv(out / "sea.csv")
    sched = read_time_schedule(out / "schedule.csv")
    check_series_events(out, data, sched)
    sim = dict(speed=run["speed"], duration=run["duration"], ramp_s=run["ramp_s"],
               pilot_s=run["pilot_s"], dt=run["dt"])
    whole = data.get("tank_parameters") is not None
    spring_check = None
    if whole:  # the whole tank: its own event-driven run, deterministic to its rtol
        from wave_actuator_ocp.simulation.irregular_io import read_json, read_time_events
        from wave_actuator_ocp.simulation.irregular_record import simulate_record
        boat = boat_of_record(data["hydrodynamics"], tank=data["tank_parameters"])
        # re-simulated from the controller's file itself (events.csv: open/close instants)
        sched = read_time_events(out / "events.csv")
        # the spring (and every tank field) of schedule.json against the run's summary.json
        summ = read_json(out / "summary.json", "summary.json")
        recorded_tank = summ.get("tank_parameters") if isinstance(summ, dict) else None
        same = recorded_tank == data["tank_parameters"]
        spring_check = {"schedule_json_c_t_N_per_m": data["tank_parameters"].get("stiffness"),
                        "summary_json_c_t_N_per_m": (recorded_tank or {}).get("stiffness"),
                        "rel_error": 0.0 if same else 1.0, "ok": bool(same)}

        def simulate_irregular(b, sea_, policy, **kw):  # noqa: F811 - the whole tank's
            return simulate_record(b, sea_, policy, **kw)
    else:
        boat = Boat(hull=hull).quasi_steady()  # the fixed-step simulator's tank
    s = simulate_irregular(boat, sea, sched, **sim).summary
    if whole:  # one deterministic re-run: within the integrator's tolerance, not 1 %
        tolerance = min(tolerance, integrator_tolerance(s))
    u, ref = s["mean_speed_m_s"], float(data["cruise_speed_m_s"])
    vol = boat.tank.plate_area * boat.tank.stroke
    dv = abs(s["stored_volume_change_m3"] - float(data["stored_volume_change_m3"]))
    checks = {
        "mean_speed_with_surge": {"simulated_m_s": u, "recorded_m_s": ref,
                                  "stderr_m_s": s["mean_speed_stderr_m_s"],
                                  "rel_error": abs(u - ref) / max(abs(ref), 1e-9)},
        "stored_volume_change": {"simulated_m3": s["stored_volume_change_m3"],
                                 "recorded_m3": data["stored_volume_change_m3"],
                                 "rel_error": dv / vol},
    }
    for c in checks.values():
        c["ok"] = bool(c["rel_error"] <= tolerance)
    if spring_check is not None:
        checks["tank_and_spring"] = spring_check
    if start is not None:
        c = simulate_irregular(boat, sea, start, **sim).summary
        gain = u - c["mean_speed_m_s"]
        checks["not_slower_than_start_law"] = {
            "start_law_m_s": c["mean_speed_m_s"], "gain_m_s": gain,
            "rel_error": max(0.0, -gain) / max(abs(u), 1e-9), "counted": False,
            "ok": bool(gain >= 0),
            "note": f"{start.name} {c['mean_speed_m_s']:.4f} m/s in the same record"}
    passed = all(c["ok"] for c in checks.values() if c.get("counted", True))
    return {"passed": passed, "tolerance": tolerance, "checks": checks}
