"""A rollout played in PyBullet's window, in real time (× --speed), with keys to pause and step.

Keys (each acts when released): space pauses and resumes; n or → one frame on, b or ← one back
(pausing); r from the start; q quits (closing the window, or Esc, does too). The picture is the
record's, as in the animation. The window's OpenGL renderer draws a body in one colour, so the object's
bands do not show there: a pointer above the object turns with it instead (dark: its angle 0, white:
a quarter turn on)."""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

from cpg_lab.records import control_step
from cpg_lab.model.objects import ANGLE_ZERO_RGBA, QUARTER_TURN_RGBA, object_radius

from .animation import AnimationOptions, RolloutStates, frame_steps
from .camera import object_extent, rollout_camera



def window_lens(client) -> tuple[float, float]:
    """(aspect, vertical field of view in degrees) of PyBullet's window: its size and projection."""
    width, height, _view, projection = client.getDebugVisualizerCamera()[:4]
    return width / height, math.degrees(2 * math.atan(1 / projection[5]))


def display_problem() -> str | None:
    """Why PyBullet's window cannot open here, or None (on Linux it needs an X display)."""
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        return "--gui needs a display, and DISPLAY is not set: render to a file with --out FILE.gif instead"
    return None


@dataclass
class Playback:
    """Which of `frames` frames is shown, and whether it is paused: moved by keys and by the clock."""
    frames: int
    position: int = 0
    paused: bool = False
    quit: bool = False

    def press(self, key: str) -> None:
        if key == "pause":
            self.paused = not self.paused
        elif key in ("next", "back"):
            self.paused = True
            self.position = (self.position + (1 if key == "next" else -1)) % self.frames
        elif key == "restart":
            self.position = 0
        elif key == "quit":
            self.quit = True

    def tick(self) -> None:
        """The clock's frame: the next one unless paused (from the end, the start again)."""
        if not self.paused:
            self.position = (self.position + 1) % self.frames


def pressed_keys(client) -> list[str]:
    """What the keys pressed since the last call ask for, in Playback's words."""
    names = {ord(" "): "pause", ord("n"): "next", client.B3G_RIGHT_ARROW: "next", ord("b"): "back",
             client.B3G_LEFT_ARROW: "back", ord("r"): "restart", ord("q"): "quit"}
    events = client.getKeyboardEvents()
    # on release: a press and its release between two polls (a quick tap) come as a release alone
    return [names[k] for k, state in sorted(events.items()) if k in names and state & client.KEY_WAS_RELEASED]


class Pointer:
    """Two lines above the object, from its axis past its rim, at its angle 0 and a quarter turn on."""

    def __init__(self, client, scene):
        self.client = client
        _, half_height = object_extent(scene.cfg.object)
        self.centre = np.asarray(scene.object.position, dtype=float) + [0.0, 0.0, 1.05 * half_height]
        self.length = 1.15 * object_radius(scene.cfg.object)
        self.items = [-1, -1]

    def show(self, angle: float) -> None:
        for k, (rgba, turn) in enumerate(((ANGLE_ZERO_RGBA, 0.0), (QUARTER_TURN_RGBA, math.pi / 2))):
            end = self.centre + self.length * np.array([math.cos(angle + turn), math.sin(angle + turn), 0.0])
            self.items[k] = self.client.addUserDebugLine(self.centre.tolist(), end.tolist(), list(rgba[:3]), lineWidth=5,
                                                         replaceItemUniqueId=self.items[k])


def play(cfg, rollout, title: str, options: AnimationOptions = AnimationOptions()) -> None:
    """Shows the rollout in PyBullet's window until q is pressed or the window closed."""
    from cpg_lab.sim.engines import make_simulation
    sim = make_simulation(cfg, gui=True)
    try:
        scene, picture, dt = sim.scene, sim.picture(), control_step(cfg)
        c = picture.client
        c.configureDebugVisualizer(c.COV_ENABLE_GUI, 0)
        states = RolloutStates.of(rollout, dt)
        steps = frame_steps(len(rollout), options.stride)
        aspect, fov = window_lens(c)
        picture.aim_window(rollout_camera(cfg, scene.object.position, rollout, aspect, options.yaw, options.pitch,
                                          options.distance, fov))
        print(f"{title}: space pauses, n / b step, r restarts, q quits")
        playback, period, pointer = Playback(len(steps)), 1.0 / options.fps(dt), Pointer(c, scene)
        text, due = -1, time.monotonic()
        while c.isConnected():
            try:
                for key in pressed_keys(c):
                    playback.press(key)
                if playback.quit:
                    break
                k = int(steps[playback.position])
                states.show(picture, k)
                pointer.show(float(states.angle[k]))
                text = c.addUserDebugText(states.readout(k) + ("   (paused)" if playback.paused else ""),
                                          (pointer.centre + [0, 0, 0.02]).tolist(), textColorRGB=[0, 0, 0],
                                          textSize=1.2, replaceItemUniqueId=text)
            except c.error:
                if c.isConnected():
                    raise
                break  # the window was closed between two calls
            due += period
            time.sleep(max(0.0, due - time.monotonic()))
            playback.tick()
    finally:
        if sim.picture().client.isConnected():
            sim.close()
