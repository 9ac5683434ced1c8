"""Study definitions as data: TOML files (standard-library ``tomllib``), strictly validated.

A study names its sea states (explicit ``[[sea_states]]`` rows, paper cases by number, and/or a
``[grid]`` of heights x frequencies), the model variant, the objective, the design bounds and
the transcription. Every unknown key and every out-of-range value raises
:class:`models.errors.InputError` naming the key (``ocp.intervals``, ``sea_states[2].height_m``).

Schema (all sections but one source of sea states optional)::

    [study]      name, description, model = "consistent"|"paper",
                 objective = "speed"|"thrust"|"power", speed_m_s (thrust/power objectives;
                 absent: the paper rule's cruise speed), hydrodynamics = "bem"|"paper",
                 plate_force = "pressure"|"hull" (defaults bem/pressure; paper/hull for
                 model = "paper"), hull = "default"|"box"|a database file
    [ocp]        intervals (even), degree, collocation = "radau"|"legendre",
                 c_t_bounds_N_m = [lo, hi], nozzle_radius_bounds_m = [lo, hi], optimize_nozzle,
                 speed_bounds_m_s = [lo, hi], solver_options = {NAME = value, ...} (IPOPT
                 options, :mod:`ocp.solver_options`), starts = "auto"|"seed"|"relaxed"|"all"
                 (the whole tank's starts, :mod:`ocp.starts`)
    [tank]       model = "whole"|"quasi-steady" (default whole; quasi-steady, the only one,
                 for model = "paper"), damping_N_s_m, stiffness_N_m (initial c_t),
                 nozzle_radius_m, and the hydraulic keys over the model's (nozzle_length_m,
                 inlet_length_m, plate_mass_kg, tank_water_inertia, tank_header_m,
                 spring_neutral_m, valve_closure)
    [verify]     tolerance (relative, -)
    [grid]       heights_m, frequencies_hz (list, or {start, stop, num}), heading_deg
    [[sea_states]] label, case (1-4)  |  label, height_m, frequency_hz, heading_deg

A ``[sea]`` table instead makes a spectral study over (H_m0, T_e) (:mod:`studies.spectral_study`, run by :mod:`studies.spectral`).

Sea states are *not* checked for breaking here: a breaking one stays in the study and becomes a
``breaking`` row of the sweep.

Limits: a study holds at most :data:`MAX_SEA_STATES` sea states. Each one's folder is named by
its label or by ``H<H>_f<f>`` with three decimals, more (up to :data:`MAX_KEY_DIGITS`) where
three would give two sea states one name; sea states closer than that (1e-6 m, Hz, deg) are
refused, naming both. A label is a folder name: letters, digits and ``_.+-``, at most 64
characters, starting with a letter or digit, and not a name the study directory uses itself
(:data:`RESERVED_NAMES`, or ending in one of :data:`RESERVED_SUFFIXES`).
"""
from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any, NoReturn

from wave_actuator_ocp.models.errors import InputError, check_int, check_number, \
    require_path
from wave_actuator_ocp.models.hull import DEFAULT_HULL
from wave_actuator_ocp.models.paper_cases import PAPER_CASES
from wave_actuator_ocp.models.parameters import BREAKING_STEEPNESS, FREQUENCY_RANGE, \
    HEIGHT_RANGE, TANK_MODELS, Tank, deep_water_wavelength, tank_model_changes
from wave_actuator_ocp.ocp.config import OBJECTIVES, OcpConfig

STUDY_DIR = Path(__file__).resolve().parent
_LABEL = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$")
_DEFAULT_TANK = Tank()
#: Most sea states in one study (a sweep at ~1-10 s per solve: hours to a day on a few cores).
MAX_SEA_STATES = 10_000
KEY_DIGITS = 3  #: decimals of H (m) and f (Hz) in a sea state's folder name
MAX_KEY_DIGITS = 6  #: the most decimals a folder name grows to: the resolution, 1e-6 m / Hz / deg
#: Names the study directory uses itself (a label naming a folder must not be one of them).
RESERVED_NAMES = frozenset({"study.json", "matrix.csv", "report.md", "run.json"})
#: Endings of the files in a study directory (study.json, matrix.csv, heat maps, report.md,
#: warm starts, lock and temporary files): a label ending so is refused.
RESERVED_SUFFIXES = (".json", ".csv", ".md", ".png", ".npz", ".lock", ".tmp")


