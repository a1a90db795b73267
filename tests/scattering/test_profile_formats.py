"""The input files ``phasefit index`` reads: profile and peak-list variants, and bad input.

Parsing is checked by library calls on small files written here (the expected q follows from
the unit: 1 A^-1 = 10 1/nm, q = 4 pi sin(theta) / lambda for 2theta), plus one public
measured profile (tests/data/real/README.md). The one-line, exit-status-2 contract of bad
input is checked by real subprocess runs of ``python -m phasefit index``.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from phasefit.errors import DataFormatError
from phasefit.scattering import (
    estimate_sigma,
    get_lattice,
    lines,
    parse_wavelength,
    read_peak_list,
    read_profile,
    synthetic_profile,
)
from phasefit.scattering.lattices import q_of

REAL = Path(__file__).parents[1] / "data" / "real" / "075774_treated_xye.csv"
Q = np.linspace(0.5, 3.0, 40)                  # the q column of the small files (file unit)


def write(tmp_path, text, name="p.dat"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def rows(q=Q, sep=" ", sigma=True):
    return "\n".join(sep.join([repr(float(x)), f"{1 + x:.6g}"] + (["0.01"] if sigma else []))
                     for x in q) + "\n"


def cli(*argv, cwd=None):
    """``python -m phasefit index ARGV`` in a subprocess: (exit status, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "phasefit", "index", *map(str, argv)],
                          capture_output=True, text=True, cwd=cwd, timeout=60, check=False)
    return proc.returncode, proc.stdout, proc.stderr


def tetragonal_profile(rng_seed=2):
    """A synthetic tetragonal profile (a = 10, c = 13 nm; noise sigma 0.02) on 1400 points."""
    q = np.linspace(0.3, 2.0, 1400)
    _, X = lines(get_lattice("tetragonal"), 6)
    ql = np.sort(q_of(X, 1 / np.array([10.0, 13.0]) ** 2))
    ql = ql[(ql > 0.35) & (ql < 1.9)][:8]
    I, s = synthetic_profile(q, ql, 2.0 * np.exp(-ql), np.full(len(ql), 0.012), 0.5,
                             (0.5, 2.0), 0.02, np.random.default_rng(rng_seed))
    return q, I, s, ql


# --- profiles: header variants -------------------------------------------------------------

@pytest.mark.parametrize("header, size", [
    ("# q [1/nm]", 1.0),
    ("# q(nm-1) I(q) err", 1.0),
    ("# q_A^-1 I sigma", 10.0),
    ("q [A^-1]", 10.0),                        # a header line without '#'
    ("q_1/Å I sigma", 10.0),
    ("# q (Å^-1) I sigma", 10.0),
    ("# q_nm^-1 I sigma", 1.0),
    ("# q A-1 I sigma", 10.0),                 # the unit as a name of its own
    ("Sample 7, 25 C\nq [nm^-1], I, sigma", 1.0),   # lines of text, then the column names
    ("# pyFAI\n# Wavelength: 1e-10 m\n# q_nm^-1 I sigma extra", 1.0),
])
def test_header_names_the_q_unit(tmp_path, header, size):
    sep = "," if "," in header else " "
    p = read_profile(write(tmp_path, header + "\n" + rows(sep=sep)))
    np.testing.assert_allclose(p.q, Q * size, rtol=1e-12)
    assert p.meta["q_unit_from"] == "header" and not p.meta["sigma_estimated"]


@pytest.mark.parametrize("header", ["Q,I,Di", "q I sigma"])
def test_header_without_unit_needs_q_unit(tmp_path, header):
    sep = "," if "," in header else " "
    path = write(tmp_path, header + "\n" + rows(sep=sep))
    with pytest.raises(DataFormatError, match="--q-unit"):
        read_profile(path)
    np.testing.assert_allclose(read_profile(path, q_unit="A^-1").q, Q * 10, rtol=1e-12)


