"""Seconds to replay a logged 300-step rollout and to render its animation (target < 30 s on one core),
each beside the bare re-simulation (one Simulation.run_trial of the rollout's q_des).

    python benchmarks/bench_replay.py [--run RUN_DIR] [--strides 3,1] [--formats gif,mp4] [--repeat 3]

The default run is a committed one whose rollouts carry their parameters (the iCub, small sphere,
CPG-H; results/physics_study). The render is `python -m cpg_lab.replay`'s: 800 × 600,
a frame every `stride` steps. Wall and CPU seconds are printed: the CPU time of this process is its one
core's share (MP4's encoder runs in a child process: its time is in the wall only).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab.replay.animation import AnimationOptions, frame_steps, render_rollout  # noqa: E402
from cpg_lab.replay import replay  # noqa: E402
from cpg_lab.replay.video import mp4_writer_missing  # noqa: E402
from cpg_lab import records  # noqa: E402
from cpg_lab.sim.engines import make_simulation  # noqa: E402

RUN = ROOT / "results/physics_study/physics_study_default/cpg=H,hand=icub,object=sphere_small,seed=1,trials=1000"


def timed(fn, repeat: int) -> tuple[float, float]:
    """(best wall s, its CPU s) over `repeat` calls."""
    best = None
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fn()
        took = (time.perf_counter() - w, time.process_time() - c)
        best = took if best is None or took[0] < best[0] else best
    return best


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--run", type=Path, default=RUN)
    p.add_argument("--strides", default="3,1", help="frames every N steps, comma-separated (3,1)")
    p.add_argument("--formats", default="gif,mp4")
    p.add_argument("--repeat", type=int, default=3, help="best of N for the re-simulation and the replay")
    a = p.parse_args()
    rep = replay(a.run)
    steps = len(rep.record)
    q_des = rep.record[records.dof_columns("q_des")].to_numpy(dtype=float)
    sim = make_simulation(rep.config)
    try:
        bare, bare_cpu = timed(lambda: sim.run_trial(q_des, sensing="full"), a.repeat)
    finally:
        sim.close()
    whole, whole_cpu = timed(lambda: replay(a.run), a.repeat)
    print(f"{a.run.name}: trial {rep.rollout.trial}, {steps} steps; {rep.verdict().split(': ', 1)[1]}")
    print(f"bare re-simulation (run_trial) {bare:.3f} s wall, {bare_cpu:.3f} s CPU | replay (read, build the "
          f"simulation, re-simulate, check) {whole:.3f} s wall, {whole_cpu:.3f} s CPU = {whole_cpu / bare_cpu:.1f}× bare "
          "(ratios on CPU seconds: steadier than wall on a shared machine)")
    formats = [f for f in a.formats.split(",") if f != "mp4" or not mp4_writer_missing()]
    with tempfile.TemporaryDirectory() as tmp:
        for stride in (int(s) for s in a.strides.split(",")):
            options = AnimationOptions(stride=stride)
            frames = len(frame_steps(steps, stride))
            for fmt in formats:
                out = Path(tmp) / f"rollout_{stride}.{fmt}"
                wall, cpu = timed(lambda: render_rollout(rep.config, rep.record, out, a.run.name, rep.rollout.trial,
                                                         options), 1)
                print(f"render {fmt} {steps} steps, stride {stride}: {frames} frames "
                      f"{options.width}×{options.height}, {out.stat().st_size / 1e6:.2f} MB: {wall:.1f} s wall, "
                      f"{cpu:.1f} s CPU (target < 30 s) = {cpu / bare_cpu:.0f}× bare, {1e3 * cpu / frames:.0f} ms CPU a frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
