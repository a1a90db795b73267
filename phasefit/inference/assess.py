"""Judge measured samples against the S'-S'' and H'-T families.

For each sample and each family with the sample's symmetry:

1. the exact grid posterior of (ω0, k) with a integrated out (:mod:`phasefit.inference.likelihood`);
2. the goodness of fit: minimum χ² over ω0, a and k, its p-value calibrated by a parametric
   bootstrap from the best-fit member (:mod:`phasefit.inference.calibration`; the χ²₁ value
   is kept beside it); **consistent** when p >= threshold (default 0.05), otherwise
   **inconsistent**, with the reason in words;
3. emcee sampling of (±ω0, a), walkers started in equal numbers in every mode (branch ×
   assignment) holding more than 1e-3 of the grid posterior, with stretch moves and
   mode-jump moves (:class:`phasefit.inference.likelihood.ModeProposal`), run to 50
   autocorrelation times;
   the MCMC mode probabilities and ω0 distribution are compared with the grid's;
4. per mode (branch × assignment) holding >= 1 % of the grid posterior: its probability
   (exact grid; the MCMC's beside it), ω0 quantiles (grid), predicted c/a, φ_apolar, σ and
   the packing dimensions, from draws of the grid posterior restricted to the mode,
   summarised by 16/50/84 % quantiles, including the largest distance from the surface
   inside the apolar labyrinth (shipped distance tables, :mod:`phasefit.mesh.distances`),
   compared with the chain length. An assignment whose posterior runs as one bump through
   the c/a maximum (no valley deeper than a factor 2, :data:`ACROSS_MAXIMUM_VALLEY`) is one
   mode, ``branch = "across"`` (``modes_across_maximum``), with P(right branch) and its own
   interval and packing; its two halves are not reported as modes of their own. The pooled
   summaries (``omega0``, ``packing``, ...) are labelled as a mixture when more than one
   mode is reported;
5. the prior sensitivity: the mode probabilities (and, for two families, the Bayes factor)
   under the other ω0 prior, flagged when a mode probability moves by more than 0.1 (or the
   Bayes factor by more than a factor 2); for two families also the Bayes factor's range over
   the priors of :data:`PRIOR_TEXT` (the grid posterior reweighted) and the evidence words at
   the weakest of them;
6. for a consistent family, the other candidates that pass the threshold too
   (:func:`also_consistent`: other modes by their own minimum χ², the other family judged on
   the sample by its calibrated p), so that CONSISTENT is not read as unique;
7. what to measure next when the two leading candidates are not decided: the error at which
   a simulated repeat measurement decides against every other candidate in 90 % of cases
   (:mod:`phasefit.inference.next_measurement`).

Lengths are in nm throughout.
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import OutOfRangeError
from scipy.special import chdtrc

from ..families import get_family
from .calibration import bootstrap_p_value
from .cubic_model import assess_cubic, cubic_comparison
from .next_measurement import next_measurement
from .likelihood import (A_PRIOR_RANGE_NM, BAYES_FACTOR_PRIORS, MODES, OMEGA0_PRIORS,
                         FamilyModel, ModeProposal, Observation, evidence_in_words)
from .mcmc import run_ensemble
from .samples_csv import LYOTROPIC_CELL_NM

__all__ = ["AssessOptions", "FamilyResult", "SampleAssessment", "assess_sample",
           "assess_family", "VERDICTS", "check_sample", "check_options", "LIMITS",
           "evidence_in_words", "ratio_text", "value_with_error", "p_value_text",
           "number_beside_threshold",
           "REPORTED_MODE_MASS", "ACROSS_MAXIMUM_VALLEY", "PRIOR_SHIFT_FLAG",
           "BAYES_FACTOR_SHIFT_FLAG", "PRIOR_TEXT", "PRIOR_DEFINITIONS", "also_consistent",
           "mode_chi2"]

VERDICTS = ("consistent", "inconsistent", "not applicable")
_MODE_MIN_MASS = 1e-3
#: Grid probability from which a mode gets its own results.
REPORTED_MODE_MASS = 0.01
#: Prior sensitivity under the other ω0 prior is flagged above these changes: a mode
#: probability shifted by more than 0.1, or the Bayes factor changed by more than a factor 2.
PRIOR_SHIFT_FLAG = 0.1
BAYES_FACTOR_SHIFT_FLAG = 2.0
#: The ω0 priors over which the Bayes factor's range is stated, as named in the text.
PRIOR_TEXT = {"uniform": "uniform omega0", "logit": "logit omega0", "phi_apolar": "phi_apolar",
              "c_over_a": "c/a"}
#: Their definitions, as written into the JSON (normalised over ω0 in [1e-4, 0.9999]).
PRIOR_DEFINITIONS = {
    "uniform": "uniform in omega0",
    "logit": "uniform in logit(omega0)",
    "phi_apolar": "uniform in phi_apolar: |dphi/domega0| / (its integral), the same for both "
                  "apolar labyrinths (k = 0, 1 each 1/2)",
    "c_over_a": "uniform in c/a on each branch: |d(c/a)/domega0| / (its integral), each "
                "branch weighted by its span of c/a"}
#: An assignment whose density at the c/a maximum is at least this fraction of the lower of
#: its two branches' highest densities (no valley deeper than a factor 2 between them) is one
#: mode across the maximum (``branch = "across"``), reported with P(right branch), not as a
#: left and a right mode.
ACROSS_MAXIMUM_VALLEY = 0.5
#: Posterior draws per reported mode (from the exact grid) for its packing quantiles.
_MODE_DRAWS = 4000


#: Ratios up to this are written out ("22.4 : 1"), larger ones as powers of ten.
_PLAIN_RATIO_MAX = 1000.0


def value_with_error(value, err, pm="+/-"):
    """``"1.300000 +/- 0.000056"``: the error to two significant digits and the value to the
    same decimal place, so that neither prints as a rounded zero."""
    if not (np.isfinite(err) and err > 0):
        return f"{value:.6g} {pm} {err:.2g}"
    decimals = max(0, 1 - int(np.floor(np.log10(err))))
    return f"{value:.{decimals}f} {pm} {err:.{decimals}f}"


def p_value_text(calib, threshold, pm="+/-"):
    """The calibrated p in words, ``"p = 0.04995 +/- 0.007"``, with as many digits as it takes
    to show on which side of ``threshold`` p lies (0.04995 is not printed as 0.05 beside an
    inconsistent verdict at 0.05); an upper bound when no simulation reached the χ²."""
    if calib["n_exceeding"] == 0:
        return f"p < {1.0 / (calib['n_simulations'] + 1):.2g}"
    return f"p = {number_beside_threshold(calib['p_value'], threshold)} {pm} " \
        f"{calib['mc_error']:.1g}"


def number_beside_threshold(value, threshold, digits=3):
    """``value`` with at least ``digits`` significant digits and as many more as it takes to
    show on which side of ``threshold`` it lies (0.04995 is not printed as 0.05 when it is
    compared with 0.05)."""
    while digits < 17 and (float(f"{value:.{digits}g}") >= threshold) != (value >= threshold):
        digits += 1
    return f"{value:.{digits}g}"


def _ratio_number(log10_ratio):
    """A ratio >= 1 without its ``: 1``: ``"4.46"``, ``"10^12.35"`` above 1000."""
    return ratio_text(log10_ratio).removesuffix(" : 1")


def ratio_text(log10_ratio):
    """A ratio >= 1 given by its log10, as text: ``"22.4 : 1"`` up to 1000, above it
    ``"10^12.35 : 1"`` (a float would print 1e+300 for every ratio beyond its range)."""
    if log10_ratio < np.log10(_PLAIN_RATIO_MAX):
        return f"{10.0 ** log10_ratio:.3g} : 1"
    return f"10^{log10_ratio:.2f} : 1"


#: The numbers the model represents faithfully (lengths in nm). Outside them the arithmetic
#: overflows or underflows, or the shipped tables (interpolated to ~1e-8 relative) are no
#: longer far more accurate than the measurement, so a verdict would be silently wrong.
LIMITS = {
    # a, c, chain_length: 1 pm to 1 mm; the prior on a spans the same range, so that every
    # accepted cell lies inside it.
    "length_nm": A_PRIOR_RANGE_NM,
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
    sampling, so that no row fails late or reaches a traceback. With peak cells (``assess
    --peaks``) each family's own cell is checked.
    """
    if sample.peak_cells:
        for family in (*sample.families, *sample.surfaces):
            try:
                check_sample(sample.for_family(family))
            except OutOfRangeError as exc:
                raise OutOfRangeError(f"cell indexed from the peaks as "
                                      f"{sample.peak_cells[family]['lattice']}: {exc}") from None
        return
    if sample.a is None:        # a row whose cell was to come from peaks
        if sample.families or sample.surfaces:
            raise OutOfRangeError("no a, a_err, c, c_err given and no cell from peaks")
        return                  # not applicable: nothing is judged
    lo, hi = LIMITS["length_nm"]
    rel = LIMITS["relative_error_min"]
    cell = (("a", sample.a, sample.a_err),) + (
        (("c", sample.c, sample.c_err),) if sample.c is not None else ())
    for col, value, err in cell:
        if not lo <= value <= hi:
            lyo = LYOTROPIC_CELL_NM
            raise OutOfRangeError(f"column {col!r}: {col} = {value:.3g} nm is outside the "
                                  f"lengths phasefit represents ({lo:g} to {hi:g} nm; "
                                  f"lyotropic cells are {lyo[0]:g}-{lyo[1]:g} nm): check the "
                                  f"value and its unit")
        if not err >= rel * value:
            raise OutOfRangeError(f"column '{col}_err': an error of {err:.3g} nm is below "
                                  f"{rel:g} of {col} = {value:.6g} nm; no lattice constant is "
                                  f"known that precisely, and the model's tables (~1e-8) "
                                  f"would then decide the verdict")
    if not sample.phi_err >= rel:
        raise OutOfRangeError(f"column 'phi_err': an error of {sample.phi_err:.3g} is below "
                              f"{rel:g}, finer than any measured volume fraction and than the "
                              f"model's tables")
    ratio = 1.0 if sample.c is None else sample.c / sample.a
    lo_r, hi_r = LIMITS["c_over_a"]
    if sample.families and not lo_r <= ratio <= hi_r:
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
    omega0_prior: str = "uniform"
    model_error_c_over_a: float = 0.0
    model_error_phi: float = 0.0
    calibration_sims: int = 1000

    def __post_init__(self):
        if self.omega0_prior not in OMEGA0_PRIORS:
            raise ValueError(f"omega0_prior must be one of {OMEGA0_PRIORS}")
        if not (self.model_error_c_over_a >= 0 and self.model_error_phi >= 0):
            raise ValueError("model errors must be >= 0")
        if self.calibration_sims < 1:
            raise ValueError("calibration_sims must be >= 1")


