"""Configuration of the periodic optimal control problem (spec section 5)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace

from wave_actuator_ocp.models.errors import InputError

OBJECTIVES = ("speed", "thrust", "power")
SCHEMES = ("radau", "legendre")


@dataclass(frozen=True)
class OcpConfig:
    """What to optimise and how to transcribe it.

    ``speed`` is the fixed speed (m/s) of the ``thrust`` and ``power`` objectives and the
    speed the ``paper`` variant meets the wave at; None means 2.058 m/s (4 kn, the initial
    speed of paper cases 1-3; the CLI passes the case's own initial speed).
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
    max_iter: int = 500
    tol: float = 1e-8
    bangbang: bool = True  #: convert the relaxed optimum to a polished bang-bang timing
    u_reg: float = 1e-5  #: weight of the opening penalty (picks closed valves where idle), -
    print_level: int = 0

    def __post_init__(self) -> None:
        if self.variant not in ("consistent", "paper"):
            raise InputError("model", "one of paper, consistent", self.variant)
        if self.objective not in OBJECTIVES:
            raise InputError("objective", f"one of {', '.join(OBJECTIVES)}", self.objective)
        if self.scheme not in SCHEMES:
            raise InputError("scheme", f"one of {', '.join(SCHEMES)}", self.scheme)
        if not isinstance(self.intervals, int) or not 4 <= self.intervals <= 2000 \
                or self.intervals % 2:
            raise InputError("intervals", "an even integer in [4, 2000]", self.intervals)
        if not isinstance(self.degree, int) or not 1 <= self.degree <= 9:
            raise InputError("degree", "an integer in [1, 9]", self.degree)
        for name in ("c_t_bounds", "nozzle_bounds", "speed_bounds"):
            lo, hi = getattr(self, name)
            if not (lo == lo and hi == hi and 0.0 <= lo <= hi):  # NaN-safe
                raise InputError(name, "0 <= lower <= upper", (lo, hi))
        if self.nozzle_bounds[0] <= 0.0:
            raise InputError("nozzle_bounds", "a lower bound > 0", self.nozzle_bounds)
        if self.speed is not None and not (self.speed == self.speed and self.speed >= 0.0):
            raise InputError("speed", ">= 0 m/s", self.speed)
        if not self.eps > 0.0:
            raise InputError("eps", "> 0", self.eps)
        if not isinstance(self.max_iter, int) or self.max_iter < 0:
            raise InputError("max_iter", "an integer >= 0", self.max_iter)

    def with_(self, **changes) -> "OcpConfig":
        """A copy with some fields replaced."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        """Plain dict (for JSON)."""
        return asdict(self)
