"""Judging a sample with a cubic lattice against the P, D or G surface.

A cubic cell has one length, so the data are a ± a_err (nm) and φ_apolar ± φ_err (with an
optional model error on φ added in quadrature). Two structural models per surface:

* **monolayer**: the polar/apolar interface is the minimal surface itself. Both labyrinths
  are congruent, so φ_apolar = ½ exactly, whatever a. The goodness of fit is
  χ² = ((φ − ½)/σ)² with σ² = φ_err² + (model error)²; with no free parameter its null
  distribution is exactly χ²₁, so p = P(χ²₁ ≥ χ²) needs no calibration.
* **film**: a film of half-thickness L centred on the surface, its faces the parallel
  surfaces at ±L, fills φ_film(x) = 2A₀x + (4π/3)χx³ with x = L/a
  (:func:`phasefit.minimal.film_volume_fraction`), valid for 0 ≤ x ≤ x_lim
  (:func:`phasefit.minimal.film_thickness_limit`). Two assignments (modes), each of prior
  probability ½: the film is apolar (the chain bilayer of a reversed phase,
  φ_apolar = φ_film) or polar (the water-headgroup film of a normal phase,
  φ_apolar = 1 − φ_film). Prior on L given a: uniform on [0, x_lim a] (equivalently x
  uniform on [0, x_lim], independent of a); its sensitivity is stated under the second prior
  "uniform in φ_film" (p(x) ∝ dφ_film/dx). The posterior of x is an exact 1-D grid (uniform
  nodes plus nodes packed around the best x, so that a narrow likelihood is resolved); x and
  a are independent a posteriori, so the distribution of L = x a follows by one quadrature
  over the grid of x (a's posterior being its Gaussian likelihood under the flat prior).
  The film reproduces φ where the mode's range of φ_apolar contains it; outside, the best
  member sits at the edge of the validity range and the null distribution of the minimum χ²
  is ½χ²₀ + ½χ²₁ (a boundary fit, Chernoff 1954), so p = ½ P(χ²₁ ≥ χ²). The model's p is
  that of its better mode.

Evidence: p(a, φ | surface, model) with the prior on a of the genus-4 families (uniform on
:data:`phasefit.inference.likelihood.A_PRIOR_RANGE_NM`); a enters the monolayer and the film
alike (the film's prior on x does not depend on a), so the Bayes factor monolayer : film is
the ratio of the φ likelihoods. a and φ alone do not tell P, D and G apart as monolayers
(their evidences are equal); the peaks (``assess --peaks``) add each lattice's peak evidence.

Lengths in nm.
"""

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..families import CUBIC_SURFACES
from ..minimal import cubic_geometry, film_thickness_limit, film_volume_fraction
from .likelihood import A_PRIOR_RANGE_NM

__all__ = ["CubicObservation", "CubicResult", "assess_cubic", "film_x_posterior",
           "film_length_cdf", "monolayer_p_value", "CUBIC_MODELS", "FILM_MODES",
           "FILM_PRIORS"]

#: The structural models, in the order they are reported.
CUBIC_MODELS = ("monolayer", "film")
#: The film's two assignments: which film is the apolar one.
FILM_MODES = ("apolar film", "polar film")
#: Priors on the film half-thickness x = L/a on [0, x_lim], the chosen one first.
FILM_PRIORS = {"uniform_L": "L uniform on [0, L_limit] given a (x = L/a uniform on "
                            "[0, film_thickness_limit])",
               "uniform_phi_film": "uniform in phi_film on [0, phi_film(limit)] (p(x) "
                                   "proportional to dphi_film/dx)"}
#: Uniform grid nodes in x, and nodes packed within ±12 σ of the best x.
_X_NODES, _X_PACKED = 20001, 2001
#: Posterior draws for the packing quantiles.
_DRAWS = 4000


@dataclass(frozen=True)
class CubicObservation:
    """What a cubic judgement uses: a and φ_apolar with their errors (nm; 1)."""

    a: float
    a_err: float
    phi_apolar: float
    phi_err: float


def monolayer_p_value(phi_apolar, sigma):
    """χ² = ((φ − ½)/σ)² and its exact χ²₁ p-value, erfc(|φ − ½| / (σ√2))."""
    z = (phi_apolar - 0.5) / sigma
    return z * z, math.erfc(abs(z) / math.sqrt(2.0))


