"""Shipped tables of the CMC companions: φ and σ over (ω0, H·a), with their folds in H.

For each family the table holds, at the cell of the minimal member ω0 (fixed c/a = c/a(ω0)),
the CMC companions on the branch through that member, from H = 0 out to the end of each side
in H:

* ``"fold"``: the first fold in H (beyond it the branch turns back and φ, σ are no functions
  of H); the table stores the fold's H·a, φ and σ;
* ``"end"``: where the exact-mesh continuation on fixed normal lines ended before a fold (a
  triangle turned over or Newton failed: the mesh cannot follow the surface further, e.g.
  where a neck thins towards a pinch), times :data:`.table_build.EDGE_MARGIN`;
* ``"limit"``: the build's limit |H·a| ≤ :data:`.table_build.H_CAP` (0.1), where neither
  comes first.

Coordinates. On each side (``lo``: H < 0, ``hi``: H > 0) with edge E(ω0) the table uses
ξ ∈ [0, 1] with H·a = E·(2ξ − ξ²): near H = 0, ξ ≈ H/(2E); at a fold, 1 − ξ = √(1 − H/E),
and φ, σ are smooth in ξ where they go like √(E − H) in H. The interpolated quantities are
the changes from the minimal member, Δφ = φ − φ0(ω0) and σ/σ0(ω0) − 1 (φ0, σ0 from the
minimal tables, :func:`phasefit.minimal.load_table`), by a bicubic interpolating spline
(:class:`scipy.interpolate.RectBivariateSpline`) in (logit ω0, ξ), and the edges E(ω0) by a
monotone cubic (PCHIP) in logit ω0, which never reaches beyond its neighbouring nodes' edges.
At ξ = 0 the changes are 0, so at H = 0 the table returns the minimal member's φ and σ to
rounding. Evaluation is vectorised and does no solve: about a microsecond per point.

Accuracy: measured per gap of the ω0 grid against fresh branches at a held-out ω0
(:meth:`CMCTable.accuracy`, the file's header): within |Δφ| 2e-5 and |Δσ|/σ 1e-5 away from the
c/a maximum, up to 10-400 times worse next to it (docs/cmc.md).

The files are ``phasefit/cmc/data/<family>_cmc.csv``: a ``#``-prefixed JSON provenance line
(grid, meshes, measured accuracy, build time, version, date) and one row per (ω0, side, ξ)
node. ``phasefit tables build --cmc`` rebuilds them (:mod:`.table_build`).
"""

import datetime
import json
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from ..atomic import write_file_atomically
from ..errors import DataFormatError, OutOfRangeError
from ..families import get_family

__all__ = ["CMCTable", "EDGE_KIND_WORDS", "cmc_table", "read_cmc_table", "write_cmc_table",
           "cmc_table_filename",
           "CMC_TABLE_COLUMNS", "SIDES"]

#: Columns of a CMC table file, in order. ``side`` is −1 (H < 0) or +1 (H > 0); ``edge_kind``
#: one of ``fold``, ``end``, ``limit``; ``phi_fine``, ``sigma_fine`` are the finer mesh's own
#: values and ``phi_error``, ``sigma_error`` their Richardson error estimates |x(h) − x(2h)|/3.
CMC_TABLE_COLUMNS = ("omega0", "c_over_a", "side", "xi", "h_times_a", "phi", "sigma",
                     "phi_fine", "sigma_fine", "phi_error", "sigma_error", "edge_kind")

#: The two sides in H: name and sign.
SIDES = (("lo", -1), ("hi", 1))


def _logit(omega0):
    omega0 = np.asarray(omega0, dtype=float)
    return np.log(omega0) - np.log1p(-omega0)


def cmc_table_filename(family):
    """File name of a family's CMC table (``ss_cmc.csv``, ``ht_cmc.csv``)."""
    return f"{get_family(family).key}_cmc.csv"


