"""Block-average errors against the exact variance of the mean of AR(1) series."""

import numpy as np
import pytest
from scipy.signal import lfilter

from vibrobed.analysis import block_average, blocking_levels, flyvbjerg_petersen

PHI = 0.9


def ar1(n_series, n, phi=PHI, seed=11):
    """x_t = phi x_{t-1} + eps_t, unit-variance noise, started in the stationary state."""
    rng = np.random.default_rng(seed)
    eps = rng.standard_normal((n_series, n))
    eps[:, 0] /= np.sqrt(1 - phi**2)  # stationary start
    return lfilter([1.0], [1.0, -phi], eps, axis=1)


def exact_var_of_mean(n, phi=PHI):
    """Var(mean) = (gamma0 / n) [1 + 2 sum_k (1 - k/n) phi^k], gamma0 = 1/(1 - phi^2)."""
    k = np.arange(1, n)
    return (1 / (1 - phi**2)) / n * (1 + 2 * np.sum((1 - k / n) * phi**k))


def test_block_average_of_independent_blocks_is_exact():
    x = np.repeat([1.0, 2.0, 3.0, 4.0], 5)
    mean, err = block_average(x, n_blocks=4)
    assert mean == 2.5
    assert err == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2, rel=1e-14)


def test_block_average_drops_leading_remainder():
    x = np.r_[100.0, np.ones(8)]
    assert block_average(x, n_blocks=4) == (1.0, 0.0)


def test_block_average_error_matches_ar1_variance_of_mean():
    n = 8192
    xs = ar1(400, n)
    est = np.array([block_average(x, n_blocks=16) for x in xs])
    exact = exact_var_of_mean(n)
    # mean of err^2 over realisations: blocks of 512 >> correlation time 19, so within a few %
    ratio = np.mean(est[:, 1] ** 2) / exact
    assert 0.85 < ratio < 1.15  # estimator scatter over 400 series: ~ sqrt(2/(15*400)) = 2%
    # and the estimated errors are honest: the true mean 0 lies within 1 err about 68% of the time
    coverage = np.mean(np.abs(est[:, 0]) < est[:, 1])
    assert 0.58 < coverage < 0.76


def test_naive_error_underestimates_correlated_data():
    x = ar1(1, 8192)[0]
    naive = x.std() / np.sqrt(x.size)
    _, err = block_average(x, n_blocks=16)
    assert err > 2.5 * naive  # sqrt((1+phi)/(1-phi)) = 4.36 for phi = 0.9


def test_flyvbjerg_petersen_plateau_matches_exact():
    n = 2**15
    xs = ar1(100, n, seed=5)
    errs = np.array([flyvbjerg_petersen(x).err for x in xs])
    ratio = np.mean(errs**2) / exact_var_of_mean(n)
    assert 0.8 < ratio < 1.15
    res = flyvbjerg_petersen(xs[0])
    assert res.block_sizes[res.level] >= 16  # plateau only after several correlation times
    assert res.mean == pytest.approx(xs[0].mean())


def test_blocking_levels_of_white_noise_are_flat():
    x = np.random.default_rng(2).standard_normal(2**14)
    sizes, errs, err_errs = blocking_levels(x)
    np.testing.assert_array_equal(sizes, 2 ** np.arange(sizes.size))
    assert np.all(np.abs(errs - 1 / np.sqrt(x.size)) < 4 * err_errs)
    assert flyvbjerg_petersen(x).level == 0


def test_bad_arguments():
    with pytest.raises(ValueError, match="n_blocks"):
        block_average(np.ones(10), n_blocks=1)
    with pytest.raises(ValueError, match="samples"):
        block_average(np.ones(3), n_blocks=4)
    with pytest.raises(ValueError, match="1-D"):
        block_average(np.ones((3, 3)))