@lru_cache(maxsize=None)
def _constants(surface):
    """(A₀, χ, x_lim, φ_film(x_lim)) of a surface, computed once (each call of the geometry
    helpers repeats the boundary quadratures)."""
    g = cubic_geometry(surface)
    limit = film_thickness_limit(surface)
    return (g.area_over_a2, g.euler_characteristic, limit,
            float(film_volume_fraction(surface, limit)))


def _film_fraction(surface, x):
    """φ_film(x) = 2A₀x + (4π/3)χx³, the formula of
    :func:`phasefit.minimal.film_volume_fraction`, with the constants cached (x within
    [0, x_lim], which the callers guarantee)."""
    area, chi, _, _ = _constants(surface)
    return 2.0 * area * x + (4.0 * math.pi / 3.0) * chi * x ** 3


def _log_normal(x, mean, sigma):
    return -0.5 * ((x - mean) / sigma) ** 2 - math.log(sigma * math.sqrt(2.0 * math.pi))


def _phi_apolar(phi_film, mode):
    return phi_film if mode == "apolar film" else 1.0 - phi_film


def film_x_posterior(surface, phi_apolar, sigma, mode, prior="uniform_L"):
    """The exact grid posterior of x = L/a under one assignment.

    Parameters
    ----------
    surface : str
        ``"p"``, ``"d"`` or ``"g"``.
    phi_apolar, sigma : float
        Measured φ_apolar and its total 1-sigma error.
    mode : str
        ``"apolar film"`` or ``"polar film"`` (:data:`FILM_MODES`).
    prior : str
        A key of :data:`FILM_PRIORS`.

    Returns
    -------
    x : ndarray
        Grid nodes on [0, x_lim].
    density : ndarray
        Posterior density of x on the nodes (integrates to 1 by the trapezoid rule).
    log_z : float
        ln ∫ N(φ; φ_apolar(x), σ) p(x) dx, the mode's φ evidence.
    """
    area, chi, limit, phi_max = _constants(surface)
    x = np.linspace(0.0, limit, _X_NODES)
    phi_of = _film_fraction(surface, x)
    # Nodes packed around the best x, so a likelihood narrower than the uniform spacing is
    # still resolved (φ_film is monotonic: one best node).
    target = phi_apolar if mode == "apolar film" else 1.0 - phi_apolar
    best = float(np.interp(target, phi_of, x))
    slope = float(np.interp(best, x, np.gradient(phi_of, x)))
    width = 12.0 * sigma / slope
    packed = np.linspace(max(0.0, best - width), min(limit, best + width), _X_PACKED)
    x = np.unique(np.concatenate([x, packed]))
    phi_film = _film_fraction(surface, x)
    log_like = _log_normal(phi_apolar, _phi_apolar(phi_film, mode), sigma)
    if prior == "uniform_L":
        log_prior = np.full(x.shape, -math.log(limit))
    elif prior == "uniform_phi_film":
        dphi = 2.0 * area + 4.0 * math.pi * chi * x ** 2
        log_prior = np.log(dphi) - math.log(phi_max)
    else:
        raise ValueError(f"prior must be one of {tuple(FILM_PRIORS)}, got {prior!r}")
    log_post = log_like + log_prior
    peak = float(log_post.max())
    weight = np.exp(log_post - peak)
    norm = float(np.trapezoid(weight, x))
    return x, weight / norm, peak + math.log(norm)


def _cdf(x, density):
    steps = 0.5 * (density[1:] + density[:-1]) * np.diff(x)
    cdf = np.concatenate([[0.0], np.cumsum(steps)])
    return cdf / cdf[-1]


