"""`phasefit surface` and `phasefit render` through the CLI, and the exported files."""

import numpy as np
import pytest

from phasefit.cli.main import main
from phasefit.mesh.meshing import cell_mesh, mesh_area, piece_mesh


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("ext", ["stl", "obj", "ply"])
def test_export_round_trip(tmp_path, capsys, ext):
    trimesh = pytest.importorskip("trimesh")
    path = tmp_path / f"cell.{ext}"
    code, out, _ = run(capsys, "surface", "ht", "--omega0", "0.4", "--edge-length", "0.05",
                       "--a", "12", "--unit", "nm", "--out", str(path))
    assert code == 0 and "nm" in out and "T labyrinth" in out
    loaded = trimesh.load(path, process=False, force="mesh")
    expected = cell_mesh(piece_mesh("ht", 0.4, 0.05)).scaled(12.0, "nm")
    # STL has no shared vertices and stores float32: compare areas (float32 rounding, 1e-6).
    assert len(loaded.faces) == len(expected.faces)
    assert abs(loaded.area / mesh_area(expected) - 1) < 1e-6
    if ext != "stl":
        assert len(loaded.vertices) == len(expected.vertices)
        # Same vertices and the same winding: the orientation (normals into the second
        # labyrinth) survives the file.
        np.testing.assert_allclose(loaded.vertices, expected.vertices, rtol=1e-7, atol=1e-7)
        np.testing.assert_array_equal(loaded.faces, expected.faces)
    else:
        normals = np.cross(loaded.triangles[:, 1] - loaded.triangles[:, 0],
                           loaded.triangles[:, 2] - loaded.triangles[:, 0])
        ref = np.cross(*(expected.vertices[expected.faces][:, i] - expected.vertices[expected.faces][:, 0]
                         for i in (1, 2)))
        assert np.mean(np.einsum("ij,ij->i", normals, ref) > 0) > 0.999


def test_piece_option_and_units_of_a(tmp_path, capsys):
    trimesh = pytest.importorskip("trimesh")
    path = tmp_path / "piece.ply"
    code, out, _ = run(capsys, "surface", "ss", "--omega0", "0.5", "--piece",
                       "--edge-length", "0.05", "--out", str(path))
    assert code == 0 and "units of a" in out
    loaded = trimesh.load(path, process=False)
    # The piece lies in its prism: -a/2 <= x <= 0, 0 <= y <= a/2, 0 <= z <= c/2.
    v = loaded.vertices
    assert v[:, 0].min() >= -0.5 - 1e-9 and v[:, 0].max() <= 1e-9
    assert v[:, 1].min() >= -1e-9 and v[:, 2].min() >= -1e-9


@pytest.mark.parametrize("argv, fragment", [
    (["--cells", "0", "1", "1"], "[1, 1000]"),
    (["--a", "-3"], "[1e-06, 1e+06]"),
    (["--unit", "furlong", "--a", "2"], "unknown unit"),
    (["--piece", "--cells", "2", "1", "1"], "exclude"),
    (["--omega0", "1.2"], "(0, 1)"),
    (["--cells", "1000", "1000", "1000"], "triangles"),
    (["--unit", "A"], "--unit needs --a"),
])
def test_surface_bad_input(tmp_path, capsys, argv, fragment):
    base = ["surface", "ss", "--omega0", "0.5", "--out", str(tmp_path / "x.stl")]
    if "--edge-length" not in argv and "--cells" not in argv:
        base += ["--edge-length", "0.05"]
    code, _, err = run(capsys, *base, *argv)
    assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.stl").exists()


def test_surface_refuses_overwrite_unknown_extension_and_missing_folder(tmp_path, capsys):
    path = tmp_path / "x.stl"
    path.write_text("keep")
    common = ["surface", "ss", "--omega0", "0.5", "--edge-length", "0.05", "--out"]
    code, _, err = run(capsys, *common, str(path))
    assert code == 2 and "--force" in err and path.read_text() == "keep"
    code, _, err = run(capsys, *common, str(tmp_path / "x.vtk"))
    assert code == 2 and ".stl, .obj or .ply" in err
    code, _, err = run(capsys, *common, str(tmp_path / "missing" / "x.stl"))
    assert code == 2 and "does not exist" in err


def test_render_writes_png_and_refuses_overwrite(tmp_path, capsys):
    path = tmp_path / "member.png"
    code, _, _ = run(capsys, "render", "ht", "--omega0", "0.45", "--out", str(path))
    import matplotlib.image as mpimg

    img = mpimg.imread(path)                   # decodable, sizeable and not blank
    assert code == 0 and img.shape[0] > 200 and img[..., :3].std() > 0.05
    code, _, err = run(capsys, "render", "ht", "--omega0", "0.45", "--out", str(path))
    assert code == 2 and "--force" in err
    code, _, err = run(capsys, "render", "ht", "--omega0", "0.45", "--out", str(tmp_path / "a.jpg"))
    assert code == 2 and "PNG" in err


def _side_shares(ax):
    from phasefit.mesh.render import SIDE_COLORS

    colours = np.concatenate([c.get_facecolor()[:, :3] for c in ax.collections])
    hue = colours / np.maximum(colours.max(axis=1, keepdims=True), 1e-9)
    ref = {k: v / v.max() for k, v in SIDE_COLORS.items()}
    return {k: np.mean(np.linalg.norm(hue - r, axis=1) < 0.05) for k, r in ref.items()}


