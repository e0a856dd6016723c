"""Centre of mass of the bed at rest, h0 (DESIGN.md): rows of a triangular close packing."""

from __future__ import annotations

import math

import numpy as np

#: Vertical spacing of the rows of a triangular close packing, in units of sigma.
ROW_SPACING = math.sqrt(3.0) / 2.0


def rest_height(N, sigma=1.0):
    """h0: centre of mass (height z of the disk centres above the contact plane) at rest.

    The N*sigma layers fill rows k = 0, 1, ... at heights z_k = k sqrt(3)/2 sigma, each holding one
    layer (1/sigma disks per unit width); the last row is filled fractionally.  So with
    n = floor(N sigma) full rows and a fraction r = N sigma - n in row n,
    h0 = sqrt(3)/2 sigma [n (n-1)/2 + r n] / (N sigma).  Continuous in N; h0 = 0 for N sigma <= 1.
    Vectorised over N.
    """
    N = np.asarray(N, dtype=float)
    sigma = float(sigma)
    if (~np.isfinite(N)).any() or (N <= 0).any():
        raise ValueError(f"N (disks per unit width) must be > 0 and finite, got {N!r}")
    if not (math.isfinite(sigma) and sigma > 0):
        raise ValueError(f"sigma (disk diameter) must be > 0 and finite, got {sigma!r}")
    layers = N * sigma
    n = np.floor(layers)
    r = layers - n
    h0 = ROW_SPACING * sigma * (0.5 * n * (n - 1.0) + r * n) / layers
    return float(h0) if h0.ndim == 0 else h0
