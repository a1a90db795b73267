"""Assessment on synthetic samples with known truth (seeded)."""

import json

import numpy as np
import pytest
from scipy import integrate

from phasefit import compute_member
from phasefit.inference.assess import AssessOptions, assess_family, assess_sample
from phasefit.cli.main import main
from phasefit.inference.likelihood import FamilyModel, Observation
from phasefit.inference.samples_csv import Sample


def synthetic(family, omega0, apolar, a=10.0, a_err=0.03, c_err=0.03, phi_err=0.01,
              rng=None, lattice=None, corr=0.0):
    """A sample generated from a family member (noise-free unless ``rng`` is given)."""
    m = compute_member(family, omega0)
    phi = m.phi if apolar == "second" else 1 - m.phi
    c = a * m.c_over_a
    if rng is not None:
        cov = [[a_err ** 2, corr * a_err * c_err], [corr * a_err * c_err, c_err ** 2]]
        a, c = rng.multivariate_normal([a, c], cov)
        phi = phi + phi_err * rng.standard_normal()
    fams = ("ss", "ht") if lattice == "unknown" else (family,)
    return Sample(sample="syn", line=2, lattice=lattice or family, families=fams, a=a,
                  a_err=a_err, c=c, c_err=c_err, ac_corr=corr, phi_apolar=phi,
                  phi_err=phi_err, phi_given="phi_apolar")


# Truths whose three alternative modes (other assignment; other branch with the same c/a and
# either assignment) predict a φ_apolar at least 0.031 away (measured with
# compute_member/omega0_for_c_over_a), i.e. >= 6 sigma at phi_err = 0.005: the data can tell
# the modes apart. Many truths cannot be told apart at all (see S7 in data/examples).
@pytest.mark.parametrize("family, omega0, apolar, branch", [
    ("ss", 0.35, "second", "left"),
    ("ss", 0.75, "first", "right"),
    ("ht", 0.95, "second", "right"),
    ("ht", 0.10, "first", "left"),
])
def test_recovery_of_truth(family, omega0, apolar, branch):
    # Errors 0.3 % on a and c, 0.005 on φ.
    rng = np.random.default_rng(11)
    sample = synthetic(family, omega0, apolar, phi_err=0.005, rng=rng)
    res = assess_family(sample, family, AssessOptions(seed=3))
    assert res.verdict == "consistent"
    d = res.draws
    lo, hi = np.percentile(d["omega0"], [2.5, 97.5])
    assert lo < omega0 < hi
    best = max(res.modes, key=lambda m: m["probability"])
    assert (best["branch"], best["apolar_labyrinth"]) == (branch, apolar)
    assert best["probability"] > 0.9
    assert res.diagnostics["converged"]
    assert 0.2 < res.diagnostics["acceptance"] < 0.9


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mcmc_agrees_with_exact_grid_on_a_four_mode_posterior(seed):
    # Large errors leave all four modes (2 branches x 2 assignments) populated; walkers start
    # in equal numbers in each, so agreement with the grid shows genuine mode mixing.
    # Requirement: mode probabilities within 0.02 of the exact grid.
    s = synthetic("ss", 0.75, "second", a_err=0.05, c_err=0.05, phi_err=0.1)
    res = assess_family(s, "ss", AssessOptions(seed=seed))
    grid_probs = [m["probability_grid"] for m in res.modes]
    assert min(grid_probs) > 0.05                      # really four modes
    for m in res.modes:
        assert abs(m["probability"] - m["probability_grid"]) < 0.02
    assert res.diagnostics["grid_max_abs_diff"] < 0.03


def test_same_seed_same_chain_and_different_seed_differs():
    s = synthetic("ht", 0.4, "first")
    r1 = assess_family(s, "ht", AssessOptions(seed=7))
    r2 = assess_family(s, "ht", AssessOptions(seed=7))
    r3 = assess_family(s, "ht", AssessOptions(seed=8))
    np.testing.assert_array_equal(r1.chain, r2.chain)
    assert not np.array_equal(r1.chain[:10], r3.chain[:10])