def test_four_or_more_columns_take_the_first_three(tmp_path):
    body = "\n".join(f"{x:.6g},{1 + x:.6g},0.01,text,{x}" for x in Q) + "\n"
    p = read_profile(write(tmp_path, "Q,I,Di,note,other\n" + body), q_unit="nm^-1")
    np.testing.assert_allclose(p.sigma, 0.01)


# --- profiles: two columns -----------------------------------------------------------------

def test_two_columns_get_an_estimated_sigma(tmp_path):
    p = read_profile(write(tmp_path, "# q_nm^-1 I\n" + rows(sigma=False)))
    assert p.meta["sigma_estimated"] is True and "median absolute deviation" in \
        p.meta["sigma_method"].replace("MAD", "median absolute deviation")
    assert np.all(p.sigma > 0)                  # never zero, even on a noiseless line


def test_sigma_estimate_recovers_white_noise():
    # Reference: the noise sigma the data were drawn with (0.02). On pure noise the scaled
    # MAD is consistent; 20000 points put the median estimate within about 1 % (5 % allowed).
    rng = np.random.default_rng(0)
    est = estimate_sigma(5.0 + 0.02 * rng.normal(size=20000))
    assert np.median(est) == pytest.approx(0.02, rel=0.05)
    # Poisson counts (sigma = sqrt(1000)) likewise.
    est = estimate_sigma(rng.poisson(1000, size=20000).astype(float))
    assert np.median(est) == pytest.approx(math.sqrt(1000), rel=0.05)


def test_sigma_estimate_between_peaks_and_indexing():
    q, I, s, ql = tetragonal_profile()
    est = estimate_sigma(I)
    # Away from the peaks (0.05 1/nm, about 4 FWHM, from every line) the estimate is the
    # noise sigma 0.02 within 15 % (the median of ~1000 local MADs of 31 points).
    far = np.min(np.abs(q[:, None] - ql[None, :]), axis=1) > 0.05
    assert np.median(est[far] / s[far]) == pytest.approx(1.0, rel=0.15)
    # On the peaks it may be larger (peaks wider than half the window), never much smaller.
    assert np.percentile(est / s, 5) > 0.6


# --- profiles: masked bins, malformed lines, too few points -------------------------------

def test_masked_bins_are_skipped_and_counted(tmp_path):
    body = rows(sep=",").splitlines()
    body[3] = "0.61,nan,0.01"
    body[5] = "0.71,1,0"                       # sigma 0: a masked bin
    body[6] = "0.81,inf,0.1"
    body[7] = "0.91,,0.1"                      # an empty cell
    body[8] = "0.95,1,-1"
    body[9] = "0.97,1,NaN"
    p = read_profile(write(tmp_path, "q_nm^-1,I,sigma\n" + "\n".join(body) + "\n"))
    assert p.meta["masked_bins"] == 6 and len(p.q) == len(Q) - 6
    assert np.all(np.isfinite(p.I)) and np.all(p.sigma > 0)


def test_text_in_a_number_column_mid_file_names_line_and_column(tmp_path):
    body = rows(sep=",").splitlines()
    body[12] = "1.5,abc,0.1"
    path = write(tmp_path, "q_nm^-1,I,sigma\n" + "\n".join(body) + "\n")
    with pytest.raises(DataFormatError, match=r"line 14, column 'I': expected a number"):
        read_profile(path)


def test_too_few_usable_points(tmp_path):
    body = [f"{x:.4g} nan 0.1" for x in Q[:30]] + [f"{x:.4g} 1 0.1" for x in Q[30:35]]
    path = write(tmp_path, "# q_nm^-1 I sigma\n" + "\n".join(body) + "\n")
    with pytest.raises(DataFormatError, match=r"5 usable points of 35 \(30 masked bins.*at "
                                              r"least 10"):
        read_profile(path)


# --- profiles: 2theta and --q-range ---------------------------------------------------------

