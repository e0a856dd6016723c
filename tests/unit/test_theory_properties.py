"""Property tests over the whole parameter space: the solver always converges or refuses clearly."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vibrobed.theory import CLOSURES, InfeasibleBedError, admissible_range, solve

params = st.fixed_dictionaries({
    "N": st.floats(0.05, 200.0),
    "g": st.floats(1e-3, 1e3),
    "e": st.floats(0.05, 0.9999),
    "closure": st.sampled_from(sorted(CLOSURES)),
    "log_excess": st.floats(-14.0, 8.0),  # log10 of U0/U0_min - 1: from the closure limit to very dilute
    "drag": st.booleans(),
})


@settings(max_examples=150, deadline=None)
@given(params)
def test_solution_balances_and_is_admissible_or_refused(p):
    mu = 0.2 if p["drag"] else None
    kw = dict(closure=p["closure"], mu=mu)
    lim = admissible_range(p["N"], p["g"], p["e"], **kw)
    u_min = lim["U0_min"] if lim["U0_min"] > 0 else 1e-3
    U0 = u_min * (1.0 + 10.0 ** p["log_excess"])
    s = solve(p["N"], p["g"], p["e"], U0, **kw)
    assert math.isclose(s.S, s.D, rel_tol=1e-11)
    assert 0 < s.nu0 <= lim["nu_limit"] * (1 + 1e-12)
    assert s.T0 >= lim["T0_min"] * (1 - 1e-9) and s.h > 0
    z = np.linspace(0, s.z_max, 30)
    assert np.all(np.diff(s.profile(z)) < 0)
    if lim["U0_min"] > 0:
        try:
            solve(p["N"], p["g"], p["e"], 0.999 * lim["U0_min"], **kw)
            raise AssertionError("a bed colder than the limit was accepted")
        except InfeasibleBedError as err:
            assert err.T0_min == lim["T0_min"]
