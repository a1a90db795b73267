"""Figures of an indexing (matplotlib imported inside the functions); each returns the Figure.

Lengths in nm, q in 1/nm.
"""

import numpy as np

__all__ = ["plot_indexing", "plot_profile", "plot_series"]


def _wrap(text, width=110):
    """A title that fits the figure: an undecided verdict names its rivals and runs long."""
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _fig(fig):
    import matplotlib.pyplot as plt

    return fig if fig is not None else plt.figure(figsize=(7, 5))


def plot_indexing(result, fig=None):
    """Observed against calculated peak positions of the best solution, hkl labelled.

    Top: q_obs against q_calc (the diagonal is exact agreement); bottom: the residuals in
    units of each peak's error. Unindexed peaks are marked on the q axis.
    """
    fig = _fig(fig)
    ix = result.indexing
    ax1, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    sol = ix.best
    if sol is None:
        ax1.set_title(_wrap(f"{ix.sample}: {ix.verdict}"))
        return fig
    ok = sol.indexed
    qc, qo, qe = sol.q_calc[ok], ix.q[ok], ix.q_err[ok]
    ax1.plot([0, ix.q.max() * 1.05], [0, ix.q.max() * 1.05], color="0.7", lw=1)
    ax1.errorbar(qc, qo, yerr=qe, fmt="o", ms=4)
    # Labels with the lattice's own indices: h k for 2D lattices, h for lamellar (the
    # trailing zeros of lattices.py's (h, k, 0) and (h, 0, 0) say nothing).
    for x, y, h in zip(qc, qo, sol.hkl[ok]):
        ax1.annotate(" ".join(map(str, h[:sol.lattice.dim])), (x, y), textcoords="offset points",
                     xytext=(4, -10), fontsize=7)
    for x in ix.q[~ok]:
        ax1.axhline(x, color="tab:red", lw=0.8, ls=":")
    ax1.set_ylabel("observed q (1/nm)")
    c = "" if sol.c is None else f", c = {sol.c:.6g} ± {sol.c_err:.2g} nm"
    ax1.set_title(f"{ix.sample}: {sol.lattice.name}, a = {sol.a:.6g} ± {sol.a_err:.2g} nm{c}"
                  f"\n{_wrap(ix.verdict)}", fontsize=8)
    ax2.axhline(0, color="0.7", lw=1)
    ax2.plot(qc, (qo - qc) / qe, "o", ms=4)
    ax2.set_xlabel("calculated q (1/nm)")
    ax2.set_ylabel("(obs - calc) / error")
    fig.tight_layout()
    return fig


def plot_profile(result, fig=None, top=3):
    """The profile with the fitted curve over it, the lines of the top candidates marked,
    and below it the residuals (I - fit) / sigma where peaks were fitted."""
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
        for x, width, kind in zip(f.q, f.fwhm, f.kind):
            if kind == "broad":                    # shaded over its rough FWHM
                ax.axvspan(x - width / 2, x + width / 2, color="0.9", zorder=0)
    colours = ("tab:blue", "tab:orange", "tab:purple")
    for k, sol in enumerate(ix.solutions[:top]):
        hkl, ql = sol.calculated_lines(t.q[-1])
        y = hi * 1.5 ** (k + 1)
        ax.plot(ql, np.full(len(ql), y), "|", ms=10, color=colours[k],
                label=f"{sol.lattice.name} lines (Δscore {sol.score - ix.best.score:.1f})")
        if k == 0:
            last = ix.q[-1] * 1.1 if len(ix.q) else t.q[-1]
            for h, x in zip(hkl[ql <= last], ql[ql <= last]):
                ax.annotate("".join(map(str, h[:sol.lattice.dim])), (x, y),
                            textcoords="offset points", xytext=(0, 6), fontsize=6, ha="center",
                            rotation=90)
    ax.set_ylim(lo / 2, hi * 1.5 ** (top + 3))
    ax.set_ylabel("I")
    ax.set_title(_wrap(f"{ix.sample}: fit (red), broad features (grey); {ix.verdict}"),
                 fontsize=8)
    ax.legend(fontsize=7, loc="lower left")
    ax_res.axhline(0, color="0.7", lw=1)
    ax_res.plot(t.q[fitted], ((t.I - curve) / t.sigma)[fitted], ".", ms=2, color="tab:red")
    ax_res.set_xlabel("q (1/nm)")
    ax_res.set_ylabel("(I - fit) / σ")
    fig.tight_layout()
    return fig


def plot_series(results, x=None, xlabel="file order", fig=None):
    """Lattice constants of the best solutions against the series position ``x``."""
    fig = _fig(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    x = np.arange(len(results)) if x is None else np.asarray(x, float)
    names = sorted({r.indexing.best.lattice.name for r in results if r.indexing.best})
    for name in names:
        sel = [i for i, r in enumerate(results)
               if r.indexing.best and r.indexing.best.lattice.name == name]
        b = [results[i].indexing.best for i in sel]
        ax1.errorbar(x[sel], [s.a for s in b], yerr=[s.a_err for s in b], fmt="o", ms=3,
                     label=name)
        if b[0].c is not None:
            ax2.errorbar(x[sel], [s.c for s in b], yerr=[s.c_err for s in b], fmt="o", ms=3,
                         label=name)
    und = [i for i, r in enumerate(results) if not r.indexing.decided]
    for i in und:
        ax1.axvline(x[i], color="0.85", lw=2, zorder=0)
    ax1.set_ylabel("a (nm)")
    ax2.set_ylabel("c (nm)")
    ax2.set_xlabel(xlabel)
    ax1.legend(fontsize=7)
    ax1.set_title("best lattice per sample (grey: undecided)", fontsize=8)
    fig.tight_layout()
    return fig