@dataclass(frozen=True)
class SeaPoint:
    """One sea state of a study: H (m), f (Hz), heading (deg) and the tank coefficients to use.

    ``case`` is the paper case number it came from (or None); ``damping`` is b_t (N s/m),
    ``stiffness`` the initial/fixed c_t (N/m); ``digits`` the decimals of H and f in the
    folder name (:data:`KEY_DIGITS`; more where a study needs them to tell sea states apart).
    """

    height_m: float
    frequency_hz: float
    heading_deg: float = 180.0
    label: str = ""
    case: int | None = None
    damping: float = _DEFAULT_TANK.damping
    stiffness: float = _DEFAULT_TANK.stiffness
    digits: int = KEY_DIGITS

    @cached_property
    def key(self) -> str:
        """Folder name of this sea state: the label, or ``H1.250_f0.400`` (+ ``_h150`` off
        180; with more ``digits``: ``H1.0001_f0.4000_h150.0001``)."""
        if self.label:
            return self.label
        d = self.digits
        k = f"H{self.height_m:.{d}f}_f{self.frequency_hz:.{d}f}"
        if self.heading_deg != 180.0:
            k += f"_h{self.heading_deg:g}" if d == KEY_DIGITS \
                else f"_h{self.heading_deg:.{d}f}".rstrip("0").rstrip(".")
        return k

    @property
    def period_s(self) -> float:
        """Wave period T = 1/f, s."""
        return 1.0 / self.frequency_hz

    @property
    def wavelength_m(self) -> float:
        """Deep-water wavelength g T^2 / 2 pi, m (:func:`models.parameters.deep_water_wavelength`)."""
        return deep_water_wavelength(self.frequency_hz)

    @property
    def breaking(self) -> bool:
        """True when H / lambda >= 0.1412 (the breaking limit)."""
        return self.height_m / self.wavelength_m >= BREAKING_STEEPNESS


#: The study's names of the OCP settings: TOML key (as errors name it) and OcpConfig field.
CONFIG_KEYS = {"model": ("study.model", "variant"),
               "objective": ("study.objective", "objective"),
               "speed_m_s": ("study.speed_m_s", "speed"),
               "intervals": ("ocp.intervals", "intervals"), "degree": ("ocp.degree", "degree"),
               "collocation": ("ocp.collocation", "scheme"),
               "c_t_bounds": ("ocp.c_t_bounds_N_m", "c_t_bounds"),
               "nozzle_bounds": ("ocp.nozzle_radius_bounds_m", "nozzle_bounds"),
               "speed_bounds": ("ocp.speed_bounds_m_s", "speed_bounds"),
               "optimize_nozzle": ("ocp.optimize_nozzle", "optimize_nozzle"),
               "solver_options": ("ocp.solver_options", "solver_options"),
               "starts": ("ocp.starts", "starts")}
#: OcpConfig's error field names -> the study's TOML keys.
_TOML_KEY = {"model" if f == "variant" else f: key for key, f in CONFIG_KEYS.values()}


def study_config(base: OcpConfig | None = None, **settings: Any) -> OcpConfig:
    """An :class:`OcpConfig` from the study's names of its settings (``model``,
    ``speed_m_s``, ``collocation``, ... see :data:`CONFIG_KEYS`), validated by OcpConfig
    itself; an error names the TOML key (``ocp.intervals``, ``study.model``)."""
    fields = {CONFIG_KEYS[k][1]: (tuple(v) if isinstance(v, list) and len(v) == 2 else v)
              for k, v in settings.items()}
    try:
        return (base or OcpConfig()).with_(**fields)
    except InputError as exc:
        head, bracket, tail = exc.field.partition("[")
        if head not in _TOML_KEY:
            raise
        raise InputError(_TOML_KEY[head] + bracket + tail, exc.allowed, exc.value) from None


