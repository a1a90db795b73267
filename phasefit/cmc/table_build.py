"""Building the shipped CMC tables: branches on two meshes per ω0, sampled and extrapolated.

For each ω0 of the grid, :func:`branch_samples` follows the exact-mesh branch at fixed c/a
from the discrete minimal surface in both directions (pseudo-arclength, :func:`.mesh_newton.march`,
never rebasing, so that every point is a critical point of one discrete problem, as a single
solve of :func:`.mesh_solve.discrete_cmc` is), up to the first fold in H on each side (located
by :func:`.mesh_branch._locate`) or to where the continuation ends (a triangle turns over or
Newton fails: the fixed normal lines cannot follow the surface further, e.g. towards a pinch)
or to the build's arclength limit. This is done on the mesh of edge h and of 2h.
:func:`node_values` samples each branch at the table's normalised curvatures ξ by cubic
splines in arclength (the steps are ≤ 0.05 in arclength, so the spline error is far below the
mesh error) and extrapolates φ and σ in h² at fixed ξ.

:func:`build_cmc_table` starts from a grid uniform in logit ω0, solves a held-out ω0 at the
logit-midpoint of every gap the same way and compares the table without it; a gap that misses
the targets is halved (the midpoint becomes a node) and its halves checked in turn. The
measured errors per gap go into the table's header.

A build is resumable: each branch is written to a JSON file in the cache folder as soon as it
is done, and a later build reads it back instead of solving again.
"""

import datetime
import json
import time
from pathlib import Path

import numpy as np

from ..errors import PhasefitError
from .mesh_branch import _locate
from .mesh_newton import NoConvergence, arclength_weights, branch_start, march
from .mesh_problem import PieceProblem

__all__ = ["branch_samples", "cached_branch_samples", "node_values", "EDGE_KINDS",
           "EDGE_MARGIN", "S_LIMIT"]

#: How a side of the table ends: at the first fold in H (``"fold"``), short of where the
#: exact-mesh continuation ended on one of the two meshes (``"end"``), or at the build's
#: arclength limit (``"limit"``).
EDGE_KINDS = ("fold", "end", "limit")

#: Where a side has no fold, the table stops at this fraction of the smaller |H·a| the two
#: meshes reached, so that every tabled point has a solved neighbour beyond it.
EDGE_MARGIN = 0.95

#: The tables stop at |H·a| = H_CAP where no fold in H comes first: the exact-mesh
#: continuation on fixed normal lines ends irregularly in ω0 further out (measured: its reach
#: jumps by 0.1-0.4 in H·a between neighbouring ω0), and edges that follow it make the
#: interpolation in ω0 20-100 times worse than this smooth cap (leave-one-out over the H'-T
#: nodes: 1e-3 to 3e-2 in φ against 4e-5 to 8e-4).
H_CAP = 0.1

#: Branches are followed a little beyond the cap, so that the splines in arclength hold it.
_H_LIMIT = H_CAP + 0.03

#: Arclength limit of a build's branches, per direction (ds² = (dH·a)² + (dφ/0.02)² + <du²>/0.05²).
S_LIMIT = 2.5

#: Continuation steps: first, largest and smallest arclength step.
_STEP, _MAX_STEP, _MIN_STEP = 0.01, 0.05, 1e-4


