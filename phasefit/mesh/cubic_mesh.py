"""Triangle meshes of the cubic P, D and G surfaces in their conventional cubic cell.

Construction
------------
The building block is the triangulated Weierstrass patch of
:func:`phasefit.minimal.patch_mesh`: the image of the sector W = {|ω| ≤ 1, 0 ≤ arg ω ≤ π/4}
(1/16 of the Gauss sphere), with the flat point r₁ at the origin. Its mirror W̄ (ω -> ω̄) is
the patch of the associate surface at −θ reflected in y (Φ(ω̄) dω̄ = diag(1, −1, 1) conj(Φ dω)),
so that S = W ∪ W̄ covers 1/8 of the sphere. The rest of the cell is made of images of S
under isometries of the surface that hold for every association angle θ:

* ω -> iω and ω -> 1/ω (the rotations of the Gauss sphere by 90° about z and by 180° about
  x): X(gω) = ε M_g X(ω) + t_g with ε = ±1; ε and t_g are fitted on the edge S shares with
  its image (the diagonal ray, the unit circle), where the vertices correspond one to one
  (the fit residual is checked to be at rounding level);
* the inversion through the flat point (the hyperelliptic involution, which exchanges the
  two sheets over each ω): X -> −X;
* for G, the body-centring translation (½, ½, ½) a.

The orbit of S under these maps, modulo the cubic lattice a Z³, is collected until no new
image appears; it has 16 (P), 8 (D) and 32 (G) members, the area A₀ a² of the cell. Every
image is kept with its representative point in the cell [0, a)³ (an open periodic patch, as
for the genus-4 cells). Coincident vertices on the patch boundaries are welded.

Setting: the flat point's normal (a ⟨111⟩ direction) is turned to (1, 1, 1) and the flat
point placed at (¼, ¼, ¼) a for P (Im-3m, a labyrinth centred at the origin), at the origin
for D (Pn-3m, origin choice 2) and at (¾, ¾, ¾) a for G (Ia-3d; the other inversion centres on
the surface, such as the origin, are turned by 60° about their ⟨111⟩ axis relative to the patch).
These are the settings of the nodal approximations cos X + cos Y + cos Z (P),
sin X sin Y sin Z + sin X cos Y cos Z + cos X sin Y cos Z + cos X cos Y sin Z (D, X = πx/a)
and sin X cos Y + sin Y cos Z + sin Z cos X (G), X = 2πx/a otherwise.

Orientation: every face is wound along the Gauss-map normal N(ω) of the Weierstrass data,
which points into the same labyrinth everywhere on P and G. For D the translation by a along
a cube axis exchanges the labyrinths; an image moved into the cell by an odd lattice vector
has its faces reversed, so the cell patch is consistently oriented (but the surface modulo
a Z³ is not orientable).
"""

import math
from dataclasses import dataclass

import numpy as np

from .meshing import DEFAULT_EDGE_LENGTH
from ..minimal import (CUBE_FRAME, bonnet_angle_rad, cubic_geometry, cubic_lattice_parameters,
                       patch_mesh)

__all__ = ["cubic_cell_mesh", "cubic_estimated_triangles", "CubicMesh", "SHEET_IMAGES_PER_CELL",
           "FLAT_POINT_POSITION", "periodic_weld", "periodic_euler_characteristic",
           "periodic_labyrinth_fraction"]

#: Images of S (1/8 of a Gauss sphere) per conventional cell: the area A₀ a² over S₁/8.
SHEET_IMAGES_PER_CELL = {"p": 16, "d": 8, "g": 32}

#: Where the flat point r₁ of the patch sits, in units of a (see the module docstring).
FLAT_POINT_POSITION = {"p": (0.25, 0.25, 0.25), "d": (0.0, 0.0, 0.0), "g": (0.75, 0.75, 0.75)}

#: (x, y, z) -> (x, −z, y): turns the flat point's normal (1, 1, −1)/√3 (in the cube frame)
#: into (1, 1, 1)/√3.
_TURN = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_MIRROR_Y = np.diag([1.0, -1.0, 1.0])
#: Gauss-sphere rotations in the Weierstrass frame: ω -> iω (90° about z), ω -> 1/ω (180°
#: about x).
_ROT_I = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
_ROT_INV = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class CubicMesh:
    """A triangulated cubic surface (P, D or G) in its conventional cell or a block of cells.

    Attributes
    ----------
    family : str
        ``"p"``, ``"d"`` or ``"g"``.
    vertices : (V, 3) ndarray
        Positions in units of ``length_unit`` (``"a"``: the cubic cell edge).
    faces : (F, 3) int ndarray
        Triangles wound along the Gauss-map normal (module docstring).
    a : float
        Cell edge in ``length_unit`` (1 for meshes in units of a).
    length_unit : str
        ``"a"`` or a physical unit name.
    kind : str
        ``"cell"`` or ``"block"``.
    cells : tuple of int
        Cells along x, y, z.
    """

    family: str
    vertices: np.ndarray
    faces: np.ndarray
    a: float = 1.0
    length_unit: str = "a"
    kind: str = "cell"
    cells: tuple = (1, 1, 1)

    @property
    def c(self):
        """The cell is cubic: c = a."""
        return self.a

    def scaled(self, a, unit):
        """The same mesh with lengths in a physical unit, for a cell edge ``a``."""
        return CubicMesh(self.family, self.vertices * (a / self.a), self.faces, a, unit,
                         self.kind, self.cells)


