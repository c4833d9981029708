"""python -m cpg_lab.replay RUN_DIR [--trial N] [--object NAME] [--gui | --out FILE.{gif,mp4}] ...

Re-simulates a run's logged rollout from its recorded parameters, says in one line whether the replay
matches the record, then draws the rollout: to a file (default RUN_DIR/figures/rollout_trial_NNNNNN.gif)
or in PyBullet's window (--gui). Exit 0: drawn, and the replay matches; 1: drawn, and it does not;
2: bad input (one line on stderr, nothing drawn). docs/replay.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

PROG = "python -m cpg_lab.replay"


class OneLineParser(argparse.ArgumentParser):
    def error(self, message):  # argparse's usage + message, as the one line every bad input gets
        fail(f"{message} (see {PROG} --help)")


def fail(message: str):
    print(f"replay: {' '.join(str(message).split())}", file=sys.stderr)
    sys.exit(2)


def size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT (e.g. 800x600)") from None
    return w, h


def parser() -> argparse.ArgumentParser:
    from .animation import AnimationOptions
    d = AnimationOptions()
    p = OneLineParser(prog=PROG, description="Replay a logged rollout and draw it (docs/replay.md).")
    p.add_argument("run_dir", type=Path, help="a run folder (holding .hydra/config.yaml and rollouts/)")
    p.add_argument("--trial", type=int, help="the rolled-out trial to replay (default: the last)")
    p.add_argument("--object", dest="object_name", help="the object, for a run rolled out on several")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--gui", action="store_true", help="play it in PyBullet's window (needs a display)")
    where.add_argument("--out", type=Path, help="the animation's file: .gif or .mp4 (MP4 needs imageio-ffmpeg)")
    p.add_argument("--size", type=size, default=(d.width, d.height), help=f"frame size (default {d.width}x{d.height})")
    p.add_argument("--stride", type=int, default=d.stride, help=f"a frame every N control steps (default {d.stride})")
    p.add_argument("--speed", type=float, default=d.speed, help="playback speed, × real time (default 1)")
    p.add_argument("--yaw", type=float, help="camera yaw, degrees (default: the hand's; cpg_lab/replay/camera.py)")
    p.add_argument("--pitch", type=float, help="camera pitch, degrees (negative: from above)")
    p.add_argument("--distance", type=float, help="camera distance, m (default: framing the fingertips and object)")
    return p


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    from cpg_lab.sim.engine import PictureUnavailable

    from . import ReplayError, replay
    from .animation import AnimationOptions, frame_steps, render_rollout
    from .video import check_output
    from .viewer import display_problem, play

    options = AnimationOptions(a.size[0], a.size[1], a.stride, a.speed, a.yaw, a.pitch, a.distance)
    problem = ((display_problem() if a.gui else None) or options.problem()
               or (check_output(a.out) if a.out is not None else None))
    if problem:
        fail(problem)
    try:
        rep = replay(a.run_dir, a.trial, a.object_name)
    except ReplayError as err:
        fail(err)
    if rep.note():
        print(f"replay: {rep.note()}")
    print(f"replay: {rep.verdict()}", file=sys.stdout if rep.matches else sys.stderr)
    trial = rep.rollout.trial
    title = f"{a.run_dir.resolve().parent.name}/{a.run_dir.resolve().name}"
    try:
        if a.gui:
            play(rep.config, rep.record, title, options)
        else:
            suffix = f"_{rep.rollout.object}" if rep.rollout.object else ""
            out = a.out or a.run_dir / "figures" / f"rollout_trial_{trial:06d}{suffix}.gif"
            t0 = time.perf_counter()
            path = render_rollout(rep.config, rep.record, out, title, trial, options)
            frames = len(frame_steps(len(rep.record), options.stride))
            print(f"replay: wrote {path} ({frames} frames, {options.width}×{options.height}, "
                  f"{time.perf_counter() - t0:.1f} s)")
    except PictureUnavailable as err:  # replayed and checked, but its engine cannot draw here
        fail(f"nothing drawn: {err}")
    return 0 if rep.matches else 1


if __name__ == "__main__":
    sys.exit(main())
