"""Pictures of level surfaces: one three-term surface per region of the diagram (figure 9).

The surface in one primitive cell is drawn by projecting the periodic mesh and painting the
triangles back to front (matplotlib 2-D collections, as :mod:`phasefit.mesh.render` does),
the plus side {f > 0} in orange, the minus side in blue, with the cell's edges.
"""

import numpy as np

from .fourier import get_group, three_term_series
from .surface import LevelMesh, periodic_mesh, sample_cell
from .topology import classify, region_labels, representative_points

__all__ = ["SIDE_COLOURS", "draw_level_surface", "render_regions"]

SIDE_COLOURS = {"plus": np.array([0.95, 0.6, 0.2]), "minus": np.array([0.25, 0.45, 0.85])}


def _basis(elev, azim):
    e, a = np.radians(elev), np.radians(azim)
    toward = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    return right, np.cross(toward, right), toward


def draw_level_surface(ax, mesh, elev=22.0, azim=-60.0):
    """Paint a LevelMesh (its unwrapped triangles) and its cell's edges into ``ax``."""
    from matplotlib.collections import LineCollection, PolyCollection

    right, up, toward = _basis(elev, azim)
    p = mesh.unwrapped
    if len(p):
        normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
        facing = normal @ toward
        light = np.abs(normal @ (toward + 0.5 * up)) / np.linalg.norm(toward + 0.5 * up)
        base = np.where(facing[:, None] > 0, SIDE_COLOURS["plus"], SIDE_COLOURS["minus"])
        colours = base * (0.35 + 0.65 * light[:, None])
        order = np.argsort((p @ toward).mean(axis=1))
        xy = np.stack([p @ right, p @ up], axis=-1)[order]
        ax.add_collection(PolyCollection(xy, facecolors=colours[order],
                                         edgecolors=colours[order], linewidths=0.2))
    lat = mesh.lattice
    corners = np.array(list(np.ndindex(2, 2, 2)), float) @ lat
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8)
             if bin(i ^ j).count("1") == 1]
    seg = np.array([[corners[i], corners[j]] for i, j in edges])
    ax.add_collection(LineCollection(np.stack([seg @ right, seg @ up], -1), colors="k",
                                     linewidths=0.6))
    pts = np.concatenate([corners, p.reshape(-1, 3)]) if len(p) else corners
    x, y = pts @ right, pts @ up
    pad = 0.05 * max(np.ptp(x), np.ptp(y))
    ax.set_xlim(x.min() - pad, x.max() + pad)
    ax.set_ylim(y.min() - pad, y.max() + pad)
    ax.set_aspect("equal")
    ax.axis("off")


def render_regions(group, c_over_a=0.8, spacing=0.025, fig=None):
    """Figure 9: one three-term surface t1 + α t2 = β per region, in one primitive cell.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    g = get_group(group)
    points = representative_points(g)
    labels = region_labels(g)
    if fig is None:
        fig = plt.figure(figsize=(12, 6.4))
    for k, lab in enumerate(labels):
        a, b = points[lab]
        s = three_term_series(g, a, b, c_over_a)
        mesh = periodic_mesh(sample_cell(s, s.lattice(), spacing=spacing))
        c = classify(g, a, b)
        ax = fig.add_subplot(2, 4, k + 1)
        draw_level_surface(ax, mesh)
        ax.set_title(f"{lab}: α = {a:.2f}, β = {b:.2f}\nχ/cell = {c.chi_per_cell}, "
                     f"dims +{c.side_plus_dim} / −{c.side_minus_dim}", fontsize=9)
    fig.suptitle(f"{g.symbol}, c/a = {c_over_a:g}: one primitive cell per region; plus side "
                 "{t1 + α t2 > β} orange, minus side blue", fontsize=10)
    return fig


def render_block(series, cells=(2, 2, 1), spacing=0.02, title="", fig=None, elev=22.0,
                 azim=-60.0):
    """A block of cells of the level surface of ``series`` (e.g. figure 10, a CMC mesh).

    Parameters
    ----------
    series : FourierSeries
    cells : (int, int, int)
        Cells along the three lattice vectors.
    spacing : float
        Marching-cubes grid spacing, units of a.
    title : str

    Returns
    -------
    matplotlib.figure.Figure
        Plus side {f > 0} orange, minus side blue.
    """
    import matplotlib.pyplot as plt

    lat = series.lattice()
    mesh = periodic_mesh(sample_cell(series, lat, spacing=spacing))
    shifts = np.array(list(np.ndindex(*cells)), float) @ lat
    block = LevelMesh(mesh.vertices, mesh.faces,
                      np.concatenate([mesh.unwrapped + t for t in shifts]),
                      lat * np.array(cells, float)[:, None])
    if fig is None:
        fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(111)
    draw_level_surface(ax, block, elev=elev, azim=azim)
    ax.set_title(title, fontsize=9)
    return fig
