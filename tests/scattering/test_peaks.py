"""Peak finding and fitting on synthetic profiles with known peaks.

References: the peaks put into ``synthetic_profile`` (centres, FWHMs, areas, a power-law
background, Gaussian noise of known sigma). Tolerances: recovered values within 3.5 reported
errors; the scatter of the centres over 40 noise draws against the reported error (a sample
standard deviation from 40 draws has a relative standard error of 11 %, bound at 35 %);
errors proportional to the noise (the same noise pattern scaled, so the ratio is exact up to
the small shift of the optimum: 5 %).
"""

import numpy as np
import pytest
from scipy.integrate import quad

from phasefit.scattering import fit_peaks, pseudo_voigt, synthetic_profile
from phasefit.scattering.peaks import MAX_GROUP

Q = np.linspace(0.3, 2.6, 1600)
CENTRES = np.array([0.62, 0.88, 1.20, 1.235, 1.80])      # 1.20 / 1.235 overlap
AREAS = np.array([2.0, 1.0, 0.5, 0.4, 0.3])
FWHM = np.array([0.012, 0.012, 0.015, 0.015, 0.02])


@pytest.mark.parametrize("eta", [0.0, 0.5, 1.0])
def test_pseudo_voigt_unit_area_and_fwhm(eta):
    f = lambda x: pseudo_voigt(x, 1.0, 0.02, eta)        # noqa: E731
    area = sum(quad(f, lo, hi, limit=200)[0] for lo, hi in
               ((-np.inf, 0.9), (0.9, 1.0), (1.0, 1.1), (1.1, np.inf)))
    assert area == pytest.approx(1.0, rel=1e-6)
    half = pseudo_voigt(np.array([1.0, 1.01]), 1.0, 0.02, eta)
    assert half[1] == pytest.approx(half[0] / 2, rel=1e-12)


def test_recovers_positions_widths_areas():
    I, s = synthetic_profile(Q, CENTRES, AREAS, FWHM, eta=0.5, background=(0.5, 2.0),
                             noise=0.02, rng=3)
    f = fit_peaks(Q, I, s)
    assert len(f) == len(CENTRES)
    np.testing.assert_array_less(np.abs(f.q - CENTRES), 3.5 * f.q_err)
    np.testing.assert_array_less(np.abs(f.fwhm - FWHM), 3.5 * f.fwhm_err)
    np.testing.assert_array_less(np.abs(f.area - AREAS), 3.5 * f.area_err)
    assert "overlap" in f.flags[2] and "overlap" in f.flags[3]
    assert f.flags[0] == ""


def test_weak_peak_flagged_and_noise_not_found():
    # The second peak's area is about 7 times its error (0.003 against ~4.3e-4): significant
    # (> 3) and weak (< 10), each by more than 3 of the ratio's unit standard deviation.
    I, s = synthetic_profile(Q, [0.8, 1.5], [1.0, 0.003], [0.015, 0.015], eta=0.5,
                             background=(0.5, 2.0), noise=0.01, rng=5)
    f = fit_peaks(Q, I, s, min_snr=3)
    assert len(f) >= 1 and abs(f.q[0] - 0.8) < 0.001
    for i in range(1, len(f)):
        assert "weak" in f.flags[i]
    pure_noise = fit_peaks(Q, 0.5 * Q ** -2 + np.random.default_rng(1).normal(0, 0.01, len(Q)),
                           np.full(len(Q), 0.01))
    assert len(pure_noise) <= 1


def test_errors_match_scatter():
    pos, err = [], []
    for seed in range(40):
        I, s = synthetic_profile(Q, CENTRES[:2], AREAS[:2], FWHM[:2], eta=0.5,
                                 background=(0.5, 2.0), noise=0.05, rng=seed)
        f = fit_peaks(Q, I, s)
        assert len(f) == 2
        pos.append(f.q)
        err.append(f.q_err)
    pos, err = np.array(pos), np.array(err)
    np.testing.assert_allclose(pos.std(axis=0, ddof=1), err.mean(axis=0), rtol=0.35)


def test_errors_scale_with_noise():
    clean, _ = synthetic_profile(Q, CENTRES, AREAS, FWHM, eta=0.5, background=(0.5, 2.0),
                                 noise=0.0, rng=0)
    pattern = np.random.default_rng(11).normal(0, 1, len(Q))
    fits = []
    for noise in (0.005, 0.02):
        fits.append(fit_peaks(Q, clean + noise * pattern, np.full(len(Q), noise)))
    assert len(fits[0]) == len(fits[1]) == len(CENTRES)
    np.testing.assert_allclose(fits[1].q_err / fits[0].q_err, 4.0, rtol=0.05)
    np.testing.assert_allclose(fits[1].area_err / fits[0].area_err, 4.0, rtol=0.05)


def test_a_chain_of_overlapping_peaks_keeps_every_peak():
    # Equal peaks 1.2 FWHM apart. Six are one group: centres within 3.5 reported errors of
    # those put in. Ten are cut into groups of MAX_GROUP, and each group's window must still
    # hold its own outer peaks (the neighbour across the cut is fitted with it): all ten
    # found, within 5 % of the FWHM (the cut's bias, measured 3.3 %; peaks.MAX_GROUP).
    q = np.linspace(0.5, 2.0, 3000)
    for n in (6, 10):
        centres = 1.0 + np.arange(n) * 0.048
        I, s = synthetic_profile(q, centres, np.full(n, 0.05), np.full(n, 0.04), 0.5,
                                 (0.5, 2.0), 0.005, np.random.default_rng(0))
        f = fit_peaks(q, I, s)
        assert len(f) == n
        if n <= MAX_GROUP:
            np.testing.assert_array_less(np.abs(f.q - centres), 3.5 * f.q_err)
        else:
            np.testing.assert_array_less(np.abs(f.q - centres), 0.05 * 0.04)
