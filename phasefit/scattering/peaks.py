"""Finding and fitting the peaks of a 1D scattering profile.

Peaks are found with :func:`scipy.signal.find_peaks` on a Savitzky–Golay-smoothed profile
(prominence at least ``min_snr`` times the local sigma(I)), grouped where their windows
overlap, and each group is fitted by weighted least squares
(:func:`scipy.optimize.least_squares`, residuals (I - model)/sigma) as a sum of area-normalised
pseudo-Voigt peaks on a quadratic local background. Errors come from the covariance
(J^T J)^-1 at the optimum, with sigma(I) taken as known (not rescaled by χ²/dof), so they
scale linearly with the noise.

A fitted peak whose area is below 3 times its error is not significant and is dropped.
Flags: ``weak`` when the area is less than 10 times its error, ``overlap`` when a neighbour's
centre is closer than 1.5 times the sum of the two FWHMs (the peaks' wings then share the
fit), ``edge`` when the fit window is cut by the end of the data.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError

__all__ = ["pseudo_voigt", "FittedPeaks", "find_peaks_profile", "fit_peaks"]

_G = 4 * np.log(2)
#: Median sigma(I) outside this range: the profile is fitted in units of sigma (see fit_peaks).
UNIT_RANGE = (1e-30, 1e30)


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
    x = np.asarray(q, float) - center
    hw = fwhm / 2
    lor = hw / np.pi / (x * x + hw * hw)
    gau = np.sqrt(_G / np.pi) / fwhm * np.exp(-_G * x * x / (fwhm * fwhm))
    return eta * lor + (1 - eta) * gau


@dataclass
class FittedPeaks:
    """Fitted peaks of one profile (q and widths in 1/nm), ascending in q.

    Attributes
    ----------
    q, q_err, fwhm, fwhm_err, area, area_err, eta : (p,) arrays
        Centre, FWHM, integrated intensity (I unit x 1/nm) and Lorentzian fraction.
    flags : list of str
        Comma-separated flags per peak ("" when none): weak, overlap, edge.
    chi2_red : (p,) array
        Reduced χ² of the fit group the peak belongs to.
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

    def __len__(self):
        return len(self.q)


def find_peaks_profile(q, I, sigma, min_snr=5.0, smooth=7):
    """Candidate peaks: indices and rough FWHMs (1/nm) from scipy.signal.

    Parameters
    ----------
    q, I, sigma : (m,) arrays
    min_snr : float
        Minimum prominence in units of the local sigma(I) of the smoothed profile.
    smooth : int
        Savitzky–Golay window (points, odd); 0 or 1 for none.

    Returns
    -------
    idx : (p,) int array
    fwhm : (p,) array
    """
    from scipy.signal import find_peaks, peak_widths, savgol_filter

    q, I, sigma = (np.asarray(v, float) for v in (q, I, sigma))
    if smooth and smooth > 2 and len(I) > smooth:
        Is = savgol_filter(I, smooth, 2)
        # Noise of a quadratic Savitzky–Golay smooth is about sqrt(3 (3m^2-7) / (4m(m^2-4)))
        # of the raw noise (m the window); conservative: scale by sqrt(1/ (smooth/2)).
        s_eff = sigma / np.sqrt(smooth / 2)
    else:
        Is, s_eff = I, sigma
    idx, props = find_peaks(Is, prominence=0, width=1.5)
    keep = props["prominences"] >= min_snr * s_eff[idx]
    idx = idx[keep]
    if len(idx) == 0:
        return idx, np.zeros(0)
    w = peak_widths(Is, idx, rel_height=0.5)[0]
    dq = np.gradient(q)[idx]
    return idx, np.maximum(w * dq, 2 * dq)


