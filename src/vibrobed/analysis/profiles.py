"""Height profiles of a bed: exact area fraction, centre density, temperature.

Every function takes heights in whatever coordinate the caller uses (the bed passes
z = y - sigma/2, DESIGN.md) and a strictly increasing array of bin edges.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "segment_area_below",
    "disk_area_in_bins",
    "area_fraction_profile",
    "centre_area_fraction_profile",
    "bin_index",
    "moments_of_bins",
    "velocity_moments_in_bins",
    "temperature_from_moments",
    "temperature_profile",
]


def _check_edges(edges) -> np.ndarray:
    edges = np.asarray(edges, dtype=float)
    if edges.ndim != 1 or edges.size < 2:
        raise ValueError("edges: need a 1-D array of at least 2 bin edges")
    if not np.all(np.diff(edges) > 0):
        raise ValueError("edges: bin edges must be strictly increasing")
    return edges


def _check_width(width) -> float:
    width = float(width)
    if not (width > 0 and np.isfinite(width)):
        raise ValueError(f"width: must be a positive finite number, got {width}")
    return width


def _radii(radius, n: int) -> np.ndarray:
    r = np.broadcast_to(np.asarray(radius, dtype=float), (n,))
    if n and not np.all(r > 0):
        raise ValueError("radius: every disk radius must be > 0")
    return r


def segment_area_below(s, r):
    """Area of a disk of radius r lying below a line at signed offset s from its centre.

    A(s) = s sqrt(r^2 - s^2) + r^2 asin(s/r) + pi r^2 / 2 for |s| <= r, clipped to 0 and pi r^2.
    """
    s = np.asarray(s, dtype=float)
    r = np.asarray(r, dtype=float)
    u = np.clip(s / r, -1.0, 1.0)
    return r * r * (u * np.sqrt(1.0 - u * u) + np.arcsin(u) + 0.5 * np.pi)


def disk_area_in_bins(y, radius, edges) -> np.ndarray:
    """Exact disk area (summed over disks) inside each horizontal slab [edges[k], edges[k+1]).

    Vectorised and local: each disk only touches the edges within one radius of its centre,
    so the cost is O(n * edges per diameter), not O(n * n_edges).
    Area outside [edges[0], edges[-1]] is not counted.
    """
    edges = _check_edges(edges)
    y = np.asarray(y, dtype=float).ravel()
    n = y.size
    r = _radii(radius, n)
    n_edges = edges.size
    if n == 0:
        return np.zeros(n_edges - 1)
    full = np.pi * r * r
    # Edges strictly inside (y - r, y + r) cut the disk; edges at or above y + r see all of it.
    lo = np.searchsorted(edges, y - r, side="right")
    hi = np.searchsorted(edges, y + r, side="left")
    # cumulative[e] = total disk area below edge e
    # hi == n_edges: the disk reaches above every edge; that slot is dropped
    cumulative = np.cumsum(np.bincount(hi, weights=full, minlength=n_edges + 1))[:n_edges]
    k_max = int(np.max(hi - lo)) if n else 0
    if k_max > 0:
        offsets = np.arange(k_max)
        idx = lo[:, None] + offsets[None, :]
        mask = idx < hi[:, None]
        rows = np.nonzero(mask)
        e_idx = idx[rows]
        partial = segment_area_below(edges[e_idx] - y[rows[0]], r[rows[0]])
        cumulative += np.bincount(e_idx, weights=partial, minlength=n_edges)
    return np.diff(cumulative)


def area_fraction_profile(y, radius, width, edges) -> np.ndarray:
    """Area fraction in each slab: exact disk area inside it divided by the slab area width*dz.

    Accepts a scalar radius or one radius per disk. Summed over slabs covering every disk,
    sum(nu * dz) = sum(pi r^2) / width exactly.
    """
    width = _check_width(width)
    edges = _check_edges(edges)
    return disk_area_in_bins(y, radius, edges) / (width * np.diff(edges))


def bin_index(y, edges) -> np.ndarray:
    """Bin of each height (edges[k] <= y < edges[k+1]); -1 for heights outside the edges."""
    edges = _check_edges(edges)
    y = np.asarray(y, dtype=float).ravel()
    k = np.searchsorted(edges, y, side="right") - 1
    k[(k < 0) | (k >= edges.size - 1)] = -1
    return k


def centre_area_fraction_profile(y, radius, width, edges) -> np.ndarray:
    """The theory's nu(z) = (pi sigma^2/4) rho(z), rho = density of disk centres in each slab.

    Each disk counts with its own area pi r^2 at its centre's bin (exact for equal radii).
    """
    width = _check_width(width)
    edges = _check_edges(edges)
    y = np.asarray(y, dtype=float).ravel()
    r = _radii(radius, y.size)
    k = bin_index(y, edges)
    inside = k >= 0
    area = np.bincount(k[inside], weights=np.pi * r[inside] ** 2, minlength=edges.size - 1)
    return area / (width * np.diff(edges))


def velocity_moments_in_bins(y, v, edges):
    """Per-bin sums used for T(z): (counts, sum of v per component, sum of v^2 per component).

    Shapes: counts (n_bins,), sum_v (n_bins, 2), sum_v2 (n_bins, 2). Heights outside the
    edges are ignored. Summing these over samples and calling `temperature_from_moments`
    gives the counts-weighted time-averaged T(z).
    """
    edges = _check_edges(edges)
    y = np.asarray(y, dtype=float).ravel()
    v = np.asarray(v, dtype=float).reshape(y.size, -1)
    return moments_of_bins(bin_index(y, edges), v, edges.size - 1)


def moments_of_bins(k, v, nb: int):
    """`velocity_moments_in_bins` from bin indices k (-1: outside) already known, nb bins."""
    inside = k >= 0
    kk = k[inside]
    vv = v[inside]
    counts = np.bincount(kk, minlength=nb).astype(float)
    dim = v.shape[1]
    sum_v = np.empty((nb, dim))
    sum_v2 = np.empty((nb, dim))
    for c in range(dim):
        sum_v[:, c] = np.bincount(kk, weights=vv[:, c], minlength=nb)
        sum_v2[:, c] = np.bincount(kk, weights=vv[:, c] ** 2, minlength=nb)
    return counts, sum_v, sum_v2


def temperature_from_moments(counts, sum_v, sum_v2):
    """Per-component temperature in each bin about the bin's mean velocity.

    Returns (T, T_components) with T_components[:, c] = <v_c^2> - <v_c>^2 and T their mean
    (DESIGN.md: T = <|u - <u>|^2>/2 in 2D). Empty bins give NaN.
    """
    counts = np.asarray(counts, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = sum_v / counts[:, None]
        tc = sum_v2 / counts[:, None] - mean * mean
    tc = np.where(counts[:, None] > 0, np.maximum(tc, 0.0), np.nan)
    return tc.mean(axis=1), tc


def temperature_profile(y, v, edges):
    """T(z) of one configuration: per-component temperature about the local mean velocity.

    Returns (T, T_components, counts). For a time average accumulate
    `velocity_moments_in_bins` over samples (what `BedAccumulator` does).
    """
    counts, sum_v, sum_v2 = velocity_moments_in_bins(y, v, edges)
    t, tc = temperature_from_moments(counts, sum_v, sum_v2)
    return t, tc, counts
