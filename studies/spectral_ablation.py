"""What each hull-model and tank effect does in an irregular sea: ``wave-ocp ablate
--spectrum ...``.

In one realisation of a spectral sea a causal valve law (default: the check valves with their
default cracking pressures, or a given ``policy.json``) is simulated with surge
(:func:`simulation.irregular_record.simulate_record`), one effect added per row:

* the hull models (:data:`CONFIGURATIONS`), with the quasi-steady tank on the fixed-step
  simulator: the paper's constants with F_w = m z'' (hull force), the BEM database with that
  force, the BEM database with the plate pressure (the command line's default);
* then, over the BEM database with the plate pressure, the whole tank's effects
  (:data:`TANK_CONFIGURATIONS`, the regular ablation's switches of :mod:`studies.ablation`,
  :func:`studies.ablation.configured_boat`) on the event-driven simulator: the nozzle and
  inlet water columns (the spring centred mid-stroke), the plate mass, the tank water riding
  with the hull -- the last row is the default boat's whole tank.

Every row runs the same law with the same spring c_t (the boat's, or the policy file's) in
the same realisation and has the mean speed with its standard error, the absorbed power and
the capture width. The regular ablation's other rows (the tank water with quasi-steady flows,
which neither irregular-sea simulator takes; closure at rest; the bare hull) are not run:
the report says so.

Each row is what ``simulate`` gives with its hull model and tank (``--tank quasi-steady`` for
the hull-model rows; ``--plate-mass 0 --tank-water-inertia off``, ``--tank-water-inertia off``
and the default for the tank rows): the BEM rows meet the sea cut to the frequencies the
database resolves at the start speed (:func:`models.hull.resolve_irregular`,
``max_unresolved_energy`` of :class:`SpectralAblationSettings`; ``energy_fraction_cut`` in
their rows), the paper's constants the whole sea. A sea the database does not resolve well
enough is refused before any simulation. A ramp or pilot not given is each simulator's own
(:func:`simulation.irregular_record.simulate_record`; the rows' ``ramp_s``, ``pilot_s``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from wave_actuator_ocp.models.hull import DEFAULT_HULL, DEFAULT_MAX_UNRESOLVED_ENERGY, \
    hull_for, resolve_irregular
from wave_actuator_ocp.models.parameters import Boat

from .ablation import CONFIGURATIONS as REGULAR_CONFIGURATIONS
from .ablation import configured_boat
from .matrix import atomic_write, to_csv

#: (configuration, hydrodynamics, plate force): one hull-model effect added per row, the
#: quasi-steady tank.
CONFIGURATIONS = (
    ("paper constants, hull force", "paper", "hull"),
    ("BEM, hull force", "bem", "hull"),
    ("BEM, plate pressure", "bem", "pressure"),
)
#: (configuration, the regular ablation's row whose tank changes it takes): one whole-tank
#: effect added per row over "BEM, plate pressure" (:func:`studies.ablation.configured_boat`).
TANK_CONFIGURATIONS = (
    ("+ water columns", "columns"),
    ("+ plate mass", "columns + plate"),
    ("+ tank water (whole tank)", "all"),
)
#: The ``tank`` column of the hull-model rows.
QUASI_STEADY_TANK = "quasi-steady"
COLUMNS = ("configuration", "hydrodynamics", "plate_force", "tank", "policy", "c_t_N_m",
           "status", "mean_speed_m_s", "mean_speed_stderr_m_s", "absorbed_power_W",
           "capture_width_m", "capture_width_ratio", "hm0_m", "te_s", "energy_flux_W_per_m",
           "energy_fraction_cut", "left_resolved_range", "ramp_s", "pilot_s", "wall_time_s",
           "message")
#: The regular ablation's rows not run in an irregular sea (the report names them).
NOT_IN_IRREGULAR_SEAS = ("tank water with quasi-steady flows (neither irregular-sea "
                         "simulator takes it)", "closure at rest", "the bare hull")


@dataclass(frozen=True)
class SpectralAblationSettings:
    """Start-up of each simulation (s; None: the simulator's defaults), the hull
    database (``default``, ``box`` or a ``.nc`` file) of the BEM rows and the fraction of the
    sea's m0 it may meet unresolved at the start speed (cut; more is refused)."""

    ramp_s: float | None = None
    pilot_s: float | None = None
    hull: str = DEFAULT_HULL
    max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY


def ablation_boats(boat: Boat, settings: SpectralAblationSettings = SpectralAblationSettings()
                   ) -> list[tuple[dict, Boat]]:
    """(row start, boat) of every row: the hull models of :data:`CONFIGURATIONS` on
    ``boat.quasi_steady()``, then the tank effects of :data:`TANK_CONFIGURATIONS` on ``boat``
    with the BEM database ``settings.hull`` and the plate pressure (``boat``'s spring, damper
    and geometry in every row)."""
    changes = dict(REGULAR_CONFIGURATIONS)
    out = []
    for name, hydro, force in CONFIGURATIONS:
        hull = hull_for(hydro, force, settings.hull, boat.hull, boat.water)
        out.append(({"configuration": name, "hydrodynamics": hydro, "plate_force": force,
                     "tank": QUASI_STEADY_TANK}, replace(boat.quasi_steady(), hull=hull)))
    bem = replace(boat, hull=hull_for("bem", "pressure", settings.hull, boat.hull, boat.water))
    for name, regular in TANK_CONFIGURATIONS:
        out.append(({"configuration": name, "hydrodynamics": "bem", "plate_force": "pressure",
                     "tank": regular}, configured_boat(bem, changes[regular])))
    return out


def run_spectral_ablation(boat: Boat, sea, policy, out_dir: str | Path,
                          settings: SpectralAblationSettings = SpectralAblationSettings()
                          ) -> list[dict]:
    """Simulate ``policy`` (a :class:`simulation.laws.Policy`) in the realisation ``sea``
    under every hull model of :data:`CONFIGURATIONS` (the quasi-steady tank) and every tank
    effect of :data:`TANK_CONFIGURATIONS` (:func:`ablation_boats`; ``boat`` gives the spring,
    damper and geometry, the default boat's whole tank being the last row); write
    ``ablation.csv``, ``ablation.png`` and ``report.md`` into ``out_dir`` (atomically, each
    file) and return the rows. A simulation that fails is an ``error`` row with its message;
    a sea the BEM database does not resolve well enough is an :class:`InputError` before any
    work."""
    from wave_actuator_ocp.simulation.irregular import DEFAULT_SPEED_M_S

    from .spectral import record_summary
    bem = hull_for("bem", "pressure", settings.hull, boat.hull, boat.water)
    resolve_irregular(bem, sea, DEFAULT_SPEED_M_S, settings.max_unresolved_energy)  # or refused
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sim = {"ramp_s": settings.ramp_s, "pilot_s": settings.pilot_s,
           "max_unresolved_energy": settings.max_unresolved_energy}
    rows = []
    for start, b in ablation_boats(boat, settings):
        row = {**start, "policy": policy.name, "c_t_N_m": float(b.tank.stiffness)}
        try:
            met, cut = resolve_irregular(b.hull, sea, DEFAULT_SPEED_M_S,
                                         settings.max_unresolved_energy)
            s = record_summary(b, met, cut, policy, sim)
        except Exception as exc:  # noqa: BLE001 - a failed configuration is a row
            rows.append({**row, "status": "error", "message": f"{type(exc).__name__}: {exc}"})
            continue
        row.update(status="simulated", message="", wall_time_s=s.get("wall_time_s"),
                   **{k: s[k] for k in ("mean_speed_m_s", "mean_speed_stderr_m_s",
                                        "absorbed_power_W", "capture_width_m",
                                        "capture_width_ratio", "ramp_s", "pilot_s")},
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
    fig = Figure(figsize=(8.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    ok = [r for r in rows if r["status"] == "simulated"]
    colour = {QUASI_STEADY_TANK: "tab:blue"}
    ax.bar([r["configuration"] for r in ok], [r["mean_speed_m_s"] for r in ok],
           yerr=[r["mean_speed_stderr_m_s"] for r in ok], capsize=4,
           color=[colour.get(r["tank"], "tab:orange") for r in ok])
    ax.set_ylabel("mean speed with surge (m/s)")
    ax.set_title("one effect at a time (± 1 standard error)\nhull models, quasi-steady tank "
                 "(blue); then the whole tank's effects (orange)", fontsize=9)
    ax.tick_params(axis="x", labelsize=8, labelrotation=20)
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
             f"paper's constants the whole sea. Spring c_t = {_fmt(st.get('c_t_N_m'))} N/m in "
             "every row.", "",
             "The hull-model rows run the quasi-steady tank (the fixed-step simulator); the "
             "rows marked + add the whole tank's effects one at a time over `BEM, plate "
             "pressure` (the event-driven simulator; the spring centred mid-stroke once the "
             "water columns are in), the last being the default boat's whole tank.",
             "", "![mean speed](ablation.png)", "",
             "| configuration | tank | status | mean speed (m/s) | ± s.e. | absorbed power (W) "
             "| capture width (m) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['tank']} | {r['status']} | "
                     f"{_fmt(r.get('mean_speed_m_s'))} | "
                     f"{_fmt(r.get('mean_speed_stderr_m_s'), 2)} | "
                     f"{_fmt(r.get('absorbed_power_W'))} | {_fmt(r.get('capture_width_m'))} |")
    for r in rows:
        if r["status"] != "simulated":
            lines.append(f"\n`{r['configuration']}` did not run: {r['message']}")
    lines += ["", "Not run here (the regular-wave ablation's other rows, `wave-ocp ablate "
              "--case N`): " + "; ".join(NOT_IN_IRREGULAR_SEAS) + ".", ""]
    return "\n".join(lines)


def _cut_pct(rows: list[dict]) -> float | None:
    cuts = [r["energy_fraction_cut"] for r in rows if r.get("energy_fraction_cut") is not None]
    return 100.0 * max(cuts) if cuts else None


def _law(policy):
    from wave_actuator_ocp.simulation.laws import law
    return law(policy.name)
