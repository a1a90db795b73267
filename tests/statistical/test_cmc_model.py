"""The CMC model of a sample (phasefit.inference.cmc_model): its exact grid posterior in
(ω0, H·a, k), its H = 0 limit, the calibration of its H·a intervals and its Bayes factor
against the minimal model over the same ω0 range.

References: an independent tensor trapezoid over the un-integrated likelihood in (ω0, H·a, a)
written here (a integrated numerically, not in closed form; H·a on a fixed grid, not the
model's normalised one); the minimal model's evidence (FamilyModel) as the H prior width goes
to 0; Bayesian calibration (truths drawn from the prior are inside the 68 % interval with
probability 0.68); Occam's factor for data at H = 0.
"""

import numpy as np
import pytest

from phasefit.cmc import cmc_table
from phasefit.errors import PhasefitError
from phasefit.inference.cmc_model import (CMCFamilyModel, bayes_factor_cmc_vs_minimal,
                                          minimal_log_evidence_over)
from phasefit.inference.likelihood import A_PRIOR_RANGE_NM, FamilyModel, Observation

_A_NM = 10.0
_REL_ERR = 0.005       # a and c errors: 0.5 %


def _observation(family, omega0, h_times_a, k, phi_err, rng=None):
    """Data from the CMC companion at (ω0, H·a) with assignment k (1: second apolar), a = 10
    nm; exact (rng None) or with normal noise of the stated errors."""
    table = cmc_table(family)
    ratio = table.c_over_a_at(omega0)
    phi = table.phi(omega0, h_times_a)
    phi_ap = phi if k == 1 else 1.0 - phi
    a, c = _A_NM, _A_NM * ratio
    a_err, c_err = _REL_ERR * a, _REL_ERR * c
    if rng is not None:
        a, c = a + a_err * rng.standard_normal(), c + c_err * rng.standard_normal()
        phi_ap = phi_ap + phi_err * rng.standard_normal()
    return Observation(a=a, a_err=a_err, c=c, c_err=c_err, ac_corr=0.0, phi_apolar=phi_ap,
                       phi_err=phi_err)


def _tensor_trapezoid(family, obs, omega0, h):
    """Evidence, mode probabilities and H·a median by a dense trapezoid in (ω0, H·a, a)
    over an ω0 window where the tabled H·a range covers all of [h[0], h[-1]], the H prior
    range (so its density is the constant 1 / (h[-1] − h[0]))."""
    table = cmc_table(family)
    lo, hi = table.fold_h_times_a(omega0)
    assert np.all(lo <= h[0] + 1e-12) and np.all(hi >= h[-1] - 1e-12)
    ratio = table.c_over_a_at(omega0)
    a = np.linspace(obs.a - 10 * obs.a_err, obs.a + 10 * obs.a_err, 401)
    icov = np.linalg.inv(obs.covariance)
    d_a = obs.a - a[None, :]
    d_c = obs.c - a[None, :] * ratio[:, None]
    q = icov[0, 0] * d_a ** 2 + 2 * icov[0, 1] * d_a * d_c + icov[1, 1] * d_c ** 2
    norm_ac = 1.0 / (2 * np.pi * np.sqrt(np.linalg.det(obs.covariance)))
    like_ac = np.trapezoid(norm_ac * np.exp(-0.5 * q), a, axis=1)          # (N,)
    phi = table.phi(omega0[:, None], h[None, :])
    prior = 0.5 / (table.omega0_max - table.omega0_min) / (h[-1] - h[0]) \
        / (A_PRIOR_RANGE_NM[1] - A_PRIOR_RANGE_NM[0])
    joint = []
    for phi_ap in (1.0 - phi, phi):
        like_phi = np.exp(-0.5 * ((obs.phi_apolar - phi_ap) / obs.phi_err) ** 2) \
            / (np.sqrt(2 * np.pi) * obs.phi_err)
        joint.append(prior * like_ac[:, None] * like_phi)
    joint = np.array(joint)                                               # (2, N, M)
    # the window must hold all the mass: the integrand is negligible at each of its ω0 ends
    # that is not the table's own end
    table_end = np.isclose(omega0[[0, -1]], [table.omega0_min, table.omega0_max])
    edges = joint[:, [0, -1], :].max(axis=(0, 2)) / joint.max()
    assert np.all(table_end | (edges < 1e-12))
    z_k = np.trapezoid(np.trapezoid(joint, h, axis=2), omega0, axis=1)
    marginal_h = np.trapezoid(joint.sum(axis=0), omega0, axis=0)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (marginal_h[1:] + marginal_h[:-1])
                                           * np.diff(h))])
    median = np.interp(0.5 * cdf[-1], cdf, h)
    return np.log(z_k.sum()), z_k / z_k.sum(), median


