"""From synthetic 1D profiles of every candidate to the lattice: peak fitting + indexing.

Reference: the cell each profile was made from (its first 9 lines that are at least 0.04
1/nm apart, pseudo-Voigt peaks of FWHM 0.01 1/nm, at least three data intervals, on a q^-2
background, Gaussian noise).
Tolerance: lengths within 3.5 reported errors (the errors propagate the fitted peak-position
covariances through the weighted refinement).
"""

import numpy as np
import pytest

from phasefit.scattering import (
    LATTICE_NAMES,
    Task,
    analyse,
    get_lattice,
    index_peaks,
    synthetic_peaks,
    synthetic_profile,
)

from .test_indexing import CELLS, Q_ERR


@pytest.mark.parametrize("name", sorted(CELLS))
def test_profile_of_every_candidate(name):
    lat, L = get_lattice(name), np.array(CELLS[name])
    _, _, _, q_lines = synthetic_peaks(lat, L, 9, 1e-9, np.random.default_rng(0),
                                       min_separation=0.04)
    q = np.linspace(0.8 * q_lines[0], 1.1 * q_lines[-1], 1200)
    # FWHM 0.01 1/nm, or three data intervals where the grid is coarser (the lamellar one):
    # a measured peak spans several points, and a one-point "peak" is not told from noise
    fwhm = max(0.01, 3 * (q[1] - q[0]))
    I, s = synthetic_profile(q, q_lines, 2 * np.exp(-q_lines), np.full(len(q_lines), fwhm),
                             0.5, (0.5, 2.0), 0.02, np.random.default_rng(1))
    res = analyse(Task(name, q, I=I, sigma=s), LATTICE_NAMES)
    best = res.indexing.best
    assert best.lattice.name == name, res.indexing.verdict
    err = np.sqrt(np.diag(best.cov))
    assert np.all(np.abs(best.lengths - L) < 3.5 * err)
    assert len(res.fitted) >= 4


@pytest.mark.parametrize("name", ["tetragonal", "hexagonal", "rhombohedral", "tetragonal-I"])
def test_overlapping_lines_merged_into_one_peak(name):
    """Unresolved lines: a line within 0.05 1/nm above a kept line is not seen separately.

    (As if the resolution were 0.05 1/nm while positions are measured to 0.002 1/nm; the
    merged peak sits at the lower line, the upper one counts as unobserved.)
    """
    lat, L = get_lattice(name), np.array(CELLS[name])
    q, e, hkl, q_true = synthetic_peaks(lat, L, 10, Q_ERR, np.random.default_rng(3),
                                        min_separation=0.05)
    all_lines = synthetic_peaks(lat, L, 30, Q_ERR, np.random.default_rng(3))[3]
    assert np.sum(all_lines <= q_true[-1] + 1e-9) > len(q_true)      # some lines merged
    res = index_peaks(q, e)
    assert res.best.lattice.name == name
    err = np.sqrt(np.diag(res.best.cov))
    assert np.all(np.abs(res.best.lengths - L) < 3.5 * err)