@pytest.mark.parametrize("header, to_degrees", [("# 2theta I sigma", 1.0),
                                                ("# 2th_deg I sigma", 1.0),
                                                ("tth I sigma", 1.0),
                                                ("# 2theta_rad I sigma", 180 / math.pi)])
def test_two_theta_is_converted_with_the_wavelength(tmp_path, header, to_degrees):
    tth = np.linspace(0.2, 3.0, 40) if to_degrees == 1.0 else np.radians(np.linspace(0.2, 3, 40))
    path = write(tmp_path, header + "\n" + rows(tth))
    with pytest.raises(DataFormatError, match=r"is in 2theta.*give --wavelength"):
        read_profile(path)
    p = read_profile(path, wavelength=0.15406)             # nm: Cu K-alpha
    theta = np.radians(tth * to_degrees) / 2
    np.testing.assert_allclose(p.q, 4 * np.pi * np.sin(theta) / 0.15406, rtol=1e-12)
    assert p.meta["axis"] == "2theta" and p.meta["wavelength_nm"] == 0.15406


@pytest.mark.parametrize("text, nm", [("0.15406nm", 0.15406), ("0.15406 nm", 0.15406),
                                      ("1.5406A", 0.15406), ("1.5406 Å", 0.15406)])
def test_wavelength_with_its_unit(text, nm):
    assert parse_wavelength(text) == pytest.approx(nm, rel=1e-12)


@pytest.mark.parametrize("text, fragment", [("1.54", "give its unit"), ("1.54 eV", "unknown"),
                                            ("abc", "number with its unit"),
                                            ("1000nm", "outside")])
def test_wavelength_refused(text, fragment):
    with pytest.raises(DataFormatError, match=fragment):
        parse_wavelength(text)


def test_q_range_cuts_profiles_in_inverse_nm(tmp_path):
    path = write(tmp_path, "# q_A^-1 I sigma\n" + rows())       # q from 5 to 30 1/nm
    p = read_profile(path, q_range=(10.0, 20.0))
    assert p.q.min() >= 10.0 and p.q.max() <= 20.0
    assert p.meta["outside_q_range"] == len(Q) - len(p.q) > 0
    with pytest.raises(DataFormatError, match="QMIN < QMAX"):
        read_profile(path, q_range=(20.0, 10.0))


# --- peak lists -------------------------------------------------------------------------------

# Expected q and q_err (1/nm); from d: q = 2 pi / d, q_err = q d_err / d.
@pytest.mark.parametrize("header, row, q_unit, q_nm, q_err_nm", [
    ("sample,q_nm^-1,q_err_nm^-1", "A,0.5,0.01", None, 0.5, 0.01),
    ("sample,q [1/A],q_err", "A,0.05,0.001", None, 0.5, 0.01),
    ("sample,q,q_err", "A,0.05,0.001", "A^-1", 0.5, 0.01),
    ("sample,d [A],d_err", "A,100,1", None, 2 * math.pi / 10, 2 * math.pi / 1000),
    ("sample,d_nm,d_err", "A,10,0.1", None, 2 * math.pi / 10, 2 * math.pi / 1000),
    ("sample,q,q_err,unit", "A,0.5,0.01,nm^-1", "A^-1", 0.5, 0.01),   # a unit column wins
])
def test_peak_list_units_without_a_unit_column(tmp_path, header, row, q_unit, q_nm, q_err_nm):
    (pl,) = read_peak_list(write(tmp_path, f"{header}\n{row}\n", "p.csv"), q_unit)
    assert pl.q[0] == pytest.approx(q_nm, rel=1e-12)
    assert pl.q_err[0] == pytest.approx(q_err_nm, rel=1e-12)


