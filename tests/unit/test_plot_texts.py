"""The small texts of the figures: legends that match what is drawn, readable ticks, no
offset text, labels that do not overlap, nothing clipped.

Each check reads the drawn matplotlib objects back (line colours, tick labels, text bounding
boxes in display pixels after a draw on the Agg canvas), so it fails whenever the figure
shows something other than what it claims. Inputs are synthetic with known cells
(``synthetic_peaks``) or the shipped example profile.
"""

import csv
from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

from phasefit.scattering import (  # noqa: E402
    LATTICE_NAMES,
    analyse_all,
    get_lattice,
    plot_indexing,
    plot_profile,
    plot_series,
    read_tasks,
    synthetic_peaks,
)

ROOT = Path(__file__).resolve().parents[2]
PROFILE = ROOT / "data" / "examples" / "scattering" / "profiles" / "series_t000.dat"


def _peaks(tmp_path, specs, extra=()):
    """A peak list of synthetic samples ``(name, lattice, cell, n_peaks)``; ``extra`` adds
    ``(name, q)`` peaks no lattice line explains."""
    rng = np.random.default_rng(0)
    path = tmp_path / "peaks.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sample", "q", "q_err", "unit"])
        for name, lat, cell, n in specs:
            q, e, _, _ = synthetic_peaks(get_lattice(lat), cell, n, 0.002, rng,
                                         min_separation=0.01)
            for qi, ei in zip(q, e):
                w.writerow([name, f"{qi:.7f}", f"{ei:.7f}", "nm^-1"])
        for name, q in extra:
            w.writerow([name, f"{q:.7f}", "0.002", "nm^-1"])
    return analyse_all(read_tasks([path]), LATTICE_NAMES, progress=False)


def _boxes(fig, texts):
    renderer = fig.canvas.get_renderer()
    return [t.get_window_extent(renderer) for t in texts]


def _assert_no_overlap(fig, texts):
    boxes = _boxes(fig, texts)
    for i, a in enumerate(boxes):
        for j in range(i):
            assert not a.overlaps(boxes[j]), (texts[i].get_text(), texts[j].get_text())


def _assert_inside_figure(fig, artists):
    fig.canvas.draw()
    frame = fig.bbox
    for box in _boxes(fig, artists):
        assert frame.x0 - 1 <= box.x0 and box.x1 <= frame.x1 + 1
        assert frame.y0 - 1 <= box.y0 and box.y1 <= frame.y1 + 1


def _assert_no_offset_text(fig):
    fig.canvas.draw()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == "", axis.get_offset_text().get_text()


@pytest.fixture(scope="module")
def series_results(tmp_path_factory):
    # Tetragonal (with c), hexagonal (with c) and cubic (no c) samples, and one undecided:
    # the c panel shows two of the three lattices, in the a panel's colours.
    return _peaks(tmp_path_factory.mktemp("series"),
                  [("T", "tetragonal", (10.0, 13.0), 10), ("H", "hexagonal", (9.0, 7.0), 9),
                   ("G", "cubic-Ia3d", (14.0,), 8), ("U", "tetragonal", (10.0, 13.0), 3)])


def test_series_legends_have_the_colours_of_the_points(series_results):
    fig = plot_series(series_results)
    ax_a, ax_c = fig.axes[:2]
    for ax in (ax_a, ax_c):
        drawn = {}
        for container in ax.containers:          # one errorbar container per lattice
            drawn[container.get_label()] = mcolors.to_hex(container.lines[0].get_color())
        legend = {text.get_text(): mcolors.to_hex(handle.get_color() if hasattr(
                  handle, "get_color") else handle.lines[0].get_color())
                  for text, handle in zip(ax.get_legend().get_texts(),
                                          ax.get_legend().legend_handles)
                  if text.get_text() in drawn}
        assert legend == drawn
    a_colours = {c.get_label(): mcolors.to_hex(c.lines[0].get_color()) for c in ax_a.containers}
    c_colours = {c.get_label(): mcolors.to_hex(c.lines[0].get_color()) for c in ax_c.containers}
    assert set(c_colours) == {"hexagonal", "tetragonal"}          # the cubic cell has no c
    assert all(a_colours[name] == colour for name, colour in c_colours.items())
    plt.close(fig)


