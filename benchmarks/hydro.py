"""Benchmark of the hydrodynamics: `python benchmarks/hydro.py`.

Database load and interpolant build, a numeric RAO evaluation, the model build and the
optimum of every paper case under the paper's and the BEM hydrodynamics (wall time of
`optimize`, IPOPT time and iterations, cruise speed). With Capytaine installed, also the
time of a 320-panel box database (40 frequencies x 16 headings, no convergence run).
"""
from __future__ import annotations

import time
from dataclasses import replace

from wave_actuator_ocp.models import PAPER_CASES
from wave_actuator_ocp.models.dynamics import consistent_model
from wave_actuator_ocp.models.hull import heave_transfer, hull_for
from wave_actuator_ocp.models.hydro_database import _load, interpolants, load_database
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.optimize import optimize


def main() -> None:
    _load.cache_clear()
    t0 = time.perf_counter()
    db = load_database("default")
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    interpolants(db)
    t_interp = time.perf_counter() - t0
    hull = hull_for("bem", "pressure")
    t0 = time.perf_counter()
    for _ in range(1000):
        heave_transfer(hull, 2.0, 1.9, -1.0)
    t_rao = (time.perf_counter() - t0) / 1000
    print(f"database load {1e3 * t_load:.1f} ms, interpolants {1e3 * t_interp:.1f} ms, "
          f"RAO evaluation {1e6 * t_rao:.0f} us")
    for hyd, pf in (("paper", "hull"), ("bem", "pressure")):
        boat = replace(PAPER_CASES[2].paper_boat, hull=hull_for(hyd, pf))
        t0 = time.perf_counter()
        consistent_model(boat)
        print(f"{hyd:5s} model build {time.perf_counter() - t0:.2f} s")
    for n in (1, 2, 3, 4):
        for hyd, pf in (("paper", "hull"), ("bem", "pressure")):
            case = PAPER_CASES[n]
            boat = replace(case.paper_boat, hull=hull_for(hyd, pf))
            t0 = time.perf_counter()
            r = optimize(boat, case.sea, OcpConfig())
            print(f"case {n} {hyd:5s}: U* = {r.cruise_speed_m_s:.4f} m/s ({r.status}), "
                  f"optimize {time.perf_counter() - t0:.1f} s, IPOPT {r.solve_time_s:.2f} s, "
                  f"{r.iterations} iterations")
    try:
        import capytaine  # noqa: F401
    except ImportError:
        print("capytaine not installed: no BEM timing")
        return
    from wave_actuator_ocp.models.bem_solver import compute_database
    from wave_actuator_ocp.models.hull_shapes import hull_shape
    t0 = time.perf_counter()
    ds = compute_database(hull_shape("box"), convergence=False)
    print(f"box database: {ds.attrs['panel_count']} panels, {ds.sizes['omega']} x "
          f"{ds.sizes['wave_direction']} in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
