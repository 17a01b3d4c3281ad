"""The fused EKF update (update_measurement_clipped) against its two separate steps.

``EkfEstimator.update`` calls the measurement update (17)-(20) and the clipped estimate in one
compiled call; the numbers, the clip counts and the failure must be those of the two calls.
"""

import math
import re

import numpy as np
import pytest

from guidance.core import ekf as core_ekf
from guidance.dynamics import measurement
from guidance.ekf import ParameterEKF
from guidance.errors import EnvelopeError
from guidance.reference import rk4_step

X0 = np.array([20_000.0, 1475.35, 0.0, 136_077.0])
MEAS_STD = np.array([5.0, 0.1, math.radians(0.01), 100.0, 0.01, 0.01, 500.0])
P0 = np.diag(np.array([10.0, 1.0, math.radians(0.05), 200.0, 0.3, 0.3, 0.3, 0.3]) ** 2)
Q = np.diag(np.array([0.5, 0.05, math.radians(0.002), 1.0, 0.01, 0.01, 0.01, 0.01]) ** 2)
U = np.array([math.radians(3.8), 0.9])
# large deviations, so that a tight clip is reached by some parameters and not by others
BETA_TRUE = np.array([0.25, -0.2, -0.15, 0.3])
LIMIT = 0.12


def _pair(ghame):
    """Two filters from the same start."""
    xa0 = np.concatenate([X0, np.zeros(4)])
    return [ParameterEKF(ghame, xa0, P0, Q, np.diag(MEAS_STD**2)) for _ in range(2)]


def test_fused_update_is_the_update_then_the_clip(ghame):
    rng = np.random.default_rng(7)
    fused, split = _pair(ghame)
    counts_fused, counts_split = np.zeros(4, dtype=int), np.zeros(4, dtype=int)
    x = X0.copy()
    for k in range(40):
        for ekf in (fused, split):
            ekf.predict(U, 1.0)
        for _ in range(10):
            x = rk4_step(ghame, x, U, BETA_TRUE, 0.1)
        y = measurement(ghame, x, U, BETA_TRUE) + rng.normal(size=7) * MEAS_STD
        got = fused.update_measurement_clipped(y, U, LIMIT, counts_fused)
        split.update_measurement(y, U)
        want = core_ekf.clipped_estimate(split.x, split.P, LIMIT, counts_split)
        for name, g, w in zip(("x", "beta", "beta_std"), got, want, strict=True):
            np.testing.assert_array_equal(g, w, err_msg=f"step {k}: {name}")
        np.testing.assert_array_equal(fused.x, split.x, err_msg=f"step {k}: augmented state")
        np.testing.assert_array_equal(fused.P, split.P, err_msg=f"step {k}: covariance")
        np.testing.assert_array_equal(fused.x_post, split.x, err_msg=f"step {k}: x_post")
    np.testing.assert_array_equal(counts_fused, counts_split, err_msg="clip counts")
    # the run exercised both sides of the clip
    assert 0 < counts_split.sum() < 4 * 40, f"clip counts {counts_split}"
    assert np.all(np.abs(got[1]) <= LIMIT), f"beta {got[1]} beyond the clip {LIMIT}"


def test_fused_update_raises_as_the_update_and_counts_nothing(ghame):
    fused, split = _pair(ghame)
    counts = np.zeros(4, dtype=int)
    y = measurement(ghame, X0, U, np.zeros(4))
    for ekf in (fused, split):  # an estimate below the atmosphere's range
        ekf.x = np.concatenate([[-2000.0], X0[1:], np.zeros(4)])
    with pytest.raises(EnvelopeError) as want:
        split.update_measurement(y, U)
    with pytest.raises(EnvelopeError, match=re.escape(str(want.value))):
        fused.update_measurement_clipped(y, U, LIMIT, counts)
    np.testing.assert_array_equal(counts, 0, err_msg="clip counts after a failed update")