def branch_samples(family, omega0, edge_length, s_limit=S_LIMIT, h_limit=_H_LIMIT):
    """The branch at the cell of one member on one mesh, as plain numbers.

    Parameters
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : float
        The minimal member; its c/a is kept.
    edge_length : float
        Target edge length of the piece mesh, units of a.
    s_limit, h_limit : float
        Stop a direction at this arclength or |H·a|.

    Returns
    -------
    dict
        ``family``, ``omega0``, ``c_over_a``, ``edge_length``, ``cpu_seconds`` and per
        direction (``"positive"``, ``"negative"`` of s) ``points`` ([s, H·a, φ, σ] per step,
        from s = 0 on, including the step beyond a fold), ``fold`` ([s, H·a, φ, σ] of the
        first fold in H, or None) and ``end`` (why the direction stopped).
    """
    start = time.process_time()
    prob = PieceProblem(family, omega0, edge_length)
    w = arclength_weights(prob)
    nv = prob.nv
    try:
        y0, tau0, _, _ = branch_start(prob, w)
    except NoConvergence as exc:
        raise PhasefitError(f"{prob.family} omega0 = {omega0:g}: no discrete minimal surface on "
                            f"the mesh of edge {edge_length:g} a ({exc})") from None
    first = [0.0, y0[nv] / 2.0, float(prob.phi(y0[:nv])), float(prob.sigma(y0[:nv]))]
    out = {"family": prob.family, "omega0": prob.omega0, "c_over_a": prob.member.c_over_a,
           "edge_length": prob.edge_length}
    for direction, side in ((1, "positive"), (-1, "negative")):
        prob.reset()
        points, fold, end = [first], None, None
        y_prev, t_prev, s_prev = y0, direction * tau0, 0.0
        gen = march(prob, y0, tau0, w, 0.0, direction, _STEP, _MAX_STEP, _MIN_STEP, h_limit,
                    100000, s_limit, rebase=False)
        while True:
            try:
                y, tau, s, _, _ = next(gen)
            except StopIteration as stop:
                end = stop.value
                break
            points.append([float(s), y[nv] / 2.0, float(prob.phi(y[:nv])),
                           float(prob.sigma(y[:nv]))])
            if np.sign(tau[nv]) != np.sign(t_prev[nv]):
                off, (u_f, lam_f, _) = _locate(prob, y_prev, t_prev, w, abs(s - s_prev), nv)
                fold = [s_prev + direction * off, lam_f / 2.0, float(prob.phi(u_f)),
                        float(prob.sigma(u_f))]
                end = "fold in H"
                break
            y_prev, t_prev, s_prev = y, tau, s
        out[side] = {"points": points, "fold": fold, "end": end}
    out["cpu_seconds"] = time.process_time() - start
    return out


def _cache_path(cache_dir, family, omega0, edge_length):
    return Path(cache_dir) / f"{family}_{omega0:.12f}_{edge_length:.5f}.json"


def cached_branch_samples(cache_dir, family, omega0, edge_length, s_limit=S_LIMIT):
    """:func:`branch_samples`, read from ``cache_dir`` if an earlier build wrote it there.

    Returns
    -------
    (dict, bool)
        The samples and whether they came from the cache.
    """
    path = _cache_path(cache_dir, family, omega0, edge_length)
    if path.exists():
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            data = {}                       # a damaged cache file is recomputed
        # a branch followed further (a larger |H·a| limit) serves as well
        if data.get("s_limit") == s_limit and data.get("h_limit", 2.0) >= _H_LIMIT:
            if "failed" in data:
                raise PhasefitError(data["failed"])
            return data, True
    try:
        data = branch_samples(family, omega0, edge_length, s_limit=s_limit)
    except PhasefitError as exc:
        data = {"failed": str(exc)}         # remembered, so that a resumed build skips it
    data["s_limit"], data["h_limit"] = s_limit, _H_LIMIT
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data), encoding="utf-8")
    tmp.replace(path)
    if "failed" in data:
        raise PhasefitError(data["failed"])
    return data, False


