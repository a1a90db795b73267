"""Indexing results as plain data: JSON records, ``assess`` rows and terminal text.

Lengths in nm, q in 1/nm throughout.
"""

import math
import textwrap
from typing import NamedTuple

import numpy as np

from .coexistence import pair_line, pair_record
from .indexing import DECISION_DELTA
from .peaks import MAX_CANDIDATES
from .ratios import distinguishing_lines, ratio_table

__all__ = ["ASSESS_LATTICES", "CRITERION", "RATIO_LEGEND", "SeriesPoint", "assess_row",
           "distinguishing_text",
           "cubic_cells", "family_cells", "measured_range", "ratio_lines", "sample_record",
           "series_point", "solution_record", "summary_text"]

CRITERION = (f"ranked by score = -2 ln(evidence), Laplace approximation (peak positions, "
             f"unrelated peaks, unobserved calculated lines, an Occam term per free length; "
             f"lower is better); decided when the best beats every rival and the no-lattice "
             f"model by >= {DECISION_DELTA:g} (2 ln Bayes factor, 'strong'); figure_of_merit "
             f"is de Wolff's M_N, N = min(20, indexed peaks)")

#: Lattices whose best solutions become ``assess`` rows, with the lattice word ``assess`` reads.
ASSESS_LATTICES = {"tetragonal": "tetragonal", "hexagonal": "hexagonal"}
#: The cubic lattices ``assess`` judges (against the P, D and G surfaces): a decided one gets
#: a row with a and a_err (a cubic cell has one length; c is left empty).
ASSESS_CUBIC_LATTICES = ("cubic-Im3m", "cubic-Pn3m", "cubic-Ia3d")


class SeriesPoint(NamedTuple):
    """What the series figure needs of one sample: its name, whether it is decided, and
    its best solution's lattice and lengths (nm); lattice None when nothing indexed."""

    sample: str
    decided: bool
    lattice: str = None
    a: float = None
    a_err: float = None
    c: float = None
    c_err: float = None


def series_point(result):
    """The :class:`SeriesPoint` of a :class:`~.profile_series.Result` (a few numbers: kept
    for the series figure when the result itself, with its arrays, is let go)."""
    ix = result.indexing
    b = ix.best
    if b is None:
        return SeriesPoint(ix.sample, bool(ix.decided))
    return SeriesPoint(ix.sample, bool(ix.decided), b.lattice.name, b.a, b.a_err, b.c, b.c_err)


def _f(x):
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else float(x)


def measured_range(result):
    """The q range (1/nm) a sample was measured over, as its indexing took it.

    A profile's first and last q; a peak list cut with ``--q-range`` that range; any other
    peak list from 0 to its last peak plus 3 errors (the default of
    :func:`~.indexing.index_peaks`).
    """
    ix = result.indexing
    task = result.task
    if task.is_profile:
        lo, hi = float(task.q[0]), float(task.q[-1])
    elif (task.meta or {}).get("q_range") is not None:
        lo, hi = (float(v) for v in task.meta["q_range"])
    elif len(ix.q):
        lo, hi = 0.0, float(ix.q[-1] + 3 * ix.q_err[-1])
    else:
        return (0.0, 0.0)
    return (lo, max(hi, float(ix.q[-1])) if len(ix.q) else hi)


def solution_record(sol, best_score, q, hkl_user=None, q_range=None):
    """One solution as the JSON record of the ``index`` command.

    ``ratios`` is :func:`~.ratios.ratio_table` over ``q_range`` (default 0 to the last peak).
    """
    if q_range is None:
        q_range = (0.0, float(np.max(q)))
    peaks = []
    for i in np.nonzero(sol.indexed)[0]:
        rec = {"q": float(q[i]), "hkl": [int(v) for v in sol.hkl[i]],
               "q_calc": float(sol.q_calc[i])}
        if hkl_user is not None and hkl_user[i] is not None:
            rec["hkl_user"] = list(hkl_user[i])
        peaks.append(rec)
    return {"lattice": sol.lattice.name, "symbol": sol.lattice.symbol,
            "a": sol.a, "a_err": sol.a_err, "c": sol.c, "c_err": sol.c_err,
            "ac_corr": sol.ac_corr, "chi2": float(sol.chi2), "dof": int(sol.dof),
            "figure_of_merit": _f(sol.figure_of_merit), "score": float(sol.score),
            "delta_score": float(sol.score - best_score), "n_calculated_lines": int(sol.n_lines),
            "peaks": peaks,
            "unindexed": [float(v) for v in q[~sol.indexed]],
            "ratios": ratio_table(sol, q, q_range)}


