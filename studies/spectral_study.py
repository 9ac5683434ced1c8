"""Spectral sea-state studies as data: the ``[sea]`` table of a study TOML, validated.

A study TOML with a ``[sea]`` table is a spectral study (no ``[grid]``, ``[[sea_states]]`` or
``[ocp]`` then)::

    [study]  name, description, hydrodynamics = "bem"|"paper", plate_force =
             "pressure"|"hull", hull = "default"|"box"|a database file (as ``simulate``)
    [sea]    spectrum = "jonswap"|"pm", hm0_m = [..], te_s = [..] (or tp_s = [..]),
             gamma (JONSWAP; absent: IEC TS 62600-2 default), seeds = [..] or realisations = N
             (seeds 0..N-1), components, duration_s, heading_deg, policy (a causal law),
             ramp_s, pilot_s (None: the simulator's own), tune_evals (0: the law's
             default parameters; > 0: tuned per sea state by simulation/tuning.py, with the
             whole tank the spring c_t with it), max_unresolved_energy (the fraction of m0
             a BEM hull may meet unresolved at the start speed, then cut; default 0.02),
             tank = "whole" (default: the default boat's tank, water columns, plate mass,
             tank water, on the event-driven simulator) | "quasi-steady"
             (``Boat().quasi_steady()`` on the fixed-step simulator)

Every unknown key and every out-of-range value raises :class:`models.errors.InputError` naming
the key (``sea.hm0_m[1]``). The sweep itself is :mod:`studies.spectral`.
"""
from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wave_actuator_ocp.models.errors import InputError, check_int, check_number
from wave_actuator_ocp.models.hull import DEFAULT_HULL, DEFAULT_MAX_UNRESOLVED_ENERGY, \
    check_max_unresolved_energy
from wave_actuator_ocp.models.waves import MAX_DURATION_S

SEA_KEYS = ("spectrum", "hm0_m", "te_s", "tp_s", "gamma", "seeds", "realisations",
            "components", "duration_s", "heading_deg", "policy", "ramp_s", "pilot_s",
            "tune_evals", "max_unresolved_energy", "tank")
#: The tank models of a spectral study (:data:`models.parameters.TANK_MODELS`, the command
#: line's ``--tank`` words): the first is the default.
SPECTRAL_TANKS = ("whole", "quasi-steady")
HM0_RANGE = (1e-3, 30.0)  #: m (the regular wave's height range)
PERIOD_RANGE = (0.2, 100.0)  #: s
DEFAULT_DURATION_S = 300.0  #: record per realisation, s (short: a sweep is a survey)


@dataclass(frozen=True)
class SpectralPoint:
    """One spectral sea state of a sweep: H_m0 (m), T_e or T_p (s), the spectrum and gamma."""

    spectrum: str
    hm0_m: float
    period_s: float
    period_kind: str = "te"  #: "te" (energy period) or "tp" (peak period)
    gamma: float | None = None
    heading_deg: float = 180.0

    @property
    def key(self) -> str:
        """Folder name, e.g. ``Hs1.000_Te4.000``."""
        k = f"Hs{self.hm0_m:.3f}_{self.period_kind.capitalize()}{self.period_s:.3f}"
        return k + (f"_h{self.heading_deg:g}" if self.heading_deg != 180.0 else "")

    def sea(self, seed: int, duration_s: float, components: int | None):
        """The :class:`models.spectra.SpectralSea` realisation ``seed``."""
        from wave_actuator_ocp.models.spectra import SpectralSea  # noqa: PLC0415
        kw = dict(heading_deg=self.heading_deg, seed=seed, duration_s=duration_s,
                  components_n=components)
        if self.period_kind == "te":
            return SpectralSea.from_energy_period(self.spectrum, self.hm0_m, self.period_s,
                                                  self.gamma, **kw)
        return SpectralSea(self.spectrum, self.hm0_m, self.period_s, self.gamma, **kw)


