"""The constant-mean-curvature (CMC) model of a sample: exact grid posterior in (ω0, H·a, k).

Model
-----
Parameters: the family parameter ω0 of the minimal member whose cell is kept, the mean
curvature H·a of the companion on that member's branch, the lattice constant a and the
labyrinth assignment k (k = 1: the apolar region is the second-listed labyrinth, S'' resp. T,
so φ_apolar = φ(ω0, H·a); k = 0: it is the first-listed one, φ_apolar = 1 − φ(ω0, H·a)), with
φ from the shipped CMC tables (:func:`phasefit.cmc.cmc_table`).

Predictions: c = a · (c/a)(ω0) (the cell of the minimal member: c/a does not depend on H) and
φ_apolar as above. The likelihood is the minimal model's (:mod:`.likelihood`): (a_obs, c_obs)
bivariate normal, φ_obs normal, optional model errors added in quadrature. Because c/a depends
on ω0 only, a is integrated out in closed form exactly as in
:meth:`.FamilyModel._log_marginal_both`, leaving a 2-D grid in (ω0, H·a) per assignment.

Priors: k = 0, 1 with probability ½ each; a uniform on :data:`.A_PRIOR_RANGE_NM` (the same
density as the minimal model's, so it cancels in the Bayes factor); ω0 uniform (or uniform in
logit ω0) over **the CMC table's ω0 range**, the right branch only (S'-S'' [0.6, 0.95], H'-T
[0.47, 0.95]), which is much narrower than the minimal model's [1e-4, 0.9999]; H·a uniform at
each ω0 over ``h_prior_range`` clipped to the tabled region there (default: the whole tabled
region, the first fold in H or |H·a| ≤ 0.1). The grid is rectangular in (ω0, u) with
H·a = L(ω0) + u (U(ω0) − L(ω0)), u ∈ [0, 1], L, U the prior's ends at ω0; the uniform prior
in H·a is then density 1 in u, so no Jacobian enters.

Because the ω0 ranges differ, a Bayes factor of this model against the minimal model's
evidence from :class:`.FamilyModel` would mostly measure the ratio of the two ω0 prior
ranges. :func:`bayes_factor_cmc_vs_minimal` therefore compares against the minimal model
restricted to the same ω0 range (its prior normalised there): it answers "given the right
branch over the tabled ω0, does the sample need H ≠ 0?", not "is this family right?".

Sign and words
--------------
H·a > 0 when the mean-curvature vector points into the second-listed labyrinth. With the
sample's assignment k, the curvature points **towards the apolar labyrinth** when H·a > 0 and
k = 1, or H·a < 0 and k = 0, and towards the polar one otherwise. An interface whose
mean-curvature vector points into the apolar labyrinth curves around the apolar chains: type I
in the words of the literature (oil-in-water-like); towards the polar labyrinth: type II
(water-in-oil-like).
"""

from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp

from ..errors import PhasefitError
from .likelihood import A_PRIOR_RANGE_NM, OMEGA0_PRIORS, FamilyModel, evidence_in_words

__all__ = ["CMCFamilyModel", "CMCGridPosterior", "CMC_MODES", "CURVATURE_WORDS",
           "bayes_factor_cmc_vs_minimal", "minimal_log_evidence_over"]

#: The posterior modes of the CMC model: the tables hold the right branches only.
CMC_MODES = (("right", "first"), ("right", "second"))
#: Literature words for where the mean-curvature vector points.
CURVATURE_WORDS = {"apolar": "type I (oil-in-water-like)",
                   "polar": "type II (water-in-oil-like)"}

#: First-pass grid (ω0 nodes, u nodes) over the whole tabled region; its φ values do not
#: depend on the data and are evaluated once per family and H prior range.
_COARSE = (1201, 21)
#: Zoomed grid over the box where the first pass has density above 1e-14 of its peak.
_FINE = (241, 61)
_COARSE_CACHE = {}
#: At most this many first-pass grids are kept (each ~0.6 MB).
_COARSE_CACHE_SIZE = 16


def _simpson_weights(x):
    """Composite Simpson weights on a uniform grid of an odd number of nodes."""
    w = np.ones(len(x))
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    return w * (x[1] - x[0]) / 3.0


def _trapezoid_weights(x):
    w = np.empty(len(x))
    d = np.diff(x)
    w[1:-1] = 0.5 * (d[1:] + d[:-1])
    w[0], w[-1] = 0.5 * d[0], 0.5 * d[-1]
    return w


