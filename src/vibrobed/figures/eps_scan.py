"""Figure `eps-scan` (issue 10): how far each theory model holds as epsilon = U0^2/T grows.

The eps series: Fig. 1's bed (N sigma = 3, g = 1, U0 = 6) with e from the caption value of eps
through the low-density relation eps = pi N sigma (1-e^2) / (4 sqrt 2) (figures.points.EPS_SERIES).
With simulation points: T_sim / T_model and h_sim / h_model against eps for every model in
`models` (default: every model of vibrobed.theory.MODELS, so a new model joins by name), with
the simulation's error bars.  Theory only: T_model / T_dense and h_model / h_dense.
"""

from __future__ import annotations

import textwrap

import numpy as np

from vibrobed.theory import MODELS, InfeasibleBedError, TheoryInputError, solve

from ._common import STYLE, footnote, styled

MODEL_STYLES = {
    "dense": dict(color="C0", marker="o", ls="-"),
    "dilute": dict(color="C3", marker="s", ls=":"),
    "hydro": dict(color="C2", marker="D", ls="--"),
    "hydro-aniso": dict(color="C4", marker="^", ls="-."),
}
YLIM = (0.2, 2.0)  # the widest y range; ratios outside it are listed in the caption


def _models(models) -> tuple[str, ...]:
    models = tuple(MODELS) if models is None else tuple(models)
    unknown = [m for m in models if m not in MODELS]
    if unknown:
        raise ValueError(f"models: unknown {unknown}; the theory offers {list(MODELS)}")
    if not models:
        raise ValueError("models: give at least one model")
    return models


def theory_values(N: float, g: float, e: float, U0: float, models=None, closure: str = "paper",
                  drive: str = "symmetric-sawtooth") -> dict:
    """{'T_<model>': T, 'h_<model>': h} of each model at one bed (NaN where a model has no solution)."""
    out = {}
    for m in _models(models):
        try:
            s = solve(N, g, e, U0, drive=drive, model=m, **({} if m == "dilute" else {"closure": closure}))
            T, h = float(s.T), float(s.h)
        except (InfeasibleBedError, TheoryInputError, ValueError, RuntimeError):
            T = h = float("nan")
        out[f"T_{m}"], out[f"h_{m}"] = T, h
    return out


def _series(eps_values, models, closure, drive):
    from .points import eps_parameters

    rows = [theory_values(**eps_parameters(float(eps)), models=models, closure=closure, drive=drive) for eps in eps_values]
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def new_figure(width: float, height: float, ncols: int):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, ncols, figsize=(width, height), sharex=True, constrained_layout=True)
    fig._vibrobed_style = STYLE  # noqa: SLF001  - remembered for save()
    return fig, axes


def _column(sim, key):
    return np.asarray(sim[key], dtype=float)


