"""Two coexisting phases: a pair of lattices scored on the single-lattice evidence scale.

Definition
----------
Lyotropic patterns often hold two phases at once (Ia3d + Pn3m near the Bonnet ratio
a_Ia3d / a_Pn3m = 1.576, a cubic or hex2d phase with a lamellar one). The two-phase model
explains each observed peak as a line of phase A, a line of phase B, or an unrelated peak,
and its score is -2 ln(evidence) in the Laplace approximation with the terms of
:mod:`.indexing` (whose docstring defines them), the line terms counted per phase::

    score = sum over indexed peaks (by A or B) of [r_i^2 + ln(2 pi q_err_i^2)]
            + 2 n_u ln W                                  (n_u peaks unrelated, W the q range)
            + sum over phases P of [2 ln(N_P + 1) + 2 ln C(N_P, n_P)]      (detection)
            + 2 ln[(n + 2)! / (2 n_A! n_B! n_u!)]                          (categories)
            + occam(A) + occam(B)                          (every length of both cells)
            + prior

N_P is the number of distinct calculated lines of phase P from the start of the data to the
last observed peak of the whole list (a line P predicts inside the data and that is not seen
counts against P, also above P's own last peak), n_P the peaks P indexes.

The category term generalises the single-lattice count term, 2 ln(n + 1) + 2 ln C(n, n_u)
(each peak indexed or unrelated, the rate uniform, Beta(1, 1)): each peak is of phase A, of
phase B or unrelated, the three rates uniform (Dirichlet(1, 1, 1)), so a given assignment has
P = 2 n_A! n_B! n_u! / (n + 2)!. It is what saying *which* peaks belong to the second phase
costs: without it a second phase would get that choice for free and win on two stray peaks
whose ratio happens to match two lines of some lattice (which among twelve lattices and their
line ratios happens to about one list in three with two stray peaks). With one phase
(n_B = 0, two categories) every term is exactly the single-lattice score.

A peak is indexed by at most one phase: when it lies within the assignment window of a line of
each, it takes the line with the smaller normalised residual, and the other phase's line then
counts as unobserved. A phase therefore gains nothing from a peak the other phase already
explains, and splitting one phase's lines between two lattices pays two Occam terms, two
detection terms and the category term for no better fit. Each phase must index at least as
many peaks as it has lengths (each cell is fixed by its own peaks).

Prior cost of the second phase
------------------------------
The single-lattice candidates compete without a prior term, which gives each of the K
candidates of the run the same prior mass. Two phases are given the same total prior mass as
one phase (even prior odds on "one phase" against "two phases"), spread evenly over the
K (K - 1) / 2 unordered pairs of distinct candidates. Against a single lattice a pair then pays

    prior = 2 ln[(1/(2K)) / (1/(K (K - 1)))] = 2 ln((K - 1) / 2),

3.4 for the twelve candidates: the cost of having more pairs than single lattices to choose
from. It is floored at 0 (K <= 3), so that no pair is a priori more probable than a single
lattice.

Search
------
Only lattices of the run that have a single-lattice solution take part, each with its best
single solution. For the pair (A, B), in both directions: A's best solution; B searched on the
peaks A leaves unindexed (the single-lattice search of :mod:`.indexing`, its best trial cell
refined); when B's lines also claim two or more of A's peaks, A searched again on the peaks
B's lines leave (A's best single cell may be a supercell that also catches B's lines, Pn3m at
a sqrt(2) taking lamellar orders, which refinement does not undo); then, from each start,
assigning every peak to the better of the two cells and refining each cell on its own peaks
(:func:`.indexing.refine`) until the assignment repeats. The best result per pair is kept.
Pairs of two cells of one lattice (two lamellar phases) are not considered.

Verdict
-------
A pair is decided ("A + B coexisting") when it beats the best single lattice and the "none"
model by Δscore >= DECISION_DELTA and no other pair comes within DECISION_DELTA of it (other
than one that differs only by a nested extension of a phase, as for single lattices). A pair
better than the best single lattice by less leaves the sample undecided between one phase and
two. A pair that scores worse than the best single lattice changes nothing.

Validation
----------
``tests/scattering/test_coexistence.py``: merged synthetic lists of Ia3d + Pn3m at the Bonnet
ratio, Pn3m + lamellar and hex2d + lamellar are decided as the pair with both cells within 3.5
reported errors; single-lattice lists of every candidate (a missing line, one or two unrelated
peaks) are not called coexisting; one phase through :func:`pair_score` gives the
single-lattice score.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from .indexing import (
    _NEEDED,
    ASSIGN_SIGMA,
    DECISION_DELTA,
    _de_wolff,
    _delta,
    _distinct,
    _in_range,
    _log_binom,
    _nested,
    _occam,
    _search,
    _unique_assignment,
    refine,
)

__all__ = [
    "Pair",
    "find_pairs",
    "judge_pairs",
    "pair_line",
    "pair_prior",
    "pair_record",
    "pair_score",
]

_TWO_PI = 2 * np.pi
#: Alternations of assignment and refinement of the two cells; the assignment settles in two
#: or three on every synthetic case (a cell moves by less than its error once its peaks are
#: fixed).
_MAX_ROUNDS = 5


@dataclass
class Pair:
    """Two coexisting phases explaining one peak list; lengths in nm, q in 1/nm.

    Attributes
    ----------
    solutions : tuple of two Solution
        The two cells, in the order of the run's candidates. Each is refined on its own peaks;
        its ``indexed``, ``hkl`` and ``q_calc`` cover the whole peak list (a peak of the other
        phase is not indexed by this one), ``n_lines`` counts its lines up to the last observed
        peak of the list. Their ``score`` and ``m2ll`` are nan: only the pair has a score.
    score : float
        -2 ln(evidence) of the two-phase model, prior cost included (module docstring).
    m2ll : float
        -2 ln L at the refined cells (the score without the Occam terms and the prior).
    prior : float
        Prior cost of the second phase included in ``score``.
    assignment : (n,) int array
        Per peak: 0 (first phase), 1 (second phase) or -1 (unrelated).
    """

    solutions: tuple
    score: float
    m2ll: float
    prior: float
    assignment: np.ndarray = field(repr=False)

    @property
    def lattices(self):
        return tuple(s.lattice.name for s in self.solutions)

    @property
    def name(self):
        return " + ".join(self.lattices)

    @property
    def ratio(self):
        """a of the first phase over a of the second."""
        return self.solutions[0].a / self.solutions[1].a


def pair_prior(k):
    """Prior cost (score units) of a pair against a single lattice among ``k`` candidates:
    max(0, 2 ln((k - 1) / 2)) (module docstring)."""
    return float(max(0.0, 2 * np.log((k - 1) / 2))) if k > 1 else 0.0


def _detection(n_lines, n_i):
    """2 ln of 1/P(n_i of n_lines lines observed), rate marginalised (Beta(1, 1))."""
    n_lines = max(n_lines, n_i)
    return float(2 * (np.log(n_lines + 1) + _log_binom(n_lines, n_i)))


def _categories(counts):
    """-2 ln P of which peak is of which phase (or unrelated), the rates marginalised.

    Each peak is of one of c categories (the phases and "unrelated") with unknown rates under
    a uniform Dirichlet(1, ..., 1) prior; a given assignment with n_j peaks in category j then
    has P = (c - 1)! prod(n_j!) / (n + c - 1)!. For one phase (c = 2) this is the count term
    of :mod:`.indexing`, 1 / ((n + 1) C(n, n_u)).
    """
    from scipy.special import gammaln

    counts = np.asarray(counts, float)
    c, n = len(counts), counts.sum()
    return float(2 * (gammaln(n + c) - gammaln(c) - gammaln(counts + 1).sum()))


def _n_lines(sol, q_max, q_lo, resolution):
    _, q_line = sol.calculated_lines(q_max)
    return _distinct(q_line[q_line >= q_lo], resolution), q_line


def pair_score(sols, q, q_err, width, q_lo=0.0, prior=0.0):
    """Score of phases whose cells index disjoint subsets of the peaks.

    Parameters
    ----------
    sols : sequence of Solution
        One per phase, with ``indexed``, ``q_calc`` over the whole list (disjoint ``indexed``)
        and ``lengths``, ``cov`` from a refinement on its own peaks.
    q, q_err : (n,) arrays
        Peaks and the errors used (with the systematic term), 1/nm, ascending.
    width : float
        q range of the data (1/nm).
    q_lo : float
        Start of the data (1/nm).
    prior : float
        Prior cost added to the score.

    Returns
    -------
    score, m2ll : float
        -2 ln(evidence) and -2 ln L_max (module docstring).
    """
    n = len(q)
    q_max = q[-1] + 3 * q_err[-1]
    resolution = 0.5 * np.median(q_err)
    indexed = np.zeros(n, bool)
    m2ll, occam = 0.0, 0.0
    for s in sols:
        ok = s.indexed
        r = (q[ok] - s.q_calc[ok]) / q_err[ok]
        m2ll += float(r @ r + np.sum(np.log(_TWO_PI * q_err[ok] ** 2)))
        m2ll += _detection(_n_lines(s, q_max, q_lo, resolution)[0], int(ok.sum()))
        occam += _occam(s.lengths, s.cov, width)
        indexed |= ok
    n_u = int(n - indexed.sum())
    m2ll += 2 * n_u * np.log(width)
    m2ll += _categories([int(s.indexed.sum()) for s in sols] + [n_u])
    return float(m2ll + occam + prior), float(m2ll)


def _expand(sub, use):
    """A Solution of the peaks ``use`` as one over the whole list (the rest unindexed)."""
    n = len(use)
    idx = np.nonzero(use)[0]
    indexed = np.zeros(n, bool)
    indexed[idx] = sub.indexed
    hkl = np.zeros((n, 3), int)
    hkl[idx] = sub.hkl
    q_calc = np.full(n, np.nan)
    q_calc[idx] = sub.q_calc
    return replace(sub, indexed=indexed, hkl=hkl, q_calc=q_calc, score=float("nan"),
                   m2ll=float("nan"))


def _on_subset(sol, q, q_err, use, width, q_lo):
    """``refine`` of ``sol``'s lattice on the peaks ``use``, from ``sol``'s cell, as a
    Solution over the whole list."""
    lat = sol.lattice
    if use.sum() < lat.n_params:
        return None
    if np.array_equal(use, sol.indexed):
        # refined on exactly these peaks already (the others were not indexed, so they did
        # not enter its fit): refining again returns the same cell
        return sol
    sub = refine(lat, q[use], q_err[use], sol.lengths, width, q_lo)
    return None if sub is None else _expand(sub, use)


def _same_cell(s1, s2):
    """Whether two Solutions of one lattice have the same cell within their errors."""
    err = np.sqrt(np.diag(s1.cov) + np.diag(s2.cov))
    return bool(np.all(np.abs(s1.lengths - s2.lengths) < err))


def _residuals(sol, q, q_err, q_max):
    """|r| of each peak to its line of ``sol`` (one peak per line), inf where unindexed."""
    _, q_line = sol.calculated_lines(q_max)
    r = np.full(len(q), np.inf)
    if len(q_line):
        j, ok = _unique_assignment(q, q_err, q_line, ASSIGN_SIGMA)
        r[ok] = np.abs(q[ok] - q_line[j[ok]]) / q_err[ok]
    return r


def _joint(first, second, q, q_err, width, q_lo, cell_range):
    """Alternate assigning each peak to the better cell and refining each cell on its peaks.

    Returns the two Solutions (over the whole list) or None when a phase keeps too few peaks,
    leaves the cell range or no longer refines.
    """
    q_max = q[-1] + 3 * q_err[-1]
    sols, prev = [first, second], None
    for _ in range(_MAX_ROUNDS):
        r = np.stack([_residuals(s, q, q_err, q_max) for s in sols])
        owner = np.where(np.isfinite(r).any(0), np.argmin(r, axis=0), -1)
        key = tuple(owner)
        if key == prev:
            break
        prev = key
        new = [_on_subset(s, q, q_err, owner == k, width, q_lo) for k, s in enumerate(sols)]
        if any(s is None for s in new):
            return None
        sols = new
    if any(s.indexed.sum() < s.lattice.n_params for s in sols):
        return None
    if not all(_in_range(s.lengths[None, :], cell_range)[0] for s in sols):
        return None
    # the lines and the figure of merit of each phase up to the list's last peak
    resolution = 0.5 * np.median(q_err)
    out = []
    for s in sols:
        n_lines, q_line = _n_lines(s, q_max, q_lo, resolution)
        out.append(replace(s, n_lines=n_lines,
                           figure_of_merit=_de_wolff(q, s.q_calc, s.indexed, q_line)))
    return out


def find_pairs(res, lattices, width, q_lo=0.0, cell_range=None):
    """Every pair of the run's lattices with a solution, scored; best first.

    Each unordered pair (A, B) of lattices with a single solution is tried in both directions:
    A's best solution with B searched on the peaks it leaves, and the reverse; the better
    result is kept. No direction is skipped on a bound: a first phase that indexes peaks of
    the other phase by chance (a cubic cell with many lines at high q takes the lamellar
    orders there) gives them up in the joint refinement, so what it leaves unindexed does not
    bound what the pair explains.

    Parameters
    ----------
    res : Indexing
        The single-lattice indexing (its ``q``, ``q_err`` and ``solutions``).
    lattices : sequence of Lattice
        The run's candidates (their number sets the prior cost; their order the order of a
        pair's phases).
    width, q_lo, cell_range
        As in :func:`.indexing.index_peaks`.

    Returns
    -------
    list of Pair
        At most one per unordered pair of lattices.
    """
    q, q_err = res.q, res.q_err
    order = {lat.name: i for i, lat in enumerate(lattices)}
    best = {}
    for s in res.solutions:                 # best single solution of each lattice
        best.setdefault(s.lattice.name, s)
    if len(best) < 2:
        return []
    n = len(q)
    Q, sQ = (q / _TWO_PI) ** 2, 2 * q * q_err / _TWO_PI ** 2
    prior = pair_prior(len(lattices))
    searched = {}

    def search_rest(lat, rest):
        # the second phase's cell from the peaks the first leaves unindexed; the same rest
        # recurs (for instance the peaks of one phase left by every cell of the other)
        key = (lat.name, rest.tobytes())
        if key not in searched:
            # one refined trial cell: the joint refinement moves it on all the peaks
            sub = _search(lat, q[rest], q_err[rest], Q[rest], sQ[rest], width, q_lo,
                          cell_range, n_refine=1)
            searched[key] = None if sub is None else _expand(sub, rest)
        return searched[key]

    q_max = q[-1] + 3 * q_err[-1]
    found = {}
    for one, other in ((a, b) for a in best for b in best if a != b):
        s1 = best[one]
        s2 = search_rest(best[other].lattice, ~s1.indexed)
        if s2 is None:
            continue
        # The first phase again, on the peaks the second's lines leave (over the whole list):
        # its best single cell may be
        # one that also catches the other phase's lines (Pn3m at a sqrt(2) taking lamellar
        # orders), which refining it on its own peaks does not undo.
        takes = np.isfinite(_residuals(s2, q, q_err, q_max))
        firsts = [s1]
        if (takes & s1.indexed).sum() >= 2:
            # only when the second phase's lines claim peaks of the first: one chance peak
            # is common and not worth another search
            again = search_rest(s1.lattice, ~takes)
            if again is not None and not _same_cell(again, s1):
                firsts.append(again)
        key = tuple(sorted((one, other), key=order.__getitem__))
        for f in firsts:
            start = (f, s2) if key[0] == one else (s2, f)
            old = found.get(key)
            if old is not None and all(_same_cell(x, y) for x, y in zip(start, old.solutions)):
                continue            # starts where an earlier start ended
            sols = _joint(*start, q, q_err, width, q_lo, cell_range)
            if sols is None:
                continue
            score, m2ll = pair_score(sols, q, q_err, width, q_lo, prior)
            if old is None or score < old.score:
                assignment = np.full(n, -1)
                for k, s in enumerate(sols):
                    assignment[s.indexed] = k
                found[key] = Pair(tuple(sols), score, m2ll, prior, assignment)
    return sorted(found.values(), key=lambda p: p.score)


def _pair_nested(best, other):
    """Whether ``other`` shares a phase with ``best`` (same peaks) and differs from it only by
    a nested extension of the other phase (:func:`.indexing._nested`)."""
    for i in range(2):
        for j in range(2):
            sb, so = best.solutions[i], other.solutions[j]
            if sb.lattice is so.lattice and np.array_equal(sb.indexed, so.indexed):
                return _nested(best.solutions[1 - i], other.solutions[1 - j])
    return False


def _cells(pair):
    parts = []
    for s in pair.solutions:
        c = "" if s.c is None else f", {'b' if s.lattice.name == 'rect2d' else 'c'} = {s.c:.4g}"
        parts.append(f"a = {s.a:.4g}{c}")
    return " and ".join(parts)


def judge_pairs(res):
    """Set the verdict of ``res`` (an Indexing with ``pairs``) when a pair wins or rivals.

    A decided pair sets ``res.coexisting`` and ``res.decided``, and the verdict names it; a pair
    better than the best single lattice by less than DECISION_DELTA makes the verdict undecided
    and is named in it; otherwise the single-lattice verdict stands.
    """
    res.coexisting = None
    if not res.pairs or res.best is None:
        return
    pair, single = res.pairs[0], res.best
    gain = single.score - pair.score
    if gain <= 0:
        return
    text = (f"{pair.name} coexisting ({_cells(pair)} nm, ratio {pair.ratio:.3f})")
    gap_none = res.score_none - pair.score
    rivals = [p for p in res.pairs[1:]
              if p.score - pair.score < DECISION_DELTA and not _pair_nested(pair, p)]
    if gain >= DECISION_DELTA and gap_none >= DECISION_DELTA and not rivals:
        res.decided, res.coexisting = True, pair
        res.competitors = []
        res.verdict = (f"{text}, Δscore = {gain:.1f} to the best single lattice "
                       f"({single.lattice.name})")
        return
    res.decided = False
    if gain >= DECISION_DELTA and gap_none >= DECISION_DELTA:
        named = [f"{p.name} ({'Δscore ' if i == 0 else ''}{_delta(p.score - pair.score)})"
                 for i, p in enumerate(rivals)]
        res.verdict = (f"undecided: {text} fits best, but {', '.join(named)} "
                       f"fit{'s' if len(named) == 1 else ''} nearly as well; {_NEEDED}")
    elif gain >= DECISION_DELTA:
        res.verdict = (f"undecided: {text} fits best, but taking the peaks as unrelated "
                       f"(Δscore {_delta(gap_none)}) fits nearly as well; {_NEEDED}")
    else:
        res.verdict = (f"undecided between one phase and two: {text} fits better than "
                       f"{single.lattice.name} alone by Δscore {_delta(gain)}; {_NEEDED}")


def pair_record(ix):
    """The ``coexisting`` JSON value of a sample: its best pair, or None.

    Keys: ``lattices``, ``cells`` (per phase lattice, a, a_err, c, c_err, ac_corr in nm,
    chi2, dof, n_indexed, n_calculated_lines), ``ratio`` (a of the first over the second),
    ``score``, ``prior``, ``delta_score_to_single`` (the best single lattice's score minus the
    pair's: positive when the pair is better), ``decided``, ``assignment`` (per peak 0, 1 or
    -1 for unrelated).
    """
    pairs = getattr(ix, "pairs", None)
    if not pairs:
        return None
    p = pairs[0]
    best = ix.best.score if ix.best is not None else float("nan")
    return {"lattices": list(p.lattices),
            "cells": [{"lattice": s.lattice.name, "a": s.a, "a_err": s.a_err, "c": s.c,
                       "c_err": s.c_err, "ac_corr": s.ac_corr, "chi2": float(s.chi2),
                       "dof": int(s.dof), "n_indexed": int(s.indexed.sum()),
                       "n_calculated_lines": int(s.n_lines)} for s in p.solutions],
            "ratio": float(p.ratio), "score": float(p.score), "prior": float(p.prior),
            "delta_score_to_single": float(best - p.score),
            "decided": getattr(ix, "coexisting", None) is p,
            "assignment": [int(v) for v in p.assignment]}


def pair_line(ix):
    """One terminal line for a decided or rival pair (better than the best single lattice),
    else None."""
    pairs = getattr(ix, "pairs", None)
    if not pairs or ix.best is None or pairs[0].score >= ix.best.score:
        return None
    p = pairs[0]
    word = "decided" if getattr(ix, "coexisting", None) is p else "rival"
    n = [int(s.indexed.sum()) for s in p.solutions]
    return (f"  coexisting ({word}): {p.name}, {_cells(p)} nm, ratio {p.ratio:.4g}; indexed "
            f"{n[0]} + {n[1]}/{len(ix.q)}; Δscore = {ix.best.score - p.score:.1f} below the "
            f"best single lattice")