def _grid_size(family, edge_length):
    """n (= n_radial = n_angular) for a target edge length h in units of a."""
    area_over_a2 = cubic_geometry(family).area_over_a2
    patch_area = area_over_a2 / (2 * SHEET_IMAGES_PER_CELL[family])
    triangles = patch_area / (math.sqrt(3.0) / 4.0 * edge_length ** 2)
    return max(2, math.ceil(math.sqrt(triangles / 4.0)))


def cubic_estimated_triangles(family, edge_length=None, cells=1):
    """Triangles of :func:`cubic_cell_mesh` before building it (exact count of the grid:
    2 patches of 4n² triangles per image of S, less the n degenerate ones at r₁ per patch)."""
    key = cubic_geometry(family).family
    n = _grid_size(key, DEFAULT_EDGE_LENGTH if edge_length is None else edge_length)
    per_patch = 4 * n * n - 2 * n
    return per_patch * 2 * SHEET_IMAGES_PER_CELL[key] * int(cells)


def _weld(vertices, faces, tol):
    key = np.round(vertices / tol).astype(np.int64)
    _, index, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    faces = inverse.ravel()[faces]
    # The grid's row at r₁ collapses to one point: its triangles become degenerate.
    keep = ((faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])
            & (faces[:, 2] != faces[:, 0]))
    return vertices[index], faces[keep]


def _fit(L, source, target):
    """Translation t with L source + t = target and the largest residual."""
    t = np.mean(target - source @ L.T, axis=0)
    return t, float(np.abs(source @ L.T + t - target).max())


def _symmetry(M, source, target, scale):
    """The isometry ε M x + t (ε = ±1) that maps the points ``source`` onto ``target``."""
    best = min(((eps, *_fit(eps * M, source, target)) for eps in (1.0, -1.0)),
               key=lambda item: item[2])
    if best[2] > 1e-7 * scale:
        raise RuntimeError(f"no isometry ±M + t fits the shared edge (residual {best[2]:.3g})")
    return best[0] * M, best[1]


def _base_sector(key, n):
    """S = W ∪ W̄ in the cell's setting (units of a), its faces and the fitted generators."""
    theta = bonnet_angle_rad(key)
    a_w = cubic_lattice_parameters()[key]
    R = _TURN @ CUBE_FRAME                 # Weierstrass frame -> the cell's axes
    origin = np.array(FLAT_POINT_POSITION[key])
    vw, fw, nw = patch_mesh(key, n, n, theta)
    vm, fm, nm = patch_mesh(key, n, n, -theta)
    vm, nm = vm @ _MIRROR_Y, nm @ _MIRROR_Y
    # Wind each patch along its Gauss normal (the mirror reverses the grid's sense).
    for v, f, nrm in ((vw, fw, nw), (vm, fm, nm)):
        p = v[f]
        cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        if np.sum(cross * nrm[f].mean(axis=1)) < 0:
            f[:] = f[:, ::-1]
    to_cell = lambda v: v @ R.T / a_w + origin          # noqa: E731
    vw, vm = to_cell(vw), to_cell(vm)
    n_a, n_t = 2 * n + 1, n + 1
    idx = np.arange(n_a * n_t).reshape(n_a, n_t)
    alpha_corner = n                                      # grid row of α_c
    diagonal = idx[alpha_corner:, -1]                     # |ω| ≤ 1 on arg ω = π/4
    circle = idx[:alpha_corner + 1, -1]                   # |ω| = 1
    # ω -> iω maps W̄'s edge arg ω = −π/4 onto W's edge arg ω = π/4 (same grid index);
    # ω -> 1/ω maps W̄'s arc of the unit circle onto W's.
    gens = [_symmetry(R @ _ROT_I @ R.T, vm[diagonal] - origin, vw[diagonal] - origin, 1.0),
            _symmetry(R @ _ROT_INV @ R.T, vm[circle] - origin, vw[circle] - origin, 1.0)]
    gens = [(L, t + origin - L @ origin) for L, t in gens]   # back to cell coordinates
    gens.append((-np.eye(3), 2.0 * origin))                    # the inversion through r₁
    if key == "g":
        gens.append((np.eye(3), np.full(3, 0.5)))             # body centring
    vertices = np.concatenate([vw, vm])
    faces = np.concatenate([fw, fm + len(vw)])
    vertices, faces = _weld(vertices, faces, 1e-9)
    return vertices, faces, gens


