"""The tank's reaction on the hull over the paper cases' periodic orbits (docs/model.md §4c).

:func:`case_reactions` reproduces the table of "The tank's reaction on the hull": for each
paper case, the periodic orbit of the regular-wave simulator with every hydraulic effect on,
a fixed spring, check valves (both gates always open) and a fixed speed, and the ratios of
:func:`models.tank_reaction.reaction_ratios`.

>>> rows = case_reactions(cases=(2,))
>>> round(rows[0]["ratio_to_hull_inertia"], 2)
1.12

With ``hull="default_tank"`` the hull heaves as one rigid body with the tank's shell, mean
water and plate; the rows' ``remainder_*`` figures are then what the one-way coupling still
leaves out (the plate's motion relative to the body).
"""
from __future__ import annotations

from wave_actuator_ocp.models.errors import require_number
from wave_actuator_ocp.models.paper_cases import paper_case
from wave_actuator_ocp.models.tank_reaction import reaction_ratios

from .consistent import periodic_steady_state
from .valves import PhaseSchedule

#: Check valves: both gates open the whole period, the check valves decide the flows.
CHECK_VALVES = PhaseSchedule((0.0,), (1.0,), (1.0,))


def case_reactions(cases: tuple[int, ...] = (1, 2, 3, 4), stiffness: float = 5.0e6,
                   speed: float = 0.4, header: float | None = None,
                   hull: str | None = None) -> list[dict]:
    """One row per paper case: the case, its periodic orbit's reaction ratios and checks.

    Parameters
    ----------
    cases : tuple of int
        Paper case numbers (1-4).
    stiffness : float
        Spring stiffness c_t, N/m (fixed; a stiff spring keeps the plate off its stops).
    speed : float
        Forward speed, m/s.
    header : float, optional
        Tank header h_0, m (None: the tank's default).
    hull : str, optional
        BEM database of the hull (a shipped name such as ``default_tank`` or a ``.nc`` file;
        the case boat's plate force kept); None: the case boat's hull.

    Returns
    -------
    list of dict
        :func:`models.tank_reaction.reaction_ratios` of each orbit, with ``case``,
        ``converged`` (the orbit's periodicity test) and ``audit_error_rel`` (its energy
        audit's relative residual).
    """
    from wave_actuator_ocp.api import case_boat  # noqa: PLC0415 (the API's case boat)
    require_number("stiffness", stiffness, 0.0, 1e9, False, "N/m")
    require_number("speed", speed, 0.0, 30.0, False, "m/s")
    rows = []
    for n in cases:
        case = paper_case(n)
        boat = case_boat(case).with_water_columns().with_tank(stiffness=stiffness)
        if header is not None:
            boat = boat.with_tank(tank_header_m=header)
        if hull is not None:
            from wave_actuator_ocp.studies.ablation import with_database  # noqa: PLC0415
            boat = with_database(boat, hull)
        st = periodic_steady_state(boat, case.sea, speed, CHECK_VALVES)
        rows.append({"case": n, "converged": st.converged,
                     "audit_error_rel": st.audit["balance_error_rel"],
                     **reaction_ratios(boat, case.sea, speed, st.outputs, st.means)})
    return rows
