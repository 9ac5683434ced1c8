"""Read a heave hydrodynamic database (Capytaine's dataset layout) and interpolate it in omega.

Needs xarray and scipy only (no Capytaine): the shipped databases (``models/data/*.nc``,
written by ``wave-ocp hydro``) are NETCDF3 files, which scipy's reader reads directly (about
10 ms; :func:`_read_netcdf3`); any other file, and one that reader finds anything unusual in,
is read by xarray (importing it and its backends takes about 0.5 s), whose checks name what
is wrong. A database written by Capytaine's own writer (NETCDF4/HDF5) needs ``h5netcdf``
(extra ``bem``).

Values keep Capytaine's convention (time factor e^{-i omega t}, wave elevation at the origin
Re(e^{-i omega t}) per unit amplitude). :mod:`models.hull` converts them to the model's
convention. The interpolants are CasADi B-splines through the grid values (cubic, smooth in
omega, so IPOPT gets exact derivatives when omega_e depends on the speed); outside the grid
the value at the nearest end is held. Above the file's ``resolved_omega_max`` (a wavelength of
eight of its largest panels, inside the grid) the figures are not resolved;
:func:`models.hull.check_resolved` keeps every sea state below it.

Every variable and attribute is validated on load (finite numbers, the required attributes
as positive numbers, one value per frequency and heading): a hand-made file that is not what
``wave-ocp hydro`` writes is an :class:`InputError` naming the variable or attribute.
"""
from __future__ import annotations

import hashlib
import math
import numbers
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np

from .errors import InputError, require_path

#: Shipped hull databases (``wave-ocp hydro --hull NAME`` computed them).
SHIPPED = ("default", "box", "default_tank")
_HEAVE = {"influenced_dof": "Heave", "radiating_dof": "Heave"}
_REQUIRED = ("added_mass", "radiation_damping", "excitation_force", "hydrostatic_stiffness",
             "inertia_matrix", "plate_excitation_force", "plate_radiation_force")


def shipped_path(name: str) -> Path:
    """Path of the shipped database ``name`` (``default`` or ``box``)."""
    if name not in SHIPPED:
        raise InputError("hull", f"one of {', '.join(SHIPPED)} or a .nc database file", name)
    return Path(str(resources.files("wave_actuator_ocp.models") / "data" / f"{name}.nc"))


def resolve_path(hull: str) -> Path:
    """A shipped hull name or a path to a database file."""
    if isinstance(hull, str) and hull in SHIPPED:
        return shipped_path(hull)
    path = require_path("hull", hull)
    if not path.is_file():
        raise InputError("hull", f"one of {', '.join(SHIPPED)} or an existing .nc file", hull)
    return path


def file_sha256(path: Path) -> str:
    """SHA-256 of the file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _complex(da) -> np.ndarray:
    """Merge Capytaine's split complex (a leading ``complex`` = [re, im] dim) into complex."""
    if "complex" in da.dims:
        da = da.transpose("complex", ...)
        return np.asarray(da.sel(complex="re").values + 1j * da.sel(complex="im").values)
    return np.asarray(da.values)


