"""What to measure next: the error at which a repeat measurement decides the candidates.

A candidate is a family and a mode (branch × apolar labyrinth, or one mode across the c/a
maximum) of a family the data do not reject, weighted by the family's evidence (equal prior
odds of the families) times the mode's probability. When the two leading candidates are not
decided (odds < 20 : 1), this module finds, for each kind of measurement,

* the φ_apolar error (a and c errors as measured),
* a common scale of the a and c errors (φ error as measured), reported as the a, c and c/a
  errors, and, only when neither decides on its own,
* a common scale of all three errors,

at which a repeat measurement decides **against every other candidate** with probability
>= :data:`REACH_TARGET` (90 %) if the leading candidate is true:

1. :data:`N_SIMULATIONS` (200) members are drawn from the leading candidate's present exact
   grid posterior (ω0 within its mode, a from its conditional Gaussian): the posterior
   predictive, so that the spread of the present answer is part of the simulation;
2. at a trial error, one repeat data set (a, c, φ_apolar) is drawn about each member with
   that error (model error added in quadrature, as the assessment adds it); the standard
   normal deviates are drawn once, so that every trial error sees the same draws (common
   random numbers: the reach probability is then a smooth function of the error);
3. each data set is assessed with the exact posterior of the assessment (a integrated out in
   closed form, the ω0 integral by the trapezoid rule), vectorised over the data sets: the
   ω0 nodes lie along each family curve at 1/2 standard error of the trial measurement in the
   (c/a, φ) plane, inside the region that any data set can reach within 8 standard errors
   (outside it a candidate's density is below e^-32 of the peak's). Each candidate's mass is
   the integral over its mode, so the odds between any two are the Bayes factor times the
   ratio of their mode probabilities, as in the report;
4. the reach probability is the fraction of data sets in which the leading candidate has
   odds >= 20 : 1 against every other one (every mode of every family judged consistent),
   with Monte Carlo error sqrt(p (1 − p) / N).

The search is a bisection in log(error) to 5 % (finer than the Monte Carlo error allows),
returning the largest error whose reach probability is >= 90 %. It stops at 1/50 of the
present error: below that the measurement is out of practical reach, and the hint says "not
decidable by this measurement alone" (or, when only all three errors improved together
decide, says so and gives them). When
the present errors already reach 90 %, the data at hand are an unlucky draw (they lie between
the predictions), and the hint says to repeat the measurement. The draws are seeded (the
sample's seed), so the hint is reproducible under ``--seed``.
"""

import numpy as np

from ..families import get_family
from .calibration import resampled_stretches
from .likelihood import MODES, FamilyModel, Observation

__all__ = ["next_measurement", "candidate_odds", "reach_probability", "TARGET_ODDS",
           "REACH_TARGET", "N_SIMULATIONS"]

#: Odds that count as decided ("strong" on the Kass & Raftery scale).
TARGET_ODDS = 20.0
#: Probability, if the leading candidate is true, with which the suggested repeat
#: measurement is to reach :data:`TARGET_ODDS` against every other candidate.
REACH_TARGET = 0.9
#: Simulated repeat data sets per trial error (Monte Carlo error 0.021 at p = 0.9).
N_SIMULATIONS = 200
_FLOOR = 0.02
#: Relative precision of the suggested error: finer would be below the Monte Carlo error
#: of the reach probability (0.021 at 0.9 moves the error by a few per cent).
_RTOL = 0.05
#: ω0 node spacing along a curve and reach of the node region, in standard errors of the
#: trial measurement in the (c/a, φ) plane. The trapezoid rule on a Gaussian with a spacing
#: of half its width errs by ~2 exp(−2π²/0.5²) ~ e^-78; beyond 8 standard errors the density
#: is < e^-32 of the best member's, too little to matter against 20 : 1.
_NODE_STEP = 0.5
_NODE_REACH = 8.0
_BASE = {}


def _base_grid(model):
    """ω0 nodes dense both in ω0 and in logit(ω0) (the table ends), with c/a and φ of the
    second labyrinth there, per family (the nodes do not depend on the data)."""
    if model.family not in _BASE:
        lo, hi = model.omega0_min, model.omega0_max
        u = np.linspace(np.log(lo / (1 - lo)), np.log(hi / (1 - hi)), 20001)
        w = np.union1d(np.linspace(lo, hi, 20001), np.clip(1 / (1 + np.exp(-u)), lo, hi))
        _BASE[model.family] = (w, model.c_over_a.unchecked(w), model.phi_second.unchecked(w))
    return _BASE[model.family]


