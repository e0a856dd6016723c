"""The figures of a sweep directory (`vibrobed sweep`): every observable against every axis.

One figure per axis, the observables as its panels (T, Tx, Ty, h, x, Cpp, D, S, epsilon as the
table has them; Z, collision_rate for a box): a physicist sweeping U0 asks how the whole bed
responds to U0, and panels sharing the abscissa show that at a glance, where one file per
observable would scatter it over many files. In each panel:

- the simulation, from `results.csv`, one series (colour) per combination of the other axes,
  named in the legend: every replica as a small open marker with its block-average error bar,
  and, where a point has 2 or more replicas, their mean as a filled marker whose error bar is the
  standard error of the replicas (std / sqrt(n)): the spread between independent runs, which
  block errors of one run can miss in a slowly fluctuating bed;
- the theory of every model in the table (`theory_<model>_<key>`): its values at the points
  (small crosses), and, where the axis is a theory input (drive.U0, physics.e, physics.g,
  physics.sigma, physics.mu, system.n_disks, system.width), a smooth curve over the axis range
  computed by `vibrobed.sweep.table.theory_columns` (the function of the table's theory columns)
  at the configs of the series with the axis value replaced. Where the axis is not a theory input
  (physics.T, run.duration, ...) the theory is the same at every point, drawn as a line through
  the points.

Failed and unfinished points are left out and listed in the figure's footnote. A row under the
panels (an axes without frame, gid "key") holds the legend and the footnote (gid "footnote"). Every
artist has a gid ("sim:replicas:T:<series>", "sim:mean:T:<series>", "theory:dense:T:<series>:points",
"theory:dense:T:<series>:curve", <series> as `series_label` names it) by which tests find it.

    figs = make(directory)                # {axis: Figure}
    plot(directory, out_dir)              # out_dir/<axis>.png for every axis
"""

from __future__ import annotations

import copy
import json
import math
import os
import textwrap
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.ticker import NullFormatter, ScalarFormatter

from ._common import STYLE, plt
from .run_plot import THEORY_LABEL, THEORY_STYLE

__all__ = ["SweepTable", "load", "make", "make_axis", "plot", "OBSERVABLES", "THEORY_INPUTS", "PLOTS_DIR",
           "series_label", "theory_curve"]

#: the observables drawn, in panel order, with their axis labels (those the table has are drawn)
OBSERVABLES = {"T": "T", "h": "h (centre of mass)", "x": r"$x = 2(h-h_0)/\sigma$", "Cpp": r"$C_{pp}$",
               "D": "D (pair dissipation)", "S": "S (floor input)", "epsilon": r"$\epsilon = U_0^2/T$",
               "Tx": r"$T_x$", "Ty": r"$T_y$"}
#: the observables of a box sweep (a table with Z)
BOX_OBSERVABLES = {"Z": "Z = pA/(nT)", "collision_rate": "collision rate", "T": "T"}
#: config fields that `theory_columns` passes to the theory (N = n_disks / width, g, e, U0, sigma, mu;
#: the waveform too, but it is not a number): only along these is the theory a curve
THEORY_INPUTS = ("drive.U0", "physics.e", "physics.g", "physics.sigma", "physics.mu", "system.n_disks",
                 "system.width")
#: the plots' directory inside a sweep directory
PLOTS_DIR = "plots"
#: abscissae of a smooth theory curve
CURVE_POINTS = 21
REPLICA_STYLE = dict(fmt="o", ms=3.2, mfc="white", mew=0.9, capsize=1.5, elinewidth=0.7, alpha=0.75, zorder=4)
MEAN_STYLE = dict(fmt="o", ms=5.0, mew=0.9, capsize=2.5, elinewidth=1.2, zorder=6)
#: line styles of the models the run figure has none for (the colour is the series')
EXTRA_THEORY_STYLE = {"hydro-aniso": dict(ls="-.", lw=1.4)}


def theory_style(model: str) -> dict:
    """Line style (ls, lw) of a model: that of the run figure (`run_plot`), else dash-dotted."""
    style = THEORY_STYLE.get(model) or EXTRA_THEORY_STYLE.get(model) or dict(ls="-.", lw=1.3)
    return {"ls": style.get("ls", "-"), "lw": style.get("lw", 1.3)}


