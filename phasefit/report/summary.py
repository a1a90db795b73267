"""Reports of an assessment: terminal text, JSON, and the content of the report folder
(written by :mod:`.folder`).

The folder holds ``chains/<sample>_<family>.csv`` (every kept walker position after burn-in:
step, walker, ω0, ``second_labyrinth_apolar`` = 1 when k = 1, a in nm; load with
``pandas.read_csv``) and, unless ``--no-plots``, the figures (``plots/``, including a picture
of each reported mode's surface), each written as its sample finishes; then
``summary.json`` and ``summary.md``; last the manifest. Nothing is overwritten without
``force``; see :mod:`.folder` for how the folder is written.
"""

import hashlib
import json
import re
from importlib import resources
from pathlib import Path

import numpy as np

from .._version import __version__
from ..families import FAMILIES, get_family
from ..minimal import table_filename
from .cubic_summary import cubic_markdown_lines, cubic_overview_cells, cubic_text_lines

__all__ = ["format_sample", "assessment_json", "provenance", "plot_files", "sample_figures",
           "markdown_lines", "overview_row", "overview_lines", "OVERVIEW_COLUMNS"]

UNIT = "nm"
#: Floor of the MCMC-grid tolerance (target: mode probabilities within 0.02); the
#: tolerance used is max(0.02, 4 Monte Carlo errors), ``diagnostics["grid_tolerance"]``.
GRID_TOLERANCE = 0.02


def _mc_text(q):
    """``", MC 0.3"``: the Monte Carlo error of quantiles from posterior draws (none for the
    exact grid's)."""
    return f", MC {q['mc_error']:.1g}" if q.get("mc_error") is not None else ""


def _fmt(q, digits=4):
    if q is None:
        return "-"
    return (f"{q['median']:.{digits}g} (+{q['q84'] - q['median']:.2g} / "
            f"-{q['median'] - q['q16']:.2g}{_mc_text(q)})")


def _also_text(r, threshold):
    """``"but so is H'-T right/H' (chi2 0.40, chi2_1 p = 0.53)"`` for a consistent result
    whose data other candidates fit about as well, else None."""
    from ..inference import number_beside_threshold

    if not r.also_consistent:
        return None
    names = []
    for c in r.also_consistent:
        fam = get_family(c["family"])
        where = "" if c["family"] == r.family else f"{fam.name} "
        kind = "calibrated p" if c["p_value_source"] == "calibrated" else "chi2_1 p"
        names.append(f"{where}{c['branch']}/{c['labyrinth']} (chi2 {c['chi2']:.2f}, {kind} = "
                     f"{number_beside_threshold(c['p_value'], threshold)})")
    verb = "is" if len(names) == 1 else "are"
    return (f"but so {verb} {', '.join(names)}: each passes the threshold {threshold:g} on its "
            f"own, so CONSISTENT does not single out this mode")


def _mode_name(m, fam):
    """Short name of a mode: branch / apolar labyrinth, e.g. ``right/S''``."""
    return f"{m['branch']}/{fam.labyrinths[1 if m['apolar_labyrinth'] == 'second' else 0]}"


def _mode_title(m):
    """A mode in words: ``right branch, apolar = S''`` or, for one mode across the c/a
    maximum, ``one mode across the c/a maximum, apolar = S''; P(right branch) = 0.78``."""
    if m.get("across_maximum"):
        return f"one mode across the c/a maximum, apolar = {m['labyrinth']}"
    return f"{m['branch']} branch, apolar = {m['labyrinth']}"


def _mode_p_text(m):
    """``P = 0.913``, and for a mode across the c/a maximum its right branch's share."""
    right = (f"; P(right branch) = {m['p_right_branch']:.2f}" if m.get("across_maximum")
             else "")
    return f"P = {m['probability']:.3f}{right}"


def _mode_line(m, fam):
    lab = fam.labyrinths[1 if m["apolar_labyrinth"] == "second" else 0]
    med = "-" if m.get("omega0_median") is None else f"{m['omega0_median']:.4f}"
    half = ("  (a half of one mode across the c/a maximum)"
            if m.get("part_of_mode_across_maximum") else "")
    return (f"    {m['branch']:<5} branch, apolar = {lab:<4}  P = {m['probability']:.3f} "
            f"(MCMC {m['probability_mcmc']:.3f})  omega0 median {med}{half}")


