"""Every number `assess` reports, against an independent reference stated in each test."""

import functools
import json

import numpy as np
import pytest
from scipy.special import logsumexp
from scipy.stats import norm

from phasefit import compute_member
from phasefit.cli.main import main
from phasefit.inference import evidence_in_words, p_value_text, ratio_text, value_with_error
from phasefit.inference.assess import (AssessOptions, SampleAssessment, _packing, assess_family,
                                       assess_sample)
from phasefit.inference.likelihood import FamilyModel, Observation
from phasefit.inference.samples_csv import Sample
from phasefit.mesh import load_distance_table
from phasefit.minimal import landmarks
from tests import reference_evidence


def _sample(family, a, c, phi, a_err=0.1, c_err=0.1, phi_err=0.02, lattice=None, **kw):
    fams = ("ss", "ht") if lattice == "unknown" else (family,)
    return Sample(sample="t", line=2, lattice=lattice or family, families=fams, a=a,
                  a_err=a_err, c=c, c_err=c_err, ac_corr=0.0, phi_apolar=phi, phi_err=phi_err,
                  phi_given="phi_apolar", **kw)


# -- packing by hand ------------------------------------------------------------------------
@pytest.mark.parametrize("family, omega0, k", [("ss", 0.3, 1), ("ht", 0.7, 0)])
def test_packing_by_hand_at_fixed_omega0_and_a(family, omega0, k):
    # Reference: the exact member (compute_member, boundary quadrature, not the spline tables
    # the code evaluates) and the definitions written out here: V = a^2 c (tetragonal) or
    # (sqrt 3 / 2) a^2 c (hexagonal), S = sigma V^(2/3), t = phi_apolar V / S, area per
    # molecule = v / t. Tolerance 1e-9: the tables' interpolation error (~1e-13) times the
    # condition of these products.
    a = 10.0
    m = compute_member(family, omega0)
    c = a * m.c_over_a
    volume = a * a * c * (1.0 if family == "ss" else np.sqrt(3) / 2)
    area = m.sigma * volume ** (2 / 3)
    phi_ap = m.phi if k == 1 else 1 - m.phi
    t = phi_ap * volume / area
    v_chain = 0.35
    reach = a * load_distance_table(family)("max_second" if k == 1 else "max_first", omega0)
    assert t < reach                     # so that the three chain lengths below are ordered
    model = FamilyModel(family, Observation(a, 0.1, c, 0.1, 0, phi_ap, 0.02))
    n = 5
    w, aa, kk = np.full(n, omega0), np.full(n, a), np.full(n, k)
    expected_verdicts = {1.1 * reach: "yes", 0.5 * (t + reach): "only on average", 0.9 * t: "no"}
    for l_max, verdict in expected_verdicts.items():
        s = _sample(family, a, c, phi_ap, chain_volume=v_chain, chain_length=l_max,
                    chain_source="test")
        pk = _packing(family, w, aa, kk, model, s)
        for key, value in (("cell_volume", volume), ("interface_area_per_cell", area),
                           ("apolar_thickness", t), ("apolar_volume", phi_ap * volume),
                           ("area_per_molecule", v_chain / t),
                           ("thickness_over_chain_length", t / l_max),
                           ("max_distance_apolar", reach), ("c", c)):
            assert pk[key]["median"] == pytest.approx(value, rel=1e-9), key
            assert pk[key]["q16"] == pytest.approx(value, rel=1e-9), key
        statement = pk["chains_fill_apolar_labyrinth"]
        assert statement["verdict"] == verdict, l_max
        assert statement["max_distance_over_l_max"] == pytest.approx(reach / l_max, rel=1e-9)


# -- Bayes factor against an independent 2-D quadrature ---------------------------------------
@functools.lru_cache(maxsize=None)
def _exact_members(family):
    x, _ = np.polynomial.legendre.leggauss(16)
    edges = np.linspace(1e-4, 0.9999, 201)
    half = 0.5 * np.diff(edges)[:, None]
    members = [compute_member(family, v) for v in (edges[:-1, None] + half * (x + 1)).ravel()]
    return np.array([m.c_over_a for m in members]), np.array([m.phi for m in members])


