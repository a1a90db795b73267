"""Pictures of a family member: the piece in its prism (Fogden's figure 1) and a block of
unit cells seen along c (figure 2), the two sides of the surface in two colours; and of the
cubic cell of P, D or G (:func:`render_cubic`).

Drawn by projecting the exact mesh and painting the triangles back to front (matplotlib's
2-D collections are fast and exact for this; mplot3d is not needed). A triangle whose normal
faces the viewer shows its second-labyrinth side.
"""

import numpy as np

from ..families import get_family
from .meshing import cell_mesh, piece_mesh

__all__ = ["render_member", "render_cubic", "piece_view", "SIDE_COLORS", "ROLE_COLORS",
           "visible_sides"]

#: Colours of the side facing the first- and the second-listed labyrinth.
SIDE_COLORS = {"first": np.array([0.25, 0.45, 0.85]), "second": np.array([0.95, 0.6, 0.2])}
#: Colours of the sides when the apolar labyrinth is given: the side facing the chains
#: orange, the side facing the water blue.
ROLE_COLORS = {"apolar": SIDE_COLORS["second"], "polar": SIDE_COLORS["first"]}
#: A side covering less than this share of a picture's surface pixels is called hidden
#: (a few pixels at a cusp, seen edge-on).
HIDDEN_SHARE = 0.02
_RENDER_EDGE = 0.03


def _view_basis(elev, azim):
    e, a = np.radians(elev), np.radians(azim)
    towards_viewer = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    up = np.cross(towards_viewer, right)
    return right, up, towards_viewer


def _paint(ax, vertices, faces, elev, azim, side_colors=SIDE_COLORS):
    from matplotlib.collections import PolyCollection

    right, up, toward = _view_basis(elev, azim)
    p = vertices[faces]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    facing = normal @ toward
    light = np.abs(normal @ (toward + 0.5 * up) / np.linalg.norm(toward + 0.5 * up))
    base = np.where(facing[:, None] > 0, side_colors["second"], side_colors["first"])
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


def visible_sides(fig, axes, side_colors):
    """Share of the surface pixels of ``axes`` (drawn in ``fig``) showing each side.

    Parameters
    ----------
    fig : matplotlib Figure
        Drawn on an Agg canvas (``fig.canvas.draw()`` is called here).
    axes : sequence of Axes
        The pictures to look at.
    side_colors : dict
        ``{"first": rgb, "second": rgb}``, the colours the sides were painted in: the two
        must differ in hue (blue against orange), which shading (brightness) keeps.

    Returns
    -------
    dict
        ``{"first": share, "second": share}``, shares of the pixels of either colour
        (white background, black edges and antialiased blends belong to neither).
    """
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float) / 255.0
    height = image.shape[0]
    counts = {"first": 0, "second": 0}
    hues = {side: np.asarray(c, float) / np.linalg.norm(c) for side, c in side_colors.items()}
    for ax in axes:
        box = ax.get_window_extent()
        rows = slice(max(0, int(height - box.y1)), int(height - box.y0))
        cols = slice(max(0, int(box.x0)), int(box.x1))
        pixels = image[rows, cols].reshape(-1, 3)
        norm = np.linalg.norm(pixels, axis=1)
        keep = norm > 0.05
        direction = pixels[keep] / norm[keep, None]
        # A painted pixel is its side's colour times a brightness: the same direction in RGB.
        close = {side: direction @ hue > 0.99 for side, hue in hues.items()}
        for side in counts:
            counts[side] += int(np.count_nonzero(close[side]))
    total = max(1, counts["first"] + counts["second"])
    return {side: n / total for side, n in counts.items()}


