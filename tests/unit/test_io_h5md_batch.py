"""H5MDWriter.write_observables_batch (used by the runner) writes what per-sample calls write."""

import numpy as np
import pytest

from vibrobed.io import H5MDReader, H5MDWriter


def test_batch_equals_sample_by_sample(tmp_path):
    rng = np.random.default_rng(0)
    steps, times = np.arange(1, 8), np.cumsum(rng.uniform(0.1, 1.0, 7))
    T, prof = rng.normal(size=7), rng.normal(size=(7, 3))
    one, many = tmp_path / "one.h5", tmp_path / "many.h5"
    with H5MDWriter(one, n_disks=2, width=5.0) as w:
        for k in range(7):
            w.write_observables(int(steps[k]), float(times[k]), {"T": T[k], "p": prof[k]})
    with H5MDWriter(many, n_disks=2, width=5.0) as w:
        w.write_observables_batch(steps[:3], times[:3], {"T": T[:3], "p": prof[:3]})
        w.write_observables_batch(steps[3:], times[3:], {"T": T[3:], "p": prof[3:]})
        w.write_observables_batch([], [], {})
        with pytest.raises(ValueError, match="not after the last time"):
            w.write_observables_batch([9], [times[-1]], {"T": [0.0]})
        with pytest.raises(ValueError, match="strictly increasing"):
            w.write_observables_batch([9, 10], [50.0, 49.0], {"T": [0.0, 1.0]})
        with pytest.raises(ValueError, match="rows"):
            w.write_observables_batch([9, 10], [50.0, 51.0], {"T": [0.0]})
    with H5MDReader(one) as a, H5MDReader(many) as b:
        for name in ("T", "p"):
            for x, y in zip(a.observable(name), b.observable(name)):
                assert np.array_equal(x, y)
