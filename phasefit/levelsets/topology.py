"""The topology diagram of the three-term surfaces t1 + α t2 = β (paper §3, figure 8).

Morse theory
------------
g = t1(X, Y) + α cos λZ has its critical points where both parts are critical: the critical
points of t1 in the plane (maxima, saddles, minima at the cell's symmetry points) times
Z = 0 and Z = c/2. Their values are t1* ± α; their Morse index is the index of t1* plus one
where cos λZ is at its maximum times α > 0. The surface g = β changes topology only when β
crosses one of these values, so the region boundaries in the (α, β) plane are the lines
β = t1* ± α, and the sublevel side {g < β} is built (up to homotopy) by attaching one handle
per critical point below β. Hence

    χ(surface per cell) = 2 Σ_{critical values < β} (−1)^index × multiplicity,

and the region — the set of critical points below β — fixes the topology type. No surface
exists for β below the minimum or above the maximum of g ("none"). The surface at −α is the
one at α shifted by c/2 along Z, so the labels depend on |α|; the diagram is drawn for α ≥ 0.

Labels
------
The plus side is {t1 + α t2 > β}; "1" marks types where the plus side is the confined one
(it sits on the lattice points: the 6-fold resp. 4-fold axes through the origin), "2" those
where the minus side is (on the 3-fold axes resp. the 4-fold axes through (½, ½)).

P6/mmm (figure 8; M1 is the triangular mesh, B the H'-T type):

* G1, G2 — spheres (pockets) of the plus side at the lattice points / of the minus side at
  the two 3-fold points per cell; T1, T2 — tubes (channels along c) of the plus / minus side;
* M1 — the triangular (6-connected) mesh: the plus side a perforated layer at Z = 0 whose
  struts join the lattice points; M2 — the hexagonal (3-connected, honeycomb) mesh: the minus
  side a layer at Z = c/2 whose struts join the 3-fold points;
* B — genus 4 per cell, both sides labyrinths: the H'-T type; L — layers (both sides 2D).

P4/mmm (own labels, same scheme): G1, G2, T1, T2 as above (the minus side on the 4-fold axes
through (½, ½)); M1, M2 — square (4-connected) meshes of the plus side at Z = 0 / the minus
side at Z = c/2; P — genus 3 per cell, both sides labyrinths: the tetragonally stretched
Schwarz P type; L — layers. The three-term P4/mmm diagram has no genus-4 region (no region has
χ = −6): the S'-S'' topology needs more terms (:data:`SS_FOUR_TERM`).
"""

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from .fourier import get_group

__all__ = ["CriticalPoint", "critical_points", "Classification", "classify", "REGIONS",
           "region_labels", "label_grid", "representative_points", "boundary_lines", "plot_diagram",
           "edge_pattern", "EXACT_EDGE_PATTERN", "SS_EXTRA_STAR",
           "ss_four_term_series", "topology_label"]

_SQ3 = np.sqrt(3.0)


@dataclass(frozen=True)
class CriticalPoint:
    """A critical point of g = t1 + α cos λZ in one primitive cell.

    Attributes
    ----------
    name : str
        Site and height, e.g. ``"3h"`` (3-fold point at Z = c/2) or ``"6-0"``.
    site : tuple of float
        (X, Y) in units of a, one representative.
    height : int
        0 for Z = 0 (t2 = +1), 1 for Z = c/2 (t2 = −1).
    t1 : float
        Value of t1 there.
    index2d : int
        Morse index of t1 in the plane (0 minimum, 1 saddle, 2 maximum).
    multiplicity : int
        Number of such points per cell.
    """

    name: str
    site: tuple
    height: int
    t1: float
    index2d: int
    multiplicity: int

    def value(self, alpha):
        """g at this point for a given α."""
        return self.t1 + alpha * (1.0 if self.height == 0 else -1.0)

    def index(self, alpha):
        """Morse index for α ≠ 0 (the Z direction adds 1 where α cos λZ is at a maximum)."""
        z_max = (self.height == 0) == (alpha > 0)
        return self.index2d + (1 if z_max else 0)