@dataclass
class FamilyResult:
    """The judgement of one sample under one family (lengths in nm).

    ``as_dict`` gives the JSON contract; the remaining attributes (``draws``, ``grid``)
    feed the report's tables and plots, and ``chain`` (``(steps, walkers, 2)``: x = ±ω0,
    a in nm) with ``log_prob`` (``(steps, walkers)``) its chain files.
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
    p_value_chi2: float = None
    p_value_calibration: dict = None
    omega0_prior: str = "uniform"
    model_error: dict = None
    prior_sensitivity: dict = None
    pooled_summary: str = None
    cell_from_peaks: dict = None
    modes_across: list = field(default_factory=list)
    also_consistent: list = None
    mode_fits: dict = field(repr=False, default=None)
    log_evidence_priors: dict = field(repr=False, default=None)
    draws: dict = field(repr=False, default=None)
    chain: np.ndarray = field(repr=False, default=None)
    log_prob: np.ndarray = field(repr=False, default=None)
    grid: object = field(repr=False, default=None)

    def as_dict(self):
        return {"family": self.family, "verdict": self.verdict, "p_value": self.p_value,
                "reason": self.reason, "omega0": self.omega0, "modes": self.modes,
                "p_second_apolar": self.p_second_apolar, "c_over_a": self.c_over_a,
                "phi_apolar": self.phi_apolar, "sigma": self.sigma, "packing": self.packing,
                "diagnostics": self.diagnostics, "best_fit": self.best_fit,
                "p_value_chi2": self.p_value_chi2,
                "p_value_calibration": self.p_value_calibration,
                "omega0_prior": self.omega0_prior, "model_error": self.model_error,
                "prior_sensitivity": self.prior_sensitivity,
                "pooled_summary": self.pooled_summary,
                "mode_odds": self.mode_odds,
                "modes_across_maximum": self.modes_across,
                "conditional_on_rejected_model": self.verdict == "inconsistent",
                "also_consistent": self.also_consistent,
                **({"cell_from_peaks": self.cell_from_peaks} if self.cell_from_peaks else {})}

    @property
    def mode_odds(self):
        """Odds of the two most probable reported modes, in words (Kass & Raftery), or None
        for a single mode."""
        top = self.reported_modes[:2]
        if len(top) < 2:
            return None
        odds = top[0]["probability"] / top[1]["probability"]
        return {"modes": [f"{m['branch']}/{m['labyrinth']}" for m in top], "odds": odds,
                "evidence": evidence_in_words(odds), "scale": "Kass & Raftery 1995"}

    @property
    def reported_modes(self):
        """The modes holding >= 1 % (grid), most probable first: a mode across the c/a
        maximum (:attr:`modes_across`) in place of its two halves."""
        return sorted([m for m in self.modes if m["reported"]] + list(self.modes_across),
                      key=lambda m: -m["probability"])


@dataclass
class SampleAssessment:
    """All judgements of one sample."""

    sample: object
    results: list
    verdict: str = None
    reason: str = None
    log_evidence: dict = None
    log_evidence_other_prior: dict = None
    omega0_prior: str = "uniform"
    next_measurement: dict = None
    log_evidence_priors: dict = None
    #: The cubic surfaces' results (:class:`phasefit.inference.cubic_model.CubicResult`,
    #: a monolayer and a film per surface) and their Bayes-factor table.
    cubic_results: list = field(default_factory=list)
    cubic_comparison: dict = None

    @property
    def bayes_factor_log10(self):
        """log10 of the Bayes factor S'-S'' : H'-T (both families judged), else None."""
        if not self.log_evidence or len(self.log_evidence) < 2:
            return None
        return float((self.log_evidence["ss"] - self.log_evidence["ht"]) / np.log(10))

    @property
    def bayes_factor_statement(self):
        """The Bayes factor in words, or why there are none (both families judged), else
        None.

        Returns
        -------
        dict
            ``favoured`` (family name), ``odds`` (text, e.g. ``"10^12.35 : 1"``),
            ``evidence`` (Kass & Raftery words, or None) and ``withheld`` (None, or why no
            words are given: a Bayes factor only ranks the families, so when the favoured
            one is rejected by the data it says nothing about the sample).
        """
        lg = self.bayes_factor_log10
        if lg is None:
            return None
        favoured = "ss" if lg > 0 else "ht"
        other = "ht" if favoured == "ss" else "ss"
        rejected = {r.family for r in self.results if r.verdict == "inconsistent"}
        name = get_family(favoured).name
        withheld = None
        if rejected >= {"ss", "ht"}:
            withheld = "both families are rejected; no comparison"
        elif favoured in rejected:
            withheld = (f"the favoured family, {name}, is rejected while "
                        f"{get_family(other).name} is consistent; no comparison")
        return {"favoured": name, "odds": ratio_text(abs(lg)),
                "evidence": None if withheld else evidence_in_words(10.0 ** min(abs(lg), 300)),
                "withheld": withheld}

    @property
    def bayes_factor_other_prior(self):
        """The Bayes factor under the other ω0 prior, and whether it moved by > ×2."""
        lg = self.bayes_factor_log10
        other = self.log_evidence_other_prior
        if lg is None or not other:
            return None
        lg_other = float((other["ss"] - other["ht"]) / np.log(10))
        return {"prior": _other_prior(self.omega0_prior), "log10_bayes_factor_ss_ht": lg_other,
                "ratio_to_chosen_prior": 10.0 ** (lg_other - lg),
                "flagged": bool(abs(lg_other - lg) > np.log10(BAYES_FACTOR_SHIFT_FLAG))}

    @property
    def bayes_factor_prior_range(self):
        """The Bayes factor under each prior of :data:`PRIOR_TEXT` (both families judged),
        its range and the evidence words at the weakest, else None.

        Returns
        -------
        dict
            ``min``, ``max`` (Bayes factor S'-S'' : H'-T; None beyond 10^±300),
            ``log10_min``, ``log10_max``, ``priors`` (prior -> Bayes factor),
            ``log10_priors``, ``chosen_prior``, ``weakest_prior`` (the one least in favour
            of the family the chosen prior favours), ``evidence_at_weakest`` (Kass & Raftery
            words for that family under it, or why there are none), ``short`` (those words in
            brief for the overview table; None when they are the chosen prior's or withheld),
            ``statement`` (the terminal line),
            ``definitions`` and ``source``.
        """
        lg = self.bayes_factor_log10
        z = self.log_evidence_priors
        if lg is None or not z:
            return None
        logs = {p: float((z["ss"][p] - z["ht"][p]) / np.log(10)) for p in BAYES_FACTOR_PRIORS}
        sign = 1.0 if lg >= 0 else -1.0
        weakest = min(logs, key=lambda p: sign * logs[p])
        st = self.bayes_factor_statement
        other = get_family("ht" if sign > 0 else "ss").name
        # The range in the direction of the favoured family ("2.93-4.62 : 1 for S'-S''").
        low, high = min(sign * v for v in logs.values()), max(sign * v for v in logs.values())
        names = ", ".join(PRIOR_TEXT[p] for p in BAYES_FACTOR_PRIORS)
        head = (f"Bayes factor {ratio_text(abs(lg))} for {st['favoured']} "
                f"({PRIOR_TEXT[self.omega0_prior]})")
        if st["withheld"]:
            words, short = f"none: {st['withheld']}", None
            tail = f"no evidence words ({st['withheld']})"
        elif low > 0:
            words = f"{evidence_in_words(10.0 ** min(low, 300))} for {st['favoured']}"
            level = words.removesuffix(f" for {st['favoured']}")
            tail = f"{level} at the weakest ({PRIOR_TEXT[weakest]})"
            short = (None if level == st["evidence"] else
                     f"{level} under the {PRIOR_TEXT[weakest]} prior")
        else:
            words = f"none: the {PRIOR_TEXT[weakest]} prior favours {other}"
            short = f"reversed under the {PRIOR_TEXT[weakest]} prior"
            tail = f"no evidence at the weakest: the {PRIOR_TEXT[weakest]} prior reverses it"
        span = (f"{_ratio_number(low)}-{_ratio_number(high)} : 1 for {st['favoured']}"
                if low > 0 else f"from {ratio_text(-low)} for {other} to "
                f"{ratio_text(high)} for {st['favoured']}")

        def ratio(x):
            return 10.0 ** x if abs(x) < 300 else None

        return {"min": ratio(min(logs.values())), "max": ratio(max(logs.values())),
                "log10_min": min(logs.values()), "log10_max": max(logs.values()),
                "priors": {p: ratio(v) for p, v in logs.items()}, "log10_priors": logs,
                "chosen_prior": self.omega0_prior, "weakest_prior": weakest,
                "evidence_at_weakest": words, "short": short,
                "statement": f"{head}; {span} over the priors {names}: {tail}",
                "definitions": dict(PRIOR_DEFINITIONS),
                "source": "exact grid posterior reweighted to each prior"}

    def as_dict(self):
        s = self.sample
        d = {"sample": s.sample, "lattice": s.lattice, "notes": list(s.notes),
             "measured": {"a": s.a, "a_err": s.a_err, "c": s.c, "c_err": s.c_err,
                          "ac_corr": s.ac_corr, "phi_apolar": s.phi_apolar,
                          "phi_err": s.phi_err, "phi_given": s.phi_given}}
        if s.peak_cells:
            d["measured"]["cell_source"] = (
                f"peaks ({s.peaks_source}): each family's own indexed cell, in "
                f"results[].cell_from_peaks; the Bayes factor includes the peak evidence; "
                f"the CSV's a, a_err, c, c_err, ac_corr are not used")
        if self.verdict is not None:
            d["verdict"], d["reason"] = self.verdict, self.reason
        # The cubic surfaces' results beside the genus-4 ones, not among them: a reader of
        # `results` meets the keys it knows for every entry.
        d["results"] = [r.as_dict() for r in self.results]
        if self.cubic_results:
            d["cubic_results"] = [r.as_dict() for r in self.cubic_results]
        if self.cubic_comparison is not None:
            d["cubic_comparison"] = self.cubic_comparison
        lg = self.bayes_factor_log10
        if lg is not None:
            d["bayes_factor_ss_ht"] = 10.0 ** lg if abs(lg) < 300 else None
            d["log10_bayes_factor_ss_ht"] = lg
            st = self.bayes_factor_statement
            d["bayes_factor_evidence"] = (f"none: {st['withheld']}" if st["withheld"] else
                                          f"{st['evidence']} for {st['favoured']}")
            d["bayes_factor_odds"] = f"{st['odds']} for {st['favoured']}"
            d["bayes_factor_withheld"] = st["withheld"]
            d["bayes_factor_scale"] = "Kass & Raftery 1995"
            d["bayes_factor_other_prior"] = self.bayes_factor_other_prior
            d["bayes_factor_prior_range"] = self.bayes_factor_prior_range
        if self.results or self.cubic_results:
            d["next_measurement"] = self.next_measurement
        return d


def _other_prior(prior):
    return [p for p in OMEGA0_PRIORS if p != prior][0]


def _quantiles(values, unit):
    """16/50/84 % quantiles of posterior draws, with their Monte Carlo error.

    ``mc_error`` is the largest standard error of the three sample quantiles, estimated
    without a density: for a quantile q of n draws the rank of the sample quantile has
    binomial spread sqrt(q (1 − q) n), so half the distance between the sample quantiles at
    q ± sqrt(q (1 − q) / n) is one standard error (Hogg, McKean & Craig, order statistics).
    """
    values = np.asarray(values, dtype=float)
    levels = np.array([0.16, 0.5, 0.84])
    half = np.sqrt(levels * (1.0 - levels) / max(len(values), 1))
    q = np.percentile(values, 100.0 * np.concatenate([levels, np.clip(levels - half, 0, 1),
                                                      np.clip(levels + half, 0, 1)]))
    q16, q50, q84 = q[:3]
    mc_error = float(np.max(0.5 * (q[6:] - q[3:6])))
    return {"median": float(q50), "q16": float(q16), "q84": float(q84), "unit": unit,
            "mc_error": mc_error}


def _observation(sample):
    return Observation(a=sample.a, a_err=sample.a_err, c=sample.c, c_err=sample.c_err,
                       ac_corr=sample.ac_corr, phi_apolar=sample.phi_apolar,
                       phi_err=sample.phi_err)


def _reason(model, fit, threshold, name, calib):
    r, r_err = model.obs.c_over_a
    p = calib["p_value"]
    stats = (f"best-fit chi2 = {fit['chi2']:.2f}, calibrated {p_value_text(calib, threshold)} "
             f"({calib['n_simulations']} bootstrap simulations; chi2_1 p = "
             f"{fit['p_value']:.3g})")
    excess = (r - model.c_over_a_max) / r_err
    close = ("; p is within 2 Monte Carlo errors of the threshold: more simulations "
             "(--calibration-sims) would sharpen the verdict"
             if abs(p - threshold) < 2 * calib["mc_error"] else "")
    # The best fit on a table end: members beyond the range are not in the model (nor in the
    # bootstrap's null), so the verdict is about the end member, not about them.
    at_end = min(fit["omega0"] - model.omega0_min, model.omega0_max - fit["omega0"]) \
        <= 1e-6 * (model.omega0_max - model.omega0_min)
    close += (f"; the best fit is the end member omega0 = {fit['omega0']:.4g} of the table: "
              f"members beyond [1e-4, 0.9999] are not modelled, and one there would be judged "
              f"by its distance from this end" if at_end else "")
    if p >= threshold:
        note = (f"; note: the measured c/a = {value_with_error(r, r_err)} lies "
                f"{excess:.1f} standard errors above the {name} maximum "
                f"{model.c_over_a_max:.4f}, within what the threshold allows"
                ) if excess > 1 else ""
        return (f"a {name} member fits a, c and phi_apolar together: {stats} >= "
                f"{threshold:g}{note}{close}")
    if excess > 1:
        return (f"measured c/a = {value_with_error(r, r_err)} exceeds the {name} maximum "
                f"{model.c_over_a_max:.4f} by {excess:.1f} standard errors: no {name} minimal "
                f"surface is this elongated ({stats}){close}")
    part = "phi_apolar" if fit["chi2_phi"] > fit["chi2_lattice"] else "c/a"
    return (f"no {name} member matches c/a and phi_apolar together: {stats} < {threshold:g}; "
            f"the misfit is mostly in {part} (chi2 {fit['chi2_lattice']:.2f} from a and c, "
            f"{fit['chi2_phi']:.2f} from phi){close}")


_MODE_GRIDS = {}


def mode_chi2(model, branch, labyrinth):
    """Minimum χ² of a, c and φ_apolar within one mode: over a and over ω0 on one branch
    (``"across"``: both) of one labyrinth assignment.

    A grid of 20001 ω0 nodes locates the minimum, a bounded scalar search between its
    neighbours refines it (as :meth:`FamilyModel.best_fit` does over all modes).

    Returns
    -------
    float
    """
    from scipy.optimize import minimize_scalar

    k = 1 if labyrinth == "second" else 0
    if model.family not in _MODE_GRIDS:     # the nodes do not depend on the data
        w = np.linspace(model.omega0_min, model.omega0_max, 20001)
        _MODE_GRIDS[model.family] = (w, model.c_over_a(w), model.phi_second(w))
    w, ratio, phi_second = _MODE_GRIDS[model.family]
    sel = (np.ones(len(w), bool) if branch == "across" else
           w < model.omega0_peak if branch == "left" else w >= model.omega0_peak)
    idx = np.nonzero(sel)[0]
    obs = model.obs
    # The lattice χ² minimised over a in closed form: one residual direction, c − r a.
    lattice_var = (obs.c_err ** 2 - 2 * obs.ac_corr * ratio[idx] * obs.a_err * obs.c_err
                   + ratio[idx] ** 2 * obs.a_err ** 2)
    phi = phi_second[idx] if k == 1 else 1.0 - phi_second[idx]
    total = ((obs.c - ratio[idx] * obs.a) ** 2 / lattice_var
             + ((obs.phi_apolar - phi) / obs.phi_err) ** 2)
    i = int(np.argmin(total))
    lo, hi = w[idx[max(i - 1, 0)]], w[idx[min(i + 1, len(idx) - 1)]]
    res = minimize_scalar(lambda v: float(sum(model.profile_chi2(v, k))), bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-12})
    return float(min(res.fun, total[i]))


def _mode_of_fit(result):
    """The mode (branch, labyrinth) of a family result that holds its best fit (a mode
    across the c/a maximum when that labyrinth is reported as one)."""
    lab = "second" if result.best_fit["k"] == 1 else "first"
    if any(m["apolar_labyrinth"] == lab for m in result.modes_across):
        return ("across", lab)
    peak = result.grid.omega0_peak
    return ("right" if result.best_fit["omega0"] >= peak else "left", lab)


def also_consistent(results, threshold):
    """For each consistent family result, the other candidates that fit about as well.

    A candidate is another mode of the same family (branch × labyrinth assignment, a mode
    across the c/a maximum counted as one) or a mode of another family judged on the same
    sample. It fits "about as well" when it would pass the verdict's threshold on its own:
    the best mode of another consistent family by that family's calibrated p; every other
    mode by the χ²₁ p-value of its own minimum χ² (:func:`mode_chi2`; one residual degree of
    freedom, as for the family's χ²₁ p; near a table end χ²₁ is liberal, so a mode there
    may be left out).

    Sets ``result.also_consistent`` (None for an inconsistent result) and returns nothing.
    """
    for r in results:
        r.also_consistent = None
    live = [r for r in results if r.verdict == "consistent"]
    for r in live:
        out = []
        for o in live:
            own = _mode_of_fit(o)
            for (branch, lab), fit in o.mode_fits.items():
                if o is not r and (branch, lab) == own:
                    p, source = o.p_value, "calibrated"
                elif (branch, lab) == own:
                    continue
                else:
                    p, source = fit["p_value_chi2"], "chi2_1 of the mode's own minimum chi2"
                if p >= threshold:
                    out.append({"family": o.family, "branch": branch, "apolar_labyrinth": lab,
                                "labyrinth": get_family(o.family).labyrinths[
                                    1 if lab == "second" else 0],
                                "chi2": fit["chi2"], "p_value": p, "p_value_source": source})
        r.also_consistent = sorted(out, key=lambda c: c["chi2"])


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
        a = _a_draws(model, mean, sd, rng)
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
    result = {"mean_thickness_over_l_max": t_ratio,
              "probability_mean_thickness_within_l_max": p_mean}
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
    result.update({"max_distance_over_l_max": r_ratio,
                   "probability_max_distance_within_l_max": p_reach})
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


def _mode_draws(model, grid, mode, n, rng):
    """ω0, a, k drawn from the exact grid posterior restricted to one mode (a from its
    conditional Gaussian truncated to the prior)."""
    omega0 = grid.sample(mode, n, rng)
    mean, sd = model.conditional_a(omega0)
    a = _a_draws(model, mean, sd, rng)
    return omega0, a, np.full(n, 1 if mode[1] == "second" else 0)


def _a_draws(model, mean, sd, rng):
    """a (nm) from its conditional Gaussian (``mean``, ``sd``) truncated to the prior."""
    from scipy.stats import truncnorm      # imported here: scipy.stats takes 0.7 s to load

    return truncnorm.rvs((model.a_min - mean) / sd, (model.a_max - mean) / sd, loc=mean,
                         scale=sd, random_state=rng)


def _prior_sensitivity(model, grid, probs, prior):
    other = _other_prior(prior)
    grid_other = model.grid_under(grid, other)
    probs_other = grid_other.mode_probabilities()
    shift = max(abs(probs_other[m] - probs[m]) for m in MODES)
    return grid_other, {
        "prior": other,
        "modes": [{"branch": b, "apolar_labyrinth": lab, "probability": probs_other[(b, lab)]}
                  for b, lab in MODES],
        "max_probability_shift": float(shift),
        "flagged": bool(shift > PRIOR_SHIFT_FLAG)}


def _grid_tolerance(run, modes, n_samples):
    """MCMC-grid tolerance: 4 Monte Carlo standard errors of the MCMC mode probabilities
    (effective sample size = walkers x kept steps / τ), and at least 0.02; the ω0 KS
    distance is allowed 1.95 / sqrt(n_eff) (its 0.1 % point)."""
    n_eff = max(1.0, run.chain.shape[0] * run.chain.shape[1] / float(np.max(run.tau)))
    n_eff = min(n_eff, float(n_samples) * max(1.0, float(np.max(run.tau)) / 2.0))
    se = max(np.sqrt(max(m["probability_mcmc"] * (1 - m["probability_mcmc"]), 0.0) / n_eff)
             for m in modes)
    return max(0.02, 4.0 * se, 1.95 / np.sqrt(n_eff)), float(se), n_eff


def assess_family(sample, family, options=AssessOptions(), seed=None):
    """Judge one sample under one family.

    Parameters
    ----------
    sample : phasefit.inference.Sample
        Validated sample (lengths in nm).
    family : str
        Family key.
    options : AssessOptions
        Threshold, walkers, convergence, prior, model-error and calibration settings.
    seed : int, optional
        Seed of this run (default ``options.seed``).

    Returns
    -------
    FamilyResult
    """
    fam = get_family(family)
    seed = options.seed if seed is None else seed
    rng = np.random.default_rng(seed)
    model = FamilyModel(fam.key, _observation(sample), omega0_prior=options.omega0_prior,
                        model_error_c_over_a=options.model_error_c_over_a,
                        model_error_phi=options.model_error_phi)
    grid = model.grid_posterior()
    probs_grid = grid.mode_probabilities()
    fit = model.best_fit()

    peak = model.omega0_peak
    modes_used = _occupied_modes(probs_grid)
    init = _initial_walkers(model, grid, modes_used, options.walkers, rng)
    run = run_ensemble(model.log_probability, init, seed=int(rng.integers(2 ** 31)),
                       proposal=ModeProposal(model, grid, modes_used),
                       tau_multiple=options.tau_multiple, max_steps=options.max_steps)
    # Separate streams for the calibration and the grid draws (the chain is unchanged).
    calib_rng, draw_rng = [np.random.default_rng(s) for s in
                           np.random.SeedSequence(int(rng.integers(2 ** 31))).spawn(2)]
    calib = bootstrap_p_value(model, fit, options.calibration_sims, calib_rng)
    p_value = calib["p_value"]
    verdict = "consistent" if p_value >= options.threshold else "inconsistent"
    reason = _reason(model, fit, options.threshold, fam.name, calib)

    thin = max(1, int(np.max(run.tau) / 2))
    flat = run.flat(thin)
    omega0, a = np.abs(flat[:, 0]), flat[:, 1]
    k = (flat[:, 0] > 0).astype(int)
    branch = np.where(omega0 >= peak, "right", "left")

    # One bump of an assignment running through the c/a maximum is one mode, not a left
    # and a right one cut apart at the maximum.
    across = [lab for lab in ("first", "second")
              if all(probs_grid[(br, lab)] >= REPORTED_MODE_MASS for br in ("left", "right"))
              and grid.valley_at_maximum(lab) >= ACROSS_MAXIMUM_VALLEY]
    modes, modes_across, worst, pooled = [], [], 0.0, []

    def numbers(entry, mode, sel):
        """The mode's own results (exact grid; ``sel``: its MCMC draws)."""
        q16, q50, q84 = grid.mode_quantiles(mode)
        w_m, a_m, k_m = _mode_draws(model, grid, mode, _MODE_DRAWS, draw_rng)
        pooled.append((entry["probability"], w_m, a_m, k_m))
        entry.update({
            "omega0_median": float(q50),
            "omega0": {"median": float(q50), "q16": float(q16), "q84": float(q84),
                       "unit": "1", "source": "exact grid"},
            "omega0_median_mcmc": float(np.median(omega0[sel])) if sel.any() else None,
            "c_over_a": _quantiles(model.c_over_a(w_m), "1"),
            "phi_apolar": _quantiles(model.phi_apolar(w_m, k_m), "1"),
            "sigma": _quantiles(model.sigma(w_m), "1"),
            "packing": _packing(fam.key, w_m, a_m, k_m, model, sample)})

    for br, lab in MODES:
        sel = (branch == br) & (k == (1 if lab == "second" else 0))
        p_mcmc, p_grid = float(np.mean(sel)), probs_grid[(br, lab)]
        worst = max(worst, abs(p_mcmc - p_grid))
        entry = {"branch": br, "apolar_labyrinth": lab,
                 "labyrinth": fam.labyrinths[1 if lab == "second" else 0],
                 "probability": p_grid, "probability_grid": p_grid, "probability_mcmc": p_mcmc,
                 "reported": bool(p_grid >= REPORTED_MODE_MASS and lab not in across),
                 "part_of_mode_across_maximum": lab in across, "omega0_median": None}
        if entry["reported"]:
            numbers(entry, (br, lab), sel)
        modes.append(entry)
    for lab in across:
        sel = k == (1 if lab == "second" else 0)
        left, right = (probs_grid[(br, lab)] for br in ("left", "right"))
        entry = {"branch": "across", "apolar_labyrinth": lab,
                 "labyrinth": fam.labyrinths[1 if lab == "second" else 0],
                 "probability": left + right, "probability_grid": left + right,
                 "probability_mcmc": float(np.mean(sel)), "reported": True,
                 "across_maximum": True, "p_right_branch": right / (left + right),
                 "valley_at_maximum": grid.valley_at_maximum(lab)}
        numbers(entry, ("across", lab), sel)
        modes_across.append(entry)
    sorted_w = np.sort(omega0)
    ecdf = np.arange(1, len(sorted_w) + 1) / len(sorted_w)
    ks = float(np.max(np.abs(ecdf - grid.omega0_cdf(sorted_w))))
    tolerance, se, n_eff = _grid_tolerance(run, modes, len(flat))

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
        "grid_max_abs_diff": max(worst, ks),
        "grid_mode_max_abs_diff": worst,
        "grid_tolerance": tolerance,
        "mcmc_mode_standard_error": se,
        "n_effective": n_eff,
        "grid_agreement": ("ok" if max(worst, ks) <= tolerance else
                           "poor: the grid values are the results; the MCMC check disagrees"),
        "grid_ks_omega0": ks,
        "seed": seed,
    }
    # Pooled summaries: exact where the grid gives them (ω0), else from the mode draws mixed
    # in proportion to the mode probabilities.
    total = sum(p for p, *_ in pooled)
    counts = [int(round(_MODE_DRAWS * p / total)) for p, *_ in pooled]
    mix = [np.concatenate([d[i][:n] for d, n in zip(pooled, counts)]) for i in (1, 2, 3)]
    reported = [m for m in modes if m["reported"]] + modes_across
    pooled_summary = ("single mode" if len(reported) == 1 else
                      f"mixture of {len(reported)} modes (pooled numbers span modes; read the "
                      f"per-mode results)")
    q = np.interp([0.16, 0.5, 0.84], grid.omega0_cdf(grid.omega0), grid.omega0)
    omega0_summary = {"median": float(q[1]), "q16": float(q[0]), "q84": float(q[2]), "unit": "1",
                      "source": "exact grid", "pooled_over_modes": len(reported) > 1}
    dominant = max(reported, key=lambda m: m["probability"])
    omega0_summary["dominant_mode"] = {**dominant["omega0"], "branch": dominant["branch"],
                                       "apolar_labyrinth": dominant["apolar_labyrinth"],
                                       "probability": dominant["probability"]}
    grid_other, sensitivity = _prior_sensitivity(model, grid, probs_grid, options.omega0_prior)
    sensitivity["log_evidence"] = float(grid_other.log_evidence)
    # The evidence under each prior of the Bayes factor's range: the same grid reweighted.
    log_z_priors = {p: model.log_evidence_under(grid, p) for p in BAYES_FACTOR_PRIORS}
    p_second = probs_grid[("left", "second")] + probs_grid[("right", "second")]
    # Each mode's own best χ² (a mode across the maximum as one), for the power statement.
    across_labs = {m["apolar_labyrinth"] for m in modes_across}
    units = ([("across", lab) for lab in ("first", "second") if lab in across_labs]
             + [(br, lab) for br, lab in MODES if lab not in across_labs])
    mode_fits = {}
    for unit in units:
        chi2 = mode_chi2(model, *unit)
        mode_fits[unit] = {"chi2": chi2, "p_value_chi2": float(chdtrc(1, chi2))}
    for entry in modes + modes_across:
        unit = ((entry["branch"], entry["apolar_labyrinth"])
                if (entry["branch"], entry["apolar_labyrinth"]) in mode_fits
                else ("across", entry["apolar_labyrinth"]))
        entry["chi2_min"] = mode_fits[unit]["chi2"]
    return FamilyResult(
        family=fam.key, verdict=verdict, p_value=p_value, reason=reason,
        omega0=omega0_summary, modes=modes, p_second_apolar=float(p_second),
        c_over_a=float(np.median(model.c_over_a(mix[0]))),
        phi_apolar=float(np.median(model.phi_apolar(mix[0], mix[2]))),
        sigma=float(np.median(model.sigma(mix[0]))),
        packing={**_packing(fam.key, mix[0], mix[1], mix[2], model, sample),
                 "pooled_over_modes": len(reported) > 1},
        diagnostics=diagnostics, best_fit={**fit, "p_value_chi2": fit["p_value"],
                                           "p_value": p_value},
        p_value_chi2=fit["p_value"], p_value_calibration=calib,
        omega0_prior=options.omega0_prior, model_error=dict(model.model_error),
        prior_sensitivity=sensitivity, pooled_summary=pooled_summary,
        modes_across=modes_across, log_evidence_priors=log_z_priors, mode_fits=mode_fits,
        draws={"omega0": omega0, "a": a, "k": k, "branch": branch},
        chain=run.chain, log_prob=run.log_prob, grid=grid)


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
        what = f": {sample.lattice_meaning}" if sample.lattice_meaning else ""
        return SampleAssessment(
            sample=sample, results=[], verdict="not applicable",
            reason=(f"neither family has this symmetry (lattice {sample.lattice!r}{what}; "
                    f"S'-S'' needs primitive tetragonal P4/mmm, H'-T primitive hexagonal "
                    f"P6/mmm, the cubic surfaces P, D, G Im-3m, Pn-3m, Ia-3d)"))
    # With peak cells (assess --peaks) each family is judged on its own indexed cell, and
    # the peaks' evidence for that cell enters the family's evidence (an added log term).
    check_sample(sample)
    cubic = _assess_cubic_surfaces(sample, options, seed)
    judged = {family: sample.for_family(family) for family in sample.families}
    seed = options.seed if seed is None else seed
    children = np.random.SeedSequence(seed).spawn(len(sample.families))
    results, log_z, log_z_other, log_z_priors = [], {}, {}, {}
    for family, child in zip(sample.families, children):
        res = assess_family(judged[family], family, options,
                            seed=int(child.generate_state(1)[0]))
        peaks = 0.0
        if sample.peak_cells:
            res.cell_from_peaks = dict(sample.peak_cells[family])
            peaks = float(res.cell_from_peaks["log_peak_evidence"])
        results.append(res)
        log_z[family] = res.grid.log_evidence + peaks
        log_z_other[family] = res.prior_sensitivity["log_evidence"] + peaks
        log_z_priors[family] = {p: v + peaks for p, v in res.log_evidence_priors.items()}
    also_consistent(results, options.threshold)
    two = len(results) == 2
    hint = (next_measurement(sample, results, log_z, options, judged=judged, seed=seed)
            if results else None)
    return SampleAssessment(sample=sample, results=results, cubic_results=cubic,
                            cubic_comparison=cubic_comparison(
                                cubic, _peak_evidence(sample),
                                _family_rows(sample, results, log_z, log_z_other)),
                            log_evidence=log_z if two else None,
                            log_evidence_other_prior=log_z_other if two else None,
                            log_evidence_priors=log_z_priors if two else None,
                            omega0_prior=options.omega0_prior, next_measurement=hint)


def _assess_cubic_surfaces(sample, options, seed):
    """A monolayer and a film result per cubic surface of the sample (each on its own cell
    from the peaks under ``assess --peaks``)."""
    seed = options.seed if seed is None else seed
    out = []
    for i, surface in enumerate(sample.surfaces):
        own = sample.for_family(surface)
        results = assess_cubic(own, surface, options.threshold, options.model_error_phi,
                               seed=int(np.random.SeedSequence([seed, 230, i])
                                        .generate_state(1)[0]))
        for r in results:
            if sample.peak_cells:
                r.cell_from_peaks = dict(sample.peak_cells[surface])
        out += results
    return out


def _family_rows(sample, results, log_z, log_z_other):
    """The genus-4 rows of the cubic Bayes-factor table: only with peaks (see
    :func:`phasefit.inference.cubic_model.cubic_comparison`)."""
    if not sample.peak_cells or not sample.surfaces:
        return None
    return {r.family: (get_family(r.family).name, r.verdict, log_z[r.family],
                       log_z_other[r.family]) for r in results}


def _peak_evidence(sample):
    if not sample.peak_cells:
        return None
    return {k: float(sample.peak_cells[k]["log_peak_evidence"]) for k in sample.surfaces}