@dataclass(frozen=True, eq=False)
class HydroDatabase:
    """Heave hydrodynamics of one hull on an omega grid (SI, Capytaine's convention).

    Attributes
    ----------
    name : str
        Hull name (file attribute ``hull``, else the file stem).
    sha256 : str
        Hash of the database file.
    omega : ndarray (n,)
        rad/s, increasing.
    heading : ndarray (h,)
        Wave directions beta in [0, pi], rad (0 = waves travelling towards +x, the bow).
    added_mass, damping : ndarray (n,)
        A33 (kg), B33 (N s/m).
    excitation : ndarray (n, h) complex
        X3 per unit wave amplitude, N/m.
    plate_excitation : ndarray (n, h) complex
        Incident + diffracted pressure force on the plate per unit wave amplitude, N/m.
    plate_added_mass, plate_damping : ndarray (n,)
        Radiated pressure force on the plate per unit heave: omega^2 A_p + i omega B_p.
    stiffness, mass : float
        Hydrostatic heave stiffness rho g A_wp (N/m) and the hull's mass (kg).
    plate_stiffness : float
        rho g A_plate, N/m (hydrostatic change of the plate's submergence per metre of heave).
    bottom_excitation : ndarray (n, h) complex, bottom_added_mass, bottom_damping,
    bottom_stiffness
        The same integrals over every flat-bottom panel (``Bottom`` dof), for checks.
    attrs : dict
        The file's attributes (provenance).
    """

    name: str
    sha256: str
    omega: np.ndarray
    heading: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    excitation: np.ndarray
    plate_excitation: np.ndarray
    plate_added_mass: np.ndarray
    plate_damping: np.ndarray
    stiffness: float
    mass: float
    plate_stiffness: float
    bottom_excitation: np.ndarray
    bottom_added_mass: np.ndarray
    bottom_damping: np.ndarray
    bottom_stiffness: float
    attrs: dict = field(default_factory=dict)
    convergence: dict = field(default_factory=dict)

    @property
    def draft(self) -> float:
        """Hull draft, m (file attribute)."""
        return float(self.attrs["hull_draft_m"])

    @property
    def plate_area(self) -> float:
        """Plate area, m^2 (sum of the plate's panels)."""
        return float(self.attrs["plate_area_m2"])


def _read(path: Path) -> HydroDatabase:
    db = _read_netcdf3(path)
    if db is not None:
        return db
    try:
        import xarray as xr  # noqa: PLC0415
    except ImportError:  # pragma: no cover - xarray is a core dependency
        raise InputError("hull", "readable: install xarray", str(path)) from None
    try:
        ds = xr.load_dataset(path)
    except (OSError, ValueError) as exc:
        raise InputError("hull", "a NetCDF database written by `wave-ocp hydro` (NETCDF4 "
                         "files need h5netcdf: pip install -e '.[bem]')",
                         f"{path}: {exc}") from None
    try:
        db = _from_dataset(ds, path)
    except InputError:
        raise
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        raise InputError("hull", "a database in the layout `wave-ocp hydro` writes (dofs "
                         "Heave, Plate, Bottom over omega and wave_direction)",
                         f"{path}: {type(exc).__name__} {exc}") from None
    _check_shapes(db, path)
    return db


#: Variable attributes that make xarray decode values (scale, offset, masks, times): a file
#: with any of them on a variable the database uses is read by xarray itself.
_DECODED_ATTRIBUTES = ("scale_factor", "add_offset", "missing_value", "_Unsigned", "calendar",
                       "dtype")
_TIME_UNITS = ("day", "hour", "minute", "second", "millisecond", "microsecond", "nanosecond")


