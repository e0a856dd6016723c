"""Pictures: disks are real circles of radius sigma/2, coloured by speed; snapshot and movie files."""

import shutil

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from PIL import Image

from vibrobed.io import H5MDWriter
from vibrobed.io.pictures import draw_bed, movie, snapshot

PX = 100  # pixels per unit length in the test canvas


def render(position, velocity, radius=0.5, width=4.0, floor_y=None, norm=None):
    fig = Figure(figsize=(width, 4), dpi=PX)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_axis_off()
    draw_bed(ax, np.array(position, float), np.array(velocity, float), radius, width, floor_y=floor_y, norm=norm)
    ax.set_ylim(0, 4)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)


def disk_pixels(img, above_row=None):
    """Pixels that are neither white nor the grey floor fill, weighted by coverage."""
    rgb = img if above_row is None else img[:above_row]
    white = np.array([255, 255, 255])
    return np.sum(np.abs(rgb - white).max(axis=2) > 127)


def test_disk_is_a_circle_of_its_radius():
    img = render([[2.0, 2.0]], [[1.0, 0.0]])
    area = disk_pixels(img)
    assert area == pytest.approx(np.pi * 0.25 * PX**2, rel=0.02)
    rows = np.nonzero(np.abs(img - 255).max(axis=2).max(axis=1) > 127)[0]
    cols = np.nonzero(np.abs(img - 255).max(axis=2).max(axis=0) > 127)[0]
    assert rows.size == pytest.approx(PX, abs=3) and cols.size == pytest.approx(PX, abs=3)  # diameter 1


def test_periodic_image_completes_a_disk_crossing_the_edge():
    img = render([[0.2, 2.0]], [[1.0, 0.0]])
    assert disk_pixels(img) == pytest.approx(np.pi * 0.25 * PX**2, rel=0.02)
    assert np.abs(img[200, -5] - 255).max() > 127  # the image shows up at the right edge


def test_colour_is_speed_on_the_colormap():
    norm = Normalize(0.0, 2.0)
    img = render([[1.0, 2.0], [3.0, 2.0]], [[0.0, 0.0], [0.0, 2.0]], norm=norm)
    cmap = matplotlib.colormaps["viridis"]
    slow = np.array(cmap(0.0)[:3]) * 255
    fast = np.array(cmap(1.0)[:3]) * 255
    np.testing.assert_allclose(img[200, 100], slow, atol=2)
    np.testing.assert_allclose(img[200, 300], fast, atol=2)


def test_floor_is_drawn_as_a_line_with_fill_below():
    img = render([[2.0, 2.5]], [[0.0, 0.0]], floor_y=1.0)
    below = img[400 - 50, 50]  # y = 0.5, below the floor: grey fill
    assert np.all(np.abs(below - 217) <= 2)
    line_row = 400 - PX  # y = 1.0
    assert img[line_row - 1 : line_row + 2, 50].min() < 60  # black line


@pytest.fixture
def h5file(tmp_path):
    p = tmp_path / "run.h5"
    rng = np.random.default_rng(0)
    n = 30
    with H5MDWriter(p, n_disks=n, width=30.0) as w:
        for k in range(4):
            pos = np.column_stack([np.arange(n) + 0.5 + 0.2 * k, 0.5 + 0.5 * (np.arange(n) % 3)])
            w.write_frame(k, 0.5 * k, pos, rng.normal(size=(n, 2)), floor_y=0.0)
    return p


def test_snapshot_png_and_pdf(h5file, tmp_path):
    png = tmp_path / "bed.png"
    snapshot(h5file, png, frame=1, dpi=100)
    with Image.open(png) as im:
        w, h = im.size
        assert im.format == "PNG" and w > 3 * h  # a wide bed stays wide: aspect equal
    pdf = tmp_path / "bed.pdf"
    snapshot(h5file, pdf)
    assert pdf.read_bytes().startswith(b"%PDF")
    with pytest.raises(ValueError, match="out of range"):
        snapshot(h5file, png, frame=10)


def test_movie_gif_has_every_frame(h5file, tmp_path):
    out = tmp_path / "bed.gif"
    assert movie(h5file, out, fps=4) == 4
    with Image.open(out) as im:
        assert im.n_frames == 4 and im.info["duration"] == 250
    assert movie(h5file, tmp_path / "s.gif", stride=2) == 2
    with pytest.raises(ValueError, match="gif or .mp4"):
        movie(h5file, tmp_path / "bed.avi")


@pytest.mark.skipif(shutil.which("ffmpeg") is not None, reason="ffmpeg present")
def test_mp4_without_ffmpeg_is_a_clear_error(h5file, tmp_path):
    with pytest.raises(RuntimeError, match="ffmpeg"):
        movie(h5file, tmp_path / "bed.mp4")


def test_wide_beds_are_cut_into_strips(tmp_path):
    from vibrobed.io.pictures import auto_strips, bed_figure

    assert auto_strips(40.0, 10.0) == 1
    assert auto_strips(1000.0, 25.0) == 4  # 1000 / (12 * 25) -> 4 strips
    assert auto_strips(1e6, 1.0) == 12
    fig, axes = bed_figure(1000.0, (-1.0, 24.0), strips=4)
    assert [ax.get_xlim() for ax in axes] == [(0, 250), (250, 500), (500, 750), (750, 1000)]
    # a disk on the boundary of two strips shows half in each: the area is conserved
    fig = Figure(figsize=(4, 8), dpi=PX)
    FigureCanvasAgg(fig)
    ax1 = fig.add_axes([0, 0.5, 1, 0.5])
    ax2 = fig.add_axes([0, 0, 1, 0.5])
    for k, ax in enumerate((ax1, ax2)):
        ax.set_axis_off()
        draw_bed(ax, np.array([[4.0, 2.0]]), np.zeros((1, 2)), 0.5, 8.0, xlim=(4.0 * k, 4.0 * (k + 1)))
        ax.set_ylim(0, 4)
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)
    assert disk_pixels(img) == pytest.approx(np.pi * 0.25 * PX**2, rel=0.03)
    with pytest.raises(ValueError, match="strips"):
        bed_figure(10.0, (0.0, 1.0), strips=0)


@pytest.mark.skipif(shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None, reason="needs ffmpeg")
def test_mp4_movie_with_ffmpeg(h5file, tmp_path):
    import subprocess

    out = tmp_path / "bed.mp4"
    assert movie(h5file, out, fps=4) == 4
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-show_entries", "stream=nb_read_frames",
                            "-of", "csv=p=0", str(out)], capture_output=True, text=True, check=True)
    assert int(probe.stdout.strip()) == 4
