"""The statistical model of a measured sample under one surface family.

Model
-----
Parameters: the family parameter ω0, the true lattice constant a, and the labyrinth
assignment k (k = 1: the apolar region is the second-listed labyrinth, S'' resp. T, so
φ_apolar = φ(ω0); k = 0: it is the first-listed one, φ_apolar = 1 − φ(ω0)).

Priors: ω0 uniform over the shipped table's range [1e-4, 0.9999] (``omega0_prior="uniform"``,
the default) or uniform in logit(ω0) over the same range (``"logit"``, density
1 / (ω0 (1 − ω0) Δu) with Δu = logit(0.9999) − logit(1e-4)); k = 0, 1 with probability ½ each;
a uniform on the fixed range :data:`A_PRIOR_RANGE_NM` (1e-3 to 1e6 nm, every length phasefit
accepts). The a prior is one density, the same whichever family's cell it is evaluated on, so
it cancels exactly in Bayes factors, also when each family is judged on its own cell indexed
from the peaks (a range centred on each family's measured a would add ln(a_2 / a_1) to the
log Bayes factor; a log-uniform prior, 1/a, would do the same).

For the Bayes factor's prior range (:data:`BAYES_FACTOR_PRIORS`) two more ω0 priors are
defined, each the density over ω0 that makes a predicted quantity uniform: ``"phi_apolar"``,
|dφ/dω0| / TV(φ), and ``"c_over_a"``, |d(c/a)/dω0| / TV(c/a), with TV the total variation of
the tabulated function over the ω0 range (φ is monotone; c/a rises to its maximum and falls,
so its prior makes c/a uniform on each branch, each branch weighted by its span of c/a). As
|d(1 − φ)/dω0| = |dφ/dω0|, the φ_apolar prior is the same density for both assignments k: φ_apolar
is uniform over each assignment's range, the two mixed with weight ½ as k is.

Predictions: c = a · (c/a)(ω0), φ_apolar as above (spline-interpolated tables).

Likelihood: (a_obs, c_obs) bivariate normal about (a, c) with the given errors and
correlation; φ_obs normal about φ_apolar with its error. Independent of each other.

Model error (optional, default 0): a real interface has a finite thickness and a non-zero
mean curvature, so the phase's c/a and φ_apolar deviate from the exact minimal surface's by a
systematic amount. Absolute errors ``model_error_c_over_a`` on c/a and ``model_error_phi`` on
φ_apolar are added in quadrature: φ_err² + E_φ², and c_err² + (a_obs E_c/a)² (the c/a term
enters through c = a·c/a; taking a = a_obs in the added variance keeps a Gaussian in a, and
to first order it adds E_c/a² to the variance of the measured c/a, with the (a, c)
covariance unchanged). :attr:`FamilyModel.obs` is that inflated observation,
:attr:`FamilyModel.measured` the one given.

Because c is linear in a, the likelihood is Gaussian in a and a can be integrated out in
closed form (with the truncation of its prior): that gives the exact posterior of (ω0, k) on a
fine grid (:meth:`FamilyModel.grid_posterior`), the evidence for Bayes factors, and the
profile χ² for the goodness of fit. The sampler works on the same density with a kept
(:meth:`FamilyModel.log_probability`), so the two are independent routes to the posterior.

Sampling coordinates: ``theta = (x, a)`` with ``x = +ω0`` for k = 1 and ``x = −ω0`` for
k = 0, so the discrete assignment becomes the sign of a continuous coordinate.
"""

from dataclasses import dataclass

import numpy as np
from scipy.special import chdtrc, logsumexp, ndtr

from ..minimal import landmarks, load_table

__all__ = ["Observation", "FamilyModel", "GridPosterior", "ModeProposal", "MODES",
           "OMEGA0_PRIORS", "BAYES_FACTOR_PRIORS", "A_PRIOR_RANGE_NM", "with_model_error",
           "evidence_in_words"]

_LOG_2PI = np.log(2.0 * np.pi)

