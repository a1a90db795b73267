"""Pictures of a family member: the piece in its prism (Fogden's figure 1) and a block of
unit cells seen along c (figure 2), the two sides of the surface in two colours.

Drawn by projecting the exact mesh and painting the triangles back to front (matplotlib's
2-D collections are fast and exact for this; mplot3d is not needed). A triangle whose normal
faces the viewer shows its second-labyrinth side.
"""

import numpy as np

from ..families import get_family
from .meshing import cell_mesh, piece_mesh

__all__ = ["render_member", "piece_view", "SIDE_COLORS"]

#: Colours of the side facing the first- and the second-listed labyrinth.
SIDE_COLORS = {"first": np.array([0.25, 0.45, 0.85]), "second": np.array([0.95, 0.6, 0.2])}
_RENDER_EDGE = 0.03


def _view_basis(elev, azim):
    e, a = np.radians(elev), np.radians(azim)
    towards_viewer = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    up = np.cross(towards_viewer, right)
    return right, up, towards_viewer


def _paint(ax, vertices, faces, elev, azim):
    from matplotlib.collections import PolyCollection

    right, up, toward = _view_basis(elev, azim)
    p = vertices[faces]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    facing = normal @ toward
    light = np.abs(normal @ (toward + 0.5 * up) / np.linalg.norm(toward + 0.5 * up))
    base = np.where(facing[:, None] > 0, SIDE_COLORS["second"], SIDE_COLORS["first"])
    colors = base * (0.35 + 0.65 * light[:, None])
    depth = (p @ toward).mean(axis=1)
    order = np.argsort(depth)
    xy = np.stack([p @ right, p @ up], axis=-1)[order]
    # Edges in the face colour close the hairline gaps of antialiasing.
    ax.add_collection(PolyCollection(xy, facecolors=colors[order], edgecolors=colors[order],
                                     linewidths=0.3))
    return right, up


def _prism_base(fam, a):
    """Corners O, P, Q of the prism's base triangle (x, y)."""
    if fam.n == 4:
        return np.array([[0, 0], [-a / 2, 0], [-a / 2, a / 2]])
    return np.array([[0, 0], [-a / (2 * np.sqrt(3)), 0], [0, a / 2]])


def piece_view(piece, elev=25.0, clearance=20.0):
    """Elevation and azimuth (degrees) from which to draw a piece in its prism.

    No vertical face of the prism is seen within ``clearance`` degrees of edge-on (a face
    seen edge-on hides the piece's boundary on it: a fixed azimuth of 60° runs along the
    H'-T face PQ); among the azimuths left, in 5° steps, the one that shows most of the
    surface, i.e. the largest projected area.

    Parameters
    ----------
    piece : SurfaceMesh
        The basic piece (units of a).
    elev : float
        Elevation above the base plane, degrees.
    clearance : float
        Smallest angle, degrees, between the horizontal viewing direction and any face.
    """
    base = _prism_base(get_family(piece.family), piece.a)
    face_angles = [np.degrees(np.arctan2(*(base[(i + 1) % 3] - base[i])[::-1])) for i in range(3)]
    p = piece.vertices[piece.faces]
    area_vectors = 0.5 * np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    best = None
    for azim in np.arange(0.0, 360.0, 5.0):
        # The angle between the view and a face plane, folded into [0, 90].
        gaps = [abs((azim - f + 90.0) % 180.0 - 90.0) for f in face_angles]
        if min(gaps) < clearance:
            continue
        shown = np.abs(area_vectors @ _view_basis(elev, azim)[2]).sum()
        if best is None or shown > best[0]:
            best = (shown, float(azim))
    return elev, best[1]


def _prism_edges(fam, a, c):
    base = _prism_base(fam, a)
    lines = []
    for z in (0.0, c / 2):
        for i in range(3):
            lines.append([[*base[i], z], [*base[(i + 1) % 3], z]])
    for i in range(3):
        lines.append([[*base[i], 0.0], [*base[i], c / 2]])
    return np.array(lines)


def render_member(family, omega0, cells=(2, 2, 1), fig=None, edge_length=_RENDER_EDGE):
    """Figure with the piece in its prism and a block of cells seen from above.

    Parameters
    ----------
    family : str or Family
        Family name.
    omega0 : float
        Family parameter.
    cells : (int, int, int)
        Block shown in the top view.
    fig : matplotlib Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    fam = get_family(family)
    piece = piece_mesh(fam, omega0, edge_length)
    fig = fig if fig is not None else plt.figure(figsize=(11, 5))
    ax1, ax2 = fig.subplots(1, 2)

    elev, azim = piece_view(piece)
    right, up = _paint(ax1, piece.vertices, piece.faces, elev, azim)
    for seg in _prism_edges(fam, piece.a, piece.c):
        ax1.plot(seg @ right, seg @ up, color="k", lw=0.8)
    ax1.set_title(f"(a) {fam.name} piece in its prism, omega0 = {piece.omega0:g}\n"
                  f"c/a = {piece.c:.4f} (lengths in units of a)", fontsize=10)

    block = cell_mesh(piece, cells)
    _paint(ax2, block.vertices, block.faces, 90.0, -90.0)
    ax2.set_title(f"(b) {cells[0]} x {cells[1]} x {cells[2]} unit cells seen along c", fontsize=10)
    for ax in (ax1, ax2):
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.axis("off")
    fig.legend(handles=[Patch(color=SIDE_COLORS["first"], label=f"side facing {fam.labyrinths[0]}"),
                        Patch(color=SIDE_COLORS["second"], label=f"side facing {fam.labyrinths[1]}")],
               loc="lower center", ncol=2, fontsize=9)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig
