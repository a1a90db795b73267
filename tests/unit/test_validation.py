"""Every option and every input checked against a stated range before any work: one line
"phasefit: error: ..." and exit status 2, never a traceback nor a wrong output.

Each case reproduces a failure that an earlier version had: oversized requests, tracebacks,
exports through symlinks, wrong output without an error, control characters.
"""

import errno
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from phasefit.cli.main import main
from phasefit.errors import DataFormatError
from phasefit.scattering import fit_peaks, read_peak_list, read_profile, synthetic_profile


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line_error(code, err, *fragments):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("phasefit: error: "), err
    for fragment in fragments:
        assert fragment in err, err


# -- peak lists and profiles -------------------------------------------------------------
@pytest.mark.parametrize("row, fragments", [
    ("A,1e-200,1e-203,nm", ["line 2", "'d'", "outside"]),          # ZeroDivisionError before
    ("A,1e200,1e197,nm", ["line 2", "'d'", "outside"]),            # OverflowError before
    ("A,0.5,1e-300,nm^-1", ["line 2", "'q_err'", "relative error"]),   # RuntimeWarnings before
])
def test_peak_values_outside_their_range(capsys, tmp_path, row, fragments):
    kind = "q" if "nm^-1" in row else "d"
    path = tmp_path / "p.csv"
    path.write_text(f"sample,{kind},{kind}_err,unit\n{row}\nA,0.7,0.001,nm^-1\n".replace(
        "A,0.7,0.001,nm^-1", "A,0.7,0.001,nm^-1" if kind == "q" else "A,9.0,0.01,nm"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")                # no NumPy RuntimeWarning either
        code, _, err = run(capsys, "index", path)
    one_line_error(code, err, *fragments)


def test_assess_peaks_with_an_absurd_d_is_one_line(capsys, tmp_path):
    peaks = tmp_path / "p.csv"
    peaks.write_text("sample,d,d_err,unit\nS,1e200,1e197,nm\n")
    rows = tmp_path / "in.csv"
    rows.write_text("sample,lattice,phi_apolar,phi_err\nS,tetragonal,0.45,0.02\n")
    code, _, err = run(capsys, "assess", rows, "--peaks", peaks, "--out", tmp_path / "r")
    one_line_error(code, err, "--peaks", "outside")
    assert not (tmp_path / "r").exists()


def test_a_huge_csv_field_is_one_line(capsys, tmp_path):
    path = tmp_path / "p.csv"
    path.write_text('sample,q,q_err,unit\n"' + "x" * 140_000 + '",0.5,0.01,nm^-1\n')
    code, _, err = run(capsys, "index", path)
    one_line_error(code, err, "line", "not valid CSV")


def profile_text(scale_i=1.0, scale_s=1.0):
    q = np.linspace(0.3, 2.0, 600)
    I, s = synthetic_profile(q, np.array([0.6, 1.2]), np.array([2.0, 1.0]),
                             np.array([0.02, 0.02]), 0.5, (0.5, 2.0), 0.02,
                             np.random.default_rng(0))
    return q, I * scale_i, s * scale_s


@pytest.mark.parametrize("scale_i, scale_s", [(1.0, 1e-300), (1e300, 1.0)])
def test_profile_whose_sigma_is_not_an_error_of_i(capsys, tmp_path, scale_i, scale_s):
    q, I, s = profile_text(scale_i, scale_s)
    path = tmp_path / "p.dat"
    path.write_text("# q_nm^-1 I sigma\n" + "\n".join(f"{a:.17g} {b:.17g} {c:.17g}"
                                                      for a, b, c in zip(q, I, s)) + "\n")
    code, _, err = run(capsys, "index", path)
    one_line_error(code, err, "'sigma'", "|I| / sigma")


def test_fit_does_not_depend_on_the_unit_of_i():
    q, I, s = profile_text()
    plain = fit_peaks(q, I, s)
    tiny, huge = (fit_peaks(q, I * 2.0 ** k, s * 2.0 ** k) for k in (-900, 900))
    assert len(plain) == len(tiny) == len(huge) == 2
    np.testing.assert_array_equal(tiny.q, huge.q)          # the same fit in units of sigma
    np.testing.assert_array_equal(tiny.area * 2.0 ** 900, huge.area * 2.0 ** -900)
    assert np.all(np.isfinite(huge.area_err)) and np.all(huge.area_err > 0)
    assert np.all(np.abs(huge.q - plain.q) < 3 * plain.q_err)
    np.testing.assert_allclose(huge.area * 2.0 ** -900, plain.area, rtol=1e-3)


# -- --scheduler, topology, interrupted -------------------------------------------------------
@pytest.mark.parametrize("address", ["garbage", "", "tcp://", "::::", "tcp://localhost:abc",
                                     "inproc://x", "ucx://host:1", "tls://host:8786",
                                     "file:///tmp/x", "tcp://host:0", "tcp://host:70000"])
def test_scheduler_is_parsed_before_anything(capsys, tmp_path, address):
    rows = tmp_path / "in.csv"
    rows.write_text("sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err\n"
                    "S,tetragonal,10,0.05,7.5,0.05,0.45,0.02\n")
    code, _, err = run(capsys, "assess", rows, "--out", tmp_path / "r", "--scheduler", address)
    one_line_error(code, err, "--scheduler", "tcp://HOST:PORT")
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("argv, fragment", [
    (["--pictures", "x.png", "--c-over-a", "0"], "--c-over-a"),      # ZeroDivisionError before
    (["--out", "x.png", "--alpha-max", "-5"], "--alpha-max"),        # drew 0 <= alpha <= -5
])
def test_topology_ranges(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "topology", "191", *argv)
    one_line_error(code, err, fragment, "expected")
    assert not (tmp_path / "x.png").exists()


# -- sizes and ranges -------------------------------------------------------------------------
@pytest.mark.parametrize("argv, fragments", [
    (["--cells", "4294967296", "4294967296", "1"], ["--cells", "[1, 1000]"]),
    (["--cells", "1000", "1000", "1000"], ["triangles", "limit"]),
    (["--a", "1e308"], ["--a", "[1e-06, 1e+06]"]),                   # an STL of inf before
    (["--a", "1e-320"], ["--a", "[1e-06, 1e+06]"]),                  # all zeros before
])
def test_surface_sizes_and_lengths(capsys, tmp_path, argv, fragments):
    code, _, err = run(capsys, "surface", "ss", "--omega0", "0.5", "--out", tmp_path / "x.stl",
                       *argv)
    one_line_error(code, err, *fragments)
    assert not (tmp_path / "x.stl").exists()


def test_triangle_estimate_is_an_exact_integer():
    from phasefit.mesh import estimated_triangles

    one = estimated_triangles("ss", 0.5, 0.5, cells=1)
    huge = estimated_triangles("ss", 0.5, 0.5, cells=2 ** 64)        # int64 wraps this to 0
    assert isinstance(huge, int) and huge == one * 2 ** 64


@pytest.mark.parametrize("edge", ["0.001", "1e-6"])
def test_series_refuses_what_would_not_fit_with_the_estimate(capsys, edge):
    code, _, err = run(capsys, "series", "ss", "--omega0", "0.5", "--edge-length", edge)
    one_line_error(code, err, "GiB", "use --edge-length 0.00")
    suggested = float(err.split("use --edge-length ")[1].split()[0])
    from phasefit.cli.levelsets import SERIES_BYTES_PER_TRIANGLE, SERIES_MAX_BYTES
    from phasefit.mesh import estimated_triangles

    need = math.ceil(estimated_triangles("ss", 0.5, suggested)) * SERIES_BYTES_PER_TRIANGLE
    assert need <= SERIES_MAX_BYTES * 1.1          # the suggestion (about) fits


@pytest.mark.parametrize("argv, fragment", [
    (["--scan", "-1", "1e308", "--steps", "5"], "--scan"),
    (["--scan", "-1", "1", "--steps", "1000000000"], "--steps"),
    (["--h-times-a", "1e308"], "--h-times-a"),
])
def test_cmc_ranges(capsys, argv, fragment):
    code, _, err = run(capsys, "cmc", "ss", "--omega0", "0.5", *argv)
    one_line_error(code, err, fragment, "expected")


@pytest.mark.parametrize("snr", ["0", "-1", "0.5"])
def test_min_snr_range(capsys, tmp_path, snr):
    path = tmp_path / "p.csv"
    path.write_text("sample,q,q_err,unit\nA,0.5,0.01,nm^-1\n")
    code, _, err = run(capsys, "index", path, "--min-snr", snr)
    one_line_error(code, err, "--min-snr", "[1, 10000]")


# -- the terminal -------------------------------------------------------------------------------
def test_escape_sequences_in_names_do_not_reach_the_terminal(capsys, tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("sample,q,q_err,unit\n\x1b[2J\x1b]0;owned\x07X,0.5,0.01,nm^-1\n"
                    "\x1b[2J\x1b]0;owned\x07X,0.5,0.01,nm^-1\n")
    code, out, err = run(capsys, "index", path)
    assert code == 2 and "\x1b" not in err and "\\x1b" in err and "\x07" not in err
    path.write_text("sample,q,q_err,unit\n\x1b[31mX,0.5,0.01,nm^-1\n\x1b[31mX,0.9,0.01,nm^-1\n")
    code, out, err = run(capsys, "index", path)
    assert code == 0 and "\x1b" not in out and "\\x1b[31mX" in out


# -- exports -------------------------------------------------------------------------------------
SURFACE = ["surface", "ss", "--omega0", "0.5", "--edge-length", "0.2"]


def test_surface_never_writes_through_a_symlink(capsys, tmp_path):
    target = tmp_path / "elsewhere.stl"
    link = tmp_path / "x.stl"
    link.symlink_to(target)                                  # dangling
    code, _, err = run(capsys, *SURFACE, "--out", link)
    one_line_error(code, err, "symbolic link")
    assert not target.exists()
    target.write_bytes(b"precious")
    code, _, err = run(capsys, *SURFACE, "--out", link, "--force")
    one_line_error(code, err, "symbolic link")
    assert target.read_bytes() == b"precious"


def test_a_failed_export_keeps_the_previous_file(capsys, tmp_path, monkeypatch):
    out = tmp_path / "x.stl"
    assert run(capsys, *SURFACE, "--out", out)[0] == 0
    before = out.read_bytes()
    import phasefit.mesh as mesh
    from phasefit.errors import PhasefitError

    def full_disk(m, path, overwrite=False):
        with open(path, "wb") as fh:
            fh.write(b"solid truncated")
        raise PhasefitError(f"cannot write {path}: {errno.errorcode[errno.ENOSPC]}")

    monkeypatch.setattr(mesh, "write_mesh", full_disk)
    code, _, err = run(capsys, *SURFACE, "--out", out, "--force", "--a", "10")
    one_line_error(code, err, "cannot write")
    assert out.read_bytes() == before
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


# -- the readers, fuzzed (bounded: derandomized, 150 examples each) ---------------------------
_cell = st.one_of(st.sampled_from(["0.5", "1e-200", "1e200", "1e-300", "-1", "0", "nan", "inf",
                                   "", "A", "nm", "nm^-1", "A^-1", "x" * 200, "1 0 1", '"']),
                  st.text(max_size=12))
_line = st.lists(_cell, min_size=1, max_size=6).map(",".join)
_FUZZ = settings(max_examples=150, derandomize=True, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture])


@_FUZZ
@given(header=st.sampled_from(["sample,q,q_err,unit", "sample,d,d_err,unit",
                               "sample,q,q_err,unit,hkl", "sample,q,unit"]),
       lines=st.lists(_line, max_size=6))
def test_peak_list_reader_raises_nothing_but_data_format_errors(tmp_path, header, lines):
    path = tmp_path / "fuzz.csv"
    path.write_text(header + "\n" + "\n".join(lines) + "\n", encoding="utf-8",
                    errors="surrogatepass")
    try:
        peaks = read_peak_list(path)
    except DataFormatError:
        return
    for p in peaks:
        assert np.all((p.q >= 1e-4) & (p.q <= 1e3)) and np.all(p.q_err >= 1e-9 * p.q)


_number = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.sampled_from(["1e-300", "1e300", "0", "-1", "x", "1e"]))


@_FUZZ
@given(rows=st.lists(st.lists(_number, min_size=2, max_size=4).map(" ".join), max_size=8))
def test_profile_reader_raises_nothing_but_data_format_errors(tmp_path, rows):
    path = tmp_path / "fuzz.dat"
    path.write_text("# q_nm^-1 I sigma\n" + "\n".join(rows) + "\n")
    try:
        p = read_profile(path)
    except DataFormatError:
        return
    assert np.all(np.abs(p.I) <= 1e12 * p.sigma) and np.all(p.sigma > 0)


# -- the fast commands' options, fuzzed ----------------------------------------------------
_value = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                   st.sampled_from(["0", "-1", "1", "0.5", "1e-320", "1e308", "", "x", "0x1",
                                    "nan", "-inf", "1e", "--json", "ss", "g", "\x1b[31m"]))
