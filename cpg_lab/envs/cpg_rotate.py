"""`cpg_lab/CPGRotate-v0`: the paper's formulation as an environment. The action is the CPG's parameter
vector y ∈ [0, 1]^n (the learner's outputs for the configured `cpg`, Sect. 2.2), the observation the
object's 10-element input code (Sect. 2.2.1), one step one 3 s trial, and the reward the trial's reward
exactly as run.py computes it. An episode is one trial: any black-box optimiser can drive it."""
from __future__ import annotations

import math
from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from cpg_lab.app.experiment import prepare_config
from cpg_lab.config.compose import check_command_keys, compose_config
from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import typed_learner
from cpg_lab.cpg.network import CPGNetwork
from cpg_lab.learners.input_code import input_code
from cpg_lab.records import DOF_SLOTS, ROTATION
from cpg_lab.rollout import act
from cpg_lab.sim.engines import make_simulation


def composed(overrides: Sequence[str]):
    """The run's config for these overrides, checked as run.py checks it (ConfigError: one line)."""
    if isinstance(overrides, (str, bytes)) or not all(isinstance(o, str) for o in overrides):
        raise ConfigError(f"overrides={overrides!r}: a list of Hydra overrides, e.g. ['hand=dlr', 'physics=mujoco']")
    overrides = list(overrides)
    check_command_keys(overrides)
    try:
        cfg = compose_config(overrides)
    except Exception as err:  # noqa: BLE001 - Hydra's own message, on one line
        raise ConfigError(one_line(str(err))) from None
    return prepare_config(cfg)


def one_line(message: str) -> str:
    """Hydra's message on one line: its first, and the options it lists for a group (an unknown
    `physics=bullet` names mujoco and pybullet), which its later lines hold."""
    lines = message.splitlines()
    options, listing = [], False
    for line in lines[1:]:
        if line.startswith("Available options"):
            listing = True
        elif listing and line.startswith("\t"):
            options.append(line.strip())
        else:
            listing = False
    return f"{lines[0]}; valid: {', '.join(options)}" if options else lines[0]


def refuse_keywords(env_id: str, unknown: dict, valid: Sequence[str]) -> None:
    """An unknown keyword to `gymnasium.make`, named with the valid ones (ConfigError: one line)."""
    if unknown:
        raise ConfigError(f"{env_id}: no keyword {', '.join(sorted(unknown))}; valid: {', '.join(valid)}")


class CPGRotateEnv(gym.Env):
    """One trial a step: y → the CPG's trajectory (Eqs 3, 9–12) → q_des → the PD-controlled hand on the
    hinged object → the reward (Sect. 2.5, the task's unit). Actions outside [0, 1] are clipped to it,
    as the learners' logistic outputs are; a NaN action is refused with the step that sent it."""

    metadata = {"render_modes": []}

    def __init__(self, overrides: Sequence[str] = (), render_mode: str | None = None, **unknown):
        refuse_keywords("cpg_lab/CPGRotate-v0", unknown, ("overrides", "render_mode"))
        if render_mode is not None:
            raise ConfigError(f"render_mode={render_mode!r}: CPGRotate-v0 draws nothing (use None)")
        self.cfg = composed(overrides)
        self.network = CPGNetwork.from_config(self.cfg.cpg, DOF_SLOTS)
        obj = self.cfg.object
        self.code = input_code(float(obj.size), str(obj.shape), float(typed_learner(self.cfg.learner).input.max_size))
        self.steps, self.dt = int(self.cfg.task.steps), float(self.cfg.controller.control_dt)
        self.action_space = spaces.Box(0.0, 1.0, (self.network.n_outputs,), np.float64)
        self.observation_space = spaces.Box(0.0, 1.0, (len(self.code),), np.float64)
        self.sim = make_simulation(self.cfg)
        self.render_mode = None
        self.trials = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        return self.code.copy(), {}

    def step(self, action):
        y = np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)
        if not np.isfinite(y).all():
            raise ValueError(f"step {self.trials}: the action holds NaN or infinite values ({y.tolist()})")
        y = np.clip(y, 0.0, 1.0)
        _, record = act(self.network, self.sim, y, self.steps, self.dt, sensing="learning")
        reward = self.sim.reward(record)
        if not math.isfinite(reward):
            raise ValueError(f"step {self.trials}: the physics returned a non-finite reward ({reward})")
        self.trials += 1
        info = {ROTATION: record.rotation, **record.contact_fractions(), **self.network.decode(y)}
        return self.code.copy(), float(reward), True, False, info

    def close(self):
        sim, self.sim = getattr(self, "sim", None), None
        if sim is not None:
            sim.close()
