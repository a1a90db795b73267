"""Posterior plots of an assessment. Each function takes an optional ``fig`` and returns it.

matplotlib (and corner) are imported inside the functions, so the numerical modules never
load them. The figures use constrained layout (titles and labels inside the figure) and plain
tick numbers (no "+1.2e1" offset).
"""

import numpy as np

from ..families import FAMILIES, get_family
from ..inference import MODES, Observation, value_with_error
from ..minimal import load_table

__all__ = ["plot_plane", "plot_omega0_modes", "plot_corner", "plot_trace"]


def _short(name, limit=40):
    """A sample name as a figure shows it: at most ``limit`` characters (a long name would
    squeeze the panels to nothing; the file name and the JSON keep it whole)."""
    name = str(name)
    return name if len(name) <= limit else name[:limit - 1] + "…"


def _figure(fig, **kwargs):
    """A new figure, or the caller's, with constrained layout (titles never clipped)."""
    import matplotlib.pyplot as plt

    fig = fig if fig is not None else plt.figure(**kwargs)
    fig.set_layout_engine("constrained")
    return fig


def _plain_numbers(*axes):
    """Tick labels as the numbers themselves: no offset ("+1.2e1") on any axis."""
    for ax in axes:
        ax.ticklabel_format(useOffset=False, axis="both")


def _free_spot(box_at, candidates, taken, frame):
    """The first of ``candidates`` whose box (``box_at(candidate)``, display coordinates)
    lies inside ``frame`` and overlaps none of ``taken``; else the first inside ``frame``;
    else the first candidate."""
    boxes = [(c, box_at(c)) for c in candidates]
    inside = [(c, b) for c, b in boxes if frame.contains(b.x0, b.y0) and
              frame.contains(b.x1, b.y1)]
    for candidate, box in inside:
        if not any(box.overlaps(t) for t in taken):
            return candidate, box
    return (inside or boxes)[0]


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
        label = (f"{_short(s.sample, 30)} measured" if fam_key is None else
                 f"{_short(s.sample, 30)}, peaks as {s.peak_cells[fam_key]['lattice']}")
        label += (f"\nc/a = {value_with_error(r, r_err, '±')}\n"
                  f"φ_apolar = {value_with_error(s.phi_apolar, s.phi_err, '±')}\n"
                  f"(ellipses 1σ, 2σ)")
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
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    measured = []
    for label, x0, y0, sx, sy in points:
        for k, alpha in ((2, 0.15), (1, 0.35)):
            ax.add_patch(Ellipse((x0, y0), 2 * k * sx, 2 * k * sy, color="k", alpha=alpha,
                                 lw=0))
        ax.plot(x0, y0, "k+", ms=14, mew=1.5)
        measured.append(ax.annotate(label, (x0, y0), xytext=(8, -8), va="top",
                                    textcoords="offset points", fontsize=8,
                                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none",
                                              alpha=0.8)))
        measured[-1].set_in_layout(False)        # inside the panel: no room to make for it
    renderer = fig.canvas.get_renderer()
    curve_labels = []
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
        # Label on the curve at the first point along its visible stretch (from 25 %, then
        # 60 %, then elsewhere) where it covers neither the measurement's label nor another
        # curve's label.
        idx = np.nonzero(inside)[0]
        text = ax.text(0, 0, f"{get_family(key).name} {branch}, apolar {name}", color=color,
                       fontsize=8, rotation_mode="anchor", ha="center", va="bottom",
                       transform_rotates_text=True,
                       bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.7))
        text.set_in_layout(False)     # placed inside the panel below, after the layout

        def at(fraction, x=x, y=y, idx=idx, text=text):
            i = idx[int(fraction * (len(idx) - 1))]
            j = min(i + 1, len(x) - 1)
            dx, dy = (x[j] - x[i]) / (xlim[1] - xlim[0]), (y[j] - y[i]) / (ylim[1] - ylim[0])
            angle = np.degrees(np.arctan2(dy, dx)) if (dx or dy) else 0.0
            angle = angle - 180 if angle > 90 else angle + 180 if angle < -90 else angle
            text.set_position((x[i], y[i]))
            text.set_rotation(angle)
            return text.get_window_extent(renderer)

        first = 0.25 + 0.35 * (shown % 2)
        curve_labels.append((at, [first, 1.1 - first, 0.1, 0.9, 0.45, 0.75, 0.05, 0.95]))
    if shown == 0:
        ax.text(0.5, 0.9, "no family curve within reach", transform=ax.transAxes,
                ha="center", fontsize=9)
    ax.set_xlabel(r"$\phi_\mathrm{apolar}$ (dimensionless)")
    ax.set_ylabel("c/a (dimensionless)")
    ax.set_title(f"sample {_short(s.sample)}: the measurement and the family curves near it\n"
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
    _plain_numbers(ax, inset)
    fig.canvas.draw()                # the layout fixed, so that the boxes below are final
    taken = [t.get_window_extent(renderer) for t in measured]
    for at, fractions in curve_labels:
        fraction, box = _free_spot(at, fractions, taken, ax.get_window_extent(renderer))
        at(fraction)
        taken.append(box)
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
    ax.set_title(f"sample {_short(sample_id)}, {fam.name}: ω0 posterior per mode\n(dotted: c/a "
                 f"maximum; shaded: each reported mode's 16-84 % interval, exact grid)",
                 fontsize=10)
    ax.legend(fontsize=7)
    _plain_numbers(ax)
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
        raise ImportError("the corner plot needs the 'corner' package: "
                          "pip install corner") from None
    d = result.draws
    ratio = load_table(result.family).spline("c_over_a")(d["omega0"])
    data = np.column_stack([d["omega0"], d["a"], d["a"] * ratio])
    fig = corner.corner(data, labels=[r"$\omega_0$", "a (nm)", "c (nm)"],
                        quantiles=[0.16, 0.5, 0.84], show_titles=True, title_fmt=".4f",
                        fig=fig)
    n_modes = len(result.reported_modes)
    pooled = (f" - MCMC draws of all {n_modes} modes pooled (a mixture; per-mode values in "
              f"the summary)" if n_modes > 1 else " - MCMC draws")
    fig.suptitle(f"sample {_short(sample_id)}, {get_family(result.family).name}{pooled}",
                 y=1.02)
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
    axes[0].set_title(f"sample {_short(sample_id)}, {get_family(result.family).name}: "
                      f"tau = {max(diag['tau'].values()):.1f} steps, "
                      f"acceptance {diag['acceptance']:.2f}")
    _plain_numbers(*axes)
    return fig
