"""What ``phasefit index`` says to a reader: ratio tables, distinguishing lines, verdicts.

The references are closed forms: the ideal ratios are sqrt(N) with N = h^2 + k^2 + l^2
(cubic), h^2 + hk + k^2 (hex2d) or h^2 (lamellar), and exact peak lists are built from them,
so observed ratios must equal q_i / q_1 to rounding (1e-12).
"""

import numpy as np

from phasefit.scattering import index_peaks


def test_peaks_at_exact_line_ratios_raise_no_warning():
    """Peaks at exactly the ratio of two lines: a two-length trial cell whose second 1/c^2
    rounds to 0 gave 1/sqrt(0) (a RuntimeWarning, an error under pytest's filterwarnings)."""
    for q in ([1.0, 1.0], [1.0, 2.0, 2.0], np.sqrt([1, 3, 4, 7, 9]),
              0.8 * np.sqrt([2, 3, 4, 6, 8, 9])):
        res = index_peaks(q, np.full(len(q), 1e-3))
        assert res.solutions