def test_c_over_a_above_the_maximum_is_inconsistent_with_reason():
    s = synthetic("ss", 0.5, "second")
    s = Sample(**{**s.__dict__, "c": s.a * 0.85})
    res = assess_family(s, "ss", AssessOptions(seed=1))
    assert res.verdict == "inconsistent"
    assert "exceeds the S'-S'' maximum" in res.reason and res.p_value_chi2 < 1e-6
    # No bootstrap simulation reaches the observed chi2: the calibrated p is its floor.
    cal = res.p_value_calibration
    assert cal["n_exceeding"] == 0 and res.p_value == 1 / (cal["n_simulations"] + 1)
    assert res.as_dict()["conditional_on_rejected_model"] is True


def test_c_over_a_slightly_above_maximum_within_error_is_consistent():
    # c/a 0.5 % above the maximum with a 1 % error on c: within the error, so not rejected.
    s = synthetic("ss", 0.517, "second", a_err=0.01, c_err=0.08)
    s = Sample(**{**s.__dict__, "c": s.c * 1.005})
    assert assess_family(s, "ss", AssessOptions(seed=1)).verdict == "consistent"


def test_bayes_factor_prefers_the_true_family_when_distinguishable():
    # H'-T at ω0 = 0.42 has c/a = 0.824, impossible for S'-S'' (max 0.783).
    s = synthetic("ht", 0.42, "second", lattice="unknown")
    res = assess_sample(s, AssessOptions(seed=2))
    verdicts = {r.family: r.verdict for r in res.results}
    assert verdicts == {"ss": "inconsistent", "ht": "consistent"}
    assert res.bayes_factor_log10 < -5


def test_marginal_over_a_matches_numerical_integration():
    # The closed-form integral over a (likelihood.FamilyModel._log_marginal) against scipy's
    # quad over a of exp(log_probability). Independent routes; tolerance 1e-8 relative
    # (quad's default accuracy).
    s = synthetic("ss", 0.6, "second", corr=0.4)
    model = FamilyModel("ss", Observation(s.a, s.a_err, s.c, s.c_err, 0.4, s.phi_apolar, s.phi_err))
    for omega0, k in ((0.55, 1), (0.62, 0), (0.3, 1)):
        x = omega0 if k == 1 else -omega0
        mean, sd = model.conditional_a(omega0)
        num, _ = integrate.quad(lambda a: np.exp(model.log_probability([x, a])),
                                mean - 12 * sd, mean + 12 * sd, epsabs=0, epsrel=1e-11, limit=200)
        assert abs(np.exp(model._log_marginal(omega0, k)) / num - 1) < 1e-8


def test_log_probability_support():
    model = FamilyModel("ht", Observation(10, 0.1, 8, 0.1, 0, 0.5, 0.02))
    # The a prior is uniform on the fixed range A_PRIOR_RANGE_NM = (1e-3, 1e6) nm, not on one
    # around the measured a: 4.9 and 20.1 nm are inside it (the likelihood is tiny there, the
    # density finite).
    lp = model.log_probability(np.array([[0.5, 10.0], [-0.5, 10.0], [0.5, 4.9], [0.5, 20.1],
                                         [0.99995, 10], [0.5, 9e-4], [0.5, 1.01e6],
                                         [0.00005, 10]]))
    assert np.all(np.isfinite(lp[:4])) and np.all(np.isneginf(lp[4:]))


def test_grid_posterior_intervals_are_calibrated():
    # Draws from the prior (ω0 uniform, k fair coin, a = 10 nm), data with 0.5 % errors on a
    # and c and 0.02 on φ. Equal-tailed 68 % and 95 % intervals of the exact grid posterior
    # must cover the true ω0 at their nominal rates; 300 draws give binomial standard errors
    # 0.027 and 0.013, and the test allows 3 of them.
    rng = np.random.default_rng(2026)
    hits68 = hits95 = 0
    n = 300
    for _ in range(n):
        family = "ss" if rng.uniform() < 0.5 else "ht"
        omega0 = rng.uniform(1e-4, 0.9999)
        apolar = "second" if rng.uniform() < 0.5 else "first"
        s = synthetic(family, omega0, apolar, a_err=0.05, c_err=0.05, phi_err=0.02, rng=rng)
        model = FamilyModel(family, Observation(s.a, s.a_err, s.c, s.c_err, 0, s.phi_apolar, s.phi_err))
        grid = model.grid_posterior(points=4001)
        cdf = grid.omega0_cdf(grid.omega0)
        q = np.interp([0.025, 0.16, 0.84, 0.975], cdf, grid.omega0)
        hits68 += q[1] <= omega0 <= q[2]
        hits95 += q[0] <= omega0 <= q[3]
    assert abs(hits68 / n - 0.68) < 3 * np.sqrt(0.68 * 0.32 / n)
    assert abs(hits95 / n - 0.95) < 3 * np.sqrt(0.95 * 0.05 / n)


