"""Distances from the surface inside each labyrinth: distribution and maximum ("radius").

For every point of a labyrinth, the distance to the (whole, periodic) surface; its largest
value is the radius of the largest sphere that fits in the labyrinth, the reach a surfactant
chain anchored at the interface needs to fill it. All lengths in units of a.

Two methods, on the exact mesh of :mod:`phasefit.mesh.meshing`:

* **nearest points** - for points on a grid in the basic prism (the surface's symmetry makes
  the prism representative), the closest point on the mesh among the 12 triangles with the
  nearest centroids (k-d tree), by exact point-triangle distances (against 64 candidates the
  distance changes by < 5e-5 a);
  the side from the normal of the closest triangle. The maximum is then refined by local
  searches (Nelder-Mead) from the eight best, mutually distant grid points.
* **voxel distance transform** - the labyrinth labels of a periodic voxel grid over a
  rectangular supercell, and scipy's exact Euclidean distance transform of each label (to the
  nearest voxel of the other label, minus half a voxel for the interface between them).

The labels of the voxel method come from the same nearest-point side test, so the two
methods share the classification but not the distances. Their maxima agree to about one
voxel (``voxel`` in the result); the mesh's own error is ~1e-5 a at its default resolution.
"""

from dataclasses import dataclass

import numpy as np

from ..atomic import replaced_file
from ..families import get_family
from .meshing import cell_mesh, lattice_vectors, piece_mesh

__all__ = ["LabyrinthDistances", "labyrinth_distances", "SurfaceDistance", "DistanceTable",
           "build_distance_table", "load_distance_table", "write_distance_table",
           "DISTANCE_COLUMNS"]

_EDGE = 0.015         # mesh edge length (units of a) used for distances: chord error ~3e-5 a
_CANDIDATES = 12


class SurfaceDistance:
    """Signed distance to the periodic surface of one family member (units of a).

    Positive in the second-listed labyrinth (the side the normals point to).
    """

    def __init__(self, family, omega0, edge_length=_EDGE, margin=0.6):
        import trimesh  # noqa: F401  (closest_point below)
        from scipy.spatial import cKDTree

        self.family = get_family(family).key
        piece = piece_mesh(family, omega0, edge_length)
        self.c = piece.c
        cell = cell_mesh(piece)
        self.box = _supercell(self.family, 1.0, self.c)
        lat = lattice_vectors(self.family, 1.0, self.c)
        tri = cell.vertices[cell.faces]
        lo = -margin * np.array([1, 1, max(self.c, 1)]) + self.box[0]
        hi = self.box[1] + margin * np.array([1, 1, max(self.c, 1)])
        # All cell translates that can reach the box plus margin (the cell mesh spans about
        # one lattice vector around its centre, hence the ±1 on the fractional range).
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        frac = np.linalg.solve(lat.T, corners.T).T
        ranges = [range(int(np.floor(frac[:, i].min())) - 1, int(np.ceil(frac[:, i].max())) + 2)
                  for i in range(3)]
        keep = []
        for i in ranges[0]:
            for j in ranges[1]:
                for k in ranges[2]:
                    t = tri + (i * lat[0] + j * lat[1] + k * lat[2])
                    cen = t.mean(axis=1)
                    inside = np.all((cen >= lo) & (cen <= hi), axis=1)
                    if inside.any():
                        keep.append(t[inside])
        self.triangles = np.concatenate(keep)
        n = np.cross(self.triangles[:, 1] - self.triangles[:, 0],
                     self.triangles[:, 2] - self.triangles[:, 0])
        self.normals = n / np.linalg.norm(n, axis=1, keepdims=True)
        self.tree = cKDTree(self.triangles.mean(axis=1))

    def __call__(self, points):
        """Signed distances of ``points`` ``(N, 3)``."""
        from trimesh.triangles import closest_point

        points = np.atleast_2d(np.asarray(points, dtype=float))
        _, idx = self.tree.query(points, k=_CANDIDATES)
        rep = np.repeat(points, _CANDIDATES, axis=0)
        q = closest_point(self.triangles[idx.ravel()], rep).reshape(len(points), _CANDIDATES, 3)
        d = np.linalg.norm(q - points[:, None, :], axis=2)
        best = np.argmin(d, axis=1)
        rows = np.arange(len(points))
        tri = idx[rows, best]
        side = np.einsum("ij,ij->i", points - q[rows, best], self.normals[tri])
        return np.where(side >= 0, 1.0, -1.0) * d[rows, best]


def _supercell(family, a, c):
    """Rectangular periodic box (lower and upper corner) containing whole unit cells."""
    if get_family(family).n == 4:
        return np.array([[-a / 2, -a / 2, -c / 2], [a / 2, a / 2, c / 2]])
    return np.array([[0.0, -a / 2, -c / 2], [a * np.sqrt(3), a / 2, c / 2]])


