"""Posterior plots of an assessment. Each function takes an optional ``fig`` and returns it.

matplotlib (and corner) are imported inside the functions, so the numerical modules never
load them.
"""

import numpy as np

from ..families import FAMILIES, get_family
from ..inference import MODES, Observation
from ..minimal import load_table

__all__ = ["plot_plane", "plot_omega0_modes", "plot_corner", "plot_trace"]




def _figure(fig, **kwargs):
    import matplotlib.pyplot as plt

    return fig if fig is not None else plt.figure(**kwargs)


def _curves(keys):
    """Every family curve in the (φ_apolar, c/a) plane: (family, branch, labyrinth, x, y)."""
    out = []
    for key in keys:
        fam = get_family(key)
        table = load_table(key)
        # The whole range the model uses (the table's), dense in logit ω0 toward both ends.
        u = np.linspace(np.log(table.omega0[0] / (1 - table.omega0[0])),
                        np.log(table.omega0[-1] / (1 - table.omega0[-1])), 3000)
        w = np.clip(1 / (1 + np.exp(-u)), table.omega0[0], table.omega0[-1])
        ratio, phi = table.spline("c_over_a")(w), table.spline("phi")(w)
        peak = int(np.argmax(ratio))
        for lab, x in (("second", phi), ("first", 1 - phi)):
            name = fam.labyrinths[1 if lab == "second" else 0]
            out.append((key, "left", lab, name, x[:peak + 1], ratio[:peak + 1]))
            out.append((key, "right", lab, name, x[peak:], ratio[peak:]))
    return out


_COLORS = {("ss", "second"): "C0", ("ss", "first"): "C9", ("ht", "second"): "C3",
           ("ht", "first"): "C1"}


