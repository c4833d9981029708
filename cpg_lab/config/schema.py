"""Structured-config schemas: every config group's keys, types and defaults, in one place.

conf/config.yaml starts from `run_schema`, which types the hand, object, controller, task and
curriculum nodes, so a wrong type in any of their files or overrides fails when the config is
composed. The cpg and learner nodes take one of several shapes (a CPG's experts; each learner its
own keys), so they are typed here too (`CpgConfig`, `LEARNER_SCHEMAS`) and applied by `typed`
where they are used. `unknown_key` walks a composed config against all of these: a key no schema
has — a typo, or a `+key=...` addition — is refused in one line naming it and the allowed keys
(docs/app.md, "Errors"). Value checks that types cannot express (a size ≤ 0, a range with
min ≥ max) live with the component that uses the value, raised as ConfigError before any trial.
"""
from __future__ import annotations

import os
import typing
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any, Mapping, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import II, MISSING, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from cpg_lab.config.errors import ConfigError


@dataclass
class DofConfig:
    name: str = MISSING  # the paper's name of the DOF on this hand (FE_I, AA_I, FE_T, O_T, AA_T)
    joint: str = MISSING  # the URDF joint it drives
    range_deg: list[float] = field(default_factory=lambda: [0.0, 90.0])
    kp: float = MISSING  # the paper's gain; multiplied by controller.gain_scale
    kd: float = MISSING


@dataclass
class CouplingConfig:
    joint: str = MISSING  # the slave joint
    master: str = MISSING
    ratio: float = 1.0  # slave angle = ratio · master angle


@dataclass
class ThumbConfig:
    opposition: str = "active"  # active: ROT_T drives the opposition joint; fixed: opposition held
    fixed_opposition_deg: float = 0.0  # where a fixed opposition is held
    rotation_dofs: dict[str, DofConfig] = field(default_factory=dict)  # keys: active, fixed


@dataclass
class HandConfig:
    name: str = MISSING
    urdf: str = MISSING  # relative to the project root, or absolute
    scale: float = 1.0  # uniform geometric scale of the hand (lengths, radii, joint origins)
    scale_mass: bool = True  # with scale ≠ 1: mass × scale³, inertia × scale⁵ (same density)
    dofs: dict[str, DofConfig] = field(default_factory=dict)  # slots FE_I, AA_I, FE_T
    thumb: ThumbConfig = field(default_factory=ThumbConfig)
    couplings: list[CouplingConfig] = field(default_factory=list)
    start_deg: dict[str, float] = field(default_factory=dict)  # joint → angle; unlisted joints at 0
    finger_links: dict[str, list[str]] = field(default_factory=dict)  # index/thumb → links that count as that finger
    tips: dict[str, str] = field(default_factory=dict)  # index/thumb → fingertip frame link
    friction: float = 1.0
    object_anchor: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # hand frame, scales with the hand
    object_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # × object radius, added to the anchor
    # How the model PyBullet loads is simplified (docs/physics.md, "the faster physics"); the defaults
    # here are the unsimplified model, conf/hand/*.yaml choose.
    held_as: str = "motor"  # held joints: fixed (frozen into the model) | motor (position motors)
    collision_shape: str = "cylinder_sphere"  # finger links: capsule | cylinder_sphere (as the URDF has them)
    unreachable_links: list[str] = field(default_factory=list)  # links never tested against the object


@dataclass
class ObjectConfig:
    name: str = MISSING
    shape: str = MISSING  # sphere | cylinder | cube
    size: float = MISSING  # radius (cube: edge), m
    height: Optional[float] = None  # cylinder height along the hinge; None: 2 × radius
    mass: Optional[float] = None  # kg; None: from density
    density: float = 500.0  # kg/m³ (not in the paper)
    friction: float = 1.0
    hinge_friction: float = 0.0  # N·m, Coulomb: the hinge's velocity motor at target 0 with this force; 0 free
    hinge_damping: float = 0.0  # N·m·s/rad, viscous (explicit; dt·c/I ≤ 0.5, docs/physics.md); 0 free


