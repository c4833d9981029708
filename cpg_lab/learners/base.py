"""The ask/tell protocol every learner follows, and the factory that builds one from config."""
from __future__ import annotations

import importlib
import math
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Learner(Protocol):
    """Proposes the n outputs y ∈ [0, 1] a CPG decodes, one trial at a time.

    A trial is ask(x) → run the CPG with y → tell(reward). state_dict() is a picklable plain dict
    (numpy arrays, RNG state included) from which load_state_dict() resumes bit for bit.
    """

    n_outputs: int
    n_inputs: int
    trial: int  # trials told so far (the next ask is trial number `trial`)

    def ask(self, x: np.ndarray) -> np.ndarray:
        """The outputs actually used this trial: exploration noise included, clipped to [0, 1]."""

    def greedy(self, x: np.ndarray) -> np.ndarray:
        """The noise-free outputs for input x (no RNG draw, no state change)."""

    def tell(self, reward: float) -> dict[str, float]:
        """Learn from the reward of the last ask; returns diagnostics (td, evaluation, noise, …)."""

    @property
    def noise_amplitude(self) -> float:
        """The exploration noise amplitude the next ask uses."""

    def state_dict(self) -> dict[str, Any]:
        ...

    def load_state_dict(self, state: dict[str, Any]) -> None:
        ...


def checked_reward(reward: float, trial: int) -> float:
    """The reward as a float; a NaN or infinite one stops the run naming the trial (every learner's tell)."""
    reward = float(reward)
    if not math.isfinite(reward):
        raise ValueError(f"tell(): reward at trial {trial} is {reward}; the reward must be "
                         f"finite (check the trial's simulation and the reward scale)")
    return reward


LearnerFactory = Callable[[Any, int, int, int, int], Learner]

# name → "module:attribute" of its factory, imported on first use (cma is an optional dependency).
# A factory takes (learner_cfg, n_outputs, n_inputs, trials, seed); classes expose it as `from_config`.
_REGISTRY: dict[str, str | LearnerFactory] = {
    "actor_critic": "cpg_lab.learners.actor_critic:ActorCritic.from_config",
    "cma_es": "cpg_lab.learners.cma_es:CMAES.from_config",
    "random_search": "cpg_lab.learners.random_search:RandomSearch.from_config",
}


def _resolve(target: str) -> LearnerFactory:
    module, _, attr = target.partition(":")
    obj: Any = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def build_learner(learner_cfg: Any, n_outputs: int, n_inputs: int, trials: int,
                  seed: int) -> Learner:
    """The learner named by learner_cfg.name, for n_outputs units, n_inputs inputs and `trials`."""
    name = learner_cfg.get("name") if hasattr(learner_cfg, "get") else None
    if name not in _REGISTRY:
        raise ValueError(f"learner.name: unknown learner {name!r}; known: {sorted(_REGISTRY)}")
    if not (isinstance(trials, (int, np.integer)) and trials > 0):
        raise ValueError(f"trials must be a positive integer, got {trials!r}")
    factory = _REGISTRY[name]
    if isinstance(factory, str):
        factory = _REGISTRY[name] = _resolve(factory)
    return factory(learner_cfg, int(n_outputs), int(n_inputs), int(trials), int(seed))
