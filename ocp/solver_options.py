"""IPOPT options: the package's defaults and the user's ``OcpConfig.solver_options``, merged in
one function, :func:`ipopt_options`, which every ``nlpsol`` of the package is created with
(through :func:`ocp.ipopt_stop.nlpsol`).

Order of precedence (later wins): :data:`DEFAULTS`, the options the creating code sets for
its problem (iteration limit, tolerance, warm-start pushes, ...), the user's options. So
``solver_options = {"max_iter": 3}`` caps every solve of an optimisation at 3 iterations,
including the polish's, whatever ``OcpConfig.max_iter`` says.

The user's options are validated by :func:`check_solver_options` (at most
:data:`MAX_OPTIONS`): a name is one of :data:`KNOWN_OPTIONS` or any ``ipopt.NAME`` (lower-case
letters, digits and ``_``), never one of :data:`REFUSED_OPTIONS` (options that read or write
files or load libraries); a value is a finite number or a short word. IPOPT itself then checks
the name and the value on a one-variable problem (about 3 ms per option, once per process and
option set); what it refuses is an :class:`~wave_actuator_ocp.models.errors.InputError` naming
the option and quoting IPOPT's range or settings. Names are stored as ``ipopt.NAME``.
"""
from __future__ import annotations

import contextlib
import ctypes
import io
import math
import os
import re
import sys
import tempfile
from functools import lru_cache
from numbers import Integral, Real
from typing import Any, Mapping

from wave_actuator_ocp.models.errors import InputError

#: Options of every IPOPT solver of the package (CasADi's own, then IPOPT's).
DEFAULTS: Mapping[str, Any] = {"print_time": False, "error_on_fail": False,
                               "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive"}
#: Options of CasADi's nlpsol (not IPOPT's) that creating code may set; passed unprefixed.
CASADI_OPTIONS = frozenset({"expand", "print_time", "error_on_fail"})
#: IPOPT options accepted without the ``ipopt.`` prefix (any other needs it).
KNOWN_OPTIONS = frozenset({
    "max_iter", "tol", "acceptable_tol", "acceptable_iter", "acceptable_constr_viol_tol",
    "acceptable_dual_inf_tol", "acceptable_compl_inf_tol", "acceptable_obj_change_tol",
    "constr_viol_tol", "dual_inf_tol", "compl_inf_tol", "max_cpu_time", "max_wall_time",
    "mu_strategy", "mu_oracle", "mu_init", "mu_min", "mu_max", "mu_target",
    "adaptive_mu_globalization", "linear_solver", "hessian_approximation",
    "limited_memory_max_history", "nlp_scaling_method", "nlp_scaling_max_gradient",
    "obj_scaling_factor", "bound_push", "bound_frac", "bound_relax_factor",
    "honor_original_bounds", "warm_start_init_point", "warm_start_bound_push",
    "warm_start_bound_frac", "warm_start_mult_bound_push", "warm_start_slack_bound_push",
    "warm_start_slack_bound_frac", "print_level", "max_soc", "watchdog_shortened_iter_trigger",
    "alpha_for_y", "recalc_y", "fixed_variable_treatment", "expect_infeasible_problem",
    "check_derivatives_for_naninf", "accept_every_trial_step", "max_resto_iter",
    "required_infeasibility_reduction", "start_with_resto", "line_search_method",
    "diverging_iterates_tol", "least_square_init_primal", "least_square_init_duals",
    "mehrotra_algorithm"})
#: IPOPT options refused even as ``ipopt.NAME``: they read or write files, load libraries or
#: print IPOPT's documentation.
REFUSED_OPTIONS = frozenset({
    "output_file", "file_print_level", "file_append", "option_file_name", "hsllib",
    "pardisolib", "print_options_documentation", "print_user_options",
    "print_advanced_options", "print_options_mode"})
MAX_OPTIONS = 64  #: most options in one configuration
_NAME = re.compile(r"[a-z][a-z0-9_]{0,63}")
_WORD = re.compile(r"[A-Za-z0-9_.+-]{1,64}")
_INT = re.compile(r"[+-]?\d{1,18}")
_ALLOWED_NAME = "an IPOPT option: ipopt.NAME or one of max_iter, tol, mu_strategy, ..."