def film_length_cdf(length_nm, x, density, a, a_err):
    """P(L ≤ ℓ) for L = x a, x from its grid posterior and a independent of it.

    P(L ≤ ℓ) = ∫ p(x) P(a ≤ ℓ/x) dx, with a's posterior its Gaussian likelihood N(a, a_err)
    truncated to a > 0 (the flat prior on a reaches down to 1e-3 nm, far below any cell);
    the integral runs over the exact grid of x by the trapezoid rule, where the integrand is
    smooth (integrating over a instead would meet a kink where ℓ/a reaches x_lim).

    Parameters
    ----------
    length_nm : float or array_like
        ℓ (nm).
    x, density : ndarray
        The grid posterior of x (:func:`film_x_posterior`).
    a, a_err : float
        Measured lattice constant and its error (nm).

    Returns
    -------
    ndarray
        The CDF at ``length_nm``.
    """
    from scipy.special import ndtr      # imported here: scipy.special is not needed to start

    below_zero = float(ndtr(-a / a_err))
    positive = x > 0
    safe_x = np.where(positive, x, 1.0)
    out = []
    for ell in np.atleast_1d(np.asarray(length_nm, float)):
        # ℓ/x, with ℓ/0 = ∞ for ℓ > 0 (and 0 for ℓ = 0, where the CDF is 0)
        ratio = np.where(positive, ell / safe_x, np.inf if ell > 0 else 0.0)
        p_a = (ndtr((ratio - a) / a_err) - below_zero) / (1.0 - below_zero)
        out.append(np.trapezoid(density * p_a, x))
    return np.clip(np.array(out), 0.0, 1.0)


def _length_quantiles(x, density, a, a_err):
    """Median and 16/84 % quantiles of L = x a (nm), roots of the exact CDF."""
    from scipy.optimize import brentq

    # Brackets from the quantiles of x times a ± 12 sd (L = x a is monotonic in each).
    x16, x84 = np.interp([1e-6, 1.0 - 1e-6], _cdf(x, density), x)
    lo, hi = x16 * max(a - 12.0 * a_err, 0.0), x84 * (a + 12.0 * a_err)
    q16, q50, q84 = (brentq(lambda ell: film_length_cdf(ell, x, density, a, a_err)[0] - q,
                            lo, hi, xtol=1e-9 * hi) for q in (0.16, 0.5, 0.84))
    return {"median": float(q50), "q16": float(q16), "q84": float(q84), "unit": "nm",
            "source": "exact grid posterior of L/a, integrated against the posterior of a"}


def _quantiles(values, unit):
    q16, q50, q84 = np.percentile(values, [16, 50, 84])
    return {"median": float(q50), "q16": float(q16), "q84": float(q84), "unit": unit}


def _grid_quantiles(x, density, unit):
    q16, q50, q84 = np.interp([0.16, 0.5, 0.84], _cdf(x, density), x)
    return {"median": float(q50), "q16": float(q16), "q84": float(q84), "unit": unit}


def _log_z_a(obs):
    """ln ∫ N(a_obs; a, a_err) p(a) da for the flat prior on a (the same for every model)."""
    lo, hi = A_PRIOR_RANGE_NM
    inside = 0.5 * (math.erf((hi - obs.a) / (obs.a_err * math.sqrt(2.0)))
                    - math.erf((lo - obs.a) / (obs.a_err * math.sqrt(2.0))))
    return math.log(inside) - math.log(hi - lo)


@dataclass
class CubicResult:
    """The judgement of one sample under one cubic surface and one structural model.

    ``as_dict`` gives the JSON entry (beside the genus-4 families' in ``results``).
    """

    family: str
    model: str
    verdict: str
    p_value: float
    p_value_source: str
    reason: str
    chi2: float
    log_evidence: float
    log_evidence_other_prior: float
    geometry: dict
    packing: dict
    modes: list = field(default_factory=list)
    phi_apolar: float = None
    L_nm: dict = None
    phi_film: dict = None
    film_thickness_limit_over_a: float = None
    prior: str = None
    cell_from_peaks: dict = None

    @property
    def surface(self):
        return CUBIC_SURFACES[self.family]

    def as_dict(self):
        s = self.surface
        out = {"family": self.family, "surface": s.name, "space_group": s.space_group,
               "space_group_number": s.space_group_number, "model": self.model,
               "verdict": self.verdict, "p_value": self.p_value,
               "p_value_source": self.p_value_source, "reason": self.reason,
               "chi2": self.chi2, "log_evidence": self.log_evidence,
               "log_evidence_other_prior": self.log_evidence_other_prior,
               "phi_apolar": self.phi_apolar, "geometry": self.geometry,
               "packing": self.packing, "modes": self.modes,
               "conditional_on_rejected_model": self.verdict == "inconsistent"}
        if self.model == "film":
            out.update({"L_nm": self.L_nm, "phi_film": self.phi_film,
                        "film_thickness_limit_over_a": self.film_thickness_limit_over_a,
                        "prior": self.prior, "prior_definitions": dict(FILM_PRIORS)})
        if self.cell_from_peaks:
            out["cell_from_peaks"] = self.cell_from_peaks
        return out