def _orbit(key, sector, gens):
    """Images (L, t, reversed) of S modulo a Z³, with the representative point in [0, 1)³.

    The representative point is the centroid of S's vertices: S may be symmetric itself (for
    D it is made of mirror images, for P of images under a 2-fold axis), so two maps can give
    one image; the centroid, unlike any one vertex, is the same for both.
    """
    ref = sector.mean(axis=0)
    found = {}
    queue = [(np.eye(3), np.zeros(3), False)]
    while queue:
        L, t, flip = queue.pop()
        p = L @ ref + t
        shift = np.floor(p + 1e-9)
        t = t - shift
        if key == "d" and int(round(shift.sum())) % 2:
            flip = not flip            # a translation by a exchanges D's labyrinths
        k = tuple(np.round((p - shift) * 1e6).astype(np.int64) % 1000000)
        if k in found:
            continue
        found[k] = (L, t, flip)
        if len(found) > 4 * SHEET_IMAGES_PER_CELL[key]:
            raise RuntimeError("the orbit of the patch does not close")
        for Lg, tg in gens:
            queue.append((Lg @ L, Lg @ t + tg, flip))
    return list(found.values())


def cubic_cell_mesh(family, edge_length=None, cells=(1, 1, 1), grid=None):
    """Exact triangle mesh of P, D or G in its conventional cubic cell (or a block).

    Parameters
    ----------
    family : str
        ``p``, ``d``, ``g`` or an alias (``Im3m``, ``gyroid``, ...).
    edge_length : float, optional
        Target triangle edge length on the surface, in units of a, in (0, 0.5] (default
        :data:`phasefit.mesh.DEFAULT_EDGE_LENGTH`, 0.004: 2.8e5 to 4.5e5 triangles per cell).
        The grid is uniform in the patch's coordinates, so the edges vary about it (shorter
        near the flat points).
    cells : (int, int, int)
        Cells along x, y, z (each >= 1).
    grid : int, optional
        Patch grid intervals n (overrides ``edge_length``; 4n² triangles per patch).

    Returns
    -------
    CubicMesh
        Vertices in units of a; the images of the patch welded where they meet.
    """
    key = cubic_geometry(family).family
    edge_length = DEFAULT_EDGE_LENGTH if edge_length is None else edge_length
    if not 0 < edge_length <= 0.5:
        raise ValueError(f"edge_length must be in (0, 0.5] (units of a), got {edge_length!r}")
    cells = tuple(int(k) for k in cells)
    if len(cells) != 3 or min(cells) < 1:
        raise ValueError(f"cells must be three whole numbers >= 1, got {cells!r}")
    n = _grid_size(key, edge_length) if grid is None else int(grid)
    sector, sector_faces, gens = _base_sector(key, n)
    images = _orbit(key, sector, gens)
    if len(images) != SHEET_IMAGES_PER_CELL[key]:
        raise RuntimeError(f"{len(images)} images of the patch, expected "
                           f"{SHEET_IMAGES_PER_CELL[key]}")
    verts, faces = [], []
    for L, t, flip in images:
        verts.append(sector @ L.T + t)
        faces.append(sector_faces[:, ::-1] if flip else sector_faces)
    cell_v = np.concatenate(verts)
    cell_f = np.concatenate([f + k * len(sector) for k, f in enumerate(faces)])
    verts, faces = [], []
    offset = 0
    for i in range(cells[0]):
        for j in range(cells[1]):
            for k in range(cells[2]):
                odd = key == "d" and (i + j + k) % 2
                verts.append(cell_v + np.array([i, j, k], dtype=float))
                faces.append((cell_f[:, ::-1] if odd else cell_f) + offset)
                offset += len(cell_v)
    v, f = _weld(np.concatenate(verts), np.concatenate(faces), 1e-9)
    return CubicMesh(key, v, f, 1.0, "a", "cell" if cells == (1, 1, 1) else "block", cells)


