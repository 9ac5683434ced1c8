"""Fast numeric calls of small CasADi Functions inside Python integration loops.

An ODE right-hand side is called thousands of times per simulated period; through CasADi's
Python binding each call costs ~30 us. Here the same Function is generated as C (CasADi's code
generator), compiled once per machine with the system C compiler into a cache directory and
called through ctypes with preallocated buffers (~2 us). Where no compiler is available (or
``WAVE_OCP_NO_JIT=1``), the CasADi Function itself is called: same numbers, only slower.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "wave-actuator-ocp" / "jit"


def _fallback(f: ca.Function) -> Callable[..., np.ndarray]:
    def call(*args: np.ndarray) -> np.ndarray:
        return np.asarray(f(*args), dtype=float).ravel()
    return call


def compile_function(f: ca.Function) -> Callable[..., np.ndarray]:
    """A callable ``g(*dense_inputs) -> first output (1-D array)`` equal to ``f``."""
    cc = c_compiler()
    if cc is None:
        return _fallback(f)
    try:
        return _compiled_call(f, cc)
    except (OSError, subprocess.SubprocessError, AttributeError):
        return _fallback(f)


def shared_library(name: str, code: str, cc: str, flags: tuple[str, ...] = ("-O2",)
                   ) -> ctypes.CDLL:
    """The C source ``code`` compiled with ``cc`` into the cache (once per machine and
    source: the file's name holds a digest of the source, the flags and CasADi's version) and
    loaded. Raises OSError or subprocess.SubprocessError where it cannot be built."""
    key = hashlib.sha256((code + " ".join(flags) + ca.__version__).encode()).hexdigest()[:16]
    cache = _cache_dir()
    lib = cache / f"{name}_{key}.so"
    tag = cache / f"{name}_{key}.so.sha256"  # the library's digest, written after it
    if not _intact(lib, tag):  # missing, or damaged (loading a truncated library crashes)
        cache.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=cache) as tmp:
            src = Path(tmp, f"{name}.c")
            src.write_text(code)
            out = Path(tmp, lib.name)
            subprocess.run([cc, *flags, "-fPIC", "-shared", str(src), "-o", str(out), "-lm"],
                           check=True, capture_output=True, timeout=120)
            digest = Path(tmp, tag.name)
            digest.write_text(_sha256(out))
            os.replace(out, lib)  # atomic: concurrent processes never see half a library
            os.replace(digest, tag)
        if not _intact(lib, tag):
            raise OSError(f"the compiled library {lib} does not match its digest")
    return ctypes.CDLL(str(lib))


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _intact(lib: Path, tag: Path) -> bool:
    """True where ``lib`` exists and its digest is the one ``tag`` holds."""
    try:
        return lib.is_file() and tag.read_text().strip() == _sha256(lib)
    except OSError:
        return False


def c_compiler() -> str | None:
    """The system C compiler, or None where there is none or ``WAVE_OCP_NO_JIT=1``."""
    if os.environ.get("WAVE_OCP_NO_JIT") == "1":
        return None
    return shutil.which("cc") or shutil.which("gcc")


def _compiled_call(f: ca.Function, cc: str) -> Callable[..., np.ndarray]:
    name = f.name()
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", {"casadi_int": "long long int"})
        cg.add(f)
        cg.generate(tmp + os.sep)
        code = Path(tmp, f"{name}.c").read_text()
    dll = shared_library(name, code, cc)
    fn = getattr(dll, name)
    work = getattr(dll, f"{name}_work")
    sz = [ctypes.c_longlong() for _ in range(4)]
    work(*[ctypes.byref(s) for s in sz])
    n_arg, n_res, n_iw, n_w = (max(int(s.value), 1) for s in sz)
    ins = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
    outs = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
    dbl_p = ctypes.POINTER(ctypes.c_double)
    arg = (dbl_p * n_arg)(*[a.ctypes.data_as(dbl_p) for a in ins])
    res = (dbl_p * n_res)(*[r.ctypes.data_as(dbl_p) for r in outs])
    iw = (ctypes.c_longlong * n_iw)()
    w = (ctypes.c_double * n_w)()
    fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
    fn.restype = ctypes.c_int
    arg_p, res_p = ctypes.cast(arg, ctypes.c_void_p), ctypes.cast(res, ctypes.c_void_p)
    iw_p, w_p = ctypes.cast(iw, ctypes.c_void_p), ctypes.cast(w, ctypes.c_void_p)

    lock = threading.Lock()  # the buffers are shared: one call at a time per process thread
    out0 = outs[0]

    if len(ins) == 2:  # (state, parameters): the integrators' right-hand sides, one less loop
        in0, in1 = ins

        def call(x: np.ndarray, p: np.ndarray) -> np.ndarray:
            with lock:
                in0[:] = x
                in1[:] = p
                fn(arg_p, res_p, iw_p, w_p, 0)
                return out0.copy()
    else:
        def call(*args: np.ndarray) -> np.ndarray:
            with lock:
                for buf, a in zip(ins, args):
                    buf[:] = a
                fn(arg_p, res_p, iw_p, w_p, 0)
                return out0.copy()

    call._keepalive = (dll, ins, outs, arg, res, iw, w)  # type: ignore[attr-defined]
    return call


def augmented_rhs(name: str, n_state: int, n_param: int, rhs: Callable, outputs: tuple[str, ...],
                  quadratures: tuple[str, ...]) -> tuple[Callable, Callable]:
    """Compiled (state + quadratures derivative, net plate force) of (xa, packed params).

    ``rhs(x, prm) -> (xdot, y)`` evaluates a model Function on the packed parameters; y is
    ordered as ``outputs``; the quadratures integrate the named outputs exactly.
    """
    xa = ca.SX.sym("xa", n_state + len(quadratures))
    prm = ca.SX.sym("prm", n_param)
    xdot, y = rhs(xa[:n_state], prm)
    q = ca.vertcat(*[y[outputs.index(n)] for n in quadratures])
    f = ca.Function(f"{name}_aug", [xa, prm], [ca.vertcat(xdot, q)])
    fnet = ca.Function(f"{name}_fnet", [xa, prm], [y[outputs.index("F_net")]])
    return compile_function(f), compile_function(fnet)
