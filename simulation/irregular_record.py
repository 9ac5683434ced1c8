"""One irregular-sea run of either tank, with the same keywords: the record of a causal law, a
time schedule or the check valves, as the tuner, the CLI and the studies ask for it.

The quasi-steady tank runs on the fixed-step simulator (:func:`simulation.irregular.
simulate_irregular`); the whole tank (water columns) on the event-driven one
(:func:`simulation.irregular_tank.simulate_irregular_tank`), the sea first cut to what the
hull's database resolves (as the fixed-step simulator does). Both summaries carry the mean
speed with surge, its standard error, the volume-balanced speed, the stored volume's change,
the energy audit and the capture width.
"""
from __future__ import annotations

from wave_actuator_ocp.models.hull import DEFAULT_MAX_UNRESOLVED_ENERGY, resolve_irregular
from wave_actuator_ocp.models.parameters import Boat
from wave_actuator_ocp.models.waves import Sea

#: Start-up ramp of the whole tank's record, s (its columns and plate settle within a few
#: wave periods; the statistics start after it).
TANK_RAMP_S = 20.0
#: Its pilot, s (the surge inertia divided by
#: :data:`simulation.irregular_tank.PILOT_GAIN`: some 6 settled surge time constants).
TANK_PILOT_S = 120.0


def simulate_record(boat: Boat, sea: Sea, policy, speed: float = 0.5,
                    duration: float | None = None, ramp_s: float | None = None,
                    pilot_s: float | None = None, dt: float | None = None,
                    max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY,
                    hold_speed: bool = False, sample_dt: float = 0.05):
    """Simulate ``policy`` (a :class:`simulation.laws.Policy`, a
    :class:`simulation.irregular.TimeSchedule`, or None for check valves with the whole tank)
    in ``sea`` from ``speed`` (m/s) for ``duration`` s (default the sea's own).

    ``ramp_s`` (s) defaults to each simulator's own; ``pilot_s`` and ``dt`` (the fixed step)
    are the quasi-steady simulator's, ``dt`` the whole tank's control step (default
    :data:`simulation.irregular_tank.CONTROL_DT`); ``sample_dt`` (s) the whole tank's output
    spacing. Returns the simulator's result (``.summary`` as in the module text).
    """
    dur = float(getattr(sea, "duration_s", 1200.0) if duration is None else duration)
    if not boat.tank.inertial:
        from .irregular import simulate_irregular
        kw = {k: v for k, v in (("ramp_s", ramp_s), ("pilot_s", pilot_s), ("dt", dt))
              if v is not None}
        return simulate_irregular(boat, sea, policy, speed=speed, duration=dur,
                                  hold_speed=hold_speed,
                                  max_unresolved_energy=max_unresolved_energy, **kw)
    from .irregular_tank import CONTROL_DT, simulate_irregular_tank
    met, _ = resolve_irregular(boat.hull, sea, speed, max_unresolved_energy)
    res = simulate_irregular_tank(boat, met, policy, speed=speed, duration=dur,
                                  hold_speed=hold_speed,
                                  ramp_s=TANK_RAMP_S if ramp_s is None else float(ramp_s),
                                  pilot_s=TANK_PILOT_S if pilot_s is None else float(pilot_s),
                                  sample_dt=min(sample_dt, dur),
                                  control_dt=CONTROL_DT if dt is None else float(dt))
    res.summary.setdefault("seed", getattr(sea, "seed", None))
    return res
