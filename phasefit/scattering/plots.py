"""Figures of an indexing (matplotlib imported inside the functions); each returns the Figure.

Lengths in nm, q in 1/nm. Every figure uses matplotlib's constrained layout (titles, labels
and legends kept inside the figure), plain tick numbers (no "+1.3e1" offset), and labels
placed so that they do not overlap one another (:func:`_place_without_overlap`).
"""

import numpy as np

from .results import SeriesPoint, series_point

__all__ = ["plot_indexing", "plot_profile", "plot_series", "value_with_error"]

#: Colour of the lines of the top candidates in the profile figure, best first.
CANDIDATE_COLOURS = ("tab:blue", "tab:orange", "tab:purple")
#: Colour of the observed q of an unindexed peak.
UNINDEXED_COLOUR = "tab:red"


def value_with_error(value, err, unit=""):
    """``"9.998 ± 0.013 nm"``: the error to two significant digits, the value to the same
    decimal place (so neither prints as a rounded zero: never "1.3000 ± 0.0000")."""
    unit = f" {unit}" if unit else ""
    if not (np.isfinite(err) and err > 0):
        return f"{value:.6g} ± {err:.2g}{unit}"
    decimals = max(0, 1 - int(np.floor(np.log10(err))))
    return f"{value:.{decimals}f} ± {err:.{decimals}f}{unit}"


def _short(name, limit=40):
    """A sample name as a figure shows it: at most ``limit`` characters (a long name would
    squeeze the panels to nothing; the file name and the JSON keep it whole)."""
    name = str(name)
    return name if len(name) <= limit else name[:limit - 1] + "…"


def _wrap(text, width=110):
    """A title that fits the figure: an undecided verdict names its rivals and runs long."""
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _fig(fig):
    """A new figure, or the caller's, with constrained layout (titles never clipped)."""
    import matplotlib.pyplot as plt

    fig = fig if fig is not None else plt.figure(figsize=(7, 5))
    fig.set_layout_engine("constrained")
    return fig


def _plain_numbers(*axes):
    """Tick labels as the numbers themselves: no offset ("+1.3e1") or factor on any axis."""
    for ax in axes:
        ax.ticklabel_format(useOffset=False, style="plain", axis="both")


def _overlaps(box, boxes):
    return any(box.overlaps(other) for other in boxes)


def _place_without_overlap(fig, texts, offsets, avoid=()):
    """Move each annotation of ``texts`` to the first of ``offsets`` (points, from its
    anchor) where it overlaps neither the texts placed before it nor the ``avoid`` boxes
    (display coordinates); a text with no free offset keeps the last one. Returns the texts'
    final bounding boxes (display coordinates)."""
    renderer = fig.canvas.get_renderer()
    placed = list(avoid)
    for text in texts:
        for offset in offsets:
            text.set_position(offset)
            box = text.get_window_extent(renderer).expanded(1.05, 1.1)
            if not _overlaps(box, placed):
                break
        placed.append(box)
    return placed[len(avoid):]


