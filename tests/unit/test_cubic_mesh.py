"""Meshes of the cubic P, D and G surfaces (phasefit.mesh.cubic_mesh, `phasefit surface p|d|g`).

References: A₀ and χ from phasefit.minimal.cubic_geometry (boundary integrals, themselves
checked against closed forms and the printed 2.3451, 1.9189, 3.0914 in
tests/accuracy/test_cubic.py); φ = ½ (the labyrinths are congruent); the space-group
operations are checked first on the standard nodal approximations of the three surfaces,
which have the full symmetry in the setting the meshes use.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from phasefit.cli.main import main
from phasefit.minimal import cubic_geometry
from phasefit.mesh import (cubic_cell_mesh, cubic_estimated_triangles,
                           periodic_euler_characteristic, periodic_labyrinth_fraction,
                           periodic_weld)


def _wrap(points):
    """Coordinates modulo 1 in [0, 1) (``%`` can round a tiny negative up to 1.0)."""
    w = np.mod(points, 1.0)
    w[w >= 1.0] = 0.0
    return w


def _area(mesh):
    p = mesh.vertices[mesh.faces]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()


@pytest.mark.parametrize("name", ["p", "d", "g"])
def test_area_per_cell_converges_as_h2_to_a0(name):
    # The mesh's own error is O(h²) (flat triangles on a smooth map): measured above A₀ by
    # 5.1e-3, 1.3e-3, 3.4e-4 (P) at grids 8, 16, 32 (ratios 3.84, 3.95); D and G alike.
    exact = cubic_geometry(name).area_over_a2
    errors = [_area(cubic_cell_mesh(name, grid=n)) - exact for n in (8, 16)]
    assert 3.5 < errors[0] / errors[1] < 4.5          # O(h²): halving h divides it by 4
    assert abs(errors[1]) < 3e-3 * exact
    richardson = (4.0 * errors[1] - errors[0]) / 3.0   # the h² term removed: 5e-5..9e-5 left
    assert abs(richardson) < 2e-4 * exact


@pytest.mark.parametrize("name, cells, chi", [("p", (1, 1, 1), -4), ("d", (1, 1, 1), -2),
                                               ("g", (1, 1, 1), -8), ("d", (2, 2, 2), -16)])
def test_periodic_mesh_is_closed_with_the_euler_characteristic_of_the_cell(name, cells, chi):
    mesh = cubic_cell_mesh(name, grid=6, cells=cells)
    assert periodic_euler_characteristic(mesh) == chi
    _, faces = periodic_weld(mesh)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, uses = np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)
    assert np.all(uses == 2)                         # watertight on the 3-torus
    if name != "d" or cells == (2, 2, 2):            # D modulo a is not orientable
        _, directed = np.unique(edges, axis=0, return_counts=True)
        assert directed.max() == 1                   # every edge crossed once each way


@pytest.mark.parametrize("name, cells", [("p", (1, 1, 1)), ("g", (1, 1, 1)), ("d", (2, 2, 2))])
def test_the_mesh_divides_the_cell_into_two_halves(name, cells):
    # φ = ½ by symmetry. 61 lines per axis (odd, so that the body centring does not pair
    # lines of the grid); measured |φ − ½| ≤ 1.2e-5 for P and G (sampling over the lines plus
    # the O(h²) mesh error). For D the translation by a along z exchanges the labyrinths and
    # maps every vertical line onto itself, so each line is split exactly in half.
    mesh = cubic_cell_mesh(name, grid=12, cells=cells)
    assert abs(periodic_labyrinth_fraction(mesh, 61) - 0.5) < 2e-4


_NODAL = {
    "p": (2 * np.pi, lambda X: np.cos(X).sum(axis=1)),
    "d": (np.pi, lambda X: (np.sin(X).prod(axis=1) + np.sin(X[:, 0]) * np.cos(X[:, 1:]).prod(1)
                            + np.cos(X[:, 0]) * np.sin(X[:, 1]) * np.cos(X[:, 2])
                            + np.cos(X[:, :2]).prod(axis=1) * np.sin(X[:, 2]))),
    "g": (2 * np.pi, lambda X: (np.sin(X[:, 0]) * np.cos(X[:, 1]) + np.sin(X[:, 1])
                                * np.cos(X[:, 2]) + np.sin(X[:, 2]) * np.cos(X[:, 0]))),
}

#: Space-group operations (x -> x @ L.T + t, units of a) of Im-3m, Pn-3m (origin choice 2)
#: and Ia-3d in the meshes' setting, each mapping the mesh's vertices onto vertices.
_OPS = {
    "p": [(np.diag([-1, 1, 1]), (0, 0, 0)), (np.eye(3)[[2, 1, 0]], (0, 0, 0)),
          (np.eye(3), (0.5, 0.5, 0.5))],
    "d": [(-np.eye(3), (0, 0, 0)), (np.diag([-1, -1, 1]), (0.5, 0.5, 0)),
          (np.eye(3)[[2, 1, 0]], (0, 0, 0))],
    "g": [(-np.eye(3), (0, 0, 0)), (np.eye(3), (0.5, 0.5, 0.5)),
          (np.diag([-1, -1, 1]), (0, 0.5, 0)), (np.eye(3)[[2, 1, 0]], (0.25, 0.25, 0.25))],
}


@pytest.mark.parametrize("name", ["p", "d", "g"])
def test_setting_and_symmetry_operations(name):
    scale, nodal = _NODAL[name]
    rng = np.random.default_rng(7)
    points = rng.random((2000, 3))
    mesh = cubic_cell_mesh(name, grid=8)
    # The mesh is in the nodal approximation's setting: |F| on it is 1-3 % of its typical
    # size off it (measured rms 0.037 of 1.22 for P, 0.0029 of 0.71 for D, 0.005 of 0.87 for G).
    assert (np.sqrt(np.mean(nodal(mesh.vertices * scale) ** 2))
            < 0.05 * np.sqrt(np.mean(nodal(points * scale) ** 2)))
    v = _wrap(mesh.vertices)
    tree = cKDTree(v, boxsize=1.0)
    for L, t in _OPS[name]:
        # an operation of the group: it maps F to ±F
        f0, f1 = nodal(points * scale), nodal((points @ L.T + t) * scale)
        assert np.allclose(np.abs(f1), np.abs(f0), atol=1e-12)
        distance, _ = tree.query(_wrap(v @ L.T + np.asarray(t)))
        assert distance.max() < 1e-9
    # The 3-fold rotation about [111] is a symmetry of the surface but not of this mesh's
    # vertex set (the patch is not a fundamental domain of it): the rotated vertices lie on
    # the surface within the mesh's O(h²) distance, far below the vertex spacing (measured
    # 4-5e-4 from the grid-24 mesh against 0.025-0.039; a shift by 0.01 a gives 0.017).
    cyc = np.eye(3)[[1, 2, 0]]
    assert np.allclose(np.abs(nodal(points @ cyc.T * scale)), np.abs(nodal(points * scale)))
    rotated = _wrap(v @ cyc.T)
    nearest, _ = tree.query(rotated)
    fine = cubic_cell_mesh(name, grid=24)
    depth = _distance_to_mesh(rotated, fine)
    assert depth.max() < 0.1 * nearest.max()


def _distance_to_mesh(points, mesh):
    """Distance from each point to the nearest of the 12 triangles with the nearest
    centroids (modulo the cell), by exact point-triangle distance."""
    p = mesh.vertices[mesh.faces]
    centroids = p.mean(axis=1)
    tree = cKDTree(_wrap(centroids), boxsize=1.0)
    _, near = tree.query(points, k=12)
    tri = p[near]                                              # (n, 12, 3, 3)
    shift = np.round(points[:, None, :] - centroids[near])      # minimal image
    q = points[:, None, :] - shift
    return np.min(_point_triangle(q, tri[:, :, 0], tri[:, :, 1], tri[:, :, 2]), axis=1)


def _point_triangle(q, a, b, c):
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    height = np.einsum("...i,...i", q - a, n)
    foot = q - height[..., None] * n
    def side(u, v):
        return np.einsum("...i,...i", np.cross(v - u, foot - u), n) >= 0
    inside = side(a, b) & side(b, c) & side(c, a)
    def segment(u, v):
        s = np.clip(np.einsum("...i,...i", q - u, v - u) / np.einsum("...i,...i", v - u, v - u),
                    0, 1)
        return np.linalg.norm(q - (u + s[..., None] * (v - u)), axis=-1)
    edge = np.minimum(np.minimum(segment(a, b), segment(b, c)), segment(c, a))
    return np.where(inside, np.abs(height), edge)


def test_block_repeats_the_cell_and_the_size_estimate_is_exact():
    cell = cubic_cell_mesh("g", 0.05)
    block = cubic_cell_mesh("g", 0.05, cells=(2, 1, 1))
    assert len(cell.faces) == cubic_estimated_triangles("g", 0.05)
    assert len(block.faces) == 2 * len(cell.faces) == cubic_estimated_triangles("g", 0.05, 2)
    assert abs(_area(block) - 2 * _area(cell)) < 1e-9
    assert periodic_euler_characteristic(block) == -16


def test_cli_writes_an_stl_that_reads_back(capsys, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    out = tmp_path / "d.stl"
    code = main(["surface", "d", "--out", str(out), "--edge-length", "0.03", "--a", "12"])
    assert code == 0
    assert "Pn-3m" in capsys.readouterr().out
    tm = trimesh.load(out, process=False)
    # the area per cell a² A₀, with the same mesh error as in units of a (grid from h = 0.03)
    assert abs(tm.area / (12.0 ** 2 * cubic_geometry("d").area_over_a2) - 1) < 1e-2
    assert tm.vertices.min() > -12.0 and tm.vertices.max() < 2 * 12.0
    header = out.read_bytes()[:80].decode("ascii")
    assert header.startswith("phasefit") and " d cubic unit=nm" in header


@pytest.mark.parametrize("argv, fragment", [
    (["surface", "g", "--piece", "--out", "x.stl"], "--piece is for"),
    (["surface", "p", "--cells", "1000", "1000", "1000", "--out", "x.stl"], "triangles"),
    (["surface", "d", "--out", "x.xyz"], "unknown mesh format"),
    (["surface", "ss", "--out", "x.stl"], "needs --omega0"),
])
def test_cli_refusals_in_one_line(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_render_draws_both_sides_of_the_cell(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    from phasefit.mesh.render import SIDE_COLORS, visible_sides

    out = tmp_path / "p.png"
    assert main(["render", "p", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "Im-3m" in capsys.readouterr().out
    import matplotlib.pyplot as plt
    from phasefit.mesh import render_cubic

    fig = render_cubic("g")
    shares = visible_sides(fig, fig.axes[:2], SIDE_COLORS)
    plt.close(fig)
    # G's cell shows both sides in both views (measured about a half each)
    assert min(shares.values()) > 0.2