#: The ω0 priors on offer (the first is the default).
OMEGA0_PRIORS = ("uniform", "logit")
#: The ω0 priors over which the Bayes factor's range is stated (module notes): uniform in ω0,
#: in logit(ω0), in φ_apolar and in c/a.
BAYES_FACTOR_PRIORS = ("uniform", "logit", "phi_apolar", "c_over_a")
#: Range (nm) of the uniform prior on the lattice constant a: fixed, shared by every family,
#: and as wide as the lengths phasefit accepts (``assess.LIMITS["length_nm"]``), so that no
#: accepted cell lies outside it.
A_PRIOR_RANGE_NM = (1e-3, 1e6)

#: The four posterior modes: (branch, apolar labyrinth).
MODES = (("left", "first"), ("left", "second"), ("right", "first"), ("right", "second"))


@dataclass(frozen=True)
class Observation:
    """A measurement: lattice constants (any one length unit) and apolar volume fraction."""

    a: float
    a_err: float
    c: float
    c_err: float
    ac_corr: float
    phi_apolar: float
    phi_err: float

    @property
    def covariance(self):
        """2x2 covariance of the (a, c) errors."""
        cov = self.ac_corr * self.a_err * self.c_err
        return np.array([[self.a_err ** 2, cov], [cov, self.c_err ** 2]])

    @property
    def c_over_a(self):
        """Measured ratio and its 1-sigma error (first-order propagation)."""
        r = self.c / self.a
        rel2 = ((self.c_err / self.c) ** 2 + (self.a_err / self.a) ** 2
                - 2 * self.ac_corr * self.a_err * self.c_err / (self.a * self.c))
        return r, r * np.sqrt(max(rel2, 0.0))


def with_model_error(observation, c_over_a=0.0, phi=0.0):
    """The observation with absolute model errors on c/a and φ added in quadrature.

    Parameters
    ----------
    observation : Observation
    c_over_a : float
        Model error of c/a (dimensionless, >= 0).
    phi : float
        Model error of φ_apolar (dimensionless, >= 0).

    Returns
    -------
    Observation
        ``c_err`` and ``phi_err`` inflated; ``ac_corr`` rescaled so that the (a, c)
        covariance is unchanged.
    """
    if c_over_a < 0 or phi < 0 or not (np.isfinite(c_over_a) and np.isfinite(phi)):
        raise ValueError(f"model errors must be finite and >= 0, got {c_over_a}, {phi}")
    if c_over_a == 0 and phi == 0:
        return observation
    c_err = float(np.hypot(observation.c_err, observation.a * c_over_a))
    return Observation(a=observation.a, a_err=observation.a_err, c=observation.c, c_err=c_err,
                       ac_corr=observation.ac_corr * observation.c_err / c_err,
                       phi_apolar=observation.phi_apolar,
                       phi_err=float(np.hypot(observation.phi_err, phi)))


def evidence_in_words(odds):
    """Kass & Raftery (1995) scale for odds >= 1 (a Bayes factor or a ratio of mode
    probabilities): < 3 not worth more than a bare mention, 3-20 positive, 20-150 strong,
    > 150 very strong."""
    if not np.isfinite(odds) or odds >= 150:
        return "very strong"
    if odds >= 20:
        return "strong"
    if odds >= 3:
        return "positive"
    return "not worth more than a bare mention"


