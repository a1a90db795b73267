"""assess on cubic lattices: names, the c rule, the monolayer and film models, the CLI keys."""

import json
import math

import numpy as np
import pytest
from scipy import integrate, special, stats

from phasefit.cli.main import main
from phasefit.inference.cubic_model import (_length_quantiles, assess_cubic, film_length_cdf,
                                            film_x_posterior, monolayer_p_value)
from phasefit.inference.samples_csv import Sample, read_samples
from phasefit.scattering import LATTICES

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
#: Space group of each cubic surface (docs/cubic.md).
SURFACE_OF = {"Im-3m": "p", "Pn-3m": "d", "Ia-3d": "g"}


def _csv(tmp_path, rows):
    path = tmp_path / "in.csv"
    path.write_text("\n".join([HEADER, *rows]) + "\n")
    return path


def _sample(a=12.0, a_err=0.1, phi=0.45, phi_err=0.02, **kw):
    return Sample(sample="S", line=2, lattice="cubic-Ia3d", families=(), a=a, a_err=a_err,
                  c=None, c_err=None, ac_corr=0.0, phi_apolar=phi, phi_err=phi_err,
                  phi_given="phi_apolar", surfaces=("g",), **kw)


def test_every_cubic_name_index_prints_maps_to_its_space_groups_surface(tmp_path):
    # Reference: the candidate table of `index` (LATTICES): Im-3m, Pn-3m, Ia-3d are the P,
    # D, G surfaces' groups; Pm-3n and Fd-3m are no surface's (not applicable).
    names = []
    for lat in LATTICES:
        if lat.metric == "cubic":
            bare = lat.symbol.replace("-", "")
            names += [(n, lat.symbol) for n in (lat.name, lat.symbol, bare,
                                                f"{lat.name} ({lat.symbol})",
                                                f"cubic {bare}")]
    names += [("Q230", "Ia-3d"), ("230", "Ia-3d"), ("gyroid", "Ia-3d"), ("Q224", "Pn-3m"),
              ("224", "Pn-3m"), ("diamond", "Pn-3m"), ("Q229", "Im-3m"), ("229", "Im-3m"),
              ("Ia3\u0305d", "Ia-3d")]
    # c empty for a surface's lattice (one length), c = a for the other cubic groups.
    rows = [f'N{i},"{n}",10,0.05,{"" if s in SURFACE_OF else "10"},'
            f'{"" if s in SURFACE_OF else "0.05"},0.5,0.02' for i, (n, s) in enumerate(names)]
    samples, errors = read_samples(_csv(tmp_path, rows))
    assert not errors, errors[:1]
    for s, (name, symbol) in zip(samples, names):
        expected = (SURFACE_OF[symbol],) if symbol in SURFACE_OF else ()
        assert s.surfaces == expected and s.families == (), name
        assert (s.c is None) == bool(expected)


def test_a_cubic_row_with_c_unlike_a_is_refused_in_one_line(tmp_path):
    path = _csv(tmp_path, ["C1,cubic-Ia3d,10,0.05,7.5,0.05,0.5,0.02",
                           "C2,Ia3d,10,0.05,10.1,0.05,0.5,0.02",      # 1.4 sigma: accepted
                           "C3,Q230,10,0.05,,0.05,0.5,0.02"])
    samples, errors = read_samples(path)
    assert [s.sample for s in samples] == ["C2"] and samples[0].surfaces == ("g",)
    first, second = (str(e) for e in errors)
    assert "line 2" in first and "'C1'" in first and "column 'c'" in first
    assert "\n" not in first and "one length" in first
    assert "line 4" in second and "'c': missing value" in second


def test_unknown_includes_cubic_candidates_only_for_c_empty_or_equal_to_a(tmp_path):
    samples, errors = read_samples(_csv(tmp_path, [
        "U1,unknown,10,0.05,,,0.5,0.02", "U2,unknown,10,0.05,10,0.05,0.5,0.02",
        "U3,unknown,10,0.05,7.5,0.05,0.5,0.02"]))
    assert not errors
    u1, u2, u3 = samples
    assert u1.families == () and u1.surfaces == ("p", "d", "g")
    assert u2.families == ("ss", "ht") and u2.surfaces == ("p", "d", "g")
    assert u3.families == ("ss", "ht") and u3.surfaces == ()