def plot_indexing(result, fig=None):
    """Observed against calculated peak positions of the best solution, hkl labelled.

    Top: q_obs against q_calc (the diagonal is exact agreement), each indexed peak labelled
    with its hkl (placed clear of the other labels); the observed q of an unindexed peak is a
    red dotted line. Bottom: the residuals in units of each peak's error.
    """
    fig = _fig(fig)
    ix = result.indexing
    ax1, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    sol = ix.best
    if sol is None:
        ax1.set_title(_wrap(f"{_short(ix.sample)}: {ix.verdict}"), fontsize=8)
        return fig
    ok = sol.indexed
    qc, qo, qe = sol.q_calc[ok], ix.q[ok], ix.q_err[ok]
    top = ix.q.max() * 1.05
    ax1.plot([0, top], [0, top], color="0.7", lw=1, label="q_obs = q_calc")
    ax1.errorbar(qc, qo, yerr=qe, fmt="o", ms=4, label="indexed peak (label: hkl)")
    for k, x in enumerate(ix.q[~ok]):
        ax1.axhline(x, color=UNINDEXED_COLOUR, lw=0.8, ls=":",
                    label="observed q of an unindexed peak" if k == 0 else None)
    # Labels with the lattice's own indices: h k for 2D lattices, h for lamellar (the
    # trailing zeros of lattices.py's (h, k, 0) and (h, 0, 0) say nothing).
    labels = [ax1.annotate(" ".join(map(str, h[:sol.lattice.dim])), (x, y),
                           textcoords="offset points", xytext=(4, -10), fontsize=7)
              for x, y, h in zip(qc, qo, sol.hkl[ok])]
    ax1.set_ylabel("observed q (1/nm)")
    c = "" if sol.c is None else f", c = {value_with_error(sol.c, sol.c_err, 'nm')}"
    ax1.set_title(f"{_short(ix.sample)}: {sol.lattice.name}, "
                  f"a = {value_with_error(sol.a, sol.a_err, 'nm')}"
                  f"{c}\n{_wrap(ix.verdict)}", fontsize=8)
    ax1.legend(fontsize=7, loc="upper left")
    ax2.axhline(0, color="0.7", lw=1)
    ax2.plot(qc, (qo - qc) / qe, "o", ms=4)
    ax2.set_xlabel("calculated q (1/nm)")
    ax2.set_ylabel("(obs - calc) / error")
    _plain_numbers(ax1, ax2)
    # Below-right and above-left of the point alternate along the diagonal, then further out:
    # close lines (111 and 200 of a tetragonal cell) get labels on opposite sides.
    fig.canvas.draw()
    markers = [ax1.transData.transform((x, y)) for x, y in zip(qc, qo)]
    from matplotlib.transforms import Bbox

    dots = [Bbox.from_bounds(u - 3, v - 3, 6, 6) for u, v in markers]
    _place_without_overlap(fig, labels, [(4, -10), (-16, 5), (6, -20), (-22, 14), (10, -30),
                                         (-28, 24)], avoid=dots)
    return fig


def plot_profile(result, fig=None, top=3):
    """The profile with the fitted curve over it, the lines of the top candidates marked,
    and below it the residuals (I - fit) / sigma where peaks were fitted.

    The best candidate's lines carry their hkl, rotated, stacked in up to three rows where
    neighbouring lines would put them on top of one another."""
    fig = _fig(fig)
    ax, ax_res = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    t, ix, f = result.task, result.indexing, result.fitted
    ax.errorbar(t.q, t.I, yerr=t.sigma, fmt="-", lw=0.8, color="k", elinewidth=0.3,
                label="profile")
    ax.set_yscale("log")
    pos = t.I[t.I > 0]
    lo, hi = (pos.min(), pos.max()) if len(pos) else (1e-3, 1)
    curve = f.curve if f is not None and f.curve is not None else np.full(len(t.q), np.nan)
    fitted = np.isfinite(curve)
    ax.plot(t.q, curve, color="tab:red", lw=1.0, label="fitted peaks + local background")
    if f is not None:
        broad = [(x, width) for x, width, kind in zip(f.q, f.fwhm, f.kind) if kind == "broad"]
        for k, (x, width) in enumerate(broad):          # shaded over its rough FWHM
            ax.axvspan(x - width / 2, x + width / 2, color="0.9", zorder=0,
                       label="broad feature (not indexed)" if k == 0 else None)
    labels = []
    shown = ix.solutions[:top]
    for k, sol in enumerate(shown):
        hkl, ql = sol.calculated_lines(t.q[-1])
        y = hi * 1.5 ** (len(shown) - k)       # the best row on top, its hkl above it
        ax.plot(ql, np.full(len(ql), y), "|", ms=10, color=CANDIDATE_COLOURS[k],
                label=f"{sol.lattice.name} lines (Δscore {sol.score - ix.best.score:.1f})")
        if k == 0:
            last = ix.q[-1] * 1.1 if len(ix.q) else t.q[-1]
            labels = [ax.annotate("".join(map(str, h[:sol.lattice.dim])), (x, y),
                                  textcoords="offset points", xytext=(0, 6), fontsize=6,
                                  ha="center", va="bottom", rotation=90)
                      for h, x in zip(hkl[ql <= last], ql[ql <= last])]
    ax.set_ylim(lo / 2, hi * 1.5 ** (top + 5))
    ax.set_ylabel("I")
    ax.set_title(_wrap(f"{_short(ix.sample)}: {ix.verdict}"), fontsize=8)
    ax.legend(fontsize=7, loc="lower left")
    ax_res.axhline(0, color="0.7", lw=1)
    ax_res.plot(t.q[fitted], ((t.I - curve) / t.sigma)[fitted], ".", ms=2, color="tab:red")
    ax_res.set_xlabel("q (1/nm)")
    ax_res.set_ylabel("(I - fit) / σ")
    ax_res.ticklabel_format(useOffset=False, axis="both")
    if labels:
        fig.canvas.draw()
        _place_without_overlap(fig, labels, [(0, 6), (0, 24), (0, 42)])
    return fig