def _candidates(results, log_evidence):
    """Candidates (family, mode) with their log weights, best first."""
    live = [r for r in results if r.verdict == "consistent"]
    out = []
    for r in live:
        log_z = log_evidence[r.family] if log_evidence and len(live) > 1 else 0.0
        for m in r.reported_modes:
            out.append({"family": r.family, "branch": m["branch"],
                        "apolar_labyrinth": m["apolar_labyrinth"], "labyrinth": m["labyrinth"],
                        "log_weight": log_z + np.log(m["probability"]),
                        "c_over_a": m["c_over_a"]["median"],
                        "phi_apolar": m["phi_apolar"]["median"]})
    return sorted(out, key=lambda c: -c["log_weight"])


def _units(result):
    """The modes of one family as the report counts them: an assignment running across the
    c/a maximum is one mode (branch ``"across"``), every other (branch, labyrinth) one each,
    reported or not."""
    across = {m["apolar_labyrinth"] for m in result.modes_across}
    return ([("across", lab) for lab in ("first", "second") if lab in across]
            + [(br, lab) for br, lab in MODES if lab not in across])


def candidate_odds(observation, first, second, options):
    """Odds first : second for an observation, from the exact grid posteriors.

    Parameters
    ----------
    observation : Observation
    first, second : dict
        Candidates with ``family``, ``branch``, ``apolar_labyrinth``.
    options : AssessOptions
        Prior and model errors.

    Returns
    -------
    float
    """
    grids, logs = {}, []
    same = first["family"] == second["family"]
    for cand in (first, second):
        if cand["family"] not in grids:
            model = FamilyModel(cand["family"], observation, omega0_prior=options.omega0_prior,
                                model_error_c_over_a=options.model_error_c_over_a,
                                model_error_phi=options.model_error_phi)
            grids[cand["family"]] = model.grid_posterior()
        grid = grids[cand["family"]]
        p = grid.mode_probability((cand["branch"], cand["apolar_labyrinth"]))
        logs.append(np.log(max(p, 1e-300)) + (0.0 if same else grid.log_evidence))
    return float(np.exp(np.clip(logs[0] - logs[1], -700, 700)))


def _nodes(model, ratio_box, phi_box, sd_ratio_of, phi_err):
    """ω0 nodes along both assignment curves of a family inside the reachable box.

    ``ratio_box``, ``phi_box``: (lo, hi) of the data sets' c/a and φ; a node is inside when
    it lies within :data:`_NODE_REACH` standard errors of the box. The kept stretches are
    resampled every :data:`_NODE_STEP` standard errors of arc length, with the c/a maximum
    as a node wherever a stretch crosses it.

    Returns
    -------
    list of (k, omega0) with omega0 a (M,) ndarray, one entry per stretch
    """
    w, ratio, phi_second = _base_grid(model)
    sd_r = sd_ratio_of(ratio)
    near_r = (ratio >= ratio_box[0] - _NODE_REACH * sd_r) & \
        (ratio <= ratio_box[1] + _NODE_REACH * sd_r)
    out = []
    for k in (0, 1):
        phi = phi_second if k == 1 else 1.0 - phi_second
        keep = near_r & (phi >= phi_box[0] - _NODE_REACH * phi_err) & \
            (phi <= phi_box[1] + _NODE_REACH * phi_err)
        for nodes in resampled_stretches(keep, w, ratio, phi, sd_r, phi_err, _NODE_STEP):
            if nodes[0] < model.omega0_peak < nodes[-1]:
                nodes = np.union1d(nodes, [model.omega0_peak])
            out.append((k, nodes))
    return out


