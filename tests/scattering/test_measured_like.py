"""Synthetic profiles with what measured ones carry, through reading, fitting and indexing.

`measured_like_profile`: a power-law background, a bilayer hump, beamstop noise up to five
times the written sigma with single-bin spikes, ten masked (NaN) bins, pseudo-Voigt Bragg
peaks of FWHM 0.02 1/nm (22 bins). Reference: the cell each profile is made from.
Tolerances: lengths within 3.5 reported errors; "no extra peak" means no indexed input
farther than 1 % from a true line.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from phasefit.scattering import (
    LATTICE_NAMES,
    Task,
    analyse,
    get_lattice,
    lines,
    measured_like_profile,
    read_profile,
)
from phasefit.scattering.lattices import q_of
from phasefit.scattering.peaks import single_bin_spikes

Q = np.linspace(0.3, 3.0, 3000)


def profile_file(tmp_path, name, length, columns=3, seed=1):
    _, X = lines(get_lattice(name), 6)
    q_lines = np.unique(np.round(q_of(X, np.array([1 / length ** 2])), 9))
    q_lines = q_lines[(q_lines > 0.5) & (q_lines < 2.9)][:8]
    I, s = measured_like_profile(Q, q_lines, 8 * np.exp(-q_lines), np.full(len(q_lines), 0.02),
                                 rng=seed)
    rows = np.column_stack([Q, I, s][:columns])
    path = tmp_path / f"{name}.dat"
    head = "q_nm^-1 I sigma" if columns == 3 else "q_nm^-1 I"
    np.savetxt(path, rows, header=head, fmt="%.10g")
    return path, q_lines


@pytest.mark.parametrize("name, length", [("lamellar", 6.0), ("cubic-Pn3m", 9.0),
                                          ("hex2d", 5.0), ("cubic-Ia3d", 14.0)])
def test_true_lattice_first_and_nothing_made_of_the_noise(tmp_path, name, length):
    path, q_lines = profile_file(tmp_path, name, length)
    p = read_profile(path)
    assert p.meta["masked_bins"] == 10
    result = analyse(Task(name, p.q, I=p.I, sigma=p.sigma), LATTICE_NAMES)
    best = result.indexing.best
    assert best.lattice.name == name, result.indexing.verdict
    assert abs(best.a - length) < 3.5 * best.a_err
    used = result.fitted.q[result.fitted.bragg]
    assert np.all(np.min(np.abs(used[:, None] - q_lines[None, :]), axis=1) < 0.01 * used)
    assert result.fitted.spikes_removed > 0


def test_two_column_file_through_the_command(tmp_path):
    path, _ = profile_file(tmp_path, "cubic-Pn3m", 9.0, columns=2)
    done = subprocess.run([sys.executable, "-m", "phasefit", "index", str(path), "--json"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    sample = json.loads(done.stdout)["samples"][0]
    assert sample["sigma_estimated"] and sample["masked_bins"] == 10
    assert sample["decided"] and sample["solutions"][0]["lattice"] == "cubic-Pn3m"
    assert "sigma not in" in done.stderr and "10 masked bins" in done.stderr


def test_a_spike_is_one_bin_and_a_resolved_peak_is_not():
    x = np.arange(200, dtype=float)
    sigma = np.full(200, 0.01)
    flat = np.ones(200)
    spiked = flat.copy()
    spiked[50] += 1.0
    assert np.nonzero(single_bin_spikes(spiked, sigma))[0].tolist() == [50]
    # a Gaussian of FWHM 2 bins: the neighbours of its top are at half its height
    peak = flat + np.exp(-4 * np.log(2) * ((x - 120) / 2.0) ** 2)
    assert not single_bin_spikes(peak, sigma).any()
