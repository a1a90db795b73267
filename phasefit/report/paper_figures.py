"""Figures 4-7 of Fogden (1996): c/a, vertex ordinates, σ and φ against ω0 for both families.

Each figure function takes an optional matplotlib ``fig`` and returns the Figure; curves come
from the shipped tables, landmarks from :func:`phasefit.minimal.landmarks.landmarks` (exact).
matplotlib is imported only here.
"""

import numpy as np

from ..families import FAMILIES
from ..minimal import landmarks, load_table

__all__ = ["figure_c_over_a", "figure_vertices", "figure_sigma", "figure_phi",
           "write_paper_figures", "PAPER_OMEGA0_RANGE", "HYDE_SIGMA_GENUS4"]

#: The ω0 interval the paper plots.
PAPER_OMEGA0_RANGE = (0.06, 0.95)
#: Hyde (1990): σ ≈ (9π(g − 1)/4)^(1/3) for genus g = 4.
HYDE_SIGMA_GENUS4 = (9.0 * np.pi * 3.0 / 4.0) ** (1.0 / 3.0)


def _axes_pair(fig, ylabel):
    import matplotlib.pyplot as plt

    if fig is None:
        fig = plt.figure(figsize=(10, 4.2))
    axes = fig.subplots(1, 2)
    for ax, key, letter in zip(axes, FAMILIES, "ab"):
        ax.set_title(f"({letter}) {FAMILIES[key].name}")
        ax.set_xlabel(r"$\omega_0$")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0.0, 1.0)
        ax.grid(alpha=0.3)
    return fig, dict(zip(FAMILIES, axes))


def _grid():
    return np.linspace(*PAPER_OMEGA0_RANGE, 400)


def _mark_ca_max(ax, lm):
    ax.axvline(lm.c_over_a_max.omega0, color="0.6", ls=":", lw=1)


def figure_c_over_a(fig=None):
    """Fig. 4: the cell ratio c/a, with its maximum marked."""
    fig, axes = _axes_pair(fig, "c/a (dimensionless)")
    w = _grid()
    for key, ax in axes.items():
        lm = landmarks(key)
        ax.plot(w, load_table(key).spline("c_over_a")(w), color="k")
        m = lm.c_over_a_max
        ax.plot(m.omega0, m.value, "o", color="C3",
                label=f"max {m.value:.4f} at $\\omega_0$ = {m.omega0:.4f}")
        if key == "ss":
            for r in (0.64, 0.76):
                ax.axhline(r, color="C0", ls="--", lw=0.8)
            ax.plot([], [], color="C0", ls="--", lw=0.8, label="Anderson et al. c/a 0.64, 0.76")
        ax.legend(loc="lower center", fontsize=8)
    fig.tight_layout()
    return fig


def figure_vertices(fig=None):
    """Fig. 5: vertex ordinates X_B, Y_C, Y_D, Y_E (Z_A = 1/3 drawn for reference)."""
    fig, axes = _axes_pair(fig, "vertex ordinate (relative to edge length)")
    w = _grid()
    styles = {"x_b": ("$X_B$", "-"), "y_c": ("$Y_C$", "--"), "y_d": ("$Y_D$", "-."),
              "y_e": ("$Y_E$", ":"), "z_a": ("$Z_A$ = 1/3", "-")}
    for key, ax in axes.items():
        table = load_table(key)
        for name, (label, ls) in styles.items():
            color = "0.6" if name == "z_a" else "k"
            ax.plot(w, table.spline(name)(w), color=color, ls=ls, label=label)
        _mark_ca_max(ax, landmarks(key))
        ax.set_ylim(0, 1)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_sigma(fig=None):
    """Fig. 6: σ = S/V^(2/3) of the unit cell, with its local extrema and Hyde's estimate."""
    fig, axes = _axes_pair(fig, r"$\sigma = S/V^{2/3}$ (dimensionless)")
    w = _grid()
    for key, ax in axes.items():
        lm = landmarks(key)
        ax.plot(w, load_table(key).spline("sigma")(w), color="k")
        for ext, name, color in ((lm.sigma_min, "min", "C3"), (lm.sigma_max, "max", "C2")):
            ax.plot(ext.omega0, ext.value, "o", color=color,
                    label=f"local {name} {ext.value:.4f} at $\\omega_0$ = {ext.omega0:.4f}")
        ax.axhline(HYDE_SIGMA_GENUS4, color="C0", ls="--", lw=0.8,
                   label=f"Hyde (1990) genus 4: {HYDE_SIGMA_GENUS4:.3f}")
        ax.set_ylim(2.2, 3.4)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_phi(fig=None):
    """Fig. 7: volume fraction φ of the second-listed labyrinth, with φ = 1/2 marked."""
    fig, axes = _axes_pair(fig, r"$\phi$ of the second labyrinth (dimensionless)")
    w = _grid()
    for key, ax in axes.items():
        lm = landmarks(key)
        ax.plot(w, load_table(key).spline("phi")(w), color="k",
                label=f"$\\phi$ of {FAMILIES[key].labyrinths[1]}")
        ax.plot(lm.phi_half_omega0, 0.5, "o", color="C3",
                label=f"$\\phi$ = 1/2 at $\\omega_0$ = {lm.phi_half_omega0:.4f}")
        _mark_ca_max(ax, lm)
        ax.set_ylim(0.3, 0.7)
        ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


_FIGURES = {
    "fig4_c_over_a.png": figure_c_over_a,
    "fig5_vertices.png": figure_vertices,
    "fig6_sigma.png": figure_sigma,
    "fig7_phi.png": figure_phi,
}


def write_paper_figures(out, overwrite=False):
    """Write figures 4-7 as PNG files into the folder ``out``, a folder of phasefit's own.

    The folder is written as a report folder is (:class:`~phasefit.report.ReportFolder`):
    checked before any drawing, staged beside its place, closed with a manifest
    (``phasefit-manifest.json``) and renamed into place only when every figure is written,
    under a lock; a failed or interrupted run leaves a previous folder as it was.

    Parameters
    ----------
    out : str or Path
        Output folder (created if missing; an existing one must be empty, or with
        ``overwrite`` one that phasefit wrote).
    overwrite : bool
        Replace an existing figures folder phasefit wrote; a folder holding other files, a
        symbolic link, ``.`` and the home folder are always refused.

    Returns
    -------
    list of Path
        The figures written (not the manifest).

    Raises
    ------
    PhasefitError
        The folder may not be written or replaced, or a write failed.
    """
    import matplotlib.pyplot as plt

    from .folder import ReportFolder

    folder = ReportFolder(out, overwrite, what="figures folder").check()
    with folder.staging({"command": "figures"}):
        for name, make in _FIGURES.items():
            fig = make()
            try:
                fig.savefig(folder.path(name), dpi=120, metadata={"Software": None})
            finally:
                plt.close(fig)
    return [folder.out / name for name in _FIGURES]
