"""The ``paper`` variant's OCP: the outlet gate that maximises the paper's cruise speed.

The paper's equations have no periodic tank state in the consistent sense: z_t only grows while
the outlet is open (there is no refill), so within the first crests the plate reaches its stop
and Tables 3-6 settle there (P_c stops rising). The OCP therefore models that regime (see
:mod:`ocp.paper_eval`): periodic hull states, the plate on its stop, the outlet gate in [0, 1]
per interval on the crest (closed in the trough, which Eq. 29 does not credit), c_t free in its
bounds, and the objective the crest mean of V_drag (Eqs. 26, 29) at the forcing speed with the
drag area C calibrated on Case 2 (:mod:`simulation.paper_calibration`). The nozzle has no effect
in this regime (F_r = F_w - c_t H_t), so it is never optimised here.

The relaxed optimum is polished exactly: V_drag grows with the gate wherever F_w - c_t H_t > 0
and does not depend on it elsewhere, so the bang-bang gate is open exactly on the crest arcs
where F_w - c_t H_t > 0, found from the zero crossings of that switching function.
"""
from __future__ import annotations

import math

import numpy as np

from wave_actuator_ocp.models import Boat, Sea, regular_wave
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.simulation.valves import TWO_PI, PhaseSchedule

from .config import OcpConfig
from .objectives import get_objective
from .paper_eval import crest_mean_drag_speed, crest_mean_jet_force, force_window, \
    paper_signals
from .points import point_model
from .result import OcpWarmStart, OptimizationResult, solver_summary, timing_dicts
from .solve import analytic_guess, bounds_and_guess, nlp_parameters, run, scalar_decisions
from .transcription import CT_UNIT, get_nlp


def _schedule(arcs: list[tuple[float, float]]) -> PhaseSchedule:
    """Outlet open on ``arcs`` (within the crest), inlet open in the trough (paper rule)."""
    cuts = sorted({0.0, math.pi, *[a for arc in arcs for a in arc if a < TWO_PI]})
    out, inl = [], []
    for c in cuts:
        mid = c + 1e-9
        out.append(1.0 if any(a <= mid < b for a, b in arcs) else 0.0)
        inl.append(1.0 if c >= math.pi else 0.0)
    return PhaseSchedule.from_arrays(cuts, out, inl)


def optimize_paper(boat: Boat, sea: Sea, config: OcpConfig,
                   warm_start: OptimizationResult | None = None) -> OptimizationResult:
    """Optimise the paper variant's gate and c_t (see the module docstring)."""
    sea = regular_wave(sea)
    objective = get_objective(config.objective)
    if objective.paper is None:
        raise InputError("objective", "speed or thrust for the paper variant (the plate on its "
                         "stop absorbs no power)", config.objective)
    from wave_actuator_ocp.simulation.paper_calibration import drag_area_for
    speed0 = config.fixed_speed_m_s
    area = drag_area_for(boat, speed0)
    model = point_model(boat, "paper")
    nlp = get_nlp(model, ((config.intervals, None),), config.degree, config.scheme,
                  config.objective, False)
    decisions = scalar_decisions(boat, sea, config.with_(optimize_nozzle=False), speed0, True)
    rule = PhaseSchedule.paper_rule()
    guess = analytic_guess(boat, sea, speed0, boat.tank.stiffness, boat.tank.nozzle_radius, rule)

    def crest_only(starts: np.ndarray):
        hi = (starts < 0.5 - 1e-12).astype(float)[:, None]
        return np.zeros_like(hi), hi

    bnds = bounds_and_guess(nlp, decisions, guess, control_bounds=crest_only)
    p = nlp_parameters(boat, sea, config, area)
    warm = warm_start.warm.relaxed_for(nlp) if warm_start is not None else None
    sol = run(nlp, p, bnds, config, -np.inf, warm)
    ev = nlp.evaluate(sol.x, p)
    c_t = float(np.clip(sol.x[nlp.index("ct")[0, 0]] * CT_UNIT, *config.c_t_bounds))
    opt_boat = boat.with_tank(stiffness=c_t)
    arcs = force_window(opt_boat, sea, speed0)
    schedule = _schedule(arcs)
    v_bb = crest_mean_drag_speed(opt_boat, sea, speed0, area, schedule)
    f_bb = crest_mean_jet_force(opt_boat, sea, speed0, area, schedule)
    v_base = crest_mean_drag_speed(boat, sea, speed0, area, rule)
    f_base = crest_mean_jet_force(boat, sea, speed0, area, rule)
    period = sea.encounter_period(speed0)
    tau = np.sort(ev["tau"])
    theta = TWO_PI * tau
    gate, _ = schedule.sample(theta)
    sig = paper_signals(opt_boat, sea, speed0, area, theta, gate)
    from wave_actuator_ocp.models.hull import steady_heave
    z, zd, _ = steady_heave(boat.hull, sea.amplitude, sea.encounter_frequency(speed0), theta)
    traj = {"time_s": tau * period, "phase_deg": np.degrees(theta), "z": z, "z_dot": zd,
            "gate": gate, **sig}
    solver = solver_summary([sol])
    bb_obj = objective.value("paper", {"crest_drag_speed": v_bb, "crest_jet_force": f_bb})
    base_obj = objective.value("paper", {"crest_drag_speed": v_base,
                                         "crest_jet_force": f_base})
    metrics = {"crest_mean_F_r_N": f_bb, "drag_area_m2": area, "forcing_speed_m_s": speed0,
               "encounter_speed_m_s": speed0, "paper_rule_crest_mean_F_r_N": f_base,
               "force_window_deg": [[math.degrees(a), math.degrees(b)] for a, b in arcs],
               "gain_over_paper_rule": bb_obj - base_obj,
               "reading": "plate on its stop, F_r = gate (F_w - c_t H_t)+, "
                          "F_w = m (zeta'' - z''), crest mean of Eq. 26"}
    base_traj_theta = np.linspace(0.0, TWO_PI, 721)
    return OptimizationResult(
        status=sol.status, success=sol.success, variant="paper", objective=config.objective,
        cruise_speed_m_s=v_bb, c_t=c_t, nozzle_radius_m=boat.tank.nozzle_radius,
        mean_thrust_N=f_bb, resistance_N=f_bb, absorbed_power_W=0.0,
        iterations=solver["iterations"], solve_time_s=solver["solve_time_s"],
        max_constraint_violation=solver["max_constraint_violation"],
        relaxed_objective=ev["objective"], bangbang_objective=bb_obj,
        baseline_speed_m_s=v_base, baseline_objective=base_obj,
        period_s=period, schedule=schedule, timing=timing_dicts(schedule, period),
        metrics=metrics, sea=sea, boat=opt_boat, config=config, solver=solver,
        trajectory=traj,
        baseline_trajectory={"phase_deg": np.degrees(base_traj_theta)},
        build_time_s=nlp.build_time_s, initial_speed=speed0,
        warm=OcpWarmStart(relaxed_nlp=nlp, relaxed=sol))