def sample_record(result):
    """One sample (a :class:`~.profile_series.Result`) as the JSON record of the ``index`` command.

    ``coexisting`` is the best pair of phases (:func:`.coexistence.pair_record`), or None when
    pairs were not searched or none was found.

    ``sigma_estimated`` (a profile without a sigma column) and ``masked_bins`` (NaN/inf I or
    sigma <= 0, skipped) say how the input was read; a peak list has false and 0. Each
    solution's ``ratios`` is its :func:`~.ratios.ratio_table`; ``distinguishing_lines`` is
    :func:`~.ratios.distinguishing_lines`: for the best solution and each competitor, the
    first line each predicts where the other has none (empty for a decided sample).
    """
    ix = result.indexing
    best_score = ix.best.score if ix.best else float("nan")
    meta = result.task.meta or {}
    q_range = measured_range(result)
    rec = {"sample": ix.sample, "source": result.task.source,
           "sigma_estimated": bool(meta.get("sigma_estimated", False)),
           "masked_bins": int(meta.get("masked_bins", 0)), "decided": bool(ix.decided),
           "verdict": ix.verdict, "competitors": list(ix.competitors),
           "coexisting": pair_record(ix),
           "score_no_lattice": _f(ix.score_none),
           "user_hkl_constraints": int(ix.user_hkl_constraints),
           "solutions": [solution_record(s, best_score, ix.q, ix.hkl_user, q_range)
                         for s in ix.solutions],
           "distinguishing_lines": distinguishing_lines(ix, q_range)}
    f = result.fitted
    if f is not None:
        # a broad feature is not fitted: its errors, area and eta are null
        rec["fitted_peaks"] = [
            {"q": float(f.q[i]), "q_err": _f(f.q_err[i]), "fwhm": float(f.fwhm[i]),
             "fwhm_err": _f(f.fwhm_err[i]), "area": _f(f.area[i]),
             "area_err": _f(f.area_err[i]), "eta": _f(f.eta[i]), "flags": f.flags[i],
             "kind": f.kind[i], "indexed_input": bool(f.bragg[i])}
            for i in range(len(f))]
        rec["candidates_left_out"] = int(f.candidates_left_out)
        rec["spikes_removed"] = int(f.spikes_removed)
    return rec