def _chain_data(sample, out):
    if sample.chain_volume is None:
        return False
    out["chain_volume"] = {"value": sample.chain_volume, "unit": "nm^3",
                           "source": sample.chain_source}
    out["chain_length_max"] = {"value": sample.chain_length, "unit": "nm",
                               "source": sample.chain_source}
    return True


@lru_cache(maxsize=None)
def _cubic_geometry(surface):
    return cubic_geometry(surface)


def _monolayer(surface, obs, sample, sigma, threshold, a_draws, log_z_a):
    g = _cubic_geometry(surface)
    chi2, p = monolayer_p_value(obs.phi_apolar, sigma)
    verdict = "consistent" if p >= threshold else "inconsistent"
    stats = (f"chi2 = {chi2:.2f} of (phi_apolar - 1/2) / sigma, exact chi2_1 p = {p:.3g} "
             f"(no free parameter: no calibration needed)")
    if verdict == "consistent":
        reason = (f"an interface on the {g.name} surface itself (phi_apolar = 1/2 exactly) "
                  f"fits phi_apolar = {obs.phi_apolar:.4f} +/- {sigma:.2g}: {stats} >= "
                  f"{threshold:g}")
    else:
        reason = (f"phi_apolar = {obs.phi_apolar:.4f} +/- {sigma:.2g} is not the 1/2 of an "
                  f"interface on the {g.name} surface: {stats} < {threshold:g}")
    area = g.area_over_a2 * a_draws ** 2
    width = a_draws / (2.0 * g.area_over_a2)      # labyrinth volume a³/2 over its wall A₀a²
    packing = {"cell_volume": _quantiles(a_draws ** 3, "nm^3"),
               "interface_area_per_cell": _quantiles(area, "nm^2"),
               "mean_labyrinth_width": {**_quantiles(width, "nm"),
                                        "definition": "labyrinth volume a^3/2 over the "
                                                      "interface area A0 a^2"},
               "apolar_thickness": _quantiles(width, "nm"),
               "a": _quantiles(a_draws, "nm")}
    if _chain_data(sample, packing):
        ratio = width / sample.chain_length
        packing["area_per_molecule"] = _quantiles(sample.chain_volume / width, "nm^2")
        packing["thickness_over_chain_length"] = _quantiles(ratio, "1")
        med = float(np.median(ratio))
        packing["chains_fill_apolar_labyrinth"] = {
            "mean_thickness_over_l_max": med,
            "probability_mean_thickness_within_l_max": float(np.mean(ratio <= 1.0)),
            "verdict": "yes (on average only)" if med <= 1 else "no",
            "statement": (f"{'yes (on average only)' if med <= 1 else 'no'}: mean apolar "
                          f"thickness t = {med:.2f} l_max; the largest distance inside the "
                          f"{g.name} labyrinths is not tabulated, so only the mean is "
                          f"compared")}
    log_z = log_z_a + _log_normal(obs.phi_apolar, 0.5, sigma)
    return CubicResult(family=surface, model="monolayer", verdict=verdict, p_value=p,
                       p_value_source="exact chi2_1 of (phi_apolar - 1/2) / sigma",
                       reason=reason, chi2=chi2, log_evidence=log_z,
                       log_evidence_other_prior=log_z, geometry=_geometry(g),
                       packing=packing, phi_apolar=0.5)


def _geometry(g):
    return {"area_over_a2": g.area_over_a2, "euler_characteristic": g.euler_characteristic,
            "genus": g.genus, "film_thickness_limit_over_a": _constants(g.family)[2]}


def _film_mode_fit(surface, obs, sigma, mode):
    """Minimum χ² of one assignment over x in [0, x_lim] and its p-value."""
    top = _constants(surface)[3]
    lo, hi = (0.0, top) if mode == "apolar film" else (1.0 - top, 1.0)
    nearest = min(max(obs.phi_apolar, lo), hi)
    chi2 = ((obs.phi_apolar - nearest) / sigma) ** 2
    # Inside the range the film reproduces φ exactly; outside, the best member is at the
    # edge and the minimum χ² is ½χ²₀ + ½χ²₁ under it.
    p = 1.0 if chi2 == 0.0 else 0.5 * math.erfc(math.sqrt(chi2 / 2.0))
    return chi2, p, (lo, hi)


