"""Coupled phase oscillators of the paper's Section 2.3 (Eqs 9-12), pure numpy.

Every function works on all oscillators of a trial at once: per-oscillator parameters are arrays of
shape (n_osc,), couplings are (n_osc, n_osc) matrices, trajectories are (steps, n_osc).

Integration is explicit Euler at the control step dt, once, at the start of a trial (the trajectory is
open-loop). Row k of a trajectory is the state after k Euler steps, so row 0 is the start state
(θ = r = ṙ = c = ċ = 0 by default: z = 0, the hand straight).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

INITIAL_PHASES = ("zero", "locked")


@lru_cache(maxsize=64)
def _step_response_cached(gain: float, steps: int, dt: float) -> np.ndarray:
    x = np.empty(steps)
    pos, vel = 0.0, 0.0
    for k in range(steps):
        x[k] = pos
        pos, vel = pos + dt * vel, vel + dt * gain * (gain / 4.0 * (1.0 - pos) - vel)
    x.setflags(write=False)
    return x


def step_response(gain: float, steps: int, dt: float) -> np.ndarray:
    """Explicit-Euler solution of ẍ = g (g/4 (1 − x) − ẋ) from x = ẋ = 0, rows k = 0..steps−1.

    This is Eq 10 (g = a) and Eq 12 (g = b) for a unit target. Both equations are linear with a
    constant target, so r_k = R · x_k and c_k = C · x_k exactly solve the Euler recursion for any
    target; the recursion runs once per (gain, steps, dt) and is cached (read-only array).
    With g·dt = 0.2 the Euler map has a double eigenvalue 0.9 > 0: critically damped, no overshoot.
    """
    return _step_response_cached(float(gain), int(steps), float(dt))


def amplitude_trajectory(amplitude: np.ndarray, a: float, steps: int, dt: float) -> np.ndarray:
    """r_i(t) of Eq 10, r̈_i = a (a/4 (R_i − r_i) − ṙ_i), from r = ṙ = 0. Shape (steps, n_osc)."""
    return np.outer(step_response(a, steps, dt), np.asarray(amplitude, dtype=float))


def centre_trajectory(centre: np.ndarray, b: float, steps: int, dt: float) -> np.ndarray:
    """c_i(t) of Eq 12, c̈_i = b (b/4 (C_i − c_i) − ċ_i), from c = ċ = 0. Shape (steps, n_osc)."""
    return np.outer(step_response(b, steps, dt), np.asarray(centre, dtype=float))


def coupling_matrices(n_osc: int, pairs, phase_lags, weights) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric coupling: (phase_lag φ, coupling w), each (n_osc, n_osc).

    pairs[k] = (i, j) couples oscillators i and j with lag phase_lags[k] and strength weights[k]:
    φ_ij = lag, φ_ji = −lag (so at lock θ_j − θ_i = φ_ij), w_ij = w_ji = weight.
    """
    phase_lag = np.zeros((n_osc, n_osc))
    coupling = np.zeros((n_osc, n_osc))
    for (i, j), lag, weight in zip(pairs, phase_lags, weights):
        if i == j:
            raise ValueError(f"an oscillator cannot be coupled to itself (index {i})")
        phase_lag[i, j], phase_lag[j, i] = lag, -lag
        coupling[i, j] = coupling[j, i] = weight
    return phase_lag, coupling


def locked_phases(phase_lag: np.ndarray, coupling: np.ndarray) -> np.ndarray:
    """Initial phases already at the desired offsets: θ_j − θ_i = φ_ij along the coupling graph.

    Walks each connected component breadth-first from its lowest index (θ = 0 there). On a tree
    (all the paper's CPGs) every offset is met; on a cycle whose lags do not sum to zero only the
    spanning tree's are. Uncoupled oscillators start at 0.
    """
    n = phase_lag.shape[0]
    theta = np.zeros(n)
    seen = np.zeros(n, dtype=bool)
    for root in range(n):
        if seen[root]:
            continue
        seen[root] = True
        queue = [root]
        while queue:
            i = queue.pop(0)
            for j in np.flatnonzero(coupling[i] != 0):
                if not seen[j]:
                    seen[j] = True
                    theta[j] = theta[i] + phase_lag[i, j]
                    queue.append(j)
    return theta


