"""``quadfmu animate``: real-time video of a run, the vehicle drawn where and how the results say, clear errors."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim import RunOptions, simulate
from cosim.errors import UsageError
from cosim.quadrotor import MISSION, default_system
from cosim.quadrotor.animate import ARM, animate_run, frame_times

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="MP4s need the animate extra: pip install '.[animate]'")
STOP = 2.0


@pytest.fixture(scope="module")
def run_dir(built_fmus, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run")
    summary = simulate(default_system(built_fmus), out, RunOptions(stop=STOP, step=1e-3, observers=(MISSION,)))
    assert summary["status"] == "completed"
    return out


def test_real_time_by_default(run_dir, tmp_path):
    video = animate_run(run_dir, tmp_path / "flight.mp4")
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert frames == int(STOP * 25) + 1  # 0 .. 2 s every 40 ms
    assert seconds == pytest.approx(STOP, abs=0.05)  # a 2 s run gives 2 s of video
    fast = animate_run(run_dir, tmp_path / "fast.mp4", speed=2.0, fps=10.0)
    assert imageio_ffmpeg.count_frames_and_secs(str(fast))[0] == int(STOP * 10 / 2.0) + 1


def test_frame_times_follow_the_flight():
    t = frame_times(0.0, 20.0, 1.0, 25.0)
    assert len(t) == 501 and t[-1] == pytest.approx(20.0) and np.allclose(np.diff(t), 0.04)
    assert len(frame_times(0.0, 70.0, 2.0, 25.0)) == 876
    with pytest.raises(UsageError, match="must be > 0"):
        frame_times(0.0, 1.0, 0.0, 25.0)


def test_a_gif_without_ffmpeg(run_dir, tmp_path):
    from PIL import Image

    gif = animate_run(run_dir, tmp_path / "flight.gif", gif=True, fps=10.0, size=(4.0, 3.0))
    with Image.open(gif) as image:
        assert image.n_frames == int(STOP * 10) + 1
        assert image.info["duration"] == 100  # ms per frame: real time
        assert image.size == (400, 300)


def test_the_vehicle_is_drawn_where_and_how_the_results_say(run_dir, tmp_path):
    """The scene's arms, body axes and thrust of one frame against the recorded pose, yaw turned by 90 deg."""
    from cosim.observe.recorder import read_csv
    from cosim.quadrotor.animate import _columns, _sampled, _Scene

    c = _columns(run_dir)
    c["plant.psi"] = np.full_like(c["plant.psi"], math.pi / 2)
    scene = _Scene(c, (4.0, 3.0), 50)
    times = frame_times(0.0, STOP, 1.0, 5.0)
    s = _sampled(c, times)
    frame = scene.draw(s, len(times) - 1, float(times[-1]))
    assert frame.shape == (150, 200, 3) and frame.std() > 0  # a picture, not a blank
    x, y, z = (s[f"plant.{q}"][-1] for q in "xyz")
    arm = np.array(scene.arms[0].get_data_3d())  # rotor 1 (front left) to rotor 3 (rear right)
    assert np.allclose(arm.mean(axis=1), [x, y, z], atol=1e-9)
    assert np.linalg.norm(arm[:, 0] - arm[:, 1]) == pytest.approx(2 * ARM, rel=1e-9)
    # yawed by 90 deg, body x points along world y: rotor 1 (front left, +x +y in the body) is at -x +y
    front_left = arm[:, 0] - [x, y, z]
    assert front_left[0] < 0 < front_left[1]
    body_x = np.array(scene.body[0].get_data_3d())[:, 1] - [x, y, z]
    assert body_x / np.linalg.norm(body_x) == pytest.approx([0.0, 1.0, 0.0], abs=1e-3)
    for line in scene.thrust:  # at rest on the climb, the thrust points up, of the hover length
        tip = np.array(line.get_data_3d())
        assert (tip[:, 1] - tip[:, 0])[2] > 0.2
    names, _ = read_csv(run_dir / "results.csv")
    assert "plant.beta" in names and "controller.omega1" in names


def test_clear_errors(tmp_path, run_dir):
    with pytest.raises(UsageError, match=r"no results\.csv"):
        animate_run(tmp_path)
    (tmp_path / "results.csv").write_text("time,plant.x\n0,0\n1,0\n", encoding="utf-8")
    with pytest.raises(UsageError, match=r"needs plant\.y, plant\.z, plant\.phi"):
        animate_run(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "cosim", "animate", str(tmp_path / "none")], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and "no results.csv" in proc.stderr


def test_simulate_animate(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "cosim", "simulate", "--stop", "1", "--out", str(out), "--no-plots",
                           "--animate", "--fps", "10"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"animation: {out / 'flight.mp4'}" in proc.stdout
    assert imageio_ffmpeg.count_frames_and_secs(str(out / "flight.mp4"))[0] == 11