def node_values(fine, coarse, xi, margin=EDGE_MARGIN, h_cap=H_CAP):
    """Table values at one ω0 from the branches on the meshes h (``fine``) and 2h.

    Parameters
    ----------
    fine, coarse : dict
        :func:`branch_samples` at edge h and 2h.
    xi : (M,) ndarray
        Normalised curvatures in [0, 1]; the node ξ lies at H·a = E·(2ξ − ξ²) with E the
        side's edge (so ξ ≈ H/(2E) near H = 0, and 1 − ξ = √(1 − H/E) at a fold, where φ and
        σ are smooth in ξ although not in H).
    margin : float
        Where a side has no fold on both meshes, E = margin times the smaller |H·a| reached.
    h_cap : float
        |E| is at most this: a side whose fold lies beyond it, or that reaches beyond it,
        ends at ±h_cap (kind ``"limit"``).

    Returns
    -------
    dict
        Per H side (``"lo"``, ``"hi"``): ``edge`` (H·a of the side's end: the h²-extrapolated
        fold, or the margin's fraction of the reach), ``kind`` (one of :data:`EDGE_KINDS`),
        and arrays over ``xi``: ``h_times_a``, ``phi``, ``sigma`` (h²-extrapolated at fixed
        ξ), ``phi_fine``, ``sigma_fine`` (mesh h) and ``phi_error``, ``sigma_error``
        (|x(h) − x(2h)|/3, the Richardson estimate of the fine mesh's error).

    Raises
    ------
    PhasefitError
        If a branch does not cross H = 0 (at the c/a maximum of the family, where the
        fixed-c/a branch touches H = 0 at a fold).

    Notes
    -----
    On each mesh φ, σ and H·a are cubic splines in arclength through the continuation's
    steps (at most 0.05 apart, plus the located fold), and the node's H·a is found on the
    monotone stretch between s = 0 and the side's end. At a fold each mesh's ξ is taken
    relative to its own fold, so that ξ = 1 is the fold on both and the extrapolation at
    fixed ξ gives the fold's φ and σ.
    """
    xi = np.asarray(xi, float)
    g = 2.0 * xi - xi * xi
    meshes = [_mesh_branch(samples) for samples in (fine, coarse)]
    out = {}
    for hs in ("lo", "hi"):
        ends = [m["ends"][hs] for m in meshes]
        kinds = [k for _, k in ends]
        reach = [p[1] for p, _ in ends]
        sign = -1.0 if hs == "lo" else 1.0
        if kinds == ["fold", "fold"] and max(abs(r) for r in reach) <= h_cap:
            edges = reach
            edge, kind = reach[0] + (reach[0] - reach[1]) / 3.0, "fold"
        elif min(margin * abs(r) if k != "fold" else abs(r) for r, k in zip(reach, kinds)) >= h_cap:
            edge, kind = sign * h_cap, "limit"
            edges = [edge, edge]
        else:
            edge = sign * margin * min(abs(r) for r in reach)
            edges = [edge, edge]
            kind = "end"
        vals = [_sample_side(m, hs, e, g, kind == "fold") for m, e in zip(meshes, edges)]
        f, c = vals
        out[hs] = {"edge": float(edge), "kind": kind, "h_times_a": edge * g,
                   "phi": f[:, 0] + (f[:, 0] - c[:, 0]) / 3.0,
                   "sigma": f[:, 1] + (f[:, 1] - c[:, 1]) / 3.0,
                   "phi_fine": f[:, 0], "sigma_fine": f[:, 1],
                   "phi_error": np.abs(f[:, 0] - c[:, 0]) / 3.0,
                   "sigma_error": np.abs(f[:, 1] - c[:, 1]) / 3.0}
    return out


def _mesh_branch(samples):
    """One mesh's branch through s = 0 as splines in arclength, and each H side's end."""
    from scipy.interpolate import CubicSpline

    neg = np.array(samples["negative"]["points"])[1:][::-1]
    pos = np.array(samples["positive"]["points"])
    pts = [neg, pos] if len(neg) else [pos]
    ends = {}
    for side in ("positive", "negative"):
        d = samples[side]
        if d["fold"] is not None:
            ends[side] = (np.array(d["fold"]), "fold")
            pts.append(np.array(d["fold"])[None, :])
        else:
            ends[side] = (np.array(d["points"][-1]),
                          "limit" if str(d["end"]).startswith("|s|") else "end")
    pts = np.vstack(pts)
    pts = pts[np.argsort(pts[:, 0])]
    pts = pts[np.concatenate([[True], np.diff(pts[:, 0]) > 1e-6])]
    h_pos, h_neg = ends["positive"][0][1], ends["negative"][0][1]
    if not h_pos * h_neg < 0:
        raise PhasefitError(f"{samples['family']} omega0 = {samples['omega0']:g}: the branch "
                            f"does not cross H = 0 (near the c/a maximum it touches H = 0 at "
                            f"a fold)")
    direction = {"hi": "positive", "lo": "negative"} if h_pos > 0 else {
        "hi": "negative", "lo": "positive"}
    s, h, phi, sig = pts.T
    return {"splines": tuple(CubicSpline(s, v) for v in (h, phi, sig)),
            "ends": {hs: ends[direction[hs]] for hs in ("lo", "hi")},
            "s_range": (s[0], s[-1])}


