"""The Monte Carlo error of quantiles from posterior draws, and numbers printed beside a
threshold.

Reference for the Monte Carlo error: the spread of the sample quantiles over 300 repeated
draws of 4000 (the packing's number of draws) from a standard normal, and the asymptotic
standard error sqrt(q (1 - q) / n) / density(quantile) (0.0238 at q = 0.16 and 0.84, 0.0198
at the median).
"""

import numpy as np
import pytest

from phasefit.inference import number_beside_threshold
from phasefit.inference.assess import _quantiles


def test_mc_error_matches_the_spread_of_repeated_quantiles():
    rng = np.random.default_rng(5)
    draws = rng.standard_normal((300, 4000))
    spread = np.percentile(draws, [16, 50, 84], axis=1).std(axis=1, ddof=1).max()
    estimate = np.mean([_quantiles(d, "1")["mc_error"] for d in draws])
    # 300 repeats estimate a standard deviation to ~4 %, the estimator's mean is exact to
    # ~2 % at these n: 15 % covers both with room.
    assert estimate == pytest.approx(spread, rel=0.15)
    assert estimate == pytest.approx(np.sqrt(0.16 * 0.84 / 4000) / 0.24324, rel=0.15)
    q = _quantiles(3.0 + 2.0 * draws[0], "nm")
    assert q["unit"] == "nm" and q["mc_error"] == pytest.approx(2 * _quantiles(draws[0], "1")
                                                                ["mc_error"], rel=1e-9)


@pytest.mark.parametrize("value, threshold, digits, text", [
    (0.8995, 0.9, 2, "0.899"), (0.9, 0.9, 2, "0.9"), (0.905, 0.9, 2, "0.91"),
    (50 / 1001, 0.05, 3, "0.04995"), (0.0500001, 0.05, 3, "0.05"), (0.2, 0.05, 3, "0.2")])
def test_numbers_beside_a_threshold_show_their_side(value, threshold, digits, text):
    # Reference: the printed number read back lies on the same side of the threshold as the
    # value; each case written out by hand.
    out = number_beside_threshold(value, threshold, digits)
    assert out == text
    assert (float(out) >= threshold) == (value >= threshold)