def _prism_grid(family, c, spacing):
    fam = get_family(family)
    if fam.n == 4:
        P, Q = np.array([-0.5, 0.0]), np.array([-0.5, 0.5])
    else:
        P, Q = np.array([-1 / (2 * np.sqrt(3)), 0.0]), np.array([0.0, 0.5])
    O = np.zeros(2)
    lo, hi = np.minimum.reduce([O, P, Q]), np.maximum.reduce([O, P, Q])
    xs = np.arange(lo[0] + spacing / 2, hi[0], spacing)
    ys = np.arange(lo[1] + spacing / 2, hi[1], spacing)
    nz = max(1, int(np.ceil(c / 2 / spacing)))             # layers that divide c/2 exactly
    zs = (np.arange(nz) + 0.5) * (c / 2 / nz)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel()])

    def inside(p, a, b, c_):
        def cross(u, v, w):
            return (v[0] - u[0]) * (w[:, 1] - u[1]) - (v[1] - u[1]) * (w[:, 0] - u[0])
        s1, s2, s3 = cross(a, b, p), cross(b, c_, p), cross(c_, a, p)
        return ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))

    pts = pts[inside(pts, O, P, Q)]
    grid = np.column_stack([np.repeat(pts, len(zs), axis=0), np.tile(zs, len(pts))])
    return grid


@dataclass(frozen=True)
class LabyrinthDistances:
    """Distances inside the two labyrinths of one member (units of a).

    Attributes
    ----------
    family, omega0 : str, float
    max_first, max_second : float
        Largest distance to the surface in the first- and second-listed labyrinth
        (nearest-point method, refined).
    max_first_voxel, max_second_voxel : float
        The same by the voxel distance transform.
    median_first, median_second, q90_first, q90_second : float
        Volume-weighted median and 90 % quantile of the distance in each labyrinth.
    phi_grid : float
        Volume fraction of the second labyrinth counted on the grid (a check of the sides).
    voxel : float
        Voxel size of the distance transform (its resolution).
    """

    family: str
    omega0: float
    max_first: float
    max_second: float
    max_first_voxel: float
    max_second_voxel: float
    median_first: float
    median_second: float
    q90_first: float
    q90_second: float
    phi_grid: float
    voxel: float


def _starts(points, values, count=8, separation=0.03):
    """The best grid points that are at least ``separation`` apart (multi-start search: the
    distance function has several local maxima of similar height)."""
    order = np.argsort(values)[::-1]
    chosen = []
    for i in order:
        if all(np.linalg.norm(points[i] - points[j]) >= separation for j in chosen):
            chosen.append(i)
            if len(chosen) == count:
                break
    return points[chosen]


def _refine_max(dist, start, sign):
    from scipy.optimize import minimize

    res = minimize(lambda p: -sign * dist(p[None, :])[0], start, method="Nelder-Mead",
                   options={"xatol": 1e-6, "fatol": 1e-9, "maxiter": 400})
    return max(-res.fun, sign * dist(start[None, :])[0])


def labyrinth_distances(family, omega0, grid_spacing=0.0125, voxel=1 / 64, edge_length=_EDGE):
    """Distance statistics of both labyrinths, by the two methods.

    Parameters
    ----------
    family : str or Family
    omega0 : float
    grid_spacing : float
        Spacing of the point grid in the prism (units of a).
    voxel : float
        Voxel size of the distance transform (units of a).
    edge_length : float
        Mesh resolution (units of a).

    Returns
    -------
    LabyrinthDistances
    """
    from scipy.ndimage import distance_transform_edt

    fam = get_family(family)
    dist = SurfaceDistance(fam, omega0, edge_length)
    pts = _prism_grid(fam.key, dist.c, grid_spacing)
    d = dist(pts)
    second, first = d > 0, d < 0
    out = {}
    for name, sel, sign in (("first", first, -1.0), ("second", second, 1.0)):
        values = np.abs(d[sel])
        out[f"max_{name}"] = float(max(_refine_max(dist, start, sign)
                                       for start in _starts(pts[sel], values)))
        out[f"median_{name}"] = float(np.median(values))
        out[f"q90_{name}"] = float(np.percentile(values, 90))

    lo, hi = dist.box
    counts = np.maximum(1, np.round((hi - lo) / voxel).astype(int))
    step = (hi - lo) / counts
    axes = [lo[i] + step[i] * (np.arange(counts[i]) + 0.5) for i in range(3)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    labels = dist(np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])).reshape(X.shape) > 0
    tiled = np.tile(labels, (3, 3, 3))
    centre = tuple(slice(n, 2 * n) for n in counts)
    for name, mask in (("second", tiled), ("first", ~tiled)):
        edt = distance_transform_edt(mask, sampling=step)[centre]
        out[f"max_{name}_voxel"] = float(edt.max() - 0.5 * step.min())
    return LabyrinthDistances(family=fam.key, omega0=float(omega0), phi_grid=float(second.mean()),
                              voxel=float(step.max()), **out)


# -- tables over ω0 ---------------------------------------------------------------------------
DISTANCE_COLUMNS = ("max_first", "max_second", "max_first_voxel", "max_second_voxel",
                    "median_first", "median_second", "q90_first", "q90_second", "phi_grid")
