"""biped.reports.animation: the jump as an animated GIF, the same bytes every time, every frame at one scale."""

import io

import numpy as np
from PIL import Image

from biped.reports.animation import EXTENT, frame_indices, render_frames, write_animation
from conftest import jump


def test_frames_follow_the_trajectory_slowed_down_and_hold_the_landing():
    t = np.linspace(0.0, 1.0, 1001)
    idx = frame_indices(t, fps=25, slowdown=4, hold=1.0)
    assert len(idx) == 101 + 25  # 4 s of frames at 25 per second, then 1 s on the last sample
    assert idx[0] == 0 and np.all(np.diff(idx) >= 0) and np.all(idx[101:] == 1000)
    assert np.allclose(t[idx[:101]], np.arange(101) / 100, atol=1e-12)  # frame k shows t = k / (fps * slowdown)


def test_the_gif_is_deterministic_and_animated(tmp_path):
    r = jump("config1-paper")
    a = write_animation(r, tmp_path / "a.gif", title="config1", width=240)
    b = write_animation(r, tmp_path / "b.gif", title="config1", width=240)
    assert a.read_bytes() == b.read_bytes()
    image = Image.open(io.BytesIO(a.read_bytes()))
    assert image.format == "GIF" and image.n_frames > 50 and image.info.get("loop") == 0
    total = 0  # ms; Pillow merges identical frames (the held landing) into one longer frame
    for k in range(image.n_frames):
        image.seek(k)
        total += image.info["duration"]
    assert total == 40 * len(frame_indices(r.t, 25.0, 4.0, 1.0))
    assert not list(tmp_path.glob(".*"))  # no temporary file left


def test_jumps_are_drawn_at_one_scale_and_the_robot_moves():
    short, long = jump("config2-paper"), jump("config1-paper")
    first = render_frames(short, width=200)
    assert first[0].size == render_frames(long, width=200)[0].size
    assert first[0].size[1] == round(200 * (EXTENT[3] - EXTENT[2]) / (EXTENT[1] - EXTENT[0]))
    start, middle = (np.asarray(first[k].convert("L"), dtype=float) for k in (0, len(first) // 2))
    assert np.abs(start - middle).mean() > 1.0  # the robot is somewhere else half way through
