"""Indexing a peak list against the candidate lattices, refinement and the verdict.

For every candidate lattice the search tries the cells that put two of the first observed
peaks (one for one-parameter lattices) on two low-index lines, assigns every peak to its
nearest calculated line, refits, and keeps the best cell; that cell is refined by weighted
least squares in q (``scipy.optimize.least_squares``) with the covariance of the lengths from
the Jacobian, ``cov = (J^T J)^-1`` of the residuals ``(q - q_calc)/q_err`` — not rescaled by
χ²/dof, since the peak errors are taken as known (χ² and dof are reported to check that).

Ranking criterion
-----------------
A cell is scored by minus twice the log evidence (marginal likelihood) of a model of the
whole peak list, in the Laplace approximation (lower is better; differences are
2 ln(Bayes factor), the scale of Kass & Raftery 1995)::

    score = -2 ln L_max + occam

    occam = 2 k ln W - k ln(2 pi) - ln det(Sigma_u)   (k free lengths, u_j = 2 pi / length_j,
                                                       uniform prior on (0, W], Sigma_u their
                                                       covariance from the refinement)

-2 ln L = sum over indexed peaks of [r_i^2 + ln(2 pi q_err_i^2)]     (Gaussian positions)
              + 2 n_u ln W              (n_u unindexed peaks, each uniform on the q range W)
              + 2 ln(N + 1) + 2 ln C(N, n_i)      (n_i of the N calculated lines observed)
              + 2 ln(n + 1) + 2 ln C(n, n_u)      (n_u of the n peaks unrelated)

where N is the number of distinct calculated lines from the start of the data to the last
observed peak, W the q range of the data and C the binomial coefficient. The last two terms
are the probabilities of the detection pattern and of the number of unrelated peaks with
their unknown rates marginalised under uniform priors (Beta(1, 1):
P(n_i | N) = 1 / ((N + 1) C(N, n_i))). The detection term makes calculated lines that are
not observed count against a cell (as in de Wolff's M20 and Smith–Snyder's F_N): a cell
with more lines — lower symmetry or a needlessly large cell — indexes peaks by chance more
easily and pays for every line it predicts but does not see. The Occam term charges each
free length the ratio of its prior range to its posterior width (about 2 ln(W / q_err),
some 10-15 here, rather than BIC's ln n): a length tuned to catch one stray peak pays for
it. The reference ("none") model takes every peak as unrelated: score = 2 n ln W + the
spurious-count term. de Wolff's M_N (N = min(20, n_i)) is reported as ``figure_of_merit``
but not used for ranking.

Verdict: decided when the best cell beats the "none" model and every competing candidate by
Δscore >= 6 ("strong" evidence on the scale of Kass & Raftery 1995). A competitor that only
adds parameters to the best cell's fit — more lengths, the same peaks indexed, and a χ² lower
by less than the 95 % quantile of χ² with the extra degrees of freedom (e.g. tetragonal-I
with c = a on an Im3m pattern) — is the same explanation, not a rival, and does not make the
verdict undecided; every other competitor within 6 does, and the verdict names it.

References
----------
P. M. de Wolff, J. Appl. Cryst. 1, 108 (1968) (M20); G. S. Smith & R. L. Snyder, J. Appl.
Cryst. 12, 60 (1979) (F_N); R. E. Kass & A. E. Raftery, J. Am. Stat. Assoc. 90, 773 (1995).
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import PhasefitError
from .lattices import LATTICES, TABLE_INDEX, lines, q_of

__all__ = ["Solution", "Indexing", "index_peaks", "DECISION_DELTA", "MAX_INDEX", "refine",
           "Q_REL_ERROR", "CELL_RANGE_NM", "effective_errors"]

#: Score difference (2 ln Bayes factor) needed to call a candidate better than another
#: ("strong", Kass & Raftery 1995).
DECISION_DELTA = 6.0
#: Largest Miller index searched, per dimension (1D, 2D, 3D): cells whose observed range needs
#: higher indices are not tried (they predict so many lines that they cannot win anyway).
MAX_INDEX = {1: 30, 2: 12, 3: 10}
#: A peak is indexed by a line when |q - q_calc| < ASSIGN_SIGMA * q_err.
ASSIGN_SIGMA = 4.0
_TWO_PI = 2 * np.pi
#: Relative systematic error of a measured peak position, added in quadrature to each peak's
#: own (fit) error: peak asymmetry, the background model, binning, detector tilt and beam
#: centre typically move measured Bragg positions by 0.1-0.3 % of q, far more than the
#: 0.02-0.05 % a fit's covariance gives.
Q_REL_ERROR = 0.002
#: The cell lengths (nm) a lyotropic mesophase can have: a candidate cell with any length
#: outside is not considered (a 1.6 nm "cell" made of a bilayer hump is not a mesophase).
CELL_RANGE_NM = (2.0, 50.0)


@dataclass
class Solution:
    """The refined best cell of one lattice for one peak list; lengths in nm, q in 1/nm.

    Attributes
    ----------
    lattice : Lattice
    lengths : (k,) array
        a (and c; for rect2d the second length b), nm.
    cov : (k, k) array
        Covariance of ``lengths`` (nm^2).
    chi2 : float
        Sum of squared normalised residuals of the indexed peaks.
    dof : int
        Indexed peaks minus lengths.
    hkl : (n, 3) int array
        Assigned reflection of each observed peak (zeros where unindexed).
    indexed : (n,) bool array
    q_calc : (n,) array
        Calculated q of the assigned line (nan where unindexed).
    n_lines : int
        Distinct calculated lines up to the last observed peak.
    figure_of_merit : float
        de Wolff M_N, N = min(20, indexed peaks).
    score : float
        Ranking score, -2 ln(evidence) (module docstring).
    m2ll : float
        -2 ln L at the refined cell (the score without its Occam term).
    """

    lattice: object
    lengths: np.ndarray
    cov: np.ndarray
    chi2: float
    dof: int
    hkl: np.ndarray
    indexed: np.ndarray
    q_calc: np.ndarray
    n_lines: int
    figure_of_merit: float
    score: float
    m2ll: float = float("nan")

    @property
    def a(self):
        return float(self.lengths[0])

    @property
    def a_err(self):
        return float(np.sqrt(self.cov[0, 0]))

    @property
    def c(self):
        return float(self.lengths[1]) if len(self.lengths) > 1 else None

    @property
    def c_err(self):
        return float(np.sqrt(self.cov[1, 1])) if len(self.lengths) > 1 else None

    @property
    def ac_corr(self):
        if len(self.lengths) < 2:
            return None
        return float(self.cov[0, 1] / np.sqrt(self.cov[0, 0] * self.cov[1, 1]))

    def calculated_lines(self, q_max):
        """(hkl (m, 3), q (m,)) of the allowed lines up to ``q_max`` (1/nm)."""
        p = 1 / self.lengths ** 2
        hmax = min(TABLE_INDEX[self.lattice.dim],
                   int(np.ceil(q_max / _TWO_PI * self.lengths.max() * 1.2)) + 1)
        hkl, X = lines(self.lattice, hmax)
        q = q_of(X, p)
        keep = q <= q_max
        order = np.argsort(q[keep])
        return hkl[keep][order], q[keep][order]


@dataclass
class Indexing:
    """The indexing of one sample's peak list.

    Attributes
    ----------
    sample : str
    q, q_err : (n,) arrays
        Observed peaks (1/nm), ascending.
    solutions : list of Solution
        One per candidate that indexes enough peaks to fix its lengths, best (lowest score)
        first.
    score_none : float
        Score of the reference model (every peak unrelated).
    decided : bool
    verdict : str
        One sentence: the winner and by how much, or which candidates cannot be separated.
    pairs : list of coexistence.Pair
        Two coexisting phases (:mod:`.coexistence`), best first; empty when not searched.
    coexisting : coexistence.Pair or None
        The pair the verdict decides for, if it decides for two phases.
    """

    sample: str
    q: np.ndarray
    q_err: np.ndarray
    solutions: list = field(default_factory=list)
    score_none: float = np.nan
    decided: bool = False
    verdict: str = ""
    competitors: list = field(default_factory=list)
    user_hkl_constraints: int = 0       # peaks whose reflection the user gave (index_peaks)
    hkl_user: list = None               # those reflections, in the order of q (None: not given)
    pairs: list = field(default_factory=list)
    coexisting: object = None

    @property
    def best(self):
        return self.solutions[0] if self.solutions else None


def _log_binom(n, k):
    from scipy.special import gammaln

    return gammaln(n + 1) - gammaln(k + 1) - gammaln(n - k + 1)


def _bic(r, q_err_idx, n, n_lines, width, n_par):
    """-2 ln L of the module docstring (+ n_par ln n, used only to rank trial cells)."""
    n_i = len(r)
    n_u = n - n_i
    n_lines = max(n_lines, n_i)
    m2ll = float(np.sum(r ** 2) + np.sum(np.log(_TWO_PI * q_err_idx ** 2)))
    m2ll += 2 * n_u * np.log(width)
    m2ll += 2 * (np.log(n_lines + 1) + _log_binom(n_lines, n_i))
    m2ll += 2 * (np.log(n + 1) + _log_binom(n, n_u))
    return float(m2ll + n_par * np.log(n))    # BIC-like: ranks trials of one lattice only


def _bic_batch(r, ok, q_err, n, n_lines, width, n_par):
    """:func:`_bic` for a batch of trials: r, ok (T, n), n_lines (T,)."""
    from scipy.special import gammaln

    n_i = ok.sum(1)
    n_u = n - n_i
    N = np.maximum(n_lines, n_i)
    m2ll = (np.where(ok, r ** 2, 0).sum(1) + (ok * np.log(_TWO_PI * q_err ** 2)).sum(1)
            + 2 * n_u * np.log(width))
    m2ll += 2 * (np.log(N + 1) + gammaln(N + 1) - gammaln(n_i + 1) - gammaln(N - n_i + 1))
    m2ll += 2 * (np.log(n + 1) + gammaln(n + 1) - gammaln(n_u + 1) - gammaln(n_i + 1))
    return m2ll + n_par * np.log(n)


def _occam(lengths, cov, width):
    """Laplace Occam term for the lengths: u = 2 pi / length uniform on (0, width]."""
    D = np.diag(_TWO_PI / lengths ** 2)
    sign, logdet = np.linalg.slogdet(D @ cov @ D)
    k = len(lengths)
    return float(2 * k * np.log(width) - k * np.log(_TWO_PI) - logdet)


def _trials(lat, Q):
    """Trial p = (1/a^2[, 1/c^2]) putting the first peaks on low-index lines, (T, k)."""
    hkl, X = lines(lat, 3)
    small = (hkl ** 2).sum(1) <= (9 if lat.dim == 3 else 16)
    X = X[small]
    nseed = min(len(Q), 4 if lat.n_params == 2 else 3)
    if lat.n_params == 1:
        return (Q[:nseed, None] / X[None, :8, 0]).reshape(-1, 1)
    i, j = np.triu_indices(nseed, 1)
    u, v = np.nonzero(~np.eye(len(X), dtype=bool))
    A = np.stack([X[u], X[v]], axis=1)                       # (S, 2, 2)
    det = np.linalg.det(A)
    ok = np.abs(det) > 1e-9
    A = A[ok]
    rhs = np.stack([Q[i], Q[j]], axis=1)                     # (P, 2)
    p = np.einsum("sab,pb->psa", np.linalg.inv(A), rhs).reshape(-1, 2)
    # Positivity is checked after rounding: peaks at exactly the ratio of two lines give a
    # second length of ~1e-17 nm^-2, which rounds to 0 (an infinite length, 1/sqrt(0)).
    p = np.unique(np.round(p, 12), axis=0)
    return p[np.all(p > 0, axis=1)]


def _fit_linear(Xa, Q, wQ):
    """Weighted linear least squares of Q = X p for a batch: Xa (T, n, k), wQ (T, n)."""
    A = np.einsum("tn,tna,tnb->tab", wQ, Xa, Xa)
    b = np.einsum("tn,tna,n->ta", wQ, Xa, Q)
    k = A.shape[-1]
    ok = np.abs(np.linalg.det(A)) > 1e-12 * np.maximum(np.einsum("taa->t", A), 1e-300) ** k
    p = np.full(b.shape, np.nan)
    if ok.any():
        p[ok] = np.linalg.solve(A[ok], b[ok][..., None])[..., 0]
    return p


def _assign(Qc, Q, sQ, tol):
    """Nearest line per peak: Qc (T, M) -> index (T, n) and the mask |r| < tol."""
    d = np.abs(Q[None, :, None] - Qc[:, None, :])
    j = np.argmin(d, axis=2)
    r = np.take_along_axis(d, j[..., None], axis=2)[..., 0] / sQ
    return j, r < tol


def effective_errors(q, q_err, q_rel_error=Q_REL_ERROR):
    """Each peak's error with the relative systematic term in quadrature (1/nm):
    sqrt(q_err² + (q_rel_error · q)²)."""
    q, q_err = np.asarray(q, float), np.asarray(q_err, float)
    return np.hypot(q_err, q_rel_error * q)


def _in_range(lengths, cell_range, slack=1.0):
    """Whether every length (rows of ``lengths``) lies in ``cell_range``, widened by ``slack``."""
    if cell_range is None:
        return np.ones(len(lengths), bool)
    lo, hi = cell_range
    return np.all((lengths >= lo / slack) & (lengths <= hi * slack), axis=-1)


def _user_trial(lat, Q, hkl_user):
    """The trial p fixed by the user-indexed peaks alone (least squares), or None."""
    from .lattices import _design

    idx = [i for i, u in enumerate(hkl_user or []) if u is not None]
    if len(idx) < lat.n_params:
        return None
    X = _design(lat.metric, np.asarray([hkl_user[i] for i in idx], int))
    if np.linalg.matrix_rank(X) < lat.n_params:
        return None
    p = np.linalg.lstsq(X, Q[idx], rcond=None)[0]
    return p if np.all(p > 0) else None


def _search(lat, q, q_err, Q, sQ, width, q_lo=0.0, cell_range=None, n_refine=3,
            hkl_user=None):
    """Best refined Solution of one lattice (of its ``n_refine`` best distinct trial cells,
    or the cell the user-indexed peaks fix), or None."""
    n = len(q)
    user = _user_trial(lat, Q, hkl_user)
    if user is not None:
        # the user's hkl fix the cell: refine it alone (a lattice where it fails is out)
        sol = refine(lat, q, q_err, 1 / np.sqrt(user), width, q_lo, hkl_user=hkl_user)
        if sol is None or not _in_range(sol.lengths[None, :], cell_range)[0]:
            return None
        return sol
    p = _trials(lat, Q)
    # trial cells well outside the range cannot refine into it (refinement moves them little)
    p = p[_in_range(1 / np.sqrt(p), cell_range, slack=1.2)] if len(p) else p
    if len(p) == 0:
        return None
    Qmax = Q[-1] + 3 * sQ[-1]
    Qlo = (q_lo / _TWO_PI) ** 2
    need = np.ceil(np.sqrt(Qmax / p.min(axis=1) / (4 / 3 if lat.metric == "hexagonal" else 1)))
    cap = MAX_INDEX[lat.dim]
    p = p[need <= cap]
    if len(p) == 0:
        return None
    hkl, X = lines(lat, int(need[need <= cap].max()))
    # Search limit: cells predicting more than max(5 n, 30) lines up to the last peak are not
    # tried (their detection term, about 2 ln C(N, n), is then tens of units above a cell
    # that predicts what is seen); lines beyond the last peak for every trial are dropped.
    Qc = p @ X.T
    p = p[(Qc <= Qmax).sum(1) <= max(5 * n, 30)]
    if len(p) == 0:
        return None
    X = X[(p @ X.T <= Qmax).any(0)]
    best = []
    for start in range(0, len(p), 400):           # bounded memory: (400, n, M)
        pt = p[start:start + 400]
        for tol in (3 * ASSIGN_SIGMA, ASSIGN_SIGMA):
            Qc = pt @ X.T
            Qc[Qc > Qmax] = np.inf
            j, ok = _assign(Qc, Q, sQ, tol)
            Xa = X[j] * ok[..., None]
            pt = _fit_linear(Xa, Q, ok / sQ ** 2)
            good = np.all(np.isfinite(pt), axis=1) & np.all(pt > 0, axis=1)
            pt = pt[good]
            if len(pt) == 0:
                break
        if len(pt) == 0:
            continue
        Qc = pt @ X.T
        n_lines = ((Qc <= Qmax) & (Qc >= Qlo)).sum(1)
        Qc[Qc > Qmax] = np.inf
        j, ok = _assign(Qc, Q, sQ, ASSIGN_SIGMA)
        r = (Q - np.take_along_axis(Qc, j, axis=1)) / sQ
        score = _bic_batch(r, ok, q_err, n, n_lines, width, lat.n_params)
        keep = ok.sum(1) >= lat.n_params
        best.extend(zip(score[keep], map(tuple, pt[keep])))
    if not best:
        return None
    best.sort(key=lambda b: b[0])
    seen, out = [], None
    for s, pt in best[:30]:             # refine the n_refine best distinct trial cells
        if seen and np.any(np.all(np.abs(np.array(seen) / pt - 1) < 1e-4, axis=1)):
            continue
        seen.append(pt)
        if len(seen) > n_refine:
            break
        sol = refine(lat, q, q_err, 1 / np.sqrt(np.array(pt)), width, q_lo,
                     hkl_user=hkl_user)
        if sol is not None and not _in_range(sol.lengths[None, :], cell_range)[0]:
            continue
        if sol is not None and (out is None or sol.score < out.score):
            out = sol
    return out


def _unique_assignment(q, q_err, q_line, tol):
    """Each peak to its nearest line within tol*q_err; a line takes at most its nearest peak."""
    j = np.argmin(np.abs(q[:, None] - q_line[None, :]), axis=1)
    r = np.abs(q - q_line[j]) / q_err
    ok = r < tol
    for line in np.unique(j[ok]):
        claim = np.nonzero(ok & (j == line))[0]
        if len(claim) > 1:
            ok[claim[claim != claim[np.argmin(r[claim])]]] = False
    return j, ok


def _distinct(q_line, resolution):
    """Number of lines after merging lines closer than ``resolution``."""
    if len(q_line) == 0:
        return 0
    s = np.sort(q_line)
    return int(1 + np.sum(np.diff(s) > resolution))


def _force_user_lines(lat, hkl_user, X, j, ok):
    """Assign each peak that the user indexed to the line of its hkl (the same X row), in
    place; a line so taken is freed by any other peak. False when a user hkl is not a line
    of ``lat`` in range (absent, or beyond the data): the lattice contradicts the user. A
    line is matched by its metric row, so an hkl stands for the whole line (in a cubic
    lattice (3 0 0) is the line of (2 2 1)); a lamellar order may be written (0 0 l)."""
    from .lattices import _design

    for i, u in enumerate(hkl_user):
        if u is None:
            continue
        if lat.dim == 1:
            # a lamellar order however it is written: (0 0 l), (h 0 0), (0 k 0)
            order = [x for x in u if x]
            if len(order) != 1:
                return False
            u = (order[0], 0, 0)
        elif any(u[lat.dim:]):
            return False                  # (h k l) with l != 0 is no line of a 2D lattice
        row = _design(lat.metric, np.asarray([u], int))[0]
        match = np.nonzero(np.all(np.abs(X - row) < 1e-9, axis=1))[0]
        if not len(match):
            return False
        ok[(j == match[0]) & ok] = False
        j[i], ok[i] = match[0], True
    return True


def refine(lat, q, q_err, lengths, width=None, q_lo=0.0, max_iter=8, hkl_user=None):
    """Refine a cell of ``lat`` against a peak list, starting from ``lengths`` (nm).

    Alternates assigning peaks to the nearest allowed lines (each line at most one peak,
    |q - q_calc| < 4 q_err) and a weighted least-squares fit of the lengths, until the
    assignment repeats.

    Parameters
    ----------
    lat : Lattice
    q, q_err : (n,) arrays
        Observed peaks and their 1-sigma errors (1/nm), ascending.
    lengths : sequence of float
        Starting a (, c) in nm.
    width : float, optional
        q range of the data (1/nm) for the score; default the last peak plus 3 errors.
    q_lo : float
        Start of the data (1/nm): lines below it are not counted as unobserved.
    hkl_user : list of tuple or None, optional
        Per peak the reflection the user assigned (or None): such a peak is indexed by that
        line whatever its residual.

    Returns
    -------
    Solution or None
        None when fewer peaks are indexed than the lattice has lengths, the fit does not fix
        every length, or a user-assigned reflection is not a line of ``lat`` in range.
    """
    from scipy.optimize import least_squares

    q, q_err = np.asarray(q, float), np.asarray(q_err, float)
    n = len(q)
    q_max = q[-1] + 3 * q_err[-1]
    width = q_max if width is None else width
    theta = np.asarray(lengths, float)
    prev = None
    for _ in range(max_iter):
        hmax = int(np.ceil(q_max / _TWO_PI * theta.max() * 1.2)) + 1
        if hmax > MAX_INDEX[lat.dim] + 2:
            return None
        hkl, X = lines(lat, hmax)
        q_line = q_of(X, 1 / theta ** 2)
        inside = q_line <= q_max
        hkl, X, q_line = hkl[inside], X[inside], q_line[inside]
        if len(q_line) == 0:
            return None
        j, ok = _unique_assignment(q, q_err, q_line, ASSIGN_SIGMA)
        if hkl_user is not None and not _force_user_lines(lat, hkl_user, X, j, ok):
            return None
        key = tuple(np.where(ok, j, -1))
        if ok.sum() < lat.n_params:
            return None
        Xi, qi, si = X[j[ok]], q[ok], q_err[ok]

        def resid(th, Xi=Xi, qi=qi, si=si):
            return (qi - q_of(Xi, 1 / th ** 2)) / si

        def jac(th, Xi=Xi, si=si):
            qc = q_of(Xi, 1 / th ** 2)
            # q = 2 pi sqrt(X.p), p_j = theta_j^-2: dq/dtheta_j = -(2 pi)^2 X_j / (q theta_j^3);
            # the residual (q_obs - q)/sigma has the opposite sign.
            return (_TWO_PI ** 2 / qc)[:, None] * Xi / (th ** 3)[None, :] / si[:, None]

        # Forced user lines far from a trial cell can send the lengths towards 0 on the way
        # (1/th^2 overflows): such a trial has failed, not the user.
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            fit = least_squares(resid, theta, jac=jac, x_scale=theta, method="lm")
        if not np.all(np.isfinite(fit.x)) or not np.all(np.abs(fit.x) > 0):
            return None
        theta = np.abs(fit.x)
        if key == prev:
            break
        prev = key
    J = jac(theta)
    JTJ = J.T @ J
    if np.linalg.cond(JTJ) > 1e12:
        return None                       # a length that no indexed peak fixes
    cov = np.linalg.inv(JTJ)
    r = resid(theta)
    q_calc = np.full(n, np.nan)
    q_calc[ok] = q_of(Xi, 1 / theta ** 2)
    labels = np.zeros((n, 3), int)
    labels[ok] = hkl[j[ok]]
    if lat.metric == "rect" and theta[1] > theta[0]:
        # cmm's two axes are interchangeable: report the setting with a >= b.
        theta, cov, labels = theta[::-1].copy(), cov[::-1, ::-1].copy(), labels[:, [1, 0, 2]]
    n_lines = _distinct(q_line[q_line >= q_lo], 0.5 * np.median(q_err))
    m2ll = _bic(r, si, n, n_lines, width, 0)
    sol = Solution(lat, theta, cov, float(r @ r), int(ok.sum() - lat.n_params), labels, ok,
                   q_calc, n_lines, _de_wolff(q, q_calc, ok, q_line),
                   m2ll + _occam(theta, cov, width), m2ll)
    return sol


def _de_wolff(q, q_calc, ok, q_line):
    """de Wolff's M_N = Q_N / (2 <|dQ|> N_calc(Q_N)), Q = 1/d^2, N = min(20, indexed)."""
    idx = np.nonzero(ok)[0][:20]
    if len(idx) == 0:
        return float("nan")
    Qo, Qc = (q[idx] / _TWO_PI) ** 2, (q_calc[idx] / _TWO_PI) ** 2
    eps = max(np.mean(np.abs(Qo - Qc)), 1e-12 * Qo[-1])
    n_calc = max(int(np.sum(q_line <= q[idx[-1]] * (1 + 1e-9))), len(idx))
    return float(Qo[-1] / (2 * eps * n_calc))