def _packing_lines(pk, indent):
    pad = " " * indent
    lines = [
        f"{pad}cell volume V           {_fmt(pk['cell_volume'])} nm^3",
        f"{pad}interface area S/cell   {_fmt(pk['interface_area_per_cell'])} nm^2",
        f"{pad}apolar volume           {_fmt(pk['apolar_volume'])} nm^3",
        f"{pad}apolar thickness t      {_fmt(pk['apolar_thickness'])} nm",
    ]
    if "max_distance_apolar" in pk:
        lines.append(f"{pad}largest distance to the surface in the apolar labyrinth "
                     f"{_fmt(pk['max_distance_apolar'])} nm")
    if "area_per_molecule" in pk:
        lines += [
            f"{pad}area per molecule       {_fmt(pk['area_per_molecule'])} nm^2 "
            f"({pk['chain_volume']['source']})",
            f"{pad}t / l_max               {_fmt(pk['thickness_over_chain_length'])}",
            f"{pad}chains fill the apolar labyrinth? "
            f"{pk['chains_fill_apolar_labyrinth']['statement']}",
        ]
    return lines


#: The scale used for Bayes factors and mode odds in every output.
KASS_RAFTERY = ("Kass & Raftery scale: < 3 not worth more than a bare mention, 3-20 positive, "
                "20-150 strong, > 150 very strong")


def _odds_text(odds):
    from ..inference import evidence_in_words, ratio_text

    if not np.isfinite(odds):
        return "> 10^300 : 1, very strong"
    return f"{ratio_text(np.log10(odds))}, {evidence_in_words(odds)}"


def _p_value_text(r, threshold, pm="+/-"):
    from ..inference import p_value_text

    return p_value_text(r.p_value_calibration, threshold, pm)


def _value_with_error(value, err, pm="+/-"):
    from ..inference import value_with_error

    return value_with_error(value, err, pm)


def _cell_text(s, pm="+/-"):
    """The sample's cell in words: measured, or from the peaks per family."""
    if s.peak_cells:
        return f"a, c from the peaks in {s.peaks_source}: each family's own indexed cell"
    if s.a is None:
        return "no a, c given"
    from ..inference import Observation, value_with_error

    if s.c is None:                 # a cubic cell: one length
        return f"a = {value_with_error(s.a, s.a_err, pm)} nm (cubic: c not given)"
    # c/a with its first-order error (a, c errors and their correlation), to its digits.
    ratio, ratio_err = Observation(s.a, s.a_err, s.c, s.c_err, s.ac_corr or 0.0, s.phi_apolar,
                                   s.phi_err).c_over_a
    return (f"a = {value_with_error(s.a, s.a_err, pm)} nm, c = "
            f"{value_with_error(s.c, s.c_err, pm)} nm, c/a = "
            f"{value_with_error(ratio, ratio_err, pm)}")


def _peak_cell_line(r, pm="+/-"):
    """One line on the cell a family was judged on when it came from the peaks, else None."""
    cell = r.cell_from_peaks
    if not cell:
        return None
    best = cell.get("best_lattice")
    rank = ("" if best is None else
            "; the best lattice of the peaks" + ("" if cell.get("decided", True) else
                                                 ", but not decided: a rival lies within the "
                                                 "decision margin")
            if best == cell["lattice"]
            else f"; {cell['delta_score']:.1f} in score behind the peaks' best lattice, {best}")
    from ..inference import Observation, value_with_error

    ratio, ratio_err = Observation(cell["a"], cell["a_err"], cell["c"], cell["c_err"],
                                   cell["ac_corr"], 0.5, 0.1).c_over_a     # (φ unused here)
    return (f"cell from the peaks, indexed as {cell['lattice']} ({cell['space_group']}): "
            f"a = {value_with_error(cell['a'], cell['a_err'], pm)} nm, c = "
            f"{value_with_error(cell['c'], cell['c_err'], pm)} nm (corr "
            f"{cell['ac_corr']:+.2f}), c/a = "
            f"{value_with_error(ratio, ratio_err, pm)}; ln peak evidence "
            f"{cell['log_peak_evidence']:.2f} "
            f"added to this family's log evidence{rank}")