_PLANAR = {
    # name, representative site, t1 value, planar index, multiplicity
    "p6mmm": [("6", (0.0, 0.0), 3.0, 2, 1), ("2", (0.0, 0.5), -1.0, 1, 3),
              ("3", (1 / (2 * _SQ3), 0.5), -1.5, 0, 2)],
    "p4mmm": [("4a", (0.0, 0.0), 2.0, 2, 1), ("2", (0.5, 0.0), 0.0, 1, 2),
              ("4b", (0.5, 0.5), -2.0, 0, 1)],
}


def critical_points(group):
    """The 12 resp. 12 critical points (6 kinds × 2 heights) of g = t1 + α t2 per cell."""
    g = get_group(group)
    return [CriticalPoint(f"{n}{'h' if h else '0'}", site, h, t1, idx, mult)
            for n, site, t1, idx, mult in _PLANAR[g.key] for h in (0, 1)]


# The label of each region, keyed by the set of critical points below β (α > 0); the side
# dimensions (plus, minus) follow from the handles attached (see the module docstring) and are
# verified by the voxel classification of :mod:`.surface` in the tests.
REGIONS = {
    "p6mmm": {
        frozenset({"3h"}): ("G2", 3, 0),
        frozenset({"3h", "30"}): ("T2", 3, 1),
        frozenset({"3h", "2h"}): ("M2", 3, 2),
        frozenset({"3h", "30", "2h"}): ("B", 3, 3),
        frozenset({"3h", "30", "2h", "20"}): ("T1", 1, 3),
        frozenset({"3h", "2h", "6h"}): ("L", 2, 2),
        frozenset({"3h", "30", "2h", "6h"}): ("M1", 2, 3),
        frozenset({"3h", "30", "2h", "20", "6h"}): ("G1", 0, 3),
    },
    "p4mmm": {
        frozenset({"4bh"}): ("G2", 3, 0),
        frozenset({"4bh", "4b0"}): ("T2", 3, 1),
        frozenset({"4bh", "2h"}): ("M2", 3, 2),
        frozenset({"4bh", "4b0", "2h"}): ("P", 3, 3),
        frozenset({"4bh", "4b0", "2h", "20"}): ("T1", 1, 3),
        frozenset({"4bh", "2h", "4ah"}): ("L", 2, 2),
        frozenset({"4bh", "4b0", "2h", "4ah"}): ("M1", 2, 3),
        frozenset({"4bh", "4b0", "2h", "20", "4ah"}): ("G1", 0, 3),
    },
}


def region_labels(group):
    """The region labels of a group's diagram, in the order of increasing β at small α."""
    return [v[0] for v in REGIONS[get_group(group).key].values()]


@dataclass(frozen=True)
class Classification:
    """Topology type of t1 + α t2 = β (from the critical values; no sampling).

    Attributes
    ----------
    group : str
        ``"p6mmm"`` or ``"p4mmm"``.
    alpha, beta : float
        The point in the diagram.
    label : str
        Region label, ``"none"`` where no surface exists, ``"critical"`` on a boundary line
        (a singular surface).
    chi_per_cell : int or None
        Euler characteristic of the surface in one primitive cell (None on a boundary).
    side_plus_dim, side_minus_dim : int or None
        Connectivity dimension of {f > 0} and {f < 0}: 0 pockets, 1 channels, 2 layers,
        3 labyrinth (None for an empty side or on a boundary).
    """

    group: str
    alpha: float
    beta: float
    label: str
    chi_per_cell: object
    side_plus_dim: object
    side_minus_dim: object

    def as_dict(self):
        """The JSON form (the keys of the ``topology --json`` command)."""
        return {"group": self.group, "alpha": self.alpha, "beta": self.beta,
                "label": self.label, "chi_per_cell": self.chi_per_cell,
                "side_plus_dim": self.side_plus_dim, "side_minus_dim": self.side_minus_dim}