def _h_cdf(h_times_a, mass_rows, points=2001):
    """CDF of H·a on a common grid from per-row masses on the (ω0, u) grid.

    Within a row (one ω0) H·a is linear in u and the trapezoid mass of a node is spread
    over its half-intervals; the row's CDF is the cumulative trapezoid, linear between the
    midpoints of the nodes. The rows' CDFs are summed at ``points`` common H·a values.

    Returns
    -------
    (points,) ndarray, (points,) ndarray
        H·a values and the CDF there (unnormalised: it ends at the total mass).
    """
    grid = np.linspace(h_times_a.min(), h_times_a.max(), points)
    cdf = np.zeros(points)
    for h_row, m_row in zip(h_times_a, mass_rows):
        total = m_row.sum()
        if total <= 0 or h_row[-1] <= h_row[0]:
            cdf += total * (grid >= h_row[0])
            continue
        # node masses spread over [midpoints]: cumulative at the interval midpoints
        mids = np.concatenate([[h_row[0]], 0.5 * (h_row[1:] + h_row[:-1]), [h_row[-1]]])
        cum = np.concatenate([[0.0], np.cumsum(m_row)])
        cdf += np.interp(grid, mids, cum)
    return grid, cdf


def _quantiles_from_cdf(grid, cdf, levels):
    keep = np.concatenate([[True], np.diff(cdf) > 0])
    return np.interp(np.asarray(levels) * cdf[-1], cdf[keep], grid[keep])