def _settings_line(r):
    me = r.model_error
    prior = "uniform in omega0" if r.omega0_prior == "uniform" else "uniform in logit(omega0)"
    err = ("none (exact minimal surface)" if not any(me.values()) else
           f"c/a +/- {me['c_over_a']:g}, phi_apolar +/- {me['phi']:g} (added in quadrature)")
    return f"    prior: {prior} on [1e-4, 0.9999]; model error: {err}"


def _family_block(r, plots=True):
    fam = get_family(r.family)
    d = r.diagnostics
    lines = []
    if r.verdict == "inconsistent":
        lines.append(f"  CONDITIONAL ON A REJECTED MODEL: the data reject {fam.name}; the numbers "
                     f"below describe its least-bad members, not the sample.")
    reported = r.reported_modes
    lines.append("  modes (exact grid posterior; MCMC check in brackets):")
    lines += [_mode_line(m, fam) for m in r.modes]
    lines += [f"    {_mode_title(m)}: P = {m['probability']:.3f} (MCMC "
              f"{m['probability_mcmc']:.3f}), P(right branch) = {m['p_right_branch']:.2f}; the "
              f"posterior runs as one bump through the maximum, so its halves are not modes "
              f"of their own" for m in r.modes_across]
    if len(reported) > 1:
        first, second = reported[0], reported[1]
        lines.append(f"    odds {_mode_name(first, fam)} : {_mode_name(second, fam)} = "
                     f"{_odds_text(first['probability'] / second['probability'])} "
                     f"(Kass & Raftery)")
    sens = r.prior_sensitivity
    other = "uniform in logit(omega0)" if sens["prior"] == "logit" else "uniform in omega0"
    probs = ", ".join(f"{_mode_name(m, fam)} {m['probability']:.3f}"
                      for m in sens["modes"] if m["probability"] >= 0.005)
    flag = ("FLAGGED: a mode probability moves by more than 0.1, the prior matters"
            if sens["flagged"] else "not flagged (< 0.1)")
    lines.append(f"    prior sensitivity, omega0 {other}: {probs}; largest shift "
                 f"{sens['max_probability_shift']:.3f}, {flag}")
    for i, m in enumerate(reported, 1):
        lines += [
            f"  mode {i} of {len(reported)}: {_mode_title(m)} ({_mode_p_text(m)})",
            f"    omega0 = {_fmt(m['omega0'])}; predicted c/a = {_fmt(m['c_over_a'])}, "
            f"phi_apolar = {_fmt(m['phi_apolar'])}, sigma = S/V^(2/3) = {_fmt(m['sigma'])}",
            "    packing (median, 16-84 % range):",
            *_packing_lines(m["packing"], 6),
        ]
    if len(reported) > 1:
        lines.append(f"  pooled over the {len(reported)} modes (a MIXTURE, for orientation "
                     f"only): omega0 {_fmt(r.omega0)}; P(apolar = {fam.labyrinths[1]}) = "
                     f"{r.p_second_apolar:.3f}")
    conv = "converged" if d["converged"] else "NOT CONVERGED - treat with caution"
    lines.append(f"  sampler check: {d['n_walkers']} walkers x {d['n_steps']} steps (burn-in "
                 f"{d['burn_in']}), tau = {max(d['tau'].values()):.1f}, acceptance "
                 f"{d['acceptance']:.2f}, {conv}; largest MCMC-grid difference "
                 f"{d['grid_max_abs_diff']:.3f} (tolerance {d['grid_tolerance']:.3f} = "
                 f"max(0.02, 4 Monte Carlo errors))")
    if not d["converged"]:
        lines.append(f"  WARNING: chain shorter than {d['tau_multiple']:g} autocorrelation "
                     f"times; raise --max-steps")
    if d["grid_max_abs_diff"] > d["grid_tolerance"]:
        lines.append(f"  WARNING: the MCMC check differs from the exact grid posterior by "
                     f"{d['grid_max_abs_diff']:.3f} (more than {d['grid_tolerance']:.3f}); the "
                     f"reported values are the grid's; the sampler did not mix well"
                     f"{' (see the trace plot)' if plots else ''}")
    return lines