@dataclass(frozen=True, eq=False)
class CMCTable:
    """The CMC companions of one family on a grid of (ω0, ξ), with interpolation.

    Attributes
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : (N,) ndarray
        The ω0 nodes, increasing.
    c_over_a : (N,) ndarray
        c/a of each node's cell.
    xi : (M,) ndarray
        The normalised-curvature nodes in [0, 1] (the same on both sides).
    edges : dict
        Per side (``"lo"``, ``"hi"``): (N,) ndarray of the edge H·a at each node.
    edge_kinds : dict
        Per side: tuple of N strings (``"fold"``, ``"end"``, ``"limit"``).
    values : dict
        Per side: dict of (N, M) ndarrays ``h_times_a``, ``phi``, ``sigma``, ``phi_fine``,
        ``sigma_fine``, ``phi_error``, ``sigma_error``.
    provenance : dict
        The file's JSON header: grid, meshes, measured accuracy (``phi_accuracy``,
        ``sigma_rel_accuracy``), build time, version, date.
    """

    family: str
    omega0: np.ndarray
    c_over_a: np.ndarray
    xi: np.ndarray
    edges: dict
    edge_kinds: dict
    values: dict
    provenance: dict = field(default_factory=dict)

    @property
    def omega0_min(self):
        """Smallest tabled ω0."""
        return float(self.omega0[0])

    @property
    def omega0_max(self):
        """Largest tabled ω0."""
        return float(self.omega0[-1])

    @property
    def phi_accuracy(self):
        """Measured worst |Δφ| of the interpolation at held-out points (dimensionless), or
        None if the table was built without the held-out check."""
        return self.provenance.get("phi_accuracy")

    @property
    def sigma_rel_accuracy(self):
        """Measured worst relative σ error at held-out points, or None."""
        return self.provenance.get("sigma_rel_accuracy")

    def accuracy(self, omega0):
        """Measured accuracy of the table at ω0: (|Δφ|, |Δσ|/σ, edge error in H·a) of the
        held-out ω0 in the same gap of the ω0 grid (the table against fresh branches there),
        or the table's worst where that gap has none (a held-out solve that failed).

        Parameters
        ----------
        omega0 : float
            Inside the table's ω0 range.

        Returns
        -------
        (float, float, float)
        """
        w = float(omega0)
        self._check_omega0(np.asarray(w))
        k = int(np.clip(np.searchsorted(self.omega0, w) - 1, 0, len(self.omega0) - 2))
        for row in self.provenance.get("heldout", ()):
            if self.omega0[k] < row[0] < self.omega0[k + 1]:
                return float(row[1]), float(row[2]), float(row[3])
        return (self.phi_accuracy, self.sigma_rel_accuracy,
                self.provenance.get("edge_accuracy"))

    # -- interpolants (built on first use) ------------------------------------------------

    @property
    def _splines(self):
        cache = self.__dict__.get("_cache")
        if cache is None:
            cache = _build_splines(self)
            object.__setattr__(self, "_cache", cache)
        return cache

    def _check_omega0(self, omega0):
        bad = ~((omega0 >= self.omega0_min) & (omega0 <= self.omega0_max))
        if np.any(bad):
            w = omega0[bad].flat[0]
            raise OutOfRangeError(
                f"omega0 = {w:g} is outside the {self.family} CMC table, which covers omega0 "
                f"in [{self.omega0_min:g}, {self.omega0_max:g}]")

    def fold_h_times_a(self, omega0):
        """The tabled region's ends in H·a at ω0: (lo, hi) with lo < 0 < hi.

        Where a side's nodes are of kind ``"fold"`` this is the first fold in H (the fold
        line); elsewhere the end of the tabled region (see :meth:`edge_kind`).

        Parameters
        ----------
        omega0 : float or ndarray
            ω0 of the minimal member whose cell is kept.

        Returns
        -------
        (ndarray, ndarray) or (float, float)
            H·a of the lower and the upper end (dimensionless).

        Raises
        ------
        OutOfRangeError
            If ω0 lies outside the tabled range (the message says where it ends).
        """
        w = np.asarray(omega0, dtype=float)
        self._check_omega0(w)
        x = _logit(w)
        lo, hi = (self._splines["edge"][s](x) for s, _ in SIDES)
        if w.ndim == 0:
            return float(lo), float(hi)
        return lo, hi

    def edge_kind(self, omega0):
        """How each side ends at ω0: (kind of lo, kind of hi), each the kind both
        neighbouring nodes share (``"fold"``, ``"end"`` or ``"limit"``, or that of the node
        itself at a node), else ``"between"``: an edge interpolated between nodes that end
        differently, which is neither a fold nor the build's limit."""
        w = float(omega0)
        self._check_omega0(np.asarray(w))
        k = int(np.clip(np.searchsorted(self.omega0, w) - 1, 0, len(self.omega0) - 2))
        out = []
        for s, _ in SIDES:
            pair = {self.edge_kinds[s][k], self.edge_kinds[s][k + 1]}
            if w == self.omega0[k]:
                pair = {self.edge_kinds[s][k]}
            elif w == self.omega0[k + 1]:
                pair = {self.edge_kinds[s][k + 1]}
            out.append(pair.pop() if len(pair) == 1 else "between")
        return tuple(out)

    def _coordinates(self, omega0, h_times_a):
        w, h = np.broadcast_arrays(np.asarray(omega0, dtype=float),
                                   np.asarray(h_times_a, dtype=float))
        if not np.all(np.isfinite(h)):
            raise OutOfRangeError("h_times_a must be finite")
        self._check_omega0(w)
        x = _logit(w)
        lo, hi = (self._splines["edge"][s](x) for s, _ in SIDES)
        bad = (h < lo) | (h > hi)
        if np.any(bad):
            i = np.flatnonzero(bad.ravel())[0]
            kinds = self.edge_kind(w.ravel()[i])
            raise OutOfRangeError(
                f"H·a = {h.ravel()[i]:g} is outside the {self.family} CMC table at omega0 = "
                f"{w.ravel()[i]:g}: it covers H·a in [{lo.ravel()[i]:.6g}, {hi.ravel()[i]:.6g}] "
                f"(lower end: {_KIND_WORDS[kinds[0]]}; upper end: {_KIND_WORDS[kinds[1]]})")
        edge = np.where(h < 0, lo, hi)
        ratio = np.clip(np.divide(h, edge, out=np.zeros_like(h), where=edge != 0), 0.0, 1.0)
        xi = 1.0 - np.sqrt(1.0 - ratio)
        return x, h, xi

    def _evaluate(self, name, omega0, h_times_a):
        x, h, xi = self._coordinates(omega0, h_times_a)
        out = np.empty(h.shape)
        for s, sign in SIDES:
            on = (h < 0) if sign < 0 else (h >= 0)
            if np.any(on):
                out[on] = self._splines[name][s].ev(x[on], xi[on])
        return x, out

    def phi(self, omega0, h_times_a):
        """φ of the second-listed labyrinth (dimensionless) of the companion at (ω0, H·a).

        Parameters
        ----------
        omega0 : float or ndarray
            ω0 of the minimal member whose cell (c/a) is kept.
        h_times_a : float or ndarray
            Mean curvature times a (dimensionless; > 0 towards the second labyrinth);
            broadcast against ``omega0``.

        Returns
        -------
        float or ndarray

        Raises
        ------
        OutOfRangeError
            Outside the tabled region (the message gives the region's ends at that ω0).
        """
        from ..minimal import load_table

        x, delta = self._evaluate("phi", omega0, h_times_a)
        phi0 = load_table(self.family).spline("phi").unchecked(_expit(x))
        out = phi0 + delta
        return float(out) if out.ndim == 0 else out

    def sigma(self, omega0, h_times_a):
        """σ = S/V^(2/3) (dimensionless) of the companion at (ω0, H·a); as :meth:`phi`."""
        from ..minimal import load_table

        x, ratio = self._evaluate("sigma", omega0, h_times_a)
        sigma0 = load_table(self.family).spline("sigma").unchecked(_expit(x))
        out = sigma0 * (1.0 + ratio)
        return float(out) if out.ndim == 0 else out

    def c_over_a_at(self, omega0):
        """c/a of the cell at ω0 (from the minimal table)."""
        from ..minimal import load_table

        w = np.asarray(omega0, dtype=float)
        self._check_omega0(w)
        out = load_table(self.family).spline("c_over_a")(w)
        return float(out) if np.ndim(out) == 0 else out