@dataclass(frozen=True)
class CMCGridPosterior:
    """Exact posterior of (ω0, H·a, k) on a grid, a integrated out.

    Attributes
    ----------
    family : str
    omega0 : (N,) ndarray
        ω0 nodes (uniform).
    u : (M,) ndarray
        Normalised curvature nodes in [0, 1] (uniform).
    h_times_a : (N, M) ndarray
        H·a at each node (dimensionless).
    mass : (2, N, M) ndarray
        Posterior probability of each node for k = 0 (row 0) and k = 1 (row 1): the density
        times the trapezoid weights; sums to 1.
    a_mean : (N,) ndarray
        Conditional mean of a given ω0 (length unit of the observation).
    log_evidence : float
        log of the marginal likelihood (densities in the length unit of the observation).
    h_prior_range : (float, float)
        The H·a prior range asked for (clipped to the table at each ω0).
    prior : str
        The ω0 prior (one of :data:`.OMEGA0_PRIORS`), normalised over the table's ω0 range.
    """

    family: str
    omega0: np.ndarray
    u: np.ndarray
    h_times_a: np.ndarray
    mass: np.ndarray
    a_mean: np.ndarray
    log_evidence: float
    h_prior_range: tuple
    prior: str = "uniform"

    def _select(self, mode):
        """Masses of one mode (None: both assignments), shape (2, N, M)."""
        if mode is None:
            return self.mass
        if mode not in CMC_MODES:
            raise PhasefitError(f"mode must be one of {CMC_MODES} (the CMC tables hold the "
                                f"right branches only), got {mode!r}")
        out = np.zeros_like(self.mass)
        k = 1 if mode[1] == "second" else 0
        out[k] = self.mass[k]
        return out

    def mode_probabilities(self):
        """Probability of each of :data:`CMC_MODES`."""
        return {mode: float(self._select(mode).sum()) for mode in CMC_MODES}

    def most_probable_mode(self):
        """The mode of highest probability."""
        probs = self.mode_probabilities()
        return max(probs, key=probs.get)

    def _mode_cdf(self, mode):
        """CDF of H·a within one mode (None: both), computed once per mode."""
        cache = self.__dict__.setdefault("_cdf_cache", {})
        if mode not in cache:
            cache[mode] = _h_cdf(self.h_times_a, self._select(mode).sum(axis=0))
        return cache[mode]

    def h_quantiles(self, mode=None, levels=(0.16, 0.5, 0.84)):
        """Quantiles of H·a (dimensionless) within one mode (None: over both)."""
        grid, cdf = self._mode_cdf(mode)
        return _quantiles_from_cdf(grid, cdf, levels)

    def a_posterior_mean(self, mode=None):
        """Posterior mean of a within one mode (length unit of the observation)."""
        m = self._select(mode).sum(axis=(0, 2))
        return float((m * self.a_mean).sum() / m.sum())

    def radius_quantiles(self, mode=None, levels=(0.16, 0.5, 0.84)):
        """Quantiles of the radius of curvature 1/|H| = a / |H·a| (length unit of the
        observation) within one mode (None: both), with a at its posterior mean in the mode
        (its spread, that of the measured a, is neglected beside that of H·a): the radius's
        q quantile is a / (the 1 − q quantile of |H·a|). Near H·a = 0 the radius is
        unbounded, so its upper quantiles can be very large (inf when |H·a| can be 0)."""
        grid, cdf = self._mode_cdf(mode)
        x = np.linspace(0.0, max(abs(grid[0]), abs(grid[-1])), len(grid))
        # P(|H·a| <= x) = F(x) − F(−x), F taken as 0 below and the total above the grid
        cdf_abs = np.interp(x, grid, cdf, left=0.0, right=cdf[-1]) \
            - np.interp(-x, grid, cdf, left=0.0, right=cdf[-1])
        abs_q = _quantiles_from_cdf(x, cdf_abs, 1.0 - np.asarray(levels))
        with np.errstate(divide="ignore"):
            return self.a_posterior_mean(mode) / abs_q

    def probability_towards_apolar(self, mode=None):
        """Posterior probability that the mean-curvature vector points into the apolar
        labyrinth (H·a > 0 with k = 1, or H·a < 0 with k = 0), within one mode or both."""
        m = self._select(mode)
        towards = np.stack([self.h_times_a < 0, self.h_times_a > 0])
        total = m.sum()
        return float((m * towards).sum() / total) if total > 0 else float("nan")

    def curvature_towards(self, mode=None):
        """``"apolar"`` (type I, oil-in-water-like) or ``"polar"`` (type II,
        water-in-oil-like): where the mean-curvature vector more probably points."""
        return "apolar" if self.probability_towards_apolar(mode) >= 0.5 else "polar"

    def summary(self):
        """Per-mode results as a dict of plain numbers (JSON-ready).

        Returns
        -------
        dict
            ``log_evidence``, ``omega0_prior``, ``omega0_range`` (the table's), ``h_prior_range``,
            ``most_probable_mode`` and ``modes``: per mode (key ``"right/first"`` etc.)
            ``probability``, ``h_times_a`` (``q16``, ``median``, ``q84``), ``radius``
            (``q16``, ``median``, ``q84``: quantiles of a/|H·a|, in the observation's length
            unit), ``probability_towards_apolar``, ``curvature_towards`` and
            ``curvature_type``.
        """
        probs = self.mode_probabilities()
        modes = {}
        for mode in CMC_MODES:
            entry = {"probability": probs[mode]}
            if probs[mode] > 0:
                hq = self.h_quantiles(mode)
                rq = self.radius_quantiles(mode)
                towards = self.curvature_towards(mode)
                entry.update({
                    "h_times_a": dict(zip(("q16", "median", "q84"), map(float, hq))),
                    "radius": dict(zip(("q16", "median", "q84"), map(float, rq))),
                    "probability_towards_apolar": self.probability_towards_apolar(mode),
                    "curvature_towards": towards,
                    "curvature_type": CURVATURE_WORDS[towards]})
            modes["/".join(mode)] = entry
        return {"log_evidence": self.log_evidence, "omega0_prior": self.prior,
                "omega0_range": [float(self.omega0[0]), float(self.omega0[-1])],
                "h_prior_range": [float(x) for x in self.h_prior_range],
                "most_probable_mode": "/".join(self.most_probable_mode()), "modes": modes}