def _read_netcdf3(path: Path) -> HydroDatabase | None:
    """The database of a NETCDF3 file read with scipy alone (about 10 ms; xarray's import
    and dataset operations take about 0.5 s), or None: the file is not NETCDF3, or anything
    in it is not what ``wave-ocp hydro`` writes. Then :func:`_read` reads it with xarray,
    which names what is wrong (the same checks: a file this accepts gives the same database
    there, value for value)."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            magic = fh.read(4)
        if magic[:3] != b"CDF" or magic[3:] not in (b"\x01", b"\x02"):
            return None
        from scipy.io import netcdf_file  # noqa: PLC0415
        with netcdf_file(path, "r", mmap=False) as f:
            raw = {k: (tuple(v.dimensions), np.array(v.data), dict(v._attributes))
                   for k, v in f.variables.items()}
            gattrs = dict(f._attributes)
        return _from_arrays(raw, gattrs, path)
    except Exception:  # noqa: BLE001 - anything unusual: xarray decides and explains
        return None


def _decoded(name: str, raw: dict) -> tuple[tuple[str, ...], np.ndarray]:
    """(dims, values) of variable ``name`` as xarray decodes it: character arrays joined to
    strings; anything xarray would rescale, mask or convert refused (ValueError)."""
    dims, data, attrs = raw[name]
    if data.dtype.kind == "S" and data.dtype.itemsize == 1 and dims:  # a char array
        n = data.shape[-1]
        enc = attrs.get("_Encoding", b"utf-8")
        enc = enc.decode() if isinstance(enc, bytes) else str(enc)
        joined = np.ascontiguousarray(data).view(f"S{n}").reshape(data.shape[:-1])
        return dims[:-1], np.array([b.decode(enc) for b in joined.ravel()],
                                   dtype=object).reshape(joined.shape)
    if any(a in attrs for a in _DECODED_ATTRIBUTES):
        raise ValueError(f"{name}: encoded values")
    units = attrs.get("units", b"")
    units = units.decode() if isinstance(units, bytes) else str(units)
    if any(u in units.lower() for u in _TIME_UNITS):
        raise ValueError(f"{name}: time units")
    fill = attrs.get("_FillValue")
    if fill is not None and not (np.ndim(fill) == 0 and math.isnan(float(fill))):
        raise ValueError(f"{name}: a fill value that is not NaN (xarray masks it)")
    return dims, data.astype(data.dtype.newbyteorder("=")) if data.dtype.kind == "f" else data


def _select(dims: tuple[str, ...], values: np.ndarray, index: dict[str, int]
            ) -> tuple[tuple[str, ...], np.ndarray]:
    """Pick one position along each dimension of ``index``; the others are kept."""
    sl = tuple(index[d] if d in index else slice(None) for d in dims)
    return tuple(d for d in dims if d not in index), values[sl]


def _order(dims: tuple[str, ...], values: np.ndarray, orders: dict[str, np.ndarray]
           ) -> np.ndarray:
    """``values`` reordered along each dimension of ``orders``."""
    for d, o in orders.items():
        if d in dims:
            values = np.take(values, o, axis=dims.index(d))
    return values


def _from_arrays(raw: dict, gattrs: dict, path: Path) -> HydroDatabase | None:
    """:func:`_from_dataset` on the arrays of a NETCDF3 file; None where the file is not
    exactly what ``wave-ocp hydro`` writes (then xarray reads it and names what is wrong)."""
    if any(v not in raw for v in _REQUIRED + ("omega", "wave_direction", "influenced_dof",
                                              "radiating_dof")):
        return None
    dof_dims, dofs_arr = _decoded("influenced_dof", raw)
    rdof_dims, rdofs_arr = _decoded("radiating_dof", raw)
    if dof_dims != ("influenced_dof",) or rdof_dims != ("radiating_dof",):
        return None
    dofs, rdofs = [str(d) for d in dofs_arr], [str(d) for d in rdofs_arr]
    if not {"Heave", "Plate", "Bottom"} <= set(dofs) or len(set(dofs)) != len(dofs) \
            or rdofs.count("Heave") != 1:
        return None
    attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in gattrs.items()}
    attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in attrs.items()}
    _check_attributes(attrs, path)  # an InputError: xarray's reading raises it again
    var = {name: _decoded(name, raw) for name in ("omega", "wave_direction", *_REQUIRED)}
    for name, (_, values) in var.items():  # _check_finite
        if not np.issubdtype(values.dtype, np.number) or values.size == 0 \
                or not np.all(np.isfinite(values)):
            return None
    if var["omega"][0] != ("omega",) or var["wave_direction"][0] != ("wave_direction",) \
            or not np.all(var["omega"][1] > 0):
        return None
    omega_order = np.argsort(var["omega"][1], kind="stable")
    beta = np.mod(var["wave_direction"][1], 2.0 * np.pi)
    keep = np.nonzero(beta <= np.pi + 1e-9)[0]
    head_order = keep[np.argsort(beta[keep])]
    orders = {"omega": omega_order, "wave_direction": head_order}
    heading = np.mod(var["wave_direction"][1][head_order], 2.0 * np.pi)
    if len(heading) < 3 or heading[0] > 1e-9 or abs(heading[-1] - np.pi) > 1e-9:
        return None
    omega = var["omega"][1][omega_order].astype(float)
    if len(omega) < 4 or not np.all(np.diff(omega) > 0):
        return None
    heave = {"radiating_dof": rdofs.index("Heave")}

    def rad(name: str, dof: str) -> np.ndarray:
        dims, v = _select(*var[name], {**heave, "influenced_dof": dofs.index(dof)})
        if dims != ("omega",):
            raise ValueError(name)
        return _order(dims, v, orders).astype(float)

    def exc(dof: str) -> np.ndarray:
        dims, v = var["excitation_force"]
        if "influenced_dof" in dims:
            dims, v = _select(dims, v, {"influenced_dof": dofs.index(dof)})
        return _complex_array(dims, _order(dims, v, orders), raw)

    def stat(name: str, dof: str) -> float:
        dims, v = _select(*var[name], {**heave, "influenced_dof": dofs.index(dof)})
        if dims:
            raise ValueError(name)
        return float(v)

    coords = {d for _, (dims, _, _) in raw.items() for d in dims}
    for _, (_, _, a) in raw.items():
        c = a.get("coordinates", b"")
        coords |= set((c.decode() if isinstance(c, bytes) else str(c)).split())
    conv = {}
    for k in raw:
        if k.startswith("doubling_change_") and k not in coords:
            dims, v = _decoded(k, raw)
            conv[k[len("doubling_change_"):]] = _order(dims, v, orders).astype(float)
    return _assemble(path, attrs, omega, heading, rad, exc, stat, conv)


def _assemble(path: Path, attrs: dict, omega: np.ndarray, heading: np.ndarray, rad, exc, stat,
              conv: dict) -> "HydroDatabase":
    """The :class:`HydroDatabase` of a file from its readers' accessors (the fast reader's and
    xarray's alike): ``rad(var, dof)`` radiation rows, ``exc(dof)`` excitation,
    ``stat(var, dof)`` the static matrices' Heave column."""
    return HydroDatabase(
        name=str(attrs.get("hull", path.stem)), sha256=file_sha256(path), omega=omega,
        heading=heading, added_mass=rad("added_mass", "Heave"),
        damping=rad("radiation_damping", "Heave"), excitation=exc("Heave"),
        plate_excitation=exc("Plate"), plate_added_mass=rad("added_mass", "Plate"),
        plate_damping=rad("radiation_damping", "Plate"),
        stiffness=stat("hydrostatic_stiffness", "Heave"), mass=stat("inertia_matrix", "Heave"),
        plate_stiffness=stat("hydrostatic_stiffness", "Plate"),
        bottom_excitation=exc("Bottom"), bottom_added_mass=rad("added_mass", "Bottom"),
        bottom_damping=rad("radiation_damping", "Bottom"),
        bottom_stiffness=stat("hydrostatic_stiffness", "Bottom"), attrs=attrs,
        convergence=conv)


