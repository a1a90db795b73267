"""What to measure next: the error that would decide between the two leading candidates.

A candidate is a family and a mode (branch × apolar labyrinth) of a family the data do not
reject, weighted by the family's evidence (equal prior odds of the families) times the mode's
probability. When the two leading candidates are not decided (odds < 20 : 1), this module
finds, for each kind of measurement,

* the φ_apolar error (a and c errors as measured), and
* a common scale of the a and c errors (φ error as measured), reported as the a, c and c/a
  errors,

at which a measurement that lands exactly on the leading candidate's prediction (its median
c/a and φ_apolar, a as measured: the "expected" data set) would give the two candidates odds
of at least 20 : 1, computed with the same exact grid posterior as the assessment. The
search is a bisection in log(error) to 1 %, returning the larger error that still reaches
the odds (the one to aim for). The search stops at 1/50 of the present error: below that
the measurement is out of practical reach (and the narrowest posterior modes approach the
spacing of the exact grid), so the hint says "not decidable by this measurement alone". When
the present error already reaches the odds for the expected data, the measured data lie
between the two predictions, and the hint says to repeat the measurement.
"""

import numpy as np

from ..families import get_family
from .likelihood import FamilyModel, Observation

__all__ = ["next_measurement", "candidate_odds", "TARGET_ODDS"]

#: Odds that count as decided ("strong" on the Kass & Raftery scale).
TARGET_ODDS = 20.0
_FLOOR = 0.02
_RTOL = 0.01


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
                        "c_over_a": m["c_over_a"]["median"], "phi_apolar": m["phi_apolar"]["median"]})
    return sorted(out, key=lambda c: -c["log_weight"])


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


def _largest_deciding_scale(odds_at):
    """Largest s in [_FLOOR, 1] with odds_at(s) >= TARGET_ODDS (odds fall as s grows)."""
    if odds_at(1.0) >= TARGET_ODDS:
        return 1.0
    if odds_at(_FLOOR) < TARGET_ODDS:
        return None
    lo, hi = np.log(_FLOOR), 0.0
    while hi - lo > np.log1p(_RTOL):
        mid = 0.5 * (lo + hi)
        if odds_at(np.exp(mid)) >= TARGET_ODDS:
            lo = mid
        else:
            hi = mid
    return float(np.exp(lo))


def next_measurement(sample, results, log_evidence, options, judged=None):
    """The decision hint of a sample (see the module notes), or None if fewer than two
    candidates.

    ``judged`` (optional): family key -> the sample as judged under that family (``assess
    --peaks``: each family's own indexed cell); the hint then starts from the leading
    candidate's family's cell.

    Returns
    -------
    dict or None
        ``decided``, ``odds_now``, ``target_odds``, ``candidates`` (the two leading ones),
        ``phi_err`` (or None), ``a_err``, ``c_err``, ``c_over_a_err`` (or None), and a
        ``statement`` in words.
    """
    cands = _candidates(results, log_evidence)
    if len(cands) < 2:
        return None
    first, second = cands[:2]
    odds_now = float(np.exp(min(first["log_weight"] - second["log_weight"], 700)))
    several = len({r.family for r in results}) > 1
    names = [f"{get_family(c['family']).name} {c['branch']}/{c['labyrinth']}" if several
             else f"{c['branch']}/{c['labyrinth']}" for c in (first, second)]
    out = {"decided": bool(odds_now >= TARGET_ODDS), "odds_now": odds_now,
           "target_odds": TARGET_ODDS,
           "candidates": [{k: c[k] for k in ("family", "branch", "apolar_labyrinth", "labyrinth")}
                          for c in (first, second)],
           "phi_err": None, "a_err": None, "c_err": None, "c_over_a_err": None}
    if out["decided"]:
        out["statement"] = (f"decided: {names[0]} against {names[1]} at {odds_now:.3g} : 1 "
                            f"(>= {TARGET_ODDS:g} : 1)")
        return out
    if judged:
        sample = judged[first["family"]]
    a = sample.a
    c = a * first["c_over_a"]

    def observation(scale_lattice=1.0, scale_phi=1.0):
        return Observation(a, sample.a_err * scale_lattice, c, sample.c_err * scale_lattice,
                           sample.ac_corr, first["phi_apolar"], sample.phi_err * scale_phi)

    s_phi = _largest_deciding_scale(
        lambda s: candidate_odds(observation(scale_phi=s), first, second, options))
    s_lat = _largest_deciding_scale(
        lambda s: candidate_odds(observation(scale_lattice=s), first, second, options))
    parts = []
    if s_phi is not None:
        out["phi_err"] = sample.phi_err * s_phi
        parts.append(f"a phi_apolar error of +/-{out['phi_err']:.2g} (now {sample.phi_err:.2g})")
    if s_lat is not None:
        out["a_err"], out["c_err"] = sample.a_err * s_lat, sample.c_err * s_lat
        out["c_over_a_err"] = float(observation(scale_lattice=s_lat).c_over_a[1])
        parts.append(f"errors on a and c of +/-{out['a_err']:.2g} and +/-{out['c_err']:.2g} nm "
                     f"(c/a +/-{out['c_over_a_err']:.2g}, now "
                     f"{Observation(a, sample.a_err, sample.c, sample.c_err, sample.ac_corr, 0.5, 1).c_over_a[1]:.2g})")
    decide = f"decide between {names[0]} and {names[1]} (now {odds_now:.3g} : 1)"
    if 1.0 in (s_phi, s_lat):
        out["statement"] = (f"the present errors would {decide} at {TARGET_ODDS:g} : 1 if a "
                            f"repeated measurement landed on the prediction of {names[0]}: "
                            f"these data lie between the two predictions, so repeat the "
                            f"measurement rather than refine it")
    elif parts:
        out["statement"] = (f"{' or '.join(parts)} would {decide} at {TARGET_ODDS:g} : 1, if "
                            f"the sample is {names[0]} (expected data at its prediction)")
    else:
        out["statement"] = (f"no single measurement of phi_apolar or of a and c would {decide}: "
                            f"the two predict nearly the same c/a and phi_apolar")
    if sample.peaks_source is not None:
        out["statement"] += (f" (from the cell of {get_family(first['family']).name} as "
                             f"indexed from the peaks; the hint's odds leave out the peak "
                             f"evidence)")
    return out
