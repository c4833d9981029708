"""The physics engines behind one protocol (cpg_lab/sim/engine.py, docs/architecture.md), chosen by
`physics.engine`, and the trial runner above them (cpg_lab/sim/simulation.py).

Both are built from the same Scene (cpg_lab/model/scene.py: conf/hand, conf/object, conf/controller);
each engine's own values live in its conf/physics/ file. A value of the other engine's is refused in
one line, so a run never silently ignores a setting. An engine's module is imported only when it is
chosen: a MuJoCo run needs no PyBullet, a PyBullet run no MuJoCo.
"""
from __future__ import annotations

from omegaconf import OmegaConf

from cpg_lab.config.compose import other_engine_error
from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import ENGINES


def check_physics(cfg) -> str:
    """The engine's name, once the physics node holds that engine's settings and no other's (ConfigError
    otherwise)."""
    engine = OmegaConf.select(cfg, "physics.engine", default="pybullet")
    if engine not in ENGINES:
        raise ConfigError(f"physics.engine={engine!r}: use one of {', '.join(ENGINES)} (physics=NAME, conf/physics/)")
    for other in ENGINES:
        if other != engine and OmegaConf.select(cfg, f"physics.{other}", default=None) is not None:
            raise other_engine_error(other, engine, f"physics.{other}")
    own = OmegaConf.select(cfg, f"physics.{engine}", default=None)
    if own is None:
        raise ConfigError(f"physics.{engine} is not set: physics={engine} composes it (conf/physics/{engine}.yaml)")
    missing = sorted(OmegaConf.missing_keys(own)) if OmegaConf.is_config(own) else []
    if missing:
        raise ConfigError(f"physics.{engine}.{missing[0]} is not set: physics={engine} needs every key of "
                          f"conf/physics/{engine}.yaml")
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