def assess_row(indexing):
    """The ``assess`` input row of a sample whose best solution, or one of whose undecided
    candidates, is tetragonal or hexagonal, or whose best solution is decided as one of the
    cubic lattices of :data:`ASSESS_CUBIC_LATTICES`.

    A decided sample gets its cell (a cubic one a and a_err only, c empty). An undecided one
    never goes on as one lattice with one cell: its candidates' cells differ (the same peaks
    give a = 8.00 nm tetragonal and 9.24 nm hexagonal), so its row leaves a, a_err, c, c_err,
    ac_corr empty, its lattice is ``unknown`` when both lattices are candidates (else the one
    that is), and its note names the candidates with their cells: ``assess --peaks`` then judges
    each family on its own cell, with the peak evidence in the Bayes factor (without ``--peaks``
    such a row is an error that says so).

    Returns
    -------
    dict or None
        sample, lattice, a, a_err, c, c_err, ac_corr, unit (nm) and a note; the
        volume-fraction columns are left empty. None when no candidate is tetragonal or
        hexagonal.
    """
    best = indexing.best
    if best is None:
        return None
    if indexing.decided:
        pair = getattr(indexing, "coexisting", None)
        if pair is not None:        # two phases decided: the row takes the phase assess reads
            best = next((s for s in pair.solutions if s.lattice.name in ASSESS_LATTICES), None)
            if best is None:
                return None
        if best.lattice.name in ASSESS_CUBIC_LATTICES:
            return {"sample": indexing.sample, "lattice": best.lattice.name,
                    "a": f"{best.a:.6g}", "a_err": f"{best.a_err:.3g}", "c": None,
                    "c_err": None, "ac_corr": None, "unit": "nm", "phi_apolar": None,
                    "phi_err": None, "notes": "indexed: " + indexing.verdict.replace(",", ";")}
        if best.lattice.name not in ASSESS_LATTICES:
            return None
        return {"sample": indexing.sample, "lattice": ASSESS_LATTICES[best.lattice.name],
                "a": f"{best.a:.6g}", "a_err": f"{best.a_err:.3g}", "c": f"{best.c:.6g}",
                "c_err": f"{best.c_err:.3g}", "ac_corr": f"{best.ac_corr:.4f}", "unit": "nm",
                "phi_apolar": None, "phi_err": None,
                "notes": "indexed: " + indexing.verdict.replace(",", ";")}
    names = [best.lattice.name, *indexing.competitors]
    covered = [s for s in indexing.solutions
               if s.lattice.name in names and s.lattice.name in ASSESS_LATTICES]
    if not covered:
        return None
    cells = "; ".join(f"{s.lattice.name} a = {s.a:.6g} nm, c = {s.c:.6g} nm (Δscore "
                      f"{s.score - best.score:.1f})" for s in covered)
    lattice = ("unknown" if len(covered) > 1 else ASSESS_LATTICES[covered[0].lattice.name])
    return {"sample": indexing.sample, "lattice": lattice, "a": None, "a_err": None,
            "c": None, "c_err": None, "ac_corr": None, "unit": "nm", "phi_apolar": None,
            "phi_err": None,
            "notes": (f"indexed, {indexing.verdict.replace('undecided', 'UNDECIDED', 1)}"
                      f"; no single cell; candidates for assess: {cells}; assess this row with "
                      f"--peaks, which judges each family on its own cell").replace(",", ";")}


def family_cells(indexing):
    """Each family's own lattice as indexed: what ``assess --peaks`` would take per family.

    Besides the cell, each entry carries ``log_peak_evidence``, the factor by which the peaks
    enter a family's evidence when the family's own prior on (a, c) replaces the indexing's:
    in the Laplace approximation the peak likelihood is
    L(a, c) ~ L_max exp(-1/2 d^T Sigma^-1 d) = L_max 2 pi sqrt(det Sigma) N((a, c); cell, Sigma),
    so ln p(peaks, phi | family) = ln L_max + ln(2 pi) + 1/2 ln det Sigma + ln Z_assess(family),
    where Z_assess is the evidence ``assess`` computes with (a, c) measured as the cell with
    covariance Sigma. Adding ``log_peak_evidence`` to each family's log evidence therefore
    compares the families with the peak evidence included.

    Returns
    -------
    dict
        ``{"tetragonal": cell, "hexagonal": cell}`` for the lattices among the solutions,
        cell = dict(a, a_err, c, c_err, ac_corr (nm), log_peak_evidence, delta_score (score
        above the best solution of the sample; 0 for the best), decided). A lattice that
        indexes too few peaks to fix a and c is absent.
    """
    best = indexing.best
    out = {}
    for sol in indexing.solutions:
        if sol.lattice.name in ASSESS_LATTICES and sol.lattice.name not in out:
            logdet = float(np.linalg.slogdet(sol.cov)[1])
            out[sol.lattice.name] = {
                "a": sol.a, "a_err": sol.a_err, "c": sol.c, "c_err": sol.c_err,
                "ac_corr": sol.ac_corr,
                "log_peak_evidence": float(-0.5 * sol.m2ll + np.log(2 * np.pi) + 0.5 * logdet),
                "delta_score": float(sol.score - best.score),
                "decided": bool(indexing.decided and sol is best)}
    return out