def _log_evidence_2d(family, s, prior):
    """log Z by tensor Gauss-Legendre quadrature over (ω0, a), written independently of
    likelihood.py: exact members (compute_member) at the ω0 nodes, the bivariate normal of
    (a, c) and the normal of φ written out, the prior densities written out, k summed with
    weight 1/2. ω0: 200 panels of 16 nodes over [1e-4, 0.9999] (panel 0.005, against a
    posterior width >= 0.02 at these errors); a: 40 panels of 16 nodes over a_obs ± 40 a_err
    (the likelihood is below e^-400 of its peak outside, where the prior is still flat)."""
    x, wx = np.polynomial.legendre.leggauss(16)

    def nodes(lo, hi, panels):
        edges = np.linspace(lo, hi, panels + 1)
        half = 0.5 * np.diff(edges)[:, None]
        return ((edges[:-1, None] + half * (x + 1)).ravel(), (half * wx).ravel())

    lo, hi = 1e-4, 0.9999
    w, ww = nodes(lo, hi, 200)
    a, wa = nodes(s.a - 40 * s.a_err, s.a + 40 * s.a_err, 40)
    ratio, phi2 = _exact_members(family)
    if prior == "uniform":
        log_p_w = np.full(len(w), -np.log(hi - lo))
    else:
        log_p_w = -np.log(w * (1 - w)) - np.log(np.log(hi / (1 - hi)) - np.log(lo / (1 - lo)))
    log_p_a = -np.log(1.5 * s.a)
    lat = (norm.logpdf(s.a, a[None, :], s.a_err)
           + norm.logpdf(s.c, a[None, :] * ratio[:, None], s.c_err))
    log_lat = logsumexp(lat, b=wa[None, :], axis=1)                          # (N,)
    total = []
    for phi in (1 - phi2, phi2):
        f = log_p_w + log_p_a + np.log(0.5) + log_lat + norm.logpdf(s.phi_apolar, phi, s.phi_err)
        total.append(logsumexp(f, b=ww))
    return float(np.logaddexp(*total))


@pytest.mark.parametrize("prior", ["uniform", "logit"])
def test_bayes_factor_matches_independent_quadrature(prior):
    # A sample both families fit (c/a 0.78, below both maxima): the Bayes factor is of order 1
    # and depends on the shape of each posterior, not only on a misfit. Requirement: the
    # log Bayes factor within 0.01 (1 %) of the independent evidence; the grid
    # (20001 nodes, trapezoid) and the quadrature each reach ~1e-6 here.
    s = _sample("ss", 10.9, 8.55, 0.47, lattice="unknown")
    res = assess_sample(s, AssessOptions(seed=0, omega0_prior=prior, calibration_sims=50))
    ln_b = res.bayes_factor_log10 * np.log(10)
    ref = _log_evidence_2d("ss", s, prior) - _log_evidence_2d("ht", s, prior)
    assert abs(ln_b - ref) < 0.01
    # The other prior's Bayes factor, reported beside it, is checked by the same route.
    other = "logit" if prior == "uniform" else "uniform"
    ref_other = _log_evidence_2d("ss", s, other) - _log_evidence_2d("ht", s, other)
    got_other = res.bayes_factor_other_prior["log10_bayes_factor_ss_ht"] * np.log(10)
    assert abs(got_other - ref_other) < 0.01