@styled
def make(*, sim=None, models=None, closure: str = "paper", drive: str = "symmetric-sawtooth",
         eps_range: tuple[float, float] = (0.02, 1.2), n: int = 25, note: str | None = None):
    """The eps-scan figure.  sim: columns 'eps', 'T', 'T_err', 'h', 'h_err' and the bed's 'N', 'g', 'e',
    'U0' (figures.points.eps_scan_points); the theory columns `T_<model>`, `h_<model>` are used
    when present (the CSV's numbers) and computed otherwise."""
    models = _models(models)
    fig, axes = new_figure(7.6, 3.4, ncols=2)
    off_scale, unsolved, shown = [], [], [1.0]
    if sim is None:
        eps = np.geomspace(*eps_range, n)
        th = _series(eps, models, closure, drive)
        for ax, q in zip(axes, ("T", "h")):
            ref = th[f"{q}_dense"] if "dense" in models else th[f"{q}_{models[0]}"]
            for m in models:
                style = MODEL_STYLES.get(m, {})
                ratio = th[f"{q}_{m}"] / ref
                ax.plot(eps, ratio, color=style.get("color"), ls=style.get("ls", "-"), label=m)
                inside = (ratio >= YLIM[0]) & (ratio <= YLIM[1])
                shown += list(ratio[inside])
                bad = eps[~inside]
                if bad.size:
                    off_scale.append(f"{m} ({q}) at eps >= {bad.min():.2g}")
            ax.set_ylabel(rf"${q}_\mathrm{{model}}\,/\,{q}_\mathrm{{{'dense' if 'dense' in models else models[0]}}}$")
        text = ("Theory only: each model's T (number-weighted mean temperature) and centre of mass h, relative to the "
                "dense leading order,\nfor Fig. 1's bed (N sigma = 3, g = 1, U0 = 6) with e from eps.")
    else:
        eps = _column(sim, "eps")
        have = all(f"T_{m}" in sim and f"h_{m}" in sim for m in models)
        if have:
            th = {k: _column(sim, k) for m in models for k in (f"T_{m}", f"h_{m}")}
        else:
            rows = [theory_values(N, g, e, U0, models, closure, drive)
                    for N, g, e, U0 in zip(_column(sim, "N"), _column(sim, "g"), _column(sim, "e"), _column(sim, "U0"))]
            th = {k: np.array([r[k] for r in rows]) for k in rows[0]}
        for ax, q in zip(axes, ("T", "h")):
            val, err = _column(sim, q), _column(sim, f"{q}_err")
            for m in models:
                style = MODEL_STYLES.get(m, {})
                ratio, rerr = val / th[f"{q}_{m}"], err / th[f"{q}_{m}"]
                inside = (ratio >= YLIM[0]) & (ratio <= YLIM[1])
                shown += list((ratio + rerr)[inside]) + list((ratio - rerr)[inside])
                for k in np.nonzero(~inside)[0]:
                    if np.isfinite(ratio[k]):
                        off_scale.append(f"{m} {q}_sim/{q}_theory = {ratio[k]:.3g} at eps = {eps[k]:g}")
                    elif q == "T":  # said once per model and bed
                        unsolved.append(f"{m} at eps = {eps[k]:g}")
                # off-scale points are named in the caption, not drawn (nor a line to them)
                ax.errorbar(eps, np.where(inside, ratio, np.nan), yerr=np.where(inside, rerr, np.nan), fmt=style.get("marker", "o"), ls=style.get("ls", "-"), lw=0.8,
                            color=style.get("color"), ms=4, mfc="white", mew=1.0, capsize=2, elinewidth=0.9,
                            label=m)
            ax.set_ylabel(rf"${q}_\mathrm{{sim}}\,/\,{q}_\mathrm{{theory}}$")
        text = ("Points: our event-driven simulations of Fig. 1's bed (N sigma = 3, g = 1, U0 = 6, e from the caption "
                "eps by the low-density relation),\nT (mean of Tx, Ty) and centre of mass h, divided by each model's "
                "prediction at the same parameters; error bars: 1 block s.e.")
    lo, hi = float(np.nanmin(shown)), float(np.nanmax(shown))
    pad = 0.08 * (hi - lo) + 0.01
    ylim = (max(YLIM[0], lo - pad), min(YLIM[1], hi + pad))
    for ax, q in zip(axes, ("T", "h")):
        ax.axhline(1.0, color="0.55", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_xlabel(r"$\epsilon$ (caption value, sets $e$)")
        ax.set_ylim(*ylim)
        ax.set_title({"T": "Fig. eps-scan  mean temperature T", "h": "centre of mass h"}[q])
    axes[0].legend(loc="lower left", frameon=False, fontsize=7.5)
    if off_scale:
        text += "\nOff the axes: " + "; ".join(off_scale) + "."
    if unsolved:
        text += "\nNo steady solution (not drawn): " + "; ".join(unsolved) + "."
    if note:
        text += "\n" + note
    footnote(fig, "\n".join(textwrap.fill(t, 150) for t in text.split("\n")))
    fig._vibrobed_off_scale = off_scale  # noqa: SLF001 - for tests
    return fig