def cubic_cells(indexing):
    """Each cubic lattice's cell as indexed, for ``assess --peaks`` on the cubic surfaces.

    The one-length analogue of :func:`family_cells`: in the Laplace approximation the peak
    likelihood is L(a) ~ L_max sqrt(2 pi) a_err N(a; cell, a_err), so ``log_peak_evidence``
    = ln L_max + (1/2) ln(2 pi) + ln a_err is what the peaks add to the log evidence that
    ``assess`` computes with a measured as the cell. With one such factor per lattice
    (two lengths: ln(2 pi) + (1/2) ln det, one: (1/2) ln(2 pi) + ln a_err) the evidences of
    cubic and two-length lattices are of the same data (the peaks and phi) and compare.

    Returns
    -------
    dict
        Lattice name (``cubic-Ia3d``, ...) -> a, a_err (nm), c = a, c_err = a_err, ac_corr
        0, log_peak_evidence, delta_score, decided; for the cubic lattices among the
        solutions.
    """
    best = indexing.best
    out = {}
    for sol in indexing.solutions:
        if sol.lattice.metric == "cubic" and sol.lattice.name not in out:
            out[sol.lattice.name] = {
                "a": sol.a, "a_err": sol.a_err, "c": sol.a, "c_err": sol.a_err,
                "ac_corr": 0.0,
                "log_peak_evidence": float(-0.5 * sol.m2ll + 0.5 * np.log(2 * np.pi)
                                           + np.log(sol.a_err)),
                "delta_score": float(sol.score - best.score),
                "decided": bool(indexing.decided and sol is best)}
    return out


#: Columns of a ratio table per row: 9 keeps a row within 100 characters.
_RATIO_COLUMNS = 9
#: The legend of the ratio tables in the terminal text.
RATIO_LEGEND = ("  line ratios, ideal and seen (q_i/q_1 × the first ideal; – none seen, "
                "· outside the data):")
#: Rival pairs whose distinguishing lines the terminal text names (all are in the JSON).
_TEXT_PAIRS = 3


def ratio_lines(name, table):
    """A solution's ratio table as aligned text rows, ``ideal`` over ``seen``.

    Parameters
    ----------
    name : str
        The lattice name written in front.
    table : dict
        :func:`~.ratios.ratio_table`.

    Returns
    -------
    list of str
        Two rows per 9 lines (a longer table continues on further pairs of rows); the seen
        row is ``observed`` times √N of the first line, so that it reads against √N.
    """
    # On the scale of the ideal row, √N_first for the first line: √3 reads against 1.732.
    scale = np.sqrt(table["n"][0]) if table["n"] else 1.0
    seen = [("·" if not inside else "–") if v is None else f"{v * scale:.3f}"
            for v, inside in zip(table["observed"], table["in_range"])]
    ideal = table["ideal_text"]
    out = []
    for start in range(0, len(ideal), _RATIO_COLUMNS):
        cols = range(start, min(start + _RATIO_COLUMNS, len(ideal)))
        width = [max(len(ideal[j]), len(seen[j])) for j in cols]
        label = name if start == 0 else ""
        out.append(f"    {label:13s} ideal  " + " : ".join(
            ideal[j].ljust(w) for j, w in zip(cols, width)).rstrip())
        out.append(f"    {'':13s} seen   " + " : ".join(
            seen[j].ljust(w) for j, w in zip(cols, width)).rstrip())
    return out


def _line_words(rec, dim):
    """'q = 1.414 (cubic-Im3m (2 0 0), √4)' for a distinguishing-line record."""
    hkl = " ".join(str(v) for v in rec["hkl"][:dim])
    root = f", {rec['root']}" if rec["root"] else ""
    where = "" if rec["in_range"] else ", beyond the data"
    return f"q = {rec['q']:.4g} ({rec['lattice']} ({hkl}){root}{where})"


