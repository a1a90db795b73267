"""Branches of Fourier level-set CMC companions: arclength continuation and pinch crossings.

Continuation
------------
At fixed c/a the branch folds close to H = 0 (φ has an extremum, then H does), so it is
followed by pseudo-arclength in (φ, H a) together (:func:`follow_arc`): each step adds the
condition t_φ (φ − φ_p)/S_φ + t_H (H a − H_p a)/S_H = Δs along the secant (t_φ, t_H) of the last
two points, with H0 free (:func:`.fourier_solve.solve_cmc`), and the step length adapts to the
arc's turn (:func:`next_step`).

Across a pinch
--------------
Where a neck of the surface at a symmetry point narrows below :data:`NECK_LIMIT`, the arc
is taken across the pinch (:func:`.pinches.cross_neck`): the neck is cut, the problem solved
again at the same H, and the arc goes on along the branch of the new topology, which meets the
old one at the pinched surface. So the genus-4 branch of H'-T reaches the triangular mesh M1
(:func:`companion`).

Lengths in units of a; H·a in the labyrinth convention of :mod:`.fourier_problem`.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from ..levelsets import DEFAULT_WIDTH, FourierSeries, analyse_surface, topology_label
from .fourier_problem import CMCState, single_blas_thread, with_coefficients
from .fourier_solve import S_C, S_H, S_PHI, solve_cmc
from .pinches import cross_neck, narrowest_neck, neck_at

__all__ = ["NECK_LIMIT", "PATH_TERMS", "ARC_MIN_WIDTH", "Arc", "END_NO_CONVERGENCE",
           "BranchPoint", "classify_state", "cmc_branch", "follow_arc", "companion", "next_step",
           "no_convergence_message"]

#: A branch is taken across a pinch (:func:`.pinches.cross_neck`) once its narrowest neck is
#: thinner than this (units of a): closer to the pinch the quadrature needs ever narrower widths
#: (its tube, 6 widths, must fit inside the neck), so each step costs more.
NECK_LIMIT = 0.08

#: Gauss-Newton iterations allowed for one arclength step. Converged steps take 3-9; a step
#: that wanders off is stopped earlier still (see ``fourier_solve._wandered``), and a shorter
#: one is cheaper.
ARC_ITERATIONS = 15

#: The narrowest quadrature width an arclength step may need (units of a), its start and its
#: result. A predictor that extrapolates into a thin neck would otherwise have the start's
#: quadrature narrowed √2 by √2 down to :data:`phasefit.levelsets.MIN_WIDTH` (0.005 a: a grid
#: 64 times as fine, minutes per quadrature) for a step that then fails anyway. 0.01 a keeps
#: every neck wider than 6 × 0.01 = 0.06 a, less than :data:`NECK_LIMIT`, where the arc crosses
#: the pinch instead. Such a start is refused at once and the step is retaken from the last
#: point, then shorter.
ARC_MIN_WIDTH = DEFAULT_WIDTH / 2.0

#: Why a direction of the arc ended (:attr:`Arc.ends`).
END_RANGE, END_STEPS, END_UNTIL, END_FOLD = "range", "steps", "until", "fold"
END_NO_CONVERGENCE, END_PINCH, END_NO_START = "no convergence", "pinch", "no start"


class Arc(list):
    """The points of an arc (a list of :class:`BranchPoint`), with why each direction ended.

    Attributes
    ----------
    ends : dict
        Direction (−1.0 or +1.0 along the arclength) -> reason: :data:`END_RANGE` (H a left
        the range), :data:`END_STEPS` (the number of steps), :data:`END_UNTIL`,
        :data:`END_FOLD` (``stop_at_h_fold``), :data:`END_NO_CONVERGENCE` (a step did not
        converge even at ds/8, nor from a start whose quadrature fits :data:`ARC_MIN_WIDTH`),
        :data:`END_PINCH` (a pinch could not be crossed) or :data:`END_NO_START` (the first
        fixed-H step failed).
    """

    def __init__(self, points=(), ends=None):
        super().__init__(points)
        self.ends = dict(ends or {})


@dataclass
class BranchPoint:
    """One continuation step: the solved companion and its topology.

    Attributes
    ----------
    state : CMCState
    chi_per_cell : int or None
        Euler characteristic of the surface per primitive cell (marching-cubes mesh).
    label : str
        Topology type (:func:`phasefit.levelsets.topology_label`).
    side_plus_dim, side_minus_dim : int or None
        Connectivity dimensions of the second (plus) and first (minus) labyrinth.
    arclength : float
        Arclength from the minimal member in the scaled (φ/S_PHI, H a/S_H) plane, signed
        (a step across a pinch counts with its length in that plane).
    segment : int
        How many pinches the branch has crossed before this point
        (:func:`.pinches.cross_neck`); the points of one segment lie on one smooth branch.
    """

    state: CMCState
    chi_per_cell: object
    label: str
    side_plus_dim: object
    side_minus_dim: object
    arclength: float
    segment: int = 0


def classify_state(state, spacing=0.025):
    """χ per cell, side dimensions and label of a solved companion (voxels and mesh)."""
    s = analyse_surface(state.series, state.series.lattice(), spacing=spacing)
    chi = s.chi_mesh if s.consistent else None
    return chi, s.plus_dim, s.minus_dim, topology_label(state.series.group, chi, s.plus_dim,
                                                        s.minus_dim)


def _point(state, arclength, segment=0):
    chi, plus, minus, label = classify_state(state)
    return BranchPoint(state, chi, label, plus, minus, arclength, segment)


def _coefficients(state):
    return np.concatenate([[state.series.constant], state.series.coefficients])


@single_blas_thread
def cmc_branch(series, h_min, h_max, steps=40, ds=0.5, first_step=0.02, progress=None,
               width=DEFAULT_WIDTH, cell="fixed", stop_at_h_fold=False, neck_limit=NECK_LIMIT,
               until=None):
    """The companions from the minimal member in both directions of the arc.

    At fixed c/a (``cell="fixed"``, the arclength in (φ, H a)), or at the minimal member's
    φ with c/a free (``cell="constant_phi"``, the arclength in (c/a, H a)). Pinches are
    crossed onto the branch of the next topology (``neck_limit``, :func:`follow_arc`).

    Parameters
    ----------
    series : FourierSeries
        Level function of the minimal member (e.g. :func:`.fourier_problem.starting_series`).
    h_min, h_max : float
        Stop a direction when H a leaves [h_min, h_max] (h_min <= 0 <= h_max).
    steps : int
        At most this many steps in each direction.
    ds : float
        Largest arclength step in the scaled (φ/S_PHI, H a/S_H) plane (see
        :func:`follow_arc`).
    first_step : float
        |H a| of the first, fixed-H step that gives the secant.
    progress : callable, optional
        Called with each new BranchPoint.
    cell : {"fixed", "constant_phi"}
    neck_limit : float or None
        Cross a pinch where a neck gets thinner than this (see :func:`follow_arc`).
    until : callable, optional
        Called with a direction's points so far, from the minimal member outwards (the
        member included); that direction ends when it returns True.

    Returns
    -------
    Arc
        The BranchPoints ordered along the arc (from the h_min end to the h_max end), the
        minimal member included, and why each direction ended (:attr:`Arc.ends`). A
        direction ends early when a step fails to converge even at ds/8.
    """
    if not h_min <= 0.0 <= h_max:
        raise PhasefitError("the scan range must contain H = 0 (the minimal member)")
    zero = solve_cmc(series, h_times_a=0.0, width=width)
    free_cell = cell == "constant_phi"
    opts = dict(width=width, cell=cell, phi=zero.phi if free_cell else None)
    scale = S_C if free_cell else S_PHI

    def x(state):
        return state.c_over_a if free_cell else state.phi

    start = _point(zero, 0.0)
    if progress:
        progress(start)
    sides, ends = [], {}
    for sign in (-1.0, 1.0):
        limit = h_min if sign < 0 else h_max
        side = []
        if limit == 0.0:
            sides.append(side)
            ends[sign] = END_RANGE
            continue
        try:
            first = solve_cmc(zero.series, h_times_a=sign * min(first_step, abs(limit)), **opts)
        except PhasefitError:               # it ran into a singular (pinched) surface
            first = None
        if first is None or not first.solver_converged:
            sides.append(side)
            ends[sign] = END_NO_START
            continue
        length = sign * np.hypot((x(first) - x(zero)) / scale, first.h_times_a / S_H)
        side.append(_point(first, length))
        if progress:
            progress(side[-1])
        ends[sign] = END_UNTIL
        if until is None or not until([start] + side):
            arc = follow_arc(
                zero, first, h_min, h_max, steps=steps - 1, ds=ds, progress=progress,
                width=width, cell=cell, phi=opts["phi"], stop_at_h_fold=stop_at_h_fold,
                arclength=length, direction=sign, neck_limit=neck_limit,
                until=None if until is None else (lambda new: until([start] + side + new)))
            side += arc
            ends[sign] = arc.ends[sign]
        sides.append(side)
    return Arc(sides[0][::-1] + [start] + sides[1], ends)


@single_blas_thread
def follow_arc(prev, last, h_min, h_max, steps=40, ds=0.5, progress=None, width=DEFAULT_WIDTH,
               cell="fixed", phi=None, stop_at_h_fold=False, arclength=0.0, direction=1.0,
               neck_limit=NECK_LIMIT, segment=0, until=None):
    """Continue a branch by pseudo-arclength beyond ``last``, away from ``prev``.

    The two solved companions give the first secant, so a branch can be followed from any
    pair of neighbouring solutions (e.g. a mesh branch that does not contain a minimal member).
    Where a neck at a symmetry point narrows below ``neck_limit``, the arc is taken across the
    pinch (:func:`.pinches.cross_neck`) and goes on along the branch of the new topology, away from
    the pinch; the points after it carry the next ``segment`` number.

    Parameters
    ----------
    prev, last : CMCState
        Neighbouring companions on one branch (same terms; at one c/a for ``cell="fixed"``,
        at one φ for ``cell="constant_phi"``).
    h_min, h_max : float
        Stop when H a leaves [h_min, h_max].
    steps : int
        At most this many new points.
    ds : float
        Largest arclength step in the scaled (φ/S_PHI resp. c/a/S_C, H a/S_H) plane; steps
        are shortened where the arc bends (:func:`next_step`).
    progress : callable, optional
        Called with each new BranchPoint.
    cell : {"fixed", "constant_phi"}
    phi : float, optional
        The volume fraction held with ``cell="constant_phi"``.
    stop_at_h_fold : bool
        End where H a turns back.
    arclength : float
        Signed arclength of ``last``, carried on in the new points.
    direction : {1.0, -1.0}
        Sign of the arclength's increments.
    neck_limit : float or None
        Width (units of a) of a narrowing neck below which the arc crosses its pinch; None
        never crosses.
    segment : int
        Segment number of ``last``.
    until : callable, optional
        Called with the list of new points after each one; the arc ends when it returns True.

    Returns
    -------
    Arc
        The new BranchPoints in order; fewer than ``steps`` when H a left the range, a step
        failed to converge even at ds/8, or a pinch could not be crossed (:attr:`Arc.ends`
        ``[direction]`` says which).
    """
    free_cell = cell == "constant_phi"
    opts = dict(width=width, cell=cell, phi=phi)
    scale = S_C if free_cell else S_PHI

    def x(state):
        return state.c_over_a if free_cell else state.phi

    def secant(a, b):
        # from a to b in the scaled plane of the arclength
        return np.array([(x(b) - x(a)) / scale, (b.h_times_a - a.h_times_a) / S_H])

    def add(state):
        points.append(_point(state, length, segment))
        if progress:
            progress(points[-1])

    def first_step(a, b):
        # no longer than the given points' spacing at first: a fold may lie just beyond them
        return min(ds, max(ds / 4.0, float(np.linalg.norm(secant(a, b)))))

    def narrowing(a, b):
        neck = narrowest_neck(b.series)
        return (neck is not None and neck.width < neck_limit
                and neck_at(a.series, neck.site).width > neck.width)

    def arc_solve(start, condition):
        try:
            return solve_cmc(start, arclength=condition, max_iterations=ARC_ITERATIONS,
                             min_width=ARC_MIN_WIDTH, **opts)
        except PhasefitError:
            return None

    def far(last, new, step):
        # a step must land near the predicted point: a solve far off the arc (another
        # branch, or garbage past a topological transition) is refused
        return new is None or np.linalg.norm(secant(last, new)) > 2 * step

    points, length = Arc(), arclength
    end = END_STEPS
    step = first_step(prev, last)
    while True:
        if len(points) >= steps:
            break
        if not (h_min <= last.h_times_a <= h_max):
            end = END_RANGE
            break
        if not last.solver_converged:
            end = END_NO_START
            break
        if neck_limit is not None and narrowing(prev, last):
            try:
                back = -np.sign(last.h_times_a - prev.h_times_a)
                across, beyond = cross_neck(last, back, width=width, cell=cell, phi=phi)
            except PhasefitError:
                end = END_PINCH
                break
            segment += 1
            for a, b in ((last, across), (across, beyond)):
                length += direction * float(np.linalg.norm(secant(a, b)))
                add(b)
            prev, last = across, beyond
            step = first_step(prev, last)
            if until is not None and until(points):
                end = END_UNTIL
                break
            continue
        t = secant(prev, last)
        gap = np.linalg.norm(t)
        t /= gap
        guess = _coefficients(last) + (_coefficients(last) - _coefficients(prev)) * step / gap
        c_guess = last.c_over_a + (last.c_over_a - prev.c_over_a) * step / gap
        condition = (x(last), last.h_times_a, t[0], t[1], scale, S_H, step)
        new = arc_solve(with_coefficients(last.series, guess, c_guess if free_cell else None),
                        condition)
        if far(last, new, step):
            # The secant extrapolates the coefficients' drift along directions that barely
            # move the surface (measured, 36-term S'-S'': f at the site (½, ½, 0) 0.011 →
            # 0.026 in the guess, and the solve ran off to H a = −1.2), so the step is taken
            # once more from ``last`` itself before it is shortened.
            new = arc_solve(last.series, condition)
        if far(last, new, step) or not new.solver_converged:
            step /= 2.0
            if step < ds / 8.0:
                end = END_NO_CONVERGENCE
                break
            continue
        moved = secant(last, new)
        if _turn(t, moved) > 2.0 * TURN and step > ds / 4.0 * (1.0 + 1e-9):
            step = next_step(step, t, moved, ds)    # a fold inside the step: take it shorter
            continue
        length += direction * step
        turned = (new.h_times_a - last.h_times_a) * (last.h_times_a - prev.h_times_a) < 0
        step = next_step(step, t, moved, ds)
        prev, last = last, new
        add(new)
        if stop_at_h_fold and turned:
            end = END_FOLD
            break
        if until is not None and until(points):
            end = END_UNTIL
            break
    points.ends[direction] = end
    return points


#: Terms of the level function along the path of :func:`companion` (the result gets all).
PATH_TERMS = 16


@single_blas_thread
def companion(series, h_times_a, label, steps=60, ds=0.5, h_span=2.0, progress=None,
              width=DEFAULT_WIDTH, neck_limit=NECK_LIMIT, path_terms=PATH_TERMS):
    """The companion of a given topology at H a on the branch of a minimal member.

    The arc at fixed c/a is followed from the minimal member towards the sign of
    ``h_times_a`` (:func:`follow_arc`, across pinches) until two neighbouring points of type
    ``label`` bracket ``h_times_a``, or the arc on that type moves away from it (a pinch
    crossed short of ``h_times_a``): :func:`cmc_branch` in one direction. The companion is
    then solved at ``h_times_a`` from the nearest point of that type. This is how the meshes
    are reached: e.g. for H'-T at ω0 = 0.3 the genus-4 branch runs up in H a until T's tube
    on the 6-fold axis pinches, and the triangular mesh M1 runs back down from there.

    The path is followed with the first ``path_terms`` terms only, and the companion found
    there is extended by zeros and solved again with all of them. The path only has to
    reach the right branch, and with fewer terms its steps are cheaper and fail less: with
    24 terms, arclength steps near H·a = 0.13 on the ω0 = 0.3 branch kept failing and being
    retaken shorter, at minutes each; with 16 the whole path takes about 100 s.

    Parameters
    ----------
    series : FourierSeries
        Level function of the minimal member.
    h_times_a : float
        The wanted H·a (labyrinth convention).
    label : str
        The wanted topology type (:func:`phasefit.levelsets.topology_label`), e.g. ``"M1"``.
    steps : int
        At most this many arclength steps.
    ds : float
        Largest arclength step (:func:`follow_arc`).
    h_span : float
        The arc may run this far beyond 0 and ``h_times_a`` in H a.
    progress : callable, optional
        Called with each BranchPoint of the path.
    width, neck_limit
        As in :func:`follow_arc`.
    path_terms : int or None
        Terms along the path (None: all).

    Returns
    -------
    state : CMCState
        The companion, with all the terms of ``series``.
    path : list of BranchPoint
        The points followed, from the minimal member outwards (with ``path_terms`` terms).

    Raises
    ------
    PhasefitError
        If no point of that type reaches ``h_times_a`` within ``steps``.
    """
    h = float(h_times_a)
    n = len(series.terms) if path_terms is None else min(path_terms, len(series.terms))
    # the basis is ordered by |k|, so the first n terms are the n-term basis
    walk = FourierSeries(series.group, series.c_over_a, series.terms[:n],
                         series.coefficients[:n], series.constant)

    def bracket(run):
        # run: the points from the minimal member outwards
        for a, b in zip(run[:-1], run[1:]):
            if (a.label == b.label == label and a.segment == b.segment
                    and (a.state.h_times_a - h) * (b.state.h_times_a - h) <= 0):
                return a, b
        # on the wanted type but moving away from h (a pinch crossed short of it): the
        # companion lies back towards the pinch, close to the nearest point
        if len(run) >= 2 and run[-2].label == run[-1].label == label and \
                run[-2].segment == run[-1].segment and \
                abs(run[-1].state.h_times_a - h) > abs(run[-2].state.h_times_a - h):
            return (run[-2],)
        return None

    # one direction only: towards h (the positive one for h = 0)
    limits = (0.0, h + h_span) if h >= 0 else (h - h_span, 0.0)
    path = cmc_branch(walk, *limits, steps=steps, ds=ds, progress=progress, width=width,
                      neck_limit=neck_limit, until=lambda run: bracket(run) is not None)
    if h < 0:
        path = Arc(path[::-1], path.ends)
    found = bracket(path)
    if found is None:
        seen = ", ".join(sorted({p.label for p in path}))
        if END_NO_CONVERGENCE in path.ends.values():
            raise PhasefitError(no_convergence_message(path, ds, n))
        raise PhasefitError(f"no companion of type {label} reaches H·a = {h:+g} on this "
                            f"member's branch within {steps} steps (types met: {seen}; "
                            f"H·a {min(p.state.h_times_a for p in path):+.3f} to "
                            f"{max(p.state.h_times_a for p in path):+.3f})")
    near = min(found, key=lambda p: abs(p.state.h_times_a - h)).state.series
    start = FourierSeries(series.group, series.c_over_a, series.terms,
                          np.concatenate([near.coefficients,
                                          np.zeros(len(series.terms) - n)]), near.constant)
    state = solve_cmc(start, h_times_a=h, width=width)
    if classify_state(state)[3] != label:
        raise PhasefitError(f"the solve at H·a = {h:+g} left the {label} branch")
    return state, path


def no_convergence_message(arc, ds, terms):
    """The one-line refusal for an arc that ended because its steps did not converge.

    Parameters
    ----------
    arc : Arc
        With :data:`END_NO_CONVERGENCE` among its ends.
    ds : float
        The largest arclength step it was followed with.
    terms : int
        Fourier terms of its level function.
    """
    ended = [d for d, why in arc.ends.items() if why == END_NO_CONVERGENCE]
    # the outermost point in a direction that ended so (arclength signed by direction)
    beyond = [p for p in arc if any(p.arclength * d > 0 for d in ended)] or list(arc)
    outer = max(beyond, key=lambda p: abs(p.arclength))
    return (f"the arc did not converge within steps down to ds/8 = {ds / 8.0:g} beyond "
            f"H·a = {outer.state.h_times_a:+.4f} ({outer.label}; no start of such a step "
            f"needs a quadrature narrower than {ARC_MIN_WIDTH:g} a): try a smaller --ds "
            f"(e.g. {ds / 4.0:g}), more --terms (now {terms}), --label to cross a pinch, or "
            "--scan to see where the branch goes")


#: Turn of the arc's secant per step (radians) that the step control aims at.
TURN = np.radians(10.0)


def next_step(step, before, after, ds):
    """The arclength step after one that turned the secant from ``before`` to ``after``.

    Scaled so that the next step turns by about :data:`TURN`: short steps through a fold,
    where the branch bends sharply (and the dA/dV check needs its points), at most 1.5×
    longer on straight stretches; never above ``ds`` nor below ds/4. (:func:`follow_arc`
    also takes a step again, shorter, when it turned by more than 2·TURN.)
    """
    angle = _turn(before, after)
    factor = 1.5 if angle < TURN / 1.5 else TURN / angle
    return float(np.clip(step * factor, ds / 4.0, ds))


def _turn(before, after):
    cos = float(before @ after) / (np.linalg.norm(before) * np.linalg.norm(after))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))