@dataclass(frozen=True)
class SpectralStudy:
    """A validated spectral study: the sea states and the simulation settings."""

    name: str
    sea_points: tuple[SpectralPoint, ...]
    seeds: tuple[int, ...] = (0,)
    components: int | None = None
    duration_s: float = DEFAULT_DURATION_S
    policy: str = "check-valve"
    #: None: the simulator's default (:func:`simulation.irregular_record.simulate_record`)
    ramp_s: float | None = None
    pilot_s: float | None = None
    tune_evals: int = 0
    #: fraction of a realisation's m0 a BEM hull may meet unresolved at the start speed (cut)
    max_unresolved_energy: float = DEFAULT_MAX_UNRESOLVED_ENERGY
    description: str = ""
    source: str = field(default="", compare=False)
    #: hull hydrodynamics, as for ``wave-ocp simulate`` (defaults: BEM, pressure, default hull)
    hydrodynamics: str = "bem"
    plate_force: str = "pressure"
    hull: str = DEFAULT_HULL
    #: the tank model (:data:`SPECTRAL_TANKS`): ``whole``, the default boat's tank (water
    #: columns, plate mass, tank water; the event-driven simulator), or ``quasi-steady``
    #: (``Boat().quasi_steady()``; the fixed-step simulator)
    tank: str = "whole"

    def boat(self):
        """The :class:`models.Boat` with this study's hull hydrodynamics and tank: the default
        boat's (the whole tank), or its ``quasi_steady()`` with ``tank = "quasi-steady"``
        (:data:`models.dynamics.IRREGULAR_TANK`)."""
        from dataclasses import replace  # noqa: PLC0415
        from wave_actuator_ocp.models import Boat  # noqa: PLC0415
        from wave_actuator_ocp.models.hull import hull_for  # noqa: PLC0415
        b = Boat() if self.tank == "whole" else Boat().quasi_steady()
        return replace(b, hull=hull_for(self.hydrodynamics, self.plate_force, self.hull,
                                        b.hull, b.water))

    def settings(self) -> dict[str, Any]:
        """Everything except the sea states that determines the results (resume check);
        the hull database's hash included (a changed database is a changed study), and the
        tank: its model and every field (a folder of quasi-steady rows is never resumed as
        whole-tank rows, nor one of another spring)."""
        from dataclasses import asdict  # noqa: PLC0415
        from wave_actuator_ocp.models.hull import hydrodynamics_record  # noqa: PLC0415
        boat = self.boat()
        rec = hydrodynamics_record(boat.hull)
        return {"kind": "spectral", "seeds": list(self.seeds), "components": self.components,
                "duration_s": self.duration_s, "policy": self.policy, "ramp_s": self.ramp_s,
                "pilot_s": self.pilot_s, "tune_evals": self.tune_evals,
                "max_unresolved_energy": self.max_unresolved_energy,
                "tank": self.tank, "tank_parameters": asdict(boat.tank),
                **{k: rec[k] for k in ("hydrodynamics", "plate_force", "hull",
                                       "hull_database_sha256")}}

    def fingerprint(self) -> str:
        """Short hash of :meth:`settings`."""
        blob = json.dumps(self.settings(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def _list(key: str, v: Any, lo: float, hi: float) -> list[float]:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        v = [v]
    if not isinstance(v, list) or not v:
        raise InputError(key, "a number or a non-empty list of numbers", v)
    out = [check_number(f"{key}[{i}]", x, lo, hi, True) for i, x in enumerate(v)]
    if len(set(out)) != len(out):
        raise InputError(key, "free of duplicates", v)
    return out


def spectral_study(spectrum: str, hm0_m: list[float], periods_s: list[float],
                   period_kind: str = "te", gamma: float | None = None,
                   heading_deg: float = 180.0, name: str = "spectral",
                   **settings: Any) -> SpectralStudy:
    """A spectral study over every (H_m0, T) pair, validated (InputError names the key).

    Parameters
    ----------
    spectrum : {"jonswap", "pm"}
    hm0_m : list of float
        Significant wave heights H_m0, m.
    periods_s : list of float
        Energy periods T_e (``period_kind="te"``) or peak periods T_p (``"tp"``), s.
    gamma : float or None
        JONSWAP peak enhancement (None: IEC default; must be None or 1 for ``pm``).
    **settings
        :class:`SpectralStudy` fields: seeds, components, duration_s, policy, ramp_s,
        pilot_s, tune_evals, max_unresolved_energy, hydrodynamics, plate_force, hull,
        tank (``"whole"``, the default, or ``"quasi-steady"``), description.
    """
    from wave_actuator_ocp.models.spectra import MAX_COMPONENTS, SPECTRA  # noqa: PLC0415
    from wave_actuator_ocp.simulation.laws import LAWS  # noqa: PLC0415
    pk = "te_s" if period_kind == "te" else "tp_s"
    if spectrum not in SPECTRA:
        raise InputError("sea.spectrum", f"one of {', '.join(SPECTRA)}", spectrum)
    hs = _list("sea.hm0_m", hm0_m, *HM0_RANGE)
    ts = _list(f"sea.{pk}", periods_s, *PERIOD_RANGE)
    if gamma is not None:
        gamma = check_number("sea.gamma", gamma, 1.0, 20.0)
        if spectrum == "pm" and gamma != 1.0:
            raise InputError("sea.gamma", "1 (or absent) for the Pierson-Moskowitz spectrum",
                             gamma)
    heading = check_number("sea.heading_deg", heading_deg, -360.0, 360.0)
    seeds = settings.get("seeds", (0,))
    if not isinstance(seeds, (list, tuple)) or not seeds:
        raise InputError("sea.seeds", "a non-empty list of integers >= 0", seeds)
    seeds = tuple(check_int(f"sea.seeds[{i}]", s, 0, 2**63 - 1) for i, s in enumerate(seeds))
    if len(set(seeds)) != len(seeds):
        raise InputError("sea.seeds", "free of duplicates", list(seeds))
    comps = settings.get("components")
    if comps is not None:
        comps = check_int("sea.components", comps, 1, MAX_COMPONENTS)
    duration = check_number("sea.duration_s", settings.get("duration_s", DEFAULT_DURATION_S),
                            0.0, MAX_DURATION_S, True)
    policy = settings.get("policy", "check-valve")
    if not isinstance(policy, str) or policy not in LAWS:
        raise InputError("sea.policy", f"a causal law, one of {', '.join(LAWS)}", policy)
    ramp, pilot = settings.get("ramp_s"), settings.get("pilot_s")
    ramp = None if ramp is None else check_number("sea.ramp_s", ramp, 0.0, 3600.0)
    pilot = None if pilot is None else check_number("sea.pilot_s", pilot, 0.0, 3600.0)
    evals = check_int("sea.tune_evals", settings.get("tune_evals", 0), 0, 10000)
    unresolved = settings.get("max_unresolved_energy", DEFAULT_MAX_UNRESOLVED_ENERGY)
    unresolved = check_max_unresolved_energy(check_number("sea.max_unresolved_energy",
                                                          unresolved, 0.0, 1.0),
                                             "sea.max_unresolved_energy")
    tank = check_tank("sea.tank", settings.get("tank", SPECTRAL_TANKS[0]))
    hydro = {k: settings.get(k) or d for k, d in (("hydrodynamics", "bem"),
                                                    ("plate_force", "pressure"),
                                                    ("hull", DEFAULT_HULL))}
    for k, v in hydro.items():
        if not isinstance(v, str):
            raise InputError(f"study.{k}", "a string", v)
    points = tuple(SpectralPoint(spectrum, h, t, period_kind, gamma, heading)
                   for t in ts for h in hs)
    study = SpectralStudy(name=name, sea_points=points, seeds=seeds, components=comps,
                          duration_s=duration, policy=policy, ramp_s=ramp, pilot_s=pilot,
                          tune_evals=evals, max_unresolved_energy=unresolved,
                          description=settings.get("description", ""),
                          source=settings.get("source", ""), tank=tank, **hydro)
    return check_boat(study)


def check_tank(field: str, value: Any) -> str:
    """``whole`` or ``quasi-steady`` (also ``quasi_steady``, any case) as the tank model of a
    spectral study (:data:`SPECTRAL_TANKS`), else an :class:`InputError` naming ``field``."""
    v = value.strip().lower().replace("_", "-") if isinstance(value, str) else value
    if v not in SPECTRAL_TANKS:
        raise InputError(field, " or ".join(f'"{t}"' for t in SPECTRAL_TANKS), value)
    return v


def check_boat(study: SpectralStudy) -> SpectralStudy:
    """``study``, once its hull hydrodynamics are valid (InputError ``study.<field>``) and its
    tuning has something to tune: the law's parameters, or with the whole tank the spring c_t
    (a law without parameters then tunes the spring alone; ``sea.tune_evals`` otherwise)."""
    from wave_actuator_ocp.simulation.laws import law  # noqa: PLC0415
    check_tank("sea.tank", study.tank)
    try:
        study.boat()
    except InputError as exc:
        raise InputError(f"study.{exc.field}", exc.allowed, exc.value) from None
    if study.tune_evals and not law(study.policy).parameters and study.tank != "whole":
        raise InputError("sea.tune_evals", f"0 for a law without parameters ({study.policy}) "
                         "with the quasi-steady tank (it keeps its spring)", study.tune_evals)
    return study


def parse_spectral_study(doc: dict, source: str = "") -> SpectralStudy:
    """Validate a TOML document with a ``[sea]`` table (see the module docstring)."""
    for k in doc:
        if k == "tank":
            raise InputError("tank", "absent in a spectral study (one with [sea]): its tank is "
                             '[sea] tank = "whole" | "quasi-steady"', "given")
        if k not in ("study", "sea"):
            raise InputError(k, "absent in a spectral study (one with [sea]); known: study, sea",
                             "given")
    st, sea = doc.get("study", {}), doc["sea"]
    for name, t in (("study", st), ("sea", sea)):
        if not isinstance(t, dict):
            raise InputError(name, "a table", t)
    study_keys = ("name", "description", "hydrodynamics", "plate_force", "hull")
    for k in st:
        if k not in study_keys:
            raise InputError(f"study.{k}", f"a known key (one of: {', '.join(study_keys)})",
                             "unknown key")
    for k in sea:
        if k not in SEA_KEYS:
            raise InputError(f"sea.{k}", f"a known key (one of: {', '.join(SEA_KEYS)})",
                             "unknown key")
    for k in ("spectrum", "hm0_m"):
        if k not in sea:
            raise InputError(f"sea.{k}", "given")
    if ("te_s" in sea) == ("tp_s" in sea):
        raise InputError("sea.te_s", "given, or sea.tp_s instead (exactly one of them)")
    if "seeds" in sea and "realisations" in sea:
        raise InputError("sea.realisations", "absent when sea.seeds is given")
    seeds = sea.get("seeds")
    if seeds is None:
        seeds = list(range(check_int("sea.realisations", sea.get("realisations", 1), 1, 100)))
    name = st.get("name", Path(source).stem if source else "spectral")
    if not isinstance(name, str) or not re.match(r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$", name):
        raise InputError("study.name", "letters, digits and _.+-", name)
    desc = st.get("description", "")
    if not isinstance(desc, str):
        raise InputError("study.description", "a string", desc)
    kind = "te" if "te_s" in sea else "tp"
    settings = {k: sea[k] for k in ("components", "duration_s", "policy", "ramp_s", "pilot_s",
                                    "tune_evals", "max_unresolved_energy", "tank") if k in sea}
    settings.update({k: st[k] for k in ("hydrodynamics", "plate_force", "hull") if k in st})
    return spectral_study(sea["spectrum"], sea["hm0_m"], sea[f"{kind}_s"], kind,
                          sea.get("gamma"), sea.get("heading_deg", 180.0), name=name,
                          seeds=seeds, description=desc, source=source, **settings)