#: How a side of the tabled region ends, in words (:meth:`CMCTable.edge_kind`).
EDGE_KIND_WORDS = {"fold": "the first fold in H", "end": "where the exact-mesh continuation ended",
                   "limit": "the build's limit |H·a| <= 0.1",
                   "between": "interpolated between neighbouring omega0 whose ends differ"}
_KIND_WORDS = EDGE_KIND_WORDS


def _expit(x):
    return 1.0 / (1.0 + np.exp(-np.asarray(x, dtype=float)))


def _build_splines(table):
    from scipy.interpolate import PchipInterpolator, RectBivariateSpline

    from ..minimal import load_table

    x = _logit(table.omega0)
    minimal = load_table(table.family)
    phi0 = minimal.spline("phi")(table.omega0)
    sigma0 = minimal.spline("sigma")(table.omega0)
    kx = min(3, len(x) - 1)
    ky = min(3, len(table.xi) - 1)
    out = {"edge": {}, "phi": {}, "sigma": {}}
    for s, _ in SIDES:
        v = table.values[s]
        # monotone cubic (PCHIP): never beyond its neighbouring nodes' edges, so an edge
        # that drops between two nodes cannot overshoot (a cubic spline took one past H = 0)
        out["edge"][s] = PchipInterpolator(x, table.edges[s])
        dphi = v["phi"] - phi0[:, None]
        rsig = v["sigma"] / sigma0[:, None] - 1.0
        out["phi"][s] = RectBivariateSpline(x, table.xi, dphi, kx=kx, ky=ky, s=0)
        out["sigma"][s] = RectBivariateSpline(x, table.xi, rsig, kx=kx, ky=ky, s=0)
    return out