def classify(group, alpha, beta, tol=1e-12):
    """Topology type of the three-term surface t1 + α t2 = β.

    Parameters
    ----------
    group : str or SpaceGroup
        Space group.
    alpha, beta : float
        Coefficients (α = a2/a1, β = −a0/a1 in eq. 3.2).
    tol : float
        Points within ``tol`` of a critical value are reported as ``"critical"``.
    """
    g = get_group(group)
    alpha, beta = float(alpha), float(beta)
    if not (np.isfinite(alpha) and np.isfinite(beta)):
        raise PhasefitError(f"alpha and beta must be finite numbers, got {alpha!r}, {beta!r}")
    a = abs(alpha)                     # −α is the same surface shifted by c/2
    pts = critical_points(g)
    values = np.array([p.value(a) for p in pts])
    if beta < values.min() - tol:
        return Classification(g.key, alpha, beta, "none", None, None, 3)
    if beta > values.max() + tol:
        return Classification(g.key, alpha, beta, "none", None, 3, None)
    if np.any(np.abs(values - beta) <= tol):
        return Classification(g.key, alpha, beta, "critical", None, None, None)
    below = [p for p, v in zip(pts, values) if v < beta]
    if a == 0.0:
        # Prisms: χ = 0; the planar critical points decide (both heights together).
        key = frozenset(p.name for p in below)
        chi = 0
    else:
        key = frozenset(p.name for p in below)
        chi = 2 * sum((-1) ** p.index(a) * p.multiplicity for p in below)
    if a == 0.0:
        label, plus_dim, minus_dim = _prism_type(g.key, below)
    else:
        label, plus_dim, minus_dim = REGIONS[g.key][key]
    return Classification(g.key, alpha, beta, label, chi, plus_dim, minus_dim)


def _prism_type(key, below):
    """α = 0: f does not depend on Z; tubes of the minus side, or of the plus side."""
    names = {p.name[:-1] for p in below}
    lowest = "3" if key == "p6mmm" else "4b"
    if names == {lowest}:
        return "T2", 3, 1
    return "T1", 1, 3


def boundary_lines(group):
    """The region boundaries β = t1* + s α as (t1*, s) pairs (s = +1 for Z = 0, −1 for c/2)."""
    return sorted({(p.t1, 1 if p.height == 0 else -1) for p in critical_points(group)})


def label_grid(group, alpha, beta):
    """Region labels on a grid of (α, β) points, vectorised (same rules as :func:`classify`).

    Parameters
    ----------
    alpha, beta : array_like
        Broadcastable arrays of α and β.

    Returns
    -------
    ndarray of str
        Labels (``"none"`` outside the surfaces' range, ``"critical"`` exactly on a line).
    """
    g = get_group(group)
    a, b = np.broadcast_arrays(np.abs(np.asarray(alpha, float)), np.asarray(beta, float))
    pts = critical_points(g)
    values = np.stack([p.value(a) for p in pts], axis=-1)               # (..., 12)
    below = values < b[..., None]
    masks = below @ (1 << np.arange(len(pts)))
    out = np.full(a.shape, "critical", dtype=object)
    names = [p.name for p in pts]
    for m in np.unique(masks):
        key = frozenset(n for i, n in enumerate(names) if m >> i & 1)
        if not key or len(key) == len(pts):
            lab = "none"
        else:
            lab = REGIONS[g.key].get(key, (None,))[0]
            if lab is None:
                continue
        out[masks == m] = lab
    out[np.any(values == b[..., None], axis=-1)] = "critical"
    zero = a == 0
    if np.any(zero):
        out[zero] = [classify(g, 0.0, bb).label for bb in b[zero]]
    return out


