"""The animation of a rollout (docs/replay.md): the hand and the object in each
recorded state, seen from the side the hand's fingers touch the object on (camera.py), a
finger in its contact colour while it touches (cpg_lab/sim/picture.py), over the rollout's contact
timeline and object angle with a cursor at the moment shown (timeline.py), and the
run's name, the trial and its reward above.

The picture is drawn from the record (each DOF's angle, the object's angle, the contact state), by the
simulation the run's engine builds (cpg_lab/sim/engines.py). `animate_record` (the notebook's) skips
with one printed line where the physics cannot be built or draw.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from cpg_lab.records import CONTACT, DOF_SLOTS, FINGERS, OBJECT_ANGLE, TIME, control_step, dof_column
from cpg_lab.model.objects import ANGLE_ZERO_RGBA, OBJECT_RGBA, QUARTER_TURN_RGBA
from cpg_lab.sim.picture import BASE_RGBA, CONTACT_RGBA, FINGER_RGBA, touching

from cpg_lab.names import FINGER_COLOURS, cpg_label, hand_label

from .camera import rollout_camera
from .timeline import draw_layout
from .video import write_animation

MIN_SIZE = (640, 480)
READOUT_PX = 13  # the moment's line of text over the picture
CURSOR = (30, 30, 30)


@dataclass(frozen=True)
class AnimationOptions:
    """Frame size (px), every `stride`-th control step a frame, played at `speed` × real time; the
    camera of the hand's view (camera.py), with `yaw`, `pitch` (degrees) and `distance` (m)
    in its place where given."""
    width: int = 800
    height: int = 600
    stride: int = 3
    speed: float = 1.0
    yaw: float | None = None
    pitch: float | None = None
    distance: float | None = None

    def problem(self) -> str | None:
        """Why these options cannot make an animation, or None."""
        if self.width < MIN_SIZE[0] or self.height < MIN_SIZE[1]:
            return f"frame size {self.width}×{self.height}: at least {MIN_SIZE[0]}×{MIN_SIZE[1]}"
        if self.stride < 1:
            return f"stride {self.stride}: at least 1 (every step)"
        if not self.speed > 0:
            return f"speed {self.speed}: must be > 0"
        if self.distance is not None and not self.distance > 0:
            return f"distance {self.distance}: must be > 0 (m)"
        return None

    def fps(self, dt: float) -> float:
        return self.speed / (self.stride * dt)


def frame_steps(n_steps: int, stride: int) -> np.ndarray:
    """The steps shown, one a frame: 0, stride, 2·stride, … (so ⌈n_steps / stride⌉ frames)."""
    return np.arange(0, n_steps, max(int(stride), 1))


REWARD_UNITS = {"rad": "rad", "turn": "turns", "rad_per_s": "rad/s"}


def caption(cfg, run_name: str, trial: int, reward: float) -> tuple[str, str]:
    """(title, subtitle): the run's name; its hand, object, CPG, seed, the trial and its reward."""
    task = cfg.task
    unit = REWARD_UNITS.get(str(task.reward_unit), str(task.reward_unit))
    scale = "" if float(task.reward_scale) == 1.0 else f" × {float(task.reward_scale):g}"
    return run_name, (f"{hand_label(cfg.hand.name)} · {cfg.object.name} · {cpg_label(cfg.cpg.name)} · "
                      f"seed {cfg.seed} — noise-free rollout of trial {trial}: reward {reward:.3g} {unit}{scale}")


def _shades(rgb, n: int = 24) -> np.ndarray:
    """A colour as the CPU renderer shades it: k · colour, from dim to a little past full."""
    return np.clip(np.outer(np.linspace(0.3, 1.12, n), np.asarray(rgb[:3]) * 255), 0, 255)


@functools.lru_cache(maxsize=1)
def frame_palette() -> np.ndarray:
    """The GIF's 256 colours: greys (the background, text, lines) and each colour the scene and the
    timeline draw in, in the shades the renderer gives them."""
    from matplotlib.colors import to_rgb
    scene = [FINGER_RGBA, BASE_RGBA, *CONTACT_RGBA.values(), OBJECT_RGBA, ANGLE_ZERO_RGBA, QUARTER_TURN_RGBA]
    greys = np.repeat(np.linspace(0, 255, 40)[:, None], 3, axis=1)
    timeline = np.array([to_rgb(c) for c in FINGER_COLOURS.values()]) * 255
    colours = np.concatenate([greys, timeline, *[_shades(c) for c in scene]])
    return np.round(colours).astype(np.uint8)[:256]


@functools.lru_cache(maxsize=1)
def _font():
    from matplotlib import font_manager
    from PIL import ImageFont
    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), READOUT_PX)


