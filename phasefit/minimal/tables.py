"""Precomputed family tables, their provenance, and spline interpolants over them.

A table holds the exact quantities of :func:`phasefit.minimal.geometry.compute_member` on a grid that
is uniform in ``u = log(ω0 / (1 − ω0))``. In that variable the steep ends (c/a, σ and the
vertex ordinates behave like powers of ω0 and of 1 − ω0) become smooth, and quintic
B-splines through 601 nodes interpolate every column to ~1e-13 relative over [0.01, 0.99]
(worst ~1e-11 next to the table ends), far inside the 1e-8 target. ``phasefit tables check``
and ``tests/accuracy/test_tables.py`` measure it against the exact computation between
the nodes.

The shipped tables live in ``phasefit/minimal/data/<family>.csv``: a ``#``-prefixed JSON provenance
line (grid, quadrature rule and order, accuracy estimate, phasefit version, date) followed by
the columns ``omega0`` and :data:`phasefit.minimal.geometry.QUANTITIES`.
"""

import datetime
import json
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from ..atomic import replaced_file
from ..errors import DataFormatError, OutOfRangeError
from ..families import get_family
from .geometry import DEFAULT_ORDER, QUANTITIES, compute_member

__all__ = ["GeometryTable", "FamilySpline", "ColumnsSpline", "build_table", "load_table",
           "read_table", "check_tables", "write_table", "table_filename", "DEFAULT_NODES",
           "SPLINE_DEGREE"]

#: Grid size of the shipped tables.
DEFAULT_NODES = 601
#: Degree of the interpolating B-splines.
SPLINE_DEGREE = 5


def _logit(omega0):
    omega0 = np.asarray(omega0, dtype=float)
    return np.log(omega0) - np.log1p(-omega0)


def _expit(u):
    return 1.0 / (1.0 + np.exp(-np.asarray(u, dtype=float)))


class FamilySpline:
    """Interpolant of one table column as a function of ω0.

    Parameters
    ----------
    omega0 : (N,) ndarray
        Table nodes, increasing and uniform in logit(ω0).
    values : (N,) ndarray
        Column values at the nodes.
    name : str
        Column name (used in error messages).
    family : str
        Family key (used in error messages).

    Notes
    -----
    Evaluation outside ``[omega0[0], omega0[-1]]`` raises :class:`OutOfRangeError`; the spline
    never extrapolates.
    """

    def __init__(self, omega0, values, name, family):
        from scipy.interpolate import make_interp_spline  # on first use: start-up time

        self.name = name
        self.family = family
        self.omega0_min = float(omega0[0])
        self.omega0_max = float(omega0[-1])
        self._spline = make_interp_spline(_logit(omega0), values, k=SPLINE_DEGREE)

    def _check(self, omega0):
        omega0 = np.asarray(omega0, dtype=float)
        bad = ~((omega0 >= self.omega0_min) & (omega0 <= self.omega0_max))
        if np.any(bad):
            worst = omega0[bad].flat[0]
            raise OutOfRangeError(
                f"omega0 = {worst:g} is outside the {self.family} table range "
                f"[{self.omega0_min:g}, {self.omega0_max:g}] for {self.name!r}")
        return omega0

    def __call__(self, omega0, derivative=0):
        """Evaluate the column (``derivative=0``) or its first or second derivative in ω0.

        Parameters
        ----------
        omega0 : float or ndarray
            Points inside the table range.
        derivative : {0, 1, 2}
            Order of the derivative with respect to ω0.

        Returns
        -------
        ndarray
            Same shape as ``omega0``.
        """
        omega0 = self._check(omega0)
        u = _logit(omega0)
        if derivative == 0:
            return self._spline(u)
        du = 1.0 / (omega0 * (1.0 - omega0))                 # du/dω0
        if derivative == 1:
            return self._spline(u, 1) * du
        if derivative == 2:
            d2u = (2.0 * omega0 - 1.0) * du * du              # d²u/dω0²
            return self._spline(u, 2) * du * du + self._spline(u, 1) * d2u
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")

    def unchecked(self, omega0):
        """Evaluate without the range check (for callers that mask out-of-range points).

        Values outside the table range are NaN.
        """
        omega0 = np.asarray(omega0, dtype=float)
        inside = (omega0 >= self.omega0_min) & (omega0 <= self.omega0_max)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self._spline(_logit(np.where(inside, omega0, 0.5)))
        return np.where(inside, out, np.nan)