def _log_unit_masses(model, units, data, errors, prior, model_error=(0.0, 0.0)):
    """log of each mode's posterior mass (unnormalised, the constants common to every family
    dropped) for every simulated data set.

    Parameters
    ----------
    model : FamilyModel
        The family (its tables, prior and ω0 range; its observation is not used).
    units : list of (branch, labyrinth)
        Branch ``"left"``, ``"right"`` or ``"across"`` (both).
    data : (a, c, phi), each (N,) ndarray
        Data sets (nm).
    errors : Observation
        The trial measurement's errors, without model error (its values are not used).
    prior : str
        The ω0 prior.
    model_error : (float, float)
        Model errors of c/a and φ_apolar, added in quadrature as the assessment adds them
        (:func:`with_model_error`: the c/a term enters c's variance as (a E_c/a)², with each
        data set's own a, the (a, c) covariance unchanged).

    Returns
    -------
    dict
        unit -> (N,) ndarray (``-inf`` where a mode has no node within reach).
    """
    a, c, phi = data
    sa, cov = errors.a_err, errors.ac_corr * errors.a_err * errors.c_err
    # Inflated variance of c per data set (a column, so that it broadcasts over the nodes).
    sc2 = (errors.c_err ** 2 + (a * model_error[0]) ** 2)[:, None]
    sp = float(np.hypot(errors.phi_err, model_error[1]))
    ratio_data = c / a
    a_ref, sc2_max = float(np.median(a)), float(sc2.max())

    def sd_ratio_of(r):
        # The widest data set's spread of c/a, so that the node region reaches every set.
        return np.sqrt(sc2_max - 2.0 * r * cov + r * r * sa * sa) / a_ref

    stretches = _nodes(model, (ratio_data.min(), ratio_data.max()), (phi.min(), phi.max()),
                       sd_ratio_of, sp)
    out = {u: np.full(len(a), -np.inf) for u in units}
    peak = model.omega0_peak
    pieces = {u: [] for u in units}
    for k, w in stretches:
        r = model.c_over_a.unchecked(w)
        phi_k = model.phi_apolar(w, k)
        # Variance of c − r a. The a integral's width is 1/sqrt(precision) with precision =
        # V / det(Σ); det(Σ) is the same for every family and node of a data set, so the
        # width enters as V^(-1/2), beside the ω0 prior.
        lattice_var = sc2 - 2.0 * r[None, :] * cov + (r * r * sa * sa)[None, :]
        z = c[:, None] - r[None, :] * a[:, None]
        d = (phi[:, None] - phi_k[None, :]) / sp
        log_f = (model.log_prior_omega0(w, prior)[None, :] - 0.5 * np.log(lattice_var)
                 - 0.5 * (z * z / lattice_var + d * d))
        shift = log_f.max(axis=1, keepdims=True)
        f = np.exp(log_f - shift)
        interval = 0.5 * (f[:, 1:] + f[:, :-1]) * np.diff(w)[None, :]
        lab = "second" if k == 1 else "first"
        for branch, sel in (("left", w[1:] <= peak), ("right", w[:-1] >= peak),
                            ("across", np.ones(len(w) - 1, bool))):
            if (branch, lab) in pieces and sel.any():
                with np.errstate(divide="ignore"):      # no mass within reach: log 0 = -inf
                    pieces[(branch, lab)].append(
                        np.log(interval[:, sel].sum(axis=1)) + shift[:, 0])
    for u, logs in pieces.items():
        if logs:
            with np.errstate(divide="ignore"):
                out[u] = np.logaddexp.reduce(np.array(logs), axis=0)
    return out


