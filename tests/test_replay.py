"""python -m cpg_lab.replay: a logged rollout re-simulated from its recorded parameters and held against
its record, and its animation (docs/replay.md), on a real smoke run; the camera, the GIF writer, the
window's keys and the bad input on their own."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pybullet
import pytest
from PIL import Image

import synthetic_runs as syn
from conftest import ROOT
from cpg_lab.replay import ANGLE_TOLERANCE, FROM_PARAMETERS, replay
from cpg_lab.replay.animation import AnimationOptions, animate_record, frame_palette, frame_steps
from cpg_lab.replay.camera import FILL, View, camera_axes, frame_points
from cpg_lab.replay.timeline import PICTURE, TITLE
from cpg_lab.replay.video import write_gif
from cpg_lab.replay.viewer import Playback
from cpg_lab import records

RUN = "cpg=H,object=sphere_small,seed=0"  # of the smoke sweep: trials 0 and 5 rolled out, 60 steps


def replay_cli(*args):
    return subprocess.run([sys.executable, "-m", "cpg_lab.replay", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def fingers_drawn(frame: np.ndarray, height: int) -> dict[str, int]:
    """Pixels of the picture (not the timeline below it) in each finger's contact colour
    (cpg_lab/sim/picture.py: tab:blue, tab:red, as the renderer shades them)."""
    rgb = frame[round(TITLE * height):round((TITLE + PICTURE) * height)].astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return {"index": int(np.sum((b - r > 60) & (b - g > 20))), "thumb": int(np.sum((r - g > 80) & (r - b > 80)))}


# --- on the real smoke run ----------------------------------------------------------------------

@pytest.mark.slow
def test_replay_gives_the_records_q_des_bit_for_bit_and_its_angle_within_the_tolerance(smoke):
    for trial, expected in ((None, 5), (0, 0)):
        rep = replay(smoke / RUN, trial)
        assert rep.rollout.trial == expected and rep.source == FROM_PARAMETERS
        q_des = records.dof_columns("q_des")
        np.testing.assert_array_equal(rep.replayed[q_des].to_numpy(), rep.record[q_des].to_numpy())
        assert rep.q_des_equal and rep.angle_error <= ANGLE_TOLERANCE and rep.matches
        # the object turned by far more than the tolerance: a replay that left it still would fail
        assert np.abs(rep.record[records.OBJECT_ANGLE]).max() > 10 * ANGLE_TOLERANCE
        assert rep.verdict().endswith(": matches")


@pytest.mark.slow
def test_a_replay_that_differs_from_its_record_says_so(smoke, tmp_path):
    """The recorded parameters nudged (one output y by 1e-3): the replay no longer reproduces q_des,
    the command says so in one line on stderr, still draws the record, and exits 1."""
    run = tmp_path / RUN
    shutil.copytree(smoke / RUN, run)
    side = run / "rollouts" / "trial_000005.json"
    params = json.loads(side.read_text())
    params["y"][0] += 1e-3
    side.write_text(json.dumps(params))
    assert not replay(run).q_des_equal
    res = replay_cli(run, "--out", tmp_path / "a.gif")
    assert res.returncode == 1, res.stderr
    assert res.stderr.count("\n") == 1 and "q_des DIFFERS" in res.stderr and "does NOT match" in res.stderr
    assert (tmp_path / "a.gif").is_file()


@pytest.mark.slow
def test_the_animation_has_the_frames_and_size_asked_and_a_touching_index_in_its_colour(smoke, tmp_path):
    out = tmp_path / "replay.gif"
    res = replay_cli(smoke / RUN, "--out", out, "--size", "640x480", "--stride", "2")
    assert res.returncode == 0, res.stderr
    assert "q_des bit for bit" in res.stdout and f"wrote {out} (30 frames, 640×480" in res.stdout
    record = pd.read_parquet(smoke / RUN / "rollouts" / "trial_000005.parquet")
    contact = record[records.CONTACT].to_numpy()[::2]             # the state of each frame's step
    with Image.open(out) as im:
        assert im.n_frames == 30 == len(contact) and im.size == (640, 480) and im.info["duration"] == 20
        drawn = []
        for k in range(im.n_frames):
            im.seek(k)
            drawn.append(fingers_drawn(np.asarray(im.convert("RGB")), 480))
    index_on = [k for k in range(30) if contact[k] & 1]
    nothing = [k for k in range(30) if contact[k] == 0]
    assert index_on and nothing
    for k in index_on:
        assert drawn[k]["index"] > 300, (k, drawn[k])               # the index, in tab:blue
    for k in nothing:
        assert drawn[k] == {"index": 0, "thumb": 0}, (k, drawn[k])  # every finger grey
    for k in range(30):
        assert (drawn[k]["thumb"] > 300) == bool(contact[k] & 2), (k, drawn[k])


@pytest.mark.slow
def test_the_animation_as_mp4(smoke, tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "replay.mp4"
    res = replay_cli(smoke / RUN, "--out", out, "--stride", "4")
    assert res.returncode == 0, res.stderr
    frames = imageio_ffmpeg.read_frames(str(out))
    meta = next(frames)
    assert meta["size"] == (800, 600) and sum(1 for _ in frames) == 15


@pytest.mark.slow
def test_the_same_rollout_draws_the_same_bytes(smoke, tmp_path):
    for name in ("a.gif", "b.gif"):
        assert replay_cli(smoke / RUN, "--trial", 0, "--out", tmp_path / name, "--stride", 10).returncode == 0
    assert (tmp_path / "a.gif").read_bytes() == (tmp_path / "b.gif").read_bytes()


DRIVER = """
import sys
from cpg_lab.replay import __main__ as cli, viewer
keys = iter([["pause"], ["next"], ["next"], ["back"], ["pause"], [], [], ["quit"]])
shown = []
viewer.pressed_keys = lambda client: next(keys)
real_show = viewer.RolloutStates.show
viewer.RolloutStates.show = lambda self, picture, k: (shown.append(int(k)), real_show(self, picture, k))[1]
code = cli.main([sys.argv[1], "--gui", "--speed", "4"])
print("SHOWN", shown)
sys.exit(code)
"""


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="needs xvfb-run for a virtual display")
def test_the_window_plays_and_obeys_its_keys_on_a_virtual_display(smoke, tmp_path):
    driver = tmp_path / "driver.py"
    driver.write_text(DRIVER)
    res = subprocess.run(["xvfb-run", "-a", sys.executable, str(driver), str(smoke / RUN)], cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    shown = json.loads(res.stdout.split("SHOWN", 1)[1].strip().splitlines()[0])
    # frames of 3 steps: paused at the first, stepped on twice and back once, resumed there, then the
    # clock moves it on until q
    assert shown == [0, 3, 6, 3, 3, 6, 9], shown


# --- bad input: one line on stderr, exit 2 ----------------------------------------------------------

def replay_main(capsys, *args):
    """The command in this process (fast): its exit code and output, as replay_cli gives them."""
    from cpg_lab.replay.__main__ import main
    try:
        code = main([str(a) for a in args])
    except SystemExit as stop:
        code = stop.code
    out = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, out.out, out.err)


def one_line_exit_2(res, *fragments):
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert res.stdout == "" and res.stderr.count("\n") == 1 and res.stderr.startswith("replay: "), res.stderr
    for fragment in fragments:
        assert fragment in res.stderr, res.stderr


def test_a_run_folder_without_rollouts(tmp_path):
    run = syn.write_run(tmp_path / "run", n_trials=10, rollout_trials=[])
    assert (run / "rollouts").is_dir() and not any((run / "rollouts").iterdir())
    one_line_exit_2(replay_cli(run), "no rollouts")               # the real command line, once


def test_a_trial_that_was_not_rolled_out_lists_those_that_were(tmp_path, capsys):
    run = syn.write_run(tmp_path / "run", n_trials=10)
    rolled = [r.trial for r in records.read_run(run).rollouts]
    assert rolled
    one_line_exit_2(replay_main(capsys, run, "--trial", 7777), "trial 7777 was not rolled out",
                    "rolled-out trials: " + ", ".join(map(str, rolled)))


def test_gui_without_a_display(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    one_line_exit_2(replay_main(capsys, tmp_path, "--gui"), "--gui needs a display")


def test_other_bad_input(tmp_path, capsys):
    one_line_exit_2(replay_main(capsys, tmp_path / "nope"), "no such folder")
    one_line_exit_2(replay_main(capsys, tmp_path), "not a run folder")
    one_line_exit_2(replay_main(capsys, tmp_path, "--out", tmp_path / "a.png"), "written as .gif or .mp4")
    one_line_exit_2(replay_main(capsys, tmp_path, "--size", "320x240"), "at least 640×480")
    one_line_exit_2(replay_main(capsys, tmp_path, "--gui", "--out", tmp_path / "a.gif"), "not allowed with")


# --- the camera and the window's keys --------------------------------------------------------------

@pytest.mark.parametrize("yaw, pitch", [(200, -10), (90, -10), (0, -60), (315, 20)])
def test_the_framing_keeps_every_point_in_the_picture(yaw, pitch):
    view, aspect = View(yaw, pitch), 800 / 360
    points = np.random.default_rng(0).normal(scale=0.03, size=(50, 3)) + [0.0, 0.07, 0.04]
    cam = frame_points(view, points, aspect)
    vm = np.array(pybullet.computeViewMatrixFromYawPitchRoll(list(cam.target), cam.distance, yaw, pitch, 0, 2))
    pm = np.array(pybullet.computeProjectionMatrixFOV(view.fov, aspect, 0.01, 2.0))
    clip = np.c_[points, np.ones(len(points))] @ vm.reshape(4, 4) @ pm.reshape(4, 4)
    ndc = clip[:, :2] / clip[:, 3:]
    assert np.all(np.abs(ndc) <= FILL + 1e-5)                      # PyBullet's matrices are float32
    assert np.abs(ndc).max() == pytest.approx(FILL, abs=1e-5)      # as close as that allows
    back, right, up = camera_axes(view)                            # PyBullet's axes
    np.testing.assert_allclose(vm.reshape(4, 4)[:3, :3].T, np.c_[right, up, back].T, atol=1e-6)


def test_playback_keys():
    p = Playback(frames=4)
    p.tick(), p.tick()
    assert (p.position, p.paused) == (2, False)
    p.press("pause"), p.tick()
    assert (p.position, p.paused) == (2, True)
    p.press("next"), p.press("next"), p.press("next")
    assert p.position == 1                                         # past the end, the start again
    p.press("back"), p.press("back")
    assert p.position == 3 and p.paused
    p.press("pause"), p.tick()
    assert (p.position, p.paused) == (0, False)
    p.press("restart")
    assert p.position == 0 and not p.quit
    p.press("quit")
    assert p.quit


# --- the animation on its own -------------------------------------------------------------------

def test_gif_writer_keeps_frames_size_timing_and_palette_colours(tmp_path):
    palette = frame_palette()
    white, black, blue, red = palette[39], palette[0], palette[40], palette[41]   # greys, then the fingers'
    frames = []
    for k in range(7):
        f = np.zeros((48, 64, 3), np.uint8) + white
        f[:, : 8 * (k + 1)] = (black, blue, red)[k % 3]   # every frame distinct (PIL merges equal ones)
        frames.append(f)
    path = write_gif(iter(frames), tmp_path / "a.gif", fps=50, palette=palette)
    with Image.open(path) as im:
        assert im.n_frames == 7 and im.size == (64, 48) and im.info["duration"] == 20
        for k in range(7):
            im.seek(k)
            np.testing.assert_array_equal(np.asarray(im.convert("RGB")), frames[k])   # no dithering


def test_a_frame_is_at_least_640_by_480():
    assert AnimationOptions(640, 480).problem() is None
    assert "at least 640×480" in AnimationOptions(320, 240).problem()
    assert AnimationOptions(stride=0).problem() and AnimationOptions(speed=0).problem()
    assert list(frame_steps(10, 3)) == [0, 3, 6, 9] and len(frame_steps(300, 3)) == 100


def synthetic_rollout(tmp_path):
    """A composed iCub config and a synthetic run's last rollout record (tests/synthetic_runs.py)."""
    from omegaconf import OmegaConf
    from conftest import compose_config
    cfg = compose_config(["hand=icub", "object=sphere_small"])
    run = syn.write_run(tmp_path / "run", n_trials=20)
    OmegaConf.save(cfg, run / ".hydra" / "config.yaml", resolve=False)
    return cfg, records.read_run(run).rollouts[-1]


@pytest.mark.slow
def test_an_animation_that_cannot_be_drawn_is_skipped_with_one_line(tmp_path, monkeypatch, capsys):
    cfg, rollout = synthetic_rollout(tmp_path)
    monkeypatch.setitem(sys.modules, "cpg_lab.sim.simulation", None)     # import fails
    assert animate_record(cfg, rollout.frame(), tmp_path / "a.gif", "run", rollout.trial) is None
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and out[0].startswith("replay: animation skipped: ModuleNotFoundError: import of cpg_lab.sim.simulation")
    assert not (tmp_path / "a.gif").exists()
    assert animate_record(cfg, None, tmp_path / "a.gif", "run", 0, quiet=True) is None


def test_gif_with_the_real_renderer(tmp_path):
    cfg, rollout = synthetic_rollout(tmp_path)
    frame = rollout.frame()
    path = animate_record(cfg, frame, tmp_path / "real.gif", "run", rollout.trial,
                          AnimationOptions(640, 480, stride=100), quiet=True)
    with Image.open(path) as im:
        assert im.n_frames == len(frame_steps(len(frame), 100)) == 3 and im.size == (640, 480)