@dataclass
class ControllerConfig:
    """The PD law of Eq 13 (cpg_lab/model/controller.py), the one controller."""
    control_dt: float = 0.01  # s, one step of the CPG trajectory (the paper's integration step)
    gain_scale: float = 1e-3  # the paper's Kp, Kd read as N·mm/rad (docs/physics.md)
    armature_factor: float = 100.0  # link inertia × this: a reflected motor inertia (docs/physics.md)
    gravity_compensation: bool = True
    gravity: list[float] = field(default_factory=lambda: [0.0, 0.0, -9.81])
    max_joint_velocity: float = 90.0  # rad/s; above it the physics is called diverged (Bullet clamps at 100)
    max_range_excursion_deg: float = 10.0  # a DOF this far past its range: diverged too


@dataclass
class TaskConfig:
    direction: int = 0  # 0: |net rotation|; +1 / −1: signed, that way counts
    reward_unit: str = "turn"  # rad | turn (rotation / 2π) | rad_per_s (rotation / trial duration): docs/cpg_and_learner.md
    reward_scale: float = 1.0  # a fixed constant on top of the unit
    steps: int = 300  # control steps per trial


@dataclass
class PyBulletConfig:
    """PyBullet's own settings (conf/physics/pybullet.yaml; docs/physics.md): its step is
    controller.control_dt / substeps[hand], its constraint solver runs solver_iterations."""
    substeps: dict[str, int] = MISSING  # hand name → physics steps per control period
    solver_iterations: int = 50


@dataclass
class MujocoConfig:
    """MuJoCo's own settings (conf/physics/mujoco.yaml; docs/physics.md, "MuJoCo")."""
    timestep: dict[str, float] = MISSING  # hand name → s, the physics step (divides control_dt)
    integrator: str = MISSING  # Euler | implicit | implicitfast | RK4
    solver: str = MISSING  # Newton | CG | PGS
    iterations: int = MISSING  # constraint solver iterations
    ls_iterations: int = MISSING  # line-search iterations
    tolerance: float = MISSING  # solver tolerance
    cone: str = MISSING  # pyramidal | elliptic friction cone
    impratio: float = MISSING  # frictional-to-normal impedance ratio
    solref: list[float] = MISSING  # contact [time constant s, damping ratio]
    solimp: list[float] = MISSING  # contact impedance [d0, dwidth, width m, midpoint, power]
    equality_solref: list[float] = MISSING  # couplings and held joints, [time constant s, damping ratio]
    equality_solimp: list[float] = MISSING  # their impedance [d0, dwidth, width, midpoint, power]
    limit_solref: list[float] = MISSING  # the joints' range limits, [time constant s, damping ratio]
    hinge_friction_solref: list[float] = MISSING  # the object hinge's friction loss, [time constant s, damping ratio]
    hinge_friction_solimp: list[float] = MISSING  # its impedance [d0, dwidth, width, midpoint, power]


ENGINES = ("pybullet", "mujoco")   # physics.engine's values; each engine's settings are physics.<engine>


@dataclass
class PhysicsConfig:
    """The engine (conf/physics/): `pybullet` (the default) or `mujoco`, and that engine's own settings
    under its name; the other engine's node stays None, and one given is refused (cpg_lab/sim/engines.py)."""
    engine: str = "pybullet"
    pybullet: Optional[PyBulletConfig] = None
    mujoco: Optional[MujocoConfig] = None


@dataclass
class CurriculumConfig:
    """Learning across objects: one network trained on several (docs/app.md). Empty: cfg.object only."""
    objects: dict[str, ObjectConfig] = field(default_factory=dict)  # name → object; trials draw uniformly
    held_out: Optional[str] = None  # one of `objects`, never trained on, evaluated with the rest


# ---------------------------------------------------------------------- cpg (docs/cpg_and_learner.md)
# A learned value is a range [lo, hi] the learner's output maps onto, a fixed one a number, and an
# omitted one (None) takes `ranges` / `constants`: so nu, R, C and phi are typed Any.
@dataclass
class CpgOscillatorConfig:
    drives: list[str] = MISSING  # the DOF slots this oscillator drives
    R: Any = None  # amplitude: [lo, hi] learned, a number fixed, None: ranges.R
    C: Any = None  # centre: likewise, None: ranges.C