def test_series_ticks_are_the_samples_and_no_offset(series_results):
    fig = plot_series(series_results)
    fig.canvas.draw()
    labels = [t.get_text() for t in fig.axes[1].get_xticklabels()]
    assert labels == ["T", "H", "G", "U"]                    # file order: the names
    _assert_no_offset_text(fig)
    plt.close(fig)
    # Numbers from the names: integer ticks only.
    fig = plot_series(series_results, x=[0, 1, 2, 3], xlabel="number in the sample name")
    fig.canvas.draw()
    ticks = fig.axes[1].get_xticks()
    shown = ticks[(ticks >= -0.5) & (ticks <= 3.5)]
    assert len(shown) >= 2 and np.all(shown == np.round(shown))
    plt.close(fig)


def test_series_c_near_13_nm_has_no_offset(tmp_path):
    # c = 13.00-13.03 nm: matplotlib's default writes "+1.3e1" above the axis.
    results = _peaks(tmp_path, [(f"r{i}", "tetragonal", (10.0, 13.0 + 0.01 * i), 10)
                                for i in range(4)])
    fig = plot_series(results)
    _assert_no_offset_text(fig)
    labels = [t.get_text() for t in fig.axes[1].get_yticklabels() if t.get_text()]
    assert any(label.startswith("13") for label in labels)
    plt.close(fig)


def test_indexing_hkl_labels_do_not_overlap_and_unindexed_is_in_the_legend(tmp_path):
    # Tetragonal a = 10, c = 13: 111 and 200 (1.26, 1.31 1/nm) and 112/201 lie close; a
    # peak at q = 0.7071 1/nm lies on no line of that cell.
    (result,) = _peaks(tmp_path, [("X", "tetragonal", (10.0, 13.0), 10)], [("X", 0.7071)])
    assert not result.indexing.best.indexed.all()
    fig = plot_indexing(result)
    fig.canvas.draw()
    ax = fig.axes[0]
    hkl = [t for t in ax.texts if t.get_text().replace(" ", "").isdigit()]
    assert len(hkl) == int(result.indexing.best.indexed.sum())
    _assert_no_overlap(fig, hkl)
    legend = {t.get_text(): h for t, h in zip(ax.get_legend().get_texts(),
                                               ax.get_legend().legend_handles)}
    line = legend["observed q of an unindexed peak"]
    red = [h for h in ax.get_lines() if h.get_linestyle() == ":"]
    assert red and mcolors.to_hex(line.get_color()) == mcolors.to_hex(red[0].get_color())
    _assert_inside_figure(fig, [ax.title, *hkl])
    _assert_no_offset_text(fig)
    plt.close(fig)


def test_indexing_title_gives_the_digits_the_error_allows(tmp_path):
    from phasefit.scattering.plots import value_with_error

    # Reference: the error to two significant digits, the value to its decimal place.
    assert value_with_error(1.3, 1.64e-4) == "1.30000 ± 0.00016"
    assert value_with_error(9.99786, 0.0132, "nm") == "9.998 ± 0.013 nm"
    (result,) = _peaks(tmp_path, [("T", "tetragonal", (10.0, 13.0), 10)])
    sol = result.indexing.best
    fig = plot_indexing(result)
    assert f"a = {value_with_error(sol.a, sol.a_err, 'nm')}" in fig.axes[0].get_title()
    plt.close(fig)


def test_profile_hkl_labels_do_not_overlap():
    (result,) = analyse_all(read_tasks([PROFILE]), LATTICE_NAMES, progress=False)
    fig = plot_profile(result)
    fig.canvas.draw()
    ax = fig.axes[0]
    hkl = [t for t in ax.texts if t.get_text().isdigit()]
    assert len(hkl) >= 8            # the example's tetragonal lines 100 ... 220 at least
    _assert_no_overlap(fig, hkl)
    _assert_inside_figure(fig, [ax.title, *hkl])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "fitted peaks + local background" in labels
    plt.close(fig)


def test_series_error_plot_shows_its_y_label():
    from phasefit.levelsets import plot_series_errors
    from phasefit.levelsets.exact_series import SeriesError

    rows = [SeriesError(3, 4.0, 5.5e-2, 2.1e-2), SeriesError(8, 8.0, 2.3e-2, 8e-3)]
    fig = plot_series_errors(rows, title="H'-T, omega0 = 0.5")
    ax = fig.axes[0]
    assert ax.get_ylabel()
    _assert_inside_figure(fig, [ax.yaxis.label, ax.xaxis.label, ax.title])
    plt.close(fig)