#: How far (in arclength) beyond s = 0 into the other side the root search of a side may look:
#: the discrete minimal surface has H·a = O(h²), not 0, so H = 0 lies slightly off s = 0.
_ROOT_OVERLAP = 0.05


def _sample_side(mesh, hs, edge, g, at_fold):
    """(φ, σ) at H·a = edge·g on one side of one mesh's branch."""
    from scipy.optimize import brentq

    fh, fp, fs = mesh["splines"]
    p_end, _ = mesh["ends"][hs]
    s_end = p_end[0]
    direction = np.sign(s_end)
    a, b = sorted((-direction * _ROOT_OVERLAP, s_end))
    a, b = max(a, mesh["s_range"][0]), min(b, mesh["s_range"][1])
    rows = []
    for gj in g:
        if at_fold and gj == 1.0:
            rows.append((p_end[2], p_end[3]))
            continue
        root = brentq(lambda x: float(fh(x)) - edge * gj, a, b, xtol=1e-14)
        rows.append((float(fp(root)), float(fs(root))))
    return np.array(rows)


#: The ω0 ranges of the shipped tables: the right branch of each family, from a little
#: above the c/a maximum (ω0 = 0.517 for S'-S'', 0.419 for H'-T; there the fixed-c/a branch
#: touches H = 0 at a fold, so the lower side's fold line runs into H = 0) to ω0 = 0.95.
TABLE_RANGES = {"ss": (0.6, 0.95), "ht": (0.47, 0.95)}

#: ω0 nodes of a first build per family (uniform in logit ω0); the held-out check adds the
#: midpoints of the gaps where it fails.
FIRST_NODES = 5

#: The normalised-curvature nodes ξ of every ω0 (both sides).
XI_NODES = np.linspace(0.0, 1.0, 13)

#: Accuracy targets of the table at held-out points: |Δφ| and |Δσ|/σ.
TABLE_PHI_TARGET, TABLE_SIGMA_REL_TARGET = 2e-5, 1e-5

#: Edge length (units of a) of the finer mesh; the coarser one is twice it.
TABLE_EDGE_LENGTH = 0.007


def _logit(w):
    return np.log(w) - np.log1p(-w)


def _expit(x):
    return 1.0 / (1.0 + np.exp(-x))


def omega0_grid(family, nodes=FIRST_NODES):
    """The first-build ω0 nodes of a family: uniform in logit ω0 over :data:`TABLE_RANGES`."""
    lo, hi = TABLE_RANGES[family]
    grid = _expit(np.linspace(_logit(lo), _logit(hi), nodes))
    grid[0], grid[-1] = lo, hi
    return grid


def table_from_nodes(family, nodes, xi=XI_NODES, provenance=None):
    """A :class:`.tables.CMCTable` from per-ω0 :func:`node_values` (dict ω0 -> values).

    At ξ = 0 (H = 0) the rows hold the exact minimal member's φ and σ (the h² extrapolation
    there agrees with them to the mesh's O(h⁴), measured ≤ 1e-6 in φ)."""
    from ..minimal import compute_member
    from .tables import SIDES, CMCTable

    omegas = np.array(sorted(nodes))
    members = [compute_member(family, w) for w in omegas]
    values, edges, kinds = {}, {}, {}
    for s, _ in SIDES:
        block = {k: np.array([nodes[w][s][k] for w in omegas]) for k in
                 ("h_times_a", "phi", "sigma", "phi_fine", "sigma_fine", "phi_error",
                  "sigma_error")}
        block["phi"][:, 0] = [m.phi for m in members]
        block["sigma"][:, 0] = [m.sigma for m in members]
        block["h_times_a"][:, 0] = 0.0
        values[s] = block
        edges[s] = np.array([nodes[w][s]["edge"] for w in omegas])
        kinds[s] = tuple(nodes[w][s]["kind"] for w in omegas)
    return CMCTable(family=family, omega0=omegas,
                    c_over_a=np.array([m.c_over_a for m in members]), xi=np.asarray(xi, float),
                    edges=edges, edge_kinds=kinds, values=values, provenance=provenance or {})