def distinguishing_text(records, dims):
    """One wrapped paragraph per rival pair: where a peak would tell the two apart.

    Parameters
    ----------
    records : list of dict
        :func:`~.ratios.distinguishing_lines` (two per pair, in pair order).
    dims : dict
        Lattice name -> dimension (how many Miller indices to write).

    Returns
    -------
    list of str
    """
    out = []
    for i in range(0, len(records), 2):
        pair = records[i:i + 2]
        a, b = pair[0]["lattices"]
        found = [r for r in pair if r["q"] is not None]
        lone = [r for r in pair if r["q"] is None]
        if found:
            text = (f"{a} and {b} index these peaks alike; a peak at "
                    + " or at ".join(_line_words(r, dims[r["lattice"]]) for r in found)
                    + " would tell them apart")
        else:
            text = f"{a} and {b} index these peaks alike"
        for r in lone:
            other = b if r["lattice"] == a else a
            text += (f"; every {r['lattice']} line up to q = {r['searched_to']:.3g} is also a "
                     f"{other} line")
        out.append(textwrap.fill(text, 100, initial_indent="  ", subsequent_indent="    "))
    return out


def summary_text(result, top=3):
    """A few lines for the terminal: the verdict, the best solutions (lengths in nm), their
    line-ratio tables and, for an undecided sample, where a peak would decide."""
    ix = result.indexing
    lines = [f"{ix.sample}: {len(ix.q)} peaks; {ix.verdict}"]
    if ix.user_hkl_constraints:
        lines.append(f"  {ix.user_hkl_constraints} peak(s) indexed as the file's hkl column says "
                     f"(a lattice without such a line is not a candidate)")
    best_score = ix.best.score if ix.best else 0.0
    coexisting = pair_line(ix)          # under the verdict, which names or rivals the pair
    if coexisting:
        lines.append(coexisting)
    for s in ix.solutions[:top]:
        c = "" if s.c is None else f", {'b' if s.lattice.name == 'rect2d' else 'c'} = " \
            f"{s.c:.6g} ± {s.c_err:.2g} nm (corr {s.ac_corr:+.2f})"
        lines.append(f"  {s.lattice.name:13s} a = {s.a:.6g} ± {s.a_err:.2g} nm{c}; "
                     f"χ² = {s.chi2:.1f}/{s.dof}; indexed {int(s.indexed.sum())}/{len(ix.q)} "
                     f"of {s.n_lines} lines; M = {s.figure_of_merit:.3g}; "
                     f"Δscore = {s.score - best_score:.1f}")
    if ix.solutions:
        q_range = measured_range(result)
        lines.append(RATIO_LEGEND)
        for s in ix.solutions[:top]:
            lines.extend(ratio_lines(s.lattice.name, ratio_table(s, ix.q, q_range)))
        dims = {s.lattice.name: s.lattice.dim for s in ix.solutions}
        records = distinguishing_lines(ix, q_range)
        lines.extend(distinguishing_text(records[:2 * _TEXT_PAIRS], dims))
        if len(records) > 2 * _TEXT_PAIRS:
            lines.append(f"  ({len(records) // 2 - _TEXT_PAIRS} more rival pairs' "
                         f"distinguishing lines in the JSON)")
    f = result.fitted
    if f is not None and len(f):
        bragg = np.array([k == "bragg" for k in f.kind], bool)
        flagged = [f"{f.q[i]:.4g} ({f.flags[i]})" for i in range(len(f))
                   if f.flags[i] and bragg[i]]
        if bragg.any():
            lines.append(f"  fitted peaks: {int(bragg.sum())}, FWHM "
                         f"{f.fwhm[bragg].min():.3g}-{f.fwhm[bragg].max():.3g} 1/nm"
                         + (f"; flagged: {', '.join(flagged)}" if flagged else "")
                         + ("; edge peaks not indexed" if any("edge" in x for x in flagged)
                            else ""))
        if not bragg.all():
            lines.append("  broad features (not indexed): " + ", ".join(
                f"q = {f.q[i]:.4g}, FWHM {f.fwhm[i]:.3g} 1/nm" for i in np.nonzero(~bragg)[0]))
        if f.spikes_removed:
            lines.append(f"  {f.spikes_removed} single-bin spikes left out of the peak search")
        if f.candidates_left_out:
            lines.append(f"  {f.candidates_left_out} weaker candidate peaks not fitted (at most "
                         f"the {MAX_CANDIDATES} most prominent are)")
    return "\n".join(lines)