@dataclass(frozen=True)
class Study:
    """A validated study: the OCP configuration and tank/verify settings shared by all sea
    states, plus the sea states themselves."""

    name: str
    sea_points: tuple[SeaPoint, ...]
    description: str = ""
    config: OcpConfig = OcpConfig()  #: the OCP settings (validated there)
    nozzle_radius_m: float = _DEFAULT_TANK.nozzle_radius
    tolerance: float = 0.01  #: verification tolerance, relative
    source: str = ""
    #: hull hydrodynamics ``bem`` | ``paper``; None: ``bem`` (consistent), ``paper`` (paper)
    hydrodynamics: str | None = None
    #: force on the tank plate ``pressure`` | ``hull``; None: ``pressure`` / ``hull`` likewise
    plate_force: str | None = None
    #: BEM hull: ``default_tank`` (the hull + tank body), ``default`` (the bare hull), ``box``
    #: or a database file
    hull: str = DEFAULT_HULL
    #: tank field changes of the water-column model ((name, value) pairs: nozzle_length_m,
    #: inlet_length_m, plate_mass_kg, tank_water_inertia, tank_header_m, spring_neutral_m,
    #: valve_closure) over the tank model's; () = the model's
    hydraulics: tuple = ()
    #: the tank model ``[tank] model``: ``whole`` (every hydraulic effect, :class:`Tank`'s
    #: defaults) or ``quasi-steady`` (:data:`models.parameters.QUASI_STEADY`); None: ``whole``,
    #: ``quasi-steady`` for the paper variant (its equations have no water columns)
    tank_model: str | None = None

    def __post_init__(self) -> None:
        """Check the name, the number of sea states and their labels, and give every sea
        state its own folder name (:func:`distinct_points`)."""
        if not isinstance(self.name, str) or not _LABEL.match(self.name):
            raise InputError("study.name", "letters, digits and _.+- (at most 64, starting "
                             "with a letter or digit)", self.name)
        object.__setattr__(self, "sea_points", distinct_points(self.sea_points))

    @property
    def tank(self) -> str:
        """The effective tank model: ``whole`` or ``quasi-steady`` (the paper variant's
        default, :attr:`tank_model` unset)."""
        if self.tank_model is not None:
            return self.tank_model
        return "quasi-steady" if self.config.variant == "paper" else "whole"

    def tank_changes(self) -> dict[str, Any]:
        """The tank changes as a dict (validated by :class:`models.Tank`): the tank model's
        (:data:`~models.parameters.QUASI_STEADY` for ``quasi-steady``), then the hydraulic
        keys given (:func:`models.parameters.tank_model_changes`)."""
        return tank_model_changes(self.tank, dict(self.hydraulics))

    def hydro_choice(self) -> dict[str, str]:
        """The effective hydrodynamics (the variant's defaults where unset)."""
        paper = self.config.variant == "paper"
        return {"hydrodynamics": self.hydrodynamics or ("paper" if paper else "bem"),
                "plate_force": self.plate_force or ("hull" if paper else "pressure"),
                "hull": self.hull}

    def hull_model(self, base=None):
        """The hull object (models/hull.py) of this study's hydrodynamics."""
        from wave_actuator_ocp.models.hull import hull_for  # noqa: PLC0415
        from wave_actuator_ocp.models.parameters import Hull  # noqa: PLC0415
        c = self.hydro_choice()
        return hull_for(c["hydrodynamics"], c["plate_force"], c["hull"], base or Hull())

    @property
    def model(self) -> str:
        """The model variant (``config.variant``)."""
        return self.config.variant

    @property
    def objective(self) -> str:
        """The objective (``config.objective``)."""
        return self.config.objective

    def settings(self) -> dict[str, Any]:
        """Everything that determines the results except the sea states (for resume checks),
        under the study's names."""
        c = self.config
        return {"model": c.variant, "objective": c.objective, "speed_m_s": c.speed,
                "intervals": c.intervals, "degree": c.degree, "collocation": c.scheme,
                "c_t_bounds": list(c.c_t_bounds), "nozzle_bounds": list(c.nozzle_bounds),
                "speed_bounds": list(c.speed_bounds), "optimize_nozzle": c.optimize_nozzle,
                # only when given: the settings (and fingerprints) of other studies stay
                **({"solver_options": dict(c.solver_options)} if c.solver_options else {}),
                **({"starts": c.starts} if c.starts != "auto" else {}),
                "nozzle_radius_m": self.nozzle_radius_m, "tolerance": self.tolerance,
                **_hydro_settings(self), **_hydraulic_settings(self)}

    def fingerprint(self) -> str:
        """Short hash of :meth:`settings`."""
        blob = json.dumps(self.settings(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]

    def with_overrides(self, **changes: Any) -> "Study":
        """A copy with some settings replaced (study names, None = keep) and re-validated."""
        changes = {k: v for k, v in changes.items() if v is not None}
        ocp = {k: changes.pop(k) for k in list(changes) if k in CONFIG_KEYS}
        s = replace(self, config=study_config(self.config, **ocp), **changes)
        _check_settings(s)
        return s


# --------------------------------------------------------------------------- validation helpers
def _unknown(section: str, table: dict, allowed: tuple[str, ...]) -> None:
    for k in table:
        if k not in allowed:
            name = f"{section}.{k}" if section else k
            raise InputError(name, f"a known key (one of: {', '.join(allowed)})", "unknown key")


def _table(doc: dict, name: str) -> dict:
    t = doc.get(name, {})
    if not isinstance(t, dict):
        raise InputError(name, "a table", t)
    return t


def _str(key: str, v: Any) -> str:
    if not isinstance(v, str):
        raise InputError(key, "a string", v)
    return v


def _values(key: str, v: Any, lo: float, hi: float, unit: str) -> list[float]:
    """A list of numbers or ``{start, stop, num}`` (inclusive linspace), no two closer than
    the folder names' resolution (:func:`distinct_values`)."""
    if isinstance(v, dict):
        _unknown(key, v, ("start", "stop", "num"))
        for k in ("start", "stop", "num"):
            if k not in v:
                raise InputError(f"{key}.{k}", "given")
        a = check_number(f"{key}.start", v["start"], lo, hi, True)
        b = check_number(f"{key}.stop", v["stop"], lo, hi, True)
        n = check_int(f"{key}.num", v["num"], 1, 500)
        if a > b:
            raise InputError(f"{key}.stop", f">= start ({a:g})", b)
        if n == 1:
            return [a]
        return distinct_values(key, [round(a + (b - a) * i / (n - 1), 10) for i in range(n)],
                               unit)
    if not isinstance(v, list) or not v:
        raise InputError(key, "a non-empty list or a table {start, stop, num}", v)
    check_count(len(v), f"{key} items")
    out = [check_number(f"{key}[{i}]", x, lo, hi, True) for i, x in enumerate(v)]
    return distinct_values(key, out, unit)


def check_label(field: str, label: str) -> str:
    """``label`` as a sea state's folder name: letters, digits and ``_.+-``, 1-64 characters,
    starting with a letter or digit (never ``.``), and not a name the study directory uses
    (:data:`RESERVED_NAMES`, :data:`RESERVED_SUFFIXES`, compared case-insensitively)."""
    if not isinstance(label, str):
        raise InputError(field, "a string", label)
    if not _LABEL.match(label):
        raise InputError(field, "letters, digits and _.+- (a folder name: at most 64, "
                         "starting with a letter or digit)", label)
    low = label.lower()
    if low in RESERVED_NAMES or low.endswith(RESERVED_SUFFIXES):
        raise InputError(field, "none of the names the study directory uses itself ("
                         + ", ".join(sorted(RESERVED_NAMES)) + ", *"
                         + ", *".join(RESERVED_SUFFIXES) + ")", label)
    return label


def check_count(n: int, what: str = "") -> None:
    """InputError when a study would hold more than :data:`MAX_SEA_STATES` sea states."""
    if n > MAX_SEA_STATES:
        raise InputError("sea_states", f"at most {MAX_SEA_STATES} per study (split it into "
                         "several studies)", f"{n}{' = ' + what if what else ''}")


def _at(x: float, digits: int = MAX_KEY_DIGITS) -> str:
    return f"{x:.{digits}f}"


def distinct_values(field: str, values: list[float], unit: str) -> list[float]:
    """``values`` unless two are equal or closer than the folder names' resolution (equal at
    :data:`MAX_KEY_DIGITS` decimals): then InputError naming both. O(n log n) (a sort)."""
    order = sorted(range(len(values)), key=values.__getitem__)
    for a, b in zip(order, order[1:]):
        if _at(values[a]) == _at(values[b]):
            raise InputError(field, f"free of duplicates and of values closer than "
                             f"1e-{MAX_KEY_DIGITS} {unit} (a sea state's folder name has at "
                             f"most {MAX_KEY_DIGITS} decimals)",
                             f"{float(values[a])!r} and {float(values[b])!r}")
    return values


def _shown_point(p: SeaPoint) -> str:
    h = "" if p.heading_deg == 180.0 else f", heading {p.heading_deg!r} deg"
    return f"H {p.height_m!r} m, f {p.frequency_hz!r} Hz{h}"


def _grown(group: list[SeaPoint]) -> list[SeaPoint] | None:
    """The sea states of one shared folder name with the fewest more decimals that tell them
    apart (None: not even :data:`MAX_KEY_DIGITS` do)."""
    for d in range(KEY_DIGITS + 1, MAX_KEY_DIGITS + 1):
        out = [replace(p, digits=d) for p in group]
        if len({p.key.casefold() for p in out}) == len(out):
            return out
    return None


def _refuse_alike(idx: list[int], group: list[SeaPoint]) -> NoReturn:
    """InputError naming two sea states of ``group`` (indices ``idx``) that share a folder."""
    labelled = [(i, p) for i, p in zip(idx, group) if p.label]
    if len(labelled) > 1:
        raise InputError("sea_states", "labelled distinctly (a label names a folder; "
                         "case-insensitive file systems count A and a as one)",
                         f"{labelled[0][1].label} and {labelled[1][1].label}")
    if labelled:
        i, p = labelled[0]
        raise InputError(f"sea_states[{i}].label", "not another sea state's folder name",
                         p.label)
    raise InputError("sea_states", f"distinct (unlabelled sea states alike to "
                     f"1e-{MAX_KEY_DIGITS} m, Hz and deg would share one folder)",
                     f"{_shown_point(group[0])} and {_shown_point(group[1])}")


def distinct_points(points: tuple[SeaPoint, ...] | list[SeaPoint]) -> tuple[SeaPoint, ...]:
    """The sea states with a folder name each: unlabelled ones that would share a name get
    more decimals (:func:`_grown`); two labels alike (case-insensitively: one folder on
    case-insensitive file systems), a label that is another sea state's name, or sea states
    alike to :data:`MAX_KEY_DIGITS` decimals raise InputError naming both. Hashing: O(n)."""
    points = tuple(points)
    check_count(len(points))
    for i, p in enumerate(points):
        if p.label:
            check_label(f"sea_states[{i}].label", p.label)
    groups: dict[str, list[int]] = {}
    for i, p in enumerate(points):
        groups.setdefault(p.key.casefold(), []).append(i)
    out = list(points)
    for idx in groups.values():
        if len(idx) == 1:
            continue
        group = [points[i] for i in idx]
        labelled = [p for p in group if p.label]
        grown = None if labelled else _grown(group)
        if grown is None:
            _refuse_alike(idx, group)
        for i, p in zip(idx, grown):  # more decimals for this group only
            out[i] = p
    keys = [p.key.casefold() for p in out]
    if len(set(keys)) != len(keys):  # a grown name met another one: rare, refused
        seen: dict[str, SeaPoint] = {}
        for p in out:
            if p.key.casefold() in seen:
                raise InputError("sea_states", "distinct (one folder each)",
                                 f"{_shown_point(seen[p.key.casefold()])} and "
                                 f"{_shown_point(p)}")
            seen[p.key.casefold()] = p
    return tuple(out)


#: The sea-state classes' ranges (models.waves), as (open lower end, upper end) for _num.
H_RANGE = (HEIGHT_RANGE[0] * (1 - 1e-12), HEIGHT_RANGE[1])  #: wave height, m
F_RANGE = (FREQUENCY_RANGE[0] * (1 - 1e-12), FREQUENCY_RANGE[1])  #: wave frequency, Hz
HEADING_RANGE = (-360.0, 360.0)  #: deg


def _hydraulic_settings(s: "Study") -> dict[str, Any]:
    """The resolved water-column, plate-mass, tank-water and spring-neutral settings.

    The tank header ``tank_header_m`` only where the tank-water inertia is on (elsewhere it
    has no effect): a study without it keeps the settings (and fingerprint) it had before
    the header was a setting."""
    from wave_actuator_ocp.models.parameters import Tank  # noqa: PLC0415
    h = Tank(nozzle_radius=s.nozzle_radius_m, **s.tank_changes()).hydraulics()
    if not h["tank_water_inertia"]:
        h.pop("tank_header_m")
    return h


def _hydro_settings(s: "Study") -> dict[str, str]:
    """Effective hydrodynamics plus the database's hash (a changed database is a changed
    study: a sweep does not resume on it)."""
    from wave_actuator_ocp.models.hull import hydrodynamics_record  # noqa: PLC0415
    rec = hydrodynamics_record(s.hull_model())
    return {k: rec[k] for k in ("hydrodynamics", "plate_force", "hull",
                                "hull_database_sha256")}


def _check_settings(s: Study) -> None:
    """The study's own settings (the OCP settings are checked by :class:`OcpConfig`)."""
    from wave_actuator_ocp.models.hull import hull_kinds  # noqa: PLC0415
    from wave_actuator_ocp.models.parameters import PLATE_FORCES  # noqa: PLC0415
    check_number("tank.nozzle_radius_m", s.nozzle_radius_m, 0.0, 1.0, True)
    check_number("verify.tolerance", s.tolerance, 0.0, 1.0, True)
    if s.hydrodynamics is not None and s.hydrodynamics not in hull_kinds():
        raise InputError("study.hydrodynamics", f"one of {', '.join(hull_kinds())}",
                         s.hydrodynamics)
    if s.plate_force is not None and s.plate_force not in PLATE_FORCES:
        raise InputError("study.plate_force", f"one of {', '.join(PLATE_FORCES)}",
                         s.plate_force)
    _str("study.hull", s.hull)
    if s.tank_model is not None and s.tank_model not in TANK_MODELS:
        raise InputError("tank.model", " or ".join(f'"{m}"' for m in TANK_MODELS),
                         s.tank_model)
    if s.config.variant == "paper" and s.tank != "quasi-steady":
        raise InputError("tank.model", "\"quasi-steady\" for model = \"paper\" (the paper's "
                         "equations have no water columns)", s.tank)
    try:  # the water-column settings, validated by the tank they go into
        _hydraulic_settings(s)
        if s.config.variant == "paper":  # the paper's equations: the quasi-steady tank only
            from wave_actuator_ocp.models.dynamics import require_quasi_steady_tank  # noqa: PLC0415
            require_quasi_steady_tank(Tank(**s.tank_changes()), 'model = "paper"')
    except InputError as exc:
        raise InputError(f"tank.{exc.field.split('.')[-1]}", exc.allowed, exc.value) from None
    c = s.hydro_choice()
    if s.config.variant == "paper" and (c["hydrodynamics"], c["plate_force"]) != ("paper",
                                                                                 "hull"):
        raise InputError("study.hydrodynamics", "paper with plate_force = \"hull\" for model "
                         "= \"paper\" (the published model)",
                         f"{c['hydrodynamics']}/{c['plate_force']}")
    try:
        s.hull_model()
    except InputError as exc:
        raise InputError(f"study.{exc.field}", exc.allowed, exc.value) from None


# --------------------------------------------------------------------------- parsing
_SECTIONS = ("study", "ocp", "tank", "verify", "grid", "sea_states")
_STUDY_KEYS = ("name", "description", "model", "objective", "speed_m_s", "hydrodynamics",
               "plate_force", "hull")
_OCP_KEYS = ("intervals", "degree", "collocation", "c_t_bounds_N_m", "nozzle_radius_bounds_m",
             "optimize_nozzle", "speed_bounds_m_s", "solver_options", "starts")
#: [tank] keys of the water-column model, passed to models.Tank as they are
HYDRAULIC_KEYS = ("nozzle_length_m", "inlet_length_m", "plate_mass_kg", "tank_water_inertia",
                  "tank_header_m", "spring_neutral_m", "valve_closure")
_TANK_KEYS = ("model", "damping_N_s_m", "stiffness_N_m", "nozzle_radius_m", *HYDRAULIC_KEYS)
_GRID_KEYS = ("heights_m", "frequencies_hz", "heading_deg")
_SEA_KEYS = ("label", "case", "height_m", "frequency_hz", "heading_deg")


def _sea_row(i: int, row: Any, damping: float, stiffness: float) -> SeaPoint:
    key = f"sea_states[{i}]"
    if not isinstance(row, dict):
        raise InputError(key, "a table")
    _unknown(key, row, _SEA_KEYS)
    label = _str(f"{key}.label", row.get("label", ""))
    if label:
        check_label(f"{key}.label", label)
    if "case" in row:
        for k in ("height_m", "frequency_hz", "heading_deg"):
            if k in row:
                raise InputError(f"{key}.{k}", "absent when 'case' is given")
        n = check_int(f"{key}.case", row["case"], 1, len(PAPER_CASES))
        c = PAPER_CASES[n]
        return SeaPoint(c.height_m, c.frequency_hz, c.heading_deg, label or f"case{n}", n,
                        c.tank_damping, c.tank_stiffness)
    for k in ("height_m", "frequency_hz"):
        if k not in row:
            raise InputError(f"{key}.{k}", "given (or give 'case')")
    return SeaPoint(check_number(f"{key}.height_m", row["height_m"], *H_RANGE, True),
                    check_number(f"{key}.frequency_hz", row["frequency_hz"], *F_RANGE, True),
                    check_number(f"{key}.heading_deg", row.get("heading_deg", 180.0), *HEADING_RANGE),
                    label, None, damping, stiffness)


def grid_points(heights: list[float], frequencies: list[float], heading: float = 180.0,
                damping: float = _DEFAULT_TANK.damping,
                stiffness: float = _DEFAULT_TANK.stiffness) -> list[SeaPoint]:
    """Every (H, f) pair, frequency-major (m, Hz, deg)."""
    return [SeaPoint(h, f, heading, "", None, damping, stiffness)
            for f in frequencies for h in heights]


def parse_study(doc: dict, source: str = "") -> Study:
    """Validate a parsed TOML document into a :class:`Study` (a document with a ``[sea]``
    table is a spectral study: :class:`studies.spectral_study.SpectralStudy`)."""
    if "sea" in doc:
        from .spectral_study import parse_spectral_study  # noqa: PLC0415
        return parse_spectral_study(doc, source)
    _unknown("", doc, _SECTIONS)
    st, oc, tk = _table(doc, "study"), _table(doc, "ocp"), _table(doc, "tank")
    vf, gr = _table(doc, "verify"), _table(doc, "grid")
    _unknown("study", st, _STUDY_KEYS)
    _unknown("ocp", oc, _OCP_KEYS)
    _unknown("tank", tk, _TANK_KEYS)
    _unknown("verify", vf, ("tolerance",))
    _unknown("grid", gr, _GRID_KEYS)
    damping = check_number("tank.damping_N_s_m", tk.get("damping_N_s_m", _DEFAULT_TANK.damping),
                   0.0, 1e7)
    stiffness = check_number("tank.stiffness_N_m", tk.get("stiffness_N_m", _DEFAULT_TANK.stiffness),
                     0.0, 1e7)
    points: list[SeaPoint] = []
    rows = doc.get("sea_states", [])
    if not isinstance(rows, list):
        raise InputError("sea_states", "an array of tables [[sea_states]]")
    check_count(len(rows), "[[sea_states]] rows")
    points += [_sea_row(i, r, damping, stiffness) for i, r in enumerate(rows)]
    if gr:
        for k in ("heights_m", "frequencies_hz"):
            if k not in gr:
                raise InputError(f"grid.{k}", "given")
        hs = _values("grid.heights_m", gr["heights_m"], *H_RANGE, "m")
        fs = _values("grid.frequencies_hz", gr["frequencies_hz"], *F_RANGE, "Hz")
        check_count(len(points) + len(hs) * len(fs),
                    f"{len(points)} rows + {len(hs)} heights x {len(fs)} frequencies"
                    if points else f"{len(hs)} heights x {len(fs)} frequencies")
        points += grid_points(hs, fs, check_number("grid.heading_deg",
                                                   gr.get("heading_deg", 180.0),
                                                   *HEADING_RANGE), damping, stiffness)
    if not points:
        raise InputError("sea_states", "at least one sea state ([[sea_states]] or [grid])")
    # one folder per sea state (duplicates, alike values, labels): Study, distinct_points
    name = _str("study.name", st.get("name", Path(source).stem if source else "study"))
    if not _LABEL.match(name):
        raise InputError("study.name", "letters, digits and _.+-", name)
    _str("study.description", st.get("description", ""))
    ocp_settings = {"model": st.get("model", "consistent"),
                    "objective": st.get("objective", "speed"),
                    "speed_m_s": st.get("speed_m_s"),
                    "intervals": oc.get("intervals", 100),
                    "speed_bounds": oc.get("speed_bounds_m_s", [0.0, 6.0]),
                    "degree": oc.get("degree", 3),
                    "collocation": oc.get("collocation", "radau"),
                    "c_t_bounds": oc.get("c_t_bounds_N_m", [0.0, 5.0e7]),
                    "nozzle_bounds": oc.get("nozzle_radius_bounds_m", [0.05, 0.5]),
                    "optimize_nozzle": oc.get("optimize_nozzle", False),
                    "solver_options": oc.get("solver_options", {}),
                    "starts": oc.get("starts", "auto")}
    study = Study(
        name=name, sea_points=tuple(points), description=st.get("description", ""),
        config=study_config(**ocp_settings),
        nozzle_radius_m=check_number("tank.nozzle_radius_m",
                             tk.get("nozzle_radius_m", _DEFAULT_TANK.nozzle_radius), 0.0, 1.0,
                             True),
        tolerance=check_number("verify.tolerance", vf.get("tolerance", 0.01), 0.0, 1.0, True),
        source=source,
        hydrodynamics=st.get("hydrodynamics"), plate_force=st.get("plate_force"),
        hull=st.get("hull", DEFAULT_HULL),
        hydraulics=tuple((k, tk[k]) for k in HYDRAULIC_KEYS if k in tk),
        tank_model=_str("tank.model", tk["model"]) if "model" in tk else None,
    )
    _check_settings(study)
    return study


def load_study(path: str | Path) -> Study:
    """Read and validate a study TOML file; a bare name looks in ``studies/`` (``paper_cases``)."""
    p = require_path("study", path)
    if not p.exists() and not p.suffix and (STUDY_DIR / f"{p.name}.toml").exists():
        p = STUDY_DIR / f"{p.name}.toml"
    if not p.is_file():
        raise InputError("study", "an existing TOML file", str(path))
    from wave_actuator_ocp.jsonio import read_toml
    doc = read_toml(p, "study")  # guarded: size, UTF-8, nesting, integer length
    return parse_study(doc, str(p))


def study_from_grid(heights: list[float], frequencies: list[float], heading: float = 180.0,
                    name: str = "grid", **settings: Any) -> Study:
    """A study over every (H, f) pair of two lists (m, Hz), with optional settings.

    Parameters
    ----------
    heights, frequencies : list of float
        Wave heights H (m) and frequencies f (Hz); at most :data:`MAX_SEA_STATES` pairs, no
        two values closer than 1e-6 (m, Hz: the folder names' resolution).
    heading : float
        Wave heading, deg (180 = head seas).
    name : str
        The study's name (a folder-safe label).
    **settings
        Study settings by their study names: ``model``, ``objective``, ``speed_m_s``,
        ``intervals``, ``degree``, ``collocation``, ``c_t_bounds``, ``nozzle_bounds``,
        ``speed_bounds``, ``optimize_nozzle``, ``nozzle_radius_m``, ``tolerance``,
        ``tank_model`` (``"whole"`` or ``"quasi-steady"``).

    Examples
    --------
    >>> study = study_from_grid([1.0, 1.5], [0.25, 0.3], intervals=40)
    >>> [p.key for p in study.sea_points]
    ['H1.000_f0.250', 'H1.500_f0.250', 'H1.000_f0.300', 'H1.500_f0.300']
    >>> study.config.intervals, study.model
    (40, 'consistent')
    """
    if len(heights) == 0 or len(frequencies) == 0:
        raise InputError("heights", "non-empty lists of heights and frequencies")
    check_count(len(heights) * len(frequencies),
                f"{len(heights)} heights x {len(frequencies)} frequencies")
    heights = distinct_values("heights", [check_number(f"heights[{i}]", h, *H_RANGE, True)
                                          for i, h in enumerate(heights)], "m")
    frequencies = distinct_values("frequencies",
                                  [check_number(f"frequencies[{i}]", f, *F_RANGE, True)
                                   for i, f in enumerate(frequencies)], "Hz")
    heading = check_number("heading", heading, *HEADING_RANGE)
    study = Study(name=name, sea_points=tuple(grid_points(heights, frequencies, heading)))
    return study.with_overrides(**settings)


__all__ = ["SeaPoint", "Study", "load_study", "parse_study", "study_from_grid", "grid_points",
           "OBJECTIVES", "MAX_SEA_STATES", "check_label", "distinct_points"]
