"""Level-surface commands: ``topology`` (the three-term diagram, one point classified,
pictures of one surface per region) and ``series`` (Fourier level functions of the exact
surfaces and their error)."""

import math
from pathlib import Path

import numpy as np

from ..errors import PhasefitError
from .argument_types import OMEGA0_HELP, edge_length, finite_float, positive_int, ranged_float
from .output import print_json, save_figure

_DIM = {0: "pockets", 1: "channels", 2: "layers", 3: "labyrinth", None: "empty"}


#: Memory of ``series`` per triangle of the exact member's unit cell (bytes): every triangle
#: centre and normal in the 27 cells around the primitive cell, for the nearest-point search
#: (measured: 278 MB at --edge-length 0.01, 866 MB at 0.005 for ss at omega0 0.5).
SERIES_BYTES_PER_TRIANGLE = 27 * 72
#: The most memory ``series`` may plan to use (bytes).
SERIES_MAX_BYTES = 2 * 2 ** 30


def _check_series_size(fam, omega0, edge):
    """Refuse, before any allocation, a --edge-length whose meshes would not fit."""
    from ..mesh import estimated_triangles

    triangles = math.ceil(estimated_triangles(fam, omega0, edge, cells=1))
    need = triangles * SERIES_BYTES_PER_TRIANGLE                     # exact integers
    if need > SERIES_MAX_BYTES:
        # The count grows as 1/edge^2: the smallest edge length that fits (rounded up).
        fits = edge * math.sqrt(need / SERIES_MAX_BYTES)
        fits = math.ceil(fits * 10000) / 10000
        raise PhasefitError(f"--edge-length {edge:g} would need about {need / 2 ** 30:.3g} GiB "
                            f"({triangles} triangles per cell; limit "
                            f"{SERIES_MAX_BYTES / 2 ** 30:g} GiB); use --edge-length {fits:g} "
                            f"or larger")


def _png_target(name, force, option):
    from ..report import OutputFile

    return OutputFile(name, force, option).check()


def _cmd_topology(args):
    from ..levelsets import analyse_surface, classify, get_group, plot_diagram, three_term_series

    group = get_group(args.group)
    point = args.alpha is not None or args.beta is not None
    if point and (args.alpha is None or args.beta is None):
        raise PhasefitError("give both --alpha and --beta to classify one point")
    if not point and args.out is None and args.pictures is None:
        raise PhasefitError("give --out FILE.png for the diagram, --pictures FILE.png for one "
                            "surface per region, or --alpha A --beta B for one point")
    if args.json and not point:
        raise PhasefitError("--json needs --alpha and --beta (the diagram is a picture)")
    targets = {}
    for option, name in (("--out", args.out), ("--pictures", args.pictures)):
        if name is not None:
            if Path(name).suffix.lower() != ".png":
                raise PhasefitError(f"{name}: pictures are written as PNG; use a .png file name")
            targets[option] = _png_target(name, args.force, option)
    out = Path(args.out) if args.out is not None else None
    if point:
        c = classify(group, args.alpha, args.beta)
        if args.json:
            print_json(c.as_dict())
        else:
            print(f"{group.symbol}: t1 + {c.alpha:g} t2 = {c.beta:g} (plus side > {c.beta:g})")
            print(f"  label {c.label}; chi per primitive cell {c.chi_per_cell}; plus side "
                  f"{_DIM[c.side_plus_dim]} (dim {c.side_plus_dim}), minus side "
                  f"{_DIM[c.side_minus_dim]} (dim {c.side_minus_dim})  [critical values, "
                  "Morse theory]")
            if c.label not in ("none", "critical"):
                s = three_term_series(group, c.alpha, c.beta, 1.0)
                v = analyse_surface(s, s.lattice(), spacing=0.03)
                print(f"  voxel/mesh check (c/a = 1, grid {' x '.join(map(str, v.grid))}): chi "
                      f"{v.chi_mesh} (mesh), {v.chi_plus}/{v.chi_minus} (sides); dims "
                      f"{v.plus_dim}/{v.minus_dim}; phi_plus {v.phi_plus:.3f}; sigma "
                      f"{v.sigma:.3f} (S/V^(2/3) of one cell)")
    if args.out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = plot_diagram(group, alpha_max=args.alpha_max)
        save_figure(fig, targets["--out"], 120)
        plt.close(fig)
        if not args.json:
            print(f"wrote {out}: {group.symbol} topology diagram of t1 + alpha t2 = beta, "
                  f"0 <= alpha <= {args.alpha_max:g} (dimensionless)")
    if args.pictures is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..levelsets import render_regions

        fig = render_regions(group, c_over_a=args.c_over_a)
        save_figure(fig, targets["--pictures"], 110)
        plt.close(fig)
        if not args.json:
            print(f"wrote {args.pictures}: one {group.symbol} three-term surface per region "
                  f"in one primitive cell, c/a = {args.c_over_a:g}")
    return 0