def format_sample(assessment, threshold=0.05, plots=True):
    """Readable text block for one sample (lengths in nm); ``plots``: whether the report has
    figures (the text then never points to a figure that was not drawn).

    Per family: the verdict and its reason first; then the modes (exact grid) with their
    odds and prior sensitivity, and every mode holding >= 1 % with its own ω0, predictions
    and packing; pooled numbers only as a labelled mixture. A rejected family's numbers are
    headed as conditional on the rejected model.
    """
    s = assessment.sample
    lines = [f"sample {s.sample} (line {s.line}; lattice {s.lattice}): {_cell_text(s)}, "
             f"phi_apolar = {_value_with_error(s.phi_apolar, s.phi_err)}"]
    lines += [f"  NOTE: {note}" for note in s.notes]
    if assessment.verdict is not None:
        lines.append(f"  {assessment.verdict.upper()}: {assessment.reason}")
        return "\n".join(lines)
    for r in assessment.results:
        fam = get_family(r.family)
        also = _also_text(r, threshold)
        lines += [
            f"  {fam.name} ({fam.space_group}): {r.verdict.upper()} (calibrated "
            f"{_p_value_text(r, threshold)}; "
            f"threshold {threshold:g})" + (f" - {also}" if also else ""),
            f"    {r.reason}",
            *([f"    {_peak_cell_line(r)}"] if r.cell_from_peaks else []),
            _settings_line(r),
            *_family_block(r, plots),
        ]
    lines += cubic_text_lines(assessment, threshold)
    lines += _bayes_lines(assessment)
    hint = assessment.next_measurement
    if hint is not None:
        lines.append(f"  what to measure next: {hint['statement']}")
    if (any(len(r.reported_modes) > 1 for r in assessment.results)
            or len(assessment.results) > 1 or assessment.cubic_results):
        lines.append(f"  ({KASS_RAFTERY})")
    return "\n".join(lines)


def _bayes_lines(assessment):
    lg = assessment.bayes_factor_log10
    if lg is None:
        return []
    st = assessment.bayes_factor_statement
    other = assessment.bayes_factor_other_prior
    flag = ("FLAGGED: it changes by more than a factor 2" if other["flagged"]
            else "within a factor 2")
    peaks = " with the peak evidence" if assessment.sample.peak_cells else ""
    words = (f"; {st['withheld']} (exact grid evidence{peaks})" if st["withheld"] else
             f": {st['evidence']} evidence (exact grid evidence{peaks}, Kass & Raftery)")
    spread = assessment.bayes_factor_prior_range
    return [f"  Bayes factor S'-S'' : H'-T = 10^{lg:.2f}, i.e. {st['odds']} for "
            f"{st['favoured']}{words}",
            f"    with the {other['prior']} omega0 prior: 10^"
            f"{other['log10_bayes_factor_ss_ht']:.2f}, {flag}",
            *([f"    {spread['statement']}"] if spread else [])]


#: The columns of the overview table (terminal and summary.md), one row per sample.
OVERVIEW_COLUMNS = ("sample", "lattice", "S'-S''", "H'-T", "best mode (P)",
                    "Bayes factor S'-S'' : H'-T")


def _verdict_cell(r):
    """A family's verdict for the overview: ``consistent (not unique: 2 others fit)`` when
    other candidates pass the threshold too."""
    n = len(r.also_consistent or ())
    if r.verdict != "consistent" or not n:
        return r.verdict
    return f"consistent (not unique: {n} other{'s' if n > 1 else ''} fit{'' if n > 1 else 's'})"


def overview_row(assessment):
    """One sample's row of the overview: sample, lattice, each family's verdict ("-" where
    the lattice does not ask for it), the most probable mode of the family in the lead (the
    consistent one; of two, the one the Bayes factor favours) with its probability, and the
    Bayes factor with its words (or why there are none)."""
    s = assessment.sample
    if assessment.verdict is not None:
        return (s.sample, s.lattice, assessment.verdict, assessment.verdict, "-", "-")
    by = {r.family: r for r in assessment.results}
    verdicts = tuple(_verdict_cell(by[f]) if f in by else "-" for f in FAMILIES)
    live = [r for r in assessment.results if r.verdict == "consistent"]
    st = assessment.bayes_factor_statement
    if len(live) == 2:
        live = [r for r in live if get_family(r.family).name == st["favoured"]]
    if live:
        fam, top = get_family(live[0].family), live[0].reported_modes[0]
        best = f"{fam.name} {_mode_name(top, fam)} ({top['probability']:.3f})"
    elif assessment.cubic_results:      # no genus-4 family consistent: the cubic lead
        best, cubic_bayes = cubic_overview_cells(assessment)
    else:
        best = "- (no family consistent)"
    if st is None:
        bayes = cubic_bayes if assessment.cubic_results and not assessment.results else "-"
    else:
        words = st["withheld"] or f"{st['evidence']} evidence"
        bayes = f"{st['odds']} for {st['favoured']}: {words}"
        spread = assessment.bayes_factor_prior_range
        # The weakest reasonable prior's words, where they are weaker than the chosen one's.
        if spread and spread["short"]:
            bayes += f" ({spread['short']})"
    return (s.sample, s.lattice, *verdicts, best, bayes)