class _Simulation:
    """Repeat measurements of a sample, drawn once from the leading candidate's posterior
    predictive, assessed at any trial error (see the module notes)."""

    def __init__(self, sample, lead, rivals, results, options, rng, n_sims):
        self.sample, self.options = sample, options
        self.lead = (lead["family"], lead["branch"], lead["apolar_labyrinth"])
        result = next(r for r in results if r.family == lead["family"])
        model = self._model(lead["family"], _observation(sample))
        mode = (lead["branch"], lead["apolar_labyrinth"])
        omega0 = result.grid.sample(mode, n_sims, rng)
        mean, sd = model.conditional_a(omega0)
        k = np.full(n_sims, 1 if lead["apolar_labyrinth"] == "second" else 0)
        self.truth = (mean + sd * rng.standard_normal(n_sims),
                      model.c_over_a(omega0), model.phi_apolar(omega0, k))
        self.normals = rng.standard_normal((3, n_sims))
        self.units = {}
        for fam, branch, lab in [self.lead] + rivals:
            self.units.setdefault(fam, []).append((branch, lab))
        self.models = {fam: self._model(fam, _observation(sample)) for fam in self.units}
        self.n = n_sims
        self._reached = {}

    def _model(self, family, observation):
        o = self.options
        return FamilyModel(family, observation, omega0_prior=o.omega0_prior,
                           model_error_c_over_a=o.model_error_c_over_a,
                           model_error_phi=o.model_error_phi)

    def errors(self, scale_lattice=1.0, scale_phi=1.0):
        """The trial measurement's errors (without model error)."""
        s = self.sample
        return Observation(s.a, s.a_err * scale_lattice, s.c, s.c_err * scale_lattice,
                           s.ac_corr, s.phi_apolar, s.phi_err * scale_phi)

    def reach(self, scale_lattice=1.0, scale_phi=1.0):
        """Fraction of the repeat data sets in which the leading candidate has odds >=
        :data:`TARGET_ODDS` against every other one, at the scaled errors."""
        key = (float(scale_lattice), float(scale_phi))
        if key not in self._reached:        # the search asks for the present errors twice
            self._reached[key] = self._reach(*key)
        return self._reached[key]

    def _reach(self, scale_lattice, scale_phi):
        err = self.errors(scale_lattice, scale_phi)
        o = self.options
        model_error = (o.model_error_c_over_a, o.model_error_phi)
        a_t, ratio_t, phi_t = self.truth
        z_a, z_c, z_p = self.normals
        # (a, c) with the measured covariance; c's variance inflated by the c/a model error
        # at the member's a, as the assessment inflates it.
        cov = err.ac_corr * err.a_err * err.c_err
        c_var = err.c_err ** 2 + (a_t * model_error[0]) ** 2
        a = a_t + err.a_err * z_a
        c = a_t * ratio_t + cov / err.a_err * z_a \
            + np.sqrt(np.maximum(c_var - cov ** 2 / err.a_err ** 2, 0.0)) * z_c
        phi = phi_t + float(np.hypot(err.phi_err, model_error[1])) * z_p
        masses = {}
        for fam, units in self.units.items():
            masses.update({(fam, *u): v for u, v in _log_unit_masses(
                self.models[fam], units, (a, c, phi), err, o.omega0_prior,
                model_error).items()})
        lead = masses.pop(self.lead)
        if not masses:
            return 1.0
        worst = np.max(np.array(list(masses.values())), axis=0)
        return float(np.mean(lead - worst >= np.log(TARGET_ODDS)))


def reach_probability(sample, results, log_evidence, options, scale_lattice=1.0,
                      scale_phi=1.0, n_sims=N_SIMULATIONS, seed=None):
    """Probability that a repeat measurement at the scaled errors gives the leading
    candidate odds >= 20 : 1 against every other one, if the leading candidate is true.

    Parameters
    ----------
    sample : phasefit.inference.Sample
        The sample as judged under the leading candidate's family (lengths in nm).
    results : list of FamilyResult
        The assessment of the sample.
    log_evidence : dict or None
        Family -> log evidence (two families judged), as for :func:`next_measurement`.
    options : AssessOptions
    scale_lattice, scale_phi : float
        Factors on the present a, c errors and on the present φ error.
    n_sims : int
        Simulated repeat data sets.
    seed : int, optional
        Seed of the draws (default ``options.seed``).

    Returns
    -------
    (float, float) or None
        The probability and its Monte Carlo error; None with fewer than two candidates.
    """
    sim = _simulation(sample, results, log_evidence, options, n_sims, seed)
    if sim is None:
        return None
    p = sim.reach(scale_lattice, scale_phi)
    return p, _mc_error(p, n_sims)


def _mc_error(p, n):
    return float(np.sqrt(p * (1.0 - p) / n))


def _simulation(sample, results, log_evidence, options, n_sims, seed):
    cands = _candidates(results, log_evidence)
    if len(cands) < 2:
        return None
    first = cands[0]
    lead = (first["family"], first["branch"], first["apolar_labyrinth"])
    rivals = [(r.family, *u) for r in results if r.verdict == "consistent"
              for u in _units(r) if (r.family, *u) != lead]
    seed = options.seed if seed is None else seed
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x4E4D]))
    return _Simulation(sample, first, rivals, results, options, rng, n_sims)


def _observation(sample):
    return Observation(a=sample.a, a_err=sample.a_err, c=sample.c, c_err=sample.c_err,
                       ac_corr=sample.ac_corr, phi_apolar=sample.phi_apolar,
                       phi_err=sample.phi_err)


