"""Peak-position ratios of a solution and the lines that would tell two rivals apart.

Lyotropic phases are read by the ratios of their peak positions, q_hkl / q_first: lamellar
1 : 2 : 3 : 4, hex2d 1 : √3 : √4 : √7, cubic Pn3m √2 : √3 : √4 : √6 ... Both are computed
here from the lattice's own lines (:meth:`~.indexing.Solution.calculated_lines`), never
from a typed table. For lattices with one length and an integer metric the ratios are
written as √N with

=========== ====================
lattice     N
=========== ====================
lamellar    h^2 (written h)
hex2d       h^2 + hk + k^2
cubic-*     h^2 + k^2 + l^2
=========== ====================

so that q ∝ √N; for the two-length lattices (tetragonal, hexagonal, rect2d, rhombohedral,
tetragonal-I) the ratios depend on the refined cell and are written as decimals.

Two solutions that both index the peaks differ somewhere: :func:`distinguishing_lines`
finds, for each of the two, its first line where the other has no line and no peak was
seen. A peak found there would decide between them. Lengths in nm, q in 1/nm.
"""

import numpy as np

from .indexing import ASSIGN_SIGMA

__all__ = ["MAX_RATIO_LINES", "MIN_RATIO_LINES", "distinguishing_lines", "ratio_table",
           "ratio_text", "sqrt_index"]

#: Lines a ratio table shows at least (the pattern a reader recognises a phase by) ...
MIN_RATIO_LINES = 5
#: ... and at most (lines up to the last indexed peak, beyond that the table gets unreadable).
MAX_RATIO_LINES = 18
#: The distinguishing-line search looks this far beyond the measured range (times its end):
#: a line further out is no advice for a measurement, and one lattice's lines may all be
#: lines of the other (hex2d's are all Im3m's, lamellar's all hex2d's).
BEYOND_RANGE = 2.0


def sqrt_index(lat, hkl):
    """The integer N with q ∝ √N of each reflection, or None for two-length lattices.

    Parameters
    ----------
    lat : Lattice
    hkl : (m, 3) int array

    Returns
    -------
    (m,) int array or None
        h^2 (lamellar), h^2 + hk + k^2 (hex2d), h^2 + k^2 + l^2 (cubic).
    """
    hkl = np.asarray(hkl, int).reshape(-1, 3)
    h, k, l = hkl.T
    if lat.metric == "lamellar":
        return h * h
    if lat.metric == "hex2d":
        return h * h + h * k + k * k
    if lat.metric == "cubic":
        return h * h + k * k + l * l
    return None


def ratio_text(lat, hkl, ratio):
    """The conventional form of each line's position: h (lamellar), √N, or the decimal ratio.

    Parameters
    ----------
    lat : Lattice
    hkl : (m, 3) int array
    ratio : (m,) array
        q / q_first, used for the two-length lattices.

    Returns
    -------
    list of str
    """
    n = sqrt_index(lat, hkl)
    if n is None:
        return [f"{r:.3f}" for r in ratio]
    if lat.metric == "lamellar":
        return [str(int(h)) for h in np.asarray(hkl)[:, 0]]
    return ["1" if v == 1 else f"√{int(v)}" for v in n]


def _lines_from_zero(sol, q_max, n_min):
    """hkl and q of the solution's lines from the first up to ``q_max``, at least ``n_min``."""
    hkl, qc = sol.calculated_lines(q_max)
    for _ in range(8):               # a cell with few lines below q_max: look further
        if len(qc) >= n_min:
            break
        q_max *= 2
        hkl, qc = sol.calculated_lines(q_max)
    return hkl, qc


