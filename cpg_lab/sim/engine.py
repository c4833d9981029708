"""What a physics engine does for a trial, and nothing more (docs/architecture.md, "Physics"): built
from a Scene (cpg_lab/model/scene.py), it resets to the start state, runs one control period towards a
row of q_des and returns what it sensed, closes, and may draw a picture. The trial runner
(cpg_lab/sim/simulation.py) does the rest, once for every engine.

A control period's sensed state is returned as a flat row of floats, laid out by the engine's
`Readout`: at four DOFs and 300 steps a trial, an object per step would cost more than MuJoCo's
physics (benchmarks/bench_engines.py)."""
from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, Sequence

import numpy as np

if TYPE_CHECKING:
    from cpg_lab.sim.picture import Picture
    from cpg_lab.model.scene import Scene

SENSING = ("full", "learning")  # what a trial reads besides the law's joints (Engine.reset)


@dataclass(frozen=True)
class Readout:
    """Where each sensed quantity sits in the rows an engine's `step` returns (column indices)."""
    width: int  # the row's length
    q: np.ndarray  # (4,) the DOFs' angles, rad
    qd: np.ndarray  # (4,) their speeds, rad/s
    torque: np.ndarray  # (4,) the law's torque at the period's last physics step, N·m
    force_index: np.ndarray  # normal forces of the index's contacts with the object, summed (N)
    force_thumb: np.ndarray
    angle: int | None = None  # the object's hinge angle, unwrapped (rad); None: read at the end only
    omega: int | None = None  # its angular speed (rad/s)
    tips: np.ndarray | None = None  # (6,) index then thumb fingertip, world frame (m); None: not read


class Engine(Protocol):
    """A physics engine holding one scene. `step_advice` is what a diverged trial's one line asks to
    change (the engine's own step and its knob)."""
    scene: "Scene"
    physics_dt: float  # s
    substeps: int  # physics steps per control period
    step_advice: str

    def reset(self, sensing: str = "full") -> Readout:
        """Back to the start state exactly; what the next `step`s read (`SENSING`), and where."""

    def step(self, q_des: np.ndarray) -> Sequence[float]:
        """One control period towards `q_des` (4,) rad: the state after it, laid out by the Readout (the
        engine's own buffer, maybe: valid until the next step)."""

    def object_angle(self) -> float:
        """The hinge angle now (rad, unwrapped)."""

    def joint_angles(self) -> list[float]:
        """Every movable joint's angle now, in `scene.hand.movable`'s order."""

    def unsound(self, rows: np.ndarray, first: int = 0) -> tuple[np.ndarray, str] | None:
        """Per row, whether the engine itself found the period unsound, and its words for it (None: it
        has no such check); `first` is the trial's period of the first row."""

    def picture(self) -> "Picture":
        """The scene drawn (cpg_lab/sim/picture.py); PictureUnavailable where this engine cannot."""

    def close(self) -> None:
        """Frees what the engine holds; it is not used after."""


class PictureUnavailable(RuntimeError):
    """This engine cannot draw here (one line naming what is missing)."""


@contextlib.contextmanager
def closed_on_failure(owner):
    """`with closed_on_failure(self):` around the rest of a build that has made something to close:
    if the build fails, `owner.close()` closes what it made so far, and the error goes on."""
    try:
        yield
    except BaseException:
        owner.close()
        raise