# -- the Bayes factor over a set of ω0 priors --------------------------------------------------
def test_bayes_factor_prior_range_matches_quadrature_per_prior():
    # Example S4 (both families fit, S'-S'' across its c/a maximum). Reference: per family and
    # prior, quad over ω0 of the likelihood (a integrated out by a change of variables) times
    # the prior density written out (tests/reference_evidence.py), not the grid reweighting
    # the code uses. Tolerance 1e-6 in log10 B: the two agree to ~1e-8 (the c/a prior's kink
    # at the maximum, on the grid's trapezoid), the uniform and logit ones to ~1e-12.
    s = _sample("ss", 10.9709, 8.6040, 0.4758, a_err=0.03, c_err=0.03, phi_err=0.01,
                lattice="unknown")
    res = assess_sample(s, AssessOptions(seed=0, walkers=16, max_steps=1000,
                                         calibration_sims=50))
    obs = Observation(s.a, s.a_err, s.c, s.c_err, 0.0, s.phi_apolar, s.phi_err)
    spread = res.as_dict()["bayes_factor_prior_range"]
    assert set(spread["priors"]) == {"uniform", "logit", "phi_apolar", "c_over_a"}
    for prior, lg in spread["log10_priors"].items():
        ref = (reference_evidence.log_evidence("ss", obs, prior)
               - reference_evidence.log_evidence("ht", obs, prior)) / np.log(10)
        assert lg == pytest.approx(ref, abs=1e-6), prior
        assert spread["priors"][prior] == pytest.approx(10.0 ** ref, rel=1e-5), prior
    # The chosen prior's entry is the reported Bayes factor; the logit one the other-prior line.
    assert spread["log10_priors"]["uniform"] == pytest.approx(res.bayes_factor_log10, abs=1e-9)
    assert spread["log10_priors"]["logit"] == pytest.approx(
        res.bayes_factor_other_prior["log10_bayes_factor_ss_ht"], abs=1e-7)
    assert spread["min"] == min(spread["priors"].values())
    assert spread["max"] == max(spread["priors"].values())
    # The review's figure: uniform in φ_apolar gives 2.93 against 4.46; uniform in c/a, whose
    # density vanishes at the c/a maximum where S'-S'' sits, reverses the favoured family.
    assert round(spread["priors"]["phi_apolar"], 2) == 2.93
    assert spread["weakest_prior"] == "c_over_a" and spread["priors"]["c_over_a"] < 1
    assert spread["evidence_at_weakest"] == "none: the c/a prior favours H'-T"
    assert ("over the priors uniform omega0, logit omega0, phi_apolar, c/a: no evidence at "
            "the weakest: the c/a prior reverses it") in spread["statement"]


def test_prior_range_words_are_those_of_the_weakest_prior():
    # Evidences chosen by hand (log Z in nats): S'-S'' favoured 4.5 : 1 under the uniform
    # prior ("positive"), 2.9 : 1 at the weakest (φ_apolar: "not worth more than a bare
    # mention"); the text and the overview say so.
    z = {"uniform": np.log(4.5), "logit": np.log(4.6), "phi_apolar": np.log(2.9),
         "c_over_a": np.log(3.5)}
    res = SampleAssessment(sample=_sample("ss", 10, 7, 0.5, lattice="unknown"), results=[],
                           log_evidence={"ss": z["uniform"], "ht": 0.0},
                           log_evidence_priors={"ss": z, "ht": dict.fromkeys(z, 0.0)})
    spread = res.bayes_factor_prior_range
    assert spread["min"] == pytest.approx(2.9) and spread["max"] == pytest.approx(4.6)
    assert spread["weakest_prior"] == "phi_apolar"
    assert spread["evidence_at_weakest"] == "not worth more than a bare mention for S'-S''"
    assert spread["statement"] == (
        "Bayes factor 4.5 : 1 for S'-S'' (uniform omega0); 2.9-4.6 : 1 for S'-S'' over the "
        "priors uniform omega0, logit omega0, phi_apolar, c/a: not worth more than a bare "
        "mention at the weakest (phi_apolar)")
    assert spread["short"] == "not worth more than a bare mention under the phi_apolar prior"