@dataclass(frozen=True)
class SweepTable:
    """The table of a sweep directory and the configs of its points (from the store's records)."""

    directory: Path
    table: pd.DataFrame
    axes: list  # the dotted axis columns, in table order
    configs: dict  # key -> resolved config of the point's record

    @property
    def not_ok(self) -> pd.DataFrame:
        return self.table[self.table["status"] != "ok"]

    @property
    def models(self) -> list[str]:
        """Models with theory columns, in table order."""
        out = []
        for c in self.table.columns:
            if c.startswith("theory_"):
                model = c.split("_")[1]
                if model not in out:
                    out.append(model)
        return out

    @property
    def labels(self) -> dict:
        """{observable: axis label} of the observables drawn: a bed's, or a box's for a table with Z."""
        names = BOX_OBSERVABLES if "Z" in self.table.columns else OBSERVABLES
        return {k: v for k, v in names.items() if k in self.table.columns and self.table[k].notna().any()}


def load(directory) -> SweepTable:
    """Read DIR/results.csv and the configs of DIR/store; one ValueError naming what is missing."""
    directory = Path(directory)
    csv = directory / "results.csv"
    if not csv.is_file():
        raise ValueError(f"{directory}: no results.csv; `vibrobed plot DIR` draws a directory of `vibrobed sweep`")
    table = pd.read_csv(csv)
    for col in ("status", "replica", "key"):
        if col not in table.columns:
            raise ValueError(f"{csv}: no column {col!r}; not a table of `vibrobed sweep`")
    axes = [c for c in table.columns if "." in c]
    configs = {}
    for key in table["key"].dropna().unique():
        path = directory / "store" / f"{key}.json"
        if path.is_file():
            configs[key] = json.loads(path.read_text()).get("config")
    return SweepTable(directory, table, axes, configs)


# ------------------------------------------------------------------------------------------ pieces
def _numeric(values) -> bool:
    return all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) for v in values)


def series_label(values: dict) -> str:
    """'physics.e = 0.9, system.n_disks = 64' (the other axes of a series); '' without other axes."""
    return ", ".join(f"{k} = {v:g}" if isinstance(v, (float, np.floating)) else f"{k} = {v}" for k, v in values.items())


def dependent_axes(st: SweepTable, axis: str) -> list[str]:
    """The other axes whose value is fixed by `axis` (the axes of a zip sweep, which vary together);
    an axis with one value is not one: it labels the series."""
    out = []
    for a in st.axes:
        if a != axis and st.table[a].nunique(dropna=False) > 1:
            if (st.table.groupby(axis, sort=False, dropna=False)[a].nunique(dropna=False) <= 1).all():
                out.append(a)
    return out


def _series(st: SweepTable, axis: str) -> list[tuple[dict, pd.DataFrame]]:
    """(values of the other axes, rows) for every combination of the independent other axes, in
    table order (a zip sweep is one series: its axes vary together)."""
    tied = dependent_axes(st, axis)
    others = [a for a in st.axes if a != axis and a not in tied]
    if not others:
        return [({}, st.table)]
    out = []
    for values, rows in st.table.groupby(others, sort=False, dropna=False):
        values = values if isinstance(values, tuple) else (values,)
        out.append((dict(zip(others, (v.item() if hasattr(v, "item") else v for v in values))), rows))
    return out


def _abscissa(values, categories: list | None) -> np.ndarray:
    if categories is None:
        return np.asarray(values, dtype=float)
    return np.array([categories.index(v) for v in values], dtype=float)


def _set_path(config: dict, path: str, value) -> dict:
    out = copy.deepcopy(config)
    section, field = path.split(".")
    out.setdefault(section, {})[field] = value
    return out


def theory_curve(config: dict, axis: str, grid) -> dict[str, np.ndarray]:
    """{theory column: values along `grid`}: `theory_columns` of `config` with `axis` set to each value."""
    from vibrobed.config import ConfigError
    from vibrobed.sweep.table import theory_columns

    rows = []
    with np.errstate(all="ignore"), warnings.catch_warnings():  # a model without a solution is a NaN, not news
        warnings.simplefilter("ignore", RuntimeWarning)
        for v in grid:
            try:
                rows.append(theory_columns(_set_path(config, axis, v)))
            except ConfigError:  # a value the config does not accept (e.g. e > 1): no theory there
                rows.append({})
    keys = {k for r in rows for k in r}
    return {k: np.array([r.get(k, math.nan) for r in rows], dtype=float) for k in keys}


def _grid(values, log: bool, integer: bool, n: int) -> np.ndarray:
    lo, hi = float(np.min(values)), float(np.max(values))
    grid = np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)
    if integer:
        grid = np.unique(np.round(grid).astype(int))
    grid = np.union1d(grid, np.asarray(values, dtype=grid.dtype))  # the curve passes through the points exactly
    return grid


def _errorbar(ax, x, y, yerr, gid: str, **style):
    c = ax.errorbar(x, y, yerr=yerr, **style)
    c.lines[0].set_gid(gid)
    for bars in c.lines[2]:
        bars.set_gid(f"{gid}:err")
    return c


