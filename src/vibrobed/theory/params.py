"""Validation of the theory's inputs: every error names the parameter and the allowed range."""

from __future__ import annotations

import math

import numpy as np

from .closures import CLOSURES

#: <U^2> / U0^2 of each floor waveform (velocity amplitude U0).  Both sawtooths move the floor at
#: speed U0 at all times (the asymmetric one returns instantly), so <U^2> = U0^2; a sine has U0^2/2.
DRIVES: dict[str, float] = {
    "symmetric-sawtooth": 1.0,
    "asymmetric-sawtooth": 1.0,
    "sine": 0.5,
}
MODELS = ("dense", "dilute", "hydro", "hydro-aniso")

#: Energy-source models.  "paper": S0 = 2 sqrt(2/pi) T0^(1/2) <U^2> g0(nu0) rho0 (Sunthar & Kumaran;
#: the floor velocity seen at contact averages to zero).  "rising-floor": every contact happens
#: while the floor rises at +U0 (the asymmetric sawtooth, which returns instantly), and the floor
#: carries the weight on average, so S = N g U0 exactly.  "auto": rising-floor for the asymmetric
#: sawtooth, paper otherwise.
SOURCES = ("auto", "paper", "rising-floor")
#: Drives for which the rising-floor source is exact.
RISING_FLOOR_DRIVES = ("asymmetric-sawtooth",)


class TheoryInputError(ValueError):
    """A parameter of the theory is outside its allowed range."""


def _as_array(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TheoryInputError(f"{name} must be a real number (or an array of them), got {value!r}") from None
    if not (np.isfinite(arr)).all():
        raise TheoryInputError(f"{name} must be finite, got {value!r}")
    return arr


def _first_bad(arr: np.ndarray, bad: np.ndarray):
    return float(arr.flat[int(np.flatnonzero(bad)[0])]) if arr.ndim else float(arr)


def _scalar(value) -> bool:
    return type(value) is float or type(value) is int


def positive(name: str, value, what: str):
    if _scalar(value):  # fast path for one state: a float
        v = float(value)
        if not math.isfinite(v):
            raise TheoryInputError(f"{name} must be finite, got {value!r}")
        if v <= 0.0:
            raise TheoryInputError(f"{name} ({what}) must be > 0, got {v!r}")
        return v
    arr = _as_array(name, value)
    bad = arr <= 0.0
    if bad.any():
        raise TheoryInputError(f"{name} ({what}) must be > 0, got {_first_bad(arr, bad)!r}")
    return arr


def restitution(value):
    if _scalar(value) and math.isfinite(value) and 0.0 < value <= 1.0:
        return float(value)
    arr = _as_array("e", value)
    bad = (arr <= 0.0) | (arr > 1.0)
    if bad.any():
        raise TheoryInputError(f"e (coefficient of restitution) must be in (0, 1], got {_first_bad(arr, bad)!r}")
    return arr


def choice(name: str, value, allowed) -> str:
    if not isinstance(value, str) or value not in allowed:  # a TOML list or number is no name either
        raise TheoryInputError(f"{name} must be one of {sorted(allowed)}, got {value!r}")
    return value


def mean_square_floor_velocity(U0, U2, drive: str) -> tuple[np.ndarray, np.ndarray]:
    """(U0, <U^2>) from exactly one of U0 (with the drive's waveform factor) or an explicit U2.

    With an explicit U2 the amplitude U0 = sqrt(U2 / factor) of the named drive is reported, so
    that epsilon = U0^2 / T0 keeps its meaning.
    """
    factor = DRIVES[choice("drive", drive, DRIVES)]
    if (U0 is None) == (U2 is None):
        raise TheoryInputError(
            "give exactly one of U0 (floor velocity amplitude, > 0) or U2 (mean square floor velocity <U^2>, > 0)"
        )
    if U0 is not None:
        if _scalar(U0) and math.isfinite(U0) and U0 > 0:
            u0 = float(U0)
            return u0, factor * u0 * u0
        u0 = _as_array("U0", U0)
        if (u0 < 0).any():
            raise TheoryInputError(f"U0 (floor velocity amplitude) must be > 0, got {_first_bad(u0, u0 < 0)!r}")
        u0 = positive("U0", u0, "floor velocity amplitude; U0 = 0 puts no energy into the bed")
        return u0, factor * u0**2
    u2 = positive("U2", U2, "mean square floor velocity <U^2>")
    return np.sqrt(u2 / factor), u2


def drag(mu) -> np.ndarray | None:
    """None for no drag (mu None or 0); else an array of positive drag coefficients."""
    if mu is None:
        return None
    if _scalar(mu) and math.isfinite(mu) and mu > 0:
        return float(mu)
    arr = _as_array("mu", mu)
    if (arr < 0).any():
        raise TheoryInputError(f"mu (linear drag coefficient) must be >= 0, got {_first_bad(arr, arr < 0)!r}")
    if (arr == 0).all():
        return None
    if (arr == 0).any():
        raise TheoryInputError("mu (linear drag coefficient) must be > 0 everywhere in a scan, or 0/None everywhere")
    return arr


def dissipation_inputs(e, mu):
    """Validate the dissipation mechanism: collisional (needs e < 1) or viscous drag (mu > 0)."""
    mu_arr = drag(mu)
    if e is None:
        if mu_arr is None:
            raise TheoryInputError("e (coefficient of restitution, in (0, 1]) is required unless mu > 0 (viscous drag)")
        return None, mu_arr
    e_arr = restitution(e)
    if mu_arr is None and np.any(e_arr == 1.0):
        raise TheoryInputError(
            "e = 1 (elastic disks) without drag has no steady state: nothing dissipates the energy input;"
            " use e in (0, 1) or give mu > 0"
        )
    return e_arr, mu_arr


def source_name(source: str, drive: str) -> str:
    """The resolved source model ("paper" or "rising-floor") for a drive."""
    choice("source", source, SOURCES)
    choice("drive", drive, DRIVES)
    if source == "auto":
        return "rising-floor" if drive in RISING_FLOOR_DRIVES else "paper"
    if source == "rising-floor" and drive not in RISING_FLOOR_DRIVES:
        raise TheoryInputError(
            f"source 'rising-floor' (S = N g U0) needs a floor that is only ever met while rising at +U0, i.e. drive in"
            f" {list(RISING_FLOOR_DRIVES)}; got drive {drive!r} (use source 'paper' or 'auto')"
        )
    return source


def closure_name(closure: str) -> str:
    return choice("closure", closure, CLOSURES)


def model_name(model: str) -> str:
    return choice("model", model, MODELS)


__all__ = [
    "DRIVES",
    "MODELS",
    "SOURCES",
    "TheoryInputError",
]