# -- options round-trip ------------------------------------------------------------------------
def test_omega0_prior_option_round_trip(tmp_path, capsys):
    # The CLI's --omega0-prior reaches the model: the logit run's mode probabilities are the
    # uniform run's "other prior" probabilities and vice versa (two runs, one reference each).
    # The "other prior" numbers reweight the run's own grid, the reference is a fresh grid on
    # other nodes: each is within ~2e-6 of a 160,001-node grid here (the modes' split at the
    # c/a maximum falls between nodes), so they agree to 1e-5; the priors differ by > 1e-3.
    csv = tmp_path / "s.csv"
    csv.write_text("sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err\n"
                   "P,hexagonal,10,0.1,7.9,0.1,0.48,0.02\n")
    runs = {}
    for prior in ("uniform", "logit"):
        code = main(["assess", str(csv), "--json", "--no-plots", "--out", str(tmp_path / prior),
                     "--omega0-prior", prior, "--calibration-sims", "100"])
        assert code == 0
        data = json.loads(capsys.readouterr().out)
        assert data["provenance"]["omega0_prior"] == prior
        runs[prior] = data["samples"][0]["results"][0]
        assert runs[prior]["omega0_prior"] == prior
    for a, b in (("uniform", "logit"), ("logit", "uniform")):
        assert runs[a]["prior_sensitivity"]["prior"] == b
        got = [m["probability"] for m in runs[a]["prior_sensitivity"]["modes"]]
        assert got == pytest.approx([m["probability"] for m in runs[b]["modes"]], abs=1e-5)
    # The sampler's density carries the same prior as the grid (an independent route): the
    # MCMC check agrees with the logit grid within its Monte Carlo tolerance.
    d = runs["logit"]["diagnostics"]
    assert d["grid_max_abs_diff"] <= d["grid_tolerance"]
    # And the priors do differ here (else the test could not fail).
    assert runs["uniform"]["prior_sensitivity"]["max_probability_shift"] > 1e-3


def test_model_error_options_round_trip_and_effect(tmp_path, capsys):
    # Precise data 0.03 off the S'-S'' curve in phi: rejected as an exact minimal surface,
    # accepted with a model error of 0.03 on phi. Reference for the chi2 with model error: a
    # model built by hand with phi_err = hypot(0.005, 0.03) and c_err = hypot(0.02, a 0.01).
    m = compute_member("ss", 0.3)
    a, c, phi = 10.0, 10.0 * m.c_over_a, 1 - m.phi + 0.03
    csv = tmp_path / "s.csv"
    csv.write_text("sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err\n"
                   f"M,tetragonal,{a},0.02,{c},0.02,{phi},0.005\n")
    results = {}
    for flags in ([], ["--model-error-c-over-a", "0.01", "--model-error-phi", "0.03"]):
        code = main(["assess", str(csv), "--json", "--no-plots", "--out",
                     str(tmp_path / str(len(flags))), "--calibration-sims", "200", *flags])
        assert code == 0
        data = json.loads(capsys.readouterr().out)
        results[len(flags)] = data["samples"][0]["results"][0]
        assert data["provenance"]["model_error_phi"] == (0.03 if flags else 0.0)
    exact, with_error = results[0], results[4]
    assert exact["verdict"] == "inconsistent" and with_error["verdict"] == "consistent"
    assert with_error["model_error"] == {"c_over_a": 0.01, "phi": 0.03}
    by_hand = FamilyModel("ss", Observation(a, 0.02, c, np.hypot(0.02, a * 0.01), 0.0, phi,
                                            np.hypot(0.005, 0.03))).best_fit()
    assert with_error["best_fit"]["chi2"] == pytest.approx(by_hand["chi2"], rel=1e-9)


def test_model_error_must_be_non_negative(tmp_path, capsys):
    csv = tmp_path / "s.csv"
    csv.write_text("sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err\nM,tetragonal,10,0.1,7,0.1,0.5,0.02\n")
    assert main(["assess", str(csv), "--model-error-phi", "-0.1"]) == 2
    assert "model error" in capsys.readouterr().err


# -- per-mode results do not depend on the seed ---------------------------------------------------
def test_per_mode_results_are_stable_across_seeds():
    # An example: a = 10.0 ± 0.1, c = 7.0 ± 0.1, phi = 0.45 ± 0.02, tetragonal; the
    # pooled omega0 q16 once jumped between 0.34 and 0.72 over seeds. Per mode, omega0 comes
    # from the exact grid (identical for every seed) and the packing from 4000 grid draws per
    # mode: its quantiles move by ~2 % of their 16-84 % spread between seeds (binomial error of
    # a quantile of 4000 draws); allowed 10 %.
    s = _sample("ss", 10.0, 7.0, 0.45)
    runs = [assess_family(s, "ss", AssessOptions(seed=seed, calibration_sims=50))
            for seed in (0, 1, 2)]
    modes = [[(m["branch"], m["apolar_labyrinth"]) for m in r.reported_modes] for r in runs]
    assert modes[0] == modes[1] == modes[2] and len(modes[0]) >= 2
    for i in range(len(modes[0])):
        ref = runs[0].reported_modes[i]
        reach = ref["packing"]["max_distance_apolar"]
        spread = reach["q84"] - reach["q16"]
        for r in runs[1:]:
            m = r.reported_modes[i]
            assert m["omega0"] == ref["omega0"]
            for q in ("q16", "median", "q84"):
                assert abs(m["packing"]["max_distance_apolar"][q]
                           - ref["packing"]["max_distance_apolar"][q]) < 0.1 * spread
    assert runs[0].pooled_summary.startswith("mixture")
    # The pooled omega0 (labelled a mixture) comes from the exact grid: no seed dependence.
    assert runs[1].omega0 == runs[0].omega0 == runs[2].omega0


