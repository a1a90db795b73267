"""Fourier level functions of the exact surfaces: the error falls as terms are added, and the
level set has the exact member's topology (genus 4, both sides labyrinths, the prism-edge
pattern) with φ and σ close to the exact ones (phasefit.minimal, an independent route).
"""

import numpy as np
import pytest

from phasefit.levelsets import (
    EXACT_EDGE_PATTERN,
    analyse_surface,
    distance_to_level,
    edge_pattern,
    exact_samples,
    fit_level_function,
)
from phasefit.minimal import compute_member


@pytest.mark.parametrize("family, omega0", [("ht", 0.5), ("ss", 0.6)])
def test_error_falls_and_topology_is_exact(family, omega0):
    s = exact_samples(family, omega0, edge_length=0.02)
    exact = compute_member(family, omega0)
    errors = []
    for n in (3, 8, 24):
        f = fit_level_function(s, n)
        errors.append(distance_to_level(f, s.vertices).max())
        v = analyse_surface(f, f.lattice(), spacing=0.03)
        assert v.consistent and v.chi_mesh == -6 and (v.plus_dim, v.minus_dim) == (3, 3)
        assert edge_pattern(f, f.group.key, f.c_over_a) == EXACT_EDGE_PATTERN
    # measured (edge 0.01): H'-T 0.053, 0.023, 0.005; S'-S'' 0.116, 0.049, 0.026 (units of a)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.4 * errors[0]
    # at 24 terms φ of the plus side (= second labyrinth) is within 0.006 of the exact value
    # (measured 0.0014 / 0.005 at a 0.02 grid), σ within 1 % (the mesh and the truncation)
    assert v.phi_plus == pytest.approx(exact.phi, abs=0.008)
    assert v.sigma == pytest.approx(exact.sigma, rel=0.01)


def test_distance_to_level_of_a_plane():
    from phasefit.levelsets import FourierSeries, cosine_basis

    t2 = next(t for t in cosine_basis("p4mmm", 1.0, n_terms=3) if np.allclose(t.k[:, :2], 0))
    f = FourierSeries("p4mmm", 1.0, [t2], [1.0])             # zeros at Z = 1/4, 3/4
    pts = np.array([[0.1, 0.2, 0.2], [0.3, 0.1, 0.3], [0.0, 0.0, 0.7]])
    np.testing.assert_allclose(distance_to_level(f, pts), [0.05, 0.05, 0.05], atol=1e-9)


def test_cli_series_json_and_plot(tmp_path, capsys):
    import json

    from phasefit.cli import main

    out = tmp_path / "err.png"
    assert main(["series", "H'-T", "--omega0", "0.5", "--terms", "3", "8", "--edge-length",
                 "0.02", "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["family"] == "ht" and [r["terms"] for r in d["rows"]] == [3, 8]
    assert d["rows"][1]["max_distance"] < d["rows"][0]["max_distance"]
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert main(["series", "ht", "--omega0", "0.5", "--out", str(out)]) == 2    # no overwrite
    assert "already exists" in capsys.readouterr().err