class IpoptOptions(dict):
    """Validated IPOPT options (``ipopt.NAME`` -> number or word), read-only and hashable,
    a plain dict to ``json`` and ``dataclasses.asdict``."""

    def _refuse(self, *args, **kwargs):
        raise TypeError("solver options are read-only; build a new OcpConfig "
                        "(config.with_(solver_options={...}))")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _refuse
    __ior__ = _refuse

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(tuple(sorted(self.items())))

    def __reduce__(self):
        return (IpoptOptions, (dict(self),))


def _value(field: str, v: Any) -> int | float | str:
    """A finite number or a short word (the option's value as IPOPT reads it)."""
    if isinstance(v, bool) or not isinstance(v, (Real, str)):
        raise InputError(field, "a finite number or a word (letters, digits, _.+-)", v)
    if isinstance(v, str):
        if not _WORD.fullmatch(v):
            raise InputError(field, "a finite number or a word (letters, digits, _.+-, at "
                             "most 64)", v)
        return v
    if isinstance(v, Integral):
        return int(v)
    if not math.isfinite(float(v)):
        raise InputError(field, "a finite number or a word", v)
    return float(v)


def _name(field: str, key: Any) -> str:
    """``ipopt.NAME`` for a known bare name or an ``ipopt.NAME``; InputError otherwise."""
    if not isinstance(key, str):
        raise InputError(field, _ALLOWED_NAME, key)
    bare = key[len("ipopt."):] if key.startswith("ipopt.") else key
    if not _NAME.fullmatch(bare) or (bare == key and bare not in KNOWN_OPTIONS):
        raise InputError(f"{field}[{key}]", _ALLOWED_NAME, key)
    if bare in REFUSED_OPTIONS:
        raise InputError(f"{field}[{key}]", "an option that touches no file (not "
                         f"{', '.join(sorted(REFUSED_OPTIONS))})", key)
    return "ipopt." + bare


def check_solver_options(options: Any, field: str = "solver_options") -> IpoptOptions:
    """Validated IPOPT options (module text) under their ``ipopt.NAME`` names, sorted.

    Examples
    --------
    >>> dict(check_solver_options({"max_iter": 3, "ipopt.mu_strategy": "monotone"}))
    {'ipopt.max_iter': 3, 'ipopt.mu_strategy': 'monotone'}
    >>> check_solver_options({"max_iters": 3})
    Traceback (most recent call last):
    ...
    wave_actuator_ocp.models.errors.InputError: solver_options[max_iters]: must be an IPOPT option: ipopt.NAME or one of max_iter, tol, mu_strategy, ... (got 'max_iters')
    """
    if isinstance(options, IpoptOptions):
        return options
    if not isinstance(options, Mapping):
        raise InputError(field, "a table of IPOPT option names and values", options)
    if isinstance(options.get("ipopt"), Mapping):  # TOML's dotted keys: {ipopt = {NAME = v}}
        options = {**{k: v for k, v in options.items() if k != "ipopt"},
                   **{f"ipopt.{k}": v for k, v in options["ipopt"].items()}}
    if len(options) > MAX_OPTIONS:
        raise InputError(field, f"at most {MAX_OPTIONS} options", len(options))
    out: dict[str, int | float | str] = {}
    given: dict[str, Any] = {}  # ipopt.NAME -> the key as given (errors name it)
    for key, v in options.items():
        name = _name(field, key)
        if name in out:
            raise InputError(f"{field}[{key}]", "given once (NAME and ipopt.NAME are one "
                             "option)", key)
        out[name] = _value(f"{field}[{key}]", v)
        given[name] = key
    checked = IpoptOptions(sorted(out.items()))
    if checked:
        refused = _ipopt_refusal(tuple(checked.items()))
        if refused is not None:
            name, allowed, about_name = refused
            raise InputError(f"{field}[{given[name]}]", allowed,
                             given[name] if about_name else checked[name])
    return checked


def parse_assignment(field: str, text: str) -> tuple[str, int | float | str]:
    """``NAME=VALUE`` (command line) -> (NAME, VALUE): an integer, else a float, else the
    word as text (the name and value are checked by :func:`check_solver_options`)."""
    name, eq, raw = str(text).partition("=")
    name, raw = name.strip(), raw.strip()
    if not eq or not name or not raw:
        raise InputError(field, "NAME=VALUE (an IPOPT option, e.g. max_iter=50)", text)
    if _INT.fullmatch(raw):
        return name, int(raw)
    try:
        return name, float(raw)
    except ValueError:
        return name, raw