def representative_points(group, alpha_max=4.0, n=161):
    """One (α, β) point well inside each region (largest distance to every boundary line).

    Returns
    -------
    dict
        label -> (alpha, beta), for every region of :data:`REGIONS`.
    """
    g = get_group(group)
    lines = boundary_lines(g)
    alpha = np.linspace(0.02, alpha_max, n)
    lo = min(t for t, _ in lines) - alpha_max
    hi = max(t for t, _ in lines) + alpha_max
    beta = np.linspace(lo, hi, 2 * n)
    A, Bt = np.meshgrid(alpha, beta, indexing="ij")
    dist = np.min([np.abs(Bt - (t + s * A)) for t, s in lines], axis=0) / np.sqrt(2)
    dist = np.minimum(np.minimum(dist, alpha_max - A), A)   # stay off the diagram's edges
    labels = label_grid(g, A, Bt)
    best = {}
    for lab in region_labels(g):
        d = np.where(labels == lab, dist, -1.0)
        i = np.unravel_index(np.argmax(d), d.shape)
        best[lab] = (float(A[i]), float(Bt[i]))
    return best


_COLOURS = {"B": "#d95f02", "P": "#d95f02", "T1": "#7570b3", "T2": "#a6a1e0", "G1": "#1b9e77",
            "G2": "#8ed6bd", "M1": "#e7298a", "M2": "#f4a5cc", "L": "#e6ab02"}