@dataclass
class CpgCouplingConfig:
    between: list[str] = MISSING  # two oscillators of the same expert
    phi: Any = None  # phase lag φ_ij (rad): [lo, hi] learned, a number fixed, None: ranges.phi
    w: Optional[float] = None  # coupling weight; None: constants.w


@dataclass
class CpgExpertConfig:
    nu: Any = None  # frequency ν (Hz): [lo, hi] learned, a number fixed, None: ranges.nu
    oscillators: dict[str, CpgOscillatorConfig] = field(default_factory=dict)
    couplings: list[CpgCouplingConfig] = field(default_factory=list)


@dataclass
class CpgConstants:
    a: float = 20.0  # Appendix 7.2
    b: float = 20.0
    w: float = 1.0


@dataclass
class CpgRanges:  # Appendix 7.2 (ν in Hz, φ in rad)
    nu: list[float] = field(default_factory=lambda: [0.0, 6.0])
    R: list[float] = field(default_factory=lambda: [0.0, 1.0])
    C: list[float] = field(default_factory=lambda: [0.0, 2.0])
    phi: list[float] = field(default_factory=lambda: [-3.0, 3.0])


@dataclass
class CpgConfig:
    name: str = MISSING
    selector: bool = False  # true: a selector gates the experts' outs (Eqs 4-5)
    shared_frequency: Optional[str] = None  # None: each expert its own ν; an expert's name: its ν drives all
    initial_phase: str = "zero"  # zero: θ starts at 0 | locked: θ starts at the desired phase offsets
    constants: CpgConstants = field(default_factory=CpgConstants)
    ranges: CpgRanges = field(default_factory=CpgRanges)
    experts: dict[str, CpgExpertConfig] = field(default_factory=dict)


# ---------------------------------------------------------------------- learners (docs/cpg_and_learner.md)
@dataclass
class NoiseConfig:
    """Eq 3: N ~ U[−n, n] per unit, n linear from start to end over the first anneal_fraction of
    the trials, then constant."""
    start: float = 0.5
    end: float = 0.05
    anneal_fraction: float = 0.6


@dataclass
class WeightInit:
    distribution: str = "uniform"  # uniform U[−scale, scale] | normal N(0, scale²) | zeros
    scale: float = 0.1


@dataclass
class InitConfig:
    """Initial weights (the paper: "initially random")."""
    actor: WeightInit = field(default_factory=WeightInit)
    critic: WeightInit = field(default_factory=lambda: WeightInit("zeros", 0.0))


@dataclass
class InputCodeConfig:
    """The learner's input x (Section 2.2.1): a thermometer code of the object's size, and its shape."""
    max_size: float = 0.036  # m: the size that turns all eight units of the size code on (the largest object)


@dataclass
class LearnerConfig:
    """What every learner's node has (each learner's schema adds its own keys)."""
    name: str = MISSING
    seed_offset: int = 0  # the learner's random numbers come from a generator seeded with run seed + seed_offset
    input: InputCodeConfig = field(default_factory=InputCodeConfig)  # the code x it proposes from


@dataclass
class ActorCriticConfig(LearnerConfig):
    """The paper's actor-critic (Section 2.2, Appendix 7.2)."""
    name: str = "actor_critic"
    eta_actor: float = 0.1  # η_A, Eq 8 (> 0)
    eta_critic: float = 0.1  # η_E, Eq 7 (> 0)
    bias: bool = False  # the paper's Eq 2 has no bias input; true appends a constant 1 to x
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    init: InitConfig = field(default_factory=InitConfig)


@dataclass
class CmaEsConfig(LearnerConfig):
    """CMA-ES (the `cma` package) over the outputs y in [0, 1]."""
    name: str = "cma_es"
    x0: Any = 0.5  # the initial mean: one number for every output, or a list of n_outputs, in [0, 1]
    sigma0: float = 0.25  # the initial step size σ (> 0), about a quarter of the [0, 1] range
    popsize: Any = None  # candidates per generation, an integer ≥ 2 (the learner checks it); None: cma's 4 + floor(3 ln n)
    options: dict[str, Any] = field(default_factory=dict)  # further cma.CMAOptions (not those the learner sets)