def _compose(layout, picture: np.ndarray, x: int, y: int, text: str) -> np.ndarray:
    """A frame: the still part, the picture in its place, the cursor at x (a dot at y on the angle), the text."""
    from PIL import Image, ImageDraw
    frame = layout.background.copy()
    left, top, right, bottom = layout.picture
    frame[top:bottom, left:right] = picture
    im = Image.fromarray(frame)
    draw = ImageDraw.Draw(im)
    draw.line([(x, layout.cursor_top), (x, layout.cursor_bottom)], fill=CURSOR, width=2)
    draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=CURSOR)
    draw.text((left + 10, top + 6), text, fill=CURSOR, font=_font())
    return np.asarray(im)


@dataclass(frozen=True)
class RolloutStates:
    """A rollout's record as arrays, one entry a step: time (s), object angle (rad), contact state,
    and each DOF slot's angle (rad)."""
    t: np.ndarray
    angle: np.ndarray
    contact: np.ndarray
    q: dict[str, np.ndarray]

    @classmethod
    def of(cls, rollout, dt: float) -> "RolloutStates":
        t = rollout[TIME].to_numpy(dtype=float) if TIME in rollout.columns else (np.arange(len(rollout)) + 1) * dt
        return cls(t, rollout[OBJECT_ANGLE].to_numpy(dtype=float), rollout[CONTACT].to_numpy().astype(int),
                   {s: rollout[dof_column("q", s)].to_numpy(dtype=float) for s in DOF_SLOTS
                    if dof_column("q", s) in rollout.columns})

    def show(self, picture, k: int) -> None:
        """Step k in `picture` (cpg_lab.sim.picture.Picture)."""
        picture.show({s: float(v[k]) for s, v in self.q.items()}, float(self.angle[k]), int(self.contact[k]))

    def readout(self, k: int) -> str:
        fingers = [f for f in FINGERS if f in touching(self.contact[k])]
        return (f"t = {self.t[k]:.2f} s    object angle {self.angle[k]:+.3f} rad    "
                f"touching: {' and '.join(fingers) or 'nothing'}")


def animation_frames(sim, cfg, rollout, run_name: str, trial: int, options: AnimationOptions) -> Iterator[np.ndarray]:
    """The frames of a rollout's animation (`rollout`: its record, one row a step), drawn in `sim`'s scene."""
    picture, scene, dt = sim.picture(), sim.scene, control_step(cfg)
    states = RolloutStates.of(rollout, dt)
    title, subtitle = caption(cfg, run_name, trial, sim.reward_of(float(states.angle[-1])))
    layout = draw_layout(states.t, states.contact, states.angle, title, subtitle, options.width, options.height, dt)
    left, top, right, bottom = layout.picture
    camera = rollout_camera(cfg, scene.object.position, rollout, (right - left) / (bottom - top),
                            options.yaw, options.pitch, options.distance)
    for k in frame_steps(len(rollout), options.stride):
        states.show(picture, k)
        image = picture.image(camera, right - left, bottom - top)
        yield _compose(layout, image, layout.cursor_x(states.t[k]), layout.angle_y(states.angle[k]), states.readout(k))


def render_rollout(cfg, rollout, out_path, run_name: str, trial: int,
                   options: AnimationOptions = AnimationOptions()) -> Path:
    """Writes the animation (GIF or MP4, by the suffix: video.py) of a rollout of a run made
    with `cfg`, in a simulation the run's engine builds."""
    from cpg_lab.sim.engines import make_simulation
    problem = options.problem()
    if problem:
        raise ValueError(problem)
    sim = make_simulation(cfg)
    try:
        frames = animation_frames(sim, cfg, rollout, run_name, trial, options)
        return write_animation(frames, out_path, options.fps(control_step(cfg)), frame_palette())
    finally:
        sim.close()


def animate_record(cfg, rollout, out_path, run_name: str, trial: int,
                   options: AnimationOptions = AnimationOptions(), quiet: bool = False) -> Path | None:
    """render_rollout for a notebook or a script going over many runs: None, with one printed line
    saying why, where the rollout cannot be drawn (no rollout, the engine missing or failing to draw)."""
    def skip(why):
        if not quiet:
            print(f"replay: animation skipped: {' '.join(str(why).split())}")
        return None

    if rollout is None or not len(rollout):
        return skip(f"run {run_name} has no rollout")
    t0 = time.perf_counter()
    try:
        path = render_rollout(cfg, rollout, out_path, run_name, trial, options)
    except Exception as e:  # noqa: BLE001 - the physics missing or failing to draw: the caller goes on
        return skip(f"{type(e).__name__}: {e}")
    if not quiet:
        print(f"replay: animated {run_name}, trial {trial} ({time.perf_counter() - t0:.1f} s)")
    return path
