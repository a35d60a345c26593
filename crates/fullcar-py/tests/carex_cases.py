"""Ill-conditioned CARE examples in the spirit of CAREX (Abels & Benner 1999),
each a family whose conditioning grows with one parameter and whose
stabilising solution is known in closed form (derived in the docstrings).

Used by ``benches/carex.py`` (accuracy table for BENCHMARKS.md) and by
``test_carex.py`` (accuracy checks). Every case is ``(A, B, Q, R, X_true)``
for ``A'X + XA - X B R^-1 B'X + Q = 0``.
"""

from __future__ import annotations

import numpy as np


def carex_4_1(eps: float):
    r"""CAREX example 4.1: ``A = diag(1, -2)``, ``B = [eps, 0]'``, ``R = 1``,
    ``Q = [[1, 1], [1, 1]]``; the unstable mode becomes uncontrollable as
    ``eps -> 0`` and ``x11 ~ 2 / eps^2`` blows up.

    Entries of the CARE: ``2 x11 - eps^2 x11^2 + 1 = 0``,
    ``-x12 - eps^2 x11 x12 + 1 = 0``, ``-4 x22 - eps^2 x12^2 + 1 = 0``.
    """
    A = np.diag([1.0, -2.0])
    B = np.array([[eps], [0.0]])
    Q = np.ones((2, 2))
    R = np.eye(1)
    e2 = eps * eps
    x11 = (1.0 + np.sqrt(1.0 + e2)) / e2
    x12 = 1.0 / (1.0 + e2 * x11)
    x22 = (1.0 - e2 * x12 * x12) / 4.0
    return A, B, Q, R, np.array([[x11, x12], [x12, x22]])


def cheap_control(eps: float):
    r"""Double integrator ``A = [[0, 1], [0, 0]]``, ``B = [0, 1]'``, ``Q = I``,
    ``R = eps`` (cheap control as ``eps -> 0``, the gain grows like
    ``eps^-3/4``): ``x12 = sqrt(eps)``, ``x22 = sqrt(eps (1 + 2 sqrt(eps)))``,
    ``x11 = sqrt(1 + 2 sqrt(eps))``.
    """
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    Q = np.eye(2)
    R = np.array([[eps]])
    x12 = np.sqrt(eps)
    x22 = np.sqrt(eps * (1.0 + 2.0 * np.sqrt(eps)))
    x11 = np.sqrt(1.0 + 2.0 * np.sqrt(eps))
    return A, B, Q, R, np.array([[x11, x12], [x12, x22]])


def _orthogonal(n: int, seed: int) -> np.ndarray:
    q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def near_axis(eps: float, n: int = 6):
    r"""Hamiltonian eigenvalues near the imaginary axis: ``A = U diag(d) U'``
    with ``d`` small of both signs, ``B = U``, ``R = I``, ``Q = eps I``; the
    equations decouple in ``U``'s coordinates into
    ``2 d x - x^2 + eps = 0``, so ``X = U diag(d + sqrt(d^2 + eps)) U'`` and the
    Hamiltonian eigenvalues are ``+-sqrt(d^2 + eps)``.
    """
    d = 1e-6 * np.linspace(-1.0, 1.0, n)
    U = _orthogonal(n, 1)
    A = U @ np.diag(d) @ U.T
    B = U.copy()
    Q = eps * np.eye(n)
    R = np.eye(n)
    X = U @ np.diag(d + np.sqrt(d * d + eps)) @ U.T
    return A, B, (Q + Q.T) / 2, R, (X + X.T) / 2


def badly_scaled(k: float):
    r"""The double integrator with ``Q = I``, ``R = 1`` (``X0 = [[sqrt 3, 1],
    [1, sqrt 3]]``) in the state ``z = T^-1 x``, ``T = diag(1, 10^k)``:
    ``A = T^-1 A0 T``, ``B = T^-1 B0``, ``Q = T Q0 T``, ``X = T X0 T``.
    """
    t = np.array([1.0, 10.0 ** k])
    A0 = np.array([[0.0, 1.0], [0.0, 0.0]])
    B0 = np.array([[0.0], [1.0]])
    X0 = np.array([[np.sqrt(3.0), 1.0], [1.0, np.sqrt(3.0)]])
    A = A0 * t[None, :] / t[:, None]
    B = B0 / t[:, None]
    Q = np.diag(t * t)
    X = X0 * t[:, None] * t[None, :]
    return A, B, Q, np.eye(1), X


#: ``(family name, parameter name, function, parameter values)``.
FAMILIES = [
    ("carex-4.1", "eps", carex_4_1, [1.0, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]),
    ("cheap-control", "r", cheap_control, [1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14, 1e-16]),
    ("near-axis", "q", near_axis, [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14, 1e-16]),
    ("badly-scaled", "k", badly_scaled, [0, 2, 4, 6, 8, 10, 12]),
]


def residual(A, B, Q, R, X) -> float:
    """Relative CARE residual ``||Res||_F / (||A'X|| + ||XA|| + ||X G X|| + ||Q||)``."""
    G = B @ np.linalg.solve(R, B.T)
    t1, t2, t3 = A.T @ X, X @ A, X @ G @ X
    return float(np.linalg.norm(t1 + t2 - t3 + Q) / (np.linalg.norm(t1) + np.linalg.norm(t2) + np.linalg.norm(t3) + np.linalg.norm(Q)))


def rel_error(X, X_true) -> float:
    """``||X - X_true||_F / ||X_true||_F``."""
    return float(np.linalg.norm(X - X_true) / np.linalg.norm(X_true))