@pytest.mark.parametrize("header, row, q_unit, fragments", [
    ("sample,q,q_err", "A,0.5,0.01", None, ["no unit for q", "'unit'", "q_nm^-1", "--q-unit"]),
    ("sample,d,d_err", "A,10,0.1", "A^-1", ["no unit for d", "d_nm", "--q-unit is for q"]),
    ("sample,q_nm^-1,q_err", "A,0.5,0.01", "A^-1", ["differs"]),
    ("sample,q,unit", "A,0.5,nm^-1", None, ["'q_err'", "1-sigma error", "profile"]),
])
def test_peak_list_unit_errors_say_what_to_do(tmp_path, header, row, q_unit, fragments):
    with pytest.raises(DataFormatError) as err:
        read_peak_list(write(tmp_path, f"{header}\n{row}\n", "p.csv"), q_unit)
    for frag in fragments:
        assert frag in str(err.value)


def test_hkl_of_one_two_or_three_indices(tmp_path):
    body = ('sample,q,q_err,unit,hkl\nA,0.5,0.01,nm^-1,"(1,1)"\nA,0.6,0.01,nm^-1,2\n'
            'A,0.7,0.01,nm^-1,1 0 1\nA,0.8,0.01,nm^-1,1 0\n')
    (pl,) = read_peak_list(write(tmp_path, body, "p.csv"))
    # As lattices.py labels lines: 2D (h, k, 0), lamellar (h, 0, 0).
    assert pl.hkl == [(1, 1, 0), (2, 0, 0), (1, 0, 1), (1, 0, 0)]


def test_q_range_keeps_the_peaks_inside(tmp_path):
    body = "sample,q,q_err,unit\nA,0.5,0.01,nm^-1\nA,0.9,0.01,nm^-1\nA,2,0.01,nm^-1\n"
    (pl,) = read_peak_list(write(tmp_path, body, "p.csv"), q_range=(0.4, 1.0))
    np.testing.assert_allclose(pl.q, [0.5, 0.9])
    assert pl.meta == {"q_range": [0.4, 1.0], "outside_q_range": 1}


