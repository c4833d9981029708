"""A rollout played in PyBullet's window, in real time (× --speed), with keys to pause and step.

Keys: space pauses and resumes; n or → one frame on, b or ← one back (pausing); r from the start;
q quits (closing the window does too). The picture is the record's, as in the animation."""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass

from cpg_lab.records import control_step

from ..animation import AnimationOptions, RolloutStates, frame_steps
from ..camera import rollout_camera

WINDOW_ASPECT = 4 / 3  # PyBullet's window opens at 1024 × 768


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
    return [names[k] for k, state in sorted(events.items()) if k in names and state & client.KEY_WAS_TRIGGERED]


def play(cfg, rollout, title: str, options: AnimationOptions = AnimationOptions()) -> None:
    """Shows the rollout in PyBullet's window until q is pressed or the window closed."""
    from cpg_lab.sim.engines import make_simulation
    from cpg_lab.sim.picture import Picture
    sim = make_simulation(cfg, gui=True)
    try:
        scene = sim.scene
        c = scene.client
        c.configureDebugVisualizer(c.COV_ENABLE_GUI, 0)
        picture, dt = Picture(sim), control_step(cfg)
        states = RolloutStates.of(rollout, dt)
        steps = frame_steps(len(rollout), options.stride)
        picture.aim_window(rollout_camera(cfg, scene.object.position, rollout, WINDOW_ASPECT,
                                          options.yaw, options.pitch, options.distance))
        print(f"{title}: space pauses, n / b step, r restarts, q quits")
        playback, period = Playback(len(steps)), 1.0 / options.fps(dt)
        text, due = -1, time.monotonic()
        while c.isConnected() and not playback.quit:
            for key in pressed_keys(c):
                playback.press(key)
            k = int(steps[playback.position])
            states.show(picture, k)
            text = c.addUserDebugText(states.readout(k) + ("   (paused)" if playback.paused else ""),
                                      (scene.object.position + [0, 0, 0.06]).tolist(), textColorRGB=[0, 0, 0],
                                      textSize=1.2, replaceItemUniqueId=text)
            due += period
            time.sleep(max(0.0, due - time.monotonic()))
            playback.tick()
    finally:
        if sim.scene.client.isConnected():
            sim.close()