def _complex_array(dims: tuple[str, ...], values: np.ndarray, raw: dict) -> np.ndarray:
    """:func:`_complex` on arrays: a ``complex`` = [re, im] dimension merged, the result's
    dimensions ending in (omega, wave_direction)."""
    rest = [d for d in dims if d not in ("complex", "omega", "wave_direction")]
    if rest or not {"omega", "wave_direction"} <= set(dims):
        raise ValueError("excitation dimensions")
    order = (["complex"] if "complex" in dims else []) + ["omega", "wave_direction"]
    values = np.transpose(values, [dims.index(d) for d in order])
    if "complex" not in dims:
        return np.asarray(values)
    names = [str(c) for c in _decoded("complex", raw)[1]]
    return np.asarray(values[names.index("re")] + 1j * values[names.index("im")])


def _from_dataset(ds, path: Path) -> HydroDatabase:
    """The database of a loaded dataset, every variable and attribute validated."""
    missing = [v for v in _REQUIRED if v not in ds.variables]
    dofs = [str(d) for d in (ds["influenced_dof"].values if "influenced_dof" in ds.coords
                             else [])]
    if missing or not {"Heave", "Plate", "Bottom"} <= set(dofs):
        raise InputError("hull", "a database with added_mass, radiation_damping, "
                         "excitation_force, hydrostatic_stiffness, inertia_matrix, "
                         "plate_excitation_force, plate_radiation_force and dofs Heave, "
                         "Plate, Bottom", f"{path} (missing {missing or 'dofs'})")
    attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in ds.attrs.items()}
    _check_attributes(attrs, path)
    _check_finite(ds, path)
    ds = ds.assign_coords(influenced_dof=dofs,
                          radiating_dof=[str(d) for d in ds.coords["radiating_dof"].values])
    ds = ds.sortby("omega")
    beta = np.mod(ds["wave_direction"].values, 2.0 * np.pi)
    keep = np.nonzero(beta <= np.pi + 1e-9)[0]
    order = keep[np.argsort(beta[keep])]
    ds = ds.isel(wave_direction=order)
    heading = np.mod(ds["wave_direction"].values, 2.0 * np.pi)
    if len(heading) < 3 or heading[0] > 1e-9 or abs(heading[-1] - np.pi) > 1e-9:
        raise InputError("hull", "a database with wave directions covering 0 to 180 deg",
                         str(path))
    omega = ds["omega"].values.astype(float)
    if len(omega) < 4 or not np.all(np.diff(omega) > 0):
        raise InputError("hull", "a database with >= 4 distinct frequencies", str(path))

    def rad(var: str, dof: str) -> np.ndarray:
        return ds[var].sel(influenced_dof=dof, radiating_dof="Heave").values.astype(float)

    def exc(dof: str) -> np.ndarray:
        return _complex(ds["excitation_force"].sel(influenced_dof=dof)
                        .transpose(..., "omega", "wave_direction"))

    def stat(var: str, dof: str) -> float:
        return float(ds[var].sel(influenced_dof=dof, radiating_dof="Heave"))

    conv = {k[len("doubling_change_"):]: ds[k].values.astype(float) for k in ds.data_vars
            if k.startswith("doubling_change_")}
    return _assemble(path, attrs, omega, heading, rad, exc, stat, conv)