class ColumnsSpline:
    """Several columns of one table as one vector-valued spline, for many small calls.

    The same quintic B-spline interpolation in logit(ω0) as :class:`FamilySpline` (the same
    nodes and knots, so the same values to rounding), with every column evaluated in one call
    and no range check: the sampler evaluates c/a and φ at a few dozen points thousands of
    times per sample, where the per-call overhead is what costs.

    Parameters
    ----------
    table : GeometryTable
    names : tuple of str
        Column names.
    """

    def __init__(self, table, names):
        from scipy.interpolate import make_interp_spline

        self.names = tuple(names)
        self.omega0_min = float(table.omega0[0])
        self.omega0_max = float(table.omega0[-1])
        values = np.column_stack([table.columns[name] for name in self.names])
        self._spline = make_interp_spline(_logit(table.omega0), values, k=SPLINE_DEGREE)

    def __call__(self, omega0):
        """The columns at ``omega0``, shape ``(len(names),) + omega0.shape``; NaN outside the
        table range."""
        omega0 = np.asarray(omega0, dtype=float)
        inside = (omega0 >= self.omega0_min) & (omega0 <= self.omega0_max)
        w = np.where(inside, omega0, 0.5)
        out = np.where(inside[..., None], self._spline(np.log(w) - np.log1p(-w)), np.nan)
        # .T is a view (np.moveaxis costs more than the spline at these sizes)
        return out.T if out.ndim <= 2 else np.moveaxis(out, -1, 0)


@dataclass(frozen=True, eq=False)
class GeometryTable:
    """A family table: exact quantities on an ω0 grid, with provenance.

    Attributes
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    columns : dict of str -> (N,) ndarray
        ``omega0`` and every name in :data:`phasefit.minimal.geometry.QUANTITIES`.
    provenance : dict
        How the table was made (grid, rule, order, accuracy, version, date).
    """

    family: str
    columns: dict
    provenance: dict = field(default_factory=dict)

    @property
    def omega0(self):
        """The grid (dimensionless)."""
        return self.columns["omega0"]

    def spline(self, name) -> FamilySpline:
        """The :class:`FamilySpline` of one column (cached)."""
        if name not in QUANTITIES:
            raise KeyError(f"no column {name!r}; columns: {', '.join(QUANTITIES)}")
        return _spline_cache(self, name)

    def columns_spline(self, *names) -> ColumnsSpline:
        """A :class:`ColumnsSpline` of several columns (cached), e.g.
        ``columns_spline("c_over_a", "phi")``."""
        for name in names:
            if name not in QUANTITIES:
                raise KeyError(f"no column {name!r}; columns: {', '.join(QUANTITIES)}")
        return _columns_cache(self, names)

    def to_frame(self):
        """The table as a :class:`pandas.DataFrame` (columns ``omega0`` + quantities)."""
        import pandas as pd

        return pd.DataFrame({k: self.columns[k] for k in ("omega0",) + QUANTITIES})


@lru_cache(maxsize=64)
def _spline_cache(table, name):
    return FamilySpline(table.omega0, table.columns[name], name, table.family)


@lru_cache(maxsize=16)
def _columns_cache(table, names):
    return ColumnsSpline(table, names)


def build_table(family, nodes=DEFAULT_NODES, omega0_range=None, order=DEFAULT_ORDER,
                progress=None):
    """Compute a family table from scratch.

    Parameters
    ----------
    family : str or Family
        Family name.
    nodes : int
        Number of grid points (uniform in logit ω0).
    omega0_range : (float, float), optional
        Grid ends; default the family's accurate range.
    order : int
        Gauss-Legendre order of the exact computation.
    progress : callable, optional
        Called with each ω0 as it is done (e.g. a progress bar's ``update``).

    Returns
    -------
    GeometryTable
        The stored values are computed at order ``2 * order``. Its provenance records
        ``max_relative_error_estimate``: the largest relative difference between the orders
        ``order`` and ``2 * order`` over all rows and quantities, i.e. an estimate of the error
        at the lower order and so a conservative bound for the stored values.
    """
    from .._version import __version__

    fam = get_family(family)
    lo, hi = omega0_range or (fam.omega0_min, fam.omega0_max)
    grid = _expit(np.linspace(_logit(lo), _logit(hi), nodes))
    grid[0], grid[-1] = lo, hi                 # exact ends despite the logit round trip
    rows, worst = [], 0.0
    for w in grid:
        m = compute_member(fam, w, order=order)
        ref = compute_member(fam, w, order=2 * order)
        row = np.array([getattr(m, k) for k in QUANTITIES])
        ref_row = np.array([getattr(ref, k) for k in QUANTITIES])
        worst = max(worst, float(np.max(np.abs(row - ref_row) / np.abs(ref_row))))
        rows.append(ref_row)
        if progress is not None:
            progress(w)
    data = np.array(rows)
    columns = {"omega0": grid, **{k: data[:, i] for i, k in enumerate(QUANTITIES)}}
    provenance = {
        "family": fam.key,
        "family_name": fam.name,
        "grid": f"{nodes} points uniform in logit(omega0) = log(omega0/(1-omega0))",
        "omega0_min": lo,
        "omega0_max": hi,
        "method": ("boundary integrals of the Weierstrass representation (Fogden 1996, "
                   "docs/DESIGN.md section 6), composite Gauss-Legendre on graded panels"),
        "quadrature_order": 2 * order,
        "max_relative_error_estimate": worst,
        "error_estimate_method": (f"order {order} vs order {2 * order} (the stored values), "
                                  "worst over rows and columns: a conservative bound"),
        "interpolation": f"B-spline of degree {SPLINE_DEGREE} in logit(omega0)",
        "units": "dimensionless; area_piece for a = 1",
        "phasefit_version": __version__,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }
    return GeometryTable(family=fam.key, columns=columns, provenance=provenance)