def _film(surface, obs, sample, sigma, threshold, a_draws, log_z_a, rng):
    g = _cubic_geometry(surface)
    limit = _constants(surface)[2]
    modes, log_zs, log_zs_other = [], [], []
    for mode in FILM_MODES:
        x, dens, log_z = film_x_posterior(surface, obs.phi_apolar, sigma, mode)
        _, _, log_z_other = film_x_posterior(surface, obs.phi_apolar, sigma, mode,
                                             "uniform_phi_film")
        chi2, p, span = _film_mode_fit(surface, obs, sigma, mode)
        log_zs.append(log_z)
        log_zs_other.append(log_z_other)
        modes.append({"assignment": mode, "x": x, "density": dens, "chi2_min": chi2,
                      "p_value": p, "phi_apolar_range": list(span),
                      "reproduces_phi": p >= threshold})
    probs = np.exp(np.array(log_zs) - max(log_zs))
    probs /= probs.sum()
    probs_other = np.exp(np.array(log_zs_other) - max(log_zs_other))
    probs_other /= probs_other.sum()
    for m, prob, prob_other in zip(modes, probs, probs_other):
        x, dens = m.pop("x"), m.pop("density")
        xq = rng.uniform(size=_DRAWS)
        x_draws = np.interp(xq, _cdf(x, dens), x)
        length = x_draws * a_draws
        phi_film = _film_fraction(surface, x_draws)
        m.update({"probability": float(prob), "probability_other_prior": float(prob_other),
                  "L_nm": _length_quantiles(x, dens, obs.a, obs.a_err),
                  "L_over_a": _grid_quantiles(x, dens, "1"),
                  "phi_film": _quantiles(phi_film, "1"),
                  "phi_apolar": _quantiles(_phi_apolar(phi_film, m["assignment"]), "1"),
                  "packing": _film_packing(g, m["assignment"], a_draws, length, phi_film,
                                           sample)})
    best = max(modes, key=lambda m: m["p_value"])
    p = best["p_value"]
    verdict = "consistent" if p >= threshold else "inconsistent"
    if verdict == "consistent":
        reason = (f"a film of half-thickness L within the formula's validity (L/a <= "
                  f"{limit:.4f}) on the {g.name} surface reproduces phi_apolar = "
                  f"{obs.phi_apolar:.4f} as the {best['assignment']} (p = {p:.3g} >= "
                  f"{threshold:g}); the two assignments together cover phi_apolar "
                  f"in (0, 1), so phi alone cannot reject the film: the evidence against "
                  f"the monolayer and the chain reach decide")
    else:
        reason = (f"no film with L/a <= {limit:.4f} on the {g.name} surface reproduces "
                  f"phi_apolar = {obs.phi_apolar:.4f} +/- {sigma:.2g} (best: "
                  f"{best['assignment']}, chi2 = {best['chi2_min']:.2f}, boundary p = "
                  f"{p:.3g} < {threshold:g})")
    dominant = modes[int(np.argmax(probs))]
    log_z = log_z_a + math.log(0.5 * sum(math.exp(v - max(log_zs)) for v in log_zs)) \
        + max(log_zs)
    log_z_other = log_z_a + max(log_zs_other) + math.log(
        0.5 * sum(math.exp(v - max(log_zs_other)) for v in log_zs_other))
    return CubicResult(
        family=surface, model="film", verdict=verdict, p_value=p,
        p_value_source=("1 where the assignment's phi_apolar range holds the measurement, "
                        "else the boundary null 1/2 chi2_0 + 1/2 chi2_1"),
        reason=reason, chi2=best["chi2_min"], log_evidence=log_z,
        log_evidence_other_prior=log_z_other, geometry=_geometry(g),
        packing={**dominant["packing"], "mode": dominant["assignment"]}, modes=modes,
        phi_apolar=dominant["phi_apolar"]["median"],
        L_nm={**dominant["L_nm"], "mode": dominant["assignment"]},
        phi_film={**dominant["phi_film"], "mode": dominant["assignment"]},
        film_thickness_limit_over_a=limit, prior="uniform_L")