def test_monolayer_p_value_is_exact_chi2_1_and_calibrated():
    # Reference: scipy's chi2_1 survival function; then 400 samples drawn from the monolayer
    # model (phi ~ N(1/2, sigma)): the fraction with p < 0.05 is Binomial(400, 0.05),
    # sd 0.011; allowed 4 sd.
    chi2, p = monolayer_p_value(0.53, 0.02)
    assert chi2 == pytest.approx(2.25) and p == pytest.approx(stats.chi2.sf(2.25, 1), rel=1e-12)
    rng = np.random.default_rng(7)
    ps = [monolayer_p_value(x, 0.02)[1] for x in rng.normal(0.5, 0.02, 400)]
    assert abs(np.mean(np.array(ps) < 0.05) - 0.05) < 4 * math.sqrt(0.05 * 0.95 / 400)


def _film_phi_independent(surface, x):
    """phi_film from closed forms in K(1/4), K(3/4) (docs/cubic.md), not phasefit's
    quadrature: A0(P) = 3K1/K3, A0(D) = 1.5 K3/K1, A0(G) = 1.5 (K1/K3 + K3/K1)."""
    k1, k3 = special.ellipk(0.25), special.ellipk(0.75)
    a0 = {"p": 3 * k1 / k3, "d": 1.5 * k3 / k1, "g": 1.5 * (k1 / k3 + k3 / k1)}[surface]
    chi = {"p": -4, "d": -2, "g": -8}[surface]
    return 2 * a0 * x + 4 * math.pi / 3 * chi * x ** 3


@pytest.mark.parametrize("surface, phi, mode", [("g", 0.45, "apolar film"),
                                                 ("p", 0.30, "polar film"),
                                                 ("d", 0.95, "apolar film")])
def test_film_posterior_matches_an_independent_quadrature(surface, phi, mode):
    # Reference: scipy quad of the likelihood N(phi; phi_film(x), sigma) on [0, x_lim] (x
    # uniform), phi_film from the closed forms; the CDF of L = x a by Gauss-Legendre in a
    # and quad in x.
    # Tolerances: the evidence 2e-6 (the grid's trapezoid rule, whose end correction
    # h²/12 f' is ~4e-7 for phi outside the film's range, where the likelihood is steep at
    # the edge); the CDF 1e-4 (phasefit integrates over its x grid by the trapezoid rule,
    # the reference over a by Gauss-Legendre split at its kink and over x adaptively).
    sigma, a, a_err = 0.02, 12.0, 0.15
    limit = 0.5 / {"p": special.ellipk(0.75), "d": special.ellipk(0.25),
                   "g": 2 * special.ellipk(0.75) * math.sin(
                       math.atan(special.ellipk(0.25) / special.ellipk(0.75)))}[surface]

    def like(x):
        f = _film_phi_independent(surface, x)
        return stats.norm.pdf(phi, f if mode == "apolar film" else 1 - f, sigma) / limit

    z, _ = integrate.quad(like, 0, limit, points=[limit / 2], limit=200, epsabs=0)
    x, dens, log_z = film_x_posterior(surface, phi, sigma, mode)
    assert x[-1] == pytest.approx(limit, rel=1e-10)
    assert log_z == pytest.approx(math.log(z), rel=0, abs=2e-6)
    cdf = np.cumsum(dens * np.gradient(x))
    for ell in a * np.interp([0.2, 0.7], cdf / cdf[-1], x):
        # P(L <= ell) = ∫ N(a) F_x(ell / a) da: Gauss-Legendre in a on ±8 sd (split at the
        # kink a = ell / x_lim), quad in x.
        def over_a(lo, hi):
            t, w = np.polynomial.legendre.leggauss(40)
            nodes, half = 0.5 * (hi + lo) + 0.5 * (hi - lo) * t, 0.5 * (hi - lo)
            return sum(half * wt * stats.norm.pdf(aa, a, a_err)
                       * integrate.quad(like, 0, min(ell / aa, limit), epsabs=1e-11)[0] / z
                       for aa, wt in zip(nodes, w))

        lo, hi, kink = a - 8 * a_err, a + 8 * a_err, ell / limit
        ref = (over_a(lo, kink) + over_a(kink, hi) if lo < kink < hi else over_a(lo, hi))
        assert film_length_cdf(ell, x, dens, a, a_err)[0] == pytest.approx(ref, abs=1e-4)