def ipopt_options(config: Any = None, /, **site: Any) -> dict[str, Any]:
    """The ``nlpsol`` options of one IPOPT solver: :data:`DEFAULTS`, then ``site`` (the
    creating code's options: IPOPT names without the prefix, CasADi's :data:`CASADI_OPTIONS`
    as they are), then the user's options (an ``OcpConfig``'s ``solver_options``, or such a
    mapping; None: none).

    Examples
    --------
    >>> opts = ipopt_options({"max_iter": 3}, max_iter=1000, tol=1e-8)
    >>> opts["ipopt.max_iter"], opts["ipopt.tol"], opts["ipopt.mu_strategy"]
    (3, 1e-08, 'adaptive')
    """
    user = getattr(config, "solver_options", config)
    out = dict(DEFAULTS)
    out.update({k if k in CASADI_OPTIONS else f"ipopt.{k}": v for k, v in site.items()})
    out.update(check_solver_options(user if user is not None else {}))
    return out


def options_key(options: Mapping[str, Any] | None) -> tuple:
    """A hashable key of a set of options (cache keys of created solvers)."""
    return tuple(sorted((options or {}).items()))


# --------------------------------------------------------------------------- IPOPT's own check
def _documented_range(text: str, name: str) -> str:
    """What IPOPT's printed documentation of ``name`` allows (its range or its settings)."""
    bare = name[len("ipopt."):]
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.startswith(f"### {bare} ")), None)
    if start is None:
        return ""
    block = lines[start + 1:start + 40]
    settings = [ln.strip().split(" ", 1)[0] for ln in block if ln.startswith("\t")]
    if settings:
        return "one of " + ", ".join(settings)
    for ln in block:
        m = re.fullmatch(r"\s*(\S+)\s*(<=?)\s*\((\S+)\)\s*(<=?)\s*(\S+)\s*", ln)
        if m:
            lo, op1, _, op2, hi = m.groups()
            return f"a number with {lo} {op1} {bare} {op2} {hi}"
    return ""


def _flush_c_stdout() -> None:
    """Flush the C library's stdout buffer (IPOPT prints through it)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # pragma: no cover - no C library to ask
        pass


def _probe(name: str, value: Any) -> tuple[str, str]:
    """(error text, what IPOPT printed) of one option on a one-variable problem. CasADi
    prints through Python's ``sys.stdout``, IPOPT's C code to file descriptor 1: both are
    captured (nothing of the probe reaches the terminal)."""
    import casadi as ca  # noqa: PLC0415 - only when options are given
    x = ca.SX.sym("x")
    opts = {**DEFAULTS, "ipopt.print_level": 0, name: value}
    sys.stdout.flush()
    saved = os.dup(1)
    err = ""
    text = io.StringIO()
    with tempfile.TemporaryFile(mode="w+b") as cap:
        os.dup2(cap.fileno(), 1)
        try:
            with contextlib.redirect_stdout(text):
                solver = ca.nlpsol("probe", "ipopt", {"x": x, "f": (x - 1.0) ** 2}, opts)
                solver(x0=0.0)
            if solver.stats().get("return_status") == "Invalid_Option":
                err = "Invalid_Option"
        except RuntimeError as exc:
            err = str(exc) or "refused"
        finally:
            _flush_c_stdout()
            os.dup2(saved, 1)
            os.close(saved)
        cap.seek(0)
        printed = cap.read(200_000).decode("utf-8", "replace")
    return err, text.getvalue()[:200_000] + printed


@lru_cache(maxsize=64)
def _ipopt_refusal(items: tuple[tuple[str, Any], ...]) -> tuple[str, str, bool] | None:
    """(name, what is allowed, whether the name itself is refused) of the first option IPOPT
    refuses; None if it takes them all."""
    for name, value in items:
        err, printed = _probe(name, value)
        if not err:
            continue
        if "No such IPOPT option" in err:
            return name, "the name of an IPOPT option (IPOPT has none of this name)", True
        if "type mismatch" in err:
            kind = "a word" if isinstance(value, (int, float)) else "a number"
            return name, f"{kind} (the type of this IPOPT option)", False
        allowed = _documented_range(printed, name)
        if err == "Invalid_Option":
            return name, (allowed or "a setting IPOPT can use here") + " (IPOPT stopped with " \
                "Invalid_Option: e.g. a linear solver it was not built with)", False
        return name, allowed or "a value IPOPT accepts for this option", False
    return None

