"""Forward simulation of the ``paper`` variant (docs/model.md §4a), every ambiguous reading
an option.

The compiled CasADi Function :func:`models.dynamics.paper_model` is the right-hand side of a
scipy ``solve_ivp`` integration (DOP853). Discontinuities are integration restarts, never
smeared: crest start/end (theta = n pi, exact times since theta' = omega_e is constant), the
outlet gate (event F_w - c_t z_t = 0) and the stroke stop (event z_t = H_t). Per-cycle integrals
are quadrature states, so P, P_c and Mean V_drag are exact to the integrator's tolerance.

Units: SI; P, P_c in W (as the paper prints them), V_drag in m/s.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from wave_actuator_ocp.models import metrics
from wave_actuator_ocp.models.dynamics import PAPER_OUTPUTS, PaperModel, tank_vector, paper_model, sea_vector
from wave_actuator_ocp.models.layout import PAPER_PARAMS, PAPER_STATE
from wave_actuator_ocp.models.errors import InputError, require_positive
from wave_actuator_ocp.models.hull import steady_heave
from wave_actuator_ocp.models.paper_cases import PAPER_INITIAL_SPEED_M_S
from wave_actuator_ocp.models.parameters import Boat, SeaState
from wave_actuator_ocp.models.waves import Sea, regular_wave

from .compiled import augmented_rhs
from .paper_reading import OPTIONS, PaperReading, alternatives  # noqa: F401 (re-export)
from .result import SimulationResult
from .valves import PhaseSchedule

#: Positions in the paper variant's state (:data:`models.layout.PAPER_STATE`).
I_Z, I_ZD, I_ZT, I_THETA = (PAPER_STATE.index(n) for n in PAPER_STATE.names)

#: Quadrature states appended to x = [z, z', z_t, theta] (each the time integral of an output).
QUADRATURES = ("Fw_zeta", "Fr_zt", "V_drag", "plate_power", "jet_power")
STATE_NAMES = ("z", "z_dot", "zt", "theta")
RTOL, ATOL = 1e-10, 1e-12
#: Length of the packed parameter vector of the compiled Functions
#: (:data:`models.layout.PAPER_PARAMS`: the paper ``rhs`` inputs after x).
N_PARAMS = PAPER_PARAMS.size


@dataclass
class PaperCycle:
    """One counted crest: window and the per-cycle figures of Tables 3-6."""

    cycle: int  #: 1..N as in the tables
    crest_index: int  #: 0 = the crest starting at t = 0
    t_start_s: float
    t_end_s: float
    P_W: float  #: Eq. 30
    Pc_W: float  #: Eq. 31
    mean_V_drag_m_s: float  #: Eq. 29
    zt_end_m: float  #: plate displacement at crest end


@dataclass
class PaperResult(SimulationResult):
    """A paper-variant run: samples, events, summary and the counted cycles."""

    cycles: list[PaperCycle] = field(default_factory=list)
    reading: PaperReading = field(default_factory=PaperReading)
    drag_area: float = float("nan")

    @property
    def cruise_speed(self) -> float:
        """Mean of the per-cycle Mean V_drag, m/s."""
        return float(np.mean([c.mean_V_drag_m_s for c in self.cycles]))

    @property
    def eta(self) -> float:
        """Sum P_c / sum P over the counted cycles, -."""
        return float(sum(c.Pc_W for c in self.cycles) / sum(c.P_W for c in self.cycles))


@lru_cache(maxsize=16)
def _compiled(model: PaperModel) -> tuple[Callable, Callable]:
    """Compiled (augmented rhs, F_net) of (x + quadratures, packed params :data:`N_PARAMS`),
    each returning a 1-D array (see :mod:`simulation.compiled`)."""
    def rhs(x, prm):
        a = PAPER_PARAMS.unpack(prm)
        return model.rhs(x, a["gate"], a["stop"], a["fw_override"], a["use_override"], a["sea"],
                         a["tank"], a["speed0"], a["hydro_force"], a["keep_stop_force"],
                         a["drag_area"])
    return augmented_rhs("paper", PAPER_STATE.size, N_PARAMS, rhs, PAPER_OUTPUTS, QUADRATURES)


@dataclass
class _Segment:
    t0: float
    t1: float
    prm: np.ndarray
    sol: object  #: scipy OdeSolution (dense output)
    moving: bool


class _Run:
    """Event-driven integration of one (boat, sea, reading, speed0, drag_area)."""

    def __init__(self, boat: Boat, sea: Sea, reading: PaperReading, speed0: float,
                 drag_area: float) -> None:
        self.boat, self.sea, self.rd = boat, sea, reading
        self.model = paper_model(boat)
        self.f, self.fnet = _compiled(self.model)
        self.we = sea.encounter_frequency(speed0)
        self.base = PAPER_PARAMS.pack(
            gate=0.0, stop=0.0, fw_override=0.0, use_override=0.0, sea=sea_vector(sea),
            tank=tank_vector(boat.tank), speed0=speed0,
            hydro_force=1.0 if reading.force == "hydro" else 0.0,
            keep_stop_force=1.0 if reading.stop == "keep" else 0.0, drag_area=drag_area)
        self.stroke = boat.tank.stroke
        self.segments: list[_Segment] = []
        self.events: list[tuple[float, str]] = []

    def prm(self, gate: float, stop: float, fw_mean: float | None) -> np.ndarray:
        """Packed params for one segment (``fw_mean``: crest-mean F_w override, N)."""
        prm = self.base.copy()
        prm[PAPER_PARAMS.index("gate")], prm[PAPER_PARAMS.index("stop")] = gate, stop
        if fw_mean is not None:
            prm[PAPER_PARAMS.index("fw_override")] = fw_mean
            prm[PAPER_PARAMS.index("use_override")] = 1.0
        return prm

    def _opens(self, xa: np.ndarray, stop: float, fw_mean: float | None) -> bool:
        """Gate at a segment start: F_net > 0 just after (looked ahead when F_net ~ 0)."""
        closed = self.prm(0.0, stop, fw_mean)
        fn = float(self.fnet(xa, closed)[0])
        scale = self.boat.hull.mass * self.we**2 * self.sea.amplitude
        if abs(fn) > 1e-9 * scale:
            return fn > 0.0
        dt = 1e-6 / self.we
        x2 = xa + dt * self.f(xa, closed)
        return float(self.fnet(x2, closed)[0]) > 0.0

    def _crest_mean_force(self, t0: float, t1: float, xa: np.ndarray) -> float:
        """Eq. 27: m [(zeta' - z')(t1) - (zeta' - z')(t0)] / (t1 - t0), N."""
        amp, we = self.sea.amplitude, self.we
        closed = self.prm(0.0, 0.0, None)
        sol = solve_ivp(lambda _t, x: self.f(x, closed), (t0, t1), xa, method="DOP853",
                        rtol=RTOL, atol=ATOL)
        xb = sol.y[:, -1]
        rel0 = we * amp * math.cos(xa[I_THETA]) - xa[I_ZD]
        rel1 = we * amp * math.cos(xb[I_THETA]) - xb[I_ZD]
        return self.boat.hull.mass * (rel1 - rel0) / (t1 - t0)

    def crest_mean_force(self, t0: float, xa: np.ndarray) -> float | None:
        """The crest's constant F_w under ``force = crest_mean`` (else None), N."""
        if self.rd.force != "crest_mean":
            return None
        return self._crest_mean_force(t0, t0 + math.pi / self.we, xa)

    def interval(self, t0: float, t1: float, xa: np.ndarray, valve_open: bool,
                 fw_mean: float | None, stop: float) -> tuple[np.ndarray, float]:
        """Integrate [t0, t1] with the outlet valve open or shut by the schedule; returns
        (state, stop flag) at t1. Open means open while F_w - c_t z_t > 0 (events)."""
        rd = self.rd
        gated = valve_open or rd.outlet == "force"
        gate = 1.0 if gated and self._opens(xa, stop, fw_mean) else 0.0
        t = t0
        while t < t1:
            prm = self.prm(gate, stop, fw_mean)
            f, fnet = self.f, self.fnet
            evs = []
            if gated:
                def ev_gate(_t, x, p=prm):
                    return float(fnet(x, p)[0])
                ev_gate.terminal, ev_gate.direction = True, (-1 if gate else 1)
                evs.append(ev_gate)
            if gate and not stop and rd.stop != "none":
                def ev_stop(_t, x):
                    return x[I_ZT] - self.stroke
                ev_stop.terminal, ev_stop.direction = True, 1
                evs.append(ev_stop)
            sol = solve_ivp(lambda _t, x, p=prm: f(x, p), (t, t1), xa,
                            method="DOP853", rtol=RTOL, atol=ATOL, events=evs or None,
                            dense_output=True)
            if sol.status == -1:
                raise RuntimeError(f"integration failed at t = {t:.6g} s: {sol.message}")
            t_new, x_new = float(sol.t[-1]), sol.y[:, -1].copy()
            self.segments.append(_Segment(t, t_new, prm, sol.sol, bool(gate and not stop)))
            if sol.status == 1:
                if len(evs) > 1 and sol.t_events[1].size:
                    x_new[2], stop = self.stroke, 1.0
                    self.events.append((t_new, "stop"))
                else:
                    gate = 1.0 - gate
                    self.events.append((t_new, "outlet_open" if gate else "outlet_close"))
            elif t_new < t1:
                raise RuntimeError(f"no progress at t = {t:.6g} s")
            t, xa = (t1 if sol.status == 0 else t_new), x_new
        return xa, stop

    def state_at(self, t: np.ndarray) -> np.ndarray:
        """Augmented state at times ``t`` (s) from the dense outputs."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((4 + len(QUADRATURES), t.size))
        starts = np.array([s.t0 for s in self.segments])
        idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
        for i in np.unique(idx):
            m = idx == i
            seg = self.segments[i]
            out[:, m] = seg.sol(np.clip(t[m], seg.t0, seg.t1))
        return out

    def params_at(self, t: np.ndarray) -> np.ndarray:
        """Packed params in force at times ``t`` (left-closed segments)."""
        starts = np.array([s.t0 for s in self.segments])
        idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
        return np.stack([self.segments[i].prm for i in idx], axis=1)

    def quad(self, a: float, b: float, name: str) -> float:
        """Integral of quadrature ``name`` over [a, b]."""
        k = 4 + QUADRATURES.index(name)
        xs = self.state_at(np.array([a, b]))
        return float(xs[k, 1] - xs[k, 0])

    def moving_jet_energy(self, a: float, b: float) -> float:
        """Jet energy over [a, b] counted only while the plate moves, J."""
        k = 4 + QUADRATURES.index("jet_power")
        total = 0.0
        for s in self.segments:
            lo, hi = max(a, s.t0), min(b, s.t1)
            if s.moving and hi > lo:
                total += float(s.sol(hi)[k] - s.sol(lo)[k])
        return total


def initial_state(boat: Boat, sea: Sea, speed0: float, hull_start: str) -> np.ndarray:
    """Augmented state at t = 0 (theta = 0, z_t = 0, quadratures zero)."""
    sea = regular_wave(sea)
    xa = np.zeros(PAPER_STATE.size + len(QUADRATURES))
    if hull_start == "steady":
        we = sea.encounter_frequency(speed0)
        z, zd, _ = steady_heave(boat.hull, sea.amplitude, we, 0.0)
        xa[I_Z], xa[I_ZD] = float(z), float(zd)
    return xa


def _cycle_windows(n_start: int, counted: int | None, rd: PaperReading
                   ) -> list[int]:
    """Indices of the counted crests among the ``n_start`` crests starting before the end
    (fewer than ``counted`` when a slower encounter leaves fewer crests: see the summary)."""
    idx = list(range(n_start))
    if rd.cycles == "last_n" and counted is not None:
        if counted < 1:
            raise InputError("counted_cycles", ">= 1", counted)
        idx = idx[max(n_start - counted, 0):]  # all of them if the run has fewer crests
    return idx


def simulate_paper(boat: Boat, sea: Sea, reading: PaperReading | None = None,
                   speed0: float = PAPER_INITIAL_SPEED_M_S, duration: float = 30.0,
                   drag_area: float | None = None, sample_dt: float = 0.02,
                   counted_cycles: int | None = None,
                   schedule: PhaseSchedule | None = None) -> PaperResult:
    """Simulate the paper variant for ``duration`` s (extended to the end of the last counted
    window), forced at omega_e(``speed0``) (m/s).

    ``drag_area`` = C = c_d A_wl + c_f A_wt (m^2); ``None`` takes c_d calibrated on Case 2 under
    ``reading`` and c_f by ITTC-57 at ``speed0``. ``counted_cycles`` = N of the table (None:
    all crests). Samples every ``sample_dt`` s. ``schedule`` sets when the outlet valve may
    open (opening > 0.5 = open; the paper variant has no partial opening and no inlet law), the
    paper's rule by default; the counted cycles stay the wave crests. The ``forcing`` option is
    applied by the callers that know the cruise speed (:mod:`simulation.paper_calibration`);
    here omega_e uses speed0.
    """
    sea = regular_wave(sea)  # the variant counts theta from 0: a wave phase shifts the clock
    rd = reading or PaperReading()
    schedule = schedule or PhaseSchedule.paper_rule()
    require_positive("duration", duration)
    require_positive("sample_dt", sample_dt)
    if drag_area is None:
        from .paper_calibration import drag_area_for  # lazy: calibration runs this module
        drag_area = drag_area_for(boat, speed0, rd)
    require_positive("drag_area", drag_area)
    run = _Run(boat, sea, rd, speed0, drag_area)
    we, half = run.we, math.pi / run.we
    n_start = int(math.ceil(duration / (2.0 * half) - 1e-12))  # crests starting < duration
    counted = _cycle_windows(n_start, counted_cycles, rd)
    window = {"crest": half, "encounter_period": 2.0 * half,
              "wave_period": 1.0 / sea.frequency_hz}[rd.mean_window]
    t_end = max(duration, counted[-1] * 2.0 * half + max(half, window))
    n_half = int(math.ceil(t_end / half - 1e-9))
    xa, stop = initial_state(boat, sea, speed0, rd.hull_start), 0.0
    marks: list[tuple[float, np.ndarray]] = []
    zt_end: dict[int, float] = {}
    fw_mean: float | None = None
    for ta, tb, k in _intervals(schedule, we, n_half):
        phase = ta * we  # theta, rad (theta(0) = 0, theta' = omega_e)
        crest = k % 2 == 0
        if abs(phase - k * math.pi) < 1e-9 * max(1.0, phase):  # a crest or trough starts
            xa[I_THETA] = k * math.pi  # theta is exact: theta' = omega_e is constant
            if crest:
                marks.append((ta, np.append(xa[PAPER_STATE.span("z", "zt")], stop)))
            fw_mean = run.crest_mean_force(ta, xa) if crest else None
        valve = schedule.at(0.5 * (ta + tb) * we)[0] > 0.5
        xa, stop = run.interval(ta, tb, xa, valve, fw_mean, stop)
        if crest and abs(tb * we - (k + 1) * math.pi) < 1e-9 * max(1.0, tb * we):
            zt_end[k // 2] = float(xa[I_ZT])
            if rd.closed_plate == "refill":
                xa[I_ZT], stop = 0.0, 0.0
    t_end = n_half * half
    cycles = []
    for num, i in enumerate(counted, start=1):
        ta, tb = 2 * i * half, (2 * i + 1) * half
        norm = rd.sample_time if rd.normalise == "sample_time" else tb - ta
        cycles.append(PaperCycle(
            num, i, ta, tb, run.quad(ta, tb, "Fw_zeta") / norm,
            run.quad(ta, tb, "Fr_zt") / norm,
            run.quad(ta, ta + window, "V_drag") / window, zt_end[i]))
    t = np.arange(int(math.floor(t_end / sample_dt + 1e-9)) + 1) * sample_dt
    outputs = _outputs(run, t)
    res = PaperResult("paper", t, outputs, list(run.events), {}, cycles, rd, drag_area)
    res.summary = _summary(run, res, speed0, duration, t_end)
    res.summary["periodic_steady_state"] = periodic_from(marks, sea, we, boat.tank.stroke)
    return res


def simulate_paper_cli(boat: Boat, sea: Sea, speed: float, duration: float,
                       reading: PaperReading | None = None,
                       counted_cycles: int | None = None) -> PaperResult:
    """``wave-ocp simulate --model paper``: the best reading (or ``reading``), C calibrated
    on Case 2 (c_f at ``speed``), forced at omega_e(``speed``), every crest counted unless
    ``counted_cycles`` is given. Samples extend to the end of the last crest started."""
    return simulate_paper(boat, sea, reading, speed, duration, None, 0.02, counted_cycles)


def _intervals(schedule: PhaseSchedule, we: float, n_half: int
               ) -> list[tuple[float, float, int]]:
    """(t_start, t_end, half-period index k) between every crest/trough boundary (theta = k pi)
    and schedule breakpoint, up to theta = n_half pi."""
    brk = set()
    for n in range((n_half + 1) // 2 + 1):
        brk.update(2.0 * math.pi * n + s for s in (0.0, math.pi, *schedule.start))
    th = np.array(sorted(b for b in brk if b <= n_half * math.pi + 1e-12))
    th = th[np.concatenate([[True], np.diff(th) > 1e-12])]
    return [(a / we, b / we, int(math.floor(a / math.pi + 1e-9))) for a, b in zip(th, th[1:])]


def periodic_from(marks: list[tuple[float, np.ndarray]], sea: Sea, we: float,
                  stroke: float, tol: float = 1e-6) -> dict:
    """First crest start from which the state (z, z', z_t, on-stop) repeats every encounter
    period within ``tol`` (relative to A0, omega_e A0 and H_t), or not reached."""
    scale = np.array([sea.amplitude, we * sea.amplitude, stroke, 1.0])
    start = None
    for (ta, xa), (_, xb) in zip(marks, marks[1:]):
        if np.max(np.abs(xb - xa) / scale) < tol:
            start = ta if start is None else start
        else:
            start = None
    return {"reached": start is not None, "from_time_s": start, "tolerance": tol,
            "checked_periods": max(len(marks) - 1, 0)}


def _outputs(run: _Run, t: np.ndarray) -> dict[str, np.ndarray]:
    """PAPER_OUTPUTS, the states, ``outlet_open``/``on_stop`` flags and the CLI's common
    ``thrust`` (= F_r) and ``u_out`` (= the effective gate) at the sample times."""
    xs, ps = run.state_at(t), run.params_at(t)
    _, y = run.model.rhs.map(t.size)(xs[:4], ps[0:1], ps[1:2], ps[2:3], ps[3:4], ps[4:8],
                                     ps[8:13], ps[13:14], ps[14:15], ps[15:16], ps[16:17])
    y = np.asarray(y)
    out = {name: y[i] for i, name in enumerate(PAPER_OUTPUTS)}
    out.update({name: xs[i] for i, name in enumerate(STATE_NAMES)})
    out["outlet_open"] = ps[0].copy()
    out["on_stop"] = ps[1].copy()
    out["thrust"] = out["F_r"]  # the paper's propulsion force (Eq. 20), N
    out["u_out"] = ps[0].copy()  # effective outlet gate (schedule and F_w - c_t z_t > 0)
    return out


def energy_audit(run: _Run, res: PaperResult) -> dict[str, float]:
    """Jet power over plate work and the paper's P over the incident power J B
    (docs/model.md §4a, §6).

    Over the counted cycles' crests: ``jet_over_plate`` = jet energy while the plate moves /
    plate work (about A1/A2 = 318 when F_r ~ F_w); ``jet_over_plate_with_stop`` also counts the
    jet the ``keep`` reading implies while the plate rests on the stop (no plate work then).
    """
    cyc = res.cycles
    span = sum(c.t_end_s - c.t_start_s for c in cyc)
    plate = sum(run.quad(c.t_start_s, c.t_end_s, "plate_power") for c in cyc)
    jet_all = sum(run.quad(c.t_start_s, c.t_end_s, "jet_power") for c in cyc)
    jet_mov = sum(run.moving_jet_energy(c.t_start_s, c.t_end_s) for c in cyc)
    out = metrics.paper_energy_audit({"plate_power": plate / span, "jet_power": jet_mov / span},
                                     run.boat, run.sea)
    jb = out["incident_power_beam_W"]
    mean_p = float(np.mean([c.P_W for c in cyc]))
    out.update({
        "plate_work_J": plate, "jet_energy_moving_J": jet_mov, "jet_energy_all_J": jet_all,
        "jet_over_plate_with_stop": jet_all / plate if plate > 0 else float("inf"),
        "mean_P_W": mean_p, "P_over_incident_beam": mean_p / jb,
        "mean_Pc_W": float(np.mean([c.Pc_W for c in cyc])),
        "Pc_over_incident_beam": float(np.mean([c.Pc_W for c in cyc])) / jb,
        "balance_residual_W": (jet_mov - plate) / span,
    })
    return out


def _summary(run: _Run, res: PaperResult, speed0: float, duration: float, t_end: float
             ) -> dict:
    zt = res.outputs["zt"]
    moving = (res.outputs["outlet_open"] > 0.5) & (res.outputs["on_stop"] < 0.5)
    closed = ~moving
    return {
        "model": "paper", "reading": res.reading.as_dict(), "sea_state": run.sea.as_dict(),
        "initial_speed_m_s": speed0, "encounter_frequency_rad_s": run.we,
        "encounter_period_s": 2.0 * math.pi / run.we, "duration_s": duration,
        "simulated_to_s": t_end, "drag_area_m2": res.drag_area,
        "cycles": [asdict(c) for c in res.cycles], "counted_cycles": len(res.cycles),
        "cruise_speed_m_s": res.cruise_speed, "eta": res.eta,
        "energy_audit": energy_audit(run, res),
        "zt_range_m": [float(zt.min()), float(zt.max())],
        "max_plate_speed_when_closed_m_s": float(np.max(np.abs(res.outputs["zt_dot"][closed]),
                                                        initial=0.0)),
        "events": {k: sum(1 for _, e in run.events if e == k)
                   for k in ("outlet_open", "outlet_close", "stop")},
    }
