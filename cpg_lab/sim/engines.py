"""The physics engines behind one protocol (cpg_lab/sim/engine.py, docs/architecture.md), chosen by
`physics.engine`, and the trial runner above them (cpg_lab/sim/simulation.py).

Both are built from the same Scene (cpg_lab/model/scene.py: conf/hand, conf/object, conf/controller);
each engine's own values live in its conf/physics/ file. A value of the other engine's is refused in
one line, so a run never silently ignores a setting. An engine's module is imported only when it is
chosen: a MuJoCo run needs no PyBullet, a PyBullet run no MuJoCo.
"""
from __future__ import annotations

from dataclasses import fields

from omegaconf import OmegaConf

from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import PhysicsConfig

ENGINES = ("pybullet", "mujoco")
# MuJoCo's keys of the physics node: every field but the engine's name (null under PyBullet).
MUJOCO_KEYS = tuple(f.name for f in fields(PhysicsConfig) if f.name != "engine")
# PyBullet's own keys in other nodes: conf/physics/mujoco.yaml sets them to 0 ("not used").
PYBULLET_KEYS = ("hand.substeps", "controller.solver_iterations")


def check_physics(cfg) -> str:
    """The engine's name, once the physics node agrees with it (ConfigError otherwise)."""
    engine = OmegaConf.select(cfg, "physics.engine", default="pybullet")
    if engine not in ENGINES:
        raise ConfigError(f"physics.engine={engine!r}: use one of {', '.join(ENGINES)} (physics=NAME, conf/physics/)")
    physics = cfg.physics if "physics" in cfg else {}
    if engine == "pybullet":
        for key in MUJOCO_KEYS:
            if physics.get(key) is not None:
                raise ConfigError(f"physics.{key}={physics.get(key)} is MuJoCo's (conf/physics/mujoco.yaml), "
                                  f"not used by PyBullet: drop it, or run with physics=mujoco")
        return engine
    for key in PYBULLET_KEYS:
        value = OmegaConf.select(cfg, key)
        if value != 0:
            raise ConfigError(f"{key}={value} is PyBullet's, not used by MuJoCo (its step is physics.timestep): "
                              f"drop it, or run with physics=pybullet")
    for key in MUJOCO_KEYS:
        if physics.get(key) is None:
            raise ConfigError(f"physics.{key} is not set: physics=mujoco needs every key of conf/physics/mujoco.yaml")
    return engine


def make_engine(cfg, gui: bool = False):
    """The configured engine, built from the config; `gui` opens its picture's scene in PyBullet's window."""
    if check_physics(cfg) == "mujoco":
        try:
            from cpg_lab.sim.mujoco_engine import MujocoEngine
        except ImportError as err:
            raise ConfigError(f"physics=mujoco: MuJoCo is not installed ({err}): pip install -e \".[mujoco]\"") from None
        return MujocoEngine.of(cfg, gui=gui)
    try:
        from cpg_lab.sim.pybullet_engine import PyBulletEngine
    except ImportError as err:
        raise ConfigError(f"physics=pybullet: PyBullet is not installed ({err}): pip install pybullet") from None
    return PyBulletEngine.of(cfg, gui=gui)


def make_simulation(cfg, gui: bool = False):
    """The trial runner (cpg_lab/sim/simulation.py) on the configured engine."""
    from cpg_lab.sim.simulation import Simulation
    return Simulation(make_engine(cfg, gui))
