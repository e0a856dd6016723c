"""Whole-bed observables of one configuration: temperature, centre of mass, energy."""

from __future__ import annotations

import numpy as np

__all__ = ["temperature_components", "temperature", "centre_of_mass", "bed_energy"]


def _velocities(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.ndim != 2 or v.shape[0] == 0:
        raise ValueError(f"velocities: need an array of shape (n_disks, dim) with n_disks > 0, got {v.shape}")
    return v


def temperature_components(v) -> np.ndarray:
    """Per-component temperature <(u_c - <u_c>)^2> about the mean velocity (m = 1)."""
    v = _velocities(v)
    return np.mean((v - v.mean(axis=0)) ** 2, axis=0)


def temperature(v) -> float:
    """Granular temperature per component, DESIGN.md: T = <|u - <u>|^2> / dim."""
    return float(np.mean(temperature_components(v)))


def centre_of_mass(z) -> float:
    """Centre of mass height h = mean z of the disks (equal masses)."""
    z = np.asarray(z, dtype=float)
    if z.size == 0:
        raise ValueError("positions: need at least one disk")
    return float(np.mean(z))


def bed_energy(z, v, g: float) -> float:
    """Total kinetic plus potential energy sum(|v|^2/2 + g z) of the disks (m = 1)."""
    v = _velocities(v)
    z = np.asarray(z, dtype=float)
    return float(0.5 * np.sum(v * v) + g * np.sum(z))