def _largest_deciding_scale(reach_at):
    """Largest s in [_FLOOR, 1] with reach_at(s) >= REACH_TARGET (the reach probability
    falls as s grows), and the reach probability there; (None, probability at the floor)
    when even the floor does not reach it."""
    at_one = reach_at(1.0)
    if at_one >= REACH_TARGET:
        return 1.0, at_one
    at_floor = reach_at(_FLOOR)
    if at_floor < REACH_TARGET:
        return None, at_floor
    lo, hi, p_lo = np.log(_FLOOR), 0.0, at_floor
    while hi - lo > np.log1p(_RTOL):
        mid = 0.5 * (lo + hi)
        p_mid = reach_at(np.exp(mid))
        if p_mid >= REACH_TARGET:
            lo, p_lo = mid, p_mid
        else:
            hi = mid
    return float(np.exp(lo)), p_lo


def _c_over_a_err(sample, scale):
    return float(Observation(sample.a, sample.a_err * scale, sample.c, sample.c_err * scale,
                             sample.ac_corr, 0.5, 1.0).c_over_a[1])


def _p_text(p, threshold=REACH_TARGET):
    """A probability with the digits that show its side of ``threshold``."""
    from .assess import number_beside_threshold     # here: assess imports this module

    return number_beside_threshold(p, threshold, digits=2)