def _film_packing(g, mode, a, length, phi_film, sample):
    """Packing of a film: the polar/apolar interface is the film's two faces, each a
    parallel surface of area A₀a² + 2πχL² per cell (Steiner)."""
    face = g.area_over_a2 * a ** 2 + 2.0 * math.pi * g.euler_characteristic * length ** 2
    apolar_fraction = phi_film if mode == "apolar film" else 1.0 - phi_film
    apolar_volume = apolar_fraction * a ** 3
    # Mean distance from the interface across the apolar region: the film's half-thickness
    # for an apolar film (filled from both faces), else the labyrinth volume over its face.
    thickness = length if mode == "apolar film" else apolar_volume / (2.0 * face)
    out = {"L": _quantiles(length, "nm"), "cell_volume": _quantiles(a ** 3, "nm^3"),
           "interface_area_per_cell": _quantiles(2.0 * face, "nm^2"),
           "apolar_volume": _quantiles(apolar_volume, "nm^3"),
           "apolar_thickness": _quantiles(thickness, "nm"), "a": _quantiles(a, "nm")}
    if _chain_data(sample, out):
        l_max = sample.chain_length
        out["area_per_molecule"] = {**_quantiles(2.0 * face * sample.chain_volume /
                                                 apolar_volume, "nm^2"),
                                    "at": "the film faces (the polar/apolar interface)"}
        out["thickness_over_chain_length"] = _quantiles(thickness / l_max, "1")
        ratio = float(np.median(thickness / l_max))
        within = float(np.mean(thickness <= l_max))
        if mode == "apolar film":
            verdict = "yes" if ratio <= 1 else "no"
            text = (f"{verdict}: the film half-thickness L = {ratio:.2f} l_max "
                    f"(P(L <= l_max) = {within:.2f}); chains from each face reach the "
                    f"mid-surface only if L <= l_max")
        else:
            verdict = "yes (on average only)" if ratio <= 1 else "no"
            text = (f"{verdict}: mean apolar thickness in the labyrinths t = {ratio:.2f} "
                    f"l_max (P(t <= l_max) = {within:.2f}); the largest distance is not "
                    f"tabulated for the cubic labyrinths")
        out["chains_fill_apolar_labyrinth"] = {
            "thickness_over_l_max": ratio, "probability_within_l_max": within,
            "verdict": verdict, "statement": text}
    return out


def assess_cubic(sample, surface, threshold=0.05, model_error_phi=0.0, seed=0):
    """Judge one sample under one cubic surface, both structural models.

    Parameters
    ----------
    sample : phasefit.inference.Sample
        Validated sample (a, a_err in nm; c is not used).
    surface : str
        ``"p"``, ``"d"`` or ``"g"``.
    threshold : float
        p-value threshold of the verdicts.
    model_error_phi : float
        Model error on φ_apolar, added in quadrature to φ_err.
    seed : int
        Seed of the posterior draws behind the packing quantiles.

    Returns
    -------
    list of CubicResult
        The monolayer and the film result, in :data:`CUBIC_MODELS` order.
    """
    obs = CubicObservation(sample.a, sample.a_err, sample.phi_apolar, sample.phi_err)
    sigma = math.hypot(obs.phi_err, model_error_phi)
    rng = np.random.default_rng(seed)
    nodes = rng.standard_normal(_DRAWS)
    a_draws = np.abs(obs.a + obs.a_err * nodes)     # a > 0: a_err < a, so rarely folded
    log_z_a = _log_z_a(obs)
    return [_monolayer(surface, obs, sample, sigma, threshold, a_draws, log_z_a),
            _film(surface, obs, sample, sigma, threshold, a_draws, log_z_a, rng)]