@dataclass
class RandomSearchConfig(LearnerConfig):
    """Pure random search: y ~ U[0, 1]^n every trial."""
    name: str = "random_search"


LEARNER_SCHEMAS: dict[str, type] = {"actor_critic": ActorCriticConfig, "cma_es": CmaEsConfig,
                                    "random_search": RandomSearchConfig}


@dataclass
class PathsConfig:
    root_dir: str = MISSING  # conf/paths/default.yaml: the folder run.py was started from
    output_dir: str = MISSING  # where runs/ and multirun/ go


@dataclass
class TensorBoardLoggerConfig:
    """logger=tensorboard: event files in the run folder (docs/app.md, "Watching runs as they learn")."""
    every: int = 1  # a point every N trials (and at every evaluation and the last trial)
    flush_secs: float = 10.0  # how stale a live curve may be; every checkpoint flushes as well


@dataclass
class MlflowLoggerConfig:
    """logger=mlflow: a run per job in an MLflow tracking store (docs/app.md, "Watching runs as they learn")."""
    tracking_uri: Optional[str] = None  # null: a folder store mlruns/ beside paths.output_dir; a path (/…, ./…); http://…
    experiment: str = II("experiment_name")  # the MLflow experiment the run goes into
    every: int = II("log_every")  # a point every N trials (and at every evaluation and the last): the store costs per value
    artifacts: bool = False  # at the end, also the run folder's files (not its checkpoint) as the run's artifacts
    timeout_s: float = 5.0  # a tracking server that does not answer within it is one line at start


@dataclass
class LoggerConfig:
    """Where a run streams its trials as it learns (conf/logger/): none, or any of these. Presentation
    only: it names no folder and decides no number."""
    tensorboard: Optional[TensorBoardLoggerConfig] = None
    mlflow: Optional[MlflowLoggerConfig] = None