def index_peaks(q, q_err, lattices=LATTICES, sample="", q_range=None,
                q_rel_error=Q_REL_ERROR, cell_range=CELL_RANGE_NM, coexistence=False,
                hkl_user=None):
    """Index one peak list against candidate lattices and judge which one fits.

    Parameters
    ----------
    q, q_err : (n,) array_like
        Peak positions and 1-sigma errors (1/nm). Any order; sorted here.
    lattices : sequence of Lattice
        Candidates (default all).
    sample : str
    q_range : (float, float), optional
        q range of the data (1/nm): the support of the unrelated-peak density, and lines
        below its start are not counted as unobserved. Default (0, last peak + 3 errors).
    q_rel_error : float
        Relative systematic error of the positions, added in quadrature to ``q_err``
        (:func:`effective_errors`); the residuals, scores and the cell's covariance use the
        sum. 0 takes ``q_err`` as the whole error.
    cell_range : (float, float) or None
        Least and largest cell length (nm) a candidate may have; None for no limit.
    hkl_user : list, optional
        Per peak (in the order of ``q``) a reflection the user assigned, or None: each
        candidate must index such a peak by that line (a lattice in which it is absent is
        not a candidate). Pairs of coexisting phases do not use them.
    coexistence : bool
        Also score pairs of coexisting phases (:mod:`.coexistence`) and let a pair that beats
        the best single lattice by DECISION_DELTA decide the verdict. Off by default: it costs
        some ten times the single-lattice search (every pair of lattices, in both directions),
        too much for long series, and leaves every single-lattice result as it was.

    Returns
    -------
    Indexing
        Its ``q_err`` are the errors used (with the systematic term).
    """
    q, q_err = np.asarray(q, float), np.asarray(q_err, float)
    if q.ndim != 1 or q.shape != q_err.shape:
        raise PhasefitError(f"sample {sample!r}: need matching 1D q and q_err lists")
    if len(q) == 0:
        return Indexing(sample, q, q_err, [], np.nan, False, "undecided: no peaks")
    if not (np.all(np.isfinite(q)) and np.all(q > 0) and np.all(q_err > 0)):
        raise PhasefitError(f"sample {sample!r}: q and q_err must be positive and finite")
    order = np.argsort(q)
    q, q_err = q[order], effective_errors(q[order], q_err[order], q_rel_error)
    if hkl_user is not None and not any(u is not None for u in hkl_user):
        hkl_user = None
    if hkl_user is not None:
        if len(hkl_user) != len(order):
            raise PhasefitError(f"sample {sample!r}: one hkl (or None) per peak")
        hkl_user = [None if hkl_user[i] is None else tuple(hkl_user[i]) for i in order]
    Q, sQ = (q / _TWO_PI) ** 2, 2 * q * q_err / _TWO_PI ** 2
    if q_range is None:
        q_range = (0.0, float(q[-1] + 3 * q_err[-1]))
    q_lo, q_hi = float(q_range[0]), float(max(q_range[1], q[-1]))
    width = q_hi - q_lo
    sols = [s for s in (_search(lat, q, q_err, Q, sQ, width, q_lo, cell_range,
                                hkl_user=hkl_user) for lat in lattices) if s]
    sols.sort(key=lambda s: s.score)
    none = 2 * len(q) * np.log(width) + 2 * np.log(len(q) + 1)    # every peak unrelated
    res = Indexing(sample, q, q_err, sols, score_none=float(none),
                   user_hkl_constraints=sum(u is not None for u in hkl_user or []),
                   hkl_user=hkl_user)
    _judge(res)
    if coexistence:
        from .coexistence import find_pairs, judge_pairs

        res.pairs = find_pairs(res, lattices, width, q_lo, cell_range)
        judge_pairs(res)
    return res