def test_film_draws_are_recovered_within_their_intervals():
    # 80 samples from the film model (G, apolar film, x uniform on [0, x_lim] as the prior,
    # a measured with its error): the true L lies in the mode's 16-84 % interval with
    # probability 0.68 when the posterior is right; binomial sd 0.052, allowed 4 sd.
    rng = np.random.default_rng(3)
    limit = 0.5 / (2 * special.ellipk(0.75) * math.sin(
        math.atan(special.ellipk(0.25) / special.ellipk(0.75))))
    hits, n, a_true, a_err = 0, 0, 12.0, 0.1
    while n < 80:
        x = rng.uniform(0, limit)
        phi = _film_phi_independent("g", x) + rng.normal(0, 0.02)
        a_obs = a_true + rng.normal(0, a_err)
        if not 0 < phi < 1:
            continue
        grid, dens, _ = film_x_posterior("g", phi, 0.02, "apolar film")
        q = _length_quantiles(grid, dens, a_obs, a_err)
        hits += q["q16"] <= x * a_true <= q["q84"]
        n += 1
    assert abs(hits / n - 0.68) < 4 * math.sqrt(0.68 * 0.32 / n)


def test_monolayer_data_favour_the_monolayer_and_film_data_the_film():
    # phi = 1/2 within 0.01: the monolayer predicts it sharply, the film spreads its prior
    # over (0, 1): positive or stronger evidence for the monolayer (Occam). phi = 0.3 is 10
    # sigma from 1/2: very strong for the film.
    mono, film = assess_cubic(_sample(phi=0.5, phi_err=0.01), "g")
    assert mono.verdict == "consistent" and mono.log_evidence - film.log_evidence > math.log(3)
    mono, film = assess_cubic(_sample(phi=0.3, phi_err=0.02), "g")
    assert mono.verdict == "inconsistent" and film.verdict == "consistent"
    assert film.log_evidence - mono.log_evidence > math.log(150)


