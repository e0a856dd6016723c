"""Fig. 5: the McNamara-Luding scaling, theory against our own simulations (Cpp vs 2(h-h0)/sigma).

As in the paper: the solid line 'Theory' is the central set (the sets g+, g-, e+ fall on it in
the linear region), the two exceptions N+ (epsilon ~ 0.9-1.7) and N- (N sigma = 0.65) are drawn
too, and so is the theory curve of every other set that has simulation points. The paper also
showed McNamara & Luding's published data (asymmetric sawtooth): not reproduced here.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.theory import MCNAMARA_LUDING_SETS, family

from ._common import footnote, new_figure, styled
from .fig4 import LABELS, STYLES, plot_set_points

ALWAYS = ("central", "N+", "N-")
MARKERS = {"central": "o", "N+": "s", "N-": "D", "g+": "^", "g-": "v", "e+": "P", "e-": "X"}


@styled
def make(*, sim=None, closure: str = "paper", drive: str = "symmetric-sawtooth", n: int = 200, table=None,
         note: str | None = None):
    """Theory curves and simulation points.  sim: columns 'set', 'x', 'Cpp', optional 'x_err', 'Cpp_err'."""
    df = table if table is not None else family(n=n, closure=closure, drive=drive)
    sets_with_points = [] if sim is None else [s for s in MCNAMARA_LUDING_SETS if s in set(np.asarray(sim["set"]))]
    fig, ax = new_figure(5.4, 4.3)
    for label in MCNAMARA_LUDING_SETS:
        if label not in ALWAYS and label not in sets_with_points:
            continue
        d = df[(df["set"] == label) & df["feasible"] & (df["x"] > 0)]
        style = dict(STYLES.get(label, {}))
        text = "Theory (central set)" if label == "central" else f"theory {LABELS.get(label, label)}"
        if label not in ALWAYS:
            style.update(lw=0.9, alpha=0.8)
        ax.plot(d["x"], d["Cpp"], label=text, **style)
    e0 = MCNAMARA_LUDING_SETS["central"]["e"]
    ax.axhline(math.sqrt(math.pi / 2) * (1 + e0), color="0.55", lw=0.9, ls=":")
    if sets_with_points:
        plot_set_points(ax, sim, labels=sets_with_points, markers=MARKERS)
    ax.set_xscale("log")
    ax.set_xlim(0.4, 700)
    ax.set_ylim(1.0, 3.0)
    ax.set_xlabel(r"$2(h-h_0)/\sigma$")
    ax.set_ylabel(r"$C_{pp} = D\,/\,[(1-e)\,N^2\sigma g\sqrt{T/2}]$")
    ax.set_title("Fig. 5  McNamara–Luding scaling: theory and simulation")
    ax.legend(loc="lower right", frameon=False, ncol=2, fontsize=6.5, handlelength=2.4)
    text = (f"Lines: dense theory (closure '{closure}', T = T0). Points: our event-driven simulations, symmetric sawtooth, "
            "measured D, T, h\n(block errors, 1 s.e.). McNamara & Luding's own data (asymmetric sawtooth) are not shown.")
    if note:
        text += "\n" + note
    footnote(fig, text)
    fig._vibrobed_table = df  # noqa: SLF001 - for summaries
    return fig
