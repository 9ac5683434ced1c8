"""A sea's components summed at one point (t, x), compiled: the irregular forcing's inner loop.

The whole-tank irregular simulator asks for the forcing at every stage of every step: a sum
over the N components (about 750 for 20 minutes of sea) of weights times sin and cos of the
phases theta_j = omega_j t - k_j cos(beta) x + phi_j. Through numpy that costs about 25 us a
point, most of it in the 2N sines and cosines. Here the sum is a small C function compiled
once per machine (:func:`simulation.compiled.shared_library`); its sines and cosines come
from a base point (t_b, x_b), where they are evaluated exactly, by rotation through the
phase increments d_j = omega_j (t - t_b) - k_j cos(beta) (x - x_b): sin and cos of d_j are
their Taylor polynomials to d^17 and d^18, whose remainders are below 1e-17 for
|d_j| <= :data:`MAX_INCREMENT` rad. A point whose bound max_j |d_j| exceeds it becomes the
new base. Where no compiler is available the caller keeps its numpy sum (same numbers to
rounding).
"""
from __future__ import annotations

import ctypes
import subprocess

import numpy as np

from .compiled import c_compiler, shared_library

#: Most weight rows (P M) a kernel call sums (the C side's R_MAX).
R_MAX = 64
#: Largest phase increment (rad) from the base point taken by rotation; beyond it the point
#: becomes the base (its sines and cosines evaluated exactly).
MAX_INCREMENT = 1.0

_SOURCE = r"""
#include <math.h>

/* Taylor coefficients of sin d / d and cos d in q = d^2: (-1)^k / (2k+1)! and (-1)^k / (2k)! */
#define S1 (-1.0 / 6.0)
#define S2 (1.0 / 120.0)
#define S3 (-1.0 / 5040.0)
#define S4 (1.0 / 362880.0)
#define S5 (-1.0 / 39916800.0)
#define S6 (1.0 / 6227020800.0)
#define S7 (-1.0 / 1307674368000.0)
#define S8 (1.0 / 355687428096000.0)
#define C1 (-1.0 / 2.0)
#define C2 (1.0 / 24.0)
#define C3 (-1.0 / 720.0)
#define C4 (1.0 / 40320.0)
#define C5 (-1.0 / 3628800.0)
#define C6 (1.0 / 479001600.0)
#define C7 (-1.0 / 87178291200.0)
#define C8 (1.0 / 20922789888000.0)
#define C9 (-1.0 / 6402373705728000.0)

#define R_MAX 64

/* dims: n components, R rows (R <= R_MAX) in P blocks of M = R / P.  arrays: w, kc, phi (n);
   G (n x 2R: R sine weights, then R cosine weights of component j); base (4n + 2: sin, cos at
   the base, t_b, x_b, then room for the point's sin and cos). io: t, x, wmax, kcmax, dmax, u,
   scale in; out from io[7]: the M values scale * sum_k u^k block_k (blocks summed in u's
   powers, Horner). Returns 1 if the point became the base, -1 if R is too large. */
int sea_point(const long long *dims, double *const *arrays, double *io)
{
    const long long n = dims[0], R = dims[1], P = dims[2], M = R / P;
    const double *restrict w = arrays[0], *restrict kc = arrays[1], *restrict phi = arrays[2];
    const double *restrict G = arrays[3];
    double *restrict sb = arrays[4], *restrict cb = arrays[4] + n;
    double *restrict tb = arrays[4] + 2 * n;
    double *restrict sp = arrays[4] + 2 * n + 2, *restrict cp = arrays[4] + 3 * n + 2;
    const double t = io[0], x = io[1], u = io[5], scale = io[6];
    double acc[R_MAX];
    double dt = t - tb[0], dx = x - tb[1];
    int rebased = 0;
    if (R > R_MAX) return -1;
    if (!(io[2] * fabs(dt) + io[3] * fabs(dx) <= io[4])) {
        for (long long j = 0; j < n; ++j) {
            const double th = w[j] * t - kc[j] * x + phi[j];
            sb[j] = sin(th);
            cb[j] = cos(th);
        }
        tb[0] = t;
        tb[1] = x;
        dt = 0.0;
        dx = 0.0;
        rebased = 1;
    }
    for (long long j = 0; j < n; ++j) {
        const double d = w[j] * dt - kc[j] * dx, q = d * d;
        const double sd = d * (1.0 + q * (S1 + q * (S2 + q * (S3 + q * (S4 + q * (S5 + q * (S6
                          + q * (S7 + q * S8))))))));
        const double cd = 1.0 + q * (C1 + q * (C2 + q * (C3 + q * (C4 + q * (C5 + q * (C6
                          + q * (C7 + q * (C8 + q * C9))))))));
        sp[j] = sb[j] * cd + cb[j] * sd;
        cp[j] = cb[j] * cd - sb[j] * sd;
    }
    for (long long r = 0; r < R; ++r) acc[r] = 0.0;
    for (long long j = 0; j < n; ++j) {
        const double s = sp[j], c = cp[j];
        const double *restrict g = G + j * 2 * R;
        for (long long r = 0; r < R; ++r) acc[r] += g[r] * s + g[R + r] * c;
    }
    for (long long m = 0; m < M; ++m) {
        double v = acc[(P - 1) * M + m];
        for (long long k = P - 2; k >= 0; --k) v = v * u + acc[k * M + m];
        io[7 + m] = scale * v;
    }
    return rebased;
}
"""