def _mode_masses(model):
    """The mode masses integrated from the model's own log density by the trapezoid rule on
    an independent grid uniform in logit(omega0) (a is integrated in closed form by
    _log_marginal; the test of that integral is in test_assess.py), normalised."""
    u = np.linspace(np.log(1e-4 / (1 - 1e-4)), np.log(0.9999 / 0.0001), 400001)
    w = np.clip(1 / (1 + np.exp(-u)), 1e-4, 0.9999)        # rounding at the ends
    jac = w * (1 - w)
    mass = {}
    for k, lab in ((0, "first"), (1, "second")):
        f = np.exp(model._log_marginal(w, k)) * jac
        for branch, sel in (("left", w < model.omega0_peak), ("right", w >= model.omega0_peak)):
            g = f * sel
            mass[(branch, lab)] = float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(u)))
    total = sum(mass.values())
    return {mode: value / total for mode, value in mass.items()}


def test_mode_probabilities_are_the_grid_values():
    # Reference: _mode_masses. The two grids split the cell straddling the c/a maximum
    # differently: an error of about density x spacing, measured 1.2e-6; allowed 1e-5.
    s = _sample("ht", 10.0, 7.9, 0.48)
    res = assess_family(s, "ht", AssessOptions(seed=0, calibration_sims=50))
    mass = _mode_masses(FamilyModel("ht", Observation(10.0, 0.1, 7.9, 0.1, 0, 0.48, 0.02)))
    for m in res.modes:
        assert m["probability"] == pytest.approx(mass[(m["branch"], m["apolar_labyrinth"])],
                                                 abs=1e-5)


def test_one_bump_across_the_c_over_a_maximum_is_one_mode():
    # Example S4 under S'-S'': c/a = 0.7843 lies 0.6 standard errors above the maximum
    # 0.7826, and the S'' posterior is one bump running through it (its density at the
    # maximum is the lower side's highest). It is one mode, with P(right branch) from
    # _mode_masses, an interval that spans the maximum, and no odds between its halves.
    from phasefit.report import format_sample

    s = _sample("ss", 10.9709, 8.6040, 0.4758, a_err=0.03, c_err=0.03, phi_err=0.01)
    res = assess_sample(s, _QUICK)
    fam = res.results[0]
    (m,) = fam.reported_modes
    assert m["branch"] == "across" and m["apolar_labyrinth"] == "second"
    model = FamilyModel("ss", Observation(s.a, s.a_err, s.c, s.c_err, 0, s.phi_apolar, s.phi_err))
    mass = _mode_masses(model)
    halves = mass[("left", "second")], mass[("right", "second")]
    assert min(halves) > 0.1                              # two "modes" of the old report
    # The grids split the cell holding the maximum differently; here the density there is
    # 11 and the grid spacing 1.3e-5: a split error up to 1.4e-4 (measured 3e-5).
    assert m["p_right_branch"] == pytest.approx(halves[1] / sum(halves), abs=1.5e-4)
    assert m["probability"] == pytest.approx(sum(halves), abs=1e-5)
    peak = landmarks("ss").c_over_a_max.omega0
    assert m["omega0"]["q16"] < peak < m["omega0"]["q84"]
    assert fam.mode_odds is None and fam.pooled_summary == "single mode"
    assert [h["reported"] for h in fam.modes if h["part_of_mode_across_maximum"]] == [False] * 2
    d = fam.as_dict()
    assert d["modes_across_maximum"][0]["p_right_branch"] == m["p_right_branch"]
    # Its packing comes from draws of both halves, in their proportion (binomial 4 sigma).
    w = fam.grid.sample(("across", "second"), 4000, np.random.default_rng(0))
    share = halves[1] / sum(halves)
    assert abs(np.mean(w >= peak) - share) < 4 * np.sqrt(share * (1 - share) / 4000)
    text = format_sample(res)
    assert "one mode across the c/a maximum, apolar = S''" in text
    assert f"P(right branch) = {share:.2f}" in text
    assert "odds" not in text and "positive" not in text
    # Two separate bumps of one assignment (c/a 7 standard errors below the maximum, a wide
    # phi error) keep a deep valley at the maximum and stay two modes.
    grid = FamilyModel("ss", Observation(10, 0.1, 7, 0.1, 0, 0.5, 0.2)).grid_posterior()
    assert grid.valley_at_maximum("second") < 1e-6
    assert fam.grid.valley_at_maximum("second") == pytest.approx(1.0, abs=1e-3)


