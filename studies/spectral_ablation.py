"""What each hull-model effect does in an irregular sea: ``wave-ocp ablate --spectrum ...``.

In a realisation of a spectral sea a causal valve law (default: the check valves with their
default cracking pressures, or a given ``policy.json``) is simulated with surge
(:func:`simulation.irregular.simulate_irregular`) under each hull model, one effect added at a
time: the paper's constants with F_w = m z'' (hull force), the BEM database with that force,
the BEM database with the plate pressure (the command line's default). Every row has the mean
speed with its standard error, the absorbed power and the capture width. The water-column
effects of the regular-wave ablation (:mod:`studies.ablation`) are not in the irregular-sea
simulator (it takes the quasi-steady tank only): the report names them as not run.

Each row is what ``simulate`` gives with its hull model: the BEM rows meet the sea cut to the
frequencies the database resolves at the start speed (:func:`models.hull.resolve_irregular`,
``max_unresolved_energy`` of :class:`SpectralAblationSettings`; ``energy_fraction_cut`` in
their rows), the paper's constants the whole sea. A sea the database does not resolve well
enough is refused before any simulation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from wave_actuator_ocp.models.hull import DEFAULT_HULL, DEFAULT_MAX_UNRESOLVED_ENERGY, \
    hull_for, resolve_irregular
from wave_actuator_ocp.models.parameters import Boat

from .matrix import atomic_write, to_csv

#: (configuration, hydrodynamics, plate force): one hull-model effect added per row.
CONFIGURATIONS = (
    ("paper constants, hull force", "paper", "hull"),
    ("BEM, hull force", "bem", "hull"),
    ("BEM, plate pressure", "bem", "pressure"),
)
COLUMNS = ("configuration", "hydrodynamics", "plate_force", "policy", "status",
           "mean_speed_m_s", "mean_speed_stderr_m_s", "absorbed_power_W", "capture_width_m",
           "capture_width_ratio", "hm0_m", "te_s", "energy_flux_W_per_m",
           "energy_fraction_cut", "left_resolved_range", "wall_time_s", "message")
NOT_IN_IRREGULAR_SEAS = ("nozzle and inlet water columns", "plate mass",
                         "tank-water inertia", "spring neutral position")


@dataclass(frozen=True)
class SpectralAblationSettings:
    """Start-up of each simulation (s; None: the simulator's defaults), the hull
    database (``default``, ``box`` or a ``.nc`` file) of the BEM rows and the fraction of the
    sea's m0 it may meet unresolved at the start speed (cut; more is refused)."""

    ramp_s: float | None = None
    pilot_s: float | None = None
    hull: str = DEFAULT_HULL
    max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY


def run_spectral_ablation(boat: Boat, sea, policy, out_dir: str | Path,
                          settings: SpectralAblationSettings = SpectralAblationSettings()
                          ) -> list[dict]:
    """Simulate ``policy`` (a :class:`simulation.laws.Policy`) in the realisation ``sea``
    under every hull model of :data:`CONFIGURATIONS`; write ``ablation.csv``,
    ``ablation.png`` and ``report.md`` into ``out_dir`` (atomically, each file) and return
    the rows. A simulation that fails is an ``error`` row with its message; a sea the BEM
    database does not resolve well enough is an :class:`InputError` before any work."""
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S, simulate_irregular
    bem = hull_for("bem", "pressure", settings.hull, boat.hull, boat.water)
    resolve_irregular(bem, sea, DEFAULT_SPEED_M_S, settings.max_unresolved_energy)  # or refused
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sim = {k: v for k, v in (("ramp_s", settings.ramp_s), ("pilot_s", settings.pilot_s))
           if v is not None}
    sim["max_unresolved_energy"] = settings.max_unresolved_energy
    rows = []
    for name, hydro, force in CONFIGURATIONS:
        row = {"configuration": name, "hydrodynamics": hydro, "plate_force": force,
               "policy": policy.name}
        try:
            hull = hull_for(hydro, force, settings.hull, boat.hull, boat.water)
            res = simulate_irregular(replace(boat, hull=hull), sea, policy, **sim)
        except Exception as exc:  # noqa: BLE001 - a failed configuration is a row
            rows.append({**row, "status": "error", "message": f"{type(exc).__name__}: {exc}"})
            continue
        s = res.summary
        row.update(status="simulated", message="", wall_time_s=s.get("wall_time_s"),
                   **{k: s[k] for k in ("mean_speed_m_s", "mean_speed_stderr_m_s",
                                        "absorbed_power_W", "capture_width_m",
                                        "capture_width_ratio")},
                   **{k: s["sea_state"][k] for k in ("hm0_m", "te_s", "energy_flux_W_per_m")},
                   energy_fraction_cut=s.get("energy_fraction_cut"),
                   left_resolved_range=s.get("left_resolved_range"))
        rows.append(row)
    atomic_write(out / "ablation.csv", to_csv(rows, COLUMNS))
    _plot(rows, out / "ablation.png")
    atomic_write(out / "report.md", _report(rows, sea, policy))
    return rows


def _plot(rows: list[dict], path: Path) -> None:
    from matplotlib.figure import Figure
    fig = Figure(figsize=(7.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ok = [r for r in rows if r["status"] == "simulated"]
    ax.bar([r["configuration"] for r in ok], [r["mean_speed_m_s"] for r in ok],
           yerr=[r["mean_speed_stderr_m_s"] for r in ok], capsize=4, color="tab:blue")
    ax.set_ylabel("mean speed with surge (m/s)")
    ax.set_title("hull model, one effect at a time (± 1 standard error)")
    ax.tick_params(axis="x", labelsize=8)
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=110, format="png")
    tmp.replace(path)


def _fmt(v, digits: int = 4) -> str:
    if isinstance(v, float):
        return "–" if not math.isfinite(v) else f"{v:.{digits}g}"
    return "–" if v is None else str(v)


def _report(rows: list[dict], sea, policy) -> str:
    st = next((r for r in rows if r["status"] == "simulated"), {})
    lines = ["# Ablation in an irregular sea", "",
             f"Sea: {getattr(sea, 'spectrum', 'spectral')} H_m0 = {_fmt(st.get('hm0_m'))} m, "
             f"T_e = {_fmt(st.get('te_s'))} s, J = {_fmt(st.get('energy_flux_W_per_m'))} W/m, "
             f"seed {getattr(sea, 'seed', '–')}, {_fmt(getattr(sea, 'duration_s', None))} s "
             f"of record. Valve law: `{policy.name}` with parameters "
             f"{dict(zip([p.name for p in _law(policy).parameters], policy.values))}. "
             f"The BEM rows meet the components the database resolves at the start speed "
             f"({_fmt(_cut_pct(rows), 3)} % of the sea's m0 cut, `energy_fraction_cut`); the "
             f"paper's constants the whole sea.",
             "", "![mean speed](ablation.png)", "",
             "| configuration | status | mean speed (m/s) | ± s.e. | absorbed power (W) | "
             "capture width (m) |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['status']} | {_fmt(r.get('mean_speed_m_s'))}"
                     f" | {_fmt(r.get('mean_speed_stderr_m_s'), 2)} | "
                     f"{_fmt(r.get('absorbed_power_W'))} | {_fmt(r.get('capture_width_m'))} |")
    for r in rows:
        if r["status"] != "simulated":
            lines.append(f"\n`{r['configuration']}` did not run: {r['message']}")
    lines += ["", "Not run here: " + ", ".join(NOT_IN_IRREGULAR_SEAS) + " — the irregular-sea "
              "simulator takes the quasi-steady tank only; their ablation is the regular-wave "
              "one (`wave-ocp ablate --case N`).", ""]
    return "\n".join(lines)


def _cut_pct(rows: list[dict]) -> float | None:
    cuts = [r["energy_fraction_cut"] for r in rows if r.get("energy_fraction_cut") is not None]
    return 100.0 * max(cuts) if cuts else None


def _law(policy):
    from wave_actuator_ocp.simulation.laws import law
    return law(policy.name)
