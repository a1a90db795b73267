"""Calibrated goodness of fit: a parametric bootstrap of the minimum χ².

The statistic is χ²_min, the χ² of a, c and φ_apolar minimised over ω0, a and the assignment
k (:meth:`phasefit.inference.likelihood.FamilyModel.best_fit`). Its χ²₁ reference is only
asymptotic: the families are curves that end, turn at the c/a maximum and come in two
assignments, so the null distribution of χ²_min is not χ²₁ (the χ²₁ p-value's measured
rejection rates at a nominal 0.05 were 0.02-0.03 inside the range and 0.08-0.10 with the
truth at a table end, where the distance to an end point behaves like χ²₂). The calibrated
p-value instead refers χ²_min to its distribution under the best-fitting member itself:

1. draw ``n_sims`` data sets (a, c) ~ N((a*, a* (c/a)*), Σ) and φ ~ N(φ*, σ_φ) from the best
   fit (ω0*, a*, k*), with the same errors (model error included) as the measurement;
2. compute each data set's χ²_min, vectorised over data sets and candidate members;
3. p = (1 + #{χ²_sim >= χ²_obs}) / (n_sims + 1) (the usual Monte Carlo p-value, which
   never returns 0), with Monte Carlo standard error sqrt(p (1 − p) / n_sims).

For fixed ω0 the lattice part of the χ², minimised over a, has the closed form
(c − r a)² / (σ_c² − 2ρ r σ_a σ_c + r² σ_a²) with r = c/a(ω0) (the one residual direction of
a rank-one linear model); only ω0 and k are searched, over candidate members placed along
each family curve at a spacing of 0.05 standard errors (measured in the (c/a, φ) plane)
inside the region any simulated data set can reach: its best member lies within twice the
data set's distance from the best fit (triangle inequality), taken with a safety factor. The
search error of χ²_min is then below (0.05/2)² ≈ 6e-4.
"""

import numpy as np

from ..minimal import load_table

__all__ = ["chi2_min", "bootstrap_p_value", "candidate_members", "resampled_stretches"]

#: Spacing of the candidate members along a curve, in standard errors.
_STEP = 0.05
#: Safety factor on the triangle-inequality radius (the (c/a, φ) metric is only nearly
#: Euclidean: σ of c/a changes slowly along the curve).
_SAFETY = 1.25
_CHUNK = 2_000_000            # sims x members evaluated at once (memory ~ 16 MB per array)
_FINE = {}


def _fine_grid(family):
    """ω0 nodes dense both in ω0 and in logit(ω0) (the table ends), with c/a and φ there."""
    if family not in _FINE:
        table = load_table(family)
        lo, hi = float(table.omega0[0]), float(table.omega0[-1])
        u = np.linspace(np.log(lo / (1 - lo)), np.log(hi / (1 - hi)), 20001)
        w = np.union1d(np.linspace(lo, hi, 20001), np.clip(1 / (1 + np.exp(-u)), lo, hi))
        _FINE[family] = (w, table.spline("c_over_a").unchecked(w),
                         table.spline("phi").unchecked(w))
    return _FINE[family]


def _lattice_variance(obs, ratio):
    """Variance of c − r a (per unit length²) for the observation's errors."""
    return (obs.c_err ** 2 - 2 * obs.ac_corr * ratio * obs.a_err * obs.c_err
            + ratio ** 2 * obs.a_err ** 2)


def resampled_stretches(keep, omega0, ratio, phi, sd_ratio, phi_err, step):
    """The stretches of a family curve where ``keep`` holds (one node beyond each end),
    each resampled every ``step`` standard errors of arc length in the (c/a, φ) plane.

    Parameters
    ----------
    keep : (N,) bool ndarray
        Nodes of the curve to keep.
    omega0, ratio, phi : (N,) ndarrays
        The curve's nodes: ω0, c/a and φ_apolar there.
    sd_ratio : (N,) ndarray
        Standard error of c/a at each node (taken at each step's midpoint).
    phi_err : float
        Standard error of φ_apolar.
    step : float
        Spacing of the new nodes, in standard errors.

    Returns
    -------
    list of (M,) ndarrays
        The ω0 of the new nodes, one array (at least 3 nodes) per stretch.
    """
    if not keep.any():
        return []
    keep = keep | np.roll(keep, 1) | np.roll(keep, -1)
    edges = np.diff(np.concatenate([[0], keep.astype(int), [0]]))
    out = []
    for start, stop in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
        seg = slice(start, stop)
        sd_mid = 0.5 * (sd_ratio[seg][1:] + sd_ratio[seg][:-1])
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(ratio[seg]) / sd_mid,
                                                        np.diff(phi[seg]) / phi_err))])
        n = max(3, int(np.ceil(arc[-1] / step)) + 1)
        out.append(np.interp(np.linspace(0.0, arc[-1], n), arc, omega0[seg]))
    return out


