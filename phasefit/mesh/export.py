"""Writing surface meshes to STL, OBJ and PLY (through trimesh).

Orientation is the labyrinth information these formats can carry: every face is wound so
that its right-hand normal points into the second-listed labyrinth (S'' resp. T). STL stores
those face normals; PLY also the (area-weighted) vertex normals, which point the same way; OBJ
keeps the winding only (its text vertex normals would triple the export time).
Lengths are in the mesh's unit (units of a unless scaled).
"""

from pathlib import Path

from ..errors import PhasefitError

__all__ = ["write_mesh", "MESH_FORMATS"]

MESH_FORMATS = ("stl", "obj", "ply")


def write_mesh(mesh, path, overwrite=False):
    """Write ``mesh`` (a :class:`phasefit.mesh.meshing.SurfaceMesh`) to ``path``.

    The format follows the extension (.stl, .obj or .ply).

    Raises
    ------
    PhasefitError
        Unknown extension, existing file without ``overwrite``, or an unwritable path.
    """
    import trimesh

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in MESH_FORMATS:
        raise PhasefitError(f"unknown mesh format {path.suffix or '(none)'!r} for {path}; "
                            f"use .stl, .obj or .ply")
    if path.exists() and not overwrite:
        raise PhasefitError(f"{path} already exists; pass --force to overwrite")
    if not path.parent.is_dir():
        raise PhasefitError(f"cannot write {path}: folder {path.parent} does not exist")
    tm = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
    kwargs = {"obj": {"include_normals": False}, "ply": {"vertex_normal": True}}.get(fmt, {})
    try:
        data = tm.export(file_type=fmt, **kwargs)
        mode = "w" if isinstance(data, str) else "wb"
        with open(path, mode) as fh:
            fh.write(data)
    except OSError as exc:
        raise PhasefitError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path