def plot_series(results, x=None, xlabel="file order", fig=None):
    """Lattice constants of the best solutions against the series position ``x``.

    ``results`` are :class:`~.profile_series.Result` or their
    :class:`~.results.SeriesPoint` (the few numbers the figure needs). One colour per
    lattice in both panels (the c panel shows the lattices with a c); grey bands mark
    undecided samples. Without ``x`` (file order) each sample is a tick labelled with its
    name (up to 20 samples; beyond, integer positions); integer ``x`` values give integer
    ticks.
    """
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    points = [p if isinstance(p, SeriesPoint) else series_point(p) for p in results]
    fig = _fig(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    positions = x is None
    x = np.arange(len(points)) if positions else np.asarray(x, float)
    names = sorted({p.lattice for p in points if p.lattice is not None})
    colours = {name: f"C{i % 10}" for i, name in enumerate(names)}
    with_c = []
    for name in names:
        sel = [i for i, p in enumerate(points) if p.lattice == name]
        b = [points[i] for i in sel]
        ax1.errorbar(x[sel], [s.a for s in b], yerr=[s.a_err for s in b], fmt="o", ms=3,
                     color=colours[name], label=name)
        if b[0].c is not None:
            with_c.append(name)
            ax2.errorbar(x[sel], [s.c for s in b], yerr=[s.c_err for s in b], fmt="o", ms=3,
                         color=colours[name], label=name)
    und = [i for i, p in enumerate(points) if not p.decided]
    for ax in (ax1, ax2):
        for i in und:
            ax.axvline(x[i], color="0.85", lw=2, zorder=0)
    undecided = [Patch(color="0.85", label="undecided")] if und else []
    handles, _ = ax1.get_legend_handles_labels()
    ax1.legend(handles=handles + undecided, fontsize=7)
    if with_c:
        ax2.legend(fontsize=7)
    else:
        ax2.text(0.5, 0.5, "no best lattice with a c axis", transform=ax2.transAxes,
                 ha="center", va="center", fontsize=8, color="0.4")
    ax1.set_ylabel("a (nm)")
    ax2.set_ylabel("c (nm)")
    ax2.set_xlabel(xlabel)
    _plain_numbers(ax1, ax2)
    if positions and len(points) <= 20:
        ax2.set_xticks(x, [_short(p.sample, 20) for p in points],
                       rotation=30 if len(points) > 6 else 0, ha="right" if len(points) > 6
                       else "center", fontsize=7)
    elif positions or np.all(x == np.round(x)):
        ax2.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax1.set_title("best lattice per sample", fontsize=8)
    return fig
