"""Where the animation looks from: a view per hand, from the side its fingers touch the object on, and
the framing that keeps both fingertips and the object in the picture over a whole rollout."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from cpg_lab.records import FINGERS, tip_column
from cpg_lab.sim.picture import Camera


@dataclass(frozen=True)
class View:
    """A camera's direction (PyBullet's convention: yaw about world z, 0 looking along +y; pitch < 0
    looking down) and vertical field of view, all in degrees."""
    yaw: float
    pitch: float
    fov: float = 35.0


# From the side the fingertips touch the object on in the hands' learned rollouts (docs/replay.md,
# "Camera"): the iCub's under the object towards its fingertips, the DLR/HIT II's beside it.
HAND_VIEWS = {"icub": View(yaw=200.0, pitch=-10.0), "dlr": View(yaw=90.0, pitch=-10.0)}
OTHER_HANDS = View(yaw=180.0, pitch=-15.0)
FILL = 0.85  # the share of the picture's half width and half height the framed points may take


def hand_view(hand: str, yaw: float | None = None, pitch: float | None = None) -> View:
    """The hand's view, with `yaw` / `pitch` in its place where given."""
    view = HAND_VIEWS.get(str(hand), OTHER_HANDS)
    return replace(view, **{k: float(v) for k, v in (("yaw", yaw), ("pitch", pitch)) if v is not None})


def camera_axes(view: View) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(back, right, up): unit vectors from the target towards the camera, and the picture's axes."""
    yaw, pitch = math.radians(view.yaw), math.radians(view.pitch)
    back = np.array([math.sin(yaw) * math.cos(pitch), -math.cos(yaw) * math.cos(pitch), -math.sin(pitch)])
    right = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    return back, right, np.cross(back, right)


def frame_points(view: View, points: np.ndarray, aspect: float, distance: float | None = None) -> Camera:
    """The camera of `view` aimed at the middle of `points` (n × 3, world, m), as close as keeps every
    one within FILL of the picture (`aspect` = width / height), or at `distance` where given."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    target = (points.min(axis=0) + points.max(axis=0)) / 2
    back, right, up = camera_axes(view)
    rel = points - target
    half_v = math.tan(math.radians(view.fov) / 2) * FILL
    half_h = half_v * aspect
    if distance is None:
        # a point at depth d + rel·(−back) fits while |rel·right| ≤ depth · half_h (and up, half_v)
        toward = rel @ back
        distance = float(np.max(np.concatenate([np.abs(rel @ right) / half_h + toward,
                                                np.abs(rel @ up) / half_v + toward])))
    return Camera(tuple(float(v) for v in target), float(distance), view.yaw, view.pitch, view.fov)


def object_corners(centre, radius: float, half_height: float) -> np.ndarray:
    """The 8 corners of the object's bounding box about its hinge (z)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return np.asarray(centre, dtype=float) + signs * [radius, radius, half_height]


def object_extent(obj_cfg) -> tuple[float, float]:
    """(the radius it sweeps turning about its hinge, its half height), m."""
    s = float(obj_cfg.size)
    if obj_cfg.shape == "cube":
        return s / math.sqrt(2), s / 2
    height = float(obj_cfg.height) if obj_cfg.shape == "cylinder" and obj_cfg.height is not None else 2 * s
    return s, height / 2


def rollout_tips(frame, centre) -> np.ndarray:
    """Every fingertip position of a rollout (world, m): its tip columns are relative to the object's centre."""
    cols = [[tip_column(f, a) for a in "xyz"] for f in FINGERS]
    if not all(c in frame.columns for group in cols for c in group):
        return np.empty((0, 3))
    return np.concatenate([frame[group].to_numpy(dtype=float) for group in cols]) + np.asarray(centre, dtype=float)


def rollout_camera(cfg, centre, rollout, aspect: float, yaw: float | None = None, pitch: float | None = None,
                   distance: float | None = None, fov: float | None = None) -> Camera:
    """The camera of the run's hand (with `yaw`, `pitch`, `distance`, `fov` where given) framing the
    object at `centre` and every fingertip position of `rollout`."""
    radius, half_height = object_extent(cfg.object)
    points = np.concatenate([object_corners(centre, radius, half_height), rollout_tips(rollout, centre)])
    view = hand_view(cfg.hand.name, yaw, pitch)
    return frame_points(view if fov is None else replace(view, fov=float(fov)), points, aspect, distance)
