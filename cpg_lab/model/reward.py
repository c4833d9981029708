"""The reward: the object's net rotation, normalised (Sect. 2: "the rotation angle of the object is
normalized and used as reward signal"), in one of the readings docs/cpg_and_learner.md names."""
from __future__ import annotations

import math

from cpg_lab.config.errors import ConfigError

# task.reward_unit → what the rotation (rad) is divided by, given the trial's duration (s).
REWARD_UNITS = {
    "rad": lambda duration: 1.0,
    "turn": lambda duration: 2 * math.pi,
    "rad_per_s": lambda duration: duration,
}


def reward_divisor(unit: str, trial_duration: float) -> float:
    """The unit's divisor of the rotation: 1 (rad), 2π (turns), the trial's duration in s (rad/s)."""
    if unit not in REWARD_UNITS:
        raise ConfigError(f"task.reward_unit={unit!r}: use one of {', '.join(REWARD_UNITS)}")
    return float(REWARD_UNITS[unit](trial_duration))


def reward_of_rotation(rotation: float, direction: int, divisor: float, scale: float) -> float:
    """R = scale · counted rotation / divisor; counted is |rotation| (direction 0) or direction · rotation."""
    counted = abs(rotation) if direction == 0 else direction * rotation
    return float(scale * (counted / divisor))
