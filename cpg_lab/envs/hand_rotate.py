"""`cpg_lab/HandRotate-v0`: the task at the joint level, for a policy that sets joint targets directly. The
action sets the four DOF slots' normalised targets at the control rate (100 Hz) through the same PD law
as a trial; the observation holds the DOF angles and speeds, the object's angular speed and the two
fingertips' contacts; an episode is the paper's 300-step trial from the same start state. The step
reward is the increment of the trial's counted rotation in the task's unit, so an episode's return is
the trial's reward exactly (docs/envs.md)."""
from __future__ import annotations

from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from cpg_lab.config.errors import ConfigError
from cpg_lab.envs.cpg_rotate import composed, refuse_keywords
from cpg_lab.records import DOF_SLOTS, FINGERS
from cpg_lab.sim.engines import make_simulation
from cpg_lab.sim.picture import Camera

OBSERVATION = [*(f"q.{s}" for s in DOF_SLOTS), *(f"qd.{s}" for s in DOF_SLOTS), "object_speed",
               *(f"contact.{f}" for f in FINGERS)]  # the observation's elements, in order
VIEW_DISTANCE, VIEW_YAW, VIEW_PITCH = 0.25, 180.0, -50.0  # render(): m from the object, degrees (from above)


class HandRotateEnv(gym.Env):
    """One control period a step. a ∈ [−1, 1]^4 → out = (a + 1) / 2 ∈ [0, 1] → q_des = q_min + out ·
    (q_max − q_min), the CPG's own map (docs/cpg_and_learner.md); actions outside the space are clipped
    to it, a NaN one is refused with the step that sent it. The episode ends (terminated) after the
    trial's steps: the task counts the rotation at 3 s, and nothing is earned after it."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(self, overrides: Sequence[str] = (), render_mode: str | None = None,
                 width: int = 320, height: int = 240, **unknown):
        refuse_keywords("cpg_lab/HandRotate-v0", unknown, ("overrides", "render_mode", "width", "height"))
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError(f"render_mode={render_mode!r}: use None or rgb_array")
        self.cfg = composed(overrides)
        self.sim = make_simulation(self.cfg)
        self.engine, self.hand = self.sim.engine, self.sim.hand
        self.steps = self.sim.steps
        self.action_space = spaces.Box(-1.0, 1.0, (len(DOF_SLOTS),), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (len(OBSERVATION),), np.float32)
        self.render_mode, self.size = render_mode, (int(width), int(height))
        self._picture = None
        self._q_start = np.array([self.hand.start[j] for j in self.hand.dof_joints])
        self.t = None

    def _observation(self, q, qd, omega, contacts) -> np.ndarray:
        return np.concatenate([q, qd, [omega], contacts]).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.out = self.engine.reset("full")
        self.angle0 = self.engine.object_angle()
        self.t, self.counted = 0, 0.0
        self.q, self.contact = self._q_start.copy(), np.zeros(len(FINGERS))
        obs = self._observation(self._q_start, np.zeros(len(DOF_SLOTS)), 0.0, self.contact)
        return obs, {"object_angle": 0.0}

    def step(self, action):
        if self.t is None:
            raise RuntimeError("call reset() before step()")
        if self.t >= self.steps:
            raise RuntimeError(f"the episode ended after {self.steps} steps: call reset()")
        a = np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)
        if not np.isfinite(a).all():
            raise ValueError(f"step {self.t}: the action holds NaN or infinite values ({a.tolist()})")
        q_des = self.hand.out_to_q_des((np.clip(a, -1.0, 1.0) + 1.0) / 2.0)
        out = self.out
        row = np.asarray(self.engine.step(q_des), dtype=float)
        q, qd, angle = row[out.q], row[out.qd], row[out.angle]
        self.sim.check(row[None], q[None], qd[None], np.array([angle]), first=self.t)  # the trial's policy
        contacts = np.array([row[out.force_index].sum() > 0, row[out.force_thumb].sum() > 0], dtype=float)
        omega = float(row[out.omega]) if out.omega is not None else 0.0
        rotation = float(angle - self.angle0)
        counted = self.sim.reward_of(rotation)   # the trial's reward were it to end now
        reward, self.counted = counted - self.counted, counted
        self.t += 1
        self.q, self.contact, self.rotation = q, contacts, rotation
        info = {"object_angle": rotation, "trial_reward": counted}
        return self._observation(q, qd, omega, contacts), float(reward), self.t >= self.steps, False, info

    def render(self):
        """The scene now, (height, width, 3) uint8, through the engine's picture: PyBullet draws its live
        state; another engine's state is posed in the picture's own scene (cpg_lab/sim/picture.py)."""
        if self.render_mode != "rgb_array" or self.t is None:
            return None
        if self._picture is None:
            self._picture = self.sim.picture()
        if self._picture.engine is not self.engine:   # posing a live PyBullet scene would reset its speeds
            contact = int(self.contact[0]) + 2 * int(self.contact[1])
            self._picture.show(dict(zip(DOF_SLOTS, map(float, self.q))), getattr(self, "rotation", 0.0), contact)
        target = tuple(float(v) for v in self.sim.scene.object.position)
        return self._picture.image(Camera(target, VIEW_DISTANCE, VIEW_YAW, VIEW_PITCH), *self.size)

    def close(self):
        sim, self.sim = getattr(self, "sim", None), None
        if sim is not None:
            sim.close()