@dataclass
class RunConfig:
    """The top-level keys of conf/config.yaml."""
    hand: HandConfig = field(default_factory=HandConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    cpg: Any = MISSING  # a CpgConfig (typed where used: its experts differ per CPG)
    learner: Any = MISSING  # one of LEARNER_SCHEMAS, by its name
    paths: PathsConfig = field(default_factory=PathsConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    experiment_name: str = "default"
    seed: int = 0
    trials: int = 5000
    checkpoint_every: int = 250
    rollout_trials: list[int] = field(default_factory=lambda: [0, -1])  # noise-free rollouts at these trials (−1: the last)
    eval_every: int = 0  # also a noise-free evaluation reward every N trials (0: only at the rollouts)
    final_fraction: float = 0.05  # "reward at the end of learning": mean over this last fraction
    overwrite: bool = False  # re-run a finished run in place (otherwise it is skipped)
    progress: str = "auto"  # auto | bar | log | none
    log_every: int = 100


def run_id(override_dirname: str) -> str:
    """A run folder's name: its overrides ('defaults' for none), '/' kept out of it."""
    return override_dirname.replace("/", "_") or "defaults"


def register_configs() -> None:
    """The top-level schema types every group node, so the group files need no schema of their own;
    and the resolvers conf/ uses (`${cwd:}`, `${run_id:...}`)."""
    store = ConfigStore.instance()
    store.store(name="run_schema", node=RunConfig)
    for name, schema in LEARNER_SCHEMAS.items():  # conf/learner/NAME.yaml starts from schema/learner/NAME
        store.store(group="schema/learner", name=name, node=schema)
    if not OmegaConf.has_resolver("run_id"):
        OmegaConf.register_new_resolver("run_id", run_id)
        OmegaConf.register_new_resolver("cwd", os.getcwd)


def with_defaults(cfg) -> Any:
    """A (saved) run config on the schema: keys it lacks take their defaults, the learner's too, so a
    run made before a key existed can still be rebuilt (e.g. to replay it) and every key reads the same way."""
    saved = OmegaConf.to_container(cfg, resolve=False) if OmegaConf.is_config(cfg) else cfg
    full = OmegaConf.merge(OmegaConf.structured(RunConfig), saved)
    if OmegaConf.select(full, "learner.name", default=None) in LEARNER_SCHEMAS:
        full.learner = OmegaConf.merge(OmegaConf.structured(learner_schema(full.learner)), full.learner)
    return full


# ---------------------------------------------------------------------- unknown keys, typed nodes
def learner_schema(learner_cfg: Any) -> type:
    """The schema of a learner node, chosen by its `name`."""
    name = learner_cfg.get("name") if isinstance(learner_cfg, Mapping) or hasattr(learner_cfg, "get") else None
    if name not in LEARNER_SCHEMAS:
        raise ConfigError(f"learner.name: unknown learner {name!r}; known: {sorted(LEARNER_SCHEMAS)}")
    return LEARNER_SCHEMAS[name]


def _group_schema(path: str, value: Any) -> Any:
    """The schema of the nodes RunConfig types as Any."""
    return {"cpg": CpgConfig, "learner": learner_schema(value) if path == "learner" else None}.get(path)


def _unknown(value: Any, schema: Any, path: str) -> tuple[str, list[str]] | None:
    """The first key of `value` (plain containers) that `schema` has no field for: (path, allowed)."""
    if typing.get_origin(schema) is typing.Union:  # Optional[X]
        schema = next(a for a in typing.get_args(schema) if a is not type(None))
    if is_dataclass(schema):
        if not isinstance(value, Mapping):
            return None  # a wrong type: the typed merge names it
        hints = typing.get_type_hints(schema)
        for key, sub in value.items():
            sub_path = f"{path}.{key}" if path else str(key)
            if key not in hints:
                return sub_path, [f.name for f in fields(schema)]
            sub_schema = _group_schema(sub_path, sub) if schema is RunConfig else None
            found = _unknown(sub, sub_schema or hints[key], sub_path)
            if found:
                return found
    elif typing.get_origin(schema) is dict and isinstance(value, Mapping):
        element = typing.get_args(schema)[1]
        for key, sub in value.items():
            found = _unknown(sub, element, f"{path}.{key}")
            if found:
                return found
    elif typing.get_origin(schema) is list and isinstance(value, (list, tuple)):
        element = typing.get_args(schema)[0]
        for i, sub in enumerate(value):
            found = _unknown(sub, element, f"{path}[{i}]")
            if found:
                return found
    return None


def _plain(cfg: Any) -> Any:
    return OmegaConf.to_container(cfg, resolve=False) if OmegaConf.is_config(cfg) else cfg


def check_keys(cfg: Any, schema: Any = RunConfig, path: str = "") -> None:
    """Refuse a key that `schema` (by default the whole run's: RunConfig with its cpg and learner
    schemas) does not have, in one line: the key and the allowed ones."""
    found = _unknown(_plain(cfg), schema, path)
    if found:
        key, allowed = found
        raise ConfigError(f"{key}: no such key (allowed here: {', '.join(allowed)}); fix its spelling")


def typed(schema: type, cfg: Any, path: str) -> Any:
    """`cfg` (a node at `path`) on `schema`: unknown keys refused, types checked, defaults filled."""
    check_keys(cfg, schema, path)
    try:
        return OmegaConf.merge(OmegaConf.structured(schema), cfg)
    except OmegaConfBaseException as err:
        key = f"{path}.{err.full_key}" if getattr(err, "full_key", None) else path
        message = str(err).splitlines()[0]
        raise ConfigError(f"{key}: {message}") from None


def typed_learner(learner_cfg: Any) -> Any:
    """A learner node on its schema (LEARNER_SCHEMAS by `name`), defaults filled."""
    return typed(learner_schema(learner_cfg), learner_cfg, "learner")


def typed_cpg(cpg_cfg: Any) -> Any:
    """A cpg node on CpgConfig, defaults filled."""
    return typed(CpgConfig, cpg_cfg, "cpg")