@pytest.mark.parametrize("family, omega0, h_true, k, h_range, window", [
    ("ht", 0.72, 0.06, 1, (-0.1, 0.1), (0.62, 0.82)),
    # φ ≈ 0.5 here, so both assignments hold mass; the window starts at the table's end
    ("ss", 0.64, 0.03, 0, (-0.05, 0.1), (0.6, 0.74))])
def test_grid_posterior_matches_an_independent_tensor_trapezoid(family, omega0, h_true, k,
                                                                 h_range, window):
    # φ error 0.002: the H·a posterior is then narrower than the prior (an informative test)
    obs = _observation(family, omega0, h_true, k, phi_err=0.002)
    grid = CMCFamilyModel(family, obs, h_prior_range=h_range).grid_posterior()
    w = np.linspace(*window, 801)
    log_z, probs, median = _tensor_trapezoid(family, obs, w, np.linspace(*h_range, 401))
    # the reference's own trapezoid error, measured by doubling both its grids: < 3e-6 in
    # log Z, < 1e-6 in the median; the model's Simpson evidence agrees with a (1601, 1601)
    # reference to 3e-7
    assert grid.log_evidence == pytest.approx(log_z, abs=1e-5)
    got = grid.mode_probabilities()
    assert got[("right", "first")] == pytest.approx(probs[0], abs=1e-5)
    assert got[("right", "second")] == pytest.approx(probs[1], abs=1e-5)
    # the median from the grid's per-row CDF (61 H nodes, measured 5e-6 off)
    assert grid.h_quantiles(None, [0.5])[0] == pytest.approx(median, abs=5e-5)


def test_minimal_evidence_over_a_range_against_the_full_range_route():
    # Z over [lo, hi] with the prior renormalised there = Z_full · (full width / window
    # width) · P_full(ω0 in the window), when the mass lies inside the window (uniform prior)
    obs = _observation("ht", 0.72, 0.0, 1, phi_err=0.01)
    model = FamilyModel("ht", obs)
    full = model.grid_posterior()
    lo, hi = 0.47, 0.95
    inside = full.omega0_cdf(hi) - full.omega0_cdf(lo)
    expected = full.log_evidence + np.log((model.omega0_max - model.omega0_min) / (hi - lo)) \
        + np.log(inside)
    assert minimal_log_evidence_over(model, (lo, hi)) == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_shrinking_h_prior_tends_to_the_minimal_evidence(family):
    table = cmc_table(family)
    omega0 = 0.5 * (table.omega0_min + table.omega0_max)
    obs = _observation(family, omega0, 0.03, 1, phi_err=0.005,
                       rng=np.random.default_rng(3))
    minimal = minimal_log_evidence_over(FamilyModel(family, obs),
                                        (table.omega0_min, table.omega0_max))
    gaps = []
    for width in (1e-2, 1e-4, 1e-6):
        log_z = CMCFamilyModel(family, obs, h_prior_range=(-width, width)) \
            .grid_posterior().log_evidence
        gaps.append(abs(log_z - minimal))
    # the gap falls with the width (φ is linear in H near 0, so the gap goes like width)
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 1e-5


@pytest.mark.parametrize("phi_err", [0.01, 0.002])
def test_h_intervals_are_calibrated_for_truths_from_the_prior(phi_err):
    # Bayesian calibration: truths (ω0, H·a, k) drawn from the model's own prior fall in the
    # central 68 % interval with probability 0.68; 3 binomial standard errors over 100 draws
    family = "ht"
    table = cmc_table(family)
    rng = np.random.default_rng(2026)
    n, inside = 100, 0
    for _ in range(n):
        omega0 = rng.uniform(table.omega0_min, table.omega0_max)
        lo, hi = table.fold_h_times_a(omega0)
        h_true = rng.uniform(lo, hi)
        obs = _observation(family, omega0, h_true, int(rng.integers(2)), phi_err, rng)
        q16, q84 = CMCFamilyModel(family, obs).grid_posterior().h_quantiles(None, (0.16, 0.84))
        inside += q16 <= h_true <= q84
    tolerance = 3 * np.sqrt(0.68 * 0.32 / n)
    assert abs(inside / n - 0.68) <= tolerance


