"""What to measure next: the suggested error is checked by simulating repeat measurements
and judging each with the full exact grid posterior of the assessment
(:meth:`FamilyModel.grid_posterior`, one model per data set and family), independently of
the module's vectorised kernel.

Binomial tolerances: a reach probability estimated from n simulated repeats has standard
error sqrt(p (1 - p) / n); the module's estimate (200 repeats) and this one are compared
within 3 combined standard errors, and "reaches 90 %" is accepted down to 3 standard errors
below 0.9.
"""

import numpy as np
import pytest

from phasefit.inference import (MODES, AssessOptions, FamilyModel, Observation, Sample,
                                assess_sample)
from phasefit.inference.next_measurement import REACH_TARGET, TARGET_ODDS, reach_probability

_OPTIONS = AssessOptions(seed=0, walkers=16, max_steps=200, calibration_sims=50)
_N = 80


def _sample(a, c, phi, a_err, c_err, phi_err, lattice="ss"):
    fams = ("ss", "ht") if lattice == "unknown" else (lattice,)
    return Sample(sample="t", line=2, lattice=lattice, families=fams, a=a, a_err=a_err, c=c,
                  c_err=c_err, ac_corr=0.0, phi_apolar=phi, phi_err=phi_err,
                  phi_given="phi_apolar")


def _units(result):
    """The modes as the report counts them (a mode across the c/a maximum is one)."""
    across = {m["apolar_labyrinth"] for m in result.modes_across}
    return ([("across", lab) for lab in ("first", "second") if lab in across]
            + [m for m in MODES if m[1] not in across])


def _independent_reach(sample, res, lead, phi_scale=1.0, lattice_scale=1.0, n=_N, seed=11):
    """Fraction of n repeat measurements, drawn from the leading candidate's present grid
    posterior at the scaled errors, in which every family's grid posterior gives the leader
    odds >= 20 : 1 against every other mode of the consistent families."""
    rng = np.random.default_rng(seed)
    live = [r for r in res.results if r.verdict == "consistent"]
    result = next(r for r in live if r.family == lead["family"])
    mode = (lead["branch"], lead["apolar_labyrinth"])
    k = 1 if lead["apolar_labyrinth"] == "second" else 0
    model = FamilyModel(lead["family"], Observation(sample.a, sample.a_err, sample.c,
                                                    sample.c_err, 0.0, sample.phi_apolar,
                                                    sample.phi_err))
    a_err, c_err = sample.a_err * lattice_scale, sample.c_err * lattice_scale
    phi_err = sample.phi_err * phi_scale
    hits = 0
    for _ in range(n):
        w = float(result.grid.sample(mode, 1, rng)[0])
        mean, sd = model.conditional_a(w)
        a = mean + sd * rng.standard_normal()
        obs = Observation(a + a_err * rng.standard_normal(), a_err,
                          a * float(model.c_over_a(w)) + c_err * rng.standard_normal(), c_err,
                          0.0, float(model.phi_apolar(np.asarray(w), np.asarray(k)))
                          + phi_err * rng.standard_normal(), phi_err)
        masses = {}
        for r in live:
            grid = FamilyModel(r.family, obs).grid_posterior()
            for unit in _units(r):
                p = grid.mode_probability(unit)
                masses[(r.family, *unit)] = np.log(max(p, 1e-300)) + grid.log_evidence
        top = masses.pop((lead["family"], *mode))
        hits += all(top - m >= np.log(TARGET_ODDS) for m in masses.values())
    return hits / n


def _se(p, n):
    return np.sqrt(max(p * (1 - p), 0.09) / n)


