"""Finding and fitting the peaks of a 1D scattering profile.

Detection
---------
Single-bin spikes (:func:`single_bin_spikes`) are left out first. Candidates are the maxima
of a Savitzky–Golay-smoothed profile (:func:`scipy.signal.find_peaks`) whose prominence is at
least ``min_snr`` times the local noise. The noise is the given
sigma(I) unless the data scatter more than that (:func:`estimate_sigma`: measured profiles
often carry sigma that is too small near the beamstop, where noise spikes would otherwise be
found as peaks). At most :data:`MAX_CANDIDATES` candidates, the most prominent, are fitted.

Broad features
--------------
A candidate much broader than the pattern's Bragg peaks — FWHM above :data:`BROAD_FACTOR`
times the width scale of the candidates (their lower quartile) and above :data:`BROAD_RELATIVE`
of its q — is a form-factor or correlation maximum, not a Bragg line: it is reported with
kind ``broad`` (its rough centre and FWHM, not fitted) and neither indexed nor allowed to join
the Bragg peaks' fit windows, which would otherwise chain across it.

Fitting
-------
Bragg candidates are grouped where their peaks overlap (:data:`OVERLAP`), at most
:data:`MAX_GROUP` to a group (an overlapping neighbour beyond that is fitted with the group as
context); a group's window reaches ``window`` rough FWHMs beyond its outer peaks but stops
short of the next candidate that does not overlap them. Each group is fitted by weighted
least squares (:func:`scipy.optimize.least_squares`, residuals (I - model)/sigma) as a sum of
area-normalised pseudo-Voigt peaks on a quadratic local background. Errors come from the
covariance (J^T J)^-1 at the optimum, with sigma(I) taken as known (not rescaled by χ²/dof),
so they scale linearly with the noise.

A fitted peak whose height above the background is below 3 times its error is not
significant, and one narrower than :data:`MIN_FWHM_POINTS` data intervals not resolved: both
are dropped. (The height, not the area: a Lorentzian's area lies partly in tails that trade
off against the background's curvature, so its error can be large for a peak the data show
plainly.) Flags: ``weak`` when the height is less than 10 times its error, ``overlap`` when a
neighbour's centre is closer than 1.5 times the sum of the two FWHMs (the peaks' wings then
share the fit), ``edge`` when the peak itself is cut by the end of the data
(:data:`EDGE_FWHM`).
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError

__all__ = ["pseudo_voigt", "FittedPeaks", "find_peaks_profile", "fit_peaks", "estimate_sigma",
           "single_bin_spikes", "MAX_GROUP", "MAX_CANDIDATES", "BROAD_FACTOR",
           "BROAD_RELATIVE"]

_G = 4 * np.log(2)
#: Median sigma(I) outside this range: the profile is fitted in units of sigma (see fit_peaks).
UNIT_RANGE = (1e-30, 1e30)
#: Most peaks fitted together: a longer chain of overlapping peaks is cut into groups this
#: size (the cost of a fit grows with the cube of its parameters; a noise profile once made
#: one group of 1,042). A cut biases the peaks next to it (measured: 3.3 % of the FWHM for
#: ten equal peaks 1.2 FWHM apart; within the errors for six, one group).
MAX_GROUP = 8
#: Most candidates fitted per profile (the most prominent): a lyotropic pattern has tens of
#: Bragg lines at most, and a profile of pure noise must not take minutes.
MAX_CANDIDATES = 60
#: A candidate is broad when its FWHM exceeds BROAD_FACTOR times the candidates' width scale
#: and BROAD_RELATIVE of its q (measured: Bragg peaks of real lipid cubic and silver behenate
#: profiles 0.03-0.07 of q and within 2.3 times the scale; their bilayer humps 0.17-0.5).
BROAD_FACTOR, BROAD_RELATIVE = 3.0, 0.1
#: Candidates closer than OVERLAP times the sum of their FWHMs are fitted together; a fit
#: window stops EDGE_FWHM widths short of the next candidate outside its group (whose
#: peak would otherwise be taken into the group's background), and a peak is cut by the end
#: of the data (flag ``edge``) when less than EDGE_FWHM widths of data lie on one side.
OVERLAP, EDGE_FWHM = 2.0, 1.5
#: A single-bin spike: SPIKE_SIGMA noise above the line through the points two bins away,
#: its neighbours below SPIKE_SHARE of that (:func:`single_bin_spikes`).
SPIKE_SIGMA, SPIKE_SHARE = 5.0, 0.3
#: FWHM over the width at 3/4 of the maximum (Gaussian 1.55, Lorentzian 1.73).
TOP_TO_FWHM = 1.6
#: Least FWHM of a fitted peak, in data intervals: a narrower one is not resolved and cannot
#: be told from noise (measured: the noise "peaks" that pass the height test are 1.3-1.7).
MIN_FWHM_POINTS = 2.0
#: Second differences per local sigma estimate of a profile without sigma: wide enough that
#: a peak of a few bins does not set the median, narrow enough to follow sigma along q.
SIGMA_WINDOW = 31


def pseudo_voigt(q, center, fwhm, eta):
    """Area-normalised pseudo-Voigt: eta * Lorentzian + (1 - eta) * Gaussian, same FWHM.

    Parameters
    ----------
    q : array
        Scattering vector (1/nm).
    center, fwhm : float
        Centre and full width at half maximum (1/nm).
    eta : float
        Lorentzian fraction in [0, 1].

    Returns
    -------
    array
        Peak shape with unit integral over q (nm).
    """
    lor, gau = _lorentz_gauss(np.asarray(q, float) - center, fwhm)
    return eta * lor + (1 - eta) * gau


def _lorentz_gauss(x, fwhm):
    """The area-normalised Lorentzian and Gaussian of one FWHM at offsets ``x``."""
    hw = fwhm / 2
    lor = hw / np.pi / (x * x + hw * hw)
    gau = np.sqrt(_G / np.pi) / fwhm * np.exp(-_G * x * x / (fwhm * fwhm))
    return lor, gau


@dataclass
class FittedPeaks:
    """Fitted peaks and broad features of one profile (q and widths in 1/nm), ascending in q.

    Attributes
    ----------
    q, q_err, fwhm, fwhm_err, area, area_err, eta : (p,) arrays
        Centre, FWHM, integrated intensity (I unit x 1/nm) and Lorentzian fraction; for a
        broad feature the rough centre and FWHM of the smoothed profile, the others NaN.
    flags : list of str
        Comma-separated flags per peak ("" when none): weak, overlap, edge.
    chi2_red : (p,) array
        Reduced χ² of the fit group the peak belongs to (NaN for a broad feature).
    kind : list of str
        ``bragg`` (a fitted peak) or ``broad`` (see the module docstring).
    curve : (m,) array
        The fitted model (background and peaks) at the profile's q, NaN outside the fit
        windows.
    candidates_left_out : int
        Candidates beyond :data:`MAX_CANDIDATES`, not fitted.
    spikes_removed : int
        Single-bin spikes left out of detection and fits (:func:`single_bin_spikes`).
    """

    q: np.ndarray
    q_err: np.ndarray
    fwhm: np.ndarray
    fwhm_err: np.ndarray
    area: np.ndarray
    area_err: np.ndarray
    eta: np.ndarray
    flags: list
    chi2_red: np.ndarray
    kind: list = None
    curve: np.ndarray = None
    candidates_left_out: int = 0
    spikes_removed: int = 0

    def __post_init__(self):
        if self.kind is None:
            self.kind = ["bragg"] * len(self.q)

    def __len__(self):
        return len(self.q)

    @property
    def bragg(self):
        """Which peaks go on to indexing: fitted Bragg peaks not cut by the end of the data."""
        return np.array([k == "bragg" and "edge" not in f.split(",")
                         for k, f in zip(self.kind, self.flags)], bool)


def estimate_sigma(I, window=SIGMA_WINDOW):
    """A robust local estimate of the noise sigma(I) of a profile that does not give it.

    Parameters
    ----------
    I : (n,) array
        Intensities on ascending q (finite), n >= 3.
    window : int
        Second differences per local estimate (the window slides along q; at the ends it
        stays the first or last full window). All of them when there are fewer.

    Returns
    -------
    (n,) array
        sigma(I) > 0, same unit as I.

    Notes
    -----
    The second difference D_i = I_{i-1} - 2 I_i + I_{i+1} removes a background that is
    locally linear in the bin index; for independent noise of constant sigma within the
    window, var(D) = 6 sigma^2. The local estimate is the scaled median absolute deviation,
    sigma = 1.4826 MAD(D) / sqrt(6) (1.4826 makes the MAD of a normal variable its standard
    deviation), which a few large D inside a peak barely move: a peak narrower than half the
    window leaves the estimate at the scatter around it. A peak wider than that raises the
    estimate on it, which makes its fitted errors larger, never smaller. Noise correlated
    between neighbouring bins (pixel splitting) makes D smaller and sigma too small. The
    estimate is never zero: it is at least a tenth of its median over the profile (and
    1e-6 of max |I|, or 1, on a noiseless flat profile).
    """
    I = np.asarray(I, float)
    scale = float(np.max(np.abs(I))) if len(I) else 0.0
    if scale == 0.0:
        return np.ones(len(I))
    y = I / scale                                  # no overflow in the differences
    d2 = y[:-2] - 2 * y[1:-1] + y[2:]
    w = min(int(window), len(d2))
    win = np.lib.stride_tricks.sliding_window_view(d2, w)
    med = np.median(win, axis=1)
    mad = np.median(np.abs(win - med[:, None]), axis=1)
    start = np.clip(np.arange(len(I)) - 1 - w // 2, 0, len(win) - 1)
    local = 1.4826 * mad[start] / np.sqrt(6.0)
    positive = local[local > 0]
    floor = 0.1 * float(np.median(positive)) if len(positive) else 1e-6
    with np.errstate(over="ignore"):
        sigma = np.maximum(local, floor) * scale
    return np.minimum(sigma, np.finfo(float).max)


def single_bin_spikes(I, sigma):
    """Which points are single-bin spikes (a cosmic ray, a hot pixel, beamstop noise).

    A spike stands more than :data:`SPIKE_SIGMA` times the noise (the larger of sigma and
    :func:`estimate_sigma`) above the line through the points two bins either side, while
    neither neighbour rises :data:`SPIKE_SHARE` of that height above the line. A resolved
    peak (FWHM of 2 bins or more) has neighbours at half its height or more, so it is never
    one.
    """
    I = np.asarray(I, float)
    if len(I) < 5:
        return np.zeros(len(I), bool)
    padded = np.concatenate([I[:1].repeat(2), I, I[-1:].repeat(2)])
    base = 0.5 * (padded[:-4] + padded[4:])
    excess = I - base
    noise = np.maximum(np.asarray(sigma, float), estimate_sigma(I))
    beside = np.maximum(padded[1:-3], padded[3:-1]) - base
    return (excess > SPIKE_SIGMA * noise) & (beside < SPIKE_SHARE * excess)


def find_peaks_profile(q, I, sigma, min_snr=5.0, smooth=7):
    """Candidate peaks: indices, rough FWHMs (1/nm) and signal-to-noise of their prominence.

    Parameters
    ----------
    q, I, sigma : (m,) arrays
    min_snr : float
        Minimum prominence in units of the local noise of the smoothed profile: sigma(I), or
        the data's own scatter (:func:`estimate_sigma`) where that is more than 1.5 sigma.
    smooth : int
        Savitzky–Golay window (points, odd); 0 or 1 for none.

    Returns
    -------
    idx : (p,) int array
    fwhm : (p,) array
    snr : (p,) array
    """
    from scipy.signal import find_peaks, peak_widths, savgol_filter

    q, I, sigma = (np.asarray(v, float) for v in (q, I, sigma))
    scatter = estimate_sigma(I)
    noise = np.where(scatter > 1.5 * sigma, scatter, sigma)
    if smooth and smooth > 2 and len(I) > smooth:
        Is = savgol_filter(I, smooth, 2)
        # Noise of a quadratic Savitzky–Golay smooth is about sqrt(3 (3m^2-7) / (4m(m^2-4)))
        # of the raw noise (m the window); conservative: scale by sqrt(1/ (smooth/2)).
        s_eff = noise / np.sqrt(smooth / 2)
    else:
        Is, s_eff = I, noise
    idx, props = find_peaks(Is, prominence=0, width=1.5)
    snr = props["prominences"] / s_eff[idx]
    keep = snr >= min_snr
    idx, snr = idx[keep], snr[keep]
    if len(idx) == 0:
        return idx, np.zeros(0), np.zeros(0)
    # A Bragg peak on a hump has a prominence that includes the hump, and its width at half
    # prominence is the hump's: the width at 3/4 of the prominence, scaled to a FWHM
    # (x 1.55 for a Gaussian, 1.73 for a Lorentzian), stays on the peak itself.
    half = peak_widths(Is, idx, rel_height=0.5)[0]
    top = TOP_TO_FWHM * peak_widths(Is, idx, rel_height=0.25)[0]
    dq = np.gradient(q)[idx]
    return idx, np.maximum(np.minimum(half, top) * dq, 2 * dq), snr


def _groups(centres, fwhm, size=MAX_GROUP):
    """Consecutive candidates whose peaks overlap (centres closer than OVERLAP times the sum
    of their FWHMs), at most ``size`` to a group."""
    groups, cur = [], []
    for k in range(len(centres)):
        apart = cur and centres[k] - centres[cur[-1]] > OVERLAP * (fwhm[k] + fwhm[cur[-1]])
        if cur and (apart or len(cur) == size):
            groups.append(cur)
            cur = []
        cur.append(k)
    if cur:
        groups.append(cur)
    return groups


def _broad(q_c, w0):
    """Which candidates are broad features (module docstring)."""
    if len(w0) == 0:
        return np.zeros(0, bool)
    scale = np.percentile(w0, 25)
    return (w0 > BROAD_FACTOR * scale) & (w0 > BROAD_RELATIVE * q_c)


def _fit_group(q, I, sigma, centres, w0, heights, lo, hi):
    """Fit one group of pseudo-Voigt peaks on a quadratic background over [lo, hi].

    Returns (params, covariance, chi2_red, selection, model) or None when the window holds
    too few points or the fit's covariance cannot be formed.
    """
    from scipy.optimize import least_squares

    sel = (q >= lo) & (q <= hi)
    npk = len(centres)
    if sel.sum() < 4 * npk + 6:
        return None
    qs, Is, ss = q[sel], I[sel], sigma[sel]
    qc = 0.5 * (qs[0] + qs[-1])
    # Start: linear background through the window's ends, areas from heights.
    b1 = (Is[-1] - Is[0]) / (qs[-1] - qs[0])
    b0 = 0.5 * (Is[0] + Is[-1])
    x0, lb, ub = [b0, b1, 0.0], [-np.inf] * 3, [np.inf] * 3
    for c, w, h in zip(centres, w0, heights):
        h = max(h - (b0 + b1 * (c - qc)), 1e-12)
        x0 += [c, w, h * w * 1.2, 0.5]
        lb += [c - w, 0.1 * w, 0, 0]
        ub += [c + w, 10 * w, np.inf, 1]

    t = qs - qc

    def parts(x):
        """The model and its derivatives (columns: b0, b1, b2, then c, w, a, eta per peak)."""
        cols = [np.ones_like(t), t, t * t]
        m = x[0] + x[1] * t + x[2] * t * t
        for j in range(npk):
            c, w, a, e = x[3 + 4 * j: 7 + 4 * j]
            d = qs - c
            hw = w / 2
            den = d * d + hw * hw
            lor, gau = _lorentz_gauss(d, w)
            m = m + a * (e * lor + (1 - e) * gau)
            d_c = e * (hw / np.pi) * 2 * d / den ** 2 + (1 - e) * gau * 2 * _G * d / (w * w)
            d_w = (e * (d * d - hw * hw) / (2 * np.pi * den ** 2)
                   + (1 - e) * gau * (2 * _G * d * d / w ** 3 - 1 / w))
            cols += [a * d_c, a * d_w, e * lor + (1 - e) * gau, a * (lor - gau)]
        return m, np.column_stack(cols)

    # an analytic Jacobian: finite differences cost 4 npk + 3 evaluations per step
    # at most 10 evaluations per parameter: a clean group converges in 10-30 in all (noise
    # "peaks" used up to 30 per parameter without converging)
    fit = least_squares(lambda x: (Is - parts(x)[0]) / ss, x0,
                        jac=lambda x: -parts(x)[1] / ss[:, None], bounds=(lb, ub),
                        x_scale="jac", max_nfev=10 * len(x0))

    def model(x):
        return parts(x)[0]

    try:
        cov = np.linalg.pinv(fit.jac.T @ fit.jac)
    except np.linalg.LinAlgError:
        return None
    dof = max(len(qs) - len(fit.x), 1)
    return fit.x, cov, float(fit.fun @ fit.fun / dof), sel, model(fit.x)


def _height(w, a, e, cov):
    """The peak's height above the background, a (e 2/(pi w) + (1 - e) sqrt(G/pi)/w), and its
    error from the (w, a, eta) block of the covariance."""
    lor0, gau0 = 2 / (np.pi * w), np.sqrt(_G / np.pi) / w
    shape = e * lor0 + (1 - e) * gau0
    grad = np.array([-a * shape / w, shape, a * (lor0 - gau0)])
    return a * shape, float(np.sqrt(max(grad @ cov @ grad, 0.0)))


def fit_peaks(q, I, sigma, min_snr=5.0, smooth=7, window=3.0):
    """Find and fit the peaks of a profile; report its broad features.

    Parameters
    ----------
    q, I, sigma : (m,) arrays
        Profile (q in 1/nm, ascending) and 1-sigma errors of I (> 0).
    min_snr : float
        Detection threshold (prominence / noise), see :func:`find_peaks_profile`.
    smooth : int
        Savitzky–Golay window for detection only (the fit uses the raw data).
    window : float
        Half-width of each fit window in units of the rough FWHM.

    Returns
    -------
    FittedPeaks
    """
    q, I, sigma = (np.asarray(v, float) for v in (q, I, sigma))
    if not (q.shape == I.shape == sigma.shape) or q.ndim != 1:
        raise PhasefitError("q, I and sigma must be 1D arrays of one length")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(I)) and np.all(sigma > 0)
            and np.all(np.isfinite(sigma))):
        raise PhasefitError("q and I must be finite and sigma finite and > 0")
    # An intensity scale far from 1 (I and sigma near 1e-300 or 1e300) would under- or
    # overflow the Jacobian's products: such a profile is fitted in units of a power of two
    # near its median sigma (exact), the areas scaled back. Others are fitted as they are.
    unit = 1.0
    median = float(np.median(sigma))
    if not UNIT_RANGE[0] <= median <= UNIT_RANGE[1]:
        unit = 2.0 ** round(np.log2(median))
        I, sigma = I / unit, sigma / unit
    full_q, spiked = q, single_bin_spikes(I, sigma)
    q, I, sigma = q[~spiked], I[~spiked], sigma[~spiked]
    idx, w0, snr = find_peaks_profile(q, I, sigma, min_snr, smooth)
    left_out = max(0, len(idx) - MAX_CANDIDATES)
    if left_out:
        keep = np.sort(np.argsort(-snr, kind="stable")[:MAX_CANDIDATES])
        idx, w0 = idx[keep], w0[keep]
    broad = _broad(q[idx], w0)
    # q, q_err, fwhm, fwhm_err, area, area_err, eta, chi2_red, edge, kind, strong
    rows = []
    for i in np.nonzero(broad)[0]:
        edge = q[idx[i]] - EDGE_FWHM * w0[i] < q[0] or q[idx[i]] + EDGE_FWHM * w0[i] > q[-1]
        rows.append([q[idx[i]], np.nan, w0[i], np.nan, np.nan, np.nan, np.nan, np.nan,
                     edge, "broad", True])
    curve = np.full(len(q), np.nan)
    narrow = np.nonzero(~broad)[0]
    centres, widths = q[idx[narrow]], w0[narrow]
    def overlapping(i, j):
        return abs(centres[i] - centres[j]) <= OVERLAP * (widths[i] + widths[j])

    for g in _groups(centres, widths):
        # A neighbour that overlaps the group (the chain was cut only at MAX_GROUP) is fitted
        # with it as context, its own values left to its group; one apart bounds the window.
        fit = list(g)
        if g[0] > 0 and overlapping(g[0] - 1, g[0]):
            fit.insert(0, g[0] - 1)
        if g[-1] + 1 < len(centres) and overlapping(g[-1], g[-1] + 1):
            fit.append(g[-1] + 1)
        own = [fit.index(i) for i in g]
        k = narrow[fit]
        lo, hi = (centres[fit[0]] - window * widths[fit[0]],
                  centres[fit[-1]] + window * widths[fit[-1]])
        # stop short of the next candidates, but keep EDGE_FWHM widths beyond the outer peaks
        if fit[0] > 0:
            lo = max(lo, min(centres[fit[0] - 1] + EDGE_FWHM * widths[fit[0] - 1],
                             centres[fit[0]] - EDGE_FWHM * widths[fit[0]]))
        if fit[-1] + 1 < len(centres):
            hi = min(hi, max(centres[fit[-1] + 1] - EDGE_FWHM * widths[fit[-1] + 1],
                             centres[fit[-1]] + EDGE_FWHM * widths[fit[-1]]))
        done = _fit_group(q, I, sigma, q[idx[k]], w0[k], I[idx[k]], lo, hi)
        if done is None:
            continue
        x, cov, chi2_red, sel, model = done
        err = np.sqrt(np.clip(np.diag(cov), 0, None))
        curve[sel] = model * unit
        for j in own:
            c, w, a, e = x[3 + 4 * j: 7 + 4 * j]
            ce, we, ae = err[3 + 4 * j: 6 + 4 * j]
            block = slice(4 + 4 * j, 7 + 4 * j)
            height, height_err = _height(w, a, e, cov[block, block])
            spacing = float(np.interp(c, q, np.gradient(q)))
            if not (height > 3 * height_err and w >= MIN_FWHM_POINTS * spacing):
                continue                  # not a significant, resolved peak
            edge = c - EDGE_FWHM * w < q[0] or c + EDGE_FWHM * w > q[-1]
            rows.append([c, ce, w, we, a * unit, ae * unit, e, chi2_red, edge, "bragg",
                         height > 10 * height_err])
    rows.sort(key=lambda r: r[0])
    arr = np.array([r[:8] for r in rows], float).reshape(len(rows), 8)
    flags = []
    for i, r in enumerate(rows):
        f = []
        if not r[10]:
            f.append("weak")
        for j in (i - 1, i + 1):
            if (r[9] == "bragg" and 0 <= j < len(rows) and rows[j][9] == "bragg"
                    and abs(rows[j][0] - r[0]) < 1.5 * (rows[j][2] + r[2])):
                f.append("overlap")
                break
        if r[8]:
            f.append("edge")
        flags.append(",".join(f))
    full_curve = np.full(len(full_q), np.nan)
    full_curve[~spiked] = curve
    return FittedPeaks(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5],
                       arr[:, 6], flags, arr[:, 7], [r[9] for r in rows], full_curve, left_out,
                       int(spiked.sum()))
