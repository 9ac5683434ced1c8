"""Wall time of a 30 s simulation of paper Case 2 in each variant (run: python benchmarks/simulate.py).

Prints the best of several repetitions after one warm-up run (which compiles the model's C
right-hand side once per machine and fills caches). Aim: <= 0.2 s each on 2 cores.
"""
from __future__ import annotations

import time

from wave_actuator_ocp.models import PAPER_CASES


def _best(fn, repeat: int = 5) -> float:
    fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    case = PAPER_CASES[2]
    boat, sea, u0 = case.paper_boat, case.sea, case.initial_speed
    from wave_actuator_ocp.simulation.consistent import periodic_steady_state, simulate
    t = _best(lambda: simulate(boat, sea, speed=u0, duration=30.0))
    print(f"consistent, surge, 30 s of Case 2:        {t * 1e3:8.1f} ms")
    t = _best(lambda: simulate(boat, sea, speed=u0, hold_speed=True, duration=30.0))
    print(f"consistent, held speed, 30 s of Case 2:   {t * 1e3:8.1f} ms")
    t = _best(lambda: periodic_steady_state(boat, sea, 0.6))
    print(f"consistent, periodic steady state:        {t * 1e3:8.1f} ms")
    try:
        from wave_actuator_ocp.simulation.paper import simulate_paper_cli
    except ImportError:
        print("paper variant: not available")
        return
    t = _best(lambda: simulate_paper_cli(boat, sea, u0, 30.0))
    print(f"paper, 30 s of Case 2:                    {t * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
