"""Fig. 1: a dilute bed (epsilon = 0.3, N sigma = 3, g = 1, U0 = 6): both theories nearly coincide."""

from __future__ import annotations

from ._common import styled
from ._profiles import caption_epsilon_figure, caption_epsilon_parameters

EPSILON, N, G, U0 = 0.3, 3.0, 1.0, 6.0


def parameters() -> dict:
    return caption_epsilon_parameters(EPSILON, N, G, U0)


@styled
def make(*, sim=None, closure: str = "paper", drive: str = "symmetric-sawtooth", z_top=None, hydro: bool = False):
    """nu(z/sigma), dense vs dilute theory (hydro=True: and the hydrodynamic model, with a second panel T(z)).
    sim: points {'z', 'nu', optional 'nu_err', 'T', 'T_err', 'z_lo', 'z_hi'}."""
    return caption_epsilon_figure(EPSILON, N, G, U0, title="Fig. 1  Low density: exponential decay",
                                  closure=closure, drive=drive, sim=sim, z_top=z_top, hydro=hydro, temperature_panel=True)