def _library() -> ctypes.CDLL | None:
    cc = c_compiler()
    if cc is None:
        return None
    try:
        dll = shared_library("sea_point", _SOURCE, cc, ("-O3",))
        fn = dll.sea_point
    except (OSError, subprocess.SubprocessError, AttributeError):  # no build: numpy sums
        return None
    fn.argtypes = [ctypes.c_void_p] * 3
    fn.restype = ctypes.c_int
    return fn


_FN: list = []


def _kernel():
    if not _FN:
        _FN.append(_library())
    return _FN[0]


class SeaPoint:
    """scale * sum_k u^k sum_j (G_k[j, :] sin theta_j + H_k[j, :] cos theta_j) at one (t, x),
    compiled (module text).

    Parameters
    ----------
    omega, kc, phase : (n,) arrays
        Components' frequencies (rad/s), wavenumbers times the cosine of their direction to
        the boat's course (rad/m) and phases (rad).
    sine, cosine : (P, M, n) arrays
        Weights of each component's sine and cosine in each of the M outputs, for each power
        u^0 .. u^(P-1) of the polynomial variable u.

    :meth:`available` is False where nothing could be compiled.
    """

    def __init__(self, omega: np.ndarray, kc: np.ndarray, phase: np.ndarray,
                 sine: np.ndarray, cosine: np.ndarray) -> None:
        self.fn = _kernel()
        if self.fn is None:
            raise RuntimeError("no C compiler: the numpy sum is used")
        n = int(np.size(omega))
        p, m = int(sine.shape[0]), int(sine.shape[1])
        if p * m > R_MAX or sine.shape != (p, m, n) or cosine.shape != (p, m, n):
            raise ValueError(f"weights of shape {sine.shape}, {cosine.shape}: (P, M, {n}) "
                             f"with P M <= {R_MAX} expected")
        weights = np.hstack([sine.reshape(p * m, n).T, cosine.reshape(p * m, n).T])
        self._arrays = [np.ascontiguousarray(a, dtype=float) for a in (omega, kc, phase)]
        self._arrays.append(np.ascontiguousarray(weights, dtype=float))
        base = np.zeros(4 * n + 2)
        base[2 * n] = base[2 * n + 1] = np.inf  # no base yet: the first point makes it
        self._arrays.append(base)
        self._dims = np.array([n, p * m, p], dtype=np.longlong)
        self._io = np.zeros(7 + m)
        self._io[2] = float(np.max(np.abs(omega))) if n else 0.0
        self._io[3] = float(np.max(np.abs(kc))) if n else 0.0
        self._io[4] = MAX_INCREMENT
        ptrs = (ctypes.c_void_p * len(self._arrays))(*[a.ctypes.data for a in self._arrays])
        self._ptrs = ptrs
        self._args = (self._dims.ctypes.data, ctypes.cast(ptrs, ctypes.c_void_p),
                      self._io.ctypes.data)
        #: points that became the base (their sines and cosines evaluated exactly)
        self.rebases = 0

    @staticmethod
    def available() -> bool:
        """True where the kernel is compiled (a C compiler, ``WAVE_OCP_NO_JIT`` unset)."""
        return _kernel() is not None

    def __call__(self, t: float, x: float, u: float = 0.0, scale: float = 1.0) -> np.ndarray:
        """The M outputs at time ``t`` (s), distance ``x`` (m) and polynomial variable ``u``,
        times ``scale`` (a new array)."""
        io = self._io
        io[0], io[1], io[5], io[6] = t, x, u, scale
        self.rebases += self.fn(*self._args)
        return io[7:].copy()
