"""Pictures of a bed: one snapshot (PNG/PDF/SVG) and movies (GIF via pillow, MP4 via ffmpeg).

Disks are drawn as real circles of their radius in data units (aspect equal), coloured by
speed, with periodic images across the x boundaries and the floor surface y_w as a line.
Drawing uses matplotlib's object API (no pyplot state), so it is safe in libraries and tests.
"""

from __future__ import annotations

import os
import shutil

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from vibrobed.io.export import frame_indices
from vibrobed.io.h5md import H5MDReader

__all__ = ["draw_bed", "snapshot", "movie", "bed_figure", "auto_strips"]


def _with_images(x, y, radius, speed, width):
    """Add periodic copies of disks that cross x = 0 or x = width."""
    x = np.mod(x, width)
    left = x < radius
    right = x > width - radius
    xs = np.concatenate([x, x[left] + width, x[right] - width])
    ys = np.concatenate([y, y[left], y[right]])
    rs = np.concatenate([radius, radius[left], radius[right]])
    ss = np.concatenate([speed, speed[left], speed[right]])
    return xs, ys, rs, ss


def draw_bed(ax, position, velocity, radius, width, floor_y=None, norm=None, cmap="viridis", periodic=True,
             xlim=None):
    """Draw disks on `ax` (circles of the given radius, coloured by |v|); returns the collection.

    xlim (default (0, width)) is the visible x range: only disks reaching into it are drawn.
    """
    position = np.asarray(position, dtype=float)
    speed = np.linalg.norm(np.asarray(velocity, dtype=float), axis=1)
    r = np.broadcast_to(np.asarray(radius, dtype=float), speed.shape)
    if periodic:
        x, y, r, s = _with_images(position[:, 0], position[:, 1], r, speed, width)
    else:
        x, y, s = position[:, 0], position[:, 1], speed
    x_lo, x_hi = (0.0, width) if xlim is None else xlim
    keep = (x + r > x_lo) & (x - r < x_hi)
    x, y, r, s = x[keep], y[keep], r[keep], s[keep]
    coll = EllipseCollection(2 * r, 2 * r, np.zeros_like(r), units="xy", offsets=np.column_stack([x, y]),
                             offset_transform=ax.transData, cmap=cmap, norm=norm, linewidths=0)
    coll.set_array(s)
    ax.add_collection(coll)
    if floor_y is not None:
        ax.axhline(floor_y, color="k", lw=1.2, zorder=3)
        ax.add_patch(Rectangle((x_lo, floor_y - 1e6), x_hi - x_lo, 1e6, color="0.85", zorder=0, lw=0))
    ax.set_aspect("equal")
    ax.set_xlim(x_lo, x_hi)
    return coll


def _limits(reader: H5MDReader, frames) -> tuple[float, float, float]:
    """(y low, y high, speed colour maximum) over the frames; a periodic box shows [0, height]."""
    r = float(np.max(reader.radius))
    lo, hi, vmax = np.inf, -np.inf, 0.0
    for i in frames:
        f = reader.frame(i)
        y = f.position[:, 1]
        floor = f.floor_y if f.floor_y is not None else 0.0
        lo = min(lo, floor - 2 * r, float(np.min(y)) - 2 * r)
        hi = max(hi, float(np.max(y)) + 2 * r)
        vmax = max(vmax, float(np.percentile(np.linalg.norm(f.velocity, axis=1), 99)))
    height = float(reader.edges[1])
    if reader.kind == "box" and np.isfinite(height):
        lo, hi = 0.0, height
    return lo, hi, vmax if vmax > 0 else 1.0


def auto_strips(width: float, span: float, max_aspect: float = 12.0, max_strips: int = 12) -> int:
    """How many stacked strips keep each strip no wider than max_aspect times its height."""
    return int(np.clip(np.ceil(width / (max_aspect * span)), 1, max_strips))


