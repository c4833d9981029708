"""Matrix products whose last bits do not depend on the CPU (docs/physics.md, "Determinism").

numpy's ``@`` and ``dot`` call OpenBLAS, which picks its kernel by processor family; kernels round
differently, and the learning loop grows a last-bit difference into another run. ``np.einsum``
without ``optimize`` sums in numpy's own loops, built for the baseline instruction set and the same on
every x86-64 CPU. The products here are small (a trial's 300 × 8 × 4 at most): ~20 µs a trial more.
"""
from __future__ import annotations

import numpy as np


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for 2-D a (n, k) and b (k, m)."""
    return np.einsum("ik,km->im", a, b)


def matvec(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """a @ x for 2-D a (n, k) and 1-D x (k)."""
    return np.einsum("ik,k->i", a, x)


def vecdot(a: np.ndarray, x: np.ndarray) -> float:
    """a · x for 1-D a and x, as a float."""
    return float(np.einsum("k,k->", a, x))