def write_cmc_table(table, path, overwrite=False):
    """Write a :class:`CMCTable` as CSV with its JSON provenance line, whole or not at all
    (:func:`phasefit.atomic.write_file_atomically`: never through a link; an existing file
    only with ``overwrite``)."""
    lines = ["# " + json.dumps(table.provenance, sort_keys=True), ",".join(CMC_TABLE_COLUMNS)]
    for s, sign in SIDES:
        v = table.values[s]
        for i, w in enumerate(table.omega0):
            for j, xi in enumerate(table.xi):
                nums = [w, table.c_over_a[i], sign, xi, v["h_times_a"][i, j], v["phi"][i, j],
                        v["sigma"][i, j], v["phi_fine"][i, j], v["sigma_fine"][i, j],
                        v["phi_error"][i, j], v["sigma_error"][i, j]]
                lines.append(",".join(repr(float(n)) for n in nums) + ","
                             + table.edge_kinds[s][i])
    write_file_atomically(path, "\n".join(lines) + "\n", overwrite, "CMC table")


def _parse(text, source):
    lines = text.splitlines()
    if len(lines) < 3 or not lines[0].startswith("#"):
        raise DataFormatError(f"{source}: expected a '# {{json}}' provenance line, a header "
                              f"and rows")
    try:
        provenance = json.loads(lines[0][1:])
    except ValueError as exc:
        raise DataFormatError(f"{source}: provenance line is not JSON ({exc})") from None
    if tuple(lines[1].split(",")) != CMC_TABLE_COLUMNS:
        raise DataFormatError(f"{source}: header must be {','.join(CMC_TABLE_COLUMNS)}")
    rows = [line.split(",") for line in lines[2:] if line]
    try:
        nums = np.array([[float(v) for v in r[:-1]] for r in rows], dtype=float)
    except ValueError as exc:
        raise DataFormatError(f"{source}: non-numeric value ({exc})") from None
    kinds = [r[-1] for r in rows]
    if nums.ndim != 2 or nums.shape[1] != len(CMC_TABLE_COLUMNS) - 1 or not set(kinds) <= {
            "fold", "end", "limit"}:
        raise DataFormatError(f"{source}: rows must have {len(CMC_TABLE_COLUMNS)} columns and "
                              f"edge_kind fold, end or limit")
    col = {k: nums[:, i] for i, k in enumerate(CMC_TABLE_COLUMNS[:-1])}
    omega0 = np.unique(col["omega0"])
    xi = np.unique(col["xi"])
    n, m = len(omega0), len(xi)
    if nums.shape[0] != 2 * n * m or n < 2 or m < 2:
        raise DataFormatError(f"{source}: expected a full grid of 2 sides x {n} omega0 x {m} "
                              f"xi rows, got {nums.shape[0]}")
    values, edges, edge_kinds, c_over_a = {}, {}, {}, None
    for s, sign in SIDES:
        on = col["side"] == sign
        idx = np.lexsort((col["xi"][on], col["omega0"][on]))
        block = {k: col[k][on][idx].reshape(n, m) for k in
                 ("h_times_a", "phi", "sigma", "phi_fine", "sigma_fine", "phi_error",
                  "sigma_error")}
        values[s] = block
        edges[s] = block["h_times_a"][:, -1].copy()
        edge_kinds[s] = tuple(str(k) for k in np.array(kinds)[on][idx].reshape(n, m)[:, 0])
        c_over_a = col["c_over_a"][on][idx].reshape(n, m)[:, 0]
    family = get_family(provenance.get("family", "")).key
    return CMCTable(family=family, omega0=omega0, c_over_a=c_over_a, xi=xi, edges=edges,
                    edge_kinds=edge_kinds, values=values, provenance=provenance)


def read_cmc_table(path):
    """Read a table written by :func:`write_cmc_table`."""
    path = Path(path)
    return _parse(path.read_text(encoding="utf-8"), str(path))


@lru_cache(maxsize=None)
def cmc_table(family) -> CMCTable:
    """The shipped CMC table of a family (package data, via :mod:`importlib.resources`).

    Parameters
    ----------
    family : str
        ``"ss"`` / ``"ht"`` or any name :func:`phasefit.families.get_family` accepts.

    Returns
    -------
    CMCTable
        With ``phi(omega0, h_times_a)``, ``sigma(...)``, ``fold_h_times_a(omega0)``,
        vectorised over arrays.

    Raises
    ------
    PhasefitError
        If the family is unknown or the table is missing or malformed.
    """
    key = get_family(family).key
    res = resources.files("phasefit.cmc.data") / cmc_table_filename(key)
    if not res.is_file():
        raise DataFormatError(f"no CMC table for {key} in phasefit/cmc/data (build it with "
                              f"phasefit tables build --cmc)")
    return _parse(res.read_text(encoding="utf-8"), f"phasefit/cmc/data/{cmc_table_filename(key)}")


def _now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