def test_cli_json_keys_of_cubic_results(tmp_path, capsys):
    path = _csv(tmp_path, ["G1,cubic-Ia3d,12,0.1,,,0.45,0.02", "U1,unknown,12,0.1,,,0.62,0.02"])
    code = main(["assess", str(path), "--out", str(tmp_path / "r"), "--no-plots", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    g1, u1 = json.loads(out)["samples"]
    # The cubic results beside the genus-4 ones (none here), never among them.
    assert g1["results"] == [] and u1["results"] == []
    assert [(r["family"], r["model"]) for r in g1["cubic_results"]] == [("g", "monolayer"),
                                                                         ("g", "film")]
    film = g1["cubic_results"][1]
    assert set(film["L_nm"]) >= {"median", "q16", "q84"}
    assert film["film_thickness_limit_over_a"] == pytest.approx(0.188236, abs=1e-6)
    assert set(film["phi_film"]) >= {"median", "q16", "q84"}
    assert {m["assignment"] for m in film["modes"]} == {"apolar film", "polar film"}
    assert g1["cubic_results"][0]["phi_apolar"] == 0.5
    assert {r["family"] for r in u1["cubic_results"]} == {"p", "d", "g"}
    table = u1["cubic_comparison"]
    assert len(table["candidates"]) == 6
    assert sum(c["probability"] for c in table["candidates"]) == pytest.approx(1.0)
    assert table["note"] and "do not tell P, D and G apart" in table["note"]
    # The text and summary.md carry the same results, in the families' layout.
    md = (tmp_path / "r" / "summary.md").read_text(encoding="utf-8")
    assert "### G surface (Ia-3d), film: **CONSISTENT**" in md
    assert "### G surface (Ia-3d), monolayer: **INCONSISTENT**" in md
    assert "| apolar film |" in md and "Bayes factor monolayer : film" in md


def test_peaks_of_a_gyroid_pick_the_g_surface(tmp_path, capsys):
    # Synthetic Ia-3d peaks (a = 12 nm: sqrt6 : sqrt8 : sqrt14 : sqrt16 ...). Im-3m and Pn-3m
    # index every Ia-3d line too, but predict lines that are not there, so their peak
    # evidence is lower; the reference is the indexing itself (cubic_cells), whose
    # difference must reappear in the table's log evidences to rounding.
    from phasefit.scattering import cubic_cells, get_lattice, index_peaks, synthetic_peaks

    q, e, _, _ = synthetic_peaks(get_lattice("cubic-Ia3d"), (12.0,), 8, 0.002,
                                 np.random.default_rng(1))
    assert (q / q[0]) ** 2 * 6 == pytest.approx([6, 8, 14, 16, 20, 22, 24, 26], rel=0.01)
    (tmp_path / "peaks.csv").write_text("sample,q,q_err,unit\n" + "".join(
        f"G1,{float(x)!r},{float(y)!r},nm^-1\n" for x, y in zip(q, e)))
    path = tmp_path / "s.csv"
    path.write_text("sample,lattice,phi_apolar,phi_err\nG1,unknown,0.45,0.02\n")
    code = main(["assess", str(path), "--peaks", str(tmp_path / "peaks.csv"), "--out",
                 str(tmp_path / "r"), "--no-plots", "--json", "--walkers", "16",
                 "--max-steps", "1000", "--calibration-sims", "50"])
    sample = json.loads(capsys.readouterr().out)["samples"][0]
    assert code == 0
    table = sample["cubic_comparison"]
    assert table["best"]["surface"] == "G" and table["includes_peak_evidence"]
    assert {c["surface"] for c in table["candidates"]} >= {"G", "S'-S''", "H'-T"}
    assert {r["family"] for r in sample["results"]} == {"ss", "ht"}
    film = next(r for r in sample["cubic_results"] if r.get("model") == "film"
                and r["family"] == "g")
    assert film["cell_from_peaks"]["a"] == pytest.approx(12.0, rel=2e-3)
    cells = cubic_cells(index_peaks(q, e))
    rows = {(c["family"], c["model"]): c["log_evidence"] for c in table["candidates"]}
    if ("p", "film") in rows:
        assert rows[("g", "film")] - rows[("p", "film")] == pytest.approx(
            cells["cubic-Ia3d"]["log_peak_evidence"] - cells["cubic-Im3m"]["log_peak_evidence"]
            + (film["log_evidence"] - next(r for r in sample["cubic_results"] if r.get("model") ==
                                           "film" and r["family"] == "p")["log_evidence"]),
            abs=1e-6)


def test_a_lattice_nothing_judges_needs_no_c(tmp_path, capsys):
    # docs/cubic.md: Pm-3n and Fd-3m stay not applicable, and a cubic cell has one length;
    # such a row (and a lamellar one) with c empty is not applicable, not a row error.
    path = _csv(tmp_path, ["A,Pm-3n,12,0.1,,,0.5,0.02", "B,lamellar,5,0.1,,,0.5,0.02"])
    code = main(["assess", str(path), "--out", str(tmp_path / "r"), "--no-plots", "--json"])
    samples = json.loads(capsys.readouterr().out)["samples"]
    assert code == 0
    assert [s["verdict"] for s in samples] == ["not applicable", "not applicable"]
