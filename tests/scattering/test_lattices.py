"""Candidate lattices: reflection conditions derived from the space groups, and d-spacings.

References: the allowed cubic sequences h^2+k^2+l^2 are those of the International Tables
(vol. A, reflection conditions of Ia-3d, Pn-3m, Im-3m, Pm-3n, Fd-3m) as tabulated in the
lyotropic-phase literature (e.g. Seddon & Templer; gyroid Ia3d: sqrt 6, 8, 14, 16, 20, 22,
24, 26; diamond Pn3m: 2, 3, 4, 6, 8, 9, 10, 11; primitive Im3m: 2, 4, 6, ...). The d-spacings
are checked against an independent route: the reciprocal basis from the direct lattice
vectors (numpy inverse), not the closed forms used by the code.
"""

import itertools

import numpy as np
import pytest

from phasefit.errors import PhasefitError
from phasefit.scattering import LATTICE_NAMES, absent, get_lattice, lines, parse_lattices
from phasefit.scattering.lattices import q_of

CUBIC = {
    "cubic-Ia3d": [6, 8, 14, 16, 20, 22, 24, 26, 30, 32],
    "cubic-Pn3m": [2, 3, 4, 6, 8, 9, 10, 11, 12, 14],
    "cubic-Im3m": [2, 4, 6, 8, 10, 12, 14, 16, 18, 20],
    "cubic-Pm3n": [2, 4, 5, 6, 8, 10, 12, 13, 14, 16],
    "cubic-Fd3m": [3, 8, 11, 12, 16, 19, 24, 27, 32, 35],
}


def test_names_are_the_documented_names():
    assert LATTICE_NAMES == ("tetragonal", "hexagonal", "lamellar", "hex2d", "rect2d",
                             "cubic-Ia3d", "cubic-Pn3m", "cubic-Im3m", "cubic-Pm3n",
                             "cubic-Fd3m", "rhombohedral", "tetragonal-I")
    assert parse_lattices("all") == parse_lattices(",".join(LATTICE_NAMES))
    with pytest.raises(PhasefitError, match="unknown lattice 'cubic-Xyz'"):
        parse_lattices("tetragonal,cubic-Xyz")


@pytest.mark.parametrize("name", sorted(CUBIC))
def test_cubic_allowed_sequences(name):
    hkl, X = lines(get_lattice(name), 6)
    assert X[:10, 0].tolist() == CUBIC[name]


BOX = np.array(list(itertools.product(range(-4, 5), repeat=3)))
BOX = BOX[np.any(BOX != 0, axis=1)]


@pytest.mark.parametrize("name, rule", [
    ("tetragonal-I", lambda h, k, l: (h + k + l) % 2 != 0),
    ("rhombohedral", lambda h, k, l: (-h + k + l) % 3 != 0),
    ("tetragonal", lambda h, k, l: np.zeros_like(h, bool)),
    ("hexagonal", lambda h, k, l: np.zeros_like(h, bool)),
    ("cubic-Im3m", lambda h, k, l: (h + k + l) % 2 != 0),
])
def test_closed_form_conditions(name, rule):
    """Centrings I (h+k+l = 2n) and R-obverse (-h+k+l = 3n); P groups without glides: none."""
    h, k, l = BOX.T
    np.testing.assert_array_equal(absent(get_lattice(name), BOX), rule(h, k, l))


def test_cmm_centring():
    hk0 = BOX[BOX[:, 2] == 0]
    np.testing.assert_array_equal(absent(get_lattice("rect2d"), hk0),
                                  (hk0[:, 0] + hk0[:, 1]) % 2 != 0)


def test_pn3m_glide_and_fd3m_diamond_glide():
    """Pn-3m: 0kl with k+l odd absent; Fd-3m: h00 with h != 4n absent (International Tables)."""
    pn = get_lattice("cubic-Pn3m")
    assert absent(pn, [[0, 1, 0], [0, 2, 1]]).all()
    assert not absent(pn, [[0, 1, 1], [1, 1, 1]]).any()
    fd = get_lattice("cubic-Fd3m")
    assert absent(fd, [[2, 0, 0], [6, 0, 0], [4, 2, 0]]).all()
    assert not absent(fd, [[4, 0, 0], [1, 1, 1], [2, 2, 0]]).any()


def _direct_basis(name, a, c):
    if name in ("hexagonal", "rhombohedral", "hex2d"):
        return np.array([[a, 0, 0], [-a / 2, a * np.sqrt(3) / 2, 0], [0, 0, c]])
    return np.diag([a, a if name.startswith(("tetragonal", "cubic")) else c,
                    c if name.startswith("tetragonal") else a])


@pytest.mark.parametrize("name", ["tetragonal", "hexagonal", "rhombohedral", "tetragonal-I",
                                  "cubic-Ia3d", "hex2d"])
def test_q_against_reciprocal_basis(name):
    lat = get_lattice(name)
    a, c = 10.0, 7.3
    hkl, X = lines(lat, 4)
    p = [1 / a ** 2, 1 / c ** 2][:lat.n_params]
    B = 2 * np.pi * np.linalg.inv(_direct_basis(name, a, c)).T     # rows: reciprocal vectors
    q_ref = np.linalg.norm(hkl @ B, axis=1)
    np.testing.assert_allclose(q_of(X, p), q_ref, rtol=1e-12)


def test_rect2d_q():
    lat = get_lattice("rect2d")
    hkl, X = lines(lat, 4)
    q_ref = 2 * np.pi * np.sqrt(hkl[:, 0] ** 2 / 8.0 ** 2 + hkl[:, 1] ** 2 / 5.0 ** 2)
    np.testing.assert_allclose(q_of(X, [1 / 64, 1 / 25]), q_ref, rtol=1e-12)
