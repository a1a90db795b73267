"""Fogden (1996) §2: the printed values, each at its printed precision.

Reference: A. Fogden, Phil. Trans. R. Soc. Lond. A 354 (1996) 2159-2172, text of §2.
A printed value with d decimals is matched to half a unit in its last digit. The H'-T σ
extrema and all σ-extremum locations are approximate in the paper (docs/DESIGN.md §5): they are
tested loosely, with the exact values in the README.
"""

import numpy as np
import pytest

from phasefit import compute_member, landmarks, omega0_for_c_over_a
from phasefit.report.paper_figures import HYDE_SIGMA_GENUS4


def _printed(value, printed, decimals):
    return abs(value - printed) <= 0.5 * 10.0 ** (-decimals) + 1e-12


def test_c_over_a_maxima():
    # "0.783 at ω0 = 0.517 for S'-S'' and 0.824 at ω0 = 0.419 for H'-T"
    ss, ht = landmarks("ss").c_over_a_max, landmarks("ht").c_over_a_max
    assert _printed(ss.value, 0.783, 3) and _printed(ss.omega0, 0.517, 3)
    assert _printed(ht.value, 0.824, 3) and _printed(ht.omega0, 0.419, 3)


def test_ss_sigma_extremum_values():
    # "For S'-S'' the local minimum is 2.708 ... and the local maximum is 2.723"
    lm = landmarks("ss")
    assert _printed(lm.sigma_min.value, 2.708, 3)
    assert _printed(lm.sigma_max.value, 2.723, 3)


def test_sigma_extremum_locations_and_ht_values_approximately():
    # Printed: S'-S'' min at 0.520, max at 0.758; H'-T min 2.574 at 0.422, max 2.576 at 0.493.
    # docs/DESIGN.md §5: the locations are off by ~0.003-0.005 and the H'-T values ~0.001-0.002
    # low, so the tolerances are 0.01 in ω0 and 0.003 in σ.
    ss, ht = landmarks("ss"), landmarks("ht")
    assert abs(ss.sigma_min.omega0 - 0.520) < 0.01
    assert abs(ss.sigma_max.omega0 - 0.758) < 0.01
    assert abs(ht.sigma_min.omega0 - 0.422) < 0.01
    assert abs(ht.sigma_max.omega0 - 0.493) < 0.01
    assert abs(ht.sigma_min.value - 2.574) < 0.003
    assert abs(ht.sigma_max.value - 2.576) < 0.003
    assert ht.sigma_min.value < ht.sigma_max.value


def test_phi_half_crossings():
    # "φ = 0.5 ... occurs at ω0 = 0.65 for S'-S'' and at ω0 = 0.45 for H'-T" (2 decimals).
    assert _printed(landmarks("ss").phi_half_omega0, 0.65, 2)
    assert _printed(landmarks("ht").phi_half_omega0, 0.45, 2)


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_phi_rises_through_the_middle_section(family):
    # "In the middle sections φ rises steadily with ω0."
    phi = [compute_member(family, w).phi for w in np.linspace(0.06, 0.95, 30)]
    assert np.all(np.diff(phi) > 0)


def test_phi_ss_close_to_phi_ht_shifted_by_0_2():
    # "the values φ(ω0) for S'-S'' are in fact very close to φ(ω0 − 0.2) for H'-T over a
    # significant part of this range". Measured: |difference| <= 0.0092 for ω0 in [0.5, 0.85]
    # (it grows to 0.013 at 0.4 and 0.021 at 0.9), while φ itself spans 0.46-0.58 there.
    for w in np.linspace(0.5, 0.85, 8):
        assert abs(compute_member("ss", w).phi - compute_member("ht", w - 0.2).phi) < 0.01


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_vertex_trends_toward_omega0_zero(family):
    # "As ω0 approaches zero the variable Y_C decreases to zero while X_B, Y_D, Y_E all
    # increase to one." Checked as monotone trends over ω0 = 0.3 -> 1e-4, and the values at
    # ω0 = 1e-4 within 0.05 of their limits.
    ws = [0.3, 0.1, 0.03, 0.01, 1e-3, 1e-4]
    m = [compute_member(family, w) for w in ws]
    for name, sign in (("y_c", -1), ("x_b", 1), ("y_d", 1), ("y_e", 1)):
        values = np.array([getattr(x, name) for x in m])
        assert np.all(sign * np.diff(values) > 0), name
    last = m[-1]
    assert last.y_c < 0.05 and min(last.x_b, last.y_d, last.y_e) > 0.95


def test_anderson_cell_ratios_right_branch():
    # Anderson et al. (1990): S'-S'' surfaces with c/a = 0.64 and 0.76 both gave σ = 2.718;
    # the paper: consistent "provided that these c/a values ... correspond to ... ω0 to the
    # right of the maximum". Their σ is a numerical estimate (3 decimals, Surface Evolver-type
    # discretisation), so "close" means within 0.005; the right-branch σ differ from each other
    # by less than 0.003, the left-branch ones by more than 0.1.
    right = [compute_member("ss", omega0_for_c_over_a("ss", r)["right"]).sigma for r in (0.64, 0.76)]
    left = [compute_member("ss", omega0_for_c_over_a("ss", r)["left"]).sigma for r in (0.64, 0.76)]
    assert all(abs(s - 2.718) < 0.005 for s in right)
    assert abs(right[0] - right[1]) < 0.003
    assert abs(left[0] - left[1]) > 0.1
    assert abs(left[0] - 2.718) > 0.1


def test_anderson_ratio_0_80_is_impossible():
    # Anderson et al. could make c/a = 0.78 but not 0.80: 0.80 exceeds the S'-S'' maximum.
    from phasefit import OutOfRangeError

    assert omega0_for_c_over_a("ss", 0.78)["left"] is not None
    with pytest.raises(OutOfRangeError, match="exceeds"):
        omega0_for_c_over_a("ss", 0.80)


def test_hyde_estimate_lies_close_above_the_sigma_curves():
    # Hyde (1990): σ = (9π(g−1)/4)^(1/3) = 2.768 for genus 4, "quite close to the values over
    # the middle sections ..., more so for the S'-S'' than the H'-T surfaces".
    assert _printed(HYDE_SIGMA_GENUS4, 2.768, 3)
    gap_ss = HYDE_SIGMA_GENUS4 - landmarks("ss").sigma_max.value
    gap_ht = HYDE_SIGMA_GENUS4 - landmarks("ht").sigma_max.value
    assert 0 < gap_ss < 0.1
    assert gap_ss < gap_ht < 0.25