def plot_plane(assessment, fig=None):
    """The (φ_apolar, c/a) plane around the measurement.

    Main panel: zoomed on the measurement (±4σ, or out to the nearest curve when none comes
    that close), with its 1σ and 2σ ellipses and only the curves of the sample's families
    that enter the panel, each labelled on the curve (family, branch, apolar labyrinth).
    Side panel: the whole plane with every curve and the zoom window.
    """
    from matplotlib.patches import Ellipse, Rectangle

    s = assessment.sample
    # One measured point, or with cells from the peaks one per family (its own cell).
    points = []
    for fam_key in (s.families if s.peak_cells else (None,)):
        one = s if fam_key is None else s.for_family(fam_key)
        r, r_err = Observation(one.a, one.a_err, one.c, one.c_err, one.ac_corr,
                               s.phi_apolar, s.phi_err).c_over_a
        label = (f"{s.sample} measured" if fam_key is None else
                 f"{s.sample}, peaks as {s.peak_cells[fam_key]['lattice']}")
        points.append((label, s.phi_apolar, r, s.phi_err, r_err))
    curves = _curves(s.families)
    dmin = [min(float(np.min(np.hypot((x - x0) / sx, (y - y0) / sy)))
                for _, x0, y0, sx, sy in points) for *_, x, y in curves]
    half = max(4.0, 1.2 * min(dmin))                     # half-width in standard errors
    xlim = (min(p[1] - half * p[3] for p in points), max(p[1] + half * p[3] for p in points))
    ylim = (min(p[2] - half * p[4] for p in points), max(p[2] + half * p[4] for p in points))
    if len(points) > 1:                 # the points far apart: keep them off the frame
        pad = 0.08 * (ylim[1] - ylim[0])
        ylim = (ylim[0] - pad, ylim[1] + pad)

    fig = _figure(fig, figsize=(10, 6))
    ax, inset = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 1.2]})
    for label, x0, y0, sx, sy in points:
        for k, alpha in ((2, 0.15), (1, 0.35)):
            ax.add_patch(Ellipse((x0, y0), 2 * k * sx, 2 * k * sy, color="k", alpha=alpha,
                                 lw=0))
        ax.plot(x0, y0, "k+", ms=14, mew=1.5)
        ax.annotate(f"{label}\n(1σ, 2σ)", (x0, y0), xytext=(6, -18),
                    textcoords="offset points", fontsize=8)
    y_top = max(p[2] + 3 * p[4] for p in points)
    shown = 0
    for (key, branch, lab, name, x, y), d in zip(curves, dmin):
        if d > half * np.sqrt(2):
            continue
        inside = (x >= xlim[0]) & (x <= xlim[1]) & (y >= ylim[0]) & (y <= ylim[1])
        if not inside.any():
            continue
        shown += 1
        color, ls = _COLORS[(key, lab)], "-" if branch == "left" else "--"
        ax.plot(x, y, color=color, ls=ls, lw=1.6)
        # Label on the curve, at an inside point 60 % of the way along the visible stretch
        # (curves crossing the panel at the same place then get different label positions).
        idx = np.nonzero(inside)[0]
        i = idx[int((0.25 + 0.35 * (shown % 2)) * (len(idx) - 1))]
        j = min(i + 1, len(x) - 1)
        dx, dy = (x[j] - x[i]) / (xlim[1] - xlim[0]), (y[j] - y[i]) / (ylim[1] - ylim[0])
        angle = np.degrees(np.arctan2(dy, dx)) if (dx or dy) else 0.0
        angle = angle - 180 if angle > 90 else angle + 180 if angle < -90 else angle
        ax.text(x[i], y[i], f"{get_family(key).name} {branch}, apolar {name}", color=color,
                fontsize=8, rotation=angle, rotation_mode="anchor", ha="center", va="bottom",
                transform_rotates_text=True,
                bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.7))
    if shown == 0:
        ax.text(0.5, 0.9, "no family curve within reach", transform=ax.transAxes,
                ha="center", fontsize=9)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel(r"$\phi_\mathrm{apolar}$ (dimensionless)")
    ax.set_ylabel("c/a (dimensionless)")
    ax.set_title(f"sample {s.sample}: the measurement and the family curves near it\n"
                 f"(solid: left branch, dashed: right branch; panel ±{half:.0f} standard errors)",
                 fontsize=10)
    ax.grid(alpha=0.3)

    for key, branch, lab, name, x, y in _curves(FAMILIES):
        color = _COLORS[(key, lab)] if key in s.families else "0.8"
        inset.plot(x, y, color=color, lw=0.7, ls="-" if branch == "left" else "--")
    inset.add_patch(Rectangle((xlim[0], ylim[0]), xlim[1] - xlim[0], ylim[1] - ylim[0],
                              fill=False, ec="k", lw=0.8))
    for _, x0, y0, _, _ in points:
        inset.plot(x0, y0, "k+", ms=6)
    inset.set_xlim(0, 1)
    inset.set_ylim(0, max(1.0, y_top))
    inset.set_aspect("equal")
    inset.tick_params(labelsize=7)
    inset.set_xlabel(r"$\phi_\mathrm{apolar}$", fontsize=8)
    inset.set_ylabel("c/a", fontsize=8)
    inset.set_title("whole plane (box: left panel;\ngrey: families without this symmetry)",
                    fontsize=8)
    fig.tight_layout()
    return fig


