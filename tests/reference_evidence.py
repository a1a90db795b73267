"""An independent route to the evidence of a sample under one family, for the tests.

Written without :mod:`phasefit.inference.likelihood`: the lattice constant a is integrated out
by a change of variables instead of the closed form the code uses, ω0 by adaptive quadrature
(``scipy.integrate.quad``) instead of the grid, and the ω0 priors are written out here.

a integrated out: with (a_obs, c_obs) = (a, a r) + e, e ~ N(0, Σ), and a flat prior on a, the
variables u = a_obs and z = c_obs − r a_obs have Jacobian 1, u given z is a density shifted by
a, so ∫ p(a_obs, c_obs | a) da = N(z; 0, v) with v = Σ_cc + r² Σ_aa − 2 r Σ_ac. The a prior's
constant density (1 / its range) is left out: it is the same for every family, so it drops out
of a Bayes factor, which is what these references are compared on.
"""

import numpy as np
from scipy import integrate
from scipy.stats import norm

from phasefit.minimal import landmarks, load_table

LO, HI = 1e-4, 0.9999


def prior_density(family, prior):
    """The ω0 prior density as a function, written out: uniform, uniform in logit(ω0), or
    |f'(ω0)| normalised by its integral (quad) for f = φ or c/a from the shipped splines."""
    if prior == "uniform":
        return lambda w: np.full(np.shape(w), 1.0 / (HI - LO))
    if prior == "logit":
        span = np.log(HI / (1 - HI)) - np.log(LO / (1 - LO))
        return lambda w: 1.0 / (w * (1 - w) * span)
    spline = load_table(family).spline({"phi_apolar": "phi", "c_over_a": "c_over_a"}[prior])
    peak = landmarks(family).c_over_a_max.omega0

    def slope(w):
        return np.abs(spline(w, 1))

    norm_, _ = integrate.quad(lambda w: float(slope(w)), LO, HI, points=[peak], limit=500, epsabs=0, epsrel=1e-12)
    return lambda w: slope(w) / norm_


def log_evidence(family, obs, prior="uniform"):
    """log ∫ p(ω0) ½ Σ_k L_k(ω0) dω0 (the a prior's constant left out; module notes).

    Parameters
    ----------
    family : str
    obs : phasefit.inference.likelihood.Observation
        Lengths in any one unit; the model errors, if any, already added.
    prior : {"uniform", "logit", "phi_apolar", "c_over_a"}
    """
    table = load_table(family)
    ratio, phi = table.spline("c_over_a"), table.spline("phi")
    density = prior_density(family, prior)
    cov = obs.ac_corr * obs.a_err * obs.c_err

    def likelihood(w):
        r = ratio(w)
        v = obs.c_err ** 2 + r * r * obs.a_err ** 2 - 2 * r * cov
        lattice = norm.pdf(obs.c - r * obs.a, 0.0, np.sqrt(v))
        p2 = phi(w)
        return 0.5 * lattice * (norm.pdf(obs.phi_apolar, p2, obs.phi_err)
                                + norm.pdf(obs.phi_apolar, 1 - p2, obs.phi_err))

    # The integrand is narrow; scale it by its largest value on a dense grid and give quad
    # the peaks and the c/a maximum (where the c/a prior has a kink) as break points.
    w = np.linspace(LO, HI, 20001)
    f = likelihood(w) * density(w)
    top = f.max()
    peaks = [w[i] for i in range(1, len(w) - 1) if f[i] >= f[i - 1] and f[i] >= f[i + 1]
             and f[i] > 1e-12 * top]
    points = sorted(set(peaks) | {landmarks(family).c_over_a_max.omega0})
    total, _ = integrate.quad(lambda x: float(likelihood(x) * density(x)) / top, LO, HI,
                              points=points, limit=2000, epsabs=0, epsrel=1e-10)
    return float(np.log(total) + np.log(top))
