"""`index` on measured profiles from public repositories (provenance: tests/data/real/README.md).

Each profile goes through the reader, the peak finding and the indexing as a user's would,
with the defaults. References are the samples' known phases and the positions their own
authors fitted (cited per test); tolerances say why they are what they are.
"""

from pathlib import Path

import numpy as np
import pytest

from phasefit.scattering import LATTICE_NAMES, Task, analyse, read_profile

REAL = Path(__file__).parents[1] / "data" / "real"
TWO_PI = 2 * np.pi


def index_file(name, q_unit=None):
    profile = read_profile(REAL / name, q_unit)
    task = Task(profile.sample, profile.q, I=profile.I, sigma=profile.sigma)
    return profile, analyse(task, LATTICE_NAMES)


def solution(indexing, name):
    return next(s for s in indexing.solutions if s.lattice.name == name)


def test_cholesteryl_palmitate_calibrant_gives_its_long_spacing():
    # The instrument's q standard: d(001) = 5.2498 nm (Dorset 1987). The raw q of this
    # camera reads low; the source's own calibration is q_true = 1.017987 q_raw + 0.008623
    # 1/nm, so in raw q the first order is at (2 pi / 5.2498 - 0.008623) / 1.017987 and the
    # lamellar spacing read from raw q is 2 pi over that: 5.383 nm. The crystal has more
    # reflections than the 00l series, and on raw q the orders 1-5 also sit on Im3m lines
    # (sqrt 2, 8, 18, ...): lamellar must be the best or a named rival, its spacing within
    # 0.5 % (the pseudo-Voigt centres against the source's Lorentzian ones) and its first
    # three orders indexed.
    _, result = index_file("FAIRsaxs_CholPal_20220214.pdh")
    ix = result.indexing
    assert ix.best.lattice.name == "lamellar" or "lamellar" in ix.competitors, ix.verdict
    lam = solution(ix, "lamellar")
    d_raw = TWO_PI / ((TWO_PI / 5.2498 - 0.008623) / 1.017987)
    assert lam.a == pytest.approx(d_raw, rel=5e-3)
    orders = np.rint(ix.q[lam.indexed] * lam.a / TWO_PI)
    assert {1, 2, 3} <= set(orders.astype(int))


def test_hexagonal_surfactant_phase_is_hex2d_and_not_overclaimed():
    # OTAC/water 70 wt %, 25 C: H1 (the source's phase diagram). Two Bragg peaks at
    # 1 : sqrt 3, which Im3m (sqrt 2 : sqrt 6) indexes just as well: hex2d must be the best,
    # the verdict undecided with Im3m a rival, and a within 1 % of the source's own fit of
    # this sample, q10 = 2.51764 1/nm raw (a = 4 pi / (sqrt 3 q10) = 2.882 nm; the maxima of
    # this file are at 2.528, 0.4 % higher, so 1 % holds either reading).
    _, result = index_file("FAIRsaxs_OTAC_070wtp_T025.pdh")
    ix = result.indexing
    assert ix.best.lattice.name == "hex2d" and not ix.decided
    assert "cubic-Im3m" in ix.competitors
    assert ix.best.a == pytest.approx(2 * TWO_PI / (np.sqrt(3) * 2.51764), rel=1e-2)


def test_lamellar_surfactant_phase_first_order():
    # OTAC/water 94 wt %, 68 C: L-alpha (the source's phase diagram); the source fits the
    # orders at 2.68658 and 5.39375 1/nm raw, the second about 1.5 times the background and
    # below the detection threshold here. One peak cannot decide a lattice: lamellar is the
    # best, undecided, its d within 1 % of 2 pi / 2.68658 (the source's Lorentzian against
    # our pseudo-Voigt on a slit-smeared, asymmetric line).
    _, result = index_file("FAIRsaxs_OTAC_094wtp_T068.pdh")
    ix = result.indexing
    assert ix.best.lattice.name == "lamellar" and not ix.decided
    assert ix.best.a == pytest.approx(TWO_PI / 2.68658, rel=1e-2)


def test_lipid_cubic_profile_with_noisy_low_q_and_a_bilayer_hump():
    # A lipid cubic profile (phase not stated by the source): noise spikes below 0.15 1/nm
    # whose scatter is several times the file's sigma, a broad bilayer hump at 0.43 1/nm,
    # Bragg peaks at 0.62, 0.87, 1.07 1/nm and weaker ones above, and one NaN row. The NaN
    # row is a masked bin; the hump is a broad feature, not indexed; no noise spike is a
    # peak; the three strong Bragg peaks are found (their positions from the profile's
    # maxima, to 1 %) and none is cut off as 'edge'.
    profile, result = index_file("075774_treated_xye.csv", q_unit="A^-1")
    assert profile.meta["masked_bins"] == 1
    fitted = result.fitted
    broad = [q for q, kind in zip(fitted.q, fitted.kind) if kind == "broad"]
    assert len(broad) == 1 and broad[0] == pytest.approx(0.43, rel=0.05)
    bragg = fitted.q[fitted.bragg]
    assert np.all(bragg > 0.5)
    for q in (0.614, 0.866, 1.064):
        assert np.min(np.abs(bragg - q)) < 0.01 * q
    assert result.indexing.best is not None
