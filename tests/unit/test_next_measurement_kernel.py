"""The vectorised mode masses of the next-measurement simulation against the assessment's own
exact grid posterior (:meth:`FamilyModel.grid_posterior`, one model per data set): the log
odds between any two modes, within and across families, agree to 1e-4 (the grid's
trapezoid rule on 20001 nodes is exact to ~1e-8; the kernel's on nodes every 1/2 standard
error to ~e^-78; the tolerance leaves room for the grid's spacing at the narrowest
posteriors)."""

import numpy as np

from phasefit.inference import MODES, FamilyModel, Observation
from phasefit.inference.next_measurement import _log_unit_masses


def test_kernel_log_odds_match_the_grid_posterior():
    rng = np.random.default_rng(3)
    n = 8
    # Data sets scattered about c/a 0.70, phi 0.42, where both families have members.
    a = 10.0 + 0.03 * rng.standard_normal(n)
    c = 7.0 + 0.03 * rng.standard_normal(n)
    phi = 0.42 + 0.01 * rng.standard_normal(n)
    errors = Observation(10.0, 0.03, 7.0, 0.03, 0.2, 0.42, 0.01)
    units = [("across", "second"), ("left", "first"), ("right", "first")]
    kernel = {}
    for family in ("ss", "ht"):
        model = FamilyModel(family, Observation(10.0, 0.03, 7.0, 0.03, 0.2, 0.42, 0.01),
                            model_error_c_over_a=0.002)
        out = _log_unit_masses(model, units + [("left", "second")], (a, c, phi), errors,
                               "uniform", model_error=(0.002, 0.0))
        kernel.update({(family, *u): v for u, v in out.items()})
    for i in range(n):
        ref = {}
        for family in ("ss", "ht"):
            obs = Observation(a[i], 0.03, c[i], 0.03, 0.2, phi[i], 0.01)
            grid = FamilyModel(family, obs, model_error_c_over_a=0.002).grid_posterior()
            for u in units + [("left", "second")]:
                ref[(family, *u)] = np.log(max(grid.mode_probability(u), 1e-300)) \
                    + grid.log_evidence
        top = max(ref, key=ref.get)
        for key in ref:
            if ref[key] - ref[top] > -30:       # modes the odds can see
                assert abs((kernel[key][i] - kernel[top][i]) - (ref[key] - ref[top])) < 1e-4
            else:
                assert kernel[key][i] - kernel[top][i] < -25
    assert set(MODES) >= {u for u in units if u[0] != "across"}
