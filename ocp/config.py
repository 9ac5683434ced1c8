"""Configuration of the periodic optimal control problem, validated in one place.

:class:`OcpConfig` checks every field on construction (the Python API, the CLI and the study
files all build one); a study renames the fields of an error to its TOML keys
(:mod:`studies.study`).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from numbers import Integral
from typing import Any, Mapping

from wave_actuator_ocp.models import VARIANTS
from wave_actuator_ocp.models.errors import (InputError, check_bool, check_choice, check_int,
                                             check_number, check_pair)
from wave_actuator_ocp.models.paper_cases import PAPER_INITIAL_SPEED_M_S

from .collocation import SCHEMES
from .objectives import OBJECTIVE_NAMES
from .solver_options import IpoptOptions, check_solver_options

OBJECTIVES = OBJECTIVE_NAMES  #: names of the objectives (:mod:`ocp.objectives`)
MAX_SPEED_M_S = 30.0  #: largest fixed speed and speed bound accepted, m/s
MAX_C_T = 1e9  #: largest c_t bound accepted, N/m (the tank.stiffness range)
MAX_NOZZLE_RADIUS_M = 1.0  #: largest nozzle radius bound accepted, m
#: Starts of the whole-tank OCP (:mod:`ocp.starts`): ``auto`` the check-valve seed's polish,
#: and the relaxed collocation too when that fails or ends below the seed; ``seed`` and
#: ``relaxed`` one start only; ``all`` both, the best kept.
STARTS = ("auto", "seed", "relaxed", "all")


@dataclass(frozen=True)
class OcpConfig:
    """What to optimise and how to transcribe it.

    ``speed`` is the fixed speed (m/s) of the ``thrust`` and ``power`` objectives and the
    speed the ``paper`` variant meets the wave at; None means 4 kn (2.058 m/s, the initial
    speed of paper cases 1-3; the CLI passes the case's own initial speed).
    ``solver_options`` are IPOPT options that win over the package's and over ``max_iter``
    and ``tol`` at every solve (:mod:`ocp.solver_options`).

    Examples
    --------
    >>> cfg = OcpConfig(objective="thrust", speed=2.0, intervals=60)
    >>> cfg.fixed_speed_m_s, cfg.with_(intervals=80).intervals
    (2.0, 80)
    >>> OcpConfig(intervals=7)
    Traceback (most recent call last):
    ...
    wave_actuator_ocp.models.errors.InputError: intervals: must be an even integer in [4, 2000] (got 7)
    """

    variant: str = "consistent"
    objective: str = "speed"
    intervals: int = 100  #: control / collocation intervals per period
    degree: int = 3  #: collocation polynomial degree
    scheme: str = "radau"
    optimize_nozzle: bool = False
    c_t_bounds: tuple[float, float] = (0.0, 5.0e7)  #: N/m (wide enough to tune the columns)
    nozzle_bounds: tuple[float, float] = (0.05, 0.5)  #: nozzle radius, m
    speed: float | None = None  #: m/s
    speed_bounds: tuple[float, float] = (0.0, 6.0)  #: m/s (objective ``speed``)
    eps: float = 1e-3  #: smoothing width of max(w, 0) and |w|, m/s
    max_iter: int = 1000  #: per solve (Case 2, every water-column effect: ~520 relaxed)
    tol: float = 1e-8
    bangbang: bool = True  #: convert the relaxed optimum to a polished bang-bang timing
    u_reg: float = 1e-5  #: weight of the opening penalty (picks closed valves where idle), -
    print_level: int = 0
    #: which starts the whole-tank OCP solves from (:data:`STARTS`; the quasi-steady tank
    #: has one start, the relaxed collocation)
    starts: str = "auto"
    #: IPOPT options over the defaults of every solve (:mod:`ocp.solver_options`), e.g.
    #: ``{"max_iter": 50, "mu_strategy": "monotone"}``; stored as ``ipopt.NAME``
    solver_options: Mapping[str, Any] = IpoptOptions()

    def __post_init__(self) -> None:
        check_choice("model", self.variant, VARIANTS)
        check_choice("objective", self.objective, OBJECTIVES)
        check_choice("scheme", self.scheme, SCHEMES)
        check_choice("starts", self.starts, STARTS)
        if isinstance(self.intervals, bool) or not isinstance(self.intervals, Integral) \
                or not 4 <= self.intervals <= 2000 or self.intervals % 2:
            raise InputError("intervals", "an even integer in [4, 2000]", self.intervals)
        object.__setattr__(self, "intervals", int(self.intervals))  # numpy integers too
        object.__setattr__(self, "degree", check_int("degree", self.degree, 1, 9))
        object.__setattr__(self, "optimize_nozzle",
                           check_bool("optimize_nozzle", self.optimize_nozzle))
        check_pair("c_t_bounds", self.c_t_bounds, 0.0, MAX_C_T)
        check_pair("nozzle_bounds", self.nozzle_bounds, 0.0, MAX_NOZZLE_RADIUS_M, True)
        if self.speed is not None:
            check_number("speed", self.speed, 0.0, MAX_SPEED_M_S)
            if type(self.speed) not in (int, float):  # a numpy number: a plain float
                object.__setattr__(self, "speed", float(self.speed))
        check_pair("speed_bounds", self.speed_bounds, 0.0, MAX_SPEED_M_S)
        check_number("eps", self.eps, 0.0, 1.0, True)
        check_number("tol", self.tol, 0.0, 1.0, True)
        check_number("u_reg", self.u_reg, 0.0, 1e3)
        object.__setattr__(self, "bangbang", check_bool("bangbang", self.bangbang))
        object.__setattr__(self, "solver_options", check_solver_options(self.solver_options))
        object.__setattr__(self, "print_level", check_int("print_level", self.print_level,
                                                          0, 12))
        for name in ("eps", "tol", "u_reg"):
            if type(getattr(self, name)) not in (int, float):
                object.__setattr__(self, name, float(getattr(self, name)))
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, Integral) \
                or self.max_iter < 0:
            raise InputError("max_iter", "an integer >= 0", self.max_iter)
        object.__setattr__(self, "max_iter", int(self.max_iter))
        for name in ("c_t_bounds", "nozzle_bounds", "speed_bounds"):
            object.__setattr__(self, name, tuple(float(x) for x in getattr(self, name)))

    @property
    def fixed_speed_m_s(self) -> float:
        """The fixed speed of the thrust/power objectives and the paper variant, m/s
        (``speed``, or 4 kn when it is None)."""
        return PAPER_INITIAL_SPEED_M_S if self.speed is None else self.speed

    def with_(self, **changes) -> "OcpConfig":
        """A copy with some fields replaced (and validated)."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        """Plain dict (for JSON)."""
        return {**asdict(self), "solver_options": dict(self.solver_options)}


def free_c_t_bounds(fixed: float) -> tuple[float, float]:
    """c_t bounds (N/m) over which a fixed spring ``fixed`` (N/m) is reached by continuation:
    the default bounds, widened to include it."""
    lo, hi = OcpConfig().c_t_bounds
    return min(lo, fixed), max(hi, fixed)