@dataclass(frozen=True)
class GridPosterior:
    """Exact posterior of (ω0, k) on a grid, a integrated out.

    Attributes
    ----------
    omega0 : (N,) ndarray
        Grid (uniform).
    density : (2, N) ndarray
        Posterior density in ω0 for k = 0 (row 0) and k = 1 (row 1); integrates to 1 overall.
    log_evidence : float
        log of the marginal likelihood (densities in the length unit of the observation).
    omega0_peak : float
        ω0 of the c/a maximum (separates the left and right branches).
    prior : str
        The ω0 prior (one of :data:`OMEGA0_PRIORS`).
    """

    omega0: np.ndarray
    density: np.ndarray
    log_evidence: float
    omega0_peak: float
    prior: str = "uniform"

    def mode_probabilities(self):
        """Probability of each of :data:`MODES`."""
        w = self.omega0
        out = {}
        for branch, lab in MODES:
            k = 1 if lab == "second" else 0
            sel = w < self.omega0_peak if branch == "left" else w >= self.omega0_peak
            out[(branch, lab)] = float(_trapezoid(self.density[k] * sel, w))
        return out

    def omega0_cdf(self, points):
        """Cumulative distribution of ω0 (both assignments) at ``points``."""
        dens = self.density.sum(axis=0)
        w = self.omega0
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(w))])
        return np.interp(points, w, cdf / cdf[-1])

    def mode_quantiles(self, mode, levels=(0.16, 0.5, 0.84)):
        """Quantiles of ω0 within one mode (its conditional distribution); None if empty."""
        w, cdf = self._mode_cdf(mode)
        if cdf[-1] <= 0:
            return None
        # Interpolate on the strictly increasing part only (flat stretches have no density).
        keep = np.concatenate([[True], np.diff(cdf) > 0])
        return np.interp(np.asarray(levels) * cdf[-1], cdf[keep], w[keep])

    def sample(self, mode, size, rng):
        """Draw ω0 from the grid posterior restricted to one mode."""
        w, cdf = self._mode_cdf(mode)
        return np.interp(rng.uniform(0, cdf[-1], size), cdf, w)

    def mode_probability(self, mode):
        """Probability of one mode: a (branch, labyrinth) of :data:`MODES`, or
        ``("across", labyrinth)``, both branches of one assignment together."""
        return float(self._mode_cdf(mode)[1][-1])

    def valley_at_maximum(self, labyrinth):
        """The density of one assignment at the c/a maximum over the lower of its two
        branches' highest densities: 1 for one bump running through the maximum, near 0 for
        two separate modes on either side; 0 when a branch holds no density."""
        k = 1 if labyrinth == "second" else 0
        w, f = self.omega0, self.density[k]
        left, right = f[w < self.omega0_peak], f[w >= self.omega0_peak]
        lower = min(left.max(initial=0.0), right.max(initial=0.0))
        return float(np.interp(self.omega0_peak, w, f) / lower) if lower > 0 else 0.0

    def _mode_cdf(self, mode):
        """ω0 grid and the unnormalised trapezoid CDF of the density restricted to ``mode``
        (branch ``"across"``: both branches)."""
        branch, lab = mode
        k = 1 if lab == "second" else 0
        w = self.omega0
        sel = (np.ones(len(w), bool) if branch == "across" else
               w < self.omega0_peak if branch == "left" else w >= self.omega0_peak)
        dens = self.density[k] * sel
        return w, np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(w))])


