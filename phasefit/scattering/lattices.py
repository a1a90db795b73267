"""Candidate lattices of lyotropic phases, their reflection conditions and their lines.

Every candidate has one or two free lengths and a *metric* that is linear in the inverse
squared lengths: for a reflection ``hkl``

.. math:: Q \\equiv 1/d^2 = \\sum_j X_j(hkl)\\, p_j, \\qquad q = 2\\pi\\sqrt{Q},

with ``p = (1/a^2,)`` or ``p = (1/a^2, 1/c^2)``:

=============== ========= ================================ ===================================
name            symbol    X(hkl)                           reflection conditions
=============== ========= ================================ ===================================
lamellar        L         h^2  (reflections h 0 0)         none (a is the repeat distance)
hex2d           p6mm      4/3 (h^2+hk+k^2)  (hk0)          none
rect2d          cmm       h^2, k^2  (hk0; c holds b)       h+k = 2n (centring)
tetragonal      P4/mmm    h^2+k^2, l^2                     none
tetragonal-I    I4/mmm    h^2+k^2, l^2                     from the space group (h+k+l = 2n)
hexagonal       P6/mmm    4/3 (h^2+hk+k^2), l^2            none
rhombohedral    R-3m (H)  4/3 (h^2+hk+k^2), l^2            from the space group (-h+k+l = 3n)
cubic-*         Ia3d ...  h^2+k^2+l^2                      from the space group
=============== ========= ================================ ===================================

Reflection conditions are *derived* from the space-group operations, not typed in: a
reflection h (row vector) is systematically absent iff some operation (R, t) of the group
leaves it fixed, h R = h, while h.t is not an integer — then the structure factor obeys
F(h) = F(h) exp(2 pi i h.t) and must vanish (International Tables for Crystallography vol. A,
sect. 1.6). The operations (with the centring translations) come from spglib's copy of the
International Tables' Hall-symbol database; the 2D centred rectangular cell uses its
centring translation (1/2, 1/2) directly. Conditions from special positions are not
systematic and are not applied.

A powder *line* is the set of reflections of equal d: all hkl with the same X(hkl). A line
is allowed if any of its reflections is; its label is one allowed reflection, preferring
non-negative indices.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import PhasefitError

__all__ = ["Lattice", "LATTICES", "LATTICE_NAMES", "get_lattice", "parse_lattices",
           "absent", "lines", "q_of", "TABLE_INDEX"]


@dataclass(frozen=True)
class Lattice:
    """One candidate lattice.

    Attributes
    ----------
    name : str
        CLI name (``tetragonal``, ``cubic-Ia3d``, ...).
    symbol : str
        Space (or plane) group symbol.
    dim : int
        1 (lamellar), 2 (2D lattices) or 3.
    params : tuple of str
        Free lengths, ``("a",)`` or ``("a", "c")`` (for ``rect2d`` the second is b, stored as c).
    hall : int or None
        Hall number of the space group in spglib's database (3D groups).
    """

    name: str
    symbol: str
    dim: int
    params: tuple
    hall: int = None
    metric: str = "cubic"    # which X(hkl): lamellar, hex2d, rect, tetragonal, hexagonal, cubic

    @property
    def n_params(self):
        return len(self.params)


LATTICES = (
    Lattice("tetragonal", "P4/mmm", 3, ("a", "c"), 400, "tetragonal"),
    Lattice("hexagonal", "P6/mmm", 3, ("a", "c"), 485, "hexagonal"),
    Lattice("lamellar", "lamellar", 1, ("a",), None, "lamellar"),
    Lattice("hex2d", "p6mm", 2, ("a",), None, "hex2d"),
    Lattice("rect2d", "cmm", 2, ("a", "c"), None, "rect"),
    Lattice("cubic-Ia3d", "Ia-3d", 3, ("a",), 530, "cubic"),
    Lattice("cubic-Pn3m", "Pn-3m", 3, ("a",), 522, "cubic"),
    Lattice("cubic-Im3m", "Im-3m", 3, ("a",), 529, "cubic"),
    Lattice("cubic-Pm3n", "Pm-3n", 3, ("a",), 520, "cubic"),
    Lattice("cubic-Fd3m", "Fd-3m", 3, ("a",), 526, "cubic"),
    Lattice("rhombohedral", "R-3m (hexagonal setting)", 3, ("a", "c"), 458, "hexagonal"),
    Lattice("tetragonal-I", "I4/mmm", 3, ("a", "c"), 424, "tetragonal"),
)
LATTICE_NAMES = tuple(lat.name for lat in LATTICES)
_BY_NAME = {lat.name.lower(): lat for lat in LATTICES}


def get_lattice(name):
    """The :class:`Lattice` called ``name`` (case-insensitive)."""
    try:
        return _BY_NAME[name.strip().lower()]
    except KeyError:
        raise PhasefitError(f"unknown lattice {name!r}; expected one of "
                            f"{', '.join(LATTICE_NAMES)} or all") from None


def parse_lattices(text):
    """Lattices from a comma-separated list of names, or all of them for ``all``."""
    names = [t for t in (s.strip() for s in text.split(",")) if t]
    if not names:
        raise PhasefitError("--lattice needs at least one name")
    if any(n.lower() == "all" for n in names):
        return LATTICES
    out = []
    for n in names:
        lat = get_lattice(n)
        if lat not in out:
            out.append(lat)
    return tuple(out)


@lru_cache(maxsize=None)
def _operations(lat):
    """Rotations (m, 3, 3) and translations (m, 3) of the lattice's group (with centrings)."""
    if lat.hall is not None:
        import warnings

        import spglib

        with warnings.catch_warnings():
            # spglib >= 2.5 warns about its legacy error reporting on every call; the
            # database lookup of a valid Hall number cannot fail.
            warnings.simplefilter("ignore", DeprecationWarning)
            ops = spglib.get_symmetry_from_database(lat.hall)
        return np.asarray(ops["rotations"], float), np.asarray(ops["translations"], float)
    rot = np.eye(3)[None]
    if lat.metric == "rect":    # cmm: the centring translation (1/2, 1/2)
        return np.concatenate([rot, rot]), np.array([[0, 0, 0], [0.5, 0.5, 0]], float)
    return rot, np.zeros((1, 3))