def test_suggested_phi_error_reaches_the_odds_in_90_percent_of_repeats():
    # Example S7: S'-S'' right/S'' and left/S' at 2 : 1. The reference is the independent
    # simulation above. The earlier hint (noise-free data at the prediction, a median)
    # suggested phi_err 0.011 here, where only about half the repeats reach 20 : 1 (0.53 of 80).
    s = _sample(9.9647, 6.4374, 0.5775, 0.03, 0.03, 0.02)
    res = assess_sample(s, _OPTIONS)
    hint = res.next_measurement
    assert not hint["decided"] and hint["phi_err"] is not None
    lead = hint["candidates"][0]
    p_module = hint["reach_probability"]["phi_apolar"]
    assert p_module >= REACH_TARGET
    assert hint["reach_probability_mc_error"]["phi_apolar"] == pytest.approx(
        np.sqrt(p_module * (1 - p_module) / hint["n_simulations"]))
    p_here = _independent_reach(s, res, lead, phi_scale=hint["phi_err"] / s.phi_err)
    assert p_here >= REACH_TARGET - 3 * _se(REACH_TARGET, _N)
    assert abs(p_here - p_module) <= 3 * np.hypot(_se(p_here, _N), _se(p_module, 200))
    # At twice the suggested error the repeats fall well short of 90 %.
    assert _independent_reach(s, res, lead, phi_scale=2 * hint["phi_err"] / s.phi_err) \
        < REACH_TARGET - 3 * _se(REACH_TARGET, _N)
    assert "in >= 90% of repeat measurements" in hint["statement"]


def test_three_candidates_the_hint_decides_against_all_of_them():
    # Lattice unknown at c/a 0.7377, phi 0.483: the two leading candidates are S'-S''
    # right/S' and right/S''; H'-T right/H' holds about as much. Deciding between the two
    # S'-S'' modes alone ignores H'-T: the reference simulation counts every mode of both
    # families.
    s = _sample(10.0, 7.377, 0.4830, 0.05, 0.05, 0.03, lattice="unknown")
    res = assess_sample(s, _OPTIONS)
    hint = res.next_measurement
    first, second = hint["candidates"]
    assert first["family"] == second["family"] == "ss"
    assert any(r["family"] == "ht" for r in hint["rivals"])
    assert hint["phi_err"] is not None
    p_here = _independent_reach(s, res, first, phi_scale=hint["phi_err"] / s.phi_err, n=60)
    assert p_here >= REACH_TARGET - 3 * _se(REACH_TARGET, 60)


def test_only_a_combination_decides():
    # c/a 0.7815, phi 0.5286 (lattice unknown, a, c errors 0.03 nm, phi 0.01): S'-S''
    # across/S' leads, H'-T modes lie close in c/a and in phi_apolar. Reference: the
    # independent simulation reaches 90 % at the combined errors, and not with phi_apolar
    # alone even at 1/50 of its present error (the module put that at 0.555 +/- 0.035).
    s = _sample(10.0, 7.815, 0.5286, 0.03, 0.03, 0.01, lattice="unknown")
    res = assess_sample(s, _OPTIONS)
    hint = res.next_measurement
    assert hint["phi_err"] is None and hint["a_err"] is None
    both = hint["combined"]
    assert both is not None and hint["statement"].startswith(
        "not decidable by phi_apolar or by a and c alone")
    lead = hint["candidates"][0]
    scale = both["phi_err"] / s.phi_err
    assert both["a_err"] / s.a_err == pytest.approx(scale)
    n = 60
    assert _independent_reach(s, res, lead, phi_scale=scale, lattice_scale=scale, n=n) \
        >= REACH_TARGET - 3 * _se(REACH_TARGET, n)
    alone = _independent_reach(s, res, lead, phi_scale=0.02, n=n)
    assert alone < REACH_TARGET - 3 * _se(REACH_TARGET, n)
    module, _ = reach_probability(s, res.results, res.log_evidence, _OPTIONS, scale_phi=0.02)
    assert abs(alone - module) <= 3 * np.hypot(_se(alone, n), _se(module, 200))


def test_reach_probability_is_reproducible_under_the_seed():
    s = _sample(9.9647, 6.4374, 0.5775, 0.03, 0.03, 0.02)
    res = assess_sample(s, _OPTIONS)
    again = assess_sample(s, _OPTIONS)
    assert res.next_measurement == again.next_measurement
    p1 = reach_probability(s, res.results, None, _OPTIONS, scale_phi=0.4, seed=1)
    p2 = reach_probability(s, res.results, None, _OPTIONS, scale_phi=0.4, seed=1)
    assert p1 == p2 and 0 < p1[0] < 1 and p1[1] == pytest.approx(
        np.sqrt(p1[0] * (1 - p1[0]) / 200))
