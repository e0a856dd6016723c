"""The stable quadratic root used by every event prediction."""

import math

import pytest

from vibrobed import _engine


def test_version_matches_package():
    import vibrobed

    assert _engine.version() == vibrobed.__version__


@pytest.mark.parametrize("x0,v", [(3.0, -1.0), (1.0 + 1e-12, -1e-3), (10.0, -1e-2)])
def test_head_on_pair_contact_time(x0, v):
    # Two disks on a line with separation x0 and closing speed |v|: contact when |x0 + v t| = 1.
    a, b, c = v * v, 2 * x0 * v, x0 * x0 - 1.0
    t = _engine.earliest_entering_root(a, b, c)
    assert t == pytest.approx((x0 - 1.0) / -v, rel=1e-12)


def test_separating_or_missing_pairs_never_collide():
    assert math.isinf(_engine.earliest_entering_root(1.0, 2.0, 3.0))  # separating
    assert math.isinf(_engine.earliest_entering_root(1.0, -1.0, 3.0))  # miss: disc < 0


def test_overlapping_approaching_pair_collides_now():
    assert _engine.earliest_entering_root(1.0, -0.5, -1e-14) == 0.0
