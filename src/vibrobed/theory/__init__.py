"""vibrobed.theory: the leading-order kinetic theory of a vibro-fluidised bed, solved exactly.

    >>> from vibrobed.theory import solve
    >>> s = solve(N=3.2, g=1.0, e=0.95, U0=1.0)
    >>> s.T0, s.nu0, s.h, s.Cpp, s.profile([0.0, 1.0, 2.0])
"""

from .closures import CLOSURES, NU_CLOSE_PACKING, NU_FLUID_LIMIT, Closure, get_closure
from .params import DRIVES, MODELS, SOURCES, TheoryInputError
from .mcnamara_luding import CENTRAL, MCNAMARA_LUDING_SETS, u0_grid
from .rest import rest_height
from .scan import family, scan
from .solver import InfeasibleBedError, TheorySolution, admissible_range, evaluate, solve

__all__ = [
    "CENTRAL",
    "MCNAMARA_LUDING_SETS",
    "family",
    "scan",
    "u0_grid",
    "CLOSURES",
    "DRIVES",
    "MODELS",
    "NU_CLOSE_PACKING",
    "NU_FLUID_LIMIT",
    "SOURCES",
    "Closure",
    "InfeasibleBedError",
    "TheoryInputError",
    "TheorySolution",
    "admissible_range",
    "evaluate",
    "get_closure",
    "rest_height",
    "solve",
]