def test_unreadable_file_is_a_data_format_error(tmp_path, monkeypatch):
    # Permissions cannot make a file unreadable to root (the test machine's user): the read
    # itself is made to fail as a file without read permission does.
    path = write(tmp_path, "# q_nm^-1 I sigma\n" + rows())

    def refuse(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_text", refuse)
    with pytest.raises(DataFormatError, match="cannot read it .Permission denied"):
        read_profile(path)


# --- a real measured file -------------------------------------------------------------------

def test_real_profile_reads_with_q_unit_and_counts_its_nan_row():
    # Q,I,Di header, q in A^-1 without a unit in the file, one NaN row (line 9).
    with pytest.raises(DataFormatError, match="--q-unit"):
        read_profile(REAL)
    p = read_profile(REAL, q_unit="A^-1")
    assert p.meta["masked_bins"] == 1 and len(p.q) == 499
    assert p.q[0] == pytest.approx(0.050184, rel=1e-9)         # 0.0050184 A^-1 in 1/nm
    assert np.all(np.diff(p.q) > 0) and np.all(p.sigma > 0)


# --- the command: notes, JSON keys, one line and exit status 2 on bad input -----------------

def test_cli_two_column_profile_note_and_json_keys(tmp_path):
    q, I, _, _ = tetragonal_profile()
    I[100] = np.nan                                            # one masked bin
    body = "\n".join(f"{x:.6f} {y:.6g}" for x, y in zip(q, I))
    path = write(tmp_path, "# q_nm^-1 I\n" + body + "\n", "two.dat")
    code, out, err = cli(path, "--json", "--lattice", "tetragonal,hexagonal")
    assert code == 0, err
    assert f"sigma not in {path}: estimated from the scatter of I" in err
    assert f"{path}: 1 masked bins (NaN/inf I or sigma <= 0) skipped" in err
    (s,) = json.loads(out)["samples"]
    assert s["sigma_estimated"] is True and s["masked_bins"] == 1
    assert {"sample", "source", "decided", "verdict", "competitors", "score_no_lattice",
            "solutions", "fitted_peaks"} <= set(s)             # the existing keys stay
    assert s["solutions"][0]["lattice"] == "tetragonal"


def test_cli_real_profile(tmp_path):
    # The low-q beam-stop region is left out with --q-range (1/nm), as a user would.
    code, out, err = cli(REAL, "--q-unit", "A^-1", "--q-range", "0.2", "2.0", "--json",
                         "--lattice", "cubic-Pn3m,cubic-Ia3d,cubic-Im3m")
    assert code == 0, err
    (s,) = json.loads(out)["samples"]
    assert s["masked_bins"] == 1 and s["sigma_estimated"] is False
    assert "1 masked bins" in err and err.count("\n") == 1


def test_cli_two_theta_profile_with_wavelength(tmp_path):
    # A cubic Ia3d profile (a = 14 nm) written in 2theta for Cu K-alpha: --wavelength brings
    # it back to q, and the cell within 3.5 reported errors.
    q = np.linspace(0.3, 2.0, 1400)
    _, X = lines(get_lattice("cubic-Ia3d"), 6)
    ql = np.sort(q_of(X, [1 / 14.0 ** 2]))
    ql = ql[(ql > 0.35) & (ql < 1.9)][:8]
    I, s = synthetic_profile(q, ql, 2.0 * np.exp(-ql), np.full(len(ql), 0.012), 0.5,
                             (0.5, 2.0), 0.02, np.random.default_rng(1))
    tth = np.degrees(2 * np.arcsin(q * 0.15406 / (4 * np.pi)))
    body = "\n".join(f"{float(a)!r} {b:.6g} {c:.4g}" for a, b, c in zip(tth, I, s))
    path = write(tmp_path, "# 2th_deg I sigma\n" + body + "\n", "tth.xy")
    code, out, err = cli(path, "--wavelength", "1.5406A", "--json",
                         "--lattice", "cubic-Ia3d,cubic-Pn3m")
    assert code == 0, err
    best = json.loads(out)["samples"][0]["solutions"][0]
    assert best["lattice"] == "cubic-Ia3d" and abs(best["a"] - 14.0) < 3.5 * best["a_err"]


BAD_INPUTS = {
    "binary": (b"\x7fELF\x02\x01\x01\x00\xff\xfe\x00\x00", ["not a text file"]),
    "nul": (b"# q_nm^-1 I sigma\n\x00\x00\x00\n", ["not a text file"]),
    "empty": (b"", ["no data lines"]),
    "no finite points": (b"# q_nm^-1 I sigma\n" + b"0.1 nan 0.1\n0.2 inf 0.1\n0.3 1 0\n",
                         ["0 usable points", "3 masked bins"]),
    "2theta": (b"# 2theta I sigma\n" + rows(np.linspace(0.2, 3, 20)).encode(),
               ["is in 2theta", "give --wavelength"]),
    "no unit": (b"Q,I,Di\n" + rows(sep=",").encode(), ["q unit", "--q-unit"]),
}


@pytest.mark.parametrize("name", sorted(BAD_INPUTS))
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, name):
    data, fragments = BAD_INPUTS[name]
    path = tmp_path / "bad.dat"
    path.write_bytes(data)
    code, _, err = cli(path)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("phasefit: error: ")
    for frag in fragments:
        assert frag in err


@pytest.mark.parametrize("options, fragment", [
    (["--q-range", "2", "1"], "QMIN < QMAX"),
    (["--q-range", "-1", "1"], "QMIN < QMAX"),
    (["--q-range", "nan", "1"], "not a finite number"),
    (["--wavelength", "1.54"], "give its unit"),
])
def test_cli_bad_options_are_one_line_and_status_2(tmp_path, options, fragment):
    path = write(tmp_path, "# q_nm^-1 I sigma\n" + rows())
    code, _, err = cli(path, *options)
    assert code == 2 and err.count("\n") == 1 and fragment in err, err