def _trapezoid(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


_SEARCH_GRIDS = {}
_TOTAL_VARIATIONS = {}


def _total_variation(family, spline, lo, hi):
    """Total variation of a tabulated function over [lo, hi]: the sum of |Δf| over 200001
    nodes (exact for a piecewise monotone f up to ~f'' h² at its extrema, ~1e-10 here), per
    family and column, evaluated once."""
    key = (family, spline.name)
    if key not in _TOTAL_VARIATIONS:
        _TOTAL_VARIATIONS[key] = float(np.abs(np.diff(spline(np.linspace(lo, hi, 200001)))).sum())
    return _TOTAL_VARIATIONS[key]


def _search_grid(family, lo, hi, ratio, phi):
    """The best-fit search grid (20001 ω0 nodes) with c/a and φ there, per family (the
    nodes do not depend on the data, so they are evaluated once)."""
    if family not in _SEARCH_GRIDS:
        w = np.linspace(lo, hi, 20001)
        _SEARCH_GRIDS[family] = (w, ratio(w), phi(w))
    return _SEARCH_GRIDS[family]


class FamilyModel:
    """Posterior of one observation under one family.

    Parameters
    ----------
    family : str
        Family key.
    observation : Observation
        The measurement.
    omega0_prior : {"uniform", "logit"}
        Prior of ω0 over the table range (see the module notes).
    model_error_c_over_a, model_error_phi : float
        Absolute model errors added in quadrature (dimensionless; default 0).
    a_prior_range : (float, float)
        Range of the uniform prior on a, in the observation's length unit (default
        :data:`A_PRIOR_RANGE_NM`, for an observation in nm). It must not depend on the
        observation when evidences of different cells are compared.
    """

    def __init__(self, family, observation, omega0_prior="uniform", model_error_c_over_a=0.0,
                 model_error_phi=0.0, a_prior_range=A_PRIOR_RANGE_NM):
        if omega0_prior not in OMEGA0_PRIORS:
            raise ValueError(f"omega0_prior must be one of {OMEGA0_PRIORS}, got {omega0_prior!r}")
        table = load_table(family)
        self.family = table.family
        self.omega0_prior = omega0_prior
        self.model_error = {"c_over_a": float(model_error_c_over_a),
                            "phi": float(model_error_phi)}
        self.measured = observation
        observation = with_model_error(observation, model_error_c_over_a, model_error_phi)
        self.obs = observation
        self.c_over_a = table.spline("c_over_a")
        self.phi_second = table.spline("phi")
        self.sigma = table.spline("sigma")
        self._ratio_and_phi = table.columns_spline("c_over_a", "phi")
        self.omega0_min = float(table.omega0[0])
        self.omega0_max = float(table.omega0[-1])
        self.omega0_peak = landmarks(self.family).c_over_a_max.omega0
        self.c_over_a_max = landmarks(self.family).c_over_a_max.value
        self.a_min, self.a_max = (float(x) for x in a_prior_range)
        if not 0 <= self.a_min < self.a_max:
            raise ValueError(f"a_prior_range must be 0 <= min < max, got {a_prior_range}")
        cov = observation.covariance
        self._icov = np.linalg.inv(cov)
        self._log_norm = -_LOG_2PI - 0.5 * np.log(np.linalg.det(cov)) \
            - 0.5 * _LOG_2PI - np.log(observation.phi_err)
        # Prior of k (½) and a (its density inside the range, :meth:`log_prior_a`); the ω0
        # part is :meth:`log_prior_omega0`.
        self._log_prior = -np.log(2.0) + float(self.log_prior_a(self.a_min))

    def log_prior_a(self, a):
        """Log prior density of a (per length unit of the observation): uniform on
        ``[a_min, a_max]``, -inf outside; the same function for every family and cell."""
        a = np.asarray(a, dtype=float)
        inside = (a >= self.a_min) & (a <= self.a_max)
        return np.where(inside, -np.log(self.a_max - self.a_min), -np.inf)

    def log_prior_omega0(self, omega0, prior=None):
        """Log prior density of ω0 (inside the table range), for ``prior`` (default: the
        model's), one of :data:`BAYES_FACTOR_PRIORS`; the same for both assignments k.

        ``"phi_apolar"`` and ``"c_over_a"`` are |df/dω0| / TV(f) for f = φ resp. c/a
        (module notes); the c/a prior is 0 (log: -inf) at the c/a maximum.
        """
        prior = self.omega0_prior if prior is None else prior
        lo, hi = self.omega0_min, self.omega0_max
        if prior == "uniform":
            return np.full(np.shape(omega0), -np.log(hi - lo))
        if prior == "logit":
            span = np.log(hi / (1 - hi)) - np.log(lo / (1 - lo))
            return -np.log(omega0 * (1.0 - omega0)) - np.log(span)
        if prior in ("phi_apolar", "c_over_a"):
            spline = self.phi_second if prior == "phi_apolar" else self.c_over_a
            # Clipped: the sampler asks about points outside the range, which it masks.
            slope = np.abs(spline(np.clip(omega0, lo, hi), 1))
            with np.errstate(divide="ignore"):
                return np.log(slope) - np.log(_total_variation(self.family, spline, lo, hi))
        raise ValueError(f"prior must be one of {BAYES_FACTOR_PRIORS}, got {prior!r}")

    def log_evidence_under(self, grid, prior):
        """log evidence under another ω0 prior, by reweighting the grid posterior.

        Z' = Z ∫ Σ_k p(ω0, k | data) p'(ω0) / p(ω0) dω0, with the grid's trapezoid rule (the
        one that normalises it, so ``prior = grid.prior`` gives ``grid.log_evidence``
        exactly). The grid spans every ω0 where the posterior exceeds 1e-14 of its peak, and
        the densities of :data:`BAYES_FACTOR_PRIORS` differ by factors < 1e4 over the range,
        so the mass the reweighted posterior has outside the grid is negligible.

        Parameters
        ----------
        grid : GridPosterior
            From :meth:`grid_posterior` of this model.
        prior : str
            One of :data:`BAYES_FACTOR_PRIORS`.

        Returns
        -------
        float
            log of the marginal likelihood (densities in the length unit of the observation).
        """
        return self.grid_under(grid, prior).log_evidence

    def grid_under(self, grid, prior):
        """The grid posterior under another ω0 prior: ``grid`` reweighted by p'(ω0)/p(ω0) on
        its own nodes (see :meth:`log_evidence_under` for why no mass is lost outside it).

        Parameters
        ----------
        grid : GridPosterior
            From :meth:`grid_posterior` of this model.
        prior : str
            One of :data:`BAYES_FACTOR_PRIORS`.

        Returns
        -------
        GridPosterior
        """
        w = grid.omega0
        with np.errstate(divide="ignore"):
            log_ratio = self.log_prior_omega0(w, prior) - self.log_prior_omega0(w, grid.prior)
        weighted = grid.density * np.exp(log_ratio)
        mass = max(_trapezoid(weighted.sum(axis=0), w), 1e-300)
        return GridPosterior(omega0=w, density=weighted / mass,
                             log_evidence=float(grid.log_evidence + np.log(mass)),
                             omega0_peak=grid.omega0_peak, prior=prior)

    # -- predictions ----------------------------------------------------------------------
    def phi_apolar(self, omega0, k):
        """Predicted apolar fraction for assignment k (1: second labyrinth apolar)."""
        phi = self.phi_second.unchecked(omega0)
        return np.where(k == 1, phi, 1.0 - phi)

    # -- the density the sampler sees ------------------------------------------------------
    def log_probability(self, theta):
        """Log posterior (unnormalised) at ``theta = (x, a)``; vectorised over rows.

        Parameters
        ----------
        theta : (W, 2) or (2,) array_like
            ``x = ±ω0`` (sign: assignment) and a (length unit of the observation).

        Returns
        -------
        (W,) ndarray or float
            ``-inf`` outside the prior support.
        """
        theta = np.asarray(theta, dtype=float)
        single = theta.ndim == 1
        theta = np.atleast_2d(theta)
        x, a = theta[:, 0], theta[:, 1]
        omega0 = np.abs(x)
        inside = (omega0 >= self.omega0_min) & (omega0 <= self.omega0_max) \
            & (a >= self.a_min) & (a <= self.a_max)
        ratio, phi_second = self._ratio_and_phi(omega0)
        d_a = self.obs.a - a
        d_c = self.obs.c - a * ratio
        q = self._icov[0, 0] * d_a ** 2 + 2 * self._icov[0, 1] * d_a * d_c \
            + self._icov[1, 1] * d_c ** 2
        d_phi = (self.obs.phi_apolar - np.where(x > 0, phi_second, 1.0 - phi_second)) \
            / self.obs.phi_err
        with np.errstate(divide="ignore", invalid="ignore"):
            log_prior = self._log_prior + self.log_prior_omega0(omega0)
        out = np.where(inside, self._log_norm + log_prior - 0.5 * (q + d_phi ** 2), -np.inf)
        if np.any(inside & ~np.isfinite(out)):
            bad = theta[inside & ~np.isfinite(out)][0]
            raise FloatingPointError(f"log-probability is not finite at x, a = {bad}")
        return out[0] if single else out

    # -- a integrated out ------------------------------------------------------------------
    def _a_gaussian(self, ratio):
        """Mean, precision and profile χ² of a given c/a (closed form)."""
        y = np.array([self.obs.a, self.obs.c])
        ic = self._icov
        m0, m1 = 1.0, ratio
        prec = ic[0, 0] * m0 * m0 + 2 * ic[0, 1] * m0 * m1 + ic[1, 1] * m1 * m1
        b = (ic[0, 0] * y[0] + ic[0, 1] * y[1]) * m0 + (ic[0, 1] * y[0] + ic[1, 1] * y[1]) * m1
        mean = b / prec
        # χ² of the residual at the best a (not yᵀΣ⁻¹y − b²/prec, which cancels for tiny errors)
        r0, r1 = y[0] - mean * m0, y[1] - mean * m1
        chi2_min = ic[0, 0] * r0 * r0 + 2 * ic[0, 1] * r0 * r1 + ic[1, 1] * r1 * r1
        return mean, prec, chi2_min

    def conditional_a(self, omega0):
        """Mean and standard deviation of a given ω0 (before the prior's truncation)."""
        mean, prec, _ = self._a_gaussian(self.c_over_a(omega0))
        return mean, 1.0 / np.sqrt(prec)

    def profile_chi2(self, omega0, k):
        """χ² minimised over a, split into its lattice and volume-fraction parts."""
        _, _, chi2_lattice = self._a_gaussian(self.c_over_a(omega0))
        chi2_phi = ((self.obs.phi_apolar - self.phi_apolar(omega0, k)) / self.obs.phi_err) ** 2
        return chi2_lattice, chi2_phi

    def _log_marginal(self, omega0, k, prior=None, tabulated=None):
        """log of the posterior density of (ω0, k) with a integrated out (unnormalised);
        ``tabulated = (c/a, φ of the second labyrinth)`` at ``omega0`` skips the splines."""
        return self._log_marginal_both(omega0, prior, tabulated)[k]

    def _log_marginal_both(self, omega0, prior=None, tabulated=None):
        """:meth:`_log_marginal` for k = 0 and 1 at once, ``(2,) + omega0.shape`` (the a
        integral does not depend on k: it is done once)."""
        ratio, phi_second = tabulated if tabulated is not None else \
            self._ratio_and_phi(omega0)
        mean, prec, chi2_lattice = self._a_gaussian(ratio)
        sd = 1.0 / np.sqrt(prec)
        hi = (self.a_max - mean) / sd
        lo = (self.a_min - mean) / sd
        # Prior mass of the truncated Gaussian in a (~1 unless the fit wants a far from a_obs).
        log_mass = np.log(np.maximum(ndtr(hi) - ndtr(lo), 1e-300))
        common = (self._log_norm + self._log_prior + self.log_prior_omega0(omega0, prior)
                  + 0.5 * _LOG_2PI + np.log(sd) + log_mass - 0.5 * chi2_lattice)
        chi2_phi = [((self.obs.phi_apolar - phi) / self.obs.phi_err) ** 2
                    for phi in (1.0 - phi_second, phi_second)]
        return np.array([common - 0.5 * chi2_phi[0], common - 0.5 * chi2_phi[1]])

    def grid_posterior(self, points=20001, prior=None):
        """Exact posterior of (ω0, k) with a integrated out, on an adaptive uniform grid.

        A first grid over the whole table range locates the posterior mass; up to two further
        grids of the same size span only where the density exceeds 1e-14 of its peak.
        ``prior`` overrides the model's ω0 prior (for the prior-sensitivity statement).
        """
        prior = self.omega0_prior if prior is None else prior
        if points == 20001:          # the first pass: the fixed grid, splines evaluated once
            w, ratio, phi_second = _search_grid(self.family, self.omega0_min, self.omega0_max,
                                                self.c_over_a, self.phi_second)
            tab = (ratio, phi_second)
        else:
            w, tab = np.linspace(self.omega0_min, self.omega0_max, points), None
        logp = self._log_marginal_both(w, prior, tab)
        for _ in range(2):
            keep = np.nonzero((logp > logp.max() + np.log(1e-14)).any(axis=0))[0]
            lo, hi = w[max(keep[0] - 1, 0)], w[min(keep[-1] + 1, len(w) - 1)]
            if (hi - lo) > 0.5 * (w[-1] - w[0]):
                break
            w = np.linspace(lo, hi, points)
            logp = self._log_marginal_both(w, prior)
        trapezoid = np.full(len(w), w[1] - w[0])
        trapezoid[[0, -1]] *= 0.5
        log_z = logsumexp(logp + np.log(trapezoid))
        density = np.exp(logp - log_z)
        return GridPosterior(omega0=w, density=density, log_evidence=float(log_z),
                             omega0_peak=self.omega0_peak, prior=prior)

    def best_fit(self):
        """Minimum χ² over ω0, a and k, refined around the best grid point of each mode.

        Returns
        -------
        dict
            ``chi2``, ``chi2_lattice``, ``chi2_phi``, ``omega0``, ``k``, ``a`` (nm, the best
            a at that ω0), ``dof`` (= 1: three measured numbers, two fitted continuous
            parameters) and ``p_value`` (from χ²₁; see :mod:`.calibration` for the calibrated
            one).
        """
        from scipy.optimize import minimize_scalar

        w, ratio, phi_second = _search_grid(self.family, self.omega0_min, self.omega0_max,
                                            self.c_over_a, self.phi_second)
        _, _, chi2_lattice = self._a_gaussian(ratio)
        best = None
        for k in (0, 1):
            phi = phi_second if k == 1 else 1.0 - phi_second
            total = chi2_lattice + ((self.obs.phi_apolar - phi) / self.obs.phi_err) ** 2
            for sel in (w < self.omega0_peak, w >= self.omega0_peak):
                idx = np.nonzero(sel)[0]
                i = idx[np.argmin(total[idx])]
                lo, hi = w[max(i - 1, idx[0])], w[min(i + 1, idx[-1])]
                res = minimize_scalar(lambda v: sum(self.profile_chi2(v, k)), bounds=(lo, hi),
                                      method="bounded", options={"xatol": 1e-12})
                value = float(res.fun) if res.fun < total[i] else float(total[i])
                where = float(res.x) if res.fun < total[i] else float(w[i])
                if best is None or value < best[0]:
                    best = (value, where, k)
        chi2_lattice, chi2_phi = self.profile_chi2(best[1], best[2])
        a_best, _ = self.conditional_a(best[1])
        return {"chi2": best[0], "chi2_lattice": float(chi2_lattice), "chi2_phi": float(chi2_phi),
                "omega0": best[1], "k": best[2], "a": float(a_best), "dof": 1,
                "p_value": float(chdtrc(1, best[0]))}        # the chi2 survival, 1 dof


class ModeProposal:
    """Independence proposal for the sampler's mode-jump moves.

    An equal-weight mixture over the given modes; within a mode, ω0 follows the grid
    posterior's shape (piecewise-constant density between grid points) and a given ω0 a
    normal about its conditional mean with the conditional spread inflated by ``a_inflate``.
    Equal weights, not the grid's mode probabilities: the mode shares of the chain then come
    from the Metropolis-Hastings acceptance, i.e. from :meth:`FamilyModel.log_probability`.

    Parameters
    ----------
    model : FamilyModel
    grid : GridPosterior
    modes : sequence of (branch, labyrinth)
        The modes to cover (those holding non-negligible grid mass).
    a_inflate : float
        Factor on the conditional standard deviation of a.
    """

    def __init__(self, model, grid, modes, a_inflate=1.5):
        self.model = model
        self.grid = grid
        self.modes = list(modes)
        self.a_inflate = a_inflate
        w, peak = grid.omega0, grid.omega0_peak
        # The conditional of a, once on the grid: constant over each grid interval, in
        # sample() and logpdf() alike, so the proposal stays exactly what it says (and the
        # sampler's many small calls need no spline).
        mean, sd = model.conditional_a(w)
        self._w, self._cdf, self._log_density, self._a_mean, self._a_sd = [], [], [], [], []
        for branch, lab in self.modes:
            k = 1 if lab == "second" else 0
            at_peak = np.interp(peak, w, grid.density[k])
            # Each mode's own grid, cut exactly at the c/a maximum, so that no interval
            # carries density for both branches.
            if branch == "left":
                wm = np.append(w[w < peak], peak)
                dens = np.append(grid.density[k][w < peak], at_peak)
            else:
                wm = np.insert(w[w > peak], 0, peak)
                dens = np.insert(grid.density[k][w > peak], 0, at_peak)
            cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(wm))])
            cdf /= cdf[-1]
            self._w.append(wm)
            self._cdf.append(cdf)
            with np.errstate(divide="ignore"):
                # log of the piecewise-constant ω0 density and of the mode's equal weight
                self._log_density.append(np.log(np.diff(cdf) / np.diff(wm))
                                         - np.log(len(self.modes)))
            middle = 0.5 * (wm[1:] + wm[:-1])
            self._a_mean.append(np.interp(middle, w, mean))
            self._a_sd.append(self.a_inflate * np.interp(middle, w, sd))

    def _a_conditional(self, i, omega0):
        """Mean and spread of the proposal's a at ``omega0`` (inside mode ``i``'s grid),
        and the grid interval of each point."""
        wm = self._w[i]
        j = np.minimum(np.searchsorted(wm, omega0, side="right") - 1, len(wm) - 2)
        return self._a_mean[i][j], self._a_sd[i][j], j

    def _mode_index(self, omega0, k):
        """Index into ``modes`` of each point (-1: a mode the proposal does not cover)."""
        code = 2 * (omega0 >= self.grid.omega0_peak) + (k == 1)
        table = np.full(4, -1)
        for i, (b, lab) in enumerate(self.modes):
            table[2 * (b == "right") + (lab == "second")] = i
        return table[code]

    def sample(self, n, random):
        """Draw ``n`` points ``(x, a)``; ``random`` is a numpy RandomState."""
        pick = random.randint(len(self.modes), size=n)
        out = np.empty((n, 2))
        for i, (_, lab) in enumerate(self.modes):
            sel = pick == i
            m = int(sel.sum())
            omega0 = np.interp(random.uniform(0.0, 1.0, m), self._cdf[i], self._w[i])
            mean, sd, _ = self._a_conditional(i, omega0)
            a = mean + sd * random.standard_normal(m)
            out[sel] = np.column_stack([(1.0 if lab == "second" else -1.0) * omega0, a])
        return out

    def logpdf(self, theta):
        """Log density of the proposal at ``theta`` ``(n, 2)``; -inf where it has none."""
        theta = np.asarray(theta, dtype=float)
        omega0, a = np.abs(theta[:, 0]), theta[:, 1]
        k = (theta[:, 0] > 0).astype(int)
        idx = self._mode_index(omega0, k)
        out = np.full(len(theta), -np.inf)
        for i in range(len(self.modes)):
            w = self._w[i]
            sel = (idx == i) & (omega0 >= w[0]) & (omega0 < w[-1])
            if not sel.any():
                continue
            mean, sd, j = self._a_conditional(i, omega0[sel])
            out[sel] = (self._log_density[i][j] - 0.5 * ((a[sel] - mean) / sd) ** 2
                        - np.log(sd) - 0.5 * _LOG_2PI)
        return out