def overview_lines(rows, threshold):
    """The overview table as terminal text (columns padded to their widths)."""
    rows = [OVERVIEW_COLUMNS, *rows]
    widths = [max(len(r[i]) for r in rows) for i in range(len(OVERVIEW_COLUMNS))]
    lines = [f"overview of {len(rows) - 1} sample(s) (verdicts at p threshold {threshold:g}; "
             f"best mode: the most probable branch/apolar labyrinth of the family in the "
             f"lead, P from the exact grid):"]
    for i, r in enumerate(rows):
        lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
        if i == 0:
            lines.append("  " + "  ".join("-" * w for w in widths))
    return lines


def _sha256(text):
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def provenance(options, input_path=None):
    """Version, tables (file and hash) and options of a run.

    No date: the same input and seed give byte-identical results; the date of a report is in
    its manifest (:data:`phasefit.report.folder.MANIFEST`)."""
    tables = {}
    for key in FAMILIES:
        text = (resources.files("phasefit.minimal.data")
                / table_filename(key)).read_text(encoding="utf-8")
        meta = json.loads(text.splitlines()[0][2:])
        tables[key] = {"file": f"phasefit/minimal/data/{table_filename(key)}",
                       "sha256": _sha256(text), "created": meta.get("created")}
    return {"phasefit_version": __version__, "input": str(input_path) if input_path else None,
            "tables": tables, "seed": options.seed, "threshold": options.threshold,
            "walkers": options.walkers, "tau_multiple": options.tau_multiple,
            "max_steps": options.max_steps, "omega0_prior": options.omega0_prior,
            "model_error_c_over_a": options.model_error_c_over_a,
            "model_error_phi": options.model_error_phi,
            "calibration_sims": options.calibration_sims}


def assessment_json(assessments, options, input_path=None, skipped=()):
    """The summary.json object: ``phasefit_version``, ``unit``, ``samples`` (+ provenance)."""
    out = {"phasefit_version": __version__, "unit": UNIT,
           "samples": [a.as_dict() for a in assessments],
           "provenance": provenance(options, input_path)}
    if skipped:
        out["skipped_rows"] = [{"line": e.line, "sample": e.sample, "error": str(e)}
                               for e in skipped]
    return out


def plot_files(assessment, stem):
    """The report's figures for one sample: ``(caption, path relative to the report folder)``.

    ``stem`` is the sample's safe, unique file-name stem
    (:func:`phasefit.report.folder.file_stems`). The single list that both the figure writer
    and ``summary.md`` use, so that every embedded image exists.
    """
    if assessment.verdict is not None or not assessment.results:
        return []                  # not applicable, or cubic surfaces only: no family plot
    out = [("measurement against the family curves", f"plots/{stem}_plane.png")]
    for r in assessment.results:
        name = get_family(r.family).name
        for i, m in enumerate(r.reported_modes, 1):
            out.append((f"{name} mode {i}: {m['branch']}/{m['labyrinth']} surface at its "
                        f"median omega0", f"plots/{stem}_{r.family}_surface_{m['branch']}_"
                        f"{m['apolar_labyrinth']}.png"))
        out += [(f"{name}: omega0 posterior per mode", f"plots/{stem}_{r.family}_omega0.png"),
                (f"{name}: corner plot (MCMC)", f"plots/{stem}_{r.family}_corner.png"),
                (f"{name}: trace plot (MCMC)", f"plots/{stem}_{r.family}_trace.png")]
    return out


def _md_q(q, digits=4):
    if q is None:
        return "-"
    mc = f", MC ±{q['mc_error']:.1g}" if q.get("mc_error") is not None else ""
    return (f"{q['median']:.{digits}g} ({q['q16']:.{digits}g} to {q['q84']:.{digits}g}{mc})")