def render_member(family, omega0, cells=(2, 2, 1), fig=None, edge_length=_RENDER_EDGE,
                  apolar=None):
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
    edge_length : float
        Mesh edge length, units of a.
    apolar : {"first", "second"}, optional
        The labyrinth holding the apolar chains (a mode of an assessment): its side is
        painted orange and named apolar, the other side blue and named polar. Without it,
        the first labyrinth's side is blue and the second's orange.

    Returns
    -------
    matplotlib.figure.Figure
        The legend names each colour's labyrinth and says when a side faces away from the
        viewer in both pictures (less than :data:`HIDDEN_SHARE` of the surface pixels).
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    fam = get_family(family)
    if apolar not in (None, "first", "second"):
        raise ValueError(f"apolar must be 'first', 'second' or None, got {apolar!r}")
    if apolar is None:
        colors = SIDE_COLORS
    else:
        polar = "first" if apolar == "second" else "second"
        colors = {apolar: ROLE_COLORS["apolar"], polar: ROLE_COLORS["polar"]}
    piece = piece_mesh(fam, omega0, edge_length)
    fig = fig if fig is not None else plt.figure(figsize=(11, 5))
    fig.set_layout_engine("constrained")
    ax1, ax2 = fig.subplots(1, 2)

    elev, azim = piece_view(piece)
    right, up = _paint(ax1, piece.vertices, piece.faces, elev, azim, colors)
    for seg in _prism_edges(fam, piece.a, piece.c):
        ax1.plot(seg @ right, seg @ up, color="k", lw=0.8)
    ax1.set_title(f"(a) {fam.name} piece in its prism, omega0 = {piece.omega0:g}\n"
                  f"c/a = {piece.c:.4f} (lengths in units of a)", fontsize=10)

    block = cell_mesh(piece, cells)
    _paint(ax2, block.vertices, block.faces, 90.0, -90.0, colors)
    ax2.set_title(f"(b) {cells[0]} x {cells[1]} x {cells[2]} unit cells seen along c", fontsize=10)
    for ax in (ax1, ax2):
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.axis("off")
    shares = visible_sides(fig, (ax1, ax2), colors)
    handles = []
    for i, side in enumerate(("first", "second")):
        role = ("" if apolar is None else
                " (apolar: the chains)" if side == apolar else " (polar: the water)")
        hidden = " - faces away from the viewer here" if shares[side] < HIDDEN_SHARE else ""
        handles.append(Patch(color=colors[side],
                             label=f"side facing {fam.labyrinths[i]}{role}{hidden}"))
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize=9)
    return fig


def _cube_edges(a):
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float) * a
    return np.array([[corners[p], corners[q]] for p in range(8) for q in range(p + 1, 8)
                     if np.count_nonzero(corners[p] != corners[q]) == 1])


def render_cubic(name, fig=None, edge_length=_RENDER_EDGE):
    """Figure of the P, D or G surface: its cubic cell seen obliquely and along [111].

    Parameters
    ----------
    name : str
        ``p``, ``d``, ``g`` or an alias.
    fig : matplotlib Figure, optional
    edge_length : float
        Mesh edge length, units of a.

    Returns
    -------
    matplotlib.figure.Figure
        The two sides in two colours (orange: the side the faces' Gauss-map normals point
        into); the cell's edges drawn in black. The cell is the open periodic patch of
        :func:`phasefit.mesh.cubic_cell_mesh`, so images of the patch reach a little beyond
        the cube.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from ..families import get_surface
    from .cubic_mesh import cubic_cell_mesh

    surface = get_surface(name)
    mesh = cubic_cell_mesh(surface.key, edge_length)
    fig = fig if fig is not None else plt.figure(figsize=(11, 5))
    fig.set_layout_engine("constrained")
    axes = fig.subplots(1, 2)
    views = ((25.0, 30.0, "(a) the cubic cell"), (35.26439, 45.0, "(b) seen along [111]"))
    for ax, (elev, azim, title) in zip(axes, views):
        right, up = _paint(ax, mesh.vertices, mesh.faces, elev, azim)
        for seg in _cube_edges(1.0):
            ax.plot(seg @ right, seg @ up, color="k", lw=0.6)
        ax.set_title(f"{title}: {surface.long_name} ({surface.space_group})\n"
                     f"lengths in units of a", fontsize=10)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.axis("off")
    handles = [Patch(color=SIDE_COLORS["first"], label="side away from the normals"),
               Patch(color=SIDE_COLORS["second"], label="side the Gauss-map normals point into")]
    fig.legend(handles=handles, loc="outside lower center", ncol=2, fontsize=9)
    return fig