def next_measurement(sample, results, log_evidence, options, judged=None, seed=None,
                     n_sims=N_SIMULATIONS):
    """The decision hint of a sample (see the module notes), or None if fewer than two
    candidates.

    ``judged`` (optional): family key -> the sample as judged under that family (``assess
    --peaks``: each family's own indexed cell); the hint then starts from the leading
    candidate's family's cell. ``seed`` (default ``options.seed``) seeds the simulated
    repeat measurements; ``n_sims`` is their number per trial error.

    Returns
    -------
    dict or None
        ``decided``, ``odds_now``, ``target_odds``, ``candidates`` (the two leading ones),
        ``rivals`` (every candidate the leading one is to beat), ``phi_err`` (or None),
        ``a_err``, ``c_err``, ``c_over_a_err`` (or None), ``combined`` (the errors of all
        three together, only when neither kind decides alone, else None),
        ``reach_probability`` and ``reach_probability_mc_error`` (per kind: ``phi_apolar``,
        ``a_and_c``, ``combined``, ``present_errors``), ``reach_target``, ``n_simulations``,
        ``simulation`` (what was simulated) and a ``statement`` in words.
    """
    cands = _candidates(results, log_evidence)
    if len(cands) < 2:
        return None
    first, second = cands[:2]
    odds_now = float(np.exp(min(first["log_weight"] - second["log_weight"], 700)))
    several = len({r.family for r in results}) > 1

    def name(c):
        lab = get_family(c["family"]).labyrinths[1 if c["apolar_labyrinth"] == "second" else 0]
        return (f"{get_family(c['family']).name} " if several else "") + f"{c['branch']}/{lab}"

    names = [name(c) for c in (first, second)]
    out = {"decided": bool(odds_now >= TARGET_ODDS), "odds_now": odds_now,
           "target_odds": TARGET_ODDS,
           "candidates": [{k: c[k] for k in ("family", "branch", "apolar_labyrinth", "labyrinth")}
                          for c in (first, second)],
           "phi_err": None, "a_err": None, "c_err": None, "c_over_a_err": None,
           # Filled below when there is something to decide (null when decided already).
           "combined": None, "rivals": None, "reach_probability": None,
           "reach_probability_mc_error": None, "reach_target": REACH_TARGET,
           "n_simulations": None, "simulation": None}
    if out["decided"]:
        out["statement"] = (f"decided: {names[0]} against {names[1]} at {odds_now:.3g} : 1 "
                            f"(>= {TARGET_ODDS:g} : 1)")
        return out
    if judged:
        sample = judged[first["family"]]
    sim = _simulation(sample, results, log_evidence, options, n_sims, seed)
    rivals = [{"family": f, "branch": b, "apolar_labyrinth": lab,
               "labyrinth": get_family(f).labyrinths[1 if lab == "second" else 0]}
              for f, b, lab in sum(([(f, *u) for u in us] for f, us in sim.units.items()), [])
              if (f, b, lab) != sim.lead]
    s_phi, p_phi = _largest_deciding_scale(lambda s: sim.reach(scale_phi=s))
    if s_phi == 1.0:
        s_lat, p_lat = 1.0, p_phi
    else:
        s_lat, p_lat = _largest_deciding_scale(lambda s: sim.reach(scale_lattice=s))
    s_both, p_both = None, None
    if s_phi is None and s_lat is None:
        s_both, p_both = _largest_deciding_scale(lambda s: sim.reach(s, s))
    present = p_phi if s_phi == 1.0 else sim.reach()
    probs = {"phi_apolar": p_phi if s_phi else None, "a_and_c": p_lat if s_lat else None,
             "combined": p_both if s_both else None, "present_errors": present}
    out.update({
        "rivals": rivals,
        "reach_probability": probs,
        "reach_probability_mc_error": {k: None if p is None else _mc_error(p, n_sims)
                                       for k, p in probs.items()},
        "reach_target": REACH_TARGET, "n_simulations": int(n_sims),
        "simulation": (f"{n_sims} repeat data sets drawn from the posterior predictive of "
                       f"{names[0]} (its present exact grid posterior) at the trial errors, "
                       f"each assessed with the exact posterior; reach = odds >= "
                       f"{TARGET_ODDS:g} : 1 against every other candidate")})
    now_lat = _c_over_a_err(sample, 1.0)
    parts = []
    if s_phi is not None:
        out["phi_err"] = sample.phi_err * s_phi
        parts.append(f"a phi_apolar error of +/-{out['phi_err']:.2g} (now {sample.phi_err:.2g})")
    if s_lat is not None:
        out["a_err"], out["c_err"] = sample.a_err * s_lat, sample.c_err * s_lat
        out["c_over_a_err"] = _c_over_a_err(sample, s_lat)
        parts.append(f"errors on a and c of +/-{out['a_err']:.2g} and +/-{out['c_err']:.2g} nm "
                     f"(c/a +/-{out['c_over_a_err']:.2g}, now {now_lat:.2g})")
    if len(rivals) == 1:
        decide = f"decide {names[0]} against {names[1]} (now {odds_now:.3g} : 1)"
    else:
        decide = (f"decide {names[0]} against every other mode of the consistent families "
                  f"({len(rivals)}; now {odds_now:.3g} : 1 to the closest, {names[1]})")
    chance = (f"in >= {REACH_TARGET:.0%} of repeat measurements if the sample is {names[0]} "
              f"(simulated, {n_sims} draws")
    if s_phi == 1.0 or s_lat == 1.0:
        out["statement"] = (f"the present errors would {decide} at {TARGET_ODDS:g} : 1 "
                            f"{chance}: P = {_p_text(present)} +/- "
                            f"{_mc_error(present, n_sims):.1g}): these data lie between the "
                            f"predictions, so repeat the measurement rather than refine it")
    elif parts:
        reached = [p for p, ok in ((p_phi, s_phi), (p_lat, s_lat)) if ok is not None]
        probs_text = " and ".join(f"P = {_p_text(p)}" for p in reached)
        out["statement"] = (f"{' or '.join(parts)} would {decide} at {TARGET_ODDS:g} : 1 "
                            f"{chance}: {probs_text}, +/- "
                            f"{_mc_error(min(reached), n_sims):.1g})")
    elif s_both is not None:
        both = {"phi_err": sample.phi_err * s_both, "a_err": sample.a_err * s_both,
                "c_err": sample.c_err * s_both, "c_over_a_err": _c_over_a_err(sample, s_both)}
        out["combined"] = both
        out["statement"] = (
            f"not decidable by phi_apolar or by a and c alone (even at 1/{1 / _FLOOR:.0f} of "
            f"the present errors): improve both, to a phi_apolar error of "
            f"+/-{both['phi_err']:.2g} (now {sample.phi_err:.2g}) and errors on a and c of "
            f"+/-{both['a_err']:.2g} and +/-{both['c_err']:.2g} nm (c/a "
            f"+/-{both['c_over_a_err']:.2g}, now {now_lat:.2g}), to {decide} at "
            f"{TARGET_ODDS:g} : 1 {chance}: P = {_p_text(p_both)} +/- "
            f"{_mc_error(p_both, n_sims):.1g})")
    else:
        out["statement"] = (f"not decidable by this measurement alone: even 1/{1 / _FLOOR:.0f} "
                            f"of the present errors on phi_apolar, on a and c, or on all three "
                            f"would not {decide} at {TARGET_ODDS:g} : 1 {chance}): the "
                            f"candidates predict nearly the same c/a and phi_apolar")
    if sample.peaks_source is not None:
        out["statement"] += (f" (from the cell of {get_family(first['family']).name} as "
                             f"indexed from the peaks; the hint's odds leave out the peak "
                             f"evidence)")
    return out
