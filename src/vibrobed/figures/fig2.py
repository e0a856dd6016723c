"""Fig. 2: a dense bed (epsilon = 0.3, N sigma = 3, g = 1, U0 = 1): the profile falls below the exponential."""

from __future__ import annotations

from ._common import restitution_from_epsilon, styled
from ._profiles import profile_figure

EPSILON, N, G, U0 = 0.3, 3.0, 1.0, 1.0


def parameters() -> dict:
    return {"N": N, "g": G, "e": restitution_from_epsilon(EPSILON, N), "U0": U0}


@styled
def make(*, sim=None, closure: str = "paper", drive: str = "symmetric-sawtooth", z_top=None):
    """nu(z/sigma), dense vs dilute theory.  sim: points {'z', 'nu', optional 'nu_err'}."""
    p = parameters()
    return profile_figure(
        p, closure=closure, drive=drive, sim=sim, z_top=z_top,
        title="Fig. 2  High density, inelastic collisions",
        box_lines=[rf"$\epsilon$ = {EPSILON} (caption), $N\sigma$ = {N:g}, $g$ = {G:g}, $U_0$ = {U0:g}",
                   rf"$e$ = {p['e']:.4f}, drive: {drive}"],
        note=(r"e derived from the caption's $\epsilon$ via the low-density relation "
              r"$\epsilon = \pi N\sigma(1-e^2)/(4\sqrt{2})$; units $\sigma = m = 1$."),
    )