def fit_peaks(q, I, sigma, min_snr=5.0, smooth=7, window=3.0):
    """Find and fit the peaks of a profile.

    Parameters
    ----------
    q, I, sigma : (m,) arrays
        Profile (q in 1/nm, ascending) and 1-sigma errors of I (> 0).
    min_snr : float
        Detection threshold (prominence / sigma), see :func:`find_peaks_profile`.
    smooth : int
        Savitzky–Golay window for detection only (the fit uses the raw data).
    window : float
        Half-width of each fit window in units of the rough FWHM.

    Returns
    -------
    FittedPeaks
    """
    from scipy.optimize import least_squares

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
    idx, w0 = find_peaks_profile(q, I, sigma, min_snr, smooth)
    rows = []
    # Groups: consecutive peaks whose windows overlap are fitted together.
    groups, cur = [], []
    for k in range(len(idx)):
        if cur and q[idx[k]] - window * w0[k] > q[idx[cur[-1]]] + window * w0[cur[-1]]:
            groups.append(cur)
            cur = []
        cur.append(k)
    if cur:
        groups.append(cur)
    for g in groups:
        lo = q[idx[g[0]]] - window * w0[g[0]]
        hi = q[idx[g[-1]]] + window * w0[g[-1]]
        sel = (q >= lo) & (q <= hi)
        qs, Is, ss = q[sel], I[sel], sigma[sel]
        edge = lo < q[0] or hi > q[-1]
        npk = len(g)
        if sel.sum() < 4 * npk + 6:
            continue
        qc = 0.5 * (qs[0] + qs[-1])
        # Start: linear background through the window's ends, areas from heights.
        b1 = (Is[-1] - Is[0]) / (qs[-1] - qs[0])
        b0 = 0.5 * (Is[0] + Is[-1])
        x0, lb, ub = [b0, b1, 0.0], [-np.inf] * 3, [np.inf] * 3
        for k in g:
            h = max(I[idx[k]] - (b0 + b1 * (q[idx[k]] - qc)), 1e-12)
            x0 += [q[idx[k]], w0[k], h * w0[k] * 1.2, 0.5]
            lb += [q[idx[k]] - w0[k], 0.1 * w0[k], 0, 0]
            ub += [q[idx[k]] + w0[k], 10 * w0[k], np.inf, 1]

        def model(x, qs=qs, qc=qc, npk=npk):
            m = x[0] + x[1] * (qs - qc) + x[2] * (qs - qc) ** 2
            for j in range(npk):
                c, w, a, e = x[3 + 4 * j: 7 + 4 * j]
                m = m + a * pseudo_voigt(qs, c, w, e)
            return m

        fit = least_squares(lambda x: (Is - model(x)) / ss, x0, bounds=(lb, ub), x_scale="jac")
        J = fit.jac
        try:
            cov = np.linalg.pinv(J.T @ J)
        except np.linalg.LinAlgError:
            continue
        dof = max(len(qs) - len(fit.x), 1)
        chi2_red = float(fit.fun @ fit.fun / dof)
        for j, k in enumerate(g):
            c, w, a, e = fit.x[3 + 4 * j: 7 + 4 * j]
            err = np.sqrt(np.clip(np.diag(cov)[3 + 4 * j: 7 + 4 * j], 0, None))
            if not a > 3 * err[2]:
                continue                  # not a significant peak
            rows.append([c, err[0], w, err[1], a * unit, err[2] * unit, e, chi2_red, edge])
    if not rows:
        empty = np.zeros(0)
        return FittedPeaks(empty, empty, empty, empty, empty, empty, empty, [], empty)
    rows.sort(key=lambda r: r[0])
    arr = np.array([r[:8] for r in rows], float)
    flags = []
    for i, r in enumerate(rows):
        f = []
        if not r[4] > 10 * r[5]:
            f.append("weak")
        for j in (i - 1, i + 1):
            if 0 <= j < len(rows) and abs(rows[j][0] - r[0]) < 1.5 * (rows[j][2] + r[2]):
                f.append("overlap")
                break
        if r[8]:
            f.append("edge")
        flags.append(",".join(f))
    return FittedPeaks(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5],
                       arr[:, 6], flags, arr[:, 7])
