"""The readings of the paper's model that its text leaves open (docs/model.md §4a), as options."""
from __future__ import annotations

from dataclasses import asdict, dataclass

from wave_actuator_ocp.models.errors import InputError, require_positive

OPTIONS = {
    "force": ("relative", "hydro", "crest_mean"),
    "outlet": ("crest_and_force", "force"),
    "closed_plate": ("hold", "refill"),
    "stop": ("keep", "zero", "none"),
    "cycles": ("last_n", "all"),
    "normalise": ("sample_time", "crest_duration"),
    "mean_window": ("crest", "encounter_period", "wave_period"),
    "hull_start": ("steady", "rest"),
    "forcing": ("initial", "cruise"),
}


@dataclass(frozen=True)
class PaperReading:
    """One reading of the paper's model; the defaults are the best reading (docs/model.md §4a).

    * ``force``: the F_w driving the plate. ``relative`` = m (zeta'' - z''), the integrand of
      Eq. 27, instantaneous; ``hydro`` = Eq. 12, a(zeta''-z'') + b(zeta'-z') + c(zeta-z) (= m z'');
      ``crest_mean`` = Eq. 27 literally: the mean of m (zeta'' - z'') over each crest, constant.
    * ``outlet``: ``crest_and_force`` = open while zeta > 0 and F_w - c_t z_t > 0;
      ``force`` = open whenever F_w - c_t z_t > 0 (a check valve, trough included).
    * ``closed_plate``: ``hold`` = z_t' = 0 while closed (z_t accumulates over the crests);
      ``refill`` = the springs refill the tank each trough (z_t reset to 0 at crest end).
    * ``stop``: z_t limited to [0, H_t] with F_r kept (= F_w - c_t z_t) on the stop (``keep``)
      or zero there (``zero``); ``none`` = no stroke limit.
    * ``cycles``: ``last_n`` = the last N crests starting before the duration (N = 15/11/6/8 for
      Cases 1-4, or ``counted_cycles``); ``all`` = every crest starting before it.
    * ``normalise``: t in Eqs. 30-31; ``sample_time`` = t_s (0.02 s, the integrals read as sums
      over 50 Hz samples); ``crest_duration`` = t_B - t_A (a true mean power).
    * ``mean_window``: Eq. 29's window from the crest start: ``crest`` (t_B - t_A),
      ``encounter_period`` (2 pi / omega_e), ``wave_period`` (1 / f, Eq. 29's "period of
      regular waves").
    * ``hull_start``: ``steady`` = the hull on its harmonic steady state (docs/model.md §3) at
      t = 0; ``rest`` = z = z' = 0 at t = 0.
    * ``forcing``: omega_e at the ``initial`` speed, or at the predicted ``cruise`` speed
      (fixed point, see :mod:`simulation.paper_calibration`).
    """

    force: str = "relative"
    outlet: str = "crest_and_force"
    closed_plate: str = "hold"
    stop: str = "keep"
    cycles: str = "last_n"
    normalise: str = "sample_time"
    mean_window: str = "crest"
    hull_start: str = "steady"
    forcing: str = "initial"
    sample_time: float = 0.02  #: t_s of Eqs. 30-31 under ``normalise = sample_time``, s

    def __post_init__(self) -> None:
        for name, allowed in OPTIONS.items():
            if getattr(self, name) not in allowed:
                raise InputError(f"reading.{name}", f"one of {', '.join(allowed)}",
                                 getattr(self, name))
        require_positive("reading.sample_time", self.sample_time)

    def as_dict(self) -> dict:
        """Plain dict of the options."""
        return asdict(self)

    def differences(self) -> dict[str, str]:
        """The options that differ from the best reading, name -> value."""
        base = PaperReading()
        return {k: getattr(self, k) for k in OPTIONS if getattr(self, k) != getattr(base, k)}


def alternatives() -> list[tuple[str, PaperReading]]:
    """Every single-option departure from the best reading, as (label, reading)."""
    out: list[tuple[str, PaperReading]] = []
    base = PaperReading()
    for name, allowed in OPTIONS.items():
        for value in allowed:
            if value != getattr(base, name):
                out.append((f"{name}={value}", PaperReading(**{name: value})))
    return out
