import numpy as np
import pytest

from vibrobed import _engine


@pytest.fixture
def two_disk_box():
    """Two unit disks on a line in a 10 x 10 periodic box, approaching head on at speed 1 each."""

    def make(e=1.0, tc=0.0):
        return _engine.Engine(
            "box", 10.0, 10.0, 0.0, e, 1.0, tc,
            x=np.array([2.0, 5.0]), y=np.array([5.0, 5.0]),
            vx=np.array([1.0, -1.0]), vy=np.array([0.0, 0.0]), r=np.array([0.5, 0.5]),
        )

    return make
