"""What prediction is worth: paper rule, tuned check valves, tuned feedback law and the
non-causal optimum at the energy of paper Case 2, all as the same figure (run: python
benchmarks/compare_noncausal.py [--hull bem|paper] [--quick]).

Sea: JONSWAP with H_m0 = sqrt(2) * 1.25 = 1.768 m and T_e = 1/0.3 = 3.333 s (Case 2's energy
flux), gamma by the IEC rule, seed 7, 1200 s record after the 60 s ramp and 120 s pilot. Every
figure is the mean speed with surge over that record as ``wave-ocp simulate`` reports it
(± 1 s.e.), with the stored volume change over the record. The laws are tuned as
``wave-ocp optimize --policy LAW`` tunes them (two 300 s realisations, seeds 7 and 8, 30
simulations); the non-causal optimum starts from the faster of the two tuned laws
(``wave-ocp optimize --policy-file``, :mod:`ocp.noncausal`). Hulls: ``bem`` = the command
line's default (BEM coefficients, plate pressure), ``paper`` = ``--hydrodynamics paper
--plate-force hull``.
``--quick``: 300 s record, 10 tuning simulations (a smoke run, not the README's figures).
Timings on a shared 2-core machine are noisy.
"""
from __future__ import annotations

import sys
import time
from dataclasses import replace


def boat_for(hull: str):
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.hull import hull_for
    boat = Boat().quasi_steady()  # the irregular-sea simulator's tank
    hydro, plate = ("bem", "pressure") if hull == "bem" else ("paper", "hull")
    return replace(boat, hull=hull_for(hydro, plate, "default", boat.hull, boat.water))


def main(hull: str = "bem", quick: bool = False) -> None:
    from wave_actuator_ocp.models import PAPER_CASES
    from wave_actuator_ocp.models.spectra import SpectralSea
    from wave_actuator_ocp.ocp.noncausal import non_causal_optimum
    from wave_actuator_ocp.simulation.irregular import simulate_irregular
    from wave_actuator_ocp.simulation.laws import Policy
    from wave_actuator_ocp.simulation.tuning import tune_policy
    case = PAPER_CASES[2]
    duration = 300.0 if quick else 1200.0
    evals = 10 if quick else 30
    boat = boat_for(hull)
    sea = SpectralSea.from_energy_period("jonswap", 2**0.5 * case.height_m,
                                         1.0 / case.frequency_hz, seed=7, duration_s=duration)
    fig = sea.figures(boat.water.density)
    print(f"hull {hull}; JONSWAP H_m0 {fig['hm0_m']:.3f} m, T_e {fig['te_s']:.3f} s, "
          f"T_p {fig['tp_s']:.3f} s, gamma {fig['gamma']:.2f}, seed 7, {duration:g} s record, "
          f"J = {fig['energy_flux_W_per_m']:.0f} W/m")
    rows = []

    def row(name, s, extra=""):
        rows.append((name, s["mean_speed_m_s"], s["mean_speed_stderr_m_s"],
                     s["stored_volume_change_m3"], extra))
        print(f"  {name:<34} {s['mean_speed_m_s']:.4f} +- {s['mean_speed_stderr_m_s']:.4f} m/s"
              f"  stored volume change {s['stored_volume_change_m3']:+.3f} m^3  {extra}",
              flush=True)

    row("paper rule", simulate_irregular(boat, sea, Policy.make("paper-rule")).summary)
    tuned = {}
    for name in ("check-valve", "pressure-lead"):
        t0 = time.perf_counter()
        tr = tune_policy(boat, sea, name, count=2, duration_s=300.0, max_evals=evals)
        tuned[name] = tr.policy
        prm = ", ".join(f"{k} {v:g}" for k, v in tr.policy.as_dict()["parameters"].items())
        row(f"{name}, tuned", simulate_irregular(boat, sea, tr.policy).summary,
            f"({prm}; {tr.evaluations} simulations, {time.perf_counter() - t0:.0f} s)")
    best = max(("check-valve", "pressure-lead"),
               key=lambda n: [r[1] for r in rows if r[0].startswith(n)][0])
    nc = non_causal_optimum(boat, sea, tuned[best])
    d = nc.as_dict()
    row(f"non-causal optimum (from {best})", nc.result.summary,
        f"({nc.status}; {d['windows']} windows of {d['window_s']:.1f} + {d['overlap_s']:.1f} s,"
        f" {d['windows_improved']} improved, {d['solves']} NLP solves, IPOPT iterations "
        f"{min(d['ipopt_iterations'])}-{max(d['ipopt_iterations'])}, solve {nc.solve_time_s:.0f}"
        f" s, build {nc.build_time_s:.0f} s, {nc.wall_time_s:.0f} s in all)")
    from wave_actuator_ocp.simulation.irregular import mean_and_stderr
    r, c = nc.result, nc.causal
    rec = r.t >= r.summary["record_start_s"] - 1e-9
    diff, se, _ = mean_and_stderr(r.outputs["speed"][rec] - c.outputs["speed"][rec])
    print(f"  paired (same waves, sample by sample) non-causal minus {best}: {diff:+.5f} +- "
          f"{se:.5f} m/s")
    base = max(rows[1][1], rows[2][1])
    print("  gain of the non-causal optimum over the faster tuned law: "
          f"{rows[-1][1] - base:+.4f} m/s ({100 * (rows[-1][1] / base - 1):+.2f} %)")


if __name__ == "__main__":
    hull = sys.argv[sys.argv.index("--hull") + 1] if "--hull" in sys.argv else "bem"
    main(hull, "--quick" in sys.argv)