def absent(lat, hkl):
    """Whether each reflection is systematically absent in ``lat``.

    Parameters
    ----------
    lat : Lattice
    hkl : (n, 3) int array

    Returns
    -------
    (n,) bool array
    """
    hkl = np.asarray(hkl, float).reshape(-1, 3)
    rot, trans = _operations(lat)
    out = np.zeros(len(hkl), bool)
    # one operation at a time: (n, 3) arrays, not an (n, ops, 3) one (up to 192 operations)
    for r, t in zip(rot, trans):
        phase = hkl @ t
        shifted = np.abs(phase - np.round(phase)) > 1e-9
        if shifted.any():
            out |= shifted & np.all(np.abs(hkl @ r - hkl) < 1e-9, axis=1)
    return out


def _design(metric, hkl):
    """X(hkl), (n, n_params): 1/d^2 = X @ p."""
    h, k, l = (hkl[:, i].astype(float) for i in range(3))
    if metric == "lamellar":
        return (h * h)[:, None]
    if metric == "hex2d":
        return (4 / 3 * (h * h + h * k + k * k))[:, None]
    if metric == "rect":
        return np.stack([h * h, k * k], axis=1)
    if metric == "tetragonal":
        return np.stack([h * h + k * k, l * l], axis=1)
    if metric == "hexagonal":
        return np.stack([4 / 3 * (h * h + h * k + k * k), l * l], axis=1)
    return (h * h + k * k + l * l)[:, None]


#: Largest Miller index tabulated, per dimension of the lattice (1D, 2D, 3D).
TABLE_INDEX = {1: 40, 2: 16, 3: 12}


@lru_cache(maxsize=None)
def _table(lat):
    """All allowed reflections up to TABLE_INDEX, in label-preference order, with X rows."""
    hmax = TABLE_INDEX[lat.dim]
    if lat.dim == 1:
        hkl = np.stack([np.arange(1, hmax + 1), np.zeros(hmax, int), np.zeros(hmax, int)], 1)
    else:
        r = np.arange(-hmax, hmax + 1)
        rl = r if lat.dim == 3 else np.array([0])
        hkl = np.stack(np.meshgrid(r, r, rl, indexing="ij"), -1).reshape(-1, 3)
        hkl = hkl[np.any(hkl != 0, axis=1)]
        hkl = hkl[~absent(lat, hkl)]
    # Label preference: fewest negative indices, then the largest indices first (h >= k >= l).
    neg = (hkl < 0).sum(1)
    order = np.lexsort((-hkl[:, 2], -hkl[:, 1], -hkl[:, 0], neg))
    hkl = hkl[order]
    return hkl, _design(lat.metric, hkl)


@lru_cache(maxsize=None)
def lines(lat, hmax):
    """The allowed powder lines of ``lat`` with Miller indices up to ``hmax`` in size.

    Parameters
    ----------
    lat : Lattice
    hmax : int
        Largest |h|, |k|, |l| enumerated (at most TABLE_INDEX[lat.dim]).

    Returns
    -------
    hkl : (m, 3) int array
        One allowed reflection labelling each line.
    X : (m, n_params) float array
        The line's metric row: 1/d^2 = X @ p, p = 1/a^2 (, 1/c^2).

    Lines come sorted by X (lexicographically); the zero reflection is excluded.
    """
    hkl, X = _table(lat)
    sel = np.abs(hkl).max(axis=1) <= hmax
    hkl, X = hkl[sel], X[sel]
    _, first = np.unique(np.round(X, 9), axis=0, return_index=True)
    hkl, X = hkl[first], X[first]
    srt = np.lexsort(X.T[::-1])
    hkl, X = hkl[srt], X[srt]
    hkl.setflags(write=False)
    X.setflags(write=False)
    return hkl, X


def q_of(X, p):
    """Scattering vector q = 2 pi sqrt(X @ p) (1/length of p's unit)."""
    return 2 * np.pi * np.sqrt(np.asarray(X) @ np.asarray(p))