class CMCFamilyModel:
    """Posterior of one observation under one family's CMC companions (module notes).

    Parameters
    ----------
    family : str
        Family key (``"ss"``, ``"ht"`` or any name the families accept).
    observation : Observation
        The measurement.
    omega0_prior : {"uniform", "logit"}
        Prior of ω0, normalised over the CMC table's ω0 range (narrower than the minimal
        model's).
    h_prior_range : (float, float) or None
        Range of the uniform prior on H·a (dimensionless), min <= 0 <= max, min < max;
        clipped at each ω0 to the tabled region. None (default): the whole tabled region.
    model_error_c_over_a, model_error_phi : float
        Absolute model errors added in quadrature, as in :class:`.FamilyModel`.
    a_prior_range : (float, float)
        Range of the uniform prior on a (default :data:`.A_PRIOR_RANGE_NM`).

    Raises
    ------
    PhasefitError
        For an unknown prior or a bad H prior range.
    """

    def __init__(self, family, observation, omega0_prior="uniform", h_prior_range=None,
                 model_error_c_over_a=0.0, model_error_phi=0.0,
                 a_prior_range=A_PRIOR_RANGE_NM):
        from ..cmc import cmc_table

        if omega0_prior not in OMEGA0_PRIORS:
            raise PhasefitError(f"omega0_prior must be one of {OMEGA0_PRIORS}, got "
                                f"{omega0_prior!r}")
        self.minimal = FamilyModel(family, observation, omega0_prior=omega0_prior,
                                   model_error_c_over_a=model_error_c_over_a,
                                   model_error_phi=model_error_phi, a_prior_range=a_prior_range)
        self.family = self.minimal.family
        self.table = cmc_table(self.family)
        self.omega0_prior = omega0_prior
        self.omega0_min, self.omega0_max = self.table.omega0_min, self.table.omega0_max
        if h_prior_range is None:
            w = np.linspace(self.omega0_min, self.omega0_max, 2001)
            lo, hi = self.table.fold_h_times_a(w)
            # the table's extremes; clipped at each ω0 this is the whole tabled region
            h_prior_range = (float(lo.min()), float(hi.max()))
        h_min, h_max = (float(x) for x in h_prior_range)
        if not (np.isfinite(h_min) and np.isfinite(h_max) and h_min <= 0 <= h_max
                and h_min < h_max):
            raise PhasefitError(f"h_prior_range must be finite with min <= 0 <= max and "
                                f"min < max, got {h_prior_range}")
        self.h_prior_range = (h_min, h_max)

    def log_prior_omega0(self, omega0):
        """Log prior density of ω0, normalised over the CMC table's ω0 range."""
        lo, hi = self.omega0_min, self.omega0_max
        if self.omega0_prior == "uniform":
            return np.full(np.shape(omega0), -np.log(hi - lo))
        span = np.log(hi / (1 - hi)) - np.log(lo / (1 - lo))
        return -np.log(omega0 * (1.0 - omega0)) - np.log(span)

    def h_prior_ends(self, omega0):
        """Ends (L, U) of the H·a prior at each ω0: ``h_prior_range`` clipped to the table."""
        lo, hi = self.table.fold_h_times_a(np.asarray(omega0, dtype=float))
        return np.maximum(lo, self.h_prior_range[0]), np.minimum(hi, self.h_prior_range[1])

    def _tabulate(self, omega0, u):
        """H·a, c/a and φ of the second labyrinth on the (ω0, u) grid."""
        lo, hi = self.h_prior_ends(omega0)
        h = lo[:, None] + u[None, :] * (hi - lo)[:, None]
        # rounding could put H·a a hair past the table's end
        tlo, thi = self.table.fold_h_times_a(omega0)
        h = np.clip(h, tlo[:, None], thi[:, None])
        return h, self.minimal.c_over_a(omega0), self.table.phi(omega0[:, None], h)

    def _coarse(self):
        key = (self.family, self.h_prior_range)
        if key not in _COARSE_CACHE:
            if len(_COARSE_CACHE) >= _COARSE_CACHE_SIZE:      # many H prior ranges asked for
                _COARSE_CACHE.pop(next(iter(_COARSE_CACHE)))
            w = np.linspace(self.omega0_min, self.omega0_max, _COARSE[0])
            u = np.linspace(0.0, 1.0, _COARSE[1])
            _COARSE_CACHE[key] = (w, u) + self._tabulate(w, u)
        return _COARSE_CACHE[key]

    def log_density(self, omega0, u, tabulated=None):
        """log posterior density of (k, ω0, u), a integrated out (unnormalised), shape
        (2, N, M); ``tabulated = (H·a, c/a, φ)`` on the grid skips the table lookups."""
        h, ratio, phi = tabulated if tabulated is not None else self._tabulate(omega0, u)
        fm = self.minimal
        logp = fm._log_marginal_both(omega0[:, None], "uniform", (ratio[:, None], phi))
        # replace the minimal model's ω0 prior (normalised over its own range) by this one's
        return logp - fm.log_prior_omega0(omega0[:, None], "uniform") \
            + self.log_prior_omega0(omega0)[:, None]

    def grid_posterior(self):
        """Exact posterior of (ω0, H·a, k) with a integrated out.

        A first grid (1201 ω0 × 21 u, its table values computed once) over the whole tabled
        region locates the mass; a second (241 × 61) spans the box of (ω0, u) where the first
        has density above 1e-14 of its peak (the whole range in u or ω0 where the box is
        wider than half of it). The evidence by Simpson's rule in both coordinates, the
        posterior masses by the trapezoid rule.

        Returns
        -------
        CMCGridPosterior
        """
        w, u, h, ratio, phi = self._coarse()
        logp = self.log_density(w, u, (h, ratio, phi))
        keep = logp > logp.max() + np.log(1e-14)
        iw = np.nonzero(keep.any(axis=(0, 2)))[0]
        iu = np.nonzero(keep.any(axis=(0, 1)))[0]
        w_lo, w_hi = w[max(iw[0] - 1, 0)], w[min(iw[-1] + 1, len(w) - 1)]
        u_lo, u_hi = u[max(iu[0] - 1, 0)], u[min(iu[-1] + 1, len(u) - 1)]
        if w_hi - w_lo > 0.5 * (w[-1] - w[0]):
            w_lo, w_hi = w[0], w[-1]
        if u_hi - u_lo > 0.5:
            u_lo, u_hi = 0.0, 1.0
        w = np.linspace(w_lo, w_hi, _FINE[0])
        u = np.linspace(u_lo, u_hi, _FINE[1])
        h, ratio, phi = self._tabulate(w, u)
        logp = self.log_density(w, u, (h, ratio, phi))
        # The evidence by Simpson's rule (error ~h⁴; the trapezoid's h² error in u was 1e-4
        # in log Z at 61 nodes); the posterior masses by the trapezoid, whose positive,
        # smooth weights keep the quantiles free of Simpson's 4-2 zigzag.
        log_z = float(logsumexp(logp + np.log(_simpson_weights(w))[:, None]
                                + np.log(_simpson_weights(u))))
        log_mass = logp + np.log(_trapezoid_weights(w))[:, None] \
            + np.log(_trapezoid_weights(u))
        log_mass -= logsumexp(log_mass)
        a_mean, _ = self.minimal.conditional_a(w)
        return CMCGridPosterior(family=self.family, omega0=w, u=u, h_times_a=h,
                                mass=np.exp(log_mass), a_mean=np.asarray(a_mean),
                                log_evidence=log_z, h_prior_range=self.h_prior_range,
                                prior=self.omega0_prior)


