"""The PD law with gravity compensation (Eq 13), as a pure function."""
from __future__ import annotations

import numpy as np


def pd_torque(q: np.ndarray, qd: np.ndarray, q_des: np.ndarray, kp: np.ndarray, kd: np.ndarray,
              gravity: np.ndarray) -> np.ndarray:
    """T = g(q) + Kp (q_des − q) − Kd q̇  (Eq 13; the paper writes +K_D q̇ with K_D negative definite
    in effect: a damping term opposes the velocity)."""
    return gravity + kp * (q_des - q) - kd * qd
