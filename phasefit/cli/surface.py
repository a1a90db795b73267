"""Surface commands: ``surface`` (mesh files) and ``render`` (pictures)."""

import math
from pathlib import Path

from ..errors import PhasefitError
from ..families import CUBIC_SURFACES, get_family, get_surface
from .argument_types import OMEGA0_HELP, edge_length, finite_float, ranged_float, ranged_int
from .output import save_figure


#: The range of --a (in its unit): beyond it the coordinates leave float precision (or
#: overflow to inf, or underflow to 0) in the exported files.
A_RANGE = (1e-6, 1e6)
#: Largest number of cells along one axis.
MAX_CELLS = 1000


def _checked_target(args):
    """The length options and the output file checked before any meshing (both the ω0
    families and the cubic surfaces): the output path and its :class:`OutputFile`."""
    from ..inference import LENGTH_UNITS
    from ..mesh import MESH_FORMATS
    from ..report import OutputFile

    if args.unit.strip().lower() not in LENGTH_UNITS:
        raise PhasefitError(f"unknown unit {args.unit!r}; expected nm or A (angstrom)")
    if args.a is not None and not args.a > 0:
        raise PhasefitError(f"--a must be a positive length, got {args.a:g}")
    if args.a is None and args.unit != "nm":
        raise PhasefitError("--unit needs --a (without --a the lengths are in units of a)")
    out = Path(args.out)
    if out.suffix.lower().lstrip(".") not in MESH_FORMATS:
        raise PhasefitError(f"unknown mesh format {out.suffix or '(none)'!r} for {out}; "
                            f"use .stl, .obj or .ply")
    return out, OutputFile(out, args.force).check()


def _check_size(estimate):
    """Refuse a mesh whose predicted triangle count is above the limit."""
    from ..mesh import MAX_TRIANGLES

    if estimate > MAX_TRIANGLES:
        raise PhasefitError(f"that mesh would have about {estimate:.2g} triangles (limit "
                            f"{MAX_TRIANGLES:.0e}); use fewer --cells or a larger --edge-length")


def _cmd_surface(args):
    from ..mesh import cell_mesh, estimated_triangles, piece_mesh, write_mesh

    if get_surface(args.family).key in CUBIC_SURFACES:
        return _cmd_cubic_surface(args)
    fam = get_family(args.family)
    if args.omega0 is None:
        raise PhasefitError(f"{fam.name} needs --omega0 (the family parameter)")
    if args.piece and args.cells != [1, 1, 1]:
        raise PhasefitError("--piece and --cells exclude each other")
    out, target = _checked_target(args)
    cells = 1 if args.piece else math.prod(args.cells)       # exact: Python integers
    _check_size(estimated_triangles(fam, args.omega0, args.edge_length, cells))
    mesh = piece_mesh(fam, args.omega0, args.edge_length)
    if not args.piece:
        mesh = cell_mesh(mesh, tuple(args.cells))
    unit = "a"
    if args.a is not None:
        mesh = mesh.scaled(args.a, args.unit)
        unit = args.unit
    with target.staging():            # staged beside it, renamed over it only when complete
        write_mesh(mesh, target.stage, overwrite=True)
    what = "basic piece" if args.piece else f"{' x '.join(map(str, args.cells))} unit cell(s)"
    print(f"wrote {out}: {fam.name} omega0 = {mesh.omega0:g}, {what}, {len(mesh.vertices)} "
          f"vertices, {len(mesh.faces)} triangles; lengths in "
          f"{'units of a' if unit == 'a' else unit}"
          f" (a = {mesh.a:g}, c = {mesh.c:.6g}); face normals point into the "
          f"{fam.labyrinths[1]} labyrinth")
    return 0