_MD_PACKING = (("cell volume V (nm³)", "cell_volume"),
               ("interface area S per cell (nm²)", "interface_area_per_cell"),
               ("apolar volume (nm³)", "apolar_volume"),
               ("mean apolar thickness t (nm)", "apolar_thickness"),
               ("largest distance to the surface, apolar labyrinth (nm)", "max_distance_apolar"),
               ("area per molecule (nm²)", "area_per_molecule"),
               ("t / l_max", "thickness_over_chain_length"))


def _md_family(r, threshold):
    fam = get_family(r.family)
    reported = r.reported_modes
    rejected = r.verdict == "inconsistent"
    lines = [f"### {fam.name} ({fam.space_group}): **{r.verdict.upper()}**", "",
             f"{r.reason}.", "",
             *([f"**Not unique:** {_also_text(r, threshold)}.", ""]
               if r.also_consistent else []),
             f"Calibrated {_p_value_text(r, threshold, '±')} (parametric bootstrap from the "
             f"best-fit member; "
             f"threshold {threshold:g}). " + _settings_line(r).strip().capitalize() + ".", ""]
    if r.cell_from_peaks:
        text = _peak_cell_line(r, "±")
        lines += [text[0].upper() + text[1:] + ".", ""]
    if rejected:
        lines += [f"> **Conditional on a rejected model.** The data reject {fam.name}; the "
                  f"numbers below describe its least-bad members, not the sample.", ""]
    sens = r.prior_sensitivity
    other = {(m["branch"], m["apolar_labyrinth"]): m["probability"] for m in sens["modes"]}
    for lab in ("first", "second"):         # a mode across the maximum: both halves
        other[("across", lab)] = other[("left", lab)] + other[("right", lab)]
    lines += [f"| mode (branch/apolar) | P (exact grid) | P (MCMC check) | P ({sens['prior']} "
              f"prior) | ω0 (median, 16-84 %) | c/a | φ_apolar | σ = S/V^(2/3) |",
              "|---|---|---|---|---|---|---|---|"]
    for m in reported:
        lines.append(f"| {m['branch']}/{m['labyrinth']} | {m['probability']:.3f} | "
                     f"{m['probability_mcmc']:.3f} | "
                     f"{other[(m['branch'], m['apolar_labyrinth'])]:.3f} | "
                     f"{_md_q(m['omega0'])} | {_md_q(m['c_over_a'])} | "
                     f"{_md_q(m['phi_apolar'])} | {_md_q(m['sigma'])} |")
    lines.append("")
    for m in r.modes_across:
        lines += [f"{m['branch']}/{m['labyrinth']}: {_mode_title(m)}, {_mode_p_text(m)}: the "
                  f"posterior runs as one bump through the maximum, so its halves are not "
                  f"modes of their own.", ""]
    if len(reported) > 1:
        odds = reported[0]["probability"] / reported[1]["probability"]
        lines += [f"Mode odds {reported[0]['branch']}/{reported[0]['labyrinth']} : "
                  f"{reported[1]['branch']}/{reported[1]['labyrinth']} = {_odds_text(odds)} "
                  f"(Kass & Raftery). Modes below 1 % are not listed.", ""]
    lines.append(f"Prior sensitivity: largest mode-probability shift under the {sens['prior']} "
                 f"ω0 prior {sens['max_probability_shift']:.3f} — "
                 + ("**flagged (> 0.1): the prior matters**." if sens["flagged"]
                    else "not flagged (≤ 0.1)."))
    lines += ["", "Packing per mode (median, 16-84 %):", "",
              "| quantity | " + " | ".join(f"{m['branch']}/{m['labyrinth']}" for m in reported)
              + " |", "|---|" + "---|" * len(reported)]
    for label, key in _MD_PACKING:
        if any(key in m["packing"] for m in reported):
            lines.append(f"| {label} | " + " | ".join(_md_q(m["packing"].get(key))
                                                     for m in reported) + " |")
    if any("chains_fill_apolar_labyrinth" in m["packing"] for m in reported):
        lines.append("| chains fill the apolar labyrinth? | " + " | ".join(
            m["packing"].get("chains_fill_apolar_labyrinth", {}).get("verdict", "-")
            for m in reported) + " |")
    d = r.diagnostics
    lines += ["", f"Sampler check: {'converged' if d['converged'] else '**NOT CONVERGED**'}, "
              f"largest MCMC-grid difference {d['grid_max_abs_diff']:.3f} (tolerance "
              f"{d['grid_tolerance']:.3f}).", ""]
    return lines


