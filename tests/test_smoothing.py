"""Our Savitzky-Golay filter against scipy's (the oracle)."""

import numpy as np
import pytest
from scipy.signal import savgol_filter

from gesturelab.simulate.smoothing import savgol


@pytest.mark.parametrize("window, order, deriv", [(9, 3, 0), (9, 3, 1), (5, 2, 0), (7, 3, 2),
                                                  (11, 4, 1)])
def test_matches_scipy_including_the_edges(rng, window, order, deriv):
    x = rng.normal(size=(60, 5)).cumsum(axis=0)
    ours = savgol(x, window, order, deriv=deriv, delta=0.02)
    ref = savgol_filter(x, window, order, deriv=deriv, delta=0.02, axis=0, mode="interp")
    np.testing.assert_allclose(ours, ref, atol=1e-9 * max(1.0, np.abs(ref).max()))


def test_rejects_bad_windows():
    with pytest.raises(ValueError, match="odd"):
        savgol(np.zeros(20), 8, 3)
    with pytest.raises(ValueError, match="longer than"):
        savgol(np.zeros(5), 9, 3)