def periodic_weld(mesh):
    """Vertices wrapped into the block [0, n a) and welded: the mesh on the 3-torus."""
    box = mesh.a * np.array(mesh.cells, dtype=float)
    v = mesh.vertices - np.floor(mesh.vertices / box + 1e-9) * box
    v[np.abs(v - box) < 1e-9 * mesh.a] = 0.0
    return _weld(v, mesh.faces, 1e-9 * mesh.a)


def periodic_euler_characteristic(mesh):
    """V − E + F of the mesh with the block's opposite faces identified."""
    v, f = periodic_weld(mesh)
    edges = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]),
                              axis=1), axis=0)
    return len(v) - len(edges) + len(f)


def periodic_labyrinth_fraction(mesh, lines=64):
    """Volume fraction of the labyrinth the face normals point into, from vertical lines.

    On each line x = x_i, y = y_j of a ``lines`` x ``lines`` grid over the block's base (the
    grid offset by an irrational fraction of its spacing, so that no line meets a symmetric
    edge of the mesh), the crossings with the triangles are found, and the length of the line
    on the normals' side is −Σ s_k z_k (+ the block height if the line starts on that side),
    s_k = ±1 the sign of the face normal's z component: exact for the flat triangles, so the
    only errors are the mesh's (O(h²)) and the average over the grid of lines.

    Parameters
    ----------
    mesh : CubicMesh
        A cell or block whose faces are consistently oriented modulo the block (P, G: any
        block; D: an even number of cells along each axis).
    lines : int
        Lines per axis.

    Returns
    -------
    float
        The fraction of the block's volume on the normals' side.
    """
    if mesh.family == "d" and any(k % 2 for k in mesh.cells):
        raise ValueError("D's orientation repeats only over 2 cells: use an even block")
    box = mesh.a * np.array(mesh.cells, dtype=float)
    p = mesh.vertices[mesh.faces]
    p = p - np.floor(p[:, 0] / box)[:, None, :] * box          # first vertex in the block
    spacing = box[:2] / lines
    offset = spacing * (0.5 + 0.1 * math.sqrt(2.0) - 0.14)
    lo = np.ceil((p[:, :, :2].min(axis=1) - offset) / spacing).astype(int)
    hi = np.floor((p[:, :, :2].max(axis=1) - offset) / spacing).astype(int)
    count_x, count_y = np.maximum(hi - lo + 1, 0).T
    tri = np.repeat(np.arange(len(p)), count_x * count_y)
    first = np.repeat(np.cumsum(count_x * count_y) - count_x * count_y, count_x * count_y)
    local = np.arange(len(tri)) - first
    ix = lo[tri, 0] + local % count_x[tri]
    iy = lo[tri, 1] + local // count_x[tri]
    q = p[tri]
    x, y = ix * spacing[0] + offset[0], iy * spacing[1] + offset[1]
    d1, d2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    rx, ry = x - q[:, 0, 0], y - q[:, 0, 1]
    with np.errstate(divide="ignore", invalid="ignore"):   # det = 0: edge-on, no hit
        b1 = (rx * d2[:, 1] - ry * d2[:, 0]) / det
        b2 = (d1[:, 0] * ry - d1[:, 1] * rx) / det
        hit = (det != 0) & (b1 >= 0) & (b2 >= 0) & (b1 + b2 <= 1)
    z = q[hit, 0, 2] + b1[hit] * d1[hit, 2] + b2[hit] * d2[hit, 2]
    z = z - np.floor(z / box[2]) * box[2]
    sign = np.sign(det[hit])
    line = (ix[hit] % lines) * lines + iy[hit] % lines
    order = np.lexsort((z, line))
    line, z, sign = line[order], z[order], sign[order]
    length = np.zeros(lines * lines)
    np.add.at(length, line, -sign * z)
    starts = np.r_[0, np.nonzero(np.diff(line))[0] + 1]
    starts_inside = starts[sign[starts] < 0]
    length[line[starts_inside]] += box[2]
    # Lines that never meet the surface run along a channel: their side is that of the
    # nearest face (by its centroid, modulo the block) seen along its normal.
    missed = np.setdiff1d(np.arange(lines * lines), line)
    if len(missed):
        from scipy.spatial import cKDTree

        centroids = p.mean(axis=1)
        normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        points = np.column_stack([(missed // lines) * spacing[0] + offset[0],
                                  (missed % lines) * spacing[1] + offset[1],
                                  np.zeros(len(missed))])
        tree = cKDTree(centroids - np.floor(centroids / box) * box, boxsize=box)
        _, nearest = tree.query(points)
        gap = points - centroids[nearest]
        gap -= np.round(gap / box) * box
        inside = np.einsum("ij,ij->i", gap, normals[nearest]) > 0
        length[missed[inside]] = box[2]
    return float(length.mean() / box[2])