def _md_posterior_files(entry):
    """summary.md's one paragraph on the ArviZ posterior files (none without an entry)."""
    if entry is None:
        return []
    if entry["written"]:
        return ["Chains: `chains/<sample>_<family>.csv` and, for ArviZ, "
                "`chains/<sample>_<family>.nc` (InferenceData: `arviz.from_netcdf(path)`; "
                "posterior `omega0`, `second_labyrinth_apolar`, `a_nm`, sample_stats `lp`; "
                "chain = walker, draw = kept step).", ""]
    return [f"Chains: `chains/<sample>_<family>.csv`; no ArviZ posterior files (`.nc`): "
            f"{_md_name(entry['reason'])}.", ""]


def markdown_lines(assessments, data, threshold, plots, stems):
    """The lines of summary.md, yielded sample by sample, so that a batch of any size is
    written without holding its whole text (``assessments`` may be a :class:`SpilledList`).
    """
    prov = data["provenance"]
    lines = ["# phasefit assessment", "",
             f"phasefit {__version__}; lengths in nm, volumes nm³, areas nm²; input "
             f"{_md_name(str(prov['input']))}; seed {prov['seed']}; p-value threshold "
             f"{threshold:g} "
             f"(calibrated by {prov['calibration_sims']} bootstrap simulations); ω0 prior "
             f"{prov['omega0_prior']}; model error c/a {prov['model_error_c_over_a']:g}, "
             f"φ_apolar {prov['model_error_phi']:g}.", "",
             f"Labyrinths: S'-S'' has S' (first) and S'' (second), H'-T has H' (first) and T "
             f"(second); a mode is a branch of the family (left or right of its c/a maximum) "
             f"and the labyrinth holding the apolar chains. {KASS_RAFTERY}.", "",
             *_md_posterior_files(data.get("posterior_files")),
             "## Overview", "",
             "One row per sample: each family's verdict, the most probable mode of the family "
             "in the lead (the consistent one; of two, the one the Bayes factor favours) and "
             "the Bayes factor.", "",
             "| " + " | ".join(OVERVIEW_COLUMNS) + " |",
             "|" + "---|" * len(OVERVIEW_COLUMNS)]
    for a in assessments:
        yield from lines
        row = overview_row(a)
        link = f"[{_md_name(row[0])}](#sample-{stems[a.sample.sample]})"
        lines = ["| " + " | ".join((link, _md_name(row[1]), *row[2:])) + " |"]
    lines += ["", "Per family:", "",
              "| sample | family | verdict | calibrated p | most probable mode (P) | ω0 "
              "(median, 16-84 %) | other modes | t (nm) |",
              "|---|---|---|---|---|---|---|---|"]
    for a in assessments:
        yield from lines
        lines = []
        link = f"[{_md_name(a.sample.sample)}](#sample-{stems[a.sample.sample]})"
        if a.verdict is not None:
            lines.append(f"| {link} | - | {a.verdict} | - | - | - | - | - |")
            continue
        for r in a.results:
            top, *rest = r.reported_modes
            verdict = ("**inconsistent** (numbers conditional on the rejected model)"
                       if r.verdict == "inconsistent" else r.verdict)
            # "p = 0.35 ± 0.02" -> "0.35 ± 0.02"; a bound keeps its sign: "< 0.001".
            p_cell = _p_value_text(r, threshold, "±").removeprefix("p = ").removeprefix("p ")
            lines.append(
                f"| {link} | {get_family(r.family).name} | {verdict} | {p_cell} | "
                f"{top['branch']}/{top['labyrinth']} ({top['probability']:.3f}) | "
                f"{_md_q(top['omega0'])} | "
                + (", ".join(f"{m['branch']}/{m['labyrinth']} ({m['probability']:.3f})"
                             for m in rest) or "-")
                + f" | {_md_q(top['packing']['apolar_thickness'], 3)} |")
    if data.get("skipped_rows"):
        lines += ["", f"**{len(data['skipped_rows'])} row(s) of the input were not assessed "
                      f"(--keep-going):**", ""]
        lines += [f"- {_md_name(e['error'])}" for e in data["skipped_rows"]]
    for a in assessments:
        yield from lines
        lines = []
        s = a.sample
        # An explicit anchor: heading anchors differ between renderers for non-ASCII names
        # and collide for names that differ only in punctuation; the file stem is unique.
        lines += ["", f'<a id="sample-{stems[s.sample]}"></a>', "",
                  f"## Sample {_md_name(s.sample)}", "",
                  f"Input line {s.line}, lattice {_md_name(s.lattice)}: {_cell_text(s, '±')}, "
                  f"φ_apolar = {_value_with_error(s.phi_apolar, s.phi_err, '±')}.", ""]
        for note in s.notes:
            lines += [f"> **Note:** {note}.", ""]
        if a.verdict is not None:
            lines += [f"**{a.verdict.upper()}**: {_md_name(a.reason)}.", ""]
            continue
        for r in a.results:
            lines += _md_family(r, threshold)
        lines += cubic_markdown_lines(a, threshold)
        bayes = [line.strip() for line in _bayes_lines(a)]
        if bayes:
            lines += bayes + [""]
        hint = a.next_measurement
        if hint:
            lines += [f"**What to measure next:** {hint['statement']}", ""]
        if plots:
            for caption, path in plot_files(a, stems[s.sample]):
                lines += [f"![{_md_name(s.sample)}: {caption}]({path})", ""]
        text = format_sample(a, threshold, plots)
        # A fence longer than any run of backticks in the text: user text cannot close it.
        fence = "`" * max(3, 1 + max((len(m) for m in re.findall(r"`+", text)), default=0))
        lines += ["<details><summary>terminal text</summary>", "", fence, text, fence, "",
                  "</details>"]
    lines += ["", "## Provenance", "", "```json", json.dumps(prov, indent=2), "```", ""]
    yield from lines