def minimal_log_evidence_over(model, omega0_range, points=20001):
    """log evidence of the minimal model with ω0 restricted to ``omega0_range``.

    The ω0 prior (``model.omega0_prior``) is renormalised over the range; a and k as in the
    model. Adaptive uniform grid as :meth:`.FamilyModel.grid_posterior`: a first pass over the
    range, then up to two passes over where the density exceeds 1e-14 of its peak.

    Parameters
    ----------
    model : FamilyModel
    omega0_range : (float, float)
        Inside the minimal table's range.
    points : int
        Grid nodes per pass.

    Returns
    -------
    float
        log of the marginal likelihood (densities in the length unit of the observation).
    """
    lo, hi = (float(x) for x in omega0_range)
    prior = model.omega0_prior
    if prior == "uniform":
        def log_prior(w):
            return np.full(np.shape(w), -np.log(hi - lo))
    else:
        span = np.log(hi / (1 - hi)) - np.log(lo / (1 - lo))

        def log_prior(w):
            return -np.log(w * (1.0 - w)) - np.log(span)

    def log_density(w):
        return model._log_marginal_both(w) - model.log_prior_omega0(w) + log_prior(w)

    w = np.linspace(lo, hi, points)
    logp = log_density(w)
    for _ in range(2):
        keep = np.nonzero((logp > logp.max() + np.log(1e-14)).any(axis=0))[0]
        a, b = w[max(keep[0] - 1, 0)], w[min(keep[-1] + 1, len(w) - 1)]
        if b - a > 0.5 * (w[-1] - w[0]):
            break
        w = np.linspace(a, b, points)
        logp = log_density(w)
    return float(logsumexp(logp + np.log(_trapezoid_weights(w))))