#: Attributes a database must carry: positive finite numbers (m, m, m, m^2, kg/m^3, m/s^2).
REQUIRED_ATTRIBUTES = ("hull_length_m", "hull_beam_m", "hull_draft_m", "plate_area_m2",
                       "rho", "g")
#: Attributes that, when present, must be positive finite numbers (rad/s, kg, m).
OPTIONAL_NUMBERS = ("resolved_omega_max", "mass_kg", "largest_panel_size_m")


def _check_attributes(attrs: dict, path: Path) -> None:
    """Every required attribute present and a positive finite number (a text attribute such
    as rho = "1025" is refused: the file is not what ``wave-ocp hydro`` writes)."""
    for key in REQUIRED_ATTRIBUTES + OPTIONAL_NUMBERS:
        if key not in attrs:
            if key in REQUIRED_ATTRIBUTES:
                raise InputError(f"hull attribute {key}", "given (a database written by "
                                 "`wave-ocp hydro` has it)", f"{path}: missing")
            continue
        v = attrs[key]
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) \
                or not v > 0:
            raise InputError(f"hull attribute {key}", "a positive finite number",
                             f"{path}: {v!r}")


def _check_finite(ds, path: Path) -> None:
    """omega (> 0), wave_direction and every required variable: numbers, all finite."""
    for name in ("omega", "wave_direction", *_REQUIRED):
        if name not in ds.variables:
            raise InputError("hull", f"a database with the variable {name}", str(path))
        values = ds[name].values
        if not np.issubdtype(values.dtype, np.number) or values.size == 0 \
                or not np.all(np.isfinite(values)):
            raise InputError(f"hull variable {name}", "finite numbers (no NaN, no inf)",
                             str(path))
    if not np.all(ds["omega"].values > 0):
        raise InputError("hull variable omega", "> 0 rad/s", str(path))


