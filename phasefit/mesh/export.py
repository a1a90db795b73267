"""Writing surface meshes to STL, OBJ and PLY (through trimesh).

Orientation is the labyrinth information these formats can carry: every face is wound so
that its right-hand normal points into the second-listed labyrinth (S'' resp. T). STL stores
those face normals; PLY also the (area-weighted) vertex normals, which point the same way; OBJ
keeps the winding only (its text vertex normals would triple the export time).
Lengths are in the mesh's unit (units of a unless scaled).

Every file carries its provenance (:func:`provenance`): family, ω0, c/a, a, the length unit,
what the mesh is and the phasefit version — in the 80-byte STL header, as PLY ``comment``
lines and as OBJ ``#`` lines. Cells and blocks are open periodic patches: their boundary
curves lie on the cell faces and close up only under the lattice translations.
"""

from pathlib import Path

from .._version import __version__
from ..atomic import check_file_place, write_file_atomically
from ..errors import PhasefitError
from ..families import CUBIC_SURFACES, get_family, get_surface

__all__ = ["write_mesh", "provenance", "MESH_FORMATS"]

MESH_FORMATS = ("stl", "obj", "ply")
_STL_HEADER = 80


def provenance(mesh):
    """What a mesh file says about itself, as short ASCII lines.

    Parameters
    ----------
    mesh : phasefit.mesh.meshing.SurfaceMesh or phasefit.mesh.cubic_mesh.CubicMesh

    Returns
    -------
    list of str
        The first line fits the 80-byte STL header on its own.
    """
    unit = "units of a" if mesh.length_unit == "a" else mesh.length_unit
    if mesh.family in CUBIC_SURFACES:
        surface = get_surface(mesh.family)
        what = ("conventional cubic cell" if mesh.kind == "cell" else
                f"block of {'x'.join(map(str, mesh.cells))} cells")
        return [f"phasefit {__version__} {surface.key} cubic unit={mesh.length_unit}",
                f"{surface.long_name} surface ({surface.space_group}); {what}, open periodic "
                f"patch",
                f"a = {mesh.a:.10g}, lengths in {unit}",
                "face normals follow the Gauss map of the Weierstrass patch"]
    fam = get_family(mesh.family)
    what = {"piece": "basic piece in its prism",
            "cell": "unit cell, open periodic patch",
            "block": f"block of {'x'.join(map(str, mesh.cells))} cells, open periodic patch"}
    return [f"phasefit {__version__} {fam.key} omega0={mesh.omega0:.10g} "
            f"c/a={mesh.c / mesh.a:.8g} unit={mesh.length_unit}",
            f"family {fam.name} ({fam.space_group}); {what[mesh.kind]}",
            f"a = {mesh.a:.10g}, c = {mesh.c:.10g}, lengths in {unit}",
            f"face normals point into the {fam.labyrinths[1]} labyrinth"]


def _with_provenance(data, fmt, lines):
    if fmt == "stl":
        # Binary STL: an 80-byte free header (it must not begin with "solid"), then the count.
        header = lines[0].encode("ascii")[:_STL_HEADER].ljust(_STL_HEADER, b" ")
        return header + data[_STL_HEADER:]
    if fmt == "ply":
        # Comment lines may follow the "format" line of a PLY header.
        head, sep, rest = data.partition(b"\n")
        fmt_line, sep2, rest = rest.partition(b"\n")
        comments = b"".join(b"comment " + line.encode("ascii") + b"\n" for line in lines)
        return head + sep + fmt_line + sep2 + comments + rest
    return "".join(f"# {line}\n" for line in lines) + data


def write_mesh(mesh, path, overwrite=False):
    """Write ``mesh`` (a :class:`phasefit.mesh.meshing.SurfaceMesh` or
    :class:`phasefit.mesh.cubic_mesh.CubicMesh`) to ``path``, whole or not at all.

    The format follows the extension (.stl, .obj or .ply). The file is written beside its
    place, fsynced and renamed over it in one atomic step (:mod:`phasefit.atomic`): a failed
    write (a full disk, a file-size limit, Ctrl-C) leaves no truncated file and a previous
    file as it was. A symbolic link at ``path`` is refused, never written through.

    Parameters
    ----------
    mesh : phasefit.mesh.meshing.SurfaceMesh
    path : str or Path
        The file to write (.stl, .obj or .ply).
    overwrite : bool
        Replace an existing regular file.

    Returns
    -------
    Path

    Raises
    ------
    PhasefitError
        Unknown extension, a symbolic link, existing file without ``overwrite``, a missing
        folder, or a failed write.
    """
    import trimesh

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in MESH_FORMATS:
        raise PhasefitError(f"unknown mesh format {path.suffix or '(none)'!r} for {path}; "
                            f"use .stl, .obj or .ply")
    check_file_place(path, overwrite, "mesh file")      # before the export's work
    tm = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
    kwargs = {"obj": {"include_normals": False}, "ply": {"vertex_normal": True}}.get(fmt, {})
    data = _with_provenance(tm.export(file_type=fmt, **kwargs), fmt, provenance(mesh))
    return write_file_atomically(path, data, overwrite, "mesh file")