def plot_diagram(group, alpha_max=4.0, fig=None, resolution=400):
    """Draw the (α, β) topology diagram (figure 8 for P6/mmm; the P4/mmm analogue).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    g = get_group(group)
    labels = region_labels(g)
    if fig is None:
        fig = plt.figure(figsize=(6.4, 5.2))
    ax = fig.add_subplot(111)
    lines = boundary_lines(g)
    lo = min(t for t, _ in lines) - alpha_max - 0.5
    hi = max(t for t, _ in lines) + alpha_max + 0.5
    alpha = np.linspace(0, alpha_max, resolution)
    beta = np.linspace(lo, hi, resolution)
    index = {lab: i + 1 for i, lab in enumerate(labels)}
    grid = label_grid(g, alpha[None, :], beta[:, None])
    img = np.vectorize(lambda lab: index.get(lab, 0))(grid)
    cmap = ListedColormap(["#cccccc"] + [_COLOURS[lab] for lab in labels])
    ax.imshow(img, origin="lower", extent=(0, alpha_max, lo, hi), aspect="auto", cmap=cmap,
              vmin=-0.5, vmax=len(labels) + 0.5, interpolation="nearest")
    for t, s in lines:
        ax.plot(alpha, t + s * alpha, color="k", lw=0.7)
    for lab, (a, b) in representative_points(g, alpha_max).items():
        ax.text(a, b, lab, ha="center", va="center", fontsize=11, weight="bold")
    ax.text(alpha_max * 0.15, hi - 0.6, "none", ha="center", va="center")
    ax.text(alpha_max * 0.15, lo + 0.6, "none", ha="center", va="center")
    ax.set_xlim(0, alpha_max)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("α = a2/a1")
    ax.set_ylabel("β = −a0/a1")
    ax.set_title(f"{g.symbol}: level surfaces t1 + α t2 = β (plus side > β)")
    return fig


def edge_pattern(f, group, c_over_a, n=401):
    """How f = 0 meets the edges of the basic prism O P Q (the paper's §3 criterion).

    The prism is that of :mod:`phasefit.families` (O on the axis the minimal surface crosses
    at A; P on the axis of the first-listed labyrinth; Q on that of the second-listed one),
    moved to this module's origin (Q on the lattice point).

    Returns
    -------
    dict
        edge name (``"OO'"``, ``"PP'"``, ``"QQ'"``, ``"OP"``, ``"PQ"``, ``"OQ"``, ``"O'P'"``,
        ``"P'Q'"``, ``"Q'O'"``) -> ``"+"`` or ``"-"`` when f keeps one sign on it, else the
        number of sign changes as a string (e.g. ``"1"``).
    """
    g = get_group(group)
    if g.key == "p6mmm":
        O, P, Q = np.array([0.0, -0.5]), np.array([-1 / (2 * _SQ3), -0.5]), np.zeros(2)
    else:
        O, P, Q = np.array([0.5, 0.5]), np.array([0.0, 0.5]), np.zeros(2)
    h = 0.5 * c_over_a
    corner = {"O": (O, 0), "P": (P, 0), "Q": (Q, 0), "O'": (O, h), "P'": (P, h), "Q'": (Q, h)}
    edges = ["OO'", "PP'", "QQ'", "OP", "PQ", "OQ", "O'P'", "P'Q'", "Q'O'"]
    t = np.linspace(0, 1, n)[:, None]
    out = {}
    for e in edges:
        names = [e[:2], e[2:]] if e[1] == "'" else ([e[0], e[1:]] if len(e) > 2 else [e[0], e[1]])
        (p0, z0), (p1, z1) = corner[names[0]], corner[names[1]]
        a = np.array([*p0, z0])
        b = np.array([*p1, z1])
        v = f(a + t * (b - a))
        changes = int(np.sum(np.sign(v[1:]) != np.sign(v[:-1])))
        out[e] = ("+" if v[0] > 0 else "-") if changes == 0 else str(changes)
    return out


# The prism-edge pattern of both exact families (phasefit.families): the surface meets OO',
# OP, PQ, P'Q', Q'O' once each; PP', O'P' lie in the first-listed labyrinth (S' / H', here the
# minus side), QQ', OQ in the second-listed one (S'' / T, the plus side).
EXACT_EDGE_PATTERN = {"OO'": "1", "PP'": "-", "QQ'": "+", "OP": "1", "PQ": "1", "OQ": "+",
                      "O'P'": "-", "P'Q'": "1", "Q'O'": "1"}


# The one extra P4/mmm star that gives the S'-S'' topology (found by scanning each of the next
# five stars, benchmarks/levelsets.py): the (1, 1, 0) star cos(X + Y) + cos(X − Y).
SS_EXTRA_STAR = (1, 1, 0)


def ss_four_term_series(c_over_a=0.7, alpha=1.0, gamma=1.0, beta=-0.5):
    """A four-term P4/mmm level function with the S'-S'' topology.

    f = t1 + α t2 + γ t3 − β with t3 = cos 2π(X + Y) + cos 2π(X − Y) (the (1, 1, 0) star):
    genus 4 per cell, both sides labyrinths, and the exact surface's prism-edge pattern
    (:data:`EXACT_EDGE_PATTERN`, the plus side S''), for the default coefficients.
    """
    from .fourier import FourierSeries, cosine_basis

    terms = cosine_basis("p4mmm", c_over_a, kmax=2 * np.pi * max(1.5, 1.01 / c_over_a))
    pick = {t.hkl: t for t in terms}
    t1, t3 = pick[(1, 0, 0)], pick[SS_EXTRA_STAR]
    t2 = next(t for t in terms if np.allclose(t.k[:, :2], 0))
    return FourierSeries("p4mmm", c_over_a, [t1, t2, t3], [1.0, alpha, gamma], -beta)


def topology_label(group, chi_per_cell, plus_dim, minus_dim):
    """The diagram's label for a surface of any series with this topology, or ``"other"``.

    The label is the region of :data:`REGIONS` with the same Euler characteristic per cell
    and side dimensions; the genus-4 bicontinuous type (χ = −6, both sides labyrinths) is
    ``"B"`` in both groups (H'-T resp. S'-S'' type; the P4/mmm three-term diagram lacks it).
    """
    return _label_table(get_group(group).key).get((chi_per_cell, plus_dim, minus_dim), "other")


@functools.lru_cache(maxsize=None)
def _label_table(key):
    table = {(-6, 3, 3): "B"}
    for alpha, beta in representative_points(key).values():
        c = classify(key, alpha, beta)
        table[(c.chi_per_cell, c.side_plus_dim, c.side_minus_dim)] = c.label
    return table
