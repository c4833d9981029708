"""An animated GIF of a rollout, drawn by the physics' CPU renderer.

Uses ``cpg_lab.sim.simulation.Simulation(cfg).render_pose(q_all, object_angle, width, height)``
(-> (h, w, 3) uint8). The import is guarded: without it (or if rendering fails) the GIF is skipped
with one printed line and everything else of the analysis works.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cpg_lab.records import CONTROL_DT

from .loading import SLOTS, Runs


def _simulation_class():
    """-> (Simulation class, None) or (None, reason)."""
    try:
        from cpg_lab.sim.simulation import Simulation  # noqa: WPS433 (optional dependency)
    except Exception as e:  # ImportError, or any error raised while importing the physics
        return None, f"cannot import cpg_lab.sim.simulation ({type(e).__name__}: {e})"
    return Simulation, None


def rollout_frames(rollout, stride: int = 3) -> list[tuple[dict, float]]:
    """(q_all slot -> angle, object_angle) for every ``stride``-th step of a rollout frame."""
    rows = rollout.iloc[::max(int(stride), 1)]
    slots = [s for s in SLOTS if f"q.{s}" in rollout.columns]
    qs = {s: rows[f"q.{s}"].to_numpy(dtype=float) for s in slots}
    ang = rows["object_angle"].to_numpy(dtype=float) if "object_angle" in rollout.columns \
        else np.zeros(len(rows))
    return [({s: float(qs[s][i]) for s in slots}, float(ang[i])) for i in range(len(rows))]


def write_gif(frames: list[np.ndarray], path, fps: float = 20.0) -> Path:
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imgs = [Image.fromarray(np.asarray(f, dtype=np.uint8)[..., :3]) for f in frames]
    imgs[0].save(path, save_all=True, append_images=imgs[1:], duration=int(round(1000 / fps)),
                 loop=0, optimize=False)
    return path


def animate_rollout(runs: Runs, run: str, out_path, trial: int | None = None, stride: int = 3,
                    width: int = 320, height: int = 240, fps: float | None = None,
                    quiet: bool = False) -> Path | None:
    """Render the run's rollout (the last one if ``trial`` is None) to ``out_path`` (a GIF).

    Real time by default: fps = 1 / (stride · dt). Returns the path, or None when skipped
    (one line printed saying why).
    """
    def skip(why):
        why = " ".join(str(why).split())          # one line
        if not quiet:
            print(f"analysis: GIF skipped: {why}")
        return None

    Simulation, why = _simulation_class()
    if Simulation is None:
        return skip(why)
    ro = runs.rollout(run, trial)
    if ro is None:
        return skip(f"run {run} has no rollout")
    try:
        sim = Simulation(runs.config(run))
        try:
            frames = [sim.render_pose(q, a, width, height) for q, a in rollout_frames(ro, stride)]
        finally:
            sim.close()
    except Exception as e:
        return skip(f"rendering failed ({type(e).__name__}: {e})")
    if not frames:
        return skip(f"run {run}: empty rollout")
    if fps is None:
        dt = float(np.median(np.diff(ro["t"]))) if "t" in ro.columns and len(ro) > 1 else CONTROL_DT
        fps = 1.0 / (max(int(stride), 1) * (dt if dt > 0 else CONTROL_DT))
    return write_gif(frames, out_path, fps)