def _footnote(st: SweepTable) -> str:
    bad = st.not_ok
    if bad.empty:
        return ""
    parts = []
    for _, r in bad.iterrows():
        where = series_label({a: r[a] for a in st.axes}) or "the base"
        err = r.get("error")
        err = "" if not isinstance(err, str) else f": {err}"
        parts.append(f"{where}, replica {int(r['replica'])} ({r['status']}{err})")
    text = f"Left out, {len(parts)} run(s) not ok: " + "; ".join(parts)
    return "\n".join(textwrap.wrap(text, 150, subsequent_indent="    "))


# ------------------------------------------------------------------------------------------ figure
def make_axis(st: SweepTable, axis: str, *, curve_points: int = CURVE_POINTS):
    """The figure of one axis: a panel per observable (see the module docstring); a smooth theory
    curve has `curve_points` abscissae spread over the axis range besides the points themselves."""
    with plt.rc_context(STYLE):
        return _figure(st, axis, curve_points)


def _figure(st: SweepTable, axis: str, curve_points: int):
    labels = st.labels
    obs = list(labels)
    if axis not in st.axes:
        raise ValueError(f"{st.directory}: no axis {axis!r} (axes: {', '.join(st.axes) or 'none'})")
    all_values = st.table[axis].tolist()
    categories = None if _numeric(all_values) else list(dict.fromkeys(all_values))
    positive = categories is None and min(all_values) > 0
    log = positive and max(all_values) / min(all_values) > 10.0
    integer = categories is None and all(float(v).is_integer() for v in all_values) and axis == "system.n_disks"
    tied = dependent_axes(st, axis)
    # a smooth curve only where nothing else the theory depends on varies along the axis
    curve_axis = (categories is None and axis in THEORY_INPUTS and len(set(all_values)) > 1
                  and not any(a in THEORY_INPUTS for a in tied))

    ncol = min(3, max(1, len(obs)))
    nrow = max(1, math.ceil(len(obs) / ncol))
    note = _footnote(st)
    # a row under the panels for the legend and the footnote (the layout keeps them apart)
    key_height = 0.45 + 0.13 * (note.count("\n") + 1 if note else 0)
    fig = plt.figure(figsize=(4.0 * ncol, 3.0 * nrow + key_height + 0.3), constrained_layout=True)
    gs = fig.add_gridspec(nrow + 1, ncol, height_ratios=[3.0] * nrow + [key_height])
    axs = [fig.add_subplot(gs[r, c]) for r in range(nrow) for c in range(ncol)]
    key_ax = fig.add_subplot(gs[nrow, :], gid="key")
    key_ax.axis("off")
    panels = {k: axs[i] for i, k in enumerate(obs)}
    for ax in axs[len(obs):]:
        ax.set_visible(False)
    series = _series(st, axis)
    colours = {i: f"C{i % 10}" for i in range(len(series))}
    for i, (values, rows) in enumerate(series):
        label = series_label(values)
        colour = colours[i]
        ok = rows[rows["status"] == "ok"]
        curve = None
        if curve_axis and st.models:
            config = next((st.configs[k] for k in rows["key"].dropna() if st.configs.get(k)), None)
            if config is not None:
                grid = _grid(rows[axis].to_numpy(dtype=float), log, integer, curve_points)
                curve = (grid, theory_curve(config, axis, grid))
        for key, ax in panels.items():
            _simulation(ax, ok, axis, key, label, colour, categories)
            _theory(ax, st, rows, axis, key, label, colour, categories, curve)
    for key, ax in panels.items():
        ax.set_ylabel(labels[key])
        ax.set_xlabel(axis)
        if log:
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(NullFormatter())  # "2x10^0 3x10^0 ..." would overlap
            values = sorted(set(all_values))
            if len(values) <= 8:  # ticks at the sweep's own values
                ax.set_xticks(values, [f"{v:g}" for v in values])
            else:
                ax.xaxis.set_major_formatter(ScalarFormatter())
        if categories is not None:
            ax.set_xticks(range(len(categories)), [str(c) for c in categories])
        ax.grid(alpha=0.25, lw=0.5)
    if panels:
        _legend(key_ax, panels[obs[0]], st)
    replicas = int(st.table["replica"].max()) + 1 if len(st.table) else 1
    title = f"{st.directory}: observables against {axis}"
    if tied:
        title += f" ({', '.join(tied)} varying with it)"
    if replicas > 1:
        title += (f" ({replicas} replicas: open markers each with its block error, filled markers their mean "
                  "+- std/sqrt(n))")
    fig.suptitle(title, fontsize=9)
    if note:
        key_ax.text(0.0, 0.0, note, transform=key_ax.transAxes, ha="left", va="bottom", fontsize=7, color="0.3",
                    gid="footnote")
    return fig