def test_example_file_end_to_end_json_contract(tmp_path, capsys):
    out = tmp_path / "rep"
    code = main(["assess", "data/examples/synthetic_samples.csv", "--json", "--out", str(out),
                 "--no-plots", "--seed", "1"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert set(data) >= {"phasefit_version", "unit", "samples"} and data["unit"] == "nm"
    by_id = {s["sample"]: s for s in data["samples"]}
    assert by_id["S5"]["verdict"] == "not applicable"
    assert by_id["S3"]["results"][0]["verdict"] == "inconsistent"
    assert "bayes_factor_ss_ht" in by_id["S4"]
    for sid in ("S1", "S2", "S6", "S7"):
        r = by_id[sid]["results"][0]
        assert r["verdict"] == "consistent"
        assert set(r) >= {"family", "verdict", "p_value", "reason", "omega0", "modes",
                          "p_second_apolar", "c_over_a", "phi_apolar", "sigma", "packing",
                          "diagnostics"}
        assert set(r["omega0"]) >= {"median", "q16", "q84"}
        assert set(r["diagnostics"]) >= {"tau", "acceptance", "n_samples", "grid_max_abs_diff"}
        assert r["p_value_calibration"]["n_simulations"] == 1000
        assert r["conditional_on_rejected_model"] is False
        for m in r["modes"]:
            assert set(m) >= {"branch", "apolar_labyrinth", "probability", "omega0_median",
                              "probability_mcmc", "probability_grid"}
            # The grid value is the result; the MCMC is the check beside it.
            assert m["probability"] == m["probability_grid"]
            assert abs(m["probability_mcmc"] - m["probability"]) <= r["diagnostics"]["grid_tolerance"]
            if m["probability"] >= 0.01:
                assert m["reported"] and set(m["packing"]) >= {"cell_volume", "apolar_thickness"}
                assert m["omega0"]["q16"] <= m["omega0"]["median"] <= m["omega0"]["q84"]
            else:
                assert not m["reported"] and "packing" not in m
    s3 = by_id["S3"]["results"][0]
    assert s3["conditional_on_rejected_model"] is True and s3["p_value"] < 0.05
    # The truth behind the synthetic samples (data/examples/synthetic_truth.csv).
    truth = {"S1": (0.80, "right", "second"), "S2": (0.95, "right", "first"),
             "S6": (0.35, "left", "first")}
    for sid, (_omega0, branch, apolar) in truth.items():
        r = by_id[sid]["results"][0]
        best = max(r["modes"], key=lambda m: m["probability"])
        assert (best["branch"], best["apolar_labyrinth"]) == (branch, apolar), sid
    assert (out / "summary.json").exists() and (out / "summary.md").exists()
    assert len(list((out / "chains").glob("*.csv"))) == 7
    # S7 is ambiguous by design: two modes share the probability.
    probs = sorted(m["probability"] for m in by_id["S7"]["results"][0]["modes"])
    assert probs[-2] > 0.2


def test_grid_and_mcmc_agree_next_to_the_end_of_the_range():
    # Regression: a posterior squeezed against ω0 -> 1 (c/a = 0.28 needs ω0 ≈ 0.9997) once
    # showed an MCMC-grid difference of 0.17 because the grid's final zoom was paired with the
    # previous zoom's densities (found by a fresh-clone walkthrough).
    s = synthetic("ss", 0.9997, "second", a_err=0.05, c_err=0.05, phi_err=0.01)
    res = assess_family(s, "ss", AssessOptions(seed=0))
    assert res.diagnostics["grid_max_abs_diff"] < 0.02
    assert res.diagnostics["grid_agreement"] == "ok"
