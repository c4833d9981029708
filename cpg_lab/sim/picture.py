"""Pictures of a scene: a recorded state posed without physics, each finger drawn in its contact colour
while it touches the object, seen by a camera — headless through PyBullet's CPU renderer, or in
PyBullet's window (an engine made with `gui`).

Both engines draw through it (`Engine.picture`: MuJoCo's in a PyBullet scene of the same Scene), so
pictures of both compare.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpg_lab.records import FINGERS

# Colours (RGBA): the hand a neutral grey, its base darker; a touching finger in the colour the analysis
# gives that finger everywhere (analysis/figures/common.py, matplotlib's tab:blue and tab:red).
FINGER_RGBA = (0.66, 0.67, 0.70, 1.0)
BASE_RGBA = (0.40, 0.42, 0.46, 1.0)
CONTACT_RGBA = {"index": (0.122, 0.467, 0.706, 1.0), "thumb": (0.839, 0.153, 0.157, 1.0)}
NEAR, FAR = 0.01, 2.0  # m: the camera's clipping planes


@dataclass(frozen=True)
class Camera:
    """A camera looking at `target` (m, world) from `distance` away, turned `yaw` degrees about the
    world's z and tilted `pitch` degrees (negative: from above), with a vertical field of view `fov`."""
    target: tuple[float, float, float]
    distance: float
    yaw: float
    pitch: float
    fov: float = 35.0


def touching(contact: int) -> set[str]:
    """The fingers on the object in a record's contact state (index + 2·thumb)."""
    return {finger for bit, finger in zip((1, 2), FINGERS) if int(contact) & bit}


class Picture:
    """Draws a PyBullet engine's scene (cpg_lab/sim/pybullet_engine.py); the engine's owner closes it."""

    def __init__(self, engine):
        self.engine, self.scene = engine, engine.scene
        self.client, self.body = engine.client, engine.body
        self.links_of = {f: [link for link, g in engine.finger_of_link.items() if g == f] for f in FINGERS}
        finger_links = set(engine.finger_of_link)
        for link in range(-1, self.client.getNumJoints(self.body)):
            rgba = FINGER_RGBA if link in finger_links else BASE_RGBA
            self.client.changeVisualShape(self.body, link, rgbaColor=list(rgba))
        self._touching: set[str] = set()

    def show(self, q: dict[str, float], object_angle: float, contact: int) -> None:
        """The scene in a recorded state: DOF slot angles (rad), the object's angle, the contact state."""
        self.engine.pose(q, object_angle)
        now = touching(contact)
        for finger in FINGERS:
            if (finger in now) != (finger in self._touching):
                rgba = CONTACT_RGBA[finger] if finger in now else FINGER_RGBA
                for link in self.links_of[finger]:
                    self.client.changeVisualShape(self.body, link, rgbaColor=list(rgba))
        self._touching = now

    def view_matrix(self, camera: Camera) -> list[float]:
        return self.client.computeViewMatrixFromYawPitchRoll(list(camera.target), camera.distance, camera.yaw,
                                                             camera.pitch, 0, 2)

    def image(self, camera: Camera, width: int, height: int) -> np.ndarray:
        """The scene as shown, (height, width, 3) uint8, by the CPU renderer (no display needed)."""
        c = self.client
        proj = c.computeProjectionMatrixFOV(camera.fov, width / height, NEAR, FAR)
        img = c.getCameraImage(width, height, self.view_matrix(camera), proj, renderer=c.ER_TINY_RENDERER)
        return np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[:, :, :3]

    def aim_window(self, camera: Camera) -> None:
        """PyBullet's window (a simulation made with `gui`) looking through `camera`."""
        self.client.resetDebugVisualizerCamera(camera.distance, camera.yaw, camera.pitch, list(camera.target))
