"""Pure random search on the ask/tell protocol: the floor any learner should beat.

Every trial proposes y ~ U[0, 1]^n, independent of everything told so far; greedy(x) is the best
proposal so far for input code x (the first of equals), 0.5 everywhere before any reward for x.
"""
from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from cpg_lab.config.schema import typed_learner
from cpg_lab.learners.base import checked_reward


class RandomSearch:
    """ask: a fresh uniform sample in [0, 1]^n; tell: keep it if it beats the best for this x."""

    name = "random_search"

    def __init__(self, n_outputs: int, n_inputs: int, trials: int, seed: int) -> None:
        if n_outputs <= 0 or n_inputs <= 0:
            raise ValueError(f"n_outputs and n_inputs must be > 0, got {n_outputs}, {n_inputs}")
        self.n_outputs, self.n_inputs, self.trials = int(n_outputs), int(n_inputs), int(trials)
        self._rng = np.random.default_rng(int(seed))   # one PCG64 stream: one vector per ask
        self._codes: list[np.ndarray] = []            # input codes in order of first tell
        self._best_y: list[np.ndarray] = []
        self._best_reward: list[float] = []
        self._pending: dict[str, np.ndarray] | None = None
        self.trial = 0

    @classmethod
    def from_config(cls, cfg: Any, n_outputs: int, n_inputs: int, trials: int,
                    seed: int) -> "RandomSearch":
        """Build from a learner node (RandomSearchConfig); the run seed is offset by `seed_offset`."""
        return cls(n_outputs, n_inputs, trials, int(seed) + typed_learner(cfg).seed_offset)

    def _input(self, x: Any) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_inputs,):
            raise ValueError(f"input x must have shape ({self.n_inputs},), got {x.shape}")
        return x

    def _index(self, x: np.ndarray) -> int | None:
        for k, code in enumerate(self._codes):
            if np.array_equal(code, x):
                return k
        return None

    @property
    def noise_amplitude(self) -> float:
        """0.5: the half-width of U[0, 1] about its centre (the sampling never narrows)."""
        return 0.5

    def greedy(self, x: Any) -> np.ndarray:
        """The best proposal so far for x; 0.5 everywhere before any reward for x."""
        k = self._index(self._input(x))
        return np.full(self.n_outputs, 0.5) if k is None else self._best_y[k].copy()

    def ask(self, x: Any) -> np.ndarray:
        """y ~ U[0, 1]^n (one draw of n numbers from the learner's stream)."""
        if self._pending is not None:
            raise RuntimeError(f"ask() called twice without tell() at trial {self.trial}")
        xi = self._input(x)
        y = self._rng.random(self.n_outputs)
        self._pending = {"x": xi.copy(), "y": y}
        return y.copy()

    def tell(self, reward: float) -> dict[str, float]:
        """evaluation = the best reward so far for x before this trial (NaN at its first trial),
        td = reward − evaluation (> 0 exactly when this proposal becomes the greedy one)."""
        if self._pending is None:
            raise RuntimeError(f"tell() without ask() at trial {self.trial}")
        reward = checked_reward(reward, self.trial)
        p = self._pending
        k = self._index(p["x"])
        if k is None:
            self._codes.append(p["x"])
            self._best_y.append(p["y"])
            self._best_reward.append(reward)
            best = math.nan
        else:
            best = self._best_reward[k]
            if reward > best:
                self._best_y[k], self._best_reward[k] = p["y"], reward
        told = self.trial
        self.trial += 1
        self._pending = None
        return {"trial": told, "reward": reward, "td": reward - best, "evaluation": best,
                "noise": 0.5}

    # ------------------------------------------------------------------ checkpointing
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit (plain dict: numpy arrays, floats, RNG state)."""
        return {
            "name": self.name, "n_outputs": self.n_outputs, "n_inputs": self.n_inputs,
            "trials": self.trials, "trial": self.trial,
            "codes": [c.copy() for c in self._codes],
            "best_y": [y.copy() for y in self._best_y],
            "best_reward": list(self._best_reward),
            "pending": None if self._pending is None
            else {k: v.copy() for k, v in self._pending.items()},
            "rng": copy.deepcopy(self._rng.bit_generator.state),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore a state_dict() exactly; the learner's shape must match."""
        for key in ("name", "n_outputs", "n_inputs", "trials"):
            if state.get(key) != getattr(self, key):
                raise ValueError(f"checkpoint {key}={state.get(key)!r} does not match this "
                                 f"learner's {getattr(self, key)!r}")
        self.trial = int(state["trial"])
        self._codes = [np.array(c, dtype=float) for c in state["codes"]]
        self._best_y = [np.array(y, dtype=float) for y in state["best_y"]]
        self._best_reward = [float(r) for r in state["best_reward"]]
        pending = state["pending"]
        self._pending = None if pending is None else {k: np.array(v) for k, v in pending.items()}
        self._rng.bit_generator.state = copy.deepcopy(state["rng"])
