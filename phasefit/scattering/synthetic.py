"""Synthetic peak lists and 1D profiles from known cells (for tests, benchmarks, examples).

Pure functions with an explicit random generator; nothing here is used by the analysis.
"""

import numpy as np

from .lattices import lines, q_of

__all__ = ["synthetic_peaks", "synthetic_profile", "measured_like_profile"]


def synthetic_peaks(lat, lengths, n_peaks=10, q_err=0.002, rng=None, missing=0, spurious=0,
                    min_separation=0.0):
    """Peaks of a known cell: its first lines, some dropped, some added, positions noisy.

    Parameters
    ----------
    lat : Lattice
    lengths : sequence of float
        a (, c) in nm.
    n_peaks : int
        Number of lines (lowest q first) before dropping ``missing`` of them.
    q_err : float
        1-sigma error of each position (1/nm); the positions are drawn with it.
    rng : numpy.random.Generator
    missing : int
        Lines dropped at random (never the first).
    spurious : int
        Unrelated peaks added, uniform between the first and the last line.
    min_separation : float
        Lines closer than this (1/nm) to a kept line are merged (dropped), as in a measurement.

    Returns
    -------
    q, q_err : (m,) arrays (1/nm), ascending
    hkl : (m, 3) int array
        The true reflections (zeros for spurious peaks).
    q_true : (m,) array
        Exact positions (nan for spurious peaks).
    """
    rng = np.random.default_rng(rng)
    lengths = np.asarray(lengths, float)
    hkl, X = lines(lat, 10)
    qt = q_of(X, 1 / lengths ** 2)
    order = np.argsort(qt)
    hkl, qt = hkl[order], qt[order]
    keep = [0]
    for i in range(1, len(qt)):
        if qt[i] - qt[keep[-1]] > max(min_separation, 1e-9):
            keep.append(i)
    hkl, qt = hkl[keep][:n_peaks], qt[keep][:n_peaks]
    if missing:
        drop = rng.choice(np.arange(1, len(qt)), size=missing, replace=False)
        mask = np.ones(len(qt), bool)
        mask[drop] = False
        hkl, qt = hkl[mask], qt[mask]
    if spurious:
        qs = rng.uniform(qt[0], qt[-1], spurious)
        hkl = np.concatenate([hkl, np.zeros((spurious, 3), int)])
        qt = np.concatenate([qt, np.full(spurious, np.nan)])
        qobs_s = qs
    else:
        qobs_s = np.zeros(0)
    qobs = np.concatenate([qt[:len(qt) - spurious] + rng.normal(0, q_err, len(qt) - spurious),
                           qobs_s])
    order = np.argsort(qobs)
    return qobs[order], np.full(len(qobs), q_err), hkl[order], qt[order]


def synthetic_profile(q, centers, areas, widths, eta=0.5, background=(1.0, 0.0),
                      noise=0.01, rng=None):
    """A 1D profile: pseudo-Voigt peaks on a power-law background, Gaussian noise.

    Parameters
    ----------
    q : (m,) array
        Grid (1/nm).
    centers, areas, widths : (p,) arrays
        Peak centres (1/nm), integrated intensities (I x 1/nm) and FWHMs (1/nm).
    eta : float
        Lorentzian fraction of every peak.
    background : (float, float)
        (B0, s): background B0 * q^-s (B0 at q = 1/nm).
    noise : float
        Standard deviation of the noise (intensity units); also returned as sigma.

    Returns
    -------
    I, sigma : (m,) arrays
    """
    from .peaks import pseudo_voigt

    rng = np.random.default_rng(rng)
    q = np.asarray(q, float)
    model = background[0] * q ** (-background[1])
    for c, h, w in zip(centers, areas, widths):
        model = model + h * pseudo_voigt(q, c, w, eta)
    sigma = np.full(len(q), float(noise))
    return model + rng.normal(0, noise, len(q)), sigma


def measured_like_profile(q, centers, heights, fwhm, rng=None, hump=(0.3, 0.4, 3.0),
                          spikes=15, masked=10, beamstop=0.15):
    """A profile with what measured ones have: Poisson-like noise on a power-law background,
    a broad hump, noise spikes and a beamstop edge at low q, masked (NaN) bins.

    Parameters
    ----------
    q : (m,) array
        Grid (1/nm), ascending.
    centers, heights, fwhm : (p,) arrays
        Bragg peaks: centres (1/nm), heights above the background and FWHMs (1/nm); pseudo-
        Voigt, Lorentz fraction 0.5.
    rng : numpy.random.Generator or seed
    hump : (float, float, float)
        Centre as a fraction of q's range from its start, FWHM over that centre, and height:
        a bilayer form-factor maximum.
    spikes : int
        Noise spikes (single bins, 5-30 times the noise) in the first half of ``beamstop``,
        where the noise is also up to five times larger than the sigma written for it
        (falling off with q, as away from a beamstop).
    masked : int
        Bins set to NaN (I and sigma), as a detector gap leaves them.
    beamstop : float
        Fraction of the range at low q behind the beamstop edge (intensity rising steeply).

    Returns
    -------
    I, sigma : (m,) arrays
        NaN where masked; sigma is what an integration would write (too small at low q).
    """
    from .peaks import pseudo_voigt

    rng = np.random.default_rng(rng)
    q = np.asarray(q, float)
    span = q[-1] - q[0]
    background = 2.0 * (q / q[0]) ** -2.5 + 0.5
    background = background + 50.0 * np.exp(-(q - q[0]) / (0.2 * beamstop * span))
    centre = q[0] + hump[0] * span
    width = hump[1] * centre
    model = background + hump[2] * np.exp(-4 * np.log(2) * ((q - centre) / width) ** 2)
    for c, h, w in zip(centers, heights, fwhm):
        model = model + h * pseudo_voigt(q, c, w, 0.5) / pseudo_voigt(c, c, w, 0.5)
    sigma = np.sqrt(model) * 0.05
    noise = sigma * (1.0 + 4.0 * np.exp(-(q - q[0]) / (0.3 * beamstop * span)))
    intensity = model + rng.normal(0, 1, len(q)) * noise
    low = np.nonzero(q < q[0] + 0.5 * beamstop * span)[0]
    if spikes and len(low):
        at = rng.choice(low, size=min(spikes, len(low)), replace=False)
        intensity[at] += rng.uniform(5, 30, len(at)) * noise[at]
    if masked:
        at = rng.choice(len(q), size=masked, replace=False)
        intensity[at], sigma[at] = np.nan, np.nan
    return intensity, sigma