def _cmd_cubic_surface(args):
    """``surface p|d|g``: the conventional cubic cell (or a block) of P, D or G."""
    from ..mesh import (DEFAULT_EDGE_LENGTH, cubic_cell_mesh, cubic_estimated_triangles,
                        write_mesh)

    surface = get_surface(args.family)
    if args.omega0 is not None:
        raise PhasefitError(f"the cubic {surface.name} surface has no omega0 (--omega0 is for "
                            f"the ss and ht families)")
    if args.piece:
        raise PhasefitError(f"--piece is for the ss and ht families; {surface.name} is written "
                            f"as its cubic cell or a block (--cells)")
    out, target = _checked_target(args)
    edge = DEFAULT_EDGE_LENGTH if args.edge_length is None else args.edge_length
    _check_size(cubic_estimated_triangles(surface.key, edge, math.prod(args.cells)))
    mesh = cubic_cell_mesh(surface.key, edge, tuple(args.cells))
    if args.a is not None:
        mesh = mesh.scaled(args.a, args.unit)
    with target.staging():            # staged beside it, renamed over it only when complete
        write_mesh(mesh, target.stage, overwrite=True)
    unit = "units of a" if mesh.length_unit == "a" else mesh.length_unit
    print(f"wrote {out}: {surface.long_name} ({surface.space_group}), "
          f"{' x '.join(map(str, args.cells))} cubic cell(s), {len(mesh.vertices)} vertices, "
          f"{len(mesh.faces)} triangles; lengths in {unit} (a = {mesh.a:g}); face normals "
          f"follow the Gauss map (one labyrinth)")
    return 0


def _cmd_render(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..mesh import render_cubic, render_member

    from ..report import OutputFile

    out = Path(args.out)
    surface = get_surface(args.family)
    if surface.key in CUBIC_SURFACES and args.omega0 is not None:
        raise PhasefitError(f"the cubic {surface.name} surface has no omega0 (--omega0 is for "
                            f"the ss and ht families)")
    if out.suffix.lower() != ".png":
        raise PhasefitError(f"{out}: the picture is written as PNG; use a .png file name")
    if surface.key in CUBIC_SURFACES:
        target = OutputFile(out, args.force).check()
        fig = render_cubic(surface.key)
        save_figure(fig, target, 120)
        plt.close(fig)
        print(f"wrote {out}: {surface.long_name} ({surface.space_group}), the cubic cell seen "
              f"obliquely and along [111]; lengths in units of a")
        return 0
    fam = get_family(args.family)
    if args.omega0 is None:
        raise PhasefitError(f"{fam.name} needs --omega0 (the family parameter)")
    target = OutputFile(out, args.force).check()
    fig = render_member(fam, args.omega0)
    save_figure(fig, target, 120)
    plt.close(fig)
    print(f"wrote {out}: {fam.name} omega0 = {args.omega0:g}, the piece in its prism and "
          f"2 x 2 x 1 unit cells seen along c; lengths in units of a")
    return 0


def register(sub, parser_class, family_help):
    """Add this module's commands to the subparsers ``sub``."""
    s = sub.add_parser("surface", help="exact triangle mesh of a member or of P, D, G "
                       "(STL, OBJ or PLY)")
    s.add_argument("family", help=family_help + "; or p, d, g (the cubic surfaces)")
    s.add_argument("--omega0", type=finite_float, default=None,
                   help=OMEGA0_HELP + " (ss and ht only)")
    s.add_argument("--a", type=ranged_float(A_RANGE[0], A_RANGE[1], "a cell length"),
                   help=f"cell length a, in [{A_RANGE[0]:g}, {A_RANGE[1]:g}] (in --unit; "
                   f"default: lengths in units of a)")
    s.add_argument("--unit", default="nm", help="unit of --a: nm (default) or A")
    s.add_argument("--cells", type=ranged_int(1, MAX_CELLS, "a number of cells"), nargs=3,
                   default=[1, 1, 1], metavar=("NX", "NY", "NZ"),
                   help=f"block of unit cells, each 1 to {MAX_CELLS} (default 1 1 1; the mesh "
                   f"must stay under the triangle limit)")
    s.add_argument("--piece", action="store_true", help="only the basic piece in its prism")
    s.add_argument("--edge-length", type=edge_length, default=None, dest="edge_length",
                   help="target triangle edge length in units of a (default 0.004)")
    s.add_argument("--out", required=True, help="output file: .stl, .obj or .ply")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=_cmd_surface)

    s = sub.add_parser("render", help="picture of the piece in its prism and of a block of "
                       "cells, or of the cubic cell of P, D, G")
    s.add_argument("family", help=family_help + "; or p, d, g (the cubic surfaces)")
    s.add_argument("--omega0", type=finite_float, default=None,
                   help=OMEGA0_HELP + " (ss and ht only)")
    s.add_argument("--out", required=True, help="output PNG file")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=_cmd_render)
