"""The calibrated p-value (phasefit.inference.calibration): its statistic and its null
distribution."""

import functools

import numpy as np
import pytest
from scipy import stats

from phasefit.inference.calibration import bootstrap_p_value, candidate_members, chi2_min
from phasefit.inference.likelihood import FamilyModel, Observation
from phasefit.minimal import landmarks, load_table


@functools.lru_cache(maxsize=None)
def _near_maximum(family):
    """ω0 nodes (spacing 1e-5) whose c/a lies within 0.01 of the family maximum."""
    grid = np.linspace(1e-4, 0.9999, 100001)
    ratio = load_table(family).spline("c_over_a")(grid)
    return grid[ratio >= landmarks(family).c_over_a_max.value - 0.01]


def _null_draw(family, rng, where, a_err=0.1, phi_err=0.02):
    """Data simulated from the model itself: ω0 uniform in [0.02, 0.98] ("prior") or with
    c/a within 0.01 of the family maximum ("max"), either assignment, a = 10 nm."""
    table = load_table(family)
    ratio, phi = table.spline("c_over_a"), table.spline("phi")
    w = rng.uniform(0.02, 0.98) if where == "prior" else rng.choice(_near_maximum(family))
    phi_ap = phi(w) if rng.integers(2) else 1 - phi(w)
    return Observation(10 + a_err * rng.standard_normal(), a_err,
                       10 * ratio(w) + a_err * rng.standard_normal(), a_err, 0.0,
                       phi_ap + phi_err * rng.standard_normal(), phi_err)


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_vectorised_chi2_min_matches_the_best_fit(family):
    # Two routes to the same minimum: best_fit minimises the residual form of the chi2 with
    # scipy's bounded scalar search; chi2_min uses the contrast form (c - r a)^2 / var(c - r a)
    # over the candidate members. The candidates are 0.05 sigma apart, so the search error is
    # below (0.05 / 2)^2 = 6.3e-4; allowed 1e-3. Precise and imprecise data, both families.
    rng = np.random.default_rng(4)
    for i in range(40):
        err = (0.1, 0.01)[i % 2]
        obs = _null_draw(family, rng, "prior" if i % 3 else "max", a_err=err, phi_err=err / 5)
        model = FamilyModel(family, obs)
        fit = model.best_fit()
        r0 = float(model.c_over_a(fit["omega0"]))
        p0 = float(model.phi_apolar(np.asarray(fit["omega0"]), np.asarray(fit["k"])))
        *_, ratio, phi = candidate_members(model, (fit["a"], r0, p0),
                                           2.5 * np.sqrt(fit["chi2"]) + 1)
        got = chi2_min(model, np.array([obs.a]), np.array([obs.c]), np.array([obs.phi_apolar]),
                       ratio, phi)[0]
        assert got >= fit["chi2"] - 1e-9          # a search over members cannot beat the minimum
        assert got - fit["chi2"] < 1e-3


def test_p_value_is_exact_when_no_simulation_exceeds():
    # Definition: p = (1 + #exceeding) / (n + 1); a c/a far above the S'-S'' maximum leaves
    # every simulated chi2 below the observed one.
    obs = Observation(10.0, 0.03, 8.6, 0.03, 0.0, 0.5, 0.01)
    model = FamilyModel("ss", obs)
    res = bootstrap_p_value(model, model.best_fit(), 300, np.random.default_rng(0))
    assert res["n_exceeding"] == 0 and res["p_value"] == 1 / 301
    assert res["mc_error"] == pytest.approx(np.sqrt(res["p_value"] * (1 - res["p_value"]) / 300))


# Both families and both places run by default once each; the other two pairings with -m slow.
@pytest.mark.parametrize("family, where", [
    ("ss", "prior"), ("ht", "max"),
    pytest.param("ss", "max", marks=pytest.mark.slow),
    pytest.param("ht", "prior", marks=pytest.mark.slow)])
def test_calibrated_p_value_is_uniform_under_the_null(family, where):
    # Requirement: under data simulated from the model (errors 0.1 nm on a and c,
    # 0.02 on phi), the calibrated p is uniform: 1000 draws, Kolmogorov-Smirnov p > 0.001
    # (false alarm 0.1 % per case) and the rejection rate at 0.05
    # within its binomial 3 sigma (0.05 +/- 0.021). 200 bootstrap simulations per draw (the
    # p-values' grid of 1/201 is far finer than what KS resolves with 1000 draws). The chi2_1
    # reference fails this: its measured rates were 0.03-0.04 at a nominal 0.05.
    rng = np.random.default_rng({"ss": 11, "ht": 12}[family] + (0 if where == "prior" else 100))
    n = 1000
    p = np.empty(n)
    for i in range(n):
        model = FamilyModel(family, _null_draw(family, rng, where))
        p[i] = bootstrap_p_value(model, model.best_fit(), 200, rng)["p_value"]
    assert stats.kstest(p, "uniform").pvalue > 1e-3
    assert abs(np.mean(p < 0.05) - 0.05) < 3 * np.sqrt(0.05 * 0.95 / n)
