"""Fig. 3: viscous drag (N sigma = 20, g = 20, mu = 0.1, U0 = 5; caption: epsilon = 0.2).

Reading of the caption (docs/theory.md): with drag the dissipation is D = 2 mu N T0 and e plays
no role, so T0 follows from S0 = D and epsilon = U0^2/T0 is an output, not an input.  The only
reading that reproduces every number of the caption is <U^2> = U0^2/2 (a sine-type mean square):
the dense theory then gives epsilon = 0.193 ~ 0.2.  With <U^2> = U0^2 (sawtooth) it gives 0.117.
Either way the low-density theory predicts a wall area fraction above close packing.

The paper has no simulation here ("the viscous drag requires a different treatment than the ED
method"); `vibrobed reproduce` adds ours (figures.points: elastic collisions, the drag integrated
exactly in free flight, sine floor of amplitude A = SIM_AMPLITUDE T0/g).
"""

from __future__ import annotations

from vibrobed.theory import NU_CLOSE_PACKING, solve

from ._common import styled
from ._profiles import profile_figure

EPSILON_CAPTION, N, G, MU, U0 = 0.2, 20.0, 20.0, 0.1, 5.0
DEFAULT_DRIVE = "sine"
#: floor amplitude of the simulated bed in units of the dense theory's T0/g (A g/T << 1)
SIM_AMPLITUDE = 0.01
PAPER_QUOTE = "the viscous drag requires a different treatment than the ED method"


def parameters() -> dict:
    return {"N": N, "g": G, "U0": U0, "mu": MU}


@styled
def make(*, sim=None, closure: str = "paper", drive: str = DEFAULT_DRIVE, z_top=None, hydro: bool = False):
    """nu(z/sigma) with drag dissipation, dense vs dilute.  sim: {'z', 'nu', optional 'nu_err'}:
    our event-driven bed with drag (figures.points), a comparison the paper could not make.
    hydro=True: the hydrodynamic model too, once the theory offers it with drag (noted if not)."""
    eps = {d: solve(**parameters(), drive=d, closure=closure).epsilon for d in ("sine", "symmetric-sawtooth")}
    if sim is None:
        sim_note = ("Theory only here; vibrobed reproduce adds our event-driven simulation with exact drag,\n"
                    f"a comparison the paper itself could not make (\"{PAPER_QUOTE}\").")
    else:
        sim_note = (f"Simulation with the drag integrated exactly (e = 1, sine floor, A = {SIM_AMPLITUDE:g} T0/g): "
                    "a comparison the paper itself could not make\n"
                    f"(\"{PAPER_QUOTE}\").")
    fig = profile_figure(
        parameters(), closure=closure, drive=drive, sim=sim, z_top=z_top,
        title="Fig. 3  High density, viscous drag",
        box_lines=[rf"$N\sigma$ = {N:g}, $g$ = {G:g}, $\mu$ = {MU:g}, $U_0$ = {U0:g}, drive: {drive}",
                   rf"caption: $\epsilon$ = {EPSILON_CAPTION} (an output with drag)"],
        note=(r"Drag dissipation $D = 2\mu N T_0$; $e$ does not enter, so $\epsilon = U_0^2/T_0$ follows from $S_0 = D$."
              "\n"
              rf"Dense theory: $\epsilon$ = {eps['sine']:.3f} with $\langle U^2\rangle = U_0^2/2$ (sine), "
              rf"{eps['symmetric-sawtooth']:.3f} with $\langle U^2\rangle = U_0^2$ (sawtooth); "
              "the caption's 0.2 matches the former.\n" + sim_note),
        ylim_top=2.1, sim_label="simulation with drag (not in the paper)",
        hydro=hydro,
    )
    ax = fig.axes[0]
    # in the legend, not as a text on the line: a label there collides with the legend as it grows
    ax.axhline(NU_CLOSE_PACKING, color="0.5", lw=0.8, ls="--", label=rf"hexagonal close packing, $\nu$ = {NU_CLOSE_PACKING:.3f}")
    ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.76), frameon=False)  # under the parameter box
    return fig
