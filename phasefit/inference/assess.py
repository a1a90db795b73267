"""Judge measured samples against the S'-S'' and H'-T families.

For each sample and each family with the sample's symmetry:

1. the exact grid posterior of (ω0, k) with a integrated out (:mod:`phasefit.inference.likelihood`);
2. the goodness of fit: minimum χ² over ω0, a and k (1 degree of freedom: a, c and φ are
   measured, ω0 and a fitted), p-value from the χ² distribution; **consistent** when
   p >= threshold (default 0.05), otherwise **inconsistent**, with the reason in words;
3. emcee sampling of (±ω0, a), walkers started in equal numbers in every mode (branch ×
   assignment) holding more than 1e-3 of the grid posterior, with stretch moves and
   mode-jump moves (:class:`phasefit.inference.likelihood.ModeProposal`), run to 50 autocorrelation times;
   the MCMC mode probabilities and ω0 distribution are compared with the grid's;
4. the packing dimensions of every posterior sample, summarised by 16/50/84 % quantiles,
   including the largest distance from the surface inside the apolar labyrinth (shipped
   distance tables, :mod:`phasefit.mesh.distances`), compared with the chain length.

Lengths are in nm throughout.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.stats import truncnorm

from ..errors import OutOfRangeError
from ..families import get_family
from .likelihood import MODES, FamilyModel, ModeProposal, Observation
from .sampler import run_ensemble

__all__ = ["AssessOptions", "FamilyResult", "SampleAssessment", "assess_sample",
           "assess_family", "VERDICTS", "check_sample", "check_options", "LIMITS"]

VERDICTS = ("consistent", "inconsistent", "not applicable")
_MODE_MIN_MASS = 1e-3


#: The numbers the model represents faithfully (lengths in nm). Outside them the arithmetic
#: overflows or underflows, or the shipped tables (interpolated to ~1e-8 relative) are no
#: longer far more accurate than the measurement, so a verdict would be silently wrong.
LIMITS = {
    "length_nm": (1e-3, 1e6),          # a, c, chain_length: 1 pm to 1 mm
    "c_over_a": (1e-3, 1e3),           # the families span c/a ~0.0014-0.82
    "relative_error_min": 1e-6,        # a_err / a, c_err / c, and phi_err
    "chain_volume_nm3": (1e-9, 1e18),
    "chain_carbons_max": 40,           # Tanford's formulas are for ordinary surfactant chains
    "max_steps_min": 20,               # shorter chains give no autocorrelation time
}


def check_options(options):
    """Raise OutOfRangeError for settings the sampler cannot work with."""
    if options.max_steps < LIMITS["max_steps_min"]:
        raise OutOfRangeError(f"max_steps must be >= {LIMITS['max_steps_min']} (a shorter "
                              f"chain has no measurable autocorrelation time), got "
                              f"{options.max_steps}")
    if options.walkers < 8 or options.walkers % 2:
        raise OutOfRangeError(f"walkers must be even and >= 8, got {options.walkers}")
    if not 0 < options.threshold < 1:
        raise OutOfRangeError(f"threshold must be in (0, 1), got {options.threshold}")


def check_sample(sample):
    """Raise OutOfRangeError (naming the column) for numbers outside :data:`LIMITS`.

    Called at the entry of :func:`assess_sample`, and by the CLI for every row before any
    sampling, so that no row fails late or reaches a traceback.
    """
    lo, hi = LIMITS["length_nm"]
    rel = LIMITS["relative_error_min"]
    for col, value, err in (("a", sample.a, sample.a_err), ("c", sample.c, sample.c_err)):
        if not lo <= value <= hi:
            raise OutOfRangeError(f"column {col!r}: {col} = {value:.3g} nm is outside the "
                                  f"lengths phasefit represents ({lo:g} to {hi:g} nm; "
                                  f"lyotropic cells are ~3-100 nm): check the value and its "
                                  f"unit")
        if not err >= rel * value:
            raise OutOfRangeError(f"column '{col}_err': an error of {err:.3g} nm is below "
                                  f"{rel:g} of {col} = {value:.6g} nm; no lattice constant is "
                                  f"known that precisely, and the model's tables (~1e-8) "
                                  f"would then decide the verdict")
    if not sample.phi_err >= rel:
        raise OutOfRangeError(f"column 'phi_err': an error of {sample.phi_err:.3g} is below "
                              f"{rel:g}, finer than any measured volume fraction and than the "
                              f"model's tables")
    ratio = sample.c / sample.a
    lo_r, hi_r = LIMITS["c_over_a"]
    if not lo_r <= ratio <= hi_r:
        raise OutOfRangeError(f"c/a = {ratio:.3g} is outside the range phasefit represents "
                              f"({lo_r:g} to {hi_r:g}; both families have c/a < 0.83): check "
                              f"a and c")
    if sample.chain_length is not None:
        if not lo <= sample.chain_length <= hi:
            raise OutOfRangeError(f"chain length {sample.chain_length:.3g} nm is outside "
                                  f"{lo:g} to {hi:g} nm")
        vlo, vhi = LIMITS["chain_volume_nm3"]
        if not vlo <= sample.chain_volume <= vhi:
            raise OutOfRangeError(f"chain volume {sample.chain_volume:.3g} nm^3 is outside "
                                  f"{vlo:g} to {vhi:g} nm^3")


@dataclass(frozen=True)
class AssessOptions:
    """Settings of an assessment (the CLI's options map onto these)."""

    threshold: float = 0.05
    walkers: int = 64
    tau_multiple: float = 50.0
    max_steps: int = 20000
    seed: int = 0


@dataclass
class FamilyResult:
    """The judgement of one sample under one family (lengths in nm).

    ``as_dict`` gives the JSON contract; the remaining attributes (``draws``, ``grid``)
    feed the report's tables and plots.
    """

    family: str
    verdict: str
    p_value: float
    reason: str
    omega0: dict
    modes: list
    p_second_apolar: float
    c_over_a: float
    phi_apolar: float
    sigma: float
    packing: dict
    diagnostics: dict
    best_fit: dict
    draws: dict = field(repr=False, default=None)
    chain: np.ndarray = field(repr=False, default=None)
    grid: object = field(repr=False, default=None)

    def as_dict(self):
        return {"family": self.family, "verdict": self.verdict, "p_value": self.p_value,
                "reason": self.reason, "omega0": self.omega0, "modes": self.modes,
                "p_second_apolar": self.p_second_apolar, "c_over_a": self.c_over_a,
                "phi_apolar": self.phi_apolar, "sigma": self.sigma, "packing": self.packing,
                "diagnostics": self.diagnostics, "best_fit": self.best_fit}


@dataclass
class SampleAssessment:
    """All judgements of one sample."""

    sample: object
    results: list
    verdict: str = None
    reason: str = None
    log_evidence: dict = None

    @property
    def bayes_factor_log10(self):
        """log10 of the Bayes factor S'-S'' : H'-T (both families judged), else None."""
        if not self.log_evidence or len(self.log_evidence) < 2:
            return None
        return float((self.log_evidence["ss"] - self.log_evidence["ht"]) / np.log(10))

    def as_dict(self):
        s = self.sample
        d = {"sample": s.sample, "lattice": s.lattice,
             "measured": {"a": s.a, "a_err": s.a_err, "c": s.c, "c_err": s.c_err,
                          "ac_corr": s.ac_corr, "phi_apolar": s.phi_apolar,
                          "phi_err": s.phi_err, "phi_given": s.phi_given}}
        if self.verdict is not None:
            d["verdict"], d["reason"] = self.verdict, self.reason
        d["results"] = [r.as_dict() for r in self.results]
        lg = self.bayes_factor_log10
        if lg is not None:
            d["bayes_factor_ss_ht"] = 10.0 ** lg if abs(lg) < 300 else None
            d["log10_bayes_factor_ss_ht"] = lg
        return d


def _quantiles(values, unit):
    q16, q50, q84 = np.percentile(values, [16, 50, 84])
    return {"median": float(q50), "q16": float(q16), "q84": float(q84), "unit": unit}


def _observation(sample):
    return Observation(a=sample.a, a_err=sample.a_err, c=sample.c, c_err=sample.c_err,
                       ac_corr=sample.ac_corr, phi_apolar=sample.phi_apolar,
                       phi_err=sample.phi_err)


def _reason(model, fit, threshold, name):
    r, r_err = model.obs.c_over_a
    p = fit["p_value"]
    stats = f"best-fit chi2 = {fit['chi2']:.2f} (1 d.o.f.), p = {p:.3g}"
    excess = (r - model.c_over_a_max) / r_err
    if p >= threshold:
        note = (f"; note: the measured c/a = {r:.4f} +/- {r_err:.4f} lies {excess:.1f} standard "
                f"errors above the {name} maximum {model.c_over_a_max:.4f}, within what the "
                f"threshold allows") if excess > 1 else ""
        return (f"a {name} member fits a, c and phi_apolar together: {stats} >= "
                f"{threshold:g}{note}")
    if excess > 1:
        return (f"measured c/a = {r:.4f} +/- {r_err:.4f} exceeds the {name} maximum "
                f"{model.c_over_a_max:.4f} by {excess:.1f} standard errors: no {name} minimal "
                f"surface is this elongated ({stats})")
    part = "phi_apolar" if fit["chi2_phi"] > fit["chi2_lattice"] else "c/a"
    return (f"no {name} member matches c/a and phi_apolar together: {stats} < {threshold:g}; "
            f"the misfit is mostly in {part} (chi2 {fit['chi2_lattice']:.2f} from a and c, "
            f"{fit['chi2_phi']:.2f} from phi)")


def _occupied_modes(probs):
    return [m for m in MODES if probs[m] > _MODE_MIN_MASS] or [max(probs, key=probs.get)]


def _initial_walkers(model, grid, modes, walkers, rng):
    counts = np.full(len(modes), walkers // len(modes))
    counts[: walkers - counts.sum()] += 1
    rows = []
    for mode, count in zip(modes, counts):
        omega0 = grid.sample(mode, count, rng)
        mean, sd = model.conditional_a(omega0)
        # a from its conditional truncated to the prior (clipping would pile walkers onto the
        # prior's edge and leave emcee a degenerate ensemble when the fit wants a far away).
        a = truncnorm.rvs((model.a_min - mean) / sd, (model.a_max - mean) / sd, loc=mean,
                          scale=sd, random_state=rng)
        sign = 1.0 if mode[1] == "second" else -1.0
        rows.append(np.column_stack([sign * omega0, a]))
    return np.vstack(rows)


def _largest_distance(family, omega0, k):
    """Largest distance to the surface inside the apolar labyrinth, in units of a (NaN where
    ω0 is outside the shipped distance table)."""
    from ..mesh import load_distance_table

    table = load_distance_table(family)
    inside = (omega0 >= table.omega0_min) & (omega0 <= table.omega0_max)
    out = np.full(omega0.shape, np.nan)
    if inside.any():
        w = omega0[inside]
        out[inside] = np.where(k[inside] == 1, table("max_second", w), table("max_first", w))
    return out


def _chain_statement(thickness, reach, l_max):
    """Can chains of fully extended length l_max fill the apolar labyrinth?"""
    t_ratio = float(np.median(thickness / l_max))
    p_mean = float(np.mean(thickness <= l_max))
    result = {"mean_thickness_over_l_max": t_ratio, "probability_mean_thickness_within_l_max": p_mean}
    covered = np.isfinite(reach)
    if covered.mean() <= 0.5:
        result["verdict"] = "yes (on average only)" if t_ratio <= 1 else "no"
        result["statement"] = (
            f"{result['verdict']}: mean apolar thickness t = {t_ratio:.2f} l_max; the largest "
            f"distance inside the labyrinth is tabulated only for omega0 in [0.01, 0.99], which "
            f"the posterior mostly lies outside")
        return result
    r_ratio = float(np.median(reach[covered] / l_max))
    p_reach = float(np.mean(reach[covered] <= l_max))
    result.update({"max_distance_over_l_max": r_ratio, "probability_max_distance_within_l_max": p_reach})
    if r_ratio <= 1:
        result["verdict"] = "yes"
        text = (f"every point of the apolar labyrinth lies within l_max of the interface: its "
                f"largest distance from the surface is {r_ratio:.2f} l_max")
    elif t_ratio <= 1:
        result["verdict"] = "only on average"
        text = (f"on average the chains are long enough (mean thickness t = {t_ratio:.2f} l_max), "
                f"but the farthest point of the apolar labyrinth is {r_ratio:.2f} l_max from the "
                f"interface: filling it needs chains stretched beyond l_max or a non-uniform "
                f"interface")
    else:
        result["verdict"] = "no"
        text = (f"even the mean apolar thickness t = {t_ratio:.2f} l_max exceeds the fully "
                f"extended chain length (largest distance {r_ratio:.2f} l_max)")
    result["statement"] = (f"{result['verdict']}: {text} (P(largest distance <= l_max) = "
                           f"{p_reach:.2f}; minimal-surface interface, largest distance from "
                           f"the shipped distance tables)")
    return result


def _packing(family, omega0, a, k, model, sample):
    fam = get_family(family)
    ratio = model.c_over_a(omega0)
    c = a * ratio
    volume = a * a * c * (1.0 if fam.n == 4 else np.sqrt(3.0) / 2.0)
    area = model.sigma(omega0) * volume ** (2.0 / 3.0)
    phi_second = model.phi_second(omega0)
    phi_apolar = np.where(k == 1, phi_second, 1.0 - phi_second)
    thickness = phi_apolar * volume / area
    reach = _largest_distance(family, omega0, k) * a          # nm; NaN outside the table
    out = {
        "cell_volume": _quantiles(volume, "nm^3"),
        "interface_area_per_cell": _quantiles(area, "nm^2"),
        "volume_first_labyrinth": {**_quantiles((1 - phi_second) * volume, "nm^3"),
                                   "labyrinth": fam.labyrinths[0]},
        "volume_second_labyrinth": {**_quantiles(phi_second * volume, "nm^3"),
                                    "labyrinth": fam.labyrinths[1]},
        "apolar_volume": _quantiles(phi_apolar * volume, "nm^3"),
        "apolar_thickness": _quantiles(thickness, "nm"),
        "c": _quantiles(c, "nm"),
        "a": _quantiles(a, "nm"),
    }
    covered = np.isfinite(reach)
    if covered.mean() > 0.5:
        out["max_distance_apolar"] = {**_quantiles(reach[covered], "nm"),
                                      "posterior_fraction_covered": float(covered.mean())}
    if sample.chain_volume is not None:
        ratio_l = thickness / sample.chain_length
        out["chain_volume"] = {"value": sample.chain_volume, "unit": "nm^3",
                               "source": sample.chain_source}
        out["chain_length_max"] = {"value": sample.chain_length, "unit": "nm",
                                   "source": sample.chain_source}
        out["area_per_molecule"] = _quantiles(sample.chain_volume / thickness, "nm^2")
        out["thickness_over_chain_length"] = _quantiles(ratio_l, "1")
        out["chains_fill_apolar_labyrinth"] = _chain_statement(
            thickness, reach, sample.chain_length)
    return out


def assess_family(sample, family, options=AssessOptions(), seed=None):
    """Judge one sample under one family.

    Parameters
    ----------
    sample : phasefit.inference.samples.Sample
        Validated sample (lengths in nm).
    family : str
        Family key.
    options : AssessOptions
        Threshold, walkers, convergence settings.
    seed : int, optional
        Seed of this run (default ``options.seed``).

    Returns
    -------
    FamilyResult
    """
    fam = get_family(family)
    seed = options.seed if seed is None else seed
    rng = np.random.default_rng(seed)
    model = FamilyModel(fam.key, _observation(sample))
    grid = model.grid_posterior()
    probs_grid = grid.mode_probabilities()
    fit = model.best_fit()
    verdict = "consistent" if fit["p_value"] >= options.threshold else "inconsistent"
    reason = _reason(model, fit, options.threshold, fam.name)

    peak = model.omega0_peak
    modes_used = _occupied_modes(probs_grid)
    init = _initial_walkers(model, grid, modes_used, options.walkers, rng)
    run = run_ensemble(model.log_probability, init, seed=int(rng.integers(2 ** 31)),
                       proposal=ModeProposal(model, grid, modes_used),
                       tau_multiple=options.tau_multiple, max_steps=options.max_steps)
    thin = max(1, int(np.max(run.tau) / 2))
    flat = run.flat(thin)
    omega0, a = np.abs(flat[:, 0]), flat[:, 1]
    k = (flat[:, 0] > 0).astype(int)
    branch = np.where(omega0 >= peak, "right", "left")

    modes, worst = [], 0.0
    for br, lab in MODES:
        sel = (branch == br) & (k == (1 if lab == "second" else 0))
        p_mcmc = float(np.mean(sel))
        worst = max(worst, abs(p_mcmc - probs_grid[(br, lab)]))
        modes.append({"branch": br, "apolar_labyrinth": lab, "probability": p_mcmc,
                      "probability_grid": probs_grid[(br, lab)],
                      "omega0_median": float(np.median(omega0[sel])) if sel.any() else None})
    sorted_w = np.sort(omega0)
    ecdf = np.arange(1, len(sorted_w) + 1) / len(sorted_w)
    ks = float(np.max(np.abs(ecdf - grid.omega0_cdf(sorted_w))))
    worst = max(worst, ks)

    ratio = model.c_over_a(omega0)
    phi_pred = model.phi_apolar(omega0, k)
    diagnostics = {
        "tau": {"x_signed_omega0": float(run.tau[0]), "a": float(run.tau[1])},
        "acceptance": run.acceptance,
        "n_samples": int(len(flat)),
        "n_walkers": int(run.chain.shape[1]),
        "n_steps": int(run.steps),
        "burn_in": int(run.burn_in),
        "thin": thin,
        "converged": run.converged,
        "tau_multiple": run.tau_multiple,
        "grid_max_abs_diff": worst,
        "grid_agreement": "ok" if worst <= 0.02 else "poor: prefer the grid's mode probabilities",
        "grid_ks_omega0": ks,
        "seed": seed,
    }
    dominant = max(modes, key=lambda m: m["probability"])
    sel = (branch == dominant["branch"]) & (k == (1 if dominant["apolar_labyrinth"] == "second" else 0))
    omega0_summary = _quantiles(omega0, "1")
    omega0_summary["dominant_mode"] = {**_quantiles(omega0[sel], "1"),
                                       "branch": dominant["branch"],
                                       "apolar_labyrinth": dominant["apolar_labyrinth"],
                                       "probability": dominant["probability"]}
    return FamilyResult(
        family=fam.key, verdict=verdict, p_value=fit["p_value"], reason=reason,
        omega0=omega0_summary, modes=modes,
        p_second_apolar=float(np.mean(k == 1)),
        c_over_a=float(np.median(ratio)), phi_apolar=float(np.median(phi_pred)),
        sigma=float(np.median(model.sigma(omega0))),
        packing=_packing(fam.key, omega0, a, k, model, sample), diagnostics=diagnostics,
        best_fit=fit, draws={"omega0": omega0, "a": a, "k": k, "branch": branch},
        chain=run.chain, grid=grid)


def assess_sample(sample, options=AssessOptions(), seed=None):
    """Judge one sample under every family with its symmetry.

    Returns
    -------
    SampleAssessment
        ``verdict = "not applicable"`` with a reason when neither family has the lattice's
        symmetry; otherwise one :class:`FamilyResult` per family and, for ``unknown``
        lattices, the evidence of both (Bayes factor).
    """
    check_options(options)
    if not sample.applicable:
        return SampleAssessment(
            sample=sample, results=[], verdict="not applicable",
            reason=(f"neither family has this symmetry (lattice "
                    f"{sample.lattice!r}; S'-S'' is tetragonal P4/mmm, H'-T hexagonal P6/mmm)"))
    check_sample(sample)
    seed = options.seed if seed is None else seed
    children = np.random.SeedSequence(seed).spawn(len(sample.families))
    results, log_z = [], {}
    for family, child in zip(sample.families, children):
        res = assess_family(sample, family, options, seed=int(child.generate_state(1)[0]))
        results.append(res)
        log_z[family] = res.grid.log_evidence
    return SampleAssessment(sample=sample, results=results,
                            log_evidence=log_z if len(results) == 2 else None)
