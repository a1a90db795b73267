"""A CONSISTENT verdict names the other candidates that pass the threshold too.

References: the truth of the simulated sample (an H'-T member judged against both families),
and each mode's minimum χ² recomputed on a dense ω0 grid of the profile χ² (200001 nodes, no
refinement) with the χ²₁ survival from scipy.stats.
"""

import numpy as np
import pytest

from phasefit.inference import AssessOptions, FamilyModel, Observation, Sample, assess_sample
from phasefit.inference.assess import also_consistent, mode_chi2
from phasefit.minimal import load_table
from phasefit.report import format_sample
from phasefit.report.summary import overview_row

_OPTIONS = AssessOptions(seed=0, walkers=16, max_steps=200, calibration_sims=50)


def _sample(a, c, phi, a_err, c_err, phi_err, lattice="ss"):
    fams = ("ss", "ht") if lattice == "unknown" else (lattice,)
    return Sample(sample="t", line=2, lattice=lattice, families=fams, a=a, a_err=a_err, c=c,
                  c_err=c_err, ac_corr=0.0, phi_apolar=phi, phi_err=phi_err,
                  phi_given="phi_apolar")


def test_h_t_member_judged_against_both_families_is_named_beside_the_s_s_verdict():
    # The H'-T member omega0 = 0.7, apolar H' (c/a 0.6837, phi 0.4215) with a, c errors of
    # 0.05 nm and phi 0.02: S'-S'' fits it too (the weak-power case). Its CONSISTENT must
    # say that the true candidate, H'-T right/H', fits as well.
    table = load_table("ht")
    ratio, phi = float(table.spline("c_over_a")(0.7)), 1 - float(table.spline("phi")(0.7))
    res = assess_sample(_sample(10.0, 10 * ratio, phi, 0.05, 0.05, 0.02, "unknown"), _OPTIONS)
    ss, ht = res.results
    assert ss.verdict == ht.verdict == "consistent"
    named = {(c["family"], c["branch"], c["apolar_labyrinth"]): c for c in ss.also_consistent}
    truth = named[("ht", "right", "first")]
    assert truth["p_value"] == ht.p_value and truth["p_value_source"] == "calibrated"
    assert all(c["p_value"] >= _OPTIONS.threshold for c in ss.also_consistent)
    assert ss.as_dict()["also_consistent"] == ss.also_consistent
    text = format_sample(res, _OPTIONS.threshold).splitlines()
    verdict_line = next(line for line in text if line.startswith("  S'-S'' (P4/mmm): CONSISTENT"))
    assert "but so are H'-T right/H' (chi2 0.00, calibrated p = " in verdict_line
    n = len(ss.also_consistent)
    assert overview_row(res)[2] == f"consistent (not unique: {n} others fit)"


def test_mode_chi2_and_the_threshold_of_another_mode():
    # Example S7 (S'-S'' right/S'' and left/S' at 2 : 1): left/S' fits with its own
    # chi2_1 p ~0.33, so it is named at the threshold 0.05 and 0.3, not at 0.4.
    from scipy.stats import chi2

    s = _sample(9.9647, 6.4374, 0.5775, 0.03, 0.03, 0.02)
    res = assess_sample(s, _OPTIONS)
    r = res.results[0]
    model = FamilyModel("ss", Observation(s.a, s.a_err, s.c, s.c_err, 0.0, s.phi_apolar,
                                          s.phi_err))
    w = np.linspace(model.omega0_min, model.omega0_max, 200001)
    for (branch, lab), fit in r.mode_fits.items():
        k = 1 if lab == "second" else 0
        sel = w < model.omega0_peak if branch == "left" else w >= model.omega0_peak
        dense = float(np.min(np.sum(model.profile_chi2(w[sel], k), axis=0)))
        # The dense grid (spacing 5e-6 in omega0) overestimates the minimum by < 1e-5 here.
        assert fit["chi2"] == pytest.approx(dense, abs=1e-5)
        assert fit["chi2"] <= dense + 1e-12
        assert fit["p_value_chi2"] == pytest.approx(chi2.sf(fit["chi2"], 1), rel=1e-9)
    assert min(f["chi2"] for f in r.mode_fits.values()) == pytest.approx(r.best_fit["chi2"],
                                                                          abs=1e-9)
    left = r.mode_fits[("left", "first")]
    assert 0.3 < left["p_value_chi2"] < 0.4
    for threshold, named in ((0.05, True), (0.3, True), (0.4, False)):
        also_consistent(res.results, threshold)
        assert any(c["branch"] == "left" for c in r.also_consistent) is named
    also_consistent(res.results, 0.05)
    assert mode_chi2(model, "left", "first") == pytest.approx(left["chi2"], abs=1e-12)


def test_inconsistent_result_names_none():
    # c/a 1.3: above both families' maxima, both rejected.
    res = assess_sample(_sample(10.0, 13.0, 0.45, 0.001, 0.001, 0.02, "unknown"), _OPTIONS)
    assert all(r.verdict == "inconsistent" and r.also_consistent is None for r in res.results)
    assert all(r.as_dict()["also_consistent"] is None for r in res.results)
