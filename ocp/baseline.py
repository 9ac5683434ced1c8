"""The paper rule (outlet open on the crest, inlet in the trough) as the consistent variant's
baseline: its cruise speed, its objective value and the periodic state that starts the OCP."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from wave_actuator_ocp.models import Boat, SeaState
from wave_actuator_ocp.simulation.valves import PhaseSchedule

from .config import OcpConfig
from .objectives import get_objective, simulated_figures
from .points import point_model
from .solve import analytic_guess, bounds_and_guess, nlp_parameters, run, scalar_decisions
from .transcription import get_nlp

#: Samples per period of the paper rule's periodic states when the optimisation is warm-started
#: (the state is then not the initial guess; it is only the paper-rule curve of solution.png).
WARM_BASELINE_SAMPLES = 32


@dataclass
class Baseline:
    """The paper rule: cruise speed (m/s), objective value (objective units) and its periodic
    state (a :class:`simulation.consistent` steady state, or None when collocated)."""

    speed_m_s: float
    objective: float
    state: Any = None


def rule_cruise_speed(boat: Boat, sea: SeaState, schedule: PhaseSchedule,
                      xtol: float = 1e-6, max_speed: float = 30.0, samples: int = 400):
    """(cruise speed, periodic state there) of ``schedule`` by forward simulation
    (:func:`simulation.consistent.cruise_speed`)."""
    from wave_actuator_ocp.simulation.consistent import cruise_speed
    cr = cruise_speed(boat, sea, schedule, xtol=xtol, max_speed=max_speed, samples=samples)
    return cr.speed, cr.state


def collocated_baseline(boat: Boat, sea: SeaState, config: OcpConfig) -> Baseline:
    """Paper rule through the collocation NLP (valves fixed): the fallback baseline when the
    forward simulation fails."""
    half = config.intervals // 2
    stages = ((half, (1.0, 0.0)), (half, (0.0, 1.0)))
    model = point_model(boat, "consistent")
    nlp = get_nlp(model, stages, config.degree, config.scheme, config.objective, False)
    fixed = get_objective(config.objective).fixed_speed
    u0 = config.fixed_speed_m_s if fixed else 0.1
    decisions = scalar_decisions(boat, sea, config, u0, fixed)
    decisions.c_t_bounds = (boat.tank.stiffness,) * 2
    guess = analytic_guess(boat, sea, u0, boat.tank.stiffness, boat.tank.nozzle_radius,
                           PhaseSchedule.paper_rule())
    p = nlp_parameters(boat, sea, config)
    sol = run(nlp, p, bounds_and_guess(nlp, decisions, guess), config,
              -np.inf if fixed else 0.0)
    ev = nlp.evaluate(sol.x, p)
    speed = float(sol.x[nlp.index("speed")[0, 0]]) if sol.success else float("nan")
    return Baseline(speed, ev["objective"] if sol.success else float("nan"), None)


def paper_rule_baseline(boat: Boat, sea: SeaState, config: OcpConfig, warm: bool = False
                        ) -> Baseline:
    """Paper rule: cruise speed, objective value and the periodic state used as the initial
    guess (the forward simulation; the collocated paper rule if that fails). With ``warm`` the
    state is not the guess, and is sampled coarsely (:data:`WARM_BASELINE_SAMPLES`)."""
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state
    rule = PhaseSchedule.paper_rule()
    try:
        cr_speed, cr_state = rule_cruise_speed(
            boat, sea, rule, samples=WARM_BASELINE_SAMPLES if warm else 400)
    except RuntimeError:
        return collocated_baseline(boat, sea, config)
    objective = get_objective(config.objective)
    if not objective.fixed_speed:
        return Baseline(cr_speed, cr_speed, cr_state)
    try:
        st = periodic_steady_state(boat, sea, config.fixed_speed_m_s, rule)
    except RuntimeError:
        return collocated_baseline(boat, sea, config)
    figures = simulated_figures(st.means, config.fixed_speed_m_s)
    return Baseline(cr_speed, objective.value("consistent", figures), st)