_FAST_COMMANDS = [
    lambda f, v, w: ["family", f, "--omega0", v],
    lambda f, v, w: ["family", f, "--omega0", v, "--json"],
    lambda f, v, w: ["family", f],
    lambda f, v, w: ["omega0", f, "--c-over-a", v],
    lambda f, v, w: ["landmarks", f, "--json"],
    lambda f, v, w: ["cmc-table", f, "--omega0", v, "--h-times-a", w],
    lambda f, v, w: ["cmc-table", f, "--omega0", v, "--h-times-a", w, "--json"],
]


@settings(max_examples=120, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(command=st.sampled_from(_FAST_COMMANDS),
       family=st.sampled_from(["ss", "ht", "p", "d", "gyroid", "H'-T", "tet", "", "x" * 300]),
       value=_value, other=_value)
def test_fast_commands_answer_or_refuse_in_one_line(capsys, command, family, value, other):
    # Whatever the values, a fast command answers (exit 0, output on stdout) or refuses: exit
    # 2 with one "phasefit: error:" line (argparse's usage line before it for a malformed
    # option), never a traceback; and no control character reaches the terminal.
    try:
        code = main(command(family, value, other))
    except SystemExit as exc:             # argparse: a malformed option or value
        code = exc.code
    out = capsys.readouterr()
    assert code in (0, 2), (code, out.err)
    assert "Traceback" not in out.err
    assert "\x1b" not in out.out + out.err
    if code == 0:
        assert out.out and not out.err.strip().startswith("phasefit: error")
    else:
        assert out.err.strip().splitlines()[-1].startswith("phasefit: error: ") \
            or "error:" in out.err.strip().splitlines()[-1], out.err
