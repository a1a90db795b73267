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


def test_undecided_verdict_in_plain_words():
    """1 : √3 : 2 is hex2d (10, 11, 20), Im3m (110, 211, 220) and Pn3m (110, 211, 220): the
    verdict names the best, the rivals with their Δscore, and what would have decided."""
    res = index_peaks(np.array([1.0, 3 ** 0.5, 2.0]), np.full(3, 0.002))
    assert not res.decided and len(res.competitors) >= 2
    best = res.best.lattice.name
    assert res.verdict.startswith(f"undecided: {best} fits best, but {res.competitors[0]} "
                                  f"(Δscore ")
    assert res.verdict.endswith(" fit nearly as well; a difference of 6 (strong evidence) is "
                                "needed to decide")
    for name in res.competitors:
        assert name in res.verdict
    assert f" and {res.competitors[-1]} (" in res.verdict
    assert "needed;" not in res.verdict and res.verdict.count(";") == 1     # one sentence


def test_undecided_against_unrelated_peaks_in_plain_words():
    """One peak: every lattice indexes it, and none beats taking it as unrelated."""
    res = index_peaks([1.0], [0.01])
    assert not res.decided
    assert "taking the peaks as unrelated fits" in res.verdict
    assert res.verdict.endswith("a difference of 6 (strong evidence) is needed to decide")
