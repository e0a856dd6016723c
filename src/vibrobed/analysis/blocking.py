"""Statistical errors of time averages of correlated series.

`block_average` splits a series into equal consecutive blocks; with blocks much longer than
the correlation time the block means are independent and their scatter gives the error of the
mean. `flyvbjerg_petersen` repeats pairwise blocking and picks the plateau of the error
estimate (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["block_average", "block_slices", "BlockingResult", "blocking_levels", "flyvbjerg_petersen"]


def _series(series) -> np.ndarray:
    x = np.asarray(series, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"series: need a 1-D array, got shape {x.shape}")
    return x


def block_slices(n: int, n_blocks: int) -> list[slice]:
    """n_blocks consecutive slices of equal length n // n_blocks covering the END of range(n).

    The leading n % n_blocks samples (the earliest, closest to any transient) are dropped.
    """
    if n_blocks < 2:
        raise ValueError(f"n_blocks: need at least 2 blocks, got {n_blocks}")
    if n < n_blocks:
        raise ValueError(f"series: {n} samples cannot fill n_blocks={n_blocks} blocks")
    size = n // n_blocks
    start = n - size * n_blocks
    return [slice(start + b * size, start + (b + 1) * size) for b in range(n_blocks)]


def block_average(series, n_blocks: int = 16) -> tuple[float, float]:
    """Mean and standard error of the mean from n_blocks equal blocks.

    Returns (mean, err) with mean = mean of the used samples and
    err = std(block means, ddof=1) / sqrt(n_blocks).
    """
    x = _series(series)
    means = np.array([x[s].mean() for s in block_slices(x.size, n_blocks)])
    return float(means.mean()), float(means.std(ddof=1) / np.sqrt(n_blocks))


@dataclass(frozen=True)
class BlockingResult:
    """Outcome of pairwise blocking.

    block_sizes[k] = 2**k samples per block; err[k] the error estimate of the mean at that level
    and err_err[k] its own uncertainty; level is the chosen plateau level.
    """

    mean: float
    err: float
    level: int
    block_sizes: np.ndarray
    err_levels: np.ndarray
    err_err_levels: np.ndarray


def blocking_levels(series, min_blocks: int = 16):
    """Error of the mean at each pairwise-blocking level (while at least min_blocks remain).

    Returns (block_sizes, err, err_err): at level k the series is averaged in pairs k times,
    err_k = sqrt(var_k / (n_k - 1)) and err_err_k = err_k / sqrt(2 (n_k - 1)).
    """
    x = _series(series)
    if x.size < 2 * min_blocks:
        raise ValueError(f"series: need at least {2 * min_blocks} samples for blocking, got {x.size}")
    sizes, errs, err_errs = [], [], []
    size = 1
    while x.size >= min_blocks:
        n = x.size
        var = x.var()  # ddof=0 as in Flyvbjerg-Petersen; divided by (n - 1) below
        e = np.sqrt(var / (n - 1))
        sizes.append(size)
        errs.append(e)
        err_errs.append(e / np.sqrt(2.0 * (n - 1)))
        m = n // 2
        x = 0.5 * (x[: 2 * m : 2] + x[1 : 2 * m : 2])
        size *= 2
    return np.array(sizes), np.array(errs), np.array(err_errs)


def flyvbjerg_petersen(series, min_blocks: int = 16) -> BlockingResult:
    """Error of the mean of a correlated series from the plateau of pairwise blocking.

    The chosen level is the first one whose error estimate is not exceeded by any later level
    by more than twice their combined uncertainty (i.e. the estimate stopped growing).
    The mean is over all samples.
    """
    x = _series(series)
    sizes, errs, err_errs = blocking_levels(x, min_blocks)
    level = len(errs) - 1
    for k in range(len(errs)):
        tol = 2.0 * np.hypot(err_errs[k], err_errs[k + 1 :])
        if np.all(errs[k + 1 :] - errs[k] <= tol):
            level = k
            break
    return BlockingResult(float(x.mean()), float(errs[level]), level, sizes, errs, err_errs)
