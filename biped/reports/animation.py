"""A jump as an animated GIF, drawn from its trajectory with Pillow (plotting only, deterministic bytes).

:func:`write_animation` samples the trajectory at ``fps`` frames per second of slowed-down time
(``slowdown`` times slower than the jump), draws the four links in :data:`biped.reports.figures.LINK_COLOURS`,
the ground, the CoM's and the foot's paths so far and a caption (phase and time), and writes an
animated GIF whose bytes depend on the trajectory and the arguments only: frames are drawn at twice the
size and reduced by averaging each 2 x 2 block of pixels (antialiasing), one palette for the whole GIF
is found by median-cut quantisation of a sample of its frames (:data:`PALETTE_FRAMES`) and every frame
is mapped onto it without dithering, and a GIF carries no date. Every frame of every jump drawn with
the same ``extent`` is at the same scale, and in the same colours (one palette; a palette per frame
would shift the links' colours from frame to frame). What a GIF costs to write: docs/reports.md.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ..io.files import write_atomically
from ..model.kinematics import foot_outline
from .figures import LINK_COLOURS

#: Area shown, m: (x_min, x_max, y_min, y_max); wide enough for both of the paper's jumps.
EXTENT = (-0.7, 2.0, -0.08, 2.0)

GROUND = "#8c6d31"
PATHS = {"com": "#222222", "foot": "#888888"}

#: How many frames, evenly spread over the animation, the GIF's one palette is taken from.
PALETTE_FRAMES = 16
#: Colours of the palette.
COLOURS = 32


def frame_indices(t: np.ndarray, fps: float, slowdown: float, hold: float) -> np.ndarray:
    """Sample index of each frame: the last sample at or before each frame's time; ``hold`` s of the
    last posture at the end."""
    duration = float(t[-1] - t[0])
    count = int(np.floor(duration * slowdown * fps)) + 1
    times = t[0] + np.arange(count) / (slowdown * fps)
    idx = np.searchsorted(t, times + 1e-12, side="right") - 1
    return np.concatenate([np.clip(idx, 0, len(t) - 1), np.full(int(round(hold * fps)), len(t) - 1)])


def _font(size: int):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType sizes
        return ImageFont.load_default()


def render_frames(trajectory, *, width: int = 560, extent=EXTENT, fps: float = 25.0, slowdown: float = 4.0,
                  hold: float = 1.0, title: str = "") -> list[Image.Image]:
    """The frames, RGB images ``width`` pixels wide (height from ``extent`` at equal scale)."""
    r = trajectory
    x0, x1, y0, y1 = extent
    scale = 2 * width / (x1 - x0)  # pixels per metre, drawn at twice the size
    size = (2 * width, int(round((y1 - y0) * scale)))

    def px(points) -> list[tuple[float, float]]:
        points = np.atleast_2d(points)
        return [(float((x - x0) * scale), float((y1 - y) * scale)) for x, y in points]

    joints = r.joints
    outline = foot_outline(r.q, r.params)  # the sole (and the ankle above it)
    com, foot = r.com, r.foot
    paths = {"com": px(com), "foot": px(foot)}  # in pixels once; frame k draws the first k + 1 points
    font = _font(28)
    frames = []
    previous = None
    for k in frame_indices(r.t, fps, slowdown, hold):
        if k == previous:  # the held last posture: the same picture
            frames.append(frames[-1])
            continue
        previous = k
        image = Image.new("RGB", size, "white")
        draw = ImageDraw.Draw(image)
        ground = (y1 - 0.0) * scale
        draw.rectangle([0, ground, size[0], size[1]], fill="#e8e1d3")
        draw.line([(0, ground), (size[0], ground)], fill=GROUND, width=3)
        for name in ("foot", "com"):
            if k > 0:
                draw.line(paths[name][: k + 1], fill=PATHS[name], width=2)
        segments = {"foot": outline[k],
                    "shank": [joints["ankle"][k], joints["knee"][k]],
                    "thigh": [joints["knee"][k], joints["hip"][k]],
                    "torso": [joints["hip"][k], joints["head"][k]]}
        for name, ends in segments.items():
            draw.line(px(ends), fill=LINK_COLOURS[name], width=12, joint="curve")
        for point in (joints["ankle"][k], joints["knee"][k], joints["hip"][k]):
            (cx, cy), = px(point)
            draw.ellipse([cx - 8, cy - 8, cx + 8, cy + 8], fill="black")
        (cx, cy), = px(com[k])
        draw.ellipse([cx - 9, cy - 9, cx + 9, cy + 9], outline="black", width=3, fill="white")
        phase = "stance" if r.phase[k] == 0 else "flight" if r.phase[k] == 1 else "landing"
        caption = f"{title}  t = {r.t[k]:.3f} s  {phase}  ({slowdown:g}x slower)".strip()
        draw.text((20, 16), caption, fill="black", font=font)
        frames.append(image.reduce(2, box=(0, 0, 2 * width, 2 * (size[1] // 2))))
    return frames


def _palette(frames: list[Image.Image]) -> Image.Image:
    """One palette for every frame: median cut (:data:`COLOURS`) of :data:`PALETTE_FRAMES` frames spread
    evenly over the animation, side by side."""
    picks = sorted({round(i * (len(frames) - 1) / max(PALETTE_FRAMES - 1, 1)) for i in range(PALETTE_FRAMES)})
    w, h = frames[0].size
    sheet = Image.new("RGB", (w, h * len(picks)), "white")
    for row, k in enumerate(picks):
        sheet.paste(frames[k], (0, row * h))
    return sheet.quantize(colors=COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)


def write_animation(trajectory, path, *, fps: float = 25.0, **options) -> Path:
    """Write the jump as an animated GIF at ``path`` (looping; see the module docstring)."""
    rgb = render_frames(trajectory, fps=fps, **options)
    palette = _palette(rgb)
    frames = [f.quantize(palette=palette, dither=Image.Dither.NONE) for f in rgb]
    path = Path(path)
    write_atomically(path, lambda p: frames[0].save(p, format="GIF", save_all=True, append_images=frames[1:],
                                                     duration=int(round(1000 / fps)), loop=0, optimize=False,
                                                     disposal=1))
    return path
