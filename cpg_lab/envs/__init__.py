"""The hands and objects as Gymnasium environments (docs/envs.md), registered on import:

    import gymnasium, cpg_lab.envs
    env = gymnasium.make("cpg_lab/CPGRotate-v0", overrides=["hand=dlr", "object=cube_large"])

Each is composed from conf/ as run.py composes a run, from a list of Hydra overrides, so every
config-only ablation applies to it."""
from __future__ import annotations

from gymnasium.envs.registration import register, registry

CPG_ROTATE = "cpg_lab/CPGRotate-v0"

if CPG_ROTATE not in registry:
    register(id=CPG_ROTATE, entry_point="cpg_lab.envs.cpg_rotate:CPGRotateEnv")

HAND_ROTATE = "cpg_lab/HandRotate-v0"

if HAND_ROTATE not in registry:
    register(id=HAND_ROTATE, entry_point="cpg_lab.envs.hand_rotate:HandRotateEnv")
