"""The paper's actor-critic (Section 2.2): logistic actor units (Eqs 1-3, 8), linear critic (Eqs 6-7).

Experts and selector are one logistic layer of n_outputs units: the same Eqs 1-3 and 8 hold for
every unit, and the CPG network decides which unit means what (ν, R, …, gate).
"""
from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from cpg_lab import exact
from cpg_lab.config.schema import ActorCriticConfig, typed_learner
from cpg_lab.learners.base import checked_reward

_DISTRIBUTIONS = ("uniform", "normal", "zeros")


# ---------------------------------------------------------------------- the equations
def logistic(pa: np.ndarray) -> np.ndarray:
    """y_j = 1 / (1 + e^(−PA_j)) (Eq 1)."""
    return 1.0 / (1.0 + np.exp(-pa))


def actor_output(weights: np.ndarray, x: np.ndarray) -> np.ndarray:
    """y = σ(W x): PA_j = Σ_i w_ji x_i (Eq 2) through Eq 1. weights (n_outputs, n_inputs)."""
    return logistic(exact.matvec(weights, x))


def explore(y: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """y^N = clip(y + N, 0, 1) (Eq 3); the clipped value is the one used and learnt from."""
    return np.clip(y + noise, 0.0, 1.0)


def evaluation(critic_weights: np.ndarray, x: np.ndarray) -> float:
    """E = Σ_i w_i x_i (Eq 6)."""
    return exact.vecdot(critic_weights, x)


def critic_update(critic_weights: np.ndarray, x: np.ndarray, td: float, eta: float) -> np.ndarray:
    """w_i + Δw_i with Δw_i = η_E TD x_i (Eq 7); TD = R − E."""
    return critic_weights + eta * td * x


def actor_update(weights: np.ndarray, x: np.ndarray, y: np.ndarray, y_noisy: np.ndarray,
                 td: float, eta: float) -> np.ndarray:
    """w_ji + Δw_ji with Δw_ji = η_A TD (y_j^N − y_j) y_j (1 − y_j) x_i (Eq 8)."""
    return weights + eta * td * np.outer((y_noisy - y) * y * (1.0 - y), x)


def noise_amplitude_at(trial: int, trials: int, start: float, end: float,
                       anneal_fraction: float) -> float:
    """n for trial (0-based): linear from start at trial 0 to end at anneal_fraction·trials, then end."""
    horizon = anneal_fraction * trials
    if horizon <= 0 or trial >= horizon:
        return float(end)
    return float(start + (end - start) * (trial / horizon))


def initial_weights(rng: np.random.Generator, shape: tuple[int, ...], distribution: str,
                    scale: float) -> np.ndarray:
    """uniform: U[−scale, scale]; normal: N(0, scale²); zeros."""
    if distribution == "uniform":
        return rng.uniform(-scale, scale, size=shape)
    if distribution == "normal":
        return rng.normal(0.0, scale, size=shape)
    return np.zeros(shape)


# ---------------------------------------------------------------------- config validation
def _positive(value: Any, key: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"learner.{key} must be > 0, got {value}; set a positive value")
    return value


_DEFAULTS = ActorCriticConfig()


class ActorCritic:
    """ask/tell actor-critic over n_outputs logistic units and n_inputs inputs (see module doc)."""

    name = "actor_critic"

    def __init__(self, n_outputs: int, n_inputs: int, trials: int, seed: int, *,
                 eta_actor: float = _DEFAULTS.eta_actor, eta_critic: float = _DEFAULTS.eta_critic,
                 noise_start: float = _DEFAULTS.noise.start, noise_end: float = _DEFAULTS.noise.end,
                 anneal_fraction: float = _DEFAULTS.noise.anneal_fraction,
                 actor_init: tuple[str, float] = (_DEFAULTS.init.actor.distribution,
                                                  _DEFAULTS.init.actor.scale),
                 critic_init: tuple[str, float] = (_DEFAULTS.init.critic.distribution,
                                                   _DEFAULTS.init.critic.scale),
                 bias: bool = _DEFAULTS.bias) -> None:
        """Keyword defaults: ActorCriticConfig (cpg_lab/config/schema.py), the one place they are set."""
        if n_outputs <= 0 or n_inputs <= 0:
            raise ValueError(f"n_outputs and n_inputs must be > 0, got {n_outputs}, {n_inputs}")
        self.eta_actor = _positive(eta_actor, "eta_actor")
        self.eta_critic = _positive(eta_critic, "eta_critic")
        for key, value in (("noise.start", noise_start), ("noise.end", noise_end)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"learner.{key} must be >= 0, got {value}")
        if not 0 <= anneal_fraction <= 1:
            raise ValueError(f"learner.noise.anneal_fraction must be in [0, 1], got {anneal_fraction}")
        for key, (dist, scale) in (("init.actor", actor_init), ("init.critic", critic_init)):
            if dist not in _DISTRIBUTIONS:
                raise ValueError(f"learner.{key}.distribution must be one of {_DISTRIBUTIONS}, "
                                 f"got {dist!r}")
            if not (math.isfinite(scale) and scale >= 0):
                raise ValueError(f"learner.{key}.scale must be >= 0, got {scale}")
        self.n_outputs, self.n_inputs, self.trials = int(n_outputs), int(n_inputs), int(trials)
        self.noise_start, self.noise_end = float(noise_start), float(noise_end)
        self.anneal_fraction = float(anneal_fraction)
        self.bias = bool(bias)
        n_weights = self.n_inputs + (1 if self.bias else 0)
        # One PCG64 stream: actor weights, then critic weights, then one noise vector per ask.
        self._rng = np.random.default_rng(int(seed))
        self.actor_weights = initial_weights(self._rng, (self.n_outputs, n_weights), *actor_init)
        self.critic_weights = initial_weights(self._rng, (n_weights,), *critic_init)
        self.trial = 0
        self._pending: dict[str, np.ndarray] | None = None

    @classmethod
    def from_config(cls, cfg: Any, n_outputs: int, n_inputs: int, trials: int,
                    seed: int) -> "ActorCritic":
        """Build from a learner node (ActorCriticConfig); the run seed is offset by `seed_offset`."""
        c = typed_learner(cfg)
        return cls(n_outputs, n_inputs, trials, int(seed) + c.seed_offset,
                   eta_actor=c.eta_actor, eta_critic=c.eta_critic,
                   noise_start=c.noise.start, noise_end=c.noise.end,
                   anneal_fraction=c.noise.anneal_fraction,
                   actor_init=(c.init.actor.distribution, c.init.actor.scale),
                   critic_init=(c.init.critic.distribution, c.init.critic.scale),
                   bias=c.bias)

    # ------------------------------------------------------------------ ask / tell
    def _input(self, x: Any) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_inputs,):
            raise ValueError(f"input x must have shape ({self.n_inputs},), got {x.shape}")
        return np.append(x, 1.0) if self.bias else x

    @property
    def noise_amplitude(self) -> float:
        """n of N ~ U[−n, n] for the next ask (the schedule at trial `self.trial`)."""
        return noise_amplitude_at(self.trial, self.trials, self.noise_start, self.noise_end,
                                  self.anneal_fraction)

    def greedy(self, x: Any) -> np.ndarray:
        """y = σ(W x) (Eqs 1-2), noise-free."""
        return actor_output(self.actor_weights, self._input(x))

    def ask(self, x: Any) -> np.ndarray:
        """y^N = clip(σ(W x) + N, 0, 1), N ~ U[−n, n] per unit (Eq 3). One ask per tell."""
        if self._pending is not None:
            raise RuntimeError(f"ask() called twice without tell() at trial {self.trial}")
        xb = self._input(x)
        y = actor_output(self.actor_weights, xb)
        n = self.noise_amplitude
        noise = n * (2.0 * self._rng.random(self.n_outputs) - 1.0)
        y_noisy = explore(y, noise)
        self._pending = {"x": xb, "y": y, "y_noisy": y_noisy}
        return y_noisy.copy()

    def tell(self, reward: float) -> dict[str, float]:
        """TD = R − E (Eq 6); critic by Eq 7, actor by Eq 8, both with that TD."""
        if self._pending is None:
            raise RuntimeError(f"tell() without ask() at trial {self.trial}")
        reward = checked_reward(reward, self.trial)
        p = self._pending
        e = evaluation(self.critic_weights, p["x"])
        td = reward - e
        noise = self.noise_amplitude
        self.critic_weights = critic_update(self.critic_weights, p["x"], td, self.eta_critic)
        self.actor_weights = actor_update(self.actor_weights, p["x"], p["y"], p["y_noisy"], td,
                                          self.eta_actor)
        told = self.trial
        self.trial += 1
        self._pending = None
        return {"trial": told, "reward": reward, "td": td, "evaluation": e, "noise": noise}

    # ------------------------------------------------------------------ checkpointing
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit (plain dict: numpy arrays, ints, RNG state)."""
        return {
            "name": self.name,
            "n_outputs": self.n_outputs,
            "n_inputs": self.n_inputs,
            "trials": self.trials,
            "bias": self.bias,
            "trial": self.trial,
            "actor_weights": self.actor_weights.copy(),
            "critic_weights": self.critic_weights.copy(),
            "pending": None if self._pending is None
            else {k: v.copy() for k, v in self._pending.items()},
            "rng": copy.deepcopy(self._rng.bit_generator.state),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore a state_dict() exactly; the learner's shape must match."""
        for key in ("name", "n_outputs", "n_inputs", "trials", "bias"):
            if state.get(key) != getattr(self, key):
                raise ValueError(f"checkpoint {key}={state.get(key)!r} does not match this "
                                 f"learner's {getattr(self, key)!r}")
        self.trial = int(state["trial"])
        self.actor_weights = np.array(state["actor_weights"], dtype=float)
        self.critic_weights = np.array(state["critic_weights"], dtype=float)
        pending = state["pending"]
        self._pending = None if pending is None else {k: np.array(v) for k, v in pending.items()}
        self._rng.bit_generator.state = copy.deepcopy(state["rng"])