def _log_bayes_factors(family, omega0, h_values, phi_err, n, seed):
    rng = np.random.default_rng(seed)
    table = cmc_table(family)
    out = []
    for i in range(n):
        obs = _observation(family, omega0, h_values[i % len(h_values)], 1, phi_err, rng)
        model = CMCFamilyModel(family, obs)
        out.append(model.grid_posterior().log_evidence - minimal_log_evidence_over(
            model.minimal, (table.omega0_min, table.omega0_max)))
    return np.array(out)


def test_bayes_factor_favours_minimal_at_h_zero_and_cmc_where_phi_resolves_it():
    n = 40
    # H = 0: the CMC model spreads its prior over H·a for no gain in fit (Occam's factor), so
    # the minimal model is favoured in most draws (measured 77-82 % over 60 draws; asserted:
    # above 1/2 by about 3 binomial standard errors of 40 draws)
    at_zero = _log_bayes_factors("ht", 0.7, [0.0], 0.01, n, seed=11)
    assert np.mean(at_zero < 0) >= 0.55
    # |H·a| = 0.08 with the φ error 0.01: φ moves by at most ~0.005 between H·a = 0 and
    # 0.08 in the tables, half the error, so the factor says nothing either way
    weak = _log_bayes_factors("ht", 0.7, [0.08, -0.08], 0.01, n, seed=12)
    assert np.mean(np.abs(weak) < np.log(3)) >= 0.9
    # with the φ error 0.002 the shift is 2-3 errors: CMC is favoured in most draws
    # (measured 77-78 % over 60 draws)
    resolved = _log_bayes_factors("ht", 0.7, [0.08, -0.08], 0.002, n, seed=13)
    assert np.mean(resolved > 0) >= 0.55


def test_bayes_factor_result_and_curvature_words():
    # φ error 0.001: φ moves by 5 errors between H·a = 0 and 0.08 (measured odds 7 : 1)
    obs = _observation("ht", 0.7, 0.08, 1, phi_err=0.001)
    out = bayes_factor_cmc_vs_minimal("ht", obs)
    assert out["favoured"] == "cmc" and out["verdict"] == "the data need curvature"
    assert out["omega0_range"] == [0.47, 0.95]
    mode = out["cmc"]["modes"]["right/second"]
    # H·a > 0 with the second labyrinth apolar: the curvature points into the apolar one
    assert mode["curvature_towards"] == "apolar" and mode["curvature_type"].startswith("type I ")
    assert mode["h_times_a"]["q16"] < 0.08 < mode["h_times_a"]["q84"]
    # radius a/|H·a| from the median |H·a|, a ≈ 10 nm
    assert 10.0 / mode["h_times_a"]["q84"] < mode["radius"]["median"] < 10.0 / 0.02
    # the same data with the other assignment (first labyrinth apolar): towards the polar one
    obs0 = _observation("ht", 0.7, 0.08, 0, phi_err=0.001)
    grid = CMCFamilyModel("ht", obs0).grid_posterior()
    assert grid.most_probable_mode() == ("right", "first")
    assert grid.curvature_towards(("right", "first")) == "polar"
    factors = [s["width_factor"] for s in out["sensitivity"]]
    assert factors == [0.5, 2.0] and out["sensitivity"][1]["clipped"]
    # the default range is the whole table, so its double (clipped to it) is the same prior
    assert out["sensitivity"][1]["log10_bayes_factor"] == pytest.approx(
        out["log10_bayes_factor"], abs=1e-12)
    # the same curvature with the φ error 0.01: φ moves by half an error, so the odds are
    # below 3 : 1 and the verdict is that the minimal model is enough
    weak = bayes_factor_cmc_vs_minimal("ht", _observation("ht", 0.7, 0.08, 1, phi_err=0.01))
    assert weak["verdict"] == "minimal is enough"
    assert weak["evidence"] == "not worth more than a bare mention"


def test_bad_h_prior_range_is_one_clear_error():
    obs = _observation("ss", 0.8, 0.0, 1, phi_err=0.01)
    with pytest.raises(PhasefitError, match="min <= 0 <= max"):
        CMCFamilyModel("ss", obs, h_prior_range=(0.01, 0.05))