def _compare(table, w, values):
    """Largest |Δφ| and |Δσ|/σ of ``table`` against one held-out ω0's :func:`node_values`,
    over its nodes inside the table's region, and how far (in H·a) the table's edges reach
    beyond the held-out ω0's own (> 0: the table claims companions past a fold or end)."""
    lo, hi = table.fold_h_times_a(w)
    dphi = dsig = 0.0
    for s in ("lo", "hi"):
        v = values[s]
        h = v["h_times_a"][1:]
        inside = (h >= lo) & (h <= hi)
        if np.any(inside):
            dphi = max(dphi, float(np.max(np.abs(table.phi(w, h[inside]) - v["phi"][1:][inside]))))
            dsig = max(dsig, float(np.max(np.abs(table.sigma(w, h[inside])
                                                 / v["sigma"][1:][inside] - 1))))
    overreach = max(values["lo"]["edge"] - lo, hi - values["hi"]["edge"])
    return dphi, dsig, float(overreach), float(max(abs(values["lo"]["edge"] - lo),
                                                   abs(values["hi"]["edge"] - hi)))


#: A held-out ω0 fails when the table's edge lies beyond its own by more than this (H·a).
OVERREACH_TOLERANCE = 2e-3


def build_cmc_table(family, cache_dir, nodes=FIRST_NODES, refine_rounds=2,
                    edge_length=TABLE_EDGE_LENGTH, progress=None, solve_heldout=True):
    """Build (or continue building) the CMC table of one family.

    Parameters
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    cache_dir : path
        Folder for the per-branch results; a build that stopped continues from what it holds.
    nodes : int
        ω0 nodes of the first grid (uniform in logit ω0 over :data:`TABLE_RANGES`).
    refine_rounds : int
        How many times the gaps whose held-out ω0 misses a target are halved.
    edge_length : float
        The finer mesh's edge length (units of a); the coarser is twice it.
    progress : callable, optional
        Called with (done, total, cached) after each branch.
    solve_heldout : bool
        Solve the held-out ω0 that the cache does not hold (default); with False, they are
        reported as unsolved (a table from a partial build, its accuracy from fewer gaps).

    Returns
    -------
    (CMCTable, list of dict)
        The table, with the measured held-out accuracy in its provenance, and one record per
        gap of the final grid: the held-out ω0 (the gap's logit-midpoint, solved afresh on
        both meshes like a node), ``phi_error``, ``sigma_rel_error`` (the table without it
        against its values at its own nodes inside the region) and ``overreach``.

    Notes
    -----
    The held-out ω0 of a failing gap becomes a node (its branches are already solved), and
    the two halves are checked at their own midpoints, up to ``refine_rounds`` times. A gap
    fails when |Δφ| > :data:`TABLE_PHI_TARGET`, |Δσ|/σ > :data:`TABLE_SIGMA_REL_TARGET` or the
    table's edge reaches more than :data:`OVERREACH_TOLERANCE` beyond the held-out ω0's own.
    """
    from .._version import __version__
    from ..families import get_family

    fam = get_family(family)
    key = fam.key
    cpu, count = [0.0], [0]
    first = omega0_grid(key, nodes)
    total = [2 * (2 * len(first) - 1)]

    def solve_node(w):
        pair = []
        for h in (edge_length, 2.0 * edge_length):
            try:
                d, cached = cached_branch_samples(cache_dir, key, float(w), h)
            finally:                            # a failed solve counts as done too
                count[0] += 1
            cpu[0] += d["cpu_seconds"]
            pair.append(d)
            if progress is not None:
                progress(count[0], total[0], cached)
        return node_values(pair[0], pair[1], XI_NODES)

    node_data = {float(w): solve_node(w) for w in first}
    table = table_from_nodes(key, node_data)
    gaps = [(float(a), float(b)) for a, b in zip(first[:-1], first[1:])]
    records = []
    for round_ in range(refine_rounds + 1):
        next_gaps = []
        for a, b in gaps:
            w = float(_expit(0.5 * (_logit(a) + _logit(b))))
            try:
                if not solve_heldout and not all(
                        _cache_path(cache_dir, key, w, h).exists()
                        for h in (edge_length, 2.0 * edge_length)):
                    raise PhasefitError("not solved in this build (solve_heldout=False)")
                values = solve_node(w)
            except PhasefitError as exc:        # e.g. no discrete minimal surface on a mesh
                records.append({"omega0": w, "unsolved": str(exc)})
                continue
            dphi, dsig, over, _ = _compare(table, w, values)
            good = dphi <= TABLE_PHI_TARGET and dsig <= TABLE_SIGMA_REL_TARGET and (
                over <= OVERREACH_TOLERANCE)
            if good or round_ == refine_rounds:
                records.append({"omega0": w, "phi_error": dphi, "sigma_rel_error": dsig,
                                "overreach": over, "values": values})
            else:
                node_data[w] = values
                next_gaps += [(a, w), (w, b)]
        if not next_gaps:
            break
        total[0] += 2 * len(next_gaps)           # two meshes per new midpoint
        table = table_from_nodes(key, node_data)
        gaps = next_gaps
    # every record against the final table (a later node may have changed its gap's spline)
    unsolved = [r for r in records if "unsolved" in r]
    records = [r for r in records if "unsolved" not in r]
    for r in records:
        (r["phi_error"], r["sigma_rel_error"], r["overreach"],
         r["edge_error"]) = _compare(table, r["omega0"], r.pop("values"))
    rich = max(float(np.max(table.values[s]["phi_error"])) for s in ("lo", "hi"))
    rich_s = max(float(np.max(table.values[s]["sigma_error"] / table.values[s]["sigma"]))
                 for s in ("lo", "hi"))
    provenance = {
        "family": key, "family_name": fam.name,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "method": ("exact-mesh CMC branches at fixed c/a (pseudo-arclength, no rebasing) on "
                   f"piece meshes of edge {edge_length:g} a and {2 * edge_length:g} a, sampled "
                   "by cubic splines in arclength, h^2 extrapolation at fixed xi; H = 0 rows "
                   "from the exact minimal member"),
        "edge_lengths": [edge_length, 2 * edge_length],
        "omega0_min": float(table.omega0[0]), "omega0_max": float(table.omega0[-1]),
        "omega0_nodes": len(table.omega0),
        "omega0_grid": (f"{nodes} points uniform in logit(omega0); a gap whose held-out "
                        f"midpoint missed a target halved (up to {refine_rounds} times)"),
        "xi_nodes": len(XI_NODES),
        "coordinates": ("per side (H < 0, H > 0) with edge E(omega0): h_times_a = "
                        "E*(2 xi - xi^2), xi in [0, 1]"),
        "interpolation": ("bicubic interpolating spline (RectBivariateSpline) of phi - phi0 "
                          "and sigma/sigma0 - 1 in (logit omega0, xi); edges E by a monotone "
                          "cubic (PCHIP) in logit omega0; phi0, sigma0 from the minimal "
                          "tables"),
        "edge_margin": EDGE_MARGIN, "s_limit": S_LIMIT,
        "phi_accuracy": max((r["phi_error"] for r in records), default=None),
        "sigma_rel_accuracy": max((r["sigma_rel_error"] for r in records), default=None),
        "edge_overreach_max": max((r["overreach"] for r in records), default=None),
        "edge_accuracy": max((r["edge_error"] for r in records), default=None),
        "phi_target": TABLE_PHI_TARGET, "sigma_rel_target": TABLE_SIGMA_REL_TARGET,
        "accuracy_method": (f"largest |table - fresh solve| over {len(records)} held-out "
                            f"omega0 (the logit-midpoint of every gap, its branches solved "
                            f"like a node's), at its {2 * (len(XI_NODES) - 1)} nodes inside "
                            f"the region"),
        "heldout": [[r["omega0"], r["phi_error"], r["sigma_rel_error"], r["edge_error"]]
                    for r in sorted(records, key=lambda r: r["omega0"])],
        "heldout_columns": ["omega0", "phi_error", "sigma_rel_error", "edge_error"],
        "heldout_unsolved": [[r["omega0"], r["unsolved"]] for r in unsolved],
        "richardson_phi_error_max": rich, "richardson_sigma_rel_error_max": rich_s,
        "build_cpu_seconds": round(cpu[0], 1),
        "sign_convention": "H*a > 0 when the mean-curvature vector points into the "
                           "second-listed labyrinth; phi of the second-listed labyrinth",
        "phasefit_version": __version__,
        "units": "dimensionless (H times a, phi, sigma = S/V^(2/3))",
    }
    table = table_from_nodes(key, node_data, provenance=provenance)
    return table, records