def test_render_colours_the_side_facing_the_viewer():
    # Seen from the opposite direction every triangle shows its other side: the shares of
    # the two colours swap (reference: the same mesh painted from (elev, azim) and from
    # (-elev, azim + 180°)). From 25° above, beyond the face PQ, both sides are in view.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from phasefit.mesh.render import _paint

    piece = piece_mesh("ss", 0.6, 0.05)
    shares = []
    for elev, azim in ((25.0, 60.0), (-25.0, 240.0)):
        fig, ax = plt.subplots()
        _paint(ax, piece.vertices, piece.faces, elev, azim)
        shares.append(_side_shares(ax))
        plt.close(fig)
    assert shares[0]["first"] > 0.05 and shares[0]["second"] > 0.05
    assert shares[0]["first"] == pytest.approx(shares[1]["second"], abs=0.02)
    assert shares[0]["second"] == pytest.approx(shares[1]["first"], abs=0.02)


@pytest.mark.parametrize("family, omega0", [("ss", 0.05), ("ss", 0.6), ("ss", 0.95),
                                            ("ht", 0.05), ("ht", 0.45), ("ht", 0.95)])
def test_piece_view_sees_the_piece_whole(family, omega0):
    # H'-T pieces were once drawn almost edge-on (azimuth 60° runs along the prism face
    # PQ). The projected piece must be a region, not a sliver: its projected bounding box no
    # flatter than 1 : 2.5, and no prism face within 20° of edge-on.
    from phasefit.mesh.render import _view_basis, piece_view

    piece = piece_mesh(family, omega0, 0.05)
    elev, azim = piece_view(piece)
    right, up, toward = _view_basis(elev, azim)
    xy = np.stack([piece.vertices @ right, piece.vertices @ up], axis=1)
    extent = xy.max(axis=0) - xy.min(axis=0)
    assert extent.min() / extent.max() > 0.4
    corners = {"ss": [(0, 0), (-0.5, 0), (-0.5, 0.5)],
               "ht": [(0, 0), (-0.5 / np.sqrt(3), 0), (0, 0.5)]}[family]
    for i in range(3):
        edge = np.subtract(corners[(i + 1) % 3], corners[i])
        normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
        # The angle between the view and the face plane is asin(|view . face normal|).
        horizontal = toward[:2] / np.linalg.norm(toward[:2])
        assert np.degrees(np.arcsin(abs(horizontal @ normal))) >= 20 - 1e-9


@pytest.mark.parametrize("ext", ["stl", "obj", "ply"])
def test_exports_carry_their_provenance(tmp_path, capsys, ext):
    import re

    from phasefit import __version__, compute_member

    path = tmp_path / f"block.{ext}"
    code, _, _ = run(capsys, "surface", "ss", "--omega0", "0.6", "--edge-length", "0.1",
                     "--cells", "2", "1", "1", "--a", "9.5", "--unit", "nm", "--out", str(path))
    assert code == 0
    head = path.read_bytes()[:600]
    if ext == "stl":
        # A binary STL header that began with "solid" would be read as ASCII STL.
        assert not head.startswith(b"solid")
        head = head[:80]
    text = head.decode("ascii", errors="replace")
    found = re.search(r"phasefit (\S+) (\w+) omega0=(\S+) c/a=(\S+) unit=(\w+)", text)
    assert found, text
    version, family, omega0, c_over_a, unit = found.groups()
    assert (version, family, float(omega0), unit) == (__version__, "ss", 0.6, "nm")
    # c/a of the mesh against the exact member (8 significant digits are written).
    assert abs(float(c_over_a) / compute_member("ss", 0.6).c_over_a - 1) < 1e-8
    if ext != "stl":
        assert "block of 2x1x1 cells, open periodic patch" in text and "lengths in nm" in text


@pytest.mark.parametrize("family, omega0, edge", [
    ("ss", 0.6, 0.5), ("ss", 0.6, 0.1), ("ht", 0.3, 0.03), ("ss", 0.95, 0.01),
    ("ht", 0.3, 0.008), ("ht", 0.3, 0.0035),      # the last above the measured range: modelled
])
def test_size_estimate_within_factor_2_of_the_real_mesh(family, omega0, edge):
    # An earlier estimate said 42 triangles per cell where the real mesh had
    # 8,896. The reference is the mesh itself (piece_mesh, then the 4n pieces of the cell).
    from phasefit.mesh import cell_mesh, estimated_triangles, piece_mesh

    real = len(cell_mesh(piece_mesh(family, omega0, edge)).faces)
    estimate = estimated_triangles(family, omega0, edge, cells=1)
    assert 0.5 <= estimate / real <= 2.0, (estimate, real)


def test_size_guard_refuses_the_memory_killer(tmp_path, capsys):
    # 50^3 cells at edge length 0.5 a: 1.1e9 triangles, which once took 23 GB before failing.
    code = main(["surface", "ss", "--omega0", "0.6", "--cells", "50", "50", "50",
                 "--edge-length", "0.5", "--out", str(tmp_path / "x.stl")])
    err = capsys.readouterr().err
    assert code == 2 and "1.1e+09 triangles" in err and not (tmp_path / "x.stl").exists()
