"""Collocation coefficients (Radau IIA or Gauss-Legendre) on the unit interval."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

SCHEMES = ("radau", "legendre")  #: collocation point families (CasADi names)


@dataclass(frozen=True)
class Collocation:
    """``tau`` = [0, tau_1..tau_d]; ``C[r, j]`` = derivative at tau_j of the Lagrange basis r;
    ``D[r]`` = basis r at 1 (end-point extrapolation); ``B[j]`` (j >= 1) = quadrature weights
    on the collocation points (Radau: exact to degree 2d - 2, Gauss-Legendre: 2d - 1), B[0] = 0."""

    degree: int
    scheme: str
    tau: np.ndarray
    C: np.ndarray
    D: np.ndarray
    B: np.ndarray


@lru_cache(maxsize=32)
def collocation(degree: int, scheme: str = "radau") -> Collocation:
    """Coefficients for ``degree`` points of ``scheme`` ('radau' or 'legendre')."""
    tau = np.append(0.0, ca.collocation_points(degree, scheme))
    n = degree + 1
    C = np.zeros((n, n))
    D = np.zeros(n)
    B = np.zeros(n)
    for j in range(n):
        p = np.poly1d([1.0])
        for r in range(n):
            if r != j:
                p *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        D[j] = p(1.0)
        dp = np.polyder(p)
        for r in range(n):
            C[j, r] = dp(tau[r])
    for j in range(1, n):  # interpolatory quadrature on the collocation points only
        q = np.poly1d([1.0])
        for r in range(1, n):
            if r != j:
                q *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        B[j] = np.polyint(q)(1.0)
    return Collocation(degree, scheme, tau, C, D, B)
