"""Forward simulation of the ``consistent`` variant from the symbolic model.

The compiled CasADi Function of :mod:`models.dynamics` is the right-hand side of a scipy
``solve_ivp`` integration (DOP853, tight tolerances). Discontinuities are handled exactly by
restarting the integration at each of them:

* valve switches: events on the wave phase theta at the schedule's breakpoints;
* stroke stops: events z_t = H_t (moving up) and z_t = 0 (moving down); on the stop the plate
  rests and the flow that would move it further stops (``blocked``) until the net plate force
  F_w - c_t z_t changes sign (an event too) or a valve switches.

Energy terms are integrated as quadrature states, so the period means behind the energy audit
are exact to the integrator's tolerance, not trapezoidal sums across valve jumps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from wave_actuator_ocp.models import metrics
from wave_actuator_ocp.models.dynamics import (CONSISTENT_OUTPUTS, ConsistentModel,
                                               consistent_model, hydraulic_vector,
                                               sea_vector, tank_vector)
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.hull import (check_resolved, hydrodynamics_record,
                                           resolved_speed_max, steady_heave)
from wave_actuator_ocp.models.layout import (HYD, OPENINGS, SIM_PARAMS, STATE, STATE_COLUMNS,
                                             Layout)
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.tank import closure_jump
from wave_actuator_ocp.models.waves import Sea, regular_wave

from .compiled import augmented_rhs, compile_function
from .result import SimulationResult
from .valves import TWO_PI, PhaseSchedule

#: Outputs integrated exactly over time (quadrature states), one per energy term + thrust.
QUADRATURES = ("plate_power", "spring_power", "damper_loss", "hydraulic_power", "jet_power",
               "outlet_loss", "inlet_loss", "thrust", "resistance", "thrust_power",
               "Q_out", "Q_in", "inertia_power")
STATE_NAMES = STATE.names  #: states of the quasi-steady form (:data:`models.layout.STATE`)
#: States of the water-column (inertial) form: the column velocities V_out, V_in (m/s) added
#: (:data:`models.layout.STATE_COLUMNS`).
INERTIAL_STATE_NAMES = STATE_COLUMNS.names
#: Quadratures of the inertial form: + the kinetic energy destroyed at stop impacts (J, booked
#: at the events; its rate is zero between them).
INERTIAL_QUADRATURES = QUADRATURES + ("impact_loss", "closure_loss")
N_PARAMS = SIM_PARAMS.size  #: packed parameters (:data:`models.layout.SIM_PARAMS`)
RTOL, ATOL = 1e-9, 1e-12
#: Positions in the augmented state (:data:`models.layout.STATE`, shared by
#: :data:`models.layout.STATE_COLUMNS`; the quadratures follow the state).
I_Z, I_ZD, I_ZT, I_THETA, I_SPEED = (STATE.index(n) for n in STATE.names)
assert STATE_COLUMNS.names[:STATE.size] == STATE.names
#: Positions of the column velocities V_out, V_in, one per valve (outlet, inlet).
I_V = (STATE_COLUMNS.index("V_out"), STATE_COLUMNS.index("V_in"))
COLUMNS = STATE_COLUMNS.span("V_out", "V_in")  #: both column velocities
OUTLET, INLET = OPENINGS.index("outlet"), OPENINGS.index("inlet")
VALVES = (OUTLET, INLET)  #: the valves, as positions in the openings u
#: The heave, heave rate and plate position compared between periods.
PERIODIC = STATE.span("z", "zt")


def _state_layout(xa: np.ndarray) -> Layout:
    """The state layout of augmented state ``xa`` (its size tells the form)."""
    return STATE_COLUMNS if xa.size == STATE_COLUMNS.size + len(INERTIAL_QUADRATURES) else STATE


def _call(fn: ca.Function, x, prm):
    """``fn(x, u, sea, tank, hyd, blocked, surge)`` on the packed parameters ``prm``
    (:data:`models.layout.SIM_PARAMS`)."""
    a = SIM_PARAMS.unpack(prm)
    return fn(x, a["u"], a["sea"], a["tank"], a["hyd"], a["blocked"], a["surge"])


@lru_cache(maxsize=16)
def _compiled(model: ConsistentModel) -> tuple[Callable, Callable]:
    """Compiled (augmented rhs, net plate force) of (xa, packed params
    :data:`models.layout.SIM_PARAMS`)."""
    return augmented_rhs("consistent", STATE.size, N_PARAMS, lambda x, p: _call(model.rhs, x, p),
                         CONSISTENT_OUTPUTS, QUADRATURES)


@lru_cache(maxsize=16)
def _compiled_inertial(model: ConsistentModel) -> tuple[Callable, Callable, Callable]:
    """Compiled (augmented rhs, plate drive force, [p, V_out', V_in', kinetic + spring energy])
    of the water-column form (same packed parameters as :func:`_compiled`)."""
    ns = STATE_COLUMNS.size
    f, fnet = augmented_rhs("inertial", ns, N_PARAMS,
                            lambda x, p: _call(model.inertial_rhs, x, p),
                            CONSISTENT_OUTPUTS, INERTIAL_QUADRATURES)
    xa = ca.SX.sym("xa", ns + len(INERTIAL_QUADRATURES))
    prm = SIM_PARAMS.sym()
    xdot, y = _call(model.inertial_rhs, xa[:ns], prm)
    ix = CONSISTENT_OUTPUTS.index
    aux = ca.Function("inertial_aux", [xa, prm], [ca.vertcat(
        y[ix("p")], STATE_COLUMNS.get(xdot, "V_out"), STATE_COLUMNS.get(xdot, "V_in"),
        y[ix("kinetic_energy")] + y[ix("spring_energy")])])
    return f, fnet, compile_function(aux)


@dataclass
class _Segment:
    t0: float
    t1: float
    u: tuple[float, float]
    blocked: float
    ue: tuple[float, float] = (0.0, 0.0)  #: effective openings (water-column form)


class _Integrator:
    """Event-driven integration of one configuration (boat, sea, schedule, speed mode)."""

    def __init__(self, boat: Boat, sea: Sea, schedule: PhaseSchedule, surge: bool,
                 rtol: float = RTOL) -> None:
        self.boat, self.sea, self.schedule = boat, sea, schedule
        self.rtol = rtol
        self.model = consistent_model(boat)
        self.f, self.fnet = _compiled(self.model)
        self.sea_v = sea_vector(sea)
        self.tank_v = tank_vector(boat.tank)
        self.hyd_v = hydraulic_vector(boat.tank)
        self.surge = 1.0 if surge else 0.0
        self.stroke = boat.tank.stroke
        self.segments: list[_Segment] = []
        self.events: list[tuple[float, str]] = []

    layout = STATE  #: the form's state (the water-column form: STATE_COLUMNS)
    n_state = STATE.size
    state_names = STATE_NAMES
    quadratures = QUADRATURES

    def _prm(self, u: tuple[float, float], blocked: float) -> np.ndarray:
        return SIM_PARAMS.pack(u=u, sea=self.sea_v, tank=self.tank_v, hyd=self.hyd_v,
                               blocked=blocked, surge=self.surge)

    def _mode(self, xa: np.ndarray, u: tuple[float, float], hint: int = 0
              ) -> tuple[str, int]:
        """(mode, sign of F_net) at a segment start.

        ``moving``: the plate is free (between the stops, or leaving one); ``blocked``: it rests
        on a stop that stops the flow pushing it further; ``resting``: it sits on a stop with no
        flow either way (the valve towards the stop shut or no force). ``hint`` is the sign of
        F_net just after an event at which F_net crossed zero (where its value is ~0).
        """
        fnet = float(self.fnet(xa, self._prm(u, 0.0))[0])
        sign = hint if hint else (1 if fnet > 0 else -1 if fnet < 0 else 0)
        tol = 1e-12 * self.stroke
        if xa[I_ZT] >= self.stroke - tol:
            if sign > 0 and u[OUTLET] > 0:
                return "blocked", sign
            return ("moving" if sign < 0 and u[INLET] > 0 else "resting"), sign
        if xa[I_ZT] <= tol:
            if sign < 0 and u[INLET] > 0:
                return "blocked", sign
            return ("moving" if sign > 0 and u[OUTLET] > 0 else "resting"), sign
        return "moving", sign

    def run(self, xa0: np.ndarray, t0: float, t_end: float,
            t_eval: np.ndarray | None = None, on_period=None) -> tuple[np.ndarray, list]:
        """Integrate from (t0, xa0) to t_end; returns the final state and (t, xa) samples.

        ``on_period(t, xa)`` is called at each theta = 2 pi n crossing (a breakpoint of every
        schedule); it may return True to stop early. One segment per pass: the form's hooks
        set it up (:meth:`_start_segment`, :meth:`_segment_events`), pick the event that ends
        it (:meth:`_first_event`) and apply the jumps of the form's own events (:meth:`_on_stop`,
        :meth:`_on_form_event`); valve breakpoints, force sign changes on a stop and stroke
        stops are handled here.
        """
        xa, t = np.array(xa0, dtype=float), float(t0)
        theta_break = self.schedule.next_break(xa[I_THETA] + 1e-12 * max(1.0, abs(xa[I_THETA])))
        u = self.schedule.at(theta_break - 1e-9 - 1e-12 * abs(theta_break))
        samples: list[tuple[np.ndarray, np.ndarray]] = []
        stop_requested = False
        hint, force, stalls = 0, -1, 0
        h_law: float | None = None  # the first step after a law's decision, s
        while t < t_end * (1 - 1e-15) - 1e-15 and not stop_requested:
            mode, sign, ue, vstate, blocked = self._start_segment(xa, u, t, hint, force)
            hint, force = 0, -1
            prm = self._prm(ue, blocked)
            f = self.f

            def ev_break(_t, x, tb=theta_break):
                return x[I_THETA] - tb
            ev_break.terminal, ev_break.direction = True, 1
            evs, kinds = self._segment_events(mode, sign, prm, vstate)
            evs, kinds = [ev_break, *evs], ["break", *kinds]
            t_stop = min(t_end, t + self.max_span) if self.sampled_law else t_end
            h0 = None if h_law is None else min(h_law, t_stop - t)
            sol = solve_ivp(lambda _t, x: f(x, prm), (t, t_stop), xa, method="DOP853",
                            rtol=self.rtol, atol=ATOL, events=evs, first_step=h0,
                            dense_output=t_eval is not None or self.sampled_law)
            if sol.status == -1:
                raise RuntimeError(f"integration failed at t = {t:.6g} s: {sol.message}")
            hit = [i for i, e in enumerate(sol.t_events) if e.size] if sol.status == 1 else []
            if hit:
                kidx = self._first_event(sol, hit)
                t_new, xa_new = float(sol.t_events[kidx][0]), sol.y_events[kidx][0].copy()
                kind = kinds[kidx]
            else:
                t_new, xa_new, kind = float(sol.t[-1]), sol.y[:, -1].copy(), ""
            # a sampled valve law whose decision changes at a control instant of the segment:
            # the segment ends there (or, at its end event, the decision follows the event)
            decision = self._law_decision(sol, t, t_new, u, prm) if self.sampled_law else None
            if decision is not None and decision[3]:
                t_new, xa_new, kind = decision[0], decision[1].copy(), "law"
            if t_eval is not None:
                hi = t_end if t_new >= t_end * (1 - 1e-12) else t_new  # last sample kept
                te = t_eval[(t_eval >= t) & (t_eval <= hi)]
                if te.size:
                    samples.append((te, sol.sol(te)))
            self.segments.append(_Segment(t, t_new, u, blocked, ue))
            if kind == "break":  # valve breakpoint (theta exact)
                xa_new[I_THETA] = theta_break
                on_mark = abs(math.remainder(theta_break, TWO_PI)) < 1e-9
                theta_break = self.schedule.next_break(theta_break + 1e-9)
                u = self.schedule.at(theta_break - 1e-9 - 1e-12 * abs(theta_break))
                self.events.append((t_new, "valve"))
                if on_mark and on_period is not None:
                    stop_requested = bool(on_period(t_new, xa_new))
            elif kind == "force":  # F_net changed sign on a stop
                self.events.append((t_new, "release" if blocked else "turn"))
                hint = -sign if sign else 0
            elif kind in ("stop_top", "stop_bottom"):  # reached a stop
                xa_new[I_ZT] = self.stroke if kind == "stop_top" else 0.0
                self._on_stop(xa_new, ue)
                self.events.append((t_new, kind))
            elif kind and kind != "law":
                hint, force = self._on_form_event(kind, t_new, xa_new)
            if decision is not None:  # the law's new openings from here on
                u = decision[2]
                self.events.append((t_new, "valve"))
            # a segment cut by a law's decision (the state smooth there, only the openings
            # change) starts with the last full step; after any other event the solver picks
            # its own, small first step (an event function right at its zero is resolved)
            h_law = None
            if kind == "law" and sol.t.size >= 3 and sol.t[-2] > t:
                h_law = float(sol.t[-2] - sol.t[-3])
            stalls = stalls + 1 if t_new <= t else 0
            if stalls > 8:
                raise RuntimeError(f"event chattering at t = {t:.6g} s: {self.events[-3:]}")
            t, xa = t_new, xa_new
        return xa, samples

    #: True where a causal law decides the openings at control instants (the irregular
    #: whole-tank simulator): the segments keep their dense output for :meth:`_law_decision`
    sampled_law = False
    #: Longest segment integrated before a sampled law is asked, s: a decision that changes
    #: early in a long segment (a sealed tank waiting for its pressure to turn) then wastes at
    #: most this much integration, cut back to the decision.
    max_span = math.inf

    def _law_decision(self, sol, t: float, t_new: float, u: tuple[float, float],
                      prm: np.ndarray) -> tuple[float, np.ndarray, tuple[float, float], bool] | None:
        """The first control instant in (t, t_new] at which a sampled law changes the
        openings ``u``: (its time s, the state there, the new openings, whether the segment
        is cut there: False at the segment's end event itself); None without a change."""
        return None

    # -- hooks of the quasi-steady form (the water-column form overrides them) ------------
    def _start_segment(self, xa: np.ndarray, u: tuple[float, float], t: float, hint: int,
                       force: int) -> tuple[str, int, tuple[float, float], list[str] | None,
                                            float]:
        """(mode, sign of F_net, openings in effect, per-valve state, blocked) of the segment
        starting at (t, xa) under the commanded openings ``u``; may adjust ``xa`` in place."""
        mode, sign = self._mode(xa, u, hint)
        return mode, sign, u, None, 1.0 if mode == "blocked" else 0.0

    def _force_event(self, sign: int, prm: np.ndarray) -> Callable:
        """Event: F_net changes sign (away from ``sign``) while the plate rests on a stop."""
        fnet = self.fnet

        def ev_force(_t, x):
            return float(fnet(x, prm)[0])
        ev_force.terminal = True
        ev_force.direction = -sign if sign else 0
        return ev_force

    def _stop_events(self, off: float = 0.0) -> list[Callable]:
        """Events: the plate reaches the top (z_t = H_t) or bottom (z_t = 0) stop; ``off`` (m)
        keeps a plate that starts on a stop from counting as a crossing."""
        def ev_top(_t, x):
            return x[I_ZT] - self.stroke - off
        ev_top.terminal, ev_top.direction = True, 1

        def ev_bottom(_t, x):
            return x[I_ZT] + off
        ev_bottom.terminal, ev_bottom.direction = True, -1
        return [ev_top, ev_bottom]

    def _segment_events(self, mode: str, sign: int, prm: np.ndarray,
                        vstate: list[str] | None) -> tuple[list[Callable], list[str]]:
        """The events that can end the segment (besides the valve breakpoint) and their kinds:
        a moving plate meets a stop; a plate on a stop waits for F_net to change sign."""
        if mode == "moving":
            return self._stop_events(), ["stop_top", "stop_bottom"]
        return [self._force_event(sign, prm)], ["force"]

    def _first_event(self, sol, hit: list[int]) -> int:
        """Which of the events that fired in the last step ends the segment: the first
        listed (the breakpoint before a stop)."""
        return hit[0]

    def _on_stop(self, xa: np.ndarray, ue: tuple[float, float]) -> None:
        """Jump of the state (in place) when the plate reaches a stop: none here."""

    def _on_form_event(self, kind: str, t: float, xa: np.ndarray) -> tuple[int, int]:
        """A form's own event ``kind`` at (t, xa): (hint, force) for the next segment."""
        raise AssertionError(f"unknown event kind {kind!r}")

    def segment_at(self, t: np.ndarray) -> np.ndarray:
        """Index of the last segment holding each sample time ``t`` (t0 <= t <= t1; the later
        one at a shared end), -1 where none does."""
        t = np.asarray(t, dtype=float)
        t0 = np.array([s.t0 for s in self.segments])
        t1 = np.array([s.t1 for s in self.segments])
        out = np.full(t.shape, -1, dtype=int)
        if t0.size and np.all(t1[:-1] <= t0[1:]) and np.all(t0 <= t1):  # in time order
            i = np.searchsorted(t0, t, side="right") - 1
            ok = (i >= 0) & (t <= t1[np.maximum(i, 0)])
            out[ok] = i[ok]
            return out
        for k, (a, b) in enumerate(zip(t0, t1)):  # any order: the last listed wins
            out[(t >= a) & (t <= b)] = k
        return out

    def openings_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(u_out, u_in, blocked) in force at sample times ``t``."""
        k = self.segment_at(t)
        table = np.array([(s.u[OUTLET], s.u[INLET], s.blocked) for s in self.segments]
                         + [(0.0, 0.0, 0.0)])  # row -1: no segment
        uo, ui, bl = table[k].T
        return uo.astype(float), ui.astype(float), bl.astype(float)


#: A column velocity below this (m/s) counts as at rest when a segment starts.
V_REST = 1e-12


class _InertialIntegrator(_Integrator):
    """Event-driven integration of the water-column form (x = [z, z', z_t, theta, U, V_out,
    V_in]).

    Each valve is a commanded gate in series with a check valve. An open gate lets its column
    flow while the pressure difference drives it (or while it still moves); the check valve
    shuts at zero flow (event V = 0) and reopens when the pressure difference turns in favour
    (event p = 0). A commanded closure of a flowing column either stops it at once
    (``valve_closure = "instant"``: the water hammer; the kinetic energy lost is booked as
    ``closure_loss``, :func:`models.tank.closure_jump`) or takes effect when the column has
    stopped (``"at_rest"``: until then the valve keeps its last opening, nothing destroyed).
    A plate reaching a stroke stop stops the columns with it; their kinetic energy is booked
    as ``impact_loss``.
    """

    layout = STATE_COLUMNS
    n_state = STATE_COLUMNS.size
    state_names = INERTIAL_STATE_NAMES
    quadratures = INERTIAL_QUADRATURES

    def __init__(self, boat: Boat, sea: Sea, schedule: PhaseSchedule, surge: bool,
                 rtol: float = RTOL) -> None:
        super().__init__(boat, sea, schedule, surge, rtol)
        self.f, self.fnet, self.aux = _compiled_inertial(self.model)
        self.last_open = [1.0, 1.0]
        #: |p| (Pa) below which the pressure counts as at its zero crossing
        self.p_tol = 1e-6 * boat.hull.mass * boat.water.gravity / boat.tank.plate_area
        self.i_impact = STATE_COLUMNS.size + INERTIAL_QUADRATURES.index("impact_loss")
        self.i_closure = STATE_COLUMNS.size + INERTIAL_QUADRATURES.index("closure_loss")
        self.instant_closure = boat.tank.closes_instantly

    def _close_instantly(self, xa: np.ndarray, u: tuple[float, float], t: float) -> None:
        """Stop every flowing column whose valve is commanded shut (in place, at time ``t``,
        s); the kinetic energy lost is added to ``closure_loss``."""
        closing = [u[j] == 0.0 and xa[I_V[j]] > V_REST for j in VALVES]
        if not any(closing):
            return
        tk = self.boat.tank
        e0 = _energies(self, xa)
        vo, vi = closure_jump(tk.plate_mass_kg, tk.plate_area, self.boat.water.density,
                              tk.nozzle_column_length, tk.inlet_column_length, tk.nozzle_area,
                              tk.inlet_area_m2, xa[I_V[OUTLET]], xa[I_V[INLET]], closing[OUTLET],
                              closing[INLET])
        xa[I_V[OUTLET]] = max(float(vo), 0.0) if u[OUTLET] > 0 else 0.0  # a check valve
        xa[I_V[INLET]] = max(float(vi), 0.0) if u[INLET] > 0 else 0.0  # takes a reversal
        xa[self.i_closure] += max(e0 - _energies(self, xa), 0.0)
        self.events.append((t, "closure"))

    def effective_openings_at(self, t: np.ndarray) -> np.ndarray:
        """Effective openings (2, n) at sample times ``t`` (0 where a check valve holds)."""
        k = self.segment_at(t)
        table = np.array([(s.ue[OUTLET], s.ue[INLET]) for s in self.segments] + [(0.0, 0.0)],
                         dtype=float)
        return table[k].T.copy()

    def _pressure(self, xa: np.ndarray, ue: tuple[float, float]) -> float:
        return float(self.aux(xa, self._prm(ue, 0.0))[0])

    def _effective(self, xa: np.ndarray, u: tuple[float, float], force: int = -1,
                   hint: int = 0) -> tuple[tuple[float, float], list[str]]:
        """Effective openings and per-valve state ('flow', 'closing', 'held', 'shut').

        A valve at rest opens when the pressure difference across it favours the flow; ``hint``
        is the sign of the plate force just after it crossed zero (the pressure is ~0 there),
        ``force`` a valve whose check-open event has just fired."""
        ue, state = [0.0, 0.0], ["shut", "shut"]
        for j in VALVES:
            if u[j] > 0:
                self.last_open[j] = u[j]
            if xa[I_V[j]] > V_REST:
                ue[j] = u[j] if u[j] > 0 else self.last_open[j]
                state[j] = "flow" if u[j] > 0 else "closing"
        waiting = [j for j in VALVES if state[j] == "shut" and u[j] > 0]
        if waiting:
            p = float(hint) if hint else self._pressure(xa, tuple(ue))
            if not hint and abs(p) < self.p_tol:  # at a zero of p: where is it heading?
                prm = self._prm(tuple(ue), 0.0)
                dt = 1e-7 * self.sea.encounter_period(max(xa[I_SPEED], 0.0))
                p = self._pressure(xa + dt * self.f(xa, prm), tuple(ue))
            for j in waiting:
                favour = p > 0 if j == OUTLET else p < 0
                if favour or force == j:
                    ue[j], state[j] = u[j], "flow"
                else:
                    state[j] = "held"
        return tuple(ue), state

    # -- hooks of the water-column form --------------------------------------------------
    def _start_segment(self, xa: np.ndarray, u: tuple[float, float], t: float, hint: int,
                       force: int) -> tuple[str, int, tuple[float, float], list[str] | None,
                                            float]:
        """As the quasi-steady form, after the instant closures; a blocked plate stops the
        columns, otherwise the check valves decide the openings in effect."""
        if self.instant_closure:
            self._close_instantly(xa, u, t)
        mode, sign = self._mode(xa, u, hint)
        if mode == "blocked":
            xa[COLUMNS] = 0.0
            return mode, sign, (0.0, 0.0), ["shut", "shut"], 1.0
        ue, vstate = self._effective(xa, u, force, hint)
        return mode, sign, ue, vstate, 0.0

    def _segment_events(self, mode: str, sign: int, prm: np.ndarray,
                        vstate: list[str] | None) -> tuple[list[Callable], list[str]]:
        """A blocked plate waits for F_net to change sign; otherwise the stops (a resting
        plate too) and, per valve, its column stopping (check valve shuts) or the pressure
        turning in favour (check valve opens)."""
        if mode == "blocked":
            return [self._force_event(sign, prm)], ["force"]
        evs = self._stop_events(off=1e-13 * self.stroke)  # a plate starting on a stop
        kinds = ["stop_top", "stop_bottom"]               # is not a crossing
        aux = self.aux
        for j in VALVES:
            if vstate[j] in ("flow", "closing"):
                def ev_zero(_t, x, i=I_V[j]):  # offset: a column starting from rest
                    return x[i] + 1e-14   # is not a crossing at its first step
                ev_zero.terminal, ev_zero.direction = True, -1
                evs.append(ev_zero)
                kinds.append(f"check_close{j}")
            elif vstate[j] == "held":
                def ev_open(_t, x, j=j):
                    pr = float(aux(x, prm)[0])
                    return pr if j == OUTLET else -pr
                ev_open.terminal, ev_open.direction = True, 1
                evs.append(ev_open)
                kinds.append(f"check_open{j}")
        return evs, kinds

    def _first_event(self, sol, hit: list[int]) -> int:
        """The earliest event (several may fall in the last step)."""
        return min(hit, key=lambda i: sol.t_events[i][0])

    def _on_stop(self, xa: np.ndarray, ue: tuple[float, float]) -> None:
        """The columns stop with the plate: their kinetic energy is booked as
        ``impact_loss``."""
        ke = float(self.aux(xa, self._prm(ue, 0.0))[3]) \
            - 0.5 * self.boat.tank.stiffness * (xa[I_ZT] - HYD.get(self.hyd_v, "z_n"))**2
        xa[self.i_impact] += max(ke, 0.0)
        xa[COLUMNS] = 0.0

    def _on_form_event(self, kind: str, t: float, xa: np.ndarray) -> tuple[int, int]:
        """Check valves: a column stopping shuts its valve; the pressure turning in favour of a
        held valve opens it (the plate force's sign just after is the hint)."""
        if kind.startswith("check_close"):
            xa[I_V[int(kind[-1])]] = 0.0
            self.events.append((t, "check_close"))
            return 0, -1
        if kind.startswith("check_open"):
            force = int(kind[-1])
            self.events.append((t, "check_open"))
            return (1 if force == 0 else -1), force
        return super()._on_form_event(kind, t, xa)


def _integrator(boat: Boat, sea: Sea, schedule: PhaseSchedule, surge: bool,
                rtol: float = RTOL) -> _Integrator:
    """The integrator of the boat's tank model (quasi-steady or water-column states)."""
    cls = _InertialIntegrator if boat.tank.inertial else _Integrator
    return cls(boat, sea, schedule, surge, rtol)


def _energies(integ: _Integrator, xa: np.ndarray) -> float:
    """Kinetic (plate + columns) plus spring energy (J) at augmented state ``xa``."""
    if integ.layout is STATE_COLUMNS:
        return float(integ.aux(xa, integ._prm((1.0, 1.0), 0.0))[3])
    return 0.5 * integ.boat.tank.stiffness * (xa[I_ZT] - HYD.get(integ.hyd_v, "z_n"))**2


def _outputs(integ: "_Integrator", t: np.ndarray, xa: np.ndarray) -> dict[str, np.ndarray]:
    """Every output at the samples (states + CONSISTENT_OUTPUTS + openings)."""
    uo, ui, bl = integ.openings_at(t)
    n = t.size
    ns = integ.n_state
    columns = integ.layout is STATE_COLUMNS
    fn = integ.model.inertial_rhs if columns else integ.model.rhs
    ue = integ.effective_openings_at(t) if columns else np.vstack([uo, ui])
    _, y = fn.map(n)(xa[:ns], ue, np.tile(integ.sea_v[:, None], n),
                     np.tile(integ.tank_v[:, None], n), np.tile(integ.hyd_v[:, None], n),
                     bl[None, :], np.full((1, n), integ.surge))
    y = np.asarray(y)
    out = {name: y[i] for i, name in enumerate(CONSISTENT_OUTPUTS)}
    out.update({name: xa[i] for i, name in enumerate(integ.state_names)})
    out.update(u_out=uo, u_in=ui, blocked=bl)
    if columns:  # openings in effect: a closing valve stays open until its flow stops
        out.update(u_out_eff=ue[OUTLET], u_in_eff=ue[INLET])
    return out


def _sampled_run(integ: _Integrator, xa0: np.ndarray, t_end: float, t_eval: np.ndarray,
                 on_period=None) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Integrate from t = 0 to ``t_end``; (final state, sample times, outputs at them)."""
    x_end, smp = integ.run(xa0, 0.0, t_end, t_eval=t_eval, on_period=on_period)
    ts = np.concatenate([s[0] for s in smp])
    xs = np.hstack([s[1] for s in smp])
    ts, idx = np.unique(ts, return_index=True)
    return x_end, ts, _outputs(integ, ts, xs[:, idx])


def initial_state(boat: Boat, sea: Sea, speed: float, zt0: float | None = None,
                  initial: str = "steady", theta0: float = 0.0) -> np.ndarray:
    """Augmented initial state: hull on its closed-form steady orbit (or at rest), z_t0
    (default H_t / 2), water columns at rest (water-column form), quadratures zero."""
    sea = regular_wave(sea)
    if initial not in ("steady", "rest"):
        raise InputError("initial", "'steady' or 'rest'", initial)
    zt0 = 0.5 * boat.tank.stroke if zt0 is None else float(zt0)
    if not 0.0 <= zt0 <= boat.tank.stroke:
        raise InputError("zt0", f"in [0, {boat.tank.stroke:g}] m", zt0)
    z = zd = 0.0
    if initial == "steady":
        we = sea.encounter_frequency(speed)
        z, zd, _ = (float(v) for v in steady_heave(boat.hull, sea.amplitude, we, theta0,
                                                   sea.omega, sea.cos_heading))
    state = dict(z=z, z_dot=zd, zt=zt0, theta=theta0, speed=speed)
    if boat.tank.inertial:
        return np.concatenate([STATE_COLUMNS.pack(**state, V_out=0.0, V_in=0.0),
                               np.zeros(len(INERTIAL_QUADRATURES))])
    return np.concatenate([STATE.pack(**state), np.zeros(len(QUADRATURES))])


def _quadrature_means(xa0: np.ndarray, xa1: np.ndarray, duration: float) -> dict[str, float]:
    layout = _state_layout(xa0)
    ns = layout.size
    names = INERTIAL_QUADRATURES if layout is STATE_COLUMNS else QUADRATURES
    d = (xa1[ns:] - xa0[ns:]) / duration
    return {name: float(d[i]) for i, name in enumerate(names)}


def _audit(integ: _Integrator, means: dict[str, float], xa_start: np.ndarray,
           xa_end: np.ndarray, duration: float) -> dict[str, float]:
    """Energy audit of a window: storage change (spring + kinetic) from its end states."""
    stored = (_energies(integ, xa_end) - _energies(integ, xa_start)) / duration
    return metrics.consistent_energy_audit(means, stored)


@dataclass
class PeriodicState:
    """One encounter period of the periodic steady state at a fixed speed.

    ``t`` starts at theta = 0; ``outputs`` as :func:`simulate`; ``means`` are exact period means
    of the quadrature outputs (W, N, m^3/s); ``audit`` the energy balance;
    ``periodicity_residual`` = max(|dz|/A0, |dz'|/(w_e A0), |dz_t|/H_t) over the last period
    (and |dV|/(w_e A0) of the water columns).
    """

    speed: float
    period_s: float
    t: np.ndarray
    outputs: dict[str, np.ndarray]
    means: dict[str, float]
    audit: dict[str, float]
    converged: bool
    periodicity_residual: float
    periods_used: int
    final_state: np.ndarray
    #: the orbit's fixed point and the period map's Jacobian there (water-column form), to
    #: start a neighbouring orbit from (:class:`OrbitGuesses`); None for the quasi-steady form
    guess: "OrbitGuess | None" = None


def _residual(sea: Sea, boat: Boat, speed: float, a: np.ndarray, b: np.ndarray) -> float:
    we = sea.encounter_frequency(speed)
    sc = np.array([sea.amplitude, we * sea.amplitude, boat.tank.stroke])
    res = float(np.max(np.abs(b[PERIODIC] - a[PERIODIC]) / sc))
    if boat.tank.inertial:
        res = max(res, float(np.max(np.abs(b[COLUMNS] - a[COLUMNS]))) / (we * sea.amplitude))
    return res


def periodic_steady_state(boat: Boat, sea: Sea, speed: float,
                          schedule: PhaseSchedule | None = None, zt0: float | None = None,
                          tol: float = 1e-6, max_periods: int = 400, samples: int = 400,
                          rtol: float = RTOL, guess: "OrbitGuess | None" = None
                          ) -> PeriodicState:
    """The periodic orbit at fixed ``speed`` (m/s), found by shooting on the plate position.

    The hull starts on its closed-form steady orbit, so only z_t can drift: the plate is
    neutral (its spring is weak), and a schedule whose outflow and inflow volumes differ drives
    it onto a stop. The period map z_t(0) -> z_t(T_e) is solved for its fixed point with Brent's
    method over [0, H_t]; when the drift has one sign over the whole stroke the orbit rests on
    that stop, and plain period-by-period iteration from the stop converges in a few periods.
    With water-column states the fixed point of (z_t, V_out, V_in) -> one period later is
    found by a quasi-Newton root (scipy ``hybr``) after a few plain periods; given a ``guess``
    (a neighbouring orbit's fixed point and Jacobian, :attr:`PeriodicState.guess`), by
    Broyden's method started there instead (:func:`_warm_fixed_point`, typically 2-4 periods
    instead of about 12), the cold search being the fallback. Both stop at the same
    tolerances, so they find the same orbit to well within ``tol``; a guess replaces ``zt0``
    as the start (where several orbits exist, the warm start finds the guess's).
    """
    sea = regular_wave(sea)
    schedule = schedule or PhaseSchedule.paper_rule()
    period = sea.encounter_period(speed)
    integ = _integrator(boat, sea, schedule, surge=False, rtol=rtol)
    stroke = boat.tank.stroke
    used = [0]

    def period_map(x_start: np.ndarray) -> np.ndarray:
        x_end, _ = integ.run(x_start, 0.0, period)
        x_end[I_THETA] = TWO_PI
        used[0] += 1
        return x_end

    def drift(z: float) -> float:
        x = initial_state(boat, sea, speed, z)
        return float(period_map(x)[I_ZT] - z)

    def iterate(x: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Up to ``n`` plain periods from ``x``: (last period's start, its end, residual)."""
        x_end, res = period_map(x), math.inf
        for i in range(n):
            res = _residual(sea, boat, speed, x, x_end)
            if res < tol or i == n - 1:
                break
            x = _restart(x_end)
            x_end = period_map(x)
        return x, x_end, res

    z0 = (min(max(boat.tank.spring_neutral, 0.05 * stroke), 0.95 * stroke)
          if boat.tank.inertial else 0.5 * stroke) if zt0 is None else float(zt0)
    found: "OrbitGuess | None" = None
    if boat.tank.inertial:
        shoot = _Shooting(boat, sea, speed, period_map, tol, rtol)
        warm = _warm_fixed_point(shoot, guess) if guess is not None else None
        if warm is None:
            warm = _inertial_fixed_point(boat, sea, speed, z0, period_map, iterate, tol,
                                         max_periods, used, shoot)
        xa, x_end, res, found = warm
    else:
        xa, x_end, res = iterate(initial_state(boat, sea, speed, z0), 1)
        if res >= tol and abs(x_end[I_ZT] - z0) / stroke >= tol:
            d0 = x_end[I_ZT] - z0
            edge = stroke if d0 > 0 else 0.0
            xa, x_end, res = iterate(initial_state(boat, sea, speed, edge), 6)
            if res >= tol:  # the orbit does not touch the stop: an interior fixed point
                d_edge = drift(edge)
                if d_edge * d0 < 0:
                    lo, hi = sorted((z0, edge))
                    z0 = brentq(drift, lo, hi, xtol=tol * stroke * 1e-2, rtol=1e-12)
                    xa, x_end, res = iterate(initial_state(boat, sea, speed, z0), 1)
        if res >= tol:
            xa, x_end, res = iterate(xa if res == math.inf else _restart(x_end),
                                     max(max_periods - used[0], 1))
    out: dict[str, np.ndarray] = {}
    ts = np.zeros(0)
    if samples > 0:  # the converged period once more, sampled (same start, same orbit)
        integ.segments.clear()
        x_end, ts, out = _sampled_run(integ, xa, period, np.linspace(0.0, period, samples + 1))
        x_end[I_THETA] = TWO_PI
        res = _residual(sea, boat, speed, xa, x_end)
    means = _quadrature_means(xa, x_end, period)
    audit = _audit(integ, means, xa, x_end, period)
    return PeriodicState(speed, period, ts, out, means, audit, bool(res < tol), res,
                         used[0] + (samples > 0), x_end, found)


@dataclass(frozen=True)
class OrbitGuess:
    """A periodic orbit's fixed point of the period map and the map's Jacobian there.

    ``s`` = (z_t / H_t, V_out / (omega_e A), V_in / (omega_e A)) at theta = 0 (-); ``jacobian``
    (3 x 3, -) of the scaled drift F(s) = P(s) - s over one period where the orbit was found by
    a root of F (the cold search's hybr, or a warm start from such an orbit), None where it was
    found by plain periods (a warm start from it then begins as a plain period, J = -I, and
    stops as plain periods do, :func:`_warm_fixed_point`). The scalings make the guess of one
    orbit a start for another at a nearby spring or speed.
    """

    s: np.ndarray
    jacobian: np.ndarray | None = None


class _Shooting:
    """The scaled period map of the water-column form at one speed: F(s) = P(s) - s on
    s = (z_t / H_t, V_out / (omega_e A), V_in / (omega_e A)), the hull on its closed-form
    steady orbit (it does not feel the plate: its heave is periodic from the first period)."""

    def __init__(self, boat: Boat, sea: Sea, speed: float, period_map, tol: float,
                 rtol: float) -> None:
        self.boat, self.sea, self.speed, self.period_map = boat, sea, speed, period_map
        self.tol, self.rtol = tol, rtol
        self.stroke = boat.tank.stroke
        self.vs = sea.encounter_frequency(speed) * sea.amplitude
        self.base: np.ndarray | None = None

    def start(self, s: np.ndarray) -> np.ndarray:
        """The augmented start state of scaled ``s`` (z_t clamped to the stroke, V >= 0)."""
        if self.base is None:
            self.base = initial_state(self.boat, self.sea, self.speed, 0.5 * self.stroke)
        x = self.base.copy()
        x[I_ZT] = min(max(s[0] * self.stroke, 0.0), self.stroke)
        x[COLUMNS] = np.maximum(s[1:3] * self.vs, 0.0)
        return x

    def follow_hull(self, x_end: np.ndarray) -> None:
        """The next start's hull state: the last period's end (the integrated orbit, whose
        period-to-period change is the integrator's error, not the closed form's)."""
        if self.base is not None:
            self.base[[I_Z, I_ZD]] = x_end[[I_Z, I_ZD]]

    def scaled(self, x: np.ndarray) -> np.ndarray:
        """Scaled s of a start state ``x``."""
        return np.array([x[I_ZT] / self.stroke, *(x[COLUMNS] / self.vs)])

    def drift(self, x: np.ndarray, x_end: np.ndarray) -> np.ndarray:
        """Scaled F over one period from ``x`` to ``x_end``."""
        return np.array([(x_end[I_ZT] - x[I_ZT]) / self.stroke,
                         *((x_end[COLUMNS] - x[COLUMNS]) / self.vs)])

    def residual(self, x: np.ndarray, x_end: np.ndarray) -> float:
        """The periodicity residual of :class:`PeriodicState` over that period."""
        return _residual(self.sea, self.boat, self.speed, x, x_end)


#: Broyden iterations of a warm start before it gives way to the cold search.
WARM_ITERATIONS = 6


def _warm_fixed_point(shoot: _Shooting, guess: OrbitGuess):
    """The fixed point by Broyden's method from a neighbouring orbit's ``guess``; (start, end,
    residual, guess) or None when it does not converge within :data:`WARM_ITERATIONS`.

    Stops as the cold search that found the neighbour would: an orbit found by a root (the
    guess has a Jacobian) where the full periodicity residual is below ``tol`` and the scaled
    drift |F| below max(1e-3 tol, rtol) (the root's step tolerance; below the integrator's
    rtol the drift is noise) or the last step was below 1e-3 tol; an orbit found by plain
    periods (no Jacobian) where the residual is below ``tol``. The steps are Newton's on the
    guess's Jacobian (J = -I, a plain period, where it has none), updated by Broyden's rule.
    A step that does not reduce |F| is retried at half length once, then the warm start
    gives up (the cold search takes over). Each evaluation is one period."""
    plain = guess.jacobian is None
    ftol = math.inf if plain else max(1e-3 * shoot.tol, shoot.rtol)
    jac = -np.eye(3) if plain else np.array(guess.jacobian, dtype=float)
    try:
        x = shoot.start(guess.s)
        s = shoot.scaled(x)
        x_end = shoot.period_map(x)
        shoot.follow_hull(x_end)
        f = shoot.drift(x, x_end)
        step = math.inf
        for _ in range(WARM_ITERATIONS):
            fmax = float(np.max(np.abs(f)))
            res = shoot.residual(x, x_end)
            if res < shoot.tol and (fmax <= ftol or step <= 1e-3 * shoot.tol):
                return x, x_end, res, OrbitGuess(s, None if plain else jac)
            try:
                ds = np.linalg.solve(jac, -f)
            except np.linalg.LinAlgError:
                return None
            for _half in range(2):
                x_new = shoot.start(s + ds)
                s_new = shoot.scaled(x_new)
                xe_new = shoot.period_map(x_new)
                shoot.follow_hull(xe_new)
                f_new = shoot.drift(x_new, xe_new)
                if np.max(np.abs(f_new)) <= max(0.9 * fmax, min(ftol, shoot.tol)):
                    break
                ds = 0.5 * ds
            else:
                return None
            d = s_new - s
            dd = float(d @ d)
            if dd > 0.0:  # Broyden's (good) rank-one update
                jac = jac + np.outer(f_new - f - jac @ d, d) / dd
            step = float(np.max(np.abs(d)))
            s, x, x_end, f = s_new, x_new, xe_new, f_new
        res = shoot.residual(x, x_end)
        if res < shoot.tol and float(np.max(np.abs(f))) <= ftol:
            return x, x_end, res, OrbitGuess(s, None if plain else jac)
    except RuntimeError:  # event chattering on the way: the cold search decides
        return None
    return None


#: Plain periods from the closed-form start before the root search; more while the
#: residual falls fast enough to reach ``tol`` within :data:`PLAIN_EXTRA` more periods (a
#: strongly damped plate-column oscillator: plain periods are cheaper than a root there).
PLAIN_PERIODS, PLAIN_EXTRA = 4, 4


def _plain_periods(shoot: _Shooting, x: np.ndarray):
    """Plain periods from ``x``: :data:`PLAIN_PERIODS`, then on while the residual contracts
    fast enough (at most :data:`PLAIN_EXTRA` more); (last period's start, end, residual)."""
    x_end = shoot.period_map(x)
    res, prev, n = shoot.residual(x, x_end), math.inf, 1
    while res >= shoot.tol:
        rate = res / prev
        if n >= PLAIN_PERIODS and not (
                rate < 0.5 and n < PLAIN_PERIODS + PLAIN_EXTRA
                and math.log(shoot.tol / res) / math.log(rate) <= PLAIN_PERIODS + PLAIN_EXTRA - n):
            break
        x = _restart(x_end)
        x_end = shoot.period_map(x)
        prev, res, n = res, shoot.residual(x, x_end), n + 1
    return x, x_end, res


def _inertial_fixed_point(boat: Boat, sea: Sea, speed: float, z0: float, period_map,
                          iterate, tol: float, max_periods: int, used: list[int],
                          shoot: _Shooting):
    """Periodic orbit of the water-column form: plain periods, then a root of the period map
    on (z_t, V_out, V_in), then plain periods again if the root did not converge; (start, end,
    residual, :class:`OrbitGuess`)."""
    from scipy.optimize import root
    xa, x_end, res = _plain_periods(shoot, initial_state(boat, sea, speed, z0))
    if res < tol:
        return xa, x_end, res, OrbitGuess(shoot.scaled(xa))
    d0 = x_end[I_ZT] - xa[I_ZT]
    if abs(d0) > 1e-3 * boat.tank.stroke:  # drifting: try the orbit on the stop it heads to
        xe, xe_end, res_e = iterate(initial_state(boat, sea, speed,
                                                  boat.tank.stroke if d0 > 0 else 0.0), 6)
        if res_e < tol:
            return xe, xe_end, res_e, OrbitGuess(shoot.scaled(xe))
    base = _restart(x_end)
    shoot.base = base

    def fun(s: np.ndarray) -> np.ndarray:
        x = shoot.start(s)
        return shoot.drift(x, period_map(x))

    s0 = shoot.scaled(base)
    jac = None
    try:
        # step tolerance 1e-3 tol, not below the integrator's rtol (a finer step only
        # measures the integrator's noise: tens of periods for nothing)
        sol = root(fun, s0, method="hybr",
                   options={"xtol": max(1e-3 * tol, shoot.rtol), "maxfev": 60})
        xs = shoot.start(sol.x)
        r = np.zeros((3, 3))
        r[np.triu_indices(3)] = sol.r
        jac = sol.fjac.T @ r  # hybr's final (Broyden-updated) Jacobian, J = Q R
    except RuntimeError:
        xs = base
    xa, x_end, res = iterate(xs, 2)
    if res >= tol:
        xa, x_end, res = iterate(_restart(x_end), max(max_periods - used[0], 1))
        return xa, x_end, res, OrbitGuess(shoot.scaled(xa))
    return xa, x_end, res, OrbitGuess(shoot.scaled(xa), jac)


#: Farthest neighbour (|ln c_t ratio| + |ln speed ratio|) an orbit is started from: further,
#: the warm start seldom converges and the cold search is cheaper.
MAX_GUESS_DISTANCE = 1.0


class OrbitGuesses:
    """Guesses (:class:`OrbitGuess`) of the orbits computed so far of one boat (but for its
    spring), sea and schedule, by spring c_t (N/m) and speed (m/s): :meth:`nearest` is the
    one closest in |ln c_t ratio| + |ln speed ratio| (or a prediction along a line of
    orbits through it), to start the next orbit from."""

    def __init__(self) -> None:
        self._items: list[tuple[float, float, OrbitGuess]] = []

    def nearest(self, c_t: float, speed: float, max_distance: float = MAX_GUESS_DISTANCE
                ) -> OrbitGuess | None:
        """The guess of the orbit nearest to (c_t, speed), or None if there is none within
        ``max_distance`` (in |ln c_t ratio| + |ln speed ratio|)."""
        lc, lu = math.log(max(c_t, 1e-300)), math.log(max(speed, 1e-300))
        best, dist = None, max_distance
        for c, u, g in self._items:
            d = abs(c - lc) + abs(u - lu)
            if d < dist:
                best, dist = (c, u, g), d
        if best is None:
            return None
        return self._extrapolated(best, lc, lu) or best[2]

    def _extrapolated(self, near: tuple[float, float, OrbitGuess], lc: float, lu: float
                      ) -> OrbitGuess | None:
        """A prediction along a line of fixed c_t or fixed speed through the nearest orbit:
        linear between the nearest orbits on either side (a search inside its bracket), else
        beyond the nearest orbit and its nearest neighbour on that line (the reach scan, a
        cruise bracket), a third to twice their spacing, by the parabola through a third
        orbit continuing their sequence at a like spacing or else by their secant; None where
        there is none of these. The Jacobian is the nearest orbit's."""
        c1, u1, g1 = near
        line = 0 if abs(lc - c1) <= 1e-12 else 1 if abs(lu - u1) <= 1e-12 else None
        if line is None:
            return None
        x = lu if line == 0 else lc
        pts = [((u if line == 0 else c), g) for c, u, g in self._items
               if (abs(c - c1) if line == 0 else abs(u - u1)) <= 1e-12]
        left = max((pair for pair in pts if pair[0] < x), key=lambda pair: pair[0],
                   default=None)
        right = min((pair for pair in pts if pair[0] > x), key=lambda pair: pair[0],
                    default=None)
        inter = None  # interpolation, over a span within the farthest start (MAX_GUESS_DISTANCE)
        if left is not None and right is not None and right[0] - left[0] <= MAX_GUESS_DISTANCE:
            w = (x - left[0]) / (right[0] - left[0])
            inter = OrbitGuess(left[1].s + w * (right[1].s - left[1].s), g1.jacobian)
        x1 = u1 if line == 0 else c1
        prev, gap = None, math.inf
        for x0, g in pts:
            if g is not g1 and 0.0 < abs(x0 - x1) < gap:
                prev, gap = (x0, g), abs(x0 - x1)
        if prev is None or not gap / 3.0 <= abs(x - x1) <= 2.0 * gap \
                or (inter is not None and right[0] - left[0] <= abs(x - prev[0])):
            return inter  # no neighbour on the line spaced like the step, or a closer pair
        x0, g0 = prev
        # a third orbit continuing the sequence (x00, x0, x1) at a like spacing: quadratic
        beyond = [(xx, g) for xx, g in pts if (xx - x0) * (x0 - x1) > 0.0
                  and gap / 3.0 <= abs(xx - x0) <= 3.0 * gap]
        if beyond:
            x00, g00 = min(beyond, key=lambda pair: abs(pair[0] - x0))
            ls = [(x - x0) * (x - x00) / ((x1 - x0) * (x1 - x00)),
                  (x - x1) * (x - x00) / ((x0 - x1) * (x0 - x00)),
                  (x - x1) * (x - x0) / ((x00 - x1) * (x00 - x0))]
            return OrbitGuess(ls[0] * g1.s + ls[1] * g0.s + ls[2] * g00.s, g1.jacobian)
        w = (x - x1) / (x1 - x0)
        return OrbitGuess(g1.s + w * (g1.s - g0.s), g1.jacobian)

    def add(self, c_t: float, speed: float, state: PeriodicState | None) -> None:
        """Keep the guess of ``state`` (computed at c_t, speed), if it has one and converged."""
        if state is not None and state.guess is not None and state.converged:
            self._items.append((math.log(max(c_t, 1e-300)), math.log(max(speed, 1e-300)),
                                state.guess))

    def __len__(self) -> int:
        return len(self._items)


def _restart(x_end: np.ndarray) -> np.ndarray:
    """A period's end state as the next period's start (phase and quadratures reset)."""
    x = x_end.copy()
    x[I_THETA], x[_state_layout(x).size:] = 0.0, 0.0
    return x


@dataclass
class CruiseResult:
    """Cruise speed: the U at which the period-mean thrust equals R(U)."""

    speed: float  #: m/s
    mean_thrust: float  #: N
    resistance: float  #: N
    state: PeriodicState
    evaluations: int


def cruise_speed(boat: Boat, sea: Sea, schedule: PhaseSchedule | None = None,
                 zt0: float | None = None, xtol: float = 1e-6, max_speed: float = 30.0,
                 samples: int = 400, guesses: OrbitGuesses | None = None) -> CruiseResult:
    """Solve mean T(U) = R(U) for U (m/s) with omega_e evaluated at U.

    Bracket: 1e-4 m/s, then 0.5 m/s doubled until the net thrust is negative (the lowest root
    found that way). Brent's method runs on sgn(T) sqrt|T| - sqrt(R), which has the same roots
    and signs as T - R but is nearly linear in U (T varies slowly, R ~ U^2), so it takes a
    few periodic states. Returns speed 0 if the schedule gives no positive net thrust even at
    rest. ``samples`` is passed to :func:`periodic_steady_state` (0: means only). Each orbit
    starts from the nearest one computed before (``guesses``: those of earlier calls with the
    same boat, sea and schedule family, else this call's own), the same orbits found in
    fewer periods.
    """
    sea = regular_wave(sea)
    schedule = schedule or PhaseSchedule.paper_rule()
    cache: dict[float, PeriodicState] = {}
    bank = OrbitGuesses() if guesses is None else guesses
    c_t = boat.tank.stiffness

    def state(u: float) -> PeriodicState:
        if u not in cache:
            cache[u] = periodic_steady_state(boat, sea, u, schedule, zt0, samples=samples,
                                             guess=bank.nearest(c_t, u))
            bank.add(c_t, u, cache[u])
        return cache[u]

    def net(u: float) -> float:
        m = state(u).means
        return m["thrust"] - m["resistance"]

    def root_fn(u: float) -> float:
        m = state(u).means
        t, r = m["thrust"], max(m["resistance"], 0.0)
        return math.copysign(math.sqrt(abs(t)), t) - math.sqrt(r)

    lo = 1e-4
    if net(lo) <= 0.0:
        st = state(lo)
        return CruiseResult(0.0, st.means["thrust"], 0.0, st, len(cache))
    hi = 0.5
    while net(hi) > 0.0:
        lo, hi = hi, 2.0 * hi
        if hi > max_speed:
            raise RuntimeError(f"no cruise speed below {max_speed} m/s")
    u = float(brentq(root_fn, lo, hi, xtol=xtol, rtol=1e-10))
    st = state(u)
    return CruiseResult(u, st.means["thrust"], st.means["resistance"], st, len(cache))


def simulate(boat: Boat, sea: Sea, schedule: PhaseSchedule | None = None,
             speed: float = 1.0, hold_speed: bool = False, duration: float = 30.0,
             zt0: float | None = None, sample_dt: float = 0.02, initial: str = "steady",
             periodic_tol: float = 1e-6, rtol: float = RTOL) -> SimulationResult:
    """Time-domain simulation with surge (or ``hold_speed``) from speed U0 = ``speed`` (m/s).

    Samples every ``sample_dt`` s. The summary holds the exact window means, the energy audit,
    the periodic steady state detection (state at successive theta = 2 pi n compared within
    ``periodic_tol``) and, with surge, the final and last-period speeds. ``rtol`` is the
    integrator's relative tolerance.
    """
    sea = regular_wave(sea)
    schedule = schedule or PhaseSchedule.paper_rule()
    if not duration > 0:
        raise InputError("duration", "> 0 s", duration)
    if not 0 < sample_dt <= duration:
        raise InputError("sample_dt", f"in (0, {duration:g}] s", sample_dt)
    sea.encounter_frequency(speed)  # rejects omega_e <= 0
    check_resolved(boat.hull, sea, [speed])  # a BEM hull resolves the wave at U0
    integ = _integrator(boat, sea, schedule, surge=not hold_speed, rtol=rtol)
    xa0 = initial_state(boat, sea, speed, zt0, initial, theta0=sea.phase_rad)
    marks: list[tuple[float, np.ndarray]] = []
    periodic_at: list[float] = []

    def on_period(t: float, x: np.ndarray) -> bool:
        if marks:
            if _residual(sea, boat, max(x[I_SPEED], 1e-9), marks[-1][1], x) < periodic_tol \
                    and not periodic_at:
                periodic_at.append(marks[-1][0])
        marks.append((t, x.copy()))
        return False

    n = int(math.floor(duration / sample_dt + 1e-9))
    t_eval = np.arange(n + 1) * sample_dt
    x_end, ts, out = _sampled_run(integ, xa0, duration, t_eval, on_period)
    means = _quadrature_means(xa0, x_end, duration)
    summary = {
        "model": "consistent", "sea_state": sea.as_dict(), "initial_speed_m_s": speed,
        **hydrodynamics_record(boat.hull),
        "hold_speed": hold_speed, "duration_s": duration,
        "encounter_period_initial_s": sea.encounter_period(speed),
        "final_speed_m_s": float(x_end[I_SPEED]),
        "means": means,
        "energy_audit": _audit(integ, means, xa0, x_end, duration),
        "wave_power": metrics.wave_power_figures(boat, sea),
        "zt_range_m": [float(out["zt"].min()), float(out["zt"].max())],
        "events": {k: sum(1 for _, e in integ.events if e == k)
                   for k in ("valve", "stop_top", "stop_bottom", "release", "turn",
                             "check_close", "check_open", "closure")},
        "periodic_steady_state": {"reached": bool(periodic_at),
                                  "from_time_s": periodic_at[0] if periodic_at else None,
                                  "tolerance": periodic_tol},
    }
    u_res = resolved_speed_max(boat.hull, sea)
    if math.isfinite(u_res):  # a BEM hull: the speed above which it is met unresolved
        summary["resolved_speed_max_m_s"] = u_res
        summary["left_resolved_range"] = bool(np.max(out["speed"]) > u_res)
    if len(marks) >= 2:
        (ta, xa_), (tb, xb) = marks[-2], marks[-1]
        summary["last_period"] = {
            "start_s": ta, "period_s": tb - ta,
            "means": _quadrature_means(xa_, xb, tb - ta),
            "speed_mean_m_s": float(np.mean(out["speed"][(ts >= ta) & (ts <= tb)])),
            "periodicity_residual": _residual(sea, boat, max(xb[I_SPEED], 1e-9), xa_, xb),
        }
    return SimulationResult("consistent", ts, out, list(integ.events), summary)
