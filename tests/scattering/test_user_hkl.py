"""User-given hkl are constraints of the indexing, not only carried through to the output.

Reference: a hex2d cell (a = 5 nm), lines 1 : sqrt 3 : 2 of q10, which Im3m (sqrt 2 : sqrt 6 :
sqrt 8) indexes just as well: without hkl the pattern is undecided (Im3m within 6 of hex2d).
"""

import numpy as np
import pytest

from phasefit.scattering import index_peaks

Q10 = 2 * np.pi / (5.0 * np.sqrt(3) / 2)
Q = Q10 * np.array([1.0, np.sqrt(3), 2.0])
ERR = 3e-4 * Q


def test_hkl_decide_between_lattices_that_index_the_same_positions():
    free = index_peaks(Q, ERR)
    assert not free.decided and "cubic-Im3m" in free.competitors
    # (1 0), (1 1), (2 0) are hex2d's own lines; in Im3m (1 0 0) is absent (h + k + l odd),
    # and in every other candidate one of them is absent or off the peaks: hex2d alone.
    ix = index_peaks(Q, ERR, hkl_user=[(1, 0, 0), (1, 1, 0), (2, 0, 0)])
    assert ix.decided and ix.best.lattice.name == "hex2d"
    assert [s.lattice.name for s in ix.solutions] == ["hex2d"]
    assert abs(ix.best.a - 5.0) < 3.5 * ix.best.a_err
    assert ix.user_hkl_constraints == 3


def test_one_hkl_holds_its_peak_on_that_line_in_every_candidate():
    # (1 1 0) given for the first peak only: every candidate indexes that peak by a line of
    # its own (1 1 0) metric, and Im3m, where (1 1 0) is the first line, fits best.
    ix = index_peaks(Q, ERR, hkl_user=[(1, 1, 0), None, None])
    assert ix.best.lattice.name == "cubic-Im3m"
    for s in ix.solutions:
        assert s.indexed[0] and s.hkl[0].tolist() == [1, 1, 0], s.lattice.name


@pytest.mark.parametrize("hkl", [[(1, 0, 0), (2, 0, 0), (3, 0, 0)],
                                 [(0, 0, 1), (0, 0, 2), (0, 0, 3)]])
def test_lamellar_orders_however_written(hkl):
    # Orders 1, 2, 3 of d = 2 pi nm, written h00 or 00l: lamellar stays a candidate (under
    # the suite's warnings-as-errors: no overflow on the way), d within 3.5 errors.
    q = np.array([1.0, 2.0, 3.0])
    ix = index_peaks(q, 1e-3 * q, hkl_user=hkl)
    assert ix.best.lattice.name == "lamellar"
    assert abs(ix.best.a - 2 * np.pi) < 3.5 * ix.best.a_err


def test_hkl_no_lattice_has_is_said():
    q = np.array([1.0, 2.0, 3.0])
    ix = index_peaks(q, 1e-3 * q, hkl_user=[(1, 1, 1), (2, 2, 2), (7, 7, 7)])
    assert ix.verdict == "undecided: no candidate indexes the peaks with the given hkl"


@pytest.mark.parametrize("cell, message", [("110", "'1 1 0'"), ("0 0 0", "no reflection")])
def test_ambiguous_or_empty_hkl_is_refused_on_reading(tmp_path, cell, message):
    from phasefit.errors import DataFormatError
    from phasefit.scattering import read_peak_list

    path = tmp_path / "p.csv"
    path.write_text(f"sample,q,q_err,unit,hkl\nA,1.0,0.001,nm^-1,{cell}\n")
    with pytest.raises(DataFormatError, match=message):
        read_peak_list(path)
