"""A best fit on the end of the table says that members beyond it are not modelled.

Reference: the S'-S'' end member omega0 = 0.9999 (c/a 0.2566, phi 0.8032, exact member) and
data 0.005 below its c/a and 0.01 above its phi, where the curve would continue beyond the
table (c/a falls and phi rises towards omega0 = 1), so the best fit is the end itself; a
mid-range member (omega0 = 0.5) for contrast.
"""

from phasefit import compute_member
from phasefit.inference import AssessOptions, Sample, assess_sample

_OPTIONS = AssessOptions(seed=0, walkers=16, max_steps=200, calibration_sims=50)


def _sample(c_over_a, phi):
    return Sample(sample="t", line=2, lattice="ss", families=("ss",), a=10.0, a_err=0.03,
                  c=10.0 * c_over_a, c_err=0.03, ac_corr=0.0, phi_apolar=phi, phi_err=0.02,
                  phi_given="phi_apolar")


def test_best_fit_on_the_table_end_is_stated():
    end = compute_member("ss", 0.9999)
    r = assess_sample(_sample(end.c_over_a - 0.005, end.phi + 0.01), _OPTIONS).results[0]
    assert r.best_fit["omega0"] == 0.9999 and r.best_fit["k"] == 1
    assert "the best fit is the end member omega0 = 0.9999 of the table" in r.reason
    mid = compute_member("ss", 0.5)
    r = assess_sample(_sample(mid.c_over_a, mid.phi), _OPTIONS).results[0]
    assert "end member" not in r.reason