def _nested(best, other):
    """Whether ``other`` only adds lengths to ``best``'s explanation of the same peaks."""
    from scipy.stats import chi2

    extra = other.lattice.n_params - best.lattice.n_params
    if extra <= 0 or not np.array_equal(best.indexed, other.indexed):
        return False
    return best.chi2 - other.chi2 < chi2.ppf(0.95, extra)


#: The end of an undecided verdict: what would have decided it, in words.
_NEEDED = f"a difference of {DECISION_DELTA:g} (strong evidence) is needed to decide"


def _delta(value):
    """A score difference with one decimal, or two where one would round onto the decision
    threshold (5.96 is "5.96", not "6.0", beside "6 is needed")."""
    text = f"{value:.1f}"
    return f"{value:.2f}" if abs(float(text)) == DECISION_DELTA else text


def _judge(res):
    if not res.solutions:
        res.decided, res.verdict = False, "undecided: no candidate indexes the peaks" + (
            " with the given hkl" if res.user_hkl_constraints else "")
        return
    best = res.best
    gap_none = res.score_none - best.score
    rivals = [(s.score - best.score, s) for s in res.solutions[1:]
              if s.score - best.score < DECISION_DELTA and not _nested(best, s)]
    res.competitors = [s.lattice.name for _, s in rivals]
    # Only the first rival carries the word Δscore: the rest are read as the same number.
    named = [f"{s.lattice.name} ({'Δscore ' if i == 0 else ''}{_delta(d)})"
             for i, (d, s) in enumerate(rivals)]
    listed = "" if not named else (named[0] if len(named) == 1 else
                                   ", ".join(named[:-1]) + " and " + named[-1])
    if gap_none < 0:
        res.decided = False
        res.verdict = (f"undecided: taking the peaks as unrelated fits better than the best "
                       f"candidate, {best.lattice.name} (by Δscore {-gap_none:.1f}); {_NEEDED}")
    elif gap_none < DECISION_DELTA or rivals:
        res.decided = False
        unrelated = f"taking the peaks as unrelated (Δscore {_delta(gap_none)})"
        if not rivals:
            close = f"{unrelated} fits nearly as well"
        else:
            close = f"{listed} fit{'s' if len(rivals) == 1 else ''} nearly as well" + (
                f", as does {unrelated}" if gap_none < DECISION_DELTA else "")
        res.verdict = f"undecided: {best.lattice.name} fits best, but {close}; {_NEEDED}"
    else:
        nxt = [s for s in res.solutions[1:] if not _nested(best, s)]
        margin = (f"Δscore = {nxt[0].score - best.score:.1f} to {nxt[0].lattice.name}" if nxt
                  else f"Δscore = {gap_none:.1f} to unrelated peaks")
        res.decided = True
        res.verdict = f"{best.lattice.name} ({best.lattice.symbol}), {margin}"