def table_filename(family):
    """File name of a family's table (``ss.csv`` or ``ht.csv``)."""
    return f"{get_family(family).key}.csv"


def write_table(table, path):
    """Write ``table`` as CSV with a ``#``-prefixed JSON provenance line.

    The caller decides about overwriting; this function replaces a regular file
    unconditionally, whole or not at all (:func:`phasefit.atomic.replaced_file`: staged
    beside it, fsynced, renamed over it), and refuses a symbolic link.
    """
    path = Path(path)
    names = ("omega0",) + QUANTITIES
    data = np.column_stack([table.columns[k] for k in names])
    with replaced_file(path, overwrite=True, what="table file") as stage, \
            stage.open("w", encoding="utf-8", newline="\n") as fh:
        fh.write("# " + json.dumps(table.provenance, sort_keys=True) + "\n")
        fh.write(",".join(names) + "\n")
        for row in data:
            fh.write(",".join(repr(float(v)) for v in row) + "\n")


def _parse_table(text, source):
    lines = text.splitlines()
    if not lines or not lines[0].startswith("# "):
        raise DataFormatError(f"{source}: first line must be '# ' followed by JSON provenance")
    try:
        provenance = json.loads(lines[0][2:])
    except json.JSONDecodeError as exc:
        raise DataFormatError(f"{source}: provenance line is not JSON ({exc})") from None
    header = lines[1].split(",") if len(lines) > 1 else []
    expected = ["omega0", *QUANTITIES]
    if header != expected:
        raise DataFormatError(f"{source}: header must be {','.join(expected)}")
    try:
        data = np.array([[float(v) for v in line.split(",")] for line in lines[2:] if line],
                        dtype=float)
    except ValueError as exc:
        raise DataFormatError(f"{source}: non-numeric value ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(expected) or data.shape[0] < SPLINE_DEGREE + 1:
        raise DataFormatError(f"{source}: expected at least {SPLINE_DEGREE + 1} rows of "
                              f"{len(expected)} columns")
    if not np.all(np.diff(data[:, 0]) > 0):
        raise DataFormatError(f"{source}: omega0 column is not strictly increasing")
    family = get_family(provenance.get("family", "")).key
    return GeometryTable(family=family, columns={k: data[:, i] for i, k in enumerate(expected)},
                         provenance=provenance)


def read_table(path):
    """Read a table written by :func:`write_table`."""
    path = Path(path)
    return _parse_table(path.read_text(encoding="utf-8"), str(path))


@lru_cache(maxsize=None)
def load_table(family) -> GeometryTable:
    """Load the shipped table of a family (package data, via :mod:`importlib.resources`).

    Examples
    --------
    >>> t = load_table("ss")
    >>> round(float(t.spline("z_a")(0.5)), 12)  # Z_A = 1/3 for every member
    0.333333333333
    """
    key = get_family(family).key
    res = resources.files("phasefit.minimal.data") / table_filename(key)
    return _parse_table(res.read_text(encoding="utf-8"), f"phasefit/minimal/data/{table_filename(key)}")


#: Interpolation accuracy target of the shipped tables (relative), over [0.01, 0.99].
INTERPOLATION_TARGET = 1e-8
#: The ω0 range over which the target is promised and checked.
TARGET_RANGE = (0.01, 0.99)


def check_tables(samples=200, seed=0, omega0_range=TARGET_RANGE):
    """Compare the shipped splines with exact members at random ω0.

    Parameters
    ----------
    samples : int
        Random members per family (uniform in ω0 over ``omega0_range``).
    seed : int
        Seed of the random generator.
    omega0_range : (float, float)
        Where to sample.

    Returns
    -------
    dict
        Per family key: ``worst_relative_error``, ``worst_column``, ``worst_omega0``,
        ``omega0_min``, ``omega0_max`` and ``target``.
    """
    from ..families import FAMILIES

    rng = np.random.default_rng(seed)
    report = {}
    for key in FAMILIES:
        table = load_table(key)
        omegas = rng.uniform(*omega0_range, size=samples)
        exact = [compute_member(key, w) for w in omegas]
        worst = (0.0, None, None)
        for name in QUANTITIES:
            ref = np.array([getattr(m, name) for m in exact])
            err = np.abs(table.spline(name)(omegas) - ref) / np.abs(ref)
            i = int(np.argmax(err))
            if err[i] > worst[0]:
                worst = (float(err[i]), name, float(omegas[i]))
        report[key] = {"worst_relative_error": worst[0], "worst_column": worst[1],
                       "worst_omega0": worst[2], "omega0_min": omega0_range[0],
                       "omega0_max": omega0_range[1], "target": INTERPOLATION_TARGET}
    return report