#: Odds for the CMC model from which the verdict is "the data need curvature" ("positive" on
#: the Kass & Raftery scale); below them "minimal is enough".
_NEEDS_CURVATURE_ODDS = 3.0


def bayes_factor_cmc_vs_minimal(family, observation, omega0_prior="uniform",
                                h_prior_range=None, model_error_c_over_a=0.0,
                                model_error_phi=0.0, a_prior_range=A_PRIOR_RANGE_NM,
                                width_factors=(0.5, 2.0)):
    """Bayes factor of the CMC model against the minimal model over the same ω0 range.

    Both evidences use the CMC table's ω0 range (the right branch, S'-S'' [0.6, 0.95], H'-T
    [0.47, 0.95]) with the same ω0 prior normalised over it, the same a and k priors and the
    same likelihood, so the factor says only whether the sample needs H ≠ 0; it is not the
    factor against the minimal model over its whole range (module notes).

    Parameters
    ----------
    family : str
    observation : Observation
    omega0_prior : {"uniform", "logit"}
    h_prior_range : (float, float) or None
        The H·a prior (see :class:`CMCFamilyModel`); None: the whole tabled region.
    model_error_c_over_a, model_error_phi : float
    a_prior_range : (float, float)
    width_factors : sequence of float
        The H prior range scaled by each factor (both ends, about 0) for the sensitivity;
        a scaled range reaching past the table is clipped to it (``clipped`` true).

    Returns
    -------
    dict
        ``log_bayes_factor`` (natural log, CMC over minimal), ``log10_bayes_factor``,
        ``favoured`` ("cmc" or "minimal": the sign of the factor), ``verdict`` ("the data need
        curvature" when the odds for the CMC model are at least 3 : 1, "positive" on the Kass &
        Raftery scale; "minimal is enough" otherwise), ``evidence`` (Kass & Raftery words for
        the odds of the favoured one), ``log_evidence_cmc``, ``log_evidence_minimal``,
        ``omega0_range``, ``h_prior_range``, ``omega0_prior``, ``cmc``
        (:meth:`CMCGridPosterior.summary`) and ``sensitivity``: per factor ``width_factor``,
        ``h_prior_range``, ``clipped``, ``log10_bayes_factor``, ``favoured``.
    """
    kwargs = dict(omega0_prior=omega0_prior, model_error_c_over_a=model_error_c_over_a,
                  model_error_phi=model_error_phi, a_prior_range=a_prior_range)
    cmc = CMCFamilyModel(family, observation, h_prior_range=h_prior_range, **kwargs)
    grid = cmc.grid_posterior()
    log_z_min = minimal_log_evidence_over(cmc.minimal, (cmc.omega0_min, cmc.omega0_max))
    log_b = grid.log_evidence - log_z_min
    table_range = CMCFamilyModel(family, observation, **kwargs).h_prior_range
    sensitivity = []
    for f in width_factors:
        scaled = (f * cmc.h_prior_range[0], f * cmc.h_prior_range[1])
        clipped = scaled[0] < table_range[0] or scaled[1] > table_range[1]
        scaled = (max(scaled[0], table_range[0]), min(scaled[1], table_range[1]))
        other = CMCFamilyModel(family, observation, h_prior_range=scaled, **kwargs)
        lb = other.grid_posterior().log_evidence - log_z_min
        sensitivity.append({"width_factor": float(f), "h_prior_range": list(scaled),
                            "clipped": bool(clipped), "log10_bayes_factor": float(lb / np.log(10)),
                            "favoured": "cmc" if lb > 0 else "minimal"})
    favoured = "cmc" if log_b > 0 else "minimal"
    # curvature is needed only when the data say so at least "positively" (odds 3 : 1)
    needs = log_b >= np.log(_NEEDS_CURVATURE_ODDS)
    return {"log_bayes_factor": float(log_b), "log10_bayes_factor": float(log_b / np.log(10)),
            "favoured": favoured,
            "verdict": "the data need curvature" if needs else "minimal is enough",
            "evidence": evidence_in_words(float(np.exp(min(abs(log_b), 700.0)))),
            "log_evidence_cmc": grid.log_evidence, "log_evidence_minimal": log_z_min,
            "omega0_range": [cmc.omega0_min, cmc.omega0_max],
            "h_prior_range": list(cmc.h_prior_range), "omega0_prior": omega0_prior,
            "cmc": grid.summary(), "sensitivity": sensitivity}