def candidate_members(model, centre, radius):
    """Members (ω0, k) placed every 0.05 σ along both assignment curves within ``radius``
    standard errors of ``centre = (a, c/a, φ_apolar)`` in the (c/a, φ) plane.

    Returns
    -------
    omega0, k, ratio, phi_apolar : (M,) ndarrays
    """
    a0, r0, p0 = centre
    obs = model.obs
    w, ratio, phi_second = _fine_grid(model.family)
    sd_r = np.sqrt(_lattice_variance(obs, ratio)) / a0
    out_w, out_k = [], []
    for k in (0, 1):
        phi = phi_second if k == 1 else 1.0 - phi_second
        keep = np.hypot((ratio - r0) / sd_r, (phi - p0) / obs.phi_err) <= radius
        for nodes in resampled_stretches(keep, w, ratio, phi, sd_r, obs.phi_err, _STEP):
            out_w.append(nodes)
            out_k.append(np.full(len(nodes), k))
    omega0, k = np.concatenate(out_w), np.concatenate(out_k)
    return omega0, k, model.c_over_a.unchecked(omega0), model.phi_apolar(omega0, k)


def chi2_min(model, a, c, phi, ratio, phi_apolar):
    """χ² minimised over a (closed form) and over the given candidate members, per data set.

    Parameters
    ----------
    model : FamilyModel
        Supplies the errors (``model.obs``, model error included).
    a, c, phi : (N,) arrays
        Data sets (lengths in the observation's unit).
    ratio, phi_apolar : (M,) arrays
        c/a and φ_apolar of the candidate members.

    Returns
    -------
    (N,) ndarray
    """
    obs = model.obs
    inv_v = 1.0 / _lattice_variance(obs, ratio)
    out = np.empty(len(a))
    rows = max(1, _CHUNK // max(len(ratio), 1))
    for i in range(0, len(a), rows):
        sl = slice(i, i + rows)
        z = c[sl, None] - ratio[None, :] * a[sl, None]
        d = (phi[sl, None] - phi_apolar[None, :]) / obs.phi_err
        out[sl] = np.min(z * z * inv_v + d * d, axis=1)
    return out


def bootstrap_p_value(model, fit, n_sims, rng):
    """Parametric-bootstrap p-value of ``fit["chi2"]`` from the best-fitting member.

    Parameters
    ----------
    model : FamilyModel
    fit : dict
        :meth:`FamilyModel.best_fit` of the measurement.
    n_sims : int
        Number of simulated data sets.
    rng : numpy.random.Generator

    Returns
    -------
    dict
        ``p_value``, ``mc_error``, ``n_simulations``, ``n_exceeding``, ``method``.
    """
    obs = model.obs
    omega0, k = fit["omega0"], fit["k"]
    a0 = fit["a"]
    r0 = float(model.c_over_a(omega0))
    p0 = float(model.phi_apolar(np.asarray(omega0), np.asarray(k)))
    ac = rng.multivariate_normal([a0, a0 * r0], obs.covariance, size=n_sims)
    phi = p0 + obs.phi_err * rng.standard_normal(n_sims)
    a, c = ac[:, 0], ac[:, 1]
    sd_r0 = np.sqrt(_lattice_variance(obs, r0)) / a0
    reach = np.hypot((c / a - r0) / sd_r0, (phi - p0) / obs.phi_err)
    _, _, ratio, phi_apolar = candidate_members(
        model, (a0, r0, p0), _SAFETY * 2.0 * float(reach.max()) + 1.0)
    sims = chi2_min(model, a, c, phi, ratio, phi_apolar)
    n_exceed = int(np.sum(sims >= fit["chi2"]))
    p = (1 + n_exceed) / (n_sims + 1)
    return {"p_value": float(p), "mc_error": float(np.sqrt(p * (1 - p) / n_sims)),
            "n_simulations": int(n_sims), "n_exceeding": n_exceed,
            "method": "parametric bootstrap of the minimum chi2 from the best-fit member"}