def cubic_comparison(results, peak_evidence=None, families=None):
    """The Bayes-factor table across the cubic candidates (surface × model) of one sample.

    Parameters
    ----------
    results : list of CubicResult
        Every cubic result of the sample.
    peak_evidence : dict, optional
        Surface key -> ln peak evidence of its lattice (``assess --peaks``), added to both
        of its models.
    families : dict, optional
        Genus-4 family key -> (name, verdict, ln evidence, ln evidence under the other ω0
        prior), peak evidence included: rows of the same table. Only with peaks, where every
        candidate's evidence is that of the same data (the peaks and φ); without them the
        genus-4 evidence also holds c, which a cubic cell does not have.

    Returns
    -------
    dict or None
        ``candidates`` (per surface and model: ``log_evidence``, ``log10_bayes_factor``
        against the best, ``probability`` under equal prior odds of all candidates, the same
        under the other film prior), ``best``, ``monolayer_vs_film`` (per surface: the Bayes
        factor monolayer : film, the favoured model, Kass & Raftery words, and the factor
        under the other film prior), ``note`` and ``scale``; None without cubic results.
    """
    from .assess import evidence_in_words, ratio_text

    if not results:
        return None
    peaks = peak_evidence or {}
    rows = []
    for r in results:
        extra = float(peaks.get(r.family, 0.0))
        rows.append({"family": r.family, "surface": r.surface.name, "model": r.model,
                     "verdict": r.verdict, "log_evidence": r.log_evidence + extra,
                     "log_evidence_other_prior": r.log_evidence_other_prior + extra})
    for key, (name, verdict, log_z, log_z_other) in (families or {}).items():
        rows.append({"family": key, "surface": name, "model": "omega0 family",
                     "verdict": verdict, "log_evidence": float(log_z),
                     "log_evidence_other_prior": float(log_z_other)})

    def normalise(key):
        logs = np.array([row[key] for row in rows])
        w = np.exp(logs - logs.max())
        return logs, w / w.sum()

    logs, probs = normalise("log_evidence")
    _, probs_other = normalise("log_evidence_other_prior")
    top = int(np.argmax(logs))
    for row, lg, p, p_other in zip(rows, logs, probs, probs_other):
        row.update({"log10_bayes_factor_best_to_this": float((logs[top] - lg) / math.log(10)),
                    "probability": float(p), "probability_other_prior": float(p_other)})
    pairs = []
    for key in dict.fromkeys(r.family for r in results):
        by = {row["model"]: row for row in rows if row["family"] == key}
        if set(by) != set(CUBIC_MODELS):
            continue
        lg = (by["monolayer"]["log_evidence"] - by["film"]["log_evidence"]) / math.log(10)
        lg_other = (by["monolayer"]["log_evidence_other_prior"]
                    - by["film"]["log_evidence_other_prior"]) / math.log(10)
        favoured = "monolayer" if lg >= 0 else "film"
        rejected = by[favoured]["verdict"] == "inconsistent"
        pairs.append({"family": key, "surface": CUBIC_SURFACES[key].name,
                      "log10_bayes_factor_monolayer_film": float(lg),
                      "favoured": favoured, "odds": ratio_text(abs(lg)),
                      "evidence": None if rejected else
                      evidence_in_words(10.0 ** min(abs(lg), 300)),
                      "withheld": (f"the favoured {favoured} model is rejected; no comparison"
                                   if rejected else None),
                      "log10_bayes_factor_other_prior": float(lg_other),
                      "flagged": bool(abs(lg_other - lg) > math.log10(2.0))})
    best = rows[top]
    # The lead among the candidates the data do not reject (None if all are): what a summary
    # names, since the highest evidence may belong to a rejected model.
    live = [row for row in rows if row["verdict"] == "consistent"]
    lead = max(live, key=lambda row: row["log_evidence"]) if live else None
    return {"candidates": rows,
            "best": {"family": best["family"], "surface": best["surface"],
                     "model": best["model"], "probability": best["probability"],
                     "verdict": best["verdict"]},
            "best_consistent": None if lead is None else {
                "family": lead["family"], "surface": lead["surface"], "model": lead["model"],
                "probability": lead["probability"]},
            "monolayer_vs_film": pairs,
            "prior": "equal prior odds of every candidate; film: " + FILM_PRIORS["uniform_L"],
            "other_prior": ("film: " + FILM_PRIORS["uniform_phi_film"]
                            + ("; omega0 families: the other omega0 prior" if families
                               else "")),
            "includes_peak_evidence": bool(peaks),
            "note": ("a and phi alone do not tell P, D and G apart (the monolayer evidences "
                     "are equal; the films differ only through A0 and chi)"
                     if not peaks and len({r.family for r in results}) > 1 else None),
            "scale": "Kass & Raftery 1995"}