def test_plane_labels_clear_of_the_measurement_and_its_error_digits():
    from phasefit.inference.samples_csv import Sample
    from phasefit.report import plot_plane

    # Example S4 of the shipped samples: four family curves pass near the measurement.
    sample = Sample(sample="S4", line=5, lattice="unknown", families=("ss", "ht"),
                    a=10.9709, a_err=0.03, c=8.6040, c_err=0.03, ac_corr=0.0,
                    phi_apolar=0.4758, phi_err=0.01, phi_given="phi_apolar")
    fig = plot_plane(SimpleNamespace(sample=sample))
    fig.canvas.draw()
    ax = fig.axes[0]
    measured = [t for t in ax.texts if t.get_text().startswith("S4 measured")]
    curves = [t for t in ax.texts if ", apolar " in t.get_text()]
    assert len(measured) == 1 and len(curves) >= 3
    _assert_no_overlap(fig, measured + curves)
    # c/a = 8.604/10.9709 = 0.78425 with error 0.0035 (a, c errors 0.03 in quadrature).
    assert "c/a = 0.7843 ± 0.0035" in measured[0].get_text()
    assert "φ_apolar = 0.476 ± 0.010" in measured[0].get_text()
    _assert_inside_figure(fig, [ax.title, fig.axes[1].title])
    _assert_no_offset_text(fig)
    plt.close(fig)


def test_visible_sides_counts_the_painted_colours():
    # Independent reference: two rectangles of known areas (3 : 1) in the two side colours.
    from matplotlib.patches import Rectangle

    from phasefit.mesh.render import SIDE_COLORS, visible_sides

    fig = plt.figure(figsize=(4, 4), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.add_patch(Rectangle((0, 0), 0.75, 1, color=SIDE_COLORS["first"] * 0.5, lw=0))
    ax.add_patch(Rectangle((0.75, 0), 0.25, 1, color=SIDE_COLORS["second"], lw=0))
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.axis("off")
    shares = visible_sides(fig, [ax], SIDE_COLORS)
    # Shaded blue counts as blue; one pixel column of antialiasing: 1 / 400.
    assert shares["first"] == pytest.approx(0.75, abs=0.005)
    assert shares["second"] == pytest.approx(0.25, abs=0.005)
    plt.close(fig)


def test_surface_picture_names_the_apolar_side_and_a_hidden_one():
    from phasefit.mesh import render_member
    from phasefit.mesh.render import HIDDEN_SHARE, ROLE_COLORS, visible_sides

    # S'-S'' at omega0 = 0.85 seen in the two standard views shows its S' side only (a few
    # pixels of S'' at a cusp); with S' apolar that side is the apolar colour.
    for apolar, visible, hidden in (("first", "S'", "S''"), ("second", "S'", "S''")):
        fig = render_member("ss", 0.85, edge_length=0.1, apolar=apolar)
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        polar = "second" if apolar == "first" else "first"
        colours = {apolar: ROLE_COLORS["apolar"], polar: ROLE_COLORS["polar"]}
        shares = visible_sides(fig, fig.axes[:2], colours)
        assert shares["second"] < HIDDEN_SHARE < shares["first"]
        role = {"first": "apolar: the chains", "second": "polar: the water"}
        if apolar == "second":
            role = {"first": "polar: the water", "second": "apolar: the chains"}
        assert labels == [f"side facing {visible} ({role['first']})",
                          f"side facing {hidden} ({role['second']}) - faces away from the "
                          f"viewer here"]
        legend_colour = fig.legends[0].legend_handles[0].get_facecolor()[:3]
        np.testing.assert_allclose(legend_colour, colours["first"], atol=1e-6)
        plt.close(fig)


def test_a_300_character_sample_name_keeps_the_panels(tmp_path):
    # A long name in every title once collapsed the constrained layout (a warning, an error
    # in this suite); the figures show it shortened, the files and JSON keep it whole.
    from phasefit.inference.samples_csv import Sample
    from phasefit.report import plot_plane

    long = "x" * 300
    (result,) = _peaks(tmp_path, [(long, "hexagonal", (9.0, 7.0), 9)])
    for fig in (plot_indexing(result), plot_series([result, result])):
        fig.canvas.draw()
        assert all(ax.get_window_extent().height > 50 for ax in fig.axes)
        assert all(len(t.get_text()) < 200 for ax in fig.axes
                   for t in [ax.title, *ax.get_xticklabels()])
        plt.close(fig)
    sample = Sample(sample=long, line=2, lattice="ss", families=("ss",), a=10.0, a_err=0.05,
                    c=7.0, c_err=0.05, ac_corr=0.0, phi_apolar=0.5, phi_err=0.02,
                    phi_given="phi_apolar")
    fig = plot_plane(SimpleNamespace(sample=sample))
    assert fig.axes[0].get_window_extent().height > 50
    assert "x" * 39 + "…" in fig.axes[0].get_title() and long not in fig.axes[0].get_title()
    plt.close(fig)