def test_evidence_words_follow_kass_raftery():
    # Kass & Raftery (1995), table of 2 ln B: boundaries at B = 3, 20, 150.
    assert evidence_in_words(2.9) == "not worth more than a bare mention"
    assert evidence_in_words(3.1) == "positive"
    assert evidence_in_words(19) == "positive"
    assert evidence_in_words(21) == "strong"
    assert evidence_in_words(151) == "very strong"


def test_large_ratios_are_written_as_powers_of_ten():
    # Reference: the arithmetic itself (10^2 = 100; 10^110058483.94 has no float, which once
    # printed it as 1e+300).
    assert ratio_text(2.0) == "100 : 1"
    assert ratio_text(0.5) == "3.16 : 1"
    assert ratio_text(110058483.9372) == "10^110058483.94 : 1"


#: Few steps and simulations: these tests read verdicts and texts, not sampled numbers.
_QUICK = AssessOptions(seed=0, walkers=16, max_steps=200, calibration_sims=20)


@functools.lru_cache(maxsize=None)
def _both_rejected():
    """c/a = 1.3 (the cell of the shipped profiles) with 0.001 nm errors: far above both
    families' c/a maxima (0.7826 and 0.8229, landmarks)."""
    s = _sample("ss", 10.0, 13.0, 0.45, a_err=0.001, c_err=0.001, lattice="unknown")
    return s, assess_sample(s, _QUICK)


def test_no_evidence_words_when_both_families_are_rejected():
    # Both families are rejected, and the log Bayes factor is a difference of two huge
    # misfits, not evidence for either.
    from phasefit.report import format_sample

    s, res = _both_rejected()
    assert [r.verdict for r in res.results] == ["inconsistent", "inconsistent"]
    assert landmarks("ht").c_over_a_max.value < 1.3
    d = res.as_dict()
    assert abs(d["log10_bayes_factor_ss_ht"]) > 300
    assert d["bayes_factor_evidence"] == "none: both families are rejected; no comparison"
    assert d["bayes_factor_withheld"] == "both families are rejected; no comparison"
    assert d["bayes_factor_odds"].startswith("10^")
    line = next(t for t in format_sample(res).splitlines() if "Bayes factor" in t)
    assert "both families are rejected; no comparison" in line
    for words in ("strong", "positive", "bare mention", "1e+300"):
        assert words not in line, words


def test_no_evidence_words_when_the_favoured_family_is_rejected():
    # Stand-in results (only family and verdict are read): the Bayes factor favours S'-S''
    # by 10^(10 / ln 10), but the data reject S'-S'' and not H'-T.
    from types import SimpleNamespace

    results = [SimpleNamespace(family="ss", verdict="inconsistent"),
               SimpleNamespace(family="ht", verdict="consistent")]
    st = SampleAssessment(sample=None, results=results,
                          log_evidence={"ss": 10.0, "ht": 0.0}).bayes_factor_statement
    assert st["evidence"] is None and st["favoured"] == "S'-S''"
    assert st["withheld"].startswith("the favoured family, S'-S'', is rejected")
    results[0].verdict = "consistent"
    st = SampleAssessment(sample=None, results=results,
                          log_evidence={"ss": 10.0, "ht": 0.0}).bayes_factor_statement
    assert st["withheld"] is None and st["evidence"] == evidence_in_words(np.exp(10.0))
    assert st["odds"] == ratio_text(10.0 / np.log(10))