def _md_name(name):
    """User-given text (a sample name, a lattice, a file name, a row error) as Markdown
    text: punctuation that would start a table cell, a link, emphasis, code or HTML is
    escaped, ``&`` as an entity, and a line break becomes a space."""
    text = re.sub(r"[\r\n\u2028\u2029]+", " ", name).replace("&", "&amp;")
    return re.sub(r"([\\`*_{}\[\]<>()#|!~])", r"\\\1", text)


def sample_figures(assessment, stem):
    """Yield ``(figure, file name)`` for every figure of one sample (see :func:`plot_files`).

    Not-applicable samples get none; each reported mode gets a picture of its median member,
    titled with the mode, its probability and ω0.
    """
    from ..mesh import render_member
    from .plots import plot_corner, plot_omega0_modes, plot_plane, plot_trace

    names = iter(Path(path).name for _, path in plot_files(assessment, stem))
    if assessment.verdict is not None or not assessment.results:
        return
    yield plot_plane(assessment), next(names)
    for r in assessment.results:
        fam = get_family(r.family)
        for i, m in enumerate(r.reported_modes, 1):
            fig = render_member(r.family, m["omega0"]["median"],
                                apolar=m["apolar_labyrinth"])
            rejected = " - CONDITIONAL ON A REJECTED MODEL" if r.verdict == "inconsistent" else ""
            name = assessment.sample.sample
            name = name if len(name) <= 40 else name[:39] + "…"      # as the other figures
            fig.suptitle(f"sample {name}, {fam.name} mode {i} of "
                         f"{len(r.reported_modes)}: {_mode_title(m)}, {_mode_p_text(m)}, "
                         f"median omega0 = "
                         f"{m['omega0']['median']:.4f}{rejected}", fontsize=11)
            yield fig, next(names)
        yield plot_omega0_modes(r, assessment.sample.sample), next(names)
        yield plot_corner(r, assessment.sample.sample), next(names)
        yield plot_trace(r, assessment.sample.sample), next(names)


def _write_plots(assessments, path_for, stems):
    """Write each sample's figures to ``path_for("<name>.png")`` (the report folder's
    ``plots/``), file names from ``stems`` (sample name -> safe unique stem)."""
    import matplotlib.pyplot as plt

    written = []

    def save(fig, name):
        path = path_for(name)
        fig.savefig(path, dpi=110, metadata={"Software": None}, bbox_inches="tight")
        plt.close(fig)
        written.append(path)

    for a in assessments:
        for fig, name in sample_figures(a, stems[a.sample.sample]):
            save(fig, name)
    return written