def plot_omega0_modes(result, sample_id, fig=None):
    """ω0 posterior per mode: MCMC histograms against the exact grid densities."""
    fig = _figure(fig, figsize=(7, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    fam = get_family(result.family)
    d, grid = result.draws, result.grid
    lo, hi = np.percentile(d["omega0"], [0.05, 99.95])
    pad = 0.05 * (hi - lo) + 1e-4
    for i, (branch, lab) in enumerate(MODES):
        k = 1 if lab == "second" else 0
        sel = (d["branch"] == branch) & (d["k"] == k)
        w = grid.omega0
        in_mode = w < grid.omega0_peak if branch == "left" else w >= grid.omega0_peak
        density = grid.density[k] * in_mode
        name = f"{branch} branch, apolar = {fam.labyrinths[k]}"
        if not result.modes[i]["reported"] and sel.sum() <= 1:
            continue                     # a mode below 1 % with no draws: nothing to show
        if sel.sum() > 1:
            # Bins per mode, so that narrow, distant modes are each resolved; the weights make
            # each histogram integrate to its mode probability, like the grid curve.
            m_lo, m_hi = np.percentile(d["omega0"][sel], [0.1, 99.9])
            bins = np.linspace(m_lo, m_hi + 1e-12, 40)
            ax.hist(d["omega0"][sel], bins=bins,
                    weights=np.full(sel.sum(), 1.0 / len(sel) / (bins[1] - bins[0])),
                    histtype="stepfilled", alpha=0.35, color=f"C{i}",
                    label=f"MCMC {name}: P = {sel.mean():.3f}")
        if density.max() > 0:
            ax.plot(w, density, color=f"C{i}", lw=1.2,
                    label=f"exact grid {name}: P = {result.modes[i]['probability_grid']:.3f}")
        if result.modes[i]["reported"]:
            q = result.modes[i]["omega0"]
            ax.axvspan(q["q16"], q["q84"], color=f"C{i}", alpha=0.12, lw=0)
    for m in result.modes_across:       # one mode through the maximum: one interval
        q = m["omega0"]
        ax.axvspan(q["q16"], q["q84"], color="0.3", alpha=0.12, lw=0,
                   label=f"one mode across the c/a maximum, apolar = {m['labyrinth']}: "
                   f"16-84 %, P(right branch) = {m['p_right_branch']:.2f}")
    ax.axvline(grid.omega0_peak, color="0.5", ls=":", lw=1)
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_xlabel(r"$\omega_0$ (dimensionless)")
    ax.set_ylabel(r"posterior density of $\omega_0$")
    ax.set_title(f"sample {sample_id}, {fam.name}: ω0 posterior per mode\n(dotted: c/a "
                 f"maximum; shaded: each reported mode's 16-84 % interval, exact grid)",
                 fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_corner(result, sample_id, fig=None):
    """Corner plot of ω0, a and c (lengths in nm), 16/50/84 % quantiles marked."""
    import warnings

    try:
        with warnings.catch_warnings():
            # corner imports ArviZ when it is installed, and ArviZ 1.x warns on import.
            warnings.simplefilter("ignore", FutureWarning)
            import corner
    except ImportError:  # pragma: no cover - corner is a declared dependency
        raise ImportError("the corner plot needs the 'corner' package: pip install corner") from None
    d = result.draws
    ratio = load_table(result.family).spline("c_over_a")(d["omega0"])
    data = np.column_stack([d["omega0"], d["a"], d["a"] * ratio])
    fig = corner.corner(data, labels=[r"$\omega_0$", "a (nm)", "c (nm)"],
                        quantiles=[0.16, 0.5, 0.84], show_titles=True, title_fmt=".4f",
                        fig=fig)
    n_modes = len(result.reported_modes)
    pooled = (f" - MCMC draws of all {n_modes} modes pooled (a mixture; per-mode values in "
              f"the summary)" if n_modes > 1 else " - MCMC draws")
    fig.suptitle(f"sample {sample_id}, {get_family(result.family).name}{pooled}", y=1.02)
    return fig


def plot_trace(result, sample_id, fig=None):
    """Trace of every walker for ±ω0 (sign: assignment) and a (nm)."""
    fig = _figure(fig, figsize=(8, 5))
    axes = fig.subplots(2, 1, sharex=True)
    chain = result.chain
    for ax, j, label in ((axes[0], 0, r"$x = \pm\omega_0$ (+: second apolar)"),
                         (axes[1], 1, "a (nm)")):
        ax.plot(chain[:, :, j], color="k", alpha=0.08, lw=0.5)
        ax.set_ylabel(label)
    axes[1].set_xlabel("step after burn-in")
    diag = result.diagnostics
    axes[0].set_title(f"sample {sample_id}, {get_family(result.family).name}: "
                      f"tau = {max(diag['tau'].values()):.1f} steps, "
                      f"acceptance {diag['acceptance']:.2f}")
    fig.tight_layout()
    return fig
