"""Fig. 4: the McNamara-Luding scaling, Cpp against 2(h-h0)/sigma, for the central set and six variants."""

from __future__ import annotations

import math

import numpy as np

from vibrobed.theory import MCNAMARA_LUDING_SETS, family

from ._common import footnote, new_figure, plot_points, styled

LABELS = {
    "central": "central ($N$=3.2, $g$=1, $e$=0.95)",
    "N+": "N+ ($N$=16)",
    "N-": "N$-$ ($N$=0.65)",
    "g+": "g+ ($g$=25)",
    "g-": "g$-$ ($g$=0.04)",
    "e+": "e+ ($e$=0.99)",
    "e-": "e$-$ ($e$=0.75)",
}
STYLES = {
    "central": dict(color="k", ls="-", lw=2.0),
    "N+": dict(color="C0", ls="-"),
    "N-": dict(color="C1", ls="-"),
    "g+": dict(color="C2", ls=(0, (5, 2)), lw=1.3),
    "g-": dict(color="C4", ls=(0, (1, 1.5)), lw=1.6),
    "e+": dict(color="C3", ls="-"),
    "e-": dict(color="C5", ls="-"),
}


def plot_set_points(ax, sim, labels=None, markers=None, *, filled: bool = False, label_suffix: str = "") -> None:
    """Simulation points (x, Cpp with optional errors), one colour per McNamara-Luding set.

    sim: columns 'x', 'Cpp', optional 'x_err', 'Cpp_err' and 'set' (without 'set': one group).
    labels: the sets to draw (default: every set present); markers: set -> marker; filled: solid
    markers (default open); label_suffix: added to each legend entry (e.g. the drive)."""
    sets = np.asarray(sim["set"]) if "set" in sim else None
    groups = [None] if sets is None else (labels if labels is not None else np.unique(sets))
    for label in groups:
        pick = (lambda c: np.asarray(sim[c])[sets == label]) if sets is not None else (lambda c: sim[c])
        pts = {c: pick(c) for c in ("x", "Cpp", "x_err", "Cpp_err") if c in sim}
        if not len(pts["x"]):
            continue
        color = STYLES.get(label, {}).get("color", "k")
        kw = {"fmt": markers.get(label, "o")} if markers is not None else {}
        if filled:
            kw["mfc"] = color
        plot_points(ax, pts, "x", "Cpp", xerr_key="x_err", yerr_key="Cpp_err", color=color,
                    label=(f"simulation {label}" if label else "simulation") + label_suffix, **kw)


@styled
def make(*, sim=None, closure: str = "paper", drive: str = "symmetric-sawtooth", n: int = 200, table=None):
    """Cpp(x) curves of the dense theory; `table` may pass a precomputed family().

    sim: points with columns 'set', 'x', 'Cpp' and optional 'x_err', 'Cpp_err' (coloured by set).
    """
    df = table if table is not None else family(n=n, closure=closure, drive=drive)
    fig, ax = new_figure(5.4, 4.1)
    for label in MCNAMARA_LUDING_SETS:
        d = df[(df["set"] == label) & df["feasible"] & (df["x"] > 0)]
        ax.plot(d["x"], d["Cpp"], label=LABELS.get(label, label), **STYLES.get(label, {}))
    e0 = MCNAMARA_LUDING_SETS["central"]["e"]
    ax.axhline(math.sqrt(math.pi / 2) * (1 + e0), color="0.55", lw=0.9, ls=":")
    ax.text(0.45, math.sqrt(math.pi / 2) * (1 + e0) + 0.03, r"low density: $\sqrt{\pi/2}\,(1+e)$, $e$=0.95",
            fontsize=7, color="0.4")
    if sim is not None:
        plot_set_points(ax, sim)
    ax.set_xscale("log")
    ax.set_xlim(0.4, 700)
    ax.set_ylim(0.0, 3.0)
    ax.set_xlabel(r"$2(h-h_0)/\sigma$")
    ax.set_ylabel(r"$C_{pp} = D\,/\,[(1-e)\,N^2\sigma g\sqrt{T_0/2}]$")
    ax.set_title("Fig. 4  McNamara–Luding scaling of the dissipation (theory)")
    ax.legend(loc="lower right", frameon=False, ncol=2, handlelength=2.6)
    footnote(fig, f"Dense theory, closure '{closure}', drive {drive}; each curve: $U_0$ from the coldest admissible bed to a "
                  "dilute one.\ng+ and g$-$ coincide with the central set (g scales out of the theory). "
                  r"$h_0$: centre of mass at rest, triangular close packing.")
    fig._vibrobed_table = df  # noqa: SLF001 - for summaries
    return fig