def phase_trajectory(nu: np.ndarray, r: np.ndarray, phase_lag: np.ndarray, coupling: np.ndarray,
                     dt: float, theta0: np.ndarray | None = None) -> np.ndarray:
    """θ_i(t) of Eq 9 by explicit Euler: θ̇_i = 2πν_i + Σ_j r_j w_ij sin(θ_j − θ_i − φ_ij).

    r is the amplitude trajectory (steps, n_osc) (Eq 10); row k of θ uses r at row k.
    Couplings are symmetric (w_ji = w_ij, φ_ji = −φ_ij), so each pair needs one sine per step:
    it pulls i by +r_j w sin(·) and j by −r_i w sin(·).
    """
    steps, n = r.shape
    omega = 2.0 * np.pi * np.broadcast_to(np.asarray(nu, dtype=float), (n,))
    theta = np.zeros(n) if theta0 is None else np.asarray(theta0, dtype=float)
    rows, cols = np.nonzero(np.triu(coupling, k=1))
    if rows.size == 0:
        return theta + dt * omega * np.arange(steps)[:, None]
    # The CPGs have at most a handful of oscillators: a plain float loop over the pairs is ~4x
    # faster than per-step numpy calls on arrays that small.
    pairs = [(int(i), int(j), float(phase_lag[i, j]), float(coupling[i, j]))
             for i, j in zip(rows, cols)]
    omega_l, r_l, th = omega.tolist(), r.tolist(), theta.tolist()
    sin, index = math.sin, range(n)
    out = []
    for k in range(steps):
        out.append(th)
        r_k, dth = r_l[k], omega_l[:]
        for i, j, lag, weight in pairs:
            s = weight * sin(th[j] - th[i] - lag)
            dth[i] += r_k[j] * s
            dth[j] -= r_k[i] * s
        th = [th[m] + dt * dth[m] for m in index]
    return np.array(out)


def controlled_variable(r: np.ndarray, c: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """z_i = r_i (c_i + cos θ_i): Eq 11 with the centre c_i in place of its 1 (Section 2.3)."""
    return r * (c + np.cos(theta))


def integrate(nu, amplitude, centre, phase_lag=None, coupling=None, a: float = 20.0,
              b: float = 20.0, steps: int = 300, dt: float = 0.01,
              initial_phase: str = "zero") -> np.ndarray:
    """z (steps, n_osc) of Eqs 9-12 over one trial, all oscillators at once.

    nu (Hz), amplitude R, centre C: (n_osc,). phase_lag φ and coupling w: (n_osc, n_osc), see
    `coupling_matrices` (default: uncoupled). initial_phase 'zero' starts every θ at 0; 'locked'
    starts them at the desired offsets (`locked_phases`). r, ṙ, c, ċ always start at 0.
    """
    amplitude = np.atleast_1d(np.asarray(amplitude, dtype=float))
    n = amplitude.shape[0]
    nu = np.broadcast_to(np.asarray(nu, dtype=float), (n,))
    phase_lag = np.zeros((n, n)) if phase_lag is None else np.asarray(phase_lag, dtype=float)
    coupling = np.zeros((n, n)) if coupling is None else np.asarray(coupling, dtype=float)
    if initial_phase == "zero":
        theta0 = np.zeros(n)
    elif initial_phase == "locked":
        theta0 = locked_phases(phase_lag, coupling)
    else:
        raise ValueError(f"initial_phase must be one of {INITIAL_PHASES}, got {initial_phase!r}")
    r = amplitude_trajectory(amplitude, a, steps, dt)
    c = centre_trajectory(centre, b, steps, dt)
    theta = phase_trajectory(nu, r, phase_lag, coupling, dt, theta0)
    return controlled_variable(r, c, theta)


def out_from_z(z: np.ndarray) -> np.ndarray:
    """out = clip(z, 0, 1): the normalised desired joint angle (docs/cpg_and_learner.md)."""
    return np.clip(z, 0.0, 1.0)


def q_des_from_out(out: np.ndarray, q_min, q_max) -> np.ndarray:
    """q_des = q_min + out · (q_max − q_min), per DOF (last axis) over the DOF's range."""
    q_min = np.asarray(q_min, dtype=float)
    q_max = np.asarray(q_max, dtype=float)
    return q_min + np.asarray(out, dtype=float) * (q_max - q_min)
