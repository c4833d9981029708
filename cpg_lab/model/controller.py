"""The PD law with gravity compensation (Eq 13), as a pure function."""
from __future__ import annotations

from collections.abc import Sequence


def pd_torque(q: Sequence[float], qd: Sequence[float], q_des: Sequence[float], kp: Sequence[float],
              kd: Sequence[float], gravity: Sequence[float]) -> list[float]:
    """T = g(q) + Kp (q_des − q) − Kd q̇  (Eq 13, per DOF; the paper's K_D q̇ term damps, so it is
    written with a minus here). Plain floats: for four DOFs at every physics sub-step, list arithmetic
    is several times cheaper than numpy's per-call overhead."""
    return [g + p * (target - angle) - d * velocity
            for angle, velocity, target, p, d, g in zip(q, qd, q_des, kp, kd, gravity)]
