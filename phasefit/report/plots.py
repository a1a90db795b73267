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


def plot_plane(assessment, fig=None):
    """The (φ_apolar, c/a) plane: both families, both assignments, both branches, and the
    measurement with its 1σ and 2σ error ellipses."""
    from matplotlib.patches import Ellipse

    fig = _figure(fig, figsize=(7, 5.5))
    ax = fig.add_subplot(1, 1, 1)
    colors = {("ss", "second"): "C0", ("ss", "first"): "C9", ("ht", "second"): "C3",
              ("ht", "first"): "C1"}
    for key in FAMILIES:
        fam = get_family(key)
        table = load_table(key)
        # The whole range the model uses (the table's), dense in logit ω0 toward both ends.
        u = np.linspace(np.log(table.omega0[0] / (1 - table.omega0[0])),
                        np.log(table.omega0[-1] / (1 - table.omega0[-1])), 1500)
        w = np.clip(1 / (1 + np.exp(-u)), table.omega0[0], table.omega0[-1])
        ratio, phi = table.spline("c_over_a")(w), table.spline("phi")(w)
        peak = np.argmax(ratio)
        for lab, x in (("second", phi), ("first", 1 - phi)):
            name = fam.labyrinths[1 if lab == "second" else 0]
            color = colors[(key, lab)]
            ax.plot(x[:peak + 1], ratio[:peak + 1], color=color, ls="-",
                    label=f"{fam.name}, apolar = {name} (left branch)")
            ax.plot(x[peak:], ratio[peak:], color=color, ls="--",
                    label=f"{fam.name}, apolar = {name} (right branch)")
            ax.plot(x[peak], ratio[peak], "^", color=color, ms=5)
    s = assessment.sample
    r, r_err = Observation(s.a, s.a_err, s.c, s.c_err, s.ac_corr, s.phi_apolar,
                           s.phi_err).c_over_a
    for k, alpha in ((1, 0.35), (2, 0.15)):
        ax.add_patch(Ellipse((s.phi_apolar, r), 2 * k * s.phi_err, 2 * k * r_err,
                             color="k", alpha=alpha, lw=0))
    ax.plot(s.phi_apolar, r, "k+", ms=12, label=f"{s.sample}: measured (1σ, 2σ ellipses)")
    ax.set_xlabel(r"$\phi_\mathrm{apolar}$ (dimensionless)")
    ax.set_ylabel("c/a (dimensionless)")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, max(1.0, r + 3 * r_err))
    ax.set_title(f"sample {s.sample}: measurement against both families (▲ = c/a maximum)")
    ax.legend(fontsize=7, loc="upper right", ncol=1)
    ax.grid(alpha=0.3)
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
    ax.axvline(grid.omega0_peak, color="0.5", ls=":", lw=1)
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_xlabel(r"$\omega_0$ (dimensionless)")
    ax.set_ylabel(r"posterior density of $\omega_0$")
    ax.set_title(f"sample {sample_id}, {fam.name}: ω0 posterior per mode "
                 f"(dotted: c/a maximum)")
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
    fig.suptitle(f"sample {sample_id}, {get_family(result.family).name}", y=1.02)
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