def ratio_table(sol, q, q_range):
    """The ideal ratios q_line / q_first of a solution's first lines and those observed.

    Parameters
    ----------
    sol : Solution
    q : (n,) array
        The sample's peaks (1/nm), in the order of ``sol.indexed``.
    q_range : (float, float)
        Measured q range (1/nm): lines outside it are marked, not taken as missing.

    Returns
    -------
    dict
        ``hkl`` (one label per line), ``q`` (calculated, 1/nm), ``n`` (the integer N of
        each line's √N, :func:`sqrt_index`; None for two-length lattices), ``ideal`` (q / q
        of the first line), ``ideal_text`` (√N, h or the decimal ratio: the conventional
        form, proportional to ``ideal``), ``observed`` (the peak on the
        line over the peak of the reference line, times the reference line's ideal ratio;
        None where no peak is on the line), ``in_range`` (the line lies in ``q_range``).
        The reference line is the first line with a peak, so ``observed`` is q_i / q_1 when
        the first line is seen and always on the scale of ``ideal``. Lines from the first
        to the last indexed peak's, at least MIN_RATIO_LINES, at most MAX_RATIO_LINES.
    """
    q = np.asarray(q, float)
    idx = np.nonzero(sol.indexed)[0]
    q_top = max(float(q.max()), float(q_range[1])) * (1 + 1e-9)
    hkl, qc = _lines_from_zero(sol, q_top, MIN_RATIO_LINES)
    if len(qc) == 0:
        return {"hkl": [], "q": [], "n": None, "ideal": [], "ideal_text": [], "observed": [],
                "in_range": []}
    # Each indexed peak's line: the refinement's q_calc is the line's q at the same cell.
    line_of = {}
    for i in idx:
        j = int(np.argmin(np.abs(qc - sol.q_calc[i])))
        if abs(qc[j] - sol.q_calc[i]) <= 1e-9 * qc[j]:
            line_of[j] = i
    last = max(line_of) if line_of else 0
    n_show = min(max(MIN_RATIO_LINES, last + 1), MAX_RATIO_LINES, len(qc))
    hkl, qc = hkl[:n_show], qc[:n_show]
    n = sqrt_index(sol.lattice, hkl)
    # Exact for integer metrics (no rounding of q between the two forms).
    ideal = np.sqrt(n / n[0]) if n is not None else qc / qc[0]
    observed = [None] * n_show
    seen = sorted(j for j in line_of if j < n_show)
    if seen:
        ref = seen[0]
        q_ref = q[line_of[ref]]
        for j in seen:
            observed[j] = float(q[line_of[j]] / q_ref * ideal[ref])
    return {"hkl": [[int(v) for v in row] for row in hkl], "q": [float(v) for v in qc],
            "n": None if n is None else [int(v) for v in n],
            "ideal": [float(v) for v in ideal],
            "ideal_text": ratio_text(sol.lattice, hkl, ideal), "observed": observed,
            "in_range": [bool(q_range[0] <= v <= q_range[1]) for v in qc]}


def _relative_error(ix):
    """The peaks' errors as a function of q: their relative error interpolated, constant
    beyond the peaks (the systematic term, a fixed fraction of q, dominates there)."""
    rel = ix.q_err / ix.q

    def err(qv):
        return np.interp(qv, ix.q, rel) * qv
    return err


def _first_lone_line(a, b, ix, q_range):
    """First line of solution ``a`` in the range (or beyond) without a line of ``b`` or a peak."""
    err = _relative_error(ix)
    q_lo, q_hi = q_range
    q_end = BEYOND_RANGE * q_hi
    hkl_a, qa = a.calculated_lines(q_end)
    _, qb = b.calculated_lines(q_end * 1.1)
    for h, qv in zip(hkl_a, qa):
        if qv < q_lo:
            continue
        tol = ASSIGN_SIGMA * err(qv)
        # Within tol a peak on a's line would be indexed by b's line too: no decision.
        if len(qb) and np.min(np.abs(qb - qv)) < tol:
            continue
        # A peak already there is in the score; the advice is where to look next.
        if np.min(np.abs(ix.q - qv)) < tol:
            continue
        return h, float(qv)
    return None, q_end


def distinguishing_lines(ix, q_range):
    """For the best solution and each rival: the first line each predicts and the other not.

    Parameters
    ----------
    ix : Indexing
    q_range : (float, float)
        Measured q range (1/nm).

    Returns
    -------
    list of dict
        One per (pair, lattice of the pair): ``lattices`` (the best's name, the rival's),
        ``lattice`` (whose line it is), ``hkl``, ``q`` (1/nm), ``root`` (√N, h or None for
        two-length lattices), ``in_range``; ``hkl``, ``q`` and ``root`` are None when every
        line of ``lattice`` up to ``searched_to`` (1/nm) is also a line of the other or
        holds a peak.

    Notes
    -----
    Rivals are ``ix.competitors``, the candidates within the decision margin. A line
    "predicted by one and not the other" has no line of the other within ASSIGN_SIGMA
    peak errors (a peak there would be indexed by both) and no observed peak within that
    distance (an observed peak is already part of the score). The search starts at the
    start of the measured range and goes BEYOND_RANGE times past its end.
    """
    best = ix.best
    if best is None:
        return []
    by_name = {s.lattice.name: s for s in ix.solutions}
    out = []
    for name in ix.competitors:
        rival = by_name[name]
        for a, b in ((best, rival), (rival, best)):
            hkl, qv = _first_lone_line(a, b, ix, q_range)
            rec = {"lattices": [best.lattice.name, rival.lattice.name],
                   "lattice": a.lattice.name, "hkl": None, "q": None, "root": None,
                   "in_range": None, "searched_to": float(qv)}
            if hkl is not None:
                n = sqrt_index(a.lattice, hkl[None])
                root = None
                if n is not None:
                    root = (str(int(hkl[0])) if a.lattice.metric == "lamellar"
                            else ratio_text(a.lattice, hkl[None], [1.0])[0])
                rec.update(hkl=[int(v) for v in hkl], q=qv, root=root,
                           in_range=bool(q_range[0] <= qv <= q_range[1]), searched_to=None)
            out.append(rec)
    return out