def _simulation(ax, ok: pd.DataFrame, axis: str, key: str, label: str, colour: str, categories) -> None:
    if ok.empty or key not in ok.columns:
        return
    gid = f"{key}:{label}"
    err = ok[f"{key}_err"].to_numpy(dtype=float) if f"{key}_err" in ok.columns else None
    x = _abscissa(ok[axis].tolist(), categories)
    y = ok[key].to_numpy(dtype=float)
    grouped = ok.groupby(axis, sort=False)
    many = grouped.size().max() > 1
    # with replicas the mean carries the series' label; alone, each point does
    _errorbar(ax, x, y, err, f"sim:replicas:{gid}", color=colour, label=None if many else (label or "simulation"),
              **REPLICA_STYLE)
    if many:
        mx, my, me = [], [], []
        for value, g in grouped:
            v = g[key].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            if len(v) == 0:
                continue
            mx.append(_abscissa([value], categories)[0])
            my.append(float(np.mean(v)))
            me.append(float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan)
        _errorbar(ax, np.array(mx), np.array(my), np.array(me), f"sim:mean:{gid}", color=colour,
                  label=label or "simulation (mean of replicas)", **MEAN_STYLE)


def _theory(ax, st: SweepTable, rows: pd.DataFrame, axis: str, key: str, label: str, colour: str, categories,
            curve) -> None:
    for model in st.models:
        col = f"theory_{model}_{key}"
        if col not in rows.columns:
            continue
        style = theory_style(model)
        pts = rows.drop_duplicates(subset=[axis])  # replicas share their point's theory
        x = _abscissa(pts[axis].tolist(), categories)
        y = pts[col].to_numpy(dtype=float)
        if not np.isfinite(y).any():
            continue
        gid = f"theory:{model}:{key}:{label}"
        ax.plot(x, y, ls="none", marker="x", ms=4, mew=0.9, color=colour, gid=f"{gid}:points", zorder=3)
        if curve is not None and col in curve[1]:
            ax.plot(curve[0], curve[1][col], color=colour, lw=style.get("lw", 1.3), ls=style.get("ls", "-"),
                    alpha=0.8, gid=f"{gid}:curve", zorder=2)
        elif len(x) > 1:  # not a theory input: the same value along the axis
            order = np.argsort(x)
            ax.plot(x[order], y[order], color=colour, lw=style.get("lw", 1.3), ls=style.get("ls", "-"), alpha=0.8,
                    gid=f"{gid}:curve", zorder=2)


def _legend(key_ax, ax, st: SweepTable) -> None:
    """The legend of the series of panel `ax` and of the theories, at the top of the key row."""
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    if len(st.table) and st.table["replica"].max() > 0:
        handles.append(Line2D([], [], ls="none", marker="o", ms=3.2, mfc="white", color="0.3"))
        labels.append("each replica (block error)")
    for model in st.models:
        style = theory_style(model)
        handles.append(Line2D([], [], color="0.3", lw=style.get("lw", 1.3), ls=style.get("ls", "-"), marker="x",
                              ms=4))
        labels.append(THEORY_LABEL.get(model, f"{model} theory"))
    if handles:
        key_ax.legend(handles, labels, loc="upper center", ncol=min(6, len(handles)), fontsize=7.5, frameon=False,
                      borderaxespad=0.0)


def make(directory, *, curve_points: int = CURVE_POINTS) -> dict:
    """{axis: Figure} of a sweep directory, one figure per axis ({} for a sweep without axes)."""
    st = load(directory)
    return {axis: make_axis(st, axis, curve_points=curve_points) for axis in st.axes}


def plot(directory, out_dir=None, *, curve_points: int = CURVE_POINTS) -> list[Path]:
    """Write `<out_dir>/<axis>.png` for every axis of the sweep in `directory` (default out_dir:
    `directory`/plots, created); returns the paths. The plots are derived from results.csv and
    redrawn each time, like the table; each is written to a temporary file and renamed."""
    st = load(directory)
    if not st.axes:
        return []
    out_dir = Path(out_dir) if out_dir is not None else Path(directory) / PLOTS_DIR
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"{out_dir}: not a directory; the plots of a sweep go into a directory (one PNG per axis)")
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for axis in st.axes:
        fig = make_axis(st, axis, curve_points=curve_points)
        path = out_dir / f"{axis}.png"
        tmp = out_dir / f".{path.name}.{os.getpid()}.partial"
        try:
            with plt.rc_context({**STYLE, "savefig.dpi": 75}):  # 9 panels: 900 px wide, ~140 KB
                fig.savefig(tmp, format="png", pil_kwargs={"optimize": True})
            os.replace(tmp, path)
        finally:
            plt.close(fig)
            tmp.unlink(missing_ok=True)
        paths.append(path)
    return paths