def bed_figure(width: float, y_range: tuple[float, float], strips: int = 1, inches: float = 10.0, dpi: int = 120):
    """An Agg figure with `strips` stacked axes, each showing width/strips of the bed at aspect 1.

    A wide bed (e.g. 3200 disks over 1000 sigma) cut into strips stays legible.
    Returns (figure, list of axes from left part of the bed to right).
    """
    if strips < 1:
        raise ValueError(f"strips: must be >= 1, got {strips}")
    span = y_range[1] - y_range[0]
    w = width / strips
    h_strip = float(np.clip(inches * span / w, 0.6, 14.0))
    fig = Figure(figsize=(inches + 1.5, strips * (h_strip + 0.35) + 0.9), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = list(np.atleast_1d(fig.subplots(strips, 1, squeeze=False)[:, 0]))
    for k, ax in enumerate(axes):
        ax.set_xlim(k * w, (k + 1) * w)
        ax.set_ylim(*y_range)
        ax.set_ylabel("y / sigma")
    axes[-1].set_xlabel("x / sigma")
    return fig, axes


def _render(reader, i, y_range, norm, cmap, fig, axes):
    f = reader.frame(i)
    width = float(reader.edges[0])
    w = width / len(axes)
    coll = None
    for k, ax in enumerate(axes):
        coll = draw_bed(ax, f.position, f.velocity, reader.radius, width, f.floor_y, norm=norm, cmap=cmap,
                        periodic=reader.boundary[0] == "periodic", xlim=(k * w, (k + 1) * w))
        ax.set_ylim(*y_range)
    axes[0].set_title(f"t = {f.time:.6g}   frame {f.index}   {f.position.shape[0]} disks")
    return coll


def _strips(strips, width, y_range) -> int:
    if strips is None or strips == 0:
        return auto_strips(width, y_range[1] - y_range[0])
    if strips < 0:
        raise ValueError(f"strips: must be >= 0 (0 = automatic), got {strips}")
    return int(strips)


def snapshot(h5path, out, frame: int = -1, dpi: int = 150, cmap: str = "viridis", strips: int | None = None) -> str:
    """Draw one frame of an H5MD file to `out` (format from the extension: png, pdf, svg).

    strips: number of stacked strips the bed is cut into (None or 0: automatic, so that a wide
    bed stays legible).
    """
    with H5MDReader(h5path) as r:
        (i,) = frame_indices(r.n_frames, frame, name="frame")
        lo, hi, vmax = _limits(r, [i])
        width = float(r.edges[0])
        fig, axes = bed_figure(width, (lo, hi), strips=_strips(strips, width, (lo, hi)), dpi=dpi)
        coll = _render(r, i, (lo, hi), Normalize(0.0, vmax), cmap, fig, axes)
        fig.colorbar(coll, ax=axes, label="speed |v|", shrink=0.9)
        fig.savefig(out, dpi=dpi)
    return os.fspath(out)


def movie(h5path, out, fps: float = 10.0, stride: int = 1, max_frames: int | None = None, dpi: int = 80,
          cmap: str = "viridis", strips: int | None = None) -> int:
    """Animate the frames (every `stride`-th, at most `max_frames`) to GIF or MP4; returns frames drawn.

    Axes and colour scale are fixed over the movie. MP4 needs ffmpeg on PATH; GIF uses pillow.
    """
    from PIL import Image  # pillow only needed here

    ext = os.path.splitext(os.fspath(out))[1].lower()
    if ext not in (".gif", ".mp4"):
        raise ValueError(f"out: movie format must be .gif or .mp4, got {ext!r}")
    if ext == ".mp4" and shutil.which("ffmpeg") is None:
        raise RuntimeError("MP4 needs ffmpeg on PATH (not found); write a .gif instead")
    if not fps > 0:
        raise ValueError(f"fps: must be > 0, got {fps}")
    if stride < 1:
        raise ValueError(f"stride: must be >= 1, got {stride}")
    if max_frames is not None and max_frames < 1:
        raise ValueError(f"max_frames: must be >= 1 (or None for all), got {max_frames}")
    with H5MDReader(h5path) as r:
        idx = frame_indices(r.n_frames)[::stride]
        if max_frames is not None:
            idx = idx[: int(max_frames)]
        lo, hi, vmax = _limits(r, idx)
        norm = Normalize(0.0, vmax)
        width = float(r.edges[0])
        fig, axes = bed_figure(width, (lo, hi), strips=_strips(strips, width, (lo, hi)), dpi=dpi)
        images = []
        writer = None
        for n, i in enumerate(idx):
            for ax in axes:
                for artist in list(ax.collections) + list(ax.patches) + list(ax.lines):
                    artist.remove()
            coll = _render(r, i, (lo, hi), norm, cmap, fig, axes)
            if n == 0:
                fig.colorbar(coll, ax=axes, label="speed |v|", shrink=0.9)
            if ext == ".gif":
                fig.canvas.draw()
                images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3]).quantize(colors=255))
            else:
                if writer is None:
                    from matplotlib.animation import FFMpegWriter

                    writer = FFMpegWriter(fps=fps)
                    writer.setup(fig, os.fspath(out), dpi=dpi)
                writer.grab_frame()
        if ext == ".gif":
            images[0].save(out, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
        elif writer is not None:
            writer.finish()
    return len(idx)
