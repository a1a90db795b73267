"""The level surface f = 0 of a periodic function in one primitive cell.

The function is sampled on a grid of fractional coordinates of the primitive cell (so the
hexagonal cell is sampled on a sheared grid and every sample is one of the cell's own
points, no cut-off prism). From the samples:

* a periodic triangle mesh of f = 0 (scikit-image's marching cubes on the grid padded by one
  periodic layer; the seam vertices are welded by wrapping fractional coordinates), its area
  and σ = S / V^(2/3) (S the surface area in one cell, V the cell volume);
* the volume fraction of each side, {f > 0} ("plus") and {f < 0} ("minus"), from each
  sample's signed distance to the level through a smoothed step (:func:`volume_fraction`);
* the Euler characteristic of the surface per primitive cell by two routes: V − E + F of the
  welded mesh, and 2 χ of each side's periodic cubical complex of samples (for a closed
  surface S bounding M in the 3-torus, χ(S) = 2 χ(M), for either side M);
* how each side is connected: the voxel components of a side (scipy.ndimage.label, faces
  shared) are glued across the cell's faces with the lattice translation of each crossing;
  the rank of the translations along closed loops of a component is its dimension: 0 pockets,
  1 channels, 2 layers, 3 a labyrinth.

Lengths are in units of the cell length a.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError

__all__ = ["CellSamples", "sample_cell", "LevelMesh", "periodic_mesh", "side_components",
           "cubical_euler", "volume_fraction", "SurfaceSummary", "analyse_surface", "DIMENSION_NAMES"]

DIMENSION_NAMES = {0: "pockets", 1: "channels", 2: "layers", 3: "labyrinth"}


@dataclass
class CellSamples:
    """f at the cell-centred fractional grid points ((i + ½)/n0, (j + ½)/n1, (k + ½)/n2).

    Attributes
    ----------
    values : (n0, n1, n2) ndarray
        Samples (exact zeros nudged off 0, so every sample lies on one side).
    lattice : (3, 3) ndarray
        Lattice translations (rows), units of a.
    tiny : float
        The value given to samples that were exactly (to 1e-9 of the range) on the level.
    """

    values: np.ndarray
    lattice: np.ndarray
    tiny: float = 0.0

    @property
    def shape(self):
        return self.values.shape

    @property
    def cell_volume(self):
        """Primitive-cell volume, units of a³."""
        return float(abs(np.linalg.det(self.lattice)))

    def fractional_points(self):
        """The fractional coordinates of the samples, (n0, n1, n2, 3)."""
        axes = [(np.arange(n) + 0.5) / n for n in self.shape]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def _grid_shape(lattice, spacing):
    return tuple(max(8, int(np.ceil(np.linalg.norm(v) / spacing))) for v in lattice)


def sample_cell(f, lattice, spacing=None, shape=None):
    """Sample the periodic function ``f`` over one primitive cell.

    Parameters
    ----------
    f : callable
        ``f(r)`` for Cartesian points ``r`` (..., 3) in units of a (e.g. a FourierSeries).
    lattice : (3, 3) array_like
        Lattice translations (rows) in units of a.
    spacing : float, optional
        Target grid spacing along each lattice vector, units of a.
    shape : tuple of 3 int, optional
        Grid shape instead of ``spacing``.
    """
    lattice = np.asarray(lattice, dtype=float)
    if shape is None:
        if spacing is None or not spacing > 0:
            raise PhasefitError("give a positive grid spacing (units of a) or a grid shape")
        shape = _grid_shape(lattice, spacing)
    if np.prod(shape) > 64_000_000:
        raise PhasefitError(f"grid {shape} is too large; use a coarser spacing")
    axes = [(np.arange(n) + 0.5) / n for n in shape]
    frac = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    values = np.asarray(f(frac @ lattice), dtype=float)
    scale = np.max(np.abs(values)) or 1.0
    # A sample exactly on the level would leave marching cubes with zero-length edges; move it
    # to the plus side by much less than any resolved feature (1e-9 of the range).
    tiny = 1e-9 * scale
    values = np.where(np.abs(values) < tiny, tiny, values)
    return CellSamples(values=values, lattice=lattice, tiny=tiny)


@dataclass
class LevelMesh:
    """Periodic triangle mesh of f = 0 in one cell (vertices welded across the cell faces).

    Attributes
    ----------
    vertices : (V, 3) ndarray
        Cartesian positions inside the cell, units of a.
    faces : (F, 3) ndarray of int
        Triangles, oriented so that their normal points into the plus side {f > 0}.
    unwrapped : (F, 3, 3) ndarray
        Each triangle's corners without wrapping (for areas, pictures), units of a.
    lattice : (3, 3) ndarray
        The cell's lattice translations (rows), units of a.
    """

    vertices: np.ndarray
    faces: np.ndarray
    unwrapped: np.ndarray
    lattice: np.ndarray

    @property
    def area(self):
        """Surface area in one cell, units of a²."""
        p = self.unwrapped
        return float(0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]),
                                          axis=1).sum())

    @property
    def euler_characteristic(self):
        """V − E + F of the welded periodic mesh (the surface in the 3-torus)."""
        f = self.faces
        edges = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]),
                                  axis=1), axis=0)
        return int(len(self.vertices) - len(edges) + len(f))


def periodic_mesh(samples):
    """Marching-cubes mesh of f = 0 of ``samples``, periodic in all three directions.

    Returns
    -------
    LevelMesh
        Empty (no faces) when f has one sign on the whole grid.
    """
    from skimage.measure import marching_cubes

    v = samples.values
    if v.min() > 0 or v.max() < 0:
        return LevelMesh(np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros((0, 3, 3)),
                         samples.lattice)
    shape = np.array(v.shape)
    padded = np.pad(v, [(0, 1)] * 3, mode="wrap")
    verts, faces, _, _ = marching_cubes(padded, level=0.0, spacing=tuple(1.0 / shape),
                                        allow_degenerate=False)
    frac = verts + 0.5 / shape                   # the samples are cell-centred
    # Orientation: scikit-image orients triangles towards increasing values... check it on the
    # mesh itself rather than rely on it: the normal should point up the gradient.
    tri_frac = frac[faces]
    unwrapped = tri_frac @ samples.lattice
    # Weld: wrap into [0, 1) and merge vertices that coincide to 1e-7 of a grid step.
    wrapped = np.mod(frac, 1.0)
    key = np.rint(wrapped * shape * 1e7).astype(np.int64) % (shape * 10 ** 7)
    _, index, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    welded_faces = inverse[faces]
    keep = (welded_faces[:, 0] != welded_faces[:, 1]) & (welded_faces[:, 1] != welded_faces[:, 2]) \
        & (welded_faces[:, 0] != welded_faces[:, 2])
    mesh = LevelMesh(wrapped[index] @ samples.lattice, welded_faces[keep], unwrapped[keep],
                     samples.lattice)
    return _orient_to_plus(mesh, samples)


def _orient_to_plus(mesh, samples):
    """Flip all triangles if their normals point down the sampled gradient."""
    if len(mesh.faces) == 0:
        return mesh
    p = mesh.unwrapped
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    centre = p.mean(axis=1)
    step = 0.5 * min(np.linalg.norm(samples.lattice, axis=1) / np.array(samples.shape))
    unit = normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    up = _interpolate(samples, centre + step * unit) - _interpolate(samples, centre - step * unit)
    if np.sum(up * np.linalg.norm(normal, axis=1)) < 0:
        return LevelMesh(mesh.vertices, mesh.faces[:, ::-1].copy(), mesh.unwrapped[:, ::-1].copy(),
                         mesh.lattice)
    return mesh


def _interpolate(samples, points):
    """Periodic trilinear interpolation of the samples at Cartesian ``points`` (N, 3)."""
    from scipy.ndimage import map_coordinates

    frac = np.linalg.solve(samples.lattice.T, points.T)          # (3, N)
    idx = frac * np.array(samples.shape)[:, None] - 0.5
    return map_coordinates(samples.values, idx, order=1, mode="grid-wrap")


def cubical_euler(mask):
    """χ of the periodic cubical complex spanned by the True samples of ``mask``.

    Vertices are the True samples; an edge, square or cube is in the complex when all its
    corners are (face-sharing, i.e. 6-connectivity, for the side itself).
    """
    m = np.asarray(mask, dtype=bool)
    count = int(m.sum())
    edges = [m & np.roll(m, -1, axis=d) for d in range(3)]
    squares = [e & np.roll(e, -1, axis=d2) for d, e in enumerate(edges) for d2 in range(d + 1, 3)]
    cube = squares[0] & np.roll(squares[0], -1, axis=2)          # the (0, 1) squares along 2
    return count - sum(int(e.sum()) for e in edges) + sum(int(s.sum()) for s in squares) \
        - int(cube.sum())


@dataclass(frozen=True)
class Component:
    """One periodic component of a side: its sample count and its dimension (0-3)."""

    size: int
    dimension: int


def side_components(mask):
    """Periodic components of a side, each with its connectivity dimension.

    Parameters
    ----------
    mask : (n0, n1, n2) bool ndarray
        Samples on the side (True), fractional grid of one primitive cell.

    Returns
    -------
    list of Component
        Largest first. The dimension is the rank of the lattice translations gained along
        closed loops inside the component (0 pockets, 1 channels, 2 layers, 3 labyrinth).
    """
    from scipy.ndimage import label

    m = np.asarray(mask, dtype=bool)
    lab, n = label(m)                      # face connectivity inside the box
    if n == 0:
        return []
    # Gluing edges across each pair of opposite faces, with the translation of the crossing.
    links = []
    for d in range(3):
        last = np.take(lab, -1, axis=d)
        first = np.take(lab, 0, axis=d)
        both = (last > 0) & (first > 0)
        pairs = np.unique(np.stack([last[both], first[both]], axis=1), axis=0)
        shift = np.zeros(3, int)
        shift[d] = 1
        links += [(int(i), int(j), shift) for i, j in pairs]
    adjacency = {i: [] for i in range(1, n + 1)}
    for i, j, t in links:
        adjacency[i].append((j, t))
        adjacency[j].append((i, -t))
    sizes = np.bincount(lab.ravel(), minlength=n + 1)
    offset = {}
    result = []
    for start in range(1, n + 1):
        if start in offset:
            continue
        offset[start] = np.zeros(3, int)
        stack, members, loops = [start], [start], []
        while stack:
            i = stack.pop()
            for j, t in adjacency[i]:
                if j not in offset:
                    offset[j] = offset[i] + t
                    stack.append(j)
                    members.append(j)
                else:
                    loop = offset[i] + t - offset[j]
                    if np.any(loop):
                        loops.append(loop)
        dim = int(np.linalg.matrix_rank(np.array(loops, float))) if loops else 0
        result.append(Component(size=int(sizes[members].sum()), dimension=dim))
    return sorted(result, key=lambda c: -c.size)


def volume_fraction(samples):
    """Volume fraction of the plus side {f > 0}, accurate to O(h²) (not O(h) as a count).

    Each sample's signed distance to the level, d = f / |∇f| (central differences on the
    periodic grid), enters through a smoothed step ½ (1 + erf(d / w)) of width w ~ the largest
    grid step: exact for a plane in any position; the O(w²) curvature bias is removed by
    extrapolating two widths; the grid-sampling error of the smooth step is negligible.
    """
    from scipy.special import erf

    v = samples.values
    n = np.array(v.shape)
    dfrac = np.stack([(np.roll(v, -1, axis=d) - np.roll(v, 1, axis=d)) * n[d] / 2
                      for d in range(3)], axis=-1)
    grad = dfrac @ np.linalg.inv(samples.lattice).T        # ∂f/∂r = (∂f/∂u) B^-T
    gnorm = np.maximum(np.linalg.norm(grad, axis=-1), 1e-300)
    w = np.max(np.linalg.norm(samples.lattice, axis=1) / n)
    d = v / gnorm
    # The step's smoothing adds (w²/2) ∫ H dA (the parallel-body expansion), so two widths
    # w and √2 w are extrapolated to zero width.
    narrow, wide = (float(np.mean(0.5 * (1.0 + erf(d / (w * s))))) for s in (1.0, np.sqrt(2)))
    return 2.0 * narrow - wide


@dataclass(frozen=True)
class SurfaceSummary:
    """What one level surface is, in one primitive cell.

    Attributes
    ----------
    phi_plus, phi_minus : float
        Volume fractions of {f > 0} and {f < 0}.
    area : float
        Surface area per cell, units of a².
    sigma : float
        S / V^(2/3), dimensionless.
    chi_mesh : int or None
        Euler characteristic per cell of the welded marching-cubes mesh (None without surface).
    chi_plus, chi_minus : int
        2 χ of each side's cubical complex (equal to χ of the surface when resolved).
    plus_dim, minus_dim : int or None
        Connectivity dimension of each side (the largest over its components); None for an
        empty side.
    plus_components, minus_components : int
        Number of periodic components of each side per cell.
    grid : tuple of int
        The sampling grid.
    """

    phi_plus: float
    phi_minus: float
    area: float
    sigma: float
    chi_mesh: object
    chi_plus: int
    chi_minus: int
    plus_dim: object
    minus_dim: object
    plus_components: int
    minus_components: int
    grid: tuple

    @property
    def consistent(self):
        """Whether the mesh and both voxel routes agree on χ (the grid resolves the surface)."""
        return self.chi_mesh is not None and self.chi_mesh == self.chi_plus == self.chi_minus

    @property
    def exists(self):
        """Whether there is a surface at all (both sides non-empty)."""
        return self.plus_components > 0 and self.minus_components > 0


def analyse_surface(f, lattice, spacing=0.04, shape=None, mesh=True):
    """Sample, mesh and classify the level surface f = 0 in one cell.

    Parameters
    ----------
    f : callable
        ``f(r)``, r Cartesian (..., 3) in units of a.
    lattice : (3, 3) array_like
        Lattice translations (rows), units of a.
    spacing : float
        Grid spacing along each lattice vector, units of a (default 0.04).
    shape : tuple, optional
        Grid shape instead of ``spacing``.
    mesh : bool
        Build the marching-cubes mesh (area, σ, χ of the mesh); without it those are NaN/None.

    Returns
    -------
    SurfaceSummary
    """
    s = sample_cell(f, lattice, spacing=spacing, shape=shape)
    plus = s.values > 0
    minus = ~plus
    pc, mc = side_components(plus), side_components(minus)
    area, chi_mesh = np.nan, None
    if mesh and pc and mc:
        m = periodic_mesh(s)
        area, chi_mesh = m.area, m.euler_characteristic
    elif pc and not mc or mc and not pc:
        area = 0.0
    phi_plus = volume_fraction(s)
    return SurfaceSummary(
        phi_plus=phi_plus, phi_minus=1.0 - phi_plus, area=float(area),
        sigma=float(area / s.cell_volume ** (2.0 / 3.0)), chi_mesh=chi_mesh,
        chi_plus=2 * cubical_euler(plus), chi_minus=2 * cubical_euler(minus),
        plus_dim=pc[0].dimension if pc else None, minus_dim=mc[0].dimension if mc else None,
        plus_components=len(pc), minus_components=len(mc), grid=s.shape)
