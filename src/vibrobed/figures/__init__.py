"""The paper's figures: one module per figure, each `make(...) -> Figure` (theory lines).

Every `make` accepts `sim=None`: simulation points (a DataFrame or dict of arrays, with error
columns) drawn on top of the theory; `vibrobed reproduce` (figures.pipeline) runs the beds for them.
`eps-scan` (figures/eps_scan.py) is issue 10's: theory models against the simulated eps series.
`figures.run_plot.make(path)` is the figure of one run file of the user's (`vibrobed plot`).
"""

from __future__ import annotations

from importlib import import_module

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "eps-scan")


def make(name: str, **kwargs):
    """The figure `name` (one of FIGURES) as a matplotlib Figure."""
    if name not in FIGURES:
        raise ValueError(f"figure must be one of {list(FIGURES)}, got {name!r}")
    return import_module(f"vibrobed.figures.{name.replace('-', '_')}").make(**kwargs)  # eps-scan: eps_scan.py


def save(fig, path):
    from ._common import save as _save

    return _save(fig, path)


__all__ = ["FIGURES", "make", "save"]