#: ω0 range and size of the shipped distance tables.
DISTANCE_TABLE_RANGE = (0.01, 0.99)
DISTANCE_TABLE_NODES = 41


def distance_table_filename(family):
    return f"distances_{get_family(family).key}.csv"


def build_distance_table(family, nodes=DISTANCE_TABLE_NODES, omega0_range=DISTANCE_TABLE_RANGE,
                         progress=None):
    """Distance statistics on a grid uniform in logit(ω0); returns (columns dict, provenance)."""
    import datetime

    from .._version import __version__

    fam = get_family(family)
    lo, hi = omega0_range
    u = np.linspace(np.log(lo / (1 - lo)), np.log(hi / (1 - hi)), nodes)
    grid = 1 / (1 + np.exp(-u))
    grid[0], grid[-1] = lo, hi
    rows = []
    for w in grid:
        r = labyrinth_distances(fam, w)
        rows.append([getattr(r, k) for k in DISTANCE_COLUMNS])
        if progress is not None:
            progress(w)
    data = np.array(rows)
    columns = {"omega0": grid, **{k: data[:, i] for i, k in enumerate(DISTANCE_COLUMNS)}}
    provenance = {
        "family": fam.key, "family_name": fam.name,
        "grid": f"{nodes} points uniform in logit(omega0) over [{lo}, {hi}]",
        "method": ("nearest points on the exact mesh (edge length 0.015 a) from a 0.0125 a grid "
                   "in the prism, maximum refined by Nelder-Mead from the 8 best grid points; "
                   "voxel columns: exact EDT on a "
                   "1/64 a periodic voxel grid"),
        "units": "units of the cell length a",
        "accuracy": ("at the nodes: max_* ~1e-4 a (mesh, candidate search, refinement); "
                     "*_voxel within 1.5 voxels (0.024 a) below max_*; medians and quantiles "
                     "~1e-3 a (grid sampling). Between the nodes the interpolation adds up to "
                     "~3e-4 a (measured 2e-4; tests/accuracy/test_distances.py)"),
        "interpolation": "PCHIP in logit(omega0) (the maxima can have kinks where the "
                         "farthest point jumps between local maxima)",
        "phasefit_version": __version__,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }
    return columns, provenance


def write_distance_table(columns, provenance, path):
    """Write a distance table (``columns`` as from :func:`build_distance_table`) as CSV with
    a ``#``-prefixed JSON provenance line; a regular file is replaced whole or not at all,
    a symbolic link refused."""
    import json

    names = ("omega0",) + DISTANCE_COLUMNS
    # Whole or not at all: staged beside the file, fsynced, renamed over it.
    with replaced_file(path, overwrite=True, what="distance table") as stage, \
            open(stage, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("# " + json.dumps(provenance, sort_keys=True) + "\n")
        fh.write(",".join(names) + "\n")
        for row in np.column_stack([columns[k] for k in names]):
            fh.write(",".join(repr(float(v)) for v in row) + "\n")


class DistanceTable:
    """Shipped distance statistics of one family with PCHIP interpolants (units of a)."""

    def __init__(self, text, source):
        import json

        from scipy.interpolate import PchipInterpolator

        from ..errors import DataFormatError

        lines = text.splitlines()
        try:
            self.provenance = json.loads(lines[0][2:])
            header = lines[1].split(",")
            data = np.array([[float(v) for v in line.split(",")] for line in lines[2:] if line])
        except (IndexError, ValueError) as exc:
            raise DataFormatError(f"{source}: not a phasefit distance table ({exc})") from None
        if header != ["omega0", *DISTANCE_COLUMNS]:
            raise DataFormatError(f"{source}: unexpected columns {header}")
        self.family = get_family(self.provenance["family"]).key
        self.columns = {k: data[:, i] for i, k in enumerate(header)}
        self.omega0_min, self.omega0_max = float(data[0, 0]), float(data[-1, 0])
        u = np.log(data[:, 0] / (1 - data[:, 0]))
        self._interp = {k: PchipInterpolator(u, self.columns[k]) for k in DISTANCE_COLUMNS}

    def __call__(self, name, omega0):
        """Interpolated column ``name`` at ``omega0``; raises outside the table range."""
        from ..errors import OutOfRangeError

        omega0 = np.asarray(omega0, dtype=float)
        if np.any(~((omega0 >= self.omega0_min) & (omega0 <= self.omega0_max))):
            raise OutOfRangeError(
                f"omega0 outside the {self.family} distance table range "
                f"[{self.omega0_min:g}, {self.omega0_max:g}]")
        return self._interp[name](np.log(omega0 / (1 - omega0)))


_DISTANCE_TABLES = {}


def load_distance_table(family):
    """The shipped distance table of a family (package data)."""
    from importlib import resources

    key = get_family(family).key
    if key not in _DISTANCE_TABLES:
        name = distance_table_filename(key)
        res = resources.files("phasefit.mesh.data") / name
        _DISTANCE_TABLES[key] = DistanceTable(res.read_text(encoding="utf-8"),
                                              f"phasefit/mesh/data/{name}")
    return _DISTANCE_TABLES[key]
