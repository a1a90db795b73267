"""Indexing peak lists as measured: a systematic position error and a physical cell range.

References are the cells the lists are made from (exact lines of phasefit's own lattices);
the perturbations are those met in measured data: one line 0.5 % off its ideal position with
fit-only errors of 0.03 % of q, and a bilayer hump taken for a line.
"""

import numpy as np
import pytest

from phasefit.scattering import (
    CELL_RANGE_NM,
    Q_REL_ERROR,
    effective_errors,
    get_lattice,
    index_peaks,
    lines,
)
from phasefit.scattering.lattices import q_of

FIT_ONLY = 3e-4          # relative error of a peak position from a fit's covariance alone


def first_lines(name, a, n):
    _, X = lines(get_lattice(name), 4)
    return np.unique(np.round(q_of(X, np.array([1 / a ** 2])), 10))[:n]


def test_effective_error_adds_the_systematic_term_in_quadrature():
    q, e = np.array([1.0, 2.0]), np.array([3e-4, 8e-4])
    assert effective_errors(q, e, 0.002) == pytest.approx(np.hypot(e, 0.002 * q), rel=1e-15)
    assert effective_errors(q, e, 0.0) == pytest.approx(e, rel=0)


def test_one_cubic_line_half_a_percent_off():
    # Im3m, a = 11 nm, its first seven lines, the fourth (sqrt 8) 0.5 % high: with the fit
    # errors alone it sits 17 errors off its line and the pattern is not decided (Pm3n
    # within 6); with the default systematic term (2.5 errors off) Im3m is decided and a is
    # within 3.5 of its reported errors (the shifted line pulls it by less than 0.1 %).
    q = first_lines("cubic-Im3m", 11.0, 7)
    q[3] *= 1.005
    bare = index_peaks(q, FIT_ONLY * q, q_rel_error=0.0)
    assert not bare.decided
    ix = index_peaks(q, FIT_ONLY * q)
    assert ix.decided and ix.best.lattice.name == "cubic-Im3m", ix.verdict
    assert abs(ix.best.a - 11.0) < 3.5 * ix.best.a_err
    assert Q_REL_ERROR == 0.002


def test_lamellar_pair_with_the_second_order_half_a_percent_off():
    # d = 6 nm, orders 1 and 2, the second 0.5 % high. With fit errors alone the two peaks
    # cannot be orders of one d: the best lamellar cell is the second peak alone as the
    # first order (d = 2.985 nm, the first peak unrelated). With the systematic term both
    # are indexed and d is 6 nm within 3.5 errors.
    q = np.array([2 * np.pi / 6.0, 2 * 2 * np.pi / 6.0 * 1.005])
    bare = index_peaks(q, FIT_ONLY * q, q_rel_error=0.0)
    assert bare.best.a == pytest.approx(3.0, rel=0.01)
    ix = index_peaks(q, FIT_ONLY * q)
    assert ix.best.lattice.name == "lamellar"
    assert abs(ix.best.a - 6.0) < 3.5 * ix.best.a_err and ix.best.indexed.all()


def test_a_hump_taken_for_a_line_makes_no_tiny_cell():
    # Lamellar d = 5 nm (orders 1, 2) and a bilayer hump at 3.93 1/nm picked as a peak:
    # without a cell range the best is a "tetragonal" cell a = 2 pi / 3.93 = 1.60 nm, c = 5
    # nm; within the default 2-50 nm no such cell is a candidate and lamellar is the best.
    q = np.array([2 * np.pi / 5.0, 2 * 2 * np.pi / 5.0, 3.93])
    free = index_peaks(q, FIT_ONLY * q, cell_range=None)
    assert free.best.lattice.name == "tetragonal" and free.best.a == pytest.approx(1.599,
                                                                                   abs=0.01)
    ix = index_peaks(q, FIT_ONLY * q)
    assert ix.best.lattice.name == "lamellar" and ix.best.a == pytest.approx(5.0, rel=1e-3)
    lo, hi = CELL_RANGE_NM
    assert all(lo <= length <= hi for s in ix.solutions for length in s.lengths)