def _check_shapes(db: HydroDatabase, path: Path) -> None:
    """One value per frequency (n) or per frequency and heading (n x h); positive mass and
    stiffnesses."""
    n, h = db.omega.size, db.heading.size
    for name in ("added_mass", "damping", "plate_added_mass", "plate_damping",
                 "bottom_added_mass", "bottom_damping"):
        if getattr(db, name).shape != (n,):
            raise InputError(f"hull variable {name}", f"one value per frequency ({n})",
                             f"{path}: shape {getattr(db, name).shape}")
    for name in ("excitation", "plate_excitation", "bottom_excitation"):
        if getattr(db, name).shape != (n, h):
            raise InputError(f"hull variable {name}", f"one value per frequency and heading "
                             f"({n} x {h})", f"{path}: shape {getattr(db, name).shape}")
    for name in ("mass", "stiffness", "plate_stiffness"):
        v = getattr(db, name)
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"hull {name}", "a positive finite number", f"{path}: {v}")


def resolved_omega_max(db: HydroDatabase) -> float:
    """Largest frequency the database resolves, rad/s: its ``resolved_omega_max`` attribute
    (a wavelength of eight of its largest panels; :mod:`models.bem_solver`), at most its last
    grid frequency (beyond it the interpolants hold the end value)."""
    return float(min(db.attrs.get("resolved_omega_max", db.omega[-1]), db.omega[-1]))


@lru_cache(maxsize=8)
def _load(path: str, mtime: float) -> HydroDatabase:
    return _read(Path(path))


def load_database(hull: str) -> HydroDatabase:
    """The database of a shipped hull name (``default``, ``box``) or of a ``.nc`` file."""
    path = resolve_path(hull).resolve()
    return _load(str(path), path.stat().st_mtime)


@dataclass(frozen=True, eq=False)
class Interpolants:
    """CasADi Functions of one database, smooth in omega (cubic B-splines through the grid).

    ``radiation(omega_e) -> [A33, B33, A_p, B_p, A_bottom, B_bottom]`` and
    ``excitation(omega, cos_beta) -> [Re X3, Im X3, Re P, Im P, Re X_bottom, Im X_bottom]``
    (Capytaine's convention, per unit wave amplitude). omega is clamped to the grid.
    """

    radiation: ca.Function
    excitation: ca.Function
    omega_min: float
    omega_max: float


def _build_interpolants(db: HydroDatabase) -> Interpolants:
    w, beta = db.omega, db.heading
    rad_cols = [db.added_mass, db.damping, db.plate_added_mass, db.plate_damping,
                db.bottom_added_mass, db.bottom_damping]
    # one B-spline with several outputs per quantity group: one basis evaluation per call
    # (values: the outputs of a grid point contiguous, grid points column-major)
    rad = ca.interpolant("radiation", "bspline", [w],
                         np.column_stack(rad_cols).astype(float).ravel())
    # excitation over (omega, cos beta): a port-starboard symmetric hull's X(beta) is even
    # about beta = 0 and pi, hence smooth in cos beta (and no acos, whose slope is infinite at
    # head seas, enters the model)
    cos_b = np.cos(beta)[::-1]
    exc_cols = []
    for x in (db.excitation, db.plate_excitation, db.bottom_excitation):
        exc_cols += [np.real(x)[:, ::-1], np.imag(x)[:, ::-1]]
    stacked = np.stack([c.ravel(order="F") for c in exc_cols], axis=1)  # (n_w * n_b, 6)
    exc = ca.interpolant("excitation", "bspline", [w, cos_b], stacked.astype(float).ravel())
    we = ca.SX.sym("omega_e")
    wc = ca.fmin(ca.fmax(we, w[0]), w[-1])
    radiation = ca.Function("hydro_radiation", [we], [rad(wc)], ["omega_e"],
                            ["coefficients"])
    om, cb = ca.SX.sym("omega"), ca.SX.sym("cos_beta")
    arg = ca.vertcat(ca.fmin(ca.fmax(om, w[0]), w[-1]), ca.fmin(ca.fmax(cb, -1.0), 1.0))
    excitation = ca.Function("hydro_excitation", [om, cb], [exc(arg)], ["omega", "cos_beta"],
                             ["forces"])
    return Interpolants(radiation, excitation, float(w[0]), float(w[-1]))