def _cmd_series(args):
    from tqdm import tqdm

    from ..families import get_family
    from ..levelsets import (SeriesError, distance_to_level, exact_samples, fit_level_function,
                             plot_series_errors)

    fam = get_family(args.family)
    terms = sorted(set(args.terms))
    out = Path(args.out) if args.out is not None else None
    target = None
    if out is not None:
        if out.suffix.lower() != ".png":
            raise PhasefitError(f"{out}: the plot is written as PNG; use a .png file name")
        target = _png_target(out, args.force, "--out")
    if max(terms) > 200:
        raise PhasefitError("at most 200 Fourier terms")
    _check_series_size(fam, args.omega0, args.edge_length)
    s = exact_samples(fam, args.omega0, args.edge_length)
    rows = []
    for n in tqdm(terms, desc=f"{fam.name} series", unit="fit", disable=args.json):
        f = fit_level_function(s, n)
        dv = distance_to_level(f, s.vertices)
        dc = distance_to_level(f, s.points)
        rows.append(SeriesError(n, f.terms[-1].norm, float(max(dv.max(), dc.max())),
                                float((np.average(dc ** 2, weights=s.weights)) ** 0.5)))
    if args.json:
        print_json({"family": fam.key, "omega0": args.omega0, "c_over_a": s.c_over_a,
                    "rows": [{"terms": r.n_terms, "k_max_times_a": r.k_max,
                              "max_distance": r.max_distance, "rms_distance": r.rms_distance}
                             for r in rows]})
    else:
        print(f"{fam.name} omega0 = {args.omega0:g} (c/a = {s.c_over_a:.6g}): distance of the "
              f"exact surface points from the N-term level set f = 0, units of a")
        print("    N   |k|max*a   largest      RMS")
        for r in rows:
            print(f"  {r.n_terms:3d}   {r.k_max:7.2f}   {r.max_distance:9.2e}   "
                  f"{r.rms_distance:9.2e}")
    if out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = plot_series_errors(rows, title=f"{fam.name}, omega0 = {args.omega0:g}")
        save_figure(fig, target, 120)
        plt.close(fig)
        if not args.json:
            print(f"wrote {out}")
    return 0


def register(sub, parser_class, family_help):
    """Add this module's commands to the subparsers ``sub``."""
    s = sub.add_parser("topology", help="topology diagram of the three-term level surfaces "
                       "t1 + alpha t2 = beta (paper figure 8), or one point classified")
    s.add_argument("group", help="space group: p6mmm, P6/mmm, 191, p4mmm, P4/mmm or 123")
    s.add_argument("--alpha", type=finite_float, help="alpha = a2/a1")
    s.add_argument("--beta", type=finite_float, help="beta = -a0/a1")
    s.add_argument("--json", action="store_true", help="one point as JSON")
    s.add_argument("--out", help="write the diagram to this PNG file")
    s.add_argument("--alpha-max", type=ranged_float(0, 100, "alpha", low_open=True),
                   default=4.0, dest="alpha_max",
                   help="right edge of the diagram, in (0, 100] (default 4)")
    s.add_argument("--pictures", help="write one surface per region (figure 9) to this PNG")
    s.add_argument("--c-over-a", type=ranged_float(0.05, 20, "c/a"), default=0.8,
                   dest="c_over_a", help="c/a of the pictures, in [0.05, 20] (default 0.8; the "
                   "topology does not depend on it)")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=_cmd_topology)

    s = sub.add_parser("series", help="Fourier level functions of an exact member and their "
                       "error as the number of terms grows")
    s.add_argument("family", help=family_help)
    s.add_argument("--omega0", type=finite_float, required=True, help=OMEGA0_HELP)
    s.add_argument("--terms", type=positive_int, nargs="+", default=[3, 8, 16, 24, 32],
                   help="numbers of cosine terms (default 3 8 16 24 32)")
    s.add_argument("--edge-length", type=edge_length, default=0.01, dest="edge_length",
                   help="edge length of the exact piece mesh sampled, units of a, in (0, 0.5] "
                   "and coarse enough for 2 GiB (about 0.0032 and up; default 0.01)")
    s.add_argument("--json", action="store_true", help="the table as JSON")
    s.add_argument("--out", help="write the error plot to this PNG file")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=_cmd_series)
