"""Shared helpers of the figure modules: style, parameter boxes, simulation points, saving."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)  # figures are files; never needs a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STYLE = {
    "font.size": 9,
    "axes.labelsize": 10,
    "axes.titlesize": 10,
    "legend.fontsize": 8,
    "xtick.labelsize": 8.5,
    "ytick.labelsize": 8.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.6,
    "savefig.dpi": 220,
    "savefig.bbox": "tight",
    "mathtext.fontset": "dejavusans",
}


def styled(make):
    """Build the whole figure under STYLE (fonts, ticks) without touching global rcParams."""
    import functools

    @functools.wraps(make)
    def wrapper(*args, **kwargs):
        with plt.rc_context(STYLE):
            return make(*args, **kwargs)

    return wrapper


def new_figure(width: float = 5.2, height: float = 3.9, *, rows: int = 1, height_ratios=None, sharex: bool = False):
    """A figure with one axis (or `rows` stacked axes, e.g. nu(z) above T(z) sharing z)."""
    kw = {"gridspec_kw": {"height_ratios": height_ratios}} if height_ratios else {}
    fig, ax = plt.subplots(rows, 1, figsize=(width, height), constrained_layout=True, sharex=sharex, **kw)
    fig._vibrobed_style = STYLE  # noqa: SLF001  - remembered for save()
    return fig, ax


def restitution_from_epsilon(epsilon: float, N: float, sigma: float = 1.0) -> float:
    """e from the low-density relation epsilon = pi N sigma (1 - e^2) / (4 sqrt 2) (issue 2, DESIGN)."""
    one_minus_e2 = 4.0 * math.sqrt(2.0) * epsilon / (math.pi * N * sigma)
    if not 0.0 < one_minus_e2 < 1.0:
        raise ValueError(f"epsilon = {epsilon} with N sigma = {N * sigma} gives no e in (0, 1)")
    return math.sqrt(1.0 - one_minus_e2)


def parameter_box(ax, lines, loc="upper right"):
    from matplotlib.offsetbox import AnchoredText

    at = AnchoredText("\n".join(lines), loc=loc, frameon=True, prop={"size": 8})
    at.patch.set_boxstyle("round,pad=0.3,rounding_size=0.2")
    at.patch.set_edgecolor("0.6")
    at.patch.set_alpha(0.9)
    ax.add_artist(at)


def footnote(fig, text: str):
    fig.text(0.01, -0.01, text, ha="left", va="top", fontsize=7, color="0.3")


def _column(sim, *names):
    for n in names:
        try:
            return np.asarray(sim[n], dtype=float)
        except (KeyError, IndexError, TypeError):
            continue
    return None


def plot_points(ax, sim, xkey, ykey, *, xerr_key=None, yerr_key=None, label="simulation", **kw):
    """Simulation points with error bars from a DataFrame or a dict of arrays (None: nothing)."""
    if sim is None:
        return None
    x, y = _column(sim, xkey), _column(sim, ykey)
    if x is None or y is None:
        raise ValueError(f"simulation points need columns {xkey!r} and {ykey!r}")
    xerr = _column(sim, xerr_key) if xerr_key else None
    yerr = _column(sim, yerr_key) if yerr_key else None
    style = dict(fmt="o", ms=3.5, mfc="white", mew=1.0, capsize=1.5, elinewidth=0.8, zorder=5)
    style.update(kw)
    return ax.errorbar(x, y, xerr=xerr, yerr=yerr, label=label, **style)


def save(fig, path) -> Path:
    """Write fig to path (.png or .pdf); the parent directory is created."""
    path = Path(path)
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ValueError(f"figure file must end in .png, .pdf or .svg, got {path.name!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    with plt.rc_context(getattr(fig, "_vibrobed_style", STYLE)):
        fig.savefig(path)
    return path