def interpolants(db: HydroDatabase) -> Interpolants:
    """The CasADi interpolants of ``db`` (built once per database object)."""
    cached = db.__dict__.get("_interpolants")
    if cached is None:
        cached = _build_interpolants(db)
        db.__dict__["_interpolants"] = cached
    return cached


_SYMBOLIC: dict[tuple, tuple] = {}


def _symbolic_call(db: HydroDatabase, which: str, args: tuple):
    """One call node per (database, argument objects): the heave equation and the plate force
    of one model share the spline evaluations (same Python objects = same expressions)."""
    key = (id(db), which, *(id(a) for a in args))
    hit = _SYMBOLIC.get(key)
    if hit is not None and all(x is y for x, y in zip(hit[0], args)):
        return hit[1]
    if len(_SYMBOLIC) > 64:
        _SYMBOLIC.clear()
    out = getattr(interpolants(db), which)(*args)
    _SYMBOLIC[key] = (args, out)
    return out


def radiation_coefficients(db: HydroDatabase, omega_e):
    """(A33, B33, A_p, B_p, A_bottom, B_bottom) at omega_e; floats or CasADi expressions."""
    if isinstance(omega_e, (ca.SX, ca.MX)):
        out = _symbolic_call(db, "radiation", (omega_e,))
        return tuple(out[i] for i in range(6))
    if np.ndim(omega_e) > 0:  # arrays: one mapped call, arrays of omega_e's shape back
        w = np.asarray(omega_e, float)
        v = np.asarray(interpolants(db).radiation.map(w.size)(w.reshape(1, -1)))
        return tuple(v[i].reshape(w.shape) for i in range(6))
    v = np.asarray(interpolants(db).radiation(omega_e)).ravel()
    return tuple(float(x) for x in v)


def excitation_forces(db: HydroDatabase, omega, cos_beta):
    """(X3, P, X_bottom) per unit amplitude at (omega, cos beta), Capytaine's convention
    (beta = the heading: cos beta = -1 is head seas).

    Numeric inputs give complex numbers; CasADi inputs give ((Re, Im), ...) pairs.
    """
    if isinstance(omega, (ca.SX, ca.MX)) or isinstance(cos_beta, (ca.SX, ca.MX)):
        out = _symbolic_call(db, "excitation", (omega, cos_beta))
        return tuple((out[2 * i], out[2 * i + 1]) for i in range(3))
    if np.ndim(omega) > 0 or np.ndim(cos_beta) > 0:
        w, c = np.broadcast_arrays(np.asarray(omega, float), np.asarray(cos_beta, float))
        v = np.asarray(interpolants(db).excitation.map(w.size)(w.reshape(1, -1),
                                                                c.reshape(1, -1)))
        return tuple((v[2 * i] + 1j * v[2 * i + 1]).reshape(w.shape) for i in range(3))
    v = np.asarray(interpolants(db).excitation(omega, cos_beta)).ravel()
    return tuple(complex(v[2 * i], v[2 * i + 1]) for i in range(3))
