"""The outcome of one optimisation and the timing tables derived from its schedule."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wave_actuator_ocp.jsonio import plain
from wave_actuator_ocp.models import Boat, InputError, Sea
from wave_actuator_ocp.simulation.valves import PhaseSchedule, open_arcs, timing_dicts  # noqa: F401 (re-exported)

from .config import OcpConfig
from .objectives import get_objective
from .transcription import PeriodicNlp, Solution


@dataclass
class OcpWarmStart:
    """The solves one optimisation leaves behind (:attr:`OptimizationResult.warm`): the
    relaxed NLP and its optimum (a warm start for a neighbouring re-solve on the same NLP),
    the final polish NLP and solve, and every solve made (for the accounts of a caller that
    runs it as a sub-problem).

    Not the sweep's file-form warm start (:class:`studies.warm.WarmStart`), which carries
    only the relaxed solution between processes.
    """

    relaxed_nlp: PeriodicNlp | None = None
    relaxed: Solution | None = None  #: the relaxed optimum (x and multipliers)
    polish_nlp: PeriodicNlp | None = None  #: None when no polish was run
    polish: Solution | None = None  #: the last polish solve
    all_sols: list[Solution] = field(default_factory=list)  #: every solve, discarded included

    def relaxed_for(self, nlp: PeriodicNlp) -> Solution | None:
        """The relaxed optimum if it was solved on this very ``nlp``, else None."""
        return self.relaxed if self.relaxed_nlp is nlp else None


@dataclass
class OptimizationResult:
    """Outcome of one optimisation (SI units). ``success`` is False unless every IPOPT solve
    that produced the optimum converged; ``schedule`` is then the polished bang-bang timing.

    Examples
    --------
    >>> import numpy as np
    >>> import wave_actuator_ocp as wao
    >>> case = wao.paper_case(2)  # the paper's published model: the quasi-steady tank
    >>> res = wao.optimize(case, case.paper_boat, intervals=20)
    >>> res  # doctest: +ELLIPSIS
    OptimizationResult(consistent, speed U = 0.67... m/s where T = R(U) (maximised), ...)
    >>> res.objective_summary()  # doctest: +ELLIPSIS
    'speed U = 0.67... m/s where T = R(U) (maximised)'
    >>> zt = res.sample("zt", phase_deg=np.linspace(0.0, 360.0, 7))
    >>> bool(np.all((zt >= 0.0) & (zt <= res.boat.tank.stroke)))
    True
    """

    status: str
    success: bool
    variant: str
    objective: str
    cruise_speed_m_s: float  #: m/s (the fixed speed for the thrust/power objectives)
    c_t: float  #: N/m
    nozzle_radius_m: float  #: m
    mean_thrust_N: float
    resistance_N: float
    absorbed_power_W: float
    iterations: int
    solve_time_s: float
    max_constraint_violation: float
    relaxed_objective: float
    bangbang_objective: float
    baseline_speed_m_s: float  #: cruise speed of the paper rule, same variant, m/s
    baseline_objective: float
    period_s: float
    schedule: PhaseSchedule | None
    timing: list[dict]
    metrics: dict
    sea: Sea
    boat: Boat  #: the boat with the optimised c_t and nozzle
    config: OcpConfig
    solver: dict = field(default_factory=dict)
    trajectory: dict = field(default_factory=dict)  #: over one period, sorted by time
    baseline_trajectory: dict = field(default_factory=dict)
    build_time_s: float = 0.0
    initial_speed: float | None = None  #: start of verify's surge run (the case's), m/s
    #: solutions for a warm re-solve
    warm: OcpWarmStart = field(default_factory=OcpWarmStart, repr=False)

    @property
    def outcome(self) -> str:
        """``optimal``, ``unreachable``/``unstable`` (a periodic optimum that is not a cruise
        speed, :mod:`ocp.reach`) or IPOPT's status when it did not converge."""
        from .reach import outcome_status
        return outcome_status(self)

    def objective_summary(self) -> str:
        """What was maximised and its value, in words, e.g. ``net thrust T - R(U) at the
        fixed U = 1.5 m/s: -52.5 N (maximised; mean thrust 4.27 N, R(U) 56.8 N)``.

        The value is the bang-bang optimum's (``bangbang_objective``) with its sign: the
        ``thrust`` objective is the *net* thrust, negative when the mean thrust stays below
        the resistance at the fixed speed.
        """
        obj = get_objective(self.objective)
        if self.variant == "paper":
            at = f"at the forcing speed {_forcing_speed(self):.4g} m/s"
        else:
            at = f"at the fixed U = {self.cruise_speed_m_s:.4g} m/s" if obj.fixed_speed else ""
        return obj.describe(self.variant, self.bangbang_objective, at, self.mean_thrust_N,
                            self.resistance_N)

    def __repr__(self) -> str:
        reach = self.metrics.get("reach") if isinstance(self.metrics, dict) else None
        cruise = "" if not reach else (
            ", a cruise speed" if reach.get("reachable") else
            f", {reach.get('status')}: reached {reach.get('reached_speed_m_s', float('nan')):.4g}"
            " m/s")
        return (f"OptimizationResult({self.variant}, {self.objective_summary()}{cruise}, "
                f"c_t = {self.c_t:.6g} N/m, nozzle {self.nozzle_radius_m:.4g} m, "
                f"status {self.status}, {self.iterations} iterations)")

    def write(self, out_dir: str | Path, plot: bool = True) -> list[Path]:
        """Write the result files into ``out_dir`` and return their paths.

        A converged result writes ``schedule.csv`` and ``schedule.json`` (the schedule pair,
        see docs/model.md), ``solution.csv`` and, with ``plot``, ``solution.png``; a failed one
        writes only ``failed.json`` (never a schedule).
        """
        from .report import write_result_files
        return write_result_files(self, Path(out_dir), plot=plot)

    def quantities(self) -> tuple[str, ...]:
        """Names :meth:`sample` accepts (states, openings, outputs)."""
        return tuple(k for k in self.trajectory if k not in ("time_s", "phase_deg"))

    def sample(self, name: str, phase_deg=None, time_s=None) -> np.ndarray:
        """One quantity of the optimum over the period, as a numpy array.

        Parameters
        ----------
        name : str
            A state (``z``, ``z_dot``, ``zt``), an opening (``u_out``, ``u_in``; ``gate`` in
            the paper variant) or an output (``p``, ``Q_out``, ``thrust``, ``plate_power``,
            ...; :meth:`quantities` lists them). ``time_s`` and ``phase_deg`` give the grid.
        phase_deg, time_s : array_like, optional
            Where to sample: wave phase (deg) or time from theta = 0 (s), periodic. Neither:
            the values at the collocation points (sorted by time).

        Returns
        -------
        numpy.ndarray
            Openings come from the exported schedule (exact steps), everything else is
            interpolated linearly, periodically, between collocation points.
        """
        traj = self.trajectory
        if name not in traj:
            raise InputError("name", "one of " + ", ".join(traj), name)
        if phase_deg is None and time_s is None:
            return np.asarray(traj[name], dtype=float).copy()
        if phase_deg is not None and time_s is not None:
            raise InputError("phase_deg", "given alone, without time_s")
        ph = np.asarray(phase_deg, dtype=float) if phase_deg is not None else \
            360.0 * np.asarray(time_s, dtype=float) / self.period_s
        if name == "phase_deg":
            return np.mod(ph, 360.0)
        if name == "time_s":
            return np.mod(ph, 360.0) / 360.0 * self.period_s
        if name in ("u_out", "u_in", "gate") and self.schedule is not None:
            uo, ui = self.schedule.sample(phase_deg=ph)
            return ui if name == "u_in" else uo
        return np.interp(np.mod(ph, 360.0), traj["phase_deg"], traj[name], period=360.0)

    def to_json_dict(self) -> dict:
        """JSON-ready summary of plain Python types (no arrays)."""
        t = self.boat.tank
        return plain({
            "model": self.variant, "objective": self.objective, "status": self.status,
            "success": self.success, "sea_state": self.sea.as_dict(),
            "cruise_speed_m_s": self.cruise_speed_m_s, "period_s": self.period_s,
            "c_t": self.c_t, "nozzle_radius_m": self.nozzle_radius_m,
            "mean_thrust_N": self.mean_thrust_N, "resistance_N": self.resistance_N,
            "absorbed_power_W": self.absorbed_power_W,
            "relaxed_objective": self.relaxed_objective,
            "bangbang_objective": self.bangbang_objective,
            "objective_units": get_objective(self.objective).units,
            "baseline_speed_m_s": self.baseline_speed_m_s,
            "baseline_objective": self.baseline_objective,
            "timing": self.timing, "metrics": self.metrics, "solver": self.solver,
            "tank": {"b_t": t.damping, "c_t": t.stiffness, "nozzle_radius_m": t.nozzle_radius},
            "config": self.config.as_dict(), "build_time_s": self.build_time_s,
            "initial_speed_m_s": self.initial_speed,
        })


def _forcing_speed(result: OptimizationResult) -> float:
    """The speed (m/s) at which the paper variant meets the wave."""
    m = result.metrics if isinstance(result.metrics, dict) else {}
    return float(m.get("forcing_speed_m_s", result.config.fixed_speed_m_s))


def solver_summary(sols: list[Solution], discarded: list[Solution] = ()) -> dict:
    """Status of the last solve; iterations and IPOPT time of every solve, including warm
    polish attempts that were given up for a cold solve (``discarded`` stages)."""
    last = sols[-1]
    every = list(sols) + list(discarded)
    stages = [{"status": s.status, "iterations": s.iterations,
               "solve_time_s": s.solve_time_s} for s in sols]
    stages += [{"status": s.status, "iterations": s.iterations, "solve_time_s": s.solve_time_s,
                "discarded": True} for s in discarded]
    return {"status": last.status, "iterations": int(sum(s.iterations for s in every)),
            "solve_time_s": float(sum(s.solve_time_s for s in every)),
            "max_constraint_violation": float(max(s.max_constraint_violation for s in sols)),
            "stages": stages}