def test_values_and_errors_print_with_the_digits_of_the_error():
    # Reference: c/a = 1.3 and its first-order error sqrt((0.001/13)^2 + (0.001/10)^2) * 1.3
    # = 1.64e-4, written out here; at 4 decimals it once printed "1.3000 +/- 0.0000".
    assert value_with_error(1.3, 1.64e-4) == "1.30000 +/- 0.00016"
    assert value_with_error(12.0149, 0.03) == "12.015 +/- 0.030"
    assert value_with_error(1234.0, 56.0) == "1234 +/- 56"
    s, res = _both_rejected()
    r_err = 1.3 * np.hypot(0.001 / 13.0, 0.001 / 10.0)
    for r in res.results:
        assert f"c/a = {value_with_error(1.3, r_err)} exceeds" in r.reason
        assert "+/- 0.0000 " not in r.reason


def test_p_value_prints_enough_digits_to_show_its_side_of_the_threshold():
    # Reference: p = (1 + 49) / (1000 + 1) = 0.04995..., below 0.05: three digits would
    # round it to 0.05 beside an INCONSISTENT verdict at 0.05.
    calib = {"n_exceeding": 49, "n_simulations": 1000, "p_value": 50 / 1001, "mc_error": 0.0069}
    assert p_value_text(calib, 0.05) == "p = 0.04995 +/- 0.007"
    assert p_value_text(calib, 0.01) == "p = 0.05 +/- 0.007"
    # Through the report: a threshold just above the run's calibrated p.
    import re

    from phasefit.report import format_sample

    res = assess_sample(_sample("ss", 10.0, 7.0, 0.45), _QUICK)
    p = res.results[0].p_value
    assert res.results[0].p_value_calibration["n_exceeding"] > 0
    line = format_sample(res, threshold=p * (1 + 1e-6)).splitlines()[1]
    printed = float(re.search(r"calibrated p = ([0-9.e-]+)", line).group(1))
    assert printed < p * (1 + 1e-6)


# What to measure next: tests/statistical/test_next_measurement.py (simulated repeats).


# -- pictures ------------------------------------------------------------------------------------
def test_plane_plot_zooms_on_the_measurement_and_labels_the_curves_near_it():
    # Reference: which curves pass within 4 sigma of example S7 is computed here from exact
    # members (compute_member along each branch), independently of the plot's spline curves.
    import matplotlib

    matplotlib.use("Agg")
    from phasefit.report import plot_plane
    from phasefit.report.summary import plot_files

    s = _sample("ss", 9.9647, 6.4374, 0.5775, a_err=0.03, c_err=0.03, phi_err=0.02)
    res = assess_sample(s, AssessOptions(seed=0, calibration_sims=50))
    r, r_err = Observation(s.a, s.a_err, s.c, s.c_err, 0, s.phi_apolar, s.phi_err).c_over_a
    fig = plot_plane(res)
    ax = fig.axes[0]
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x1 - x0 == pytest.approx(8 * s.phi_err) and y1 - y0 == pytest.approx(8 * r_err)
    labels = {t.get_text() for t in ax.texts if ", apolar " in t.get_text()}    # curves
    peak = landmarks("ss").c_over_a_max.omega0          # where the branches meet
    near = set()
    for w in np.linspace(1e-3, 0.999, 1500):
        m = compute_member("ss", w)
        for name, phi in (("S'", 1 - m.phi), ("S''", m.phi)):
            if abs(phi - s.phi_apolar) < 4 * s.phi_err and abs(m.c_over_a - r) < 4 * r_err:
                near.add(f"S'-S'' {'left' if w < peak else 'right'}, apolar {name}")
    assert labels == near and len(near) == 2
    not_applicable = assess_sample(Sample(**{**s.__dict__, "lattice": "cubic", "families": ()}))
    assert plot_files(not_applicable, "S7") == []

