"""Property-based fuzzing of `phasefit assess`: numbers, names and encodings.

Whatever the file holds, the command ends with exit status 0, 1 or 2, never with an
exception (in this process an escaping exception is a traceback for a user), and writes
nothing outside --out except its lock file beside it. The budget is fixed (derandomized,
150 examples plus three explicit ones, ~10 s), so the test is the same in every CI run.
"""

import contextlib
import csv
import io
import os
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from phasefit.cli.main import main

COLUMNS = ["sample", "lattice", "a", "a_err", "c", "c_err", "phi_apolar", "phi_err"]

# Numbers: mostly near a real measurement, with exponents, signs and spellings that broke
# the tool before (1e308, 1e-308, 1e-10 errors, underscores, full-width digits, nan).
_exponent = st.one_of(st.just(0), st.integers(-12, 12), st.sampled_from([-320, -308, 308, 400]))
_plain = st.builds(lambda m, e: f"{m:.6g}e{e}" if e else f"{m:.6g}",
                   st.floats(-2, 20, allow_nan=False), _exponent)
_odd = st.sampled_from(["", " ", "nan", "-inf", "1_2.0149", "\uff11\uff10", "1e", "abc",
                        "0", "-0", "1,5", "\u0663", "7.8264", "0.999999", "1e-6"])
number = st.one_of(_plain, _plain, _plain, _odd)
name = st.one_of(st.from_regex(r"[A-Za-z0-9 _-]{1,12}", fullmatch=True), st.text(st.characters(blacklist_categories=("Cs",)), min_size=0, max_size=40),
                 st.sampled_from(["s/1", "s_1", "\u00c51", "\u00d81", "..", ".", "CON", "a" * 260,
                                  "B\u20281", "x\ny", "\ufeffS"]))
lattice = st.sampled_from(["tetragonal"] * 4 + ["hexagonal", "unknown", "cubic", "", "P4/mmm",
                                                "tetragnal", "191"])

def _scaled(value):
    # A real measurement's number, now and then off by orders of magnitude.
    return st.one_of(*[st.just(value)] * 10, _exponent.map(lambda e: f"{value}e{e}"), _odd)


realistic = st.tuples(name, lattice, _scaled(10.0), _scaled(0.05), _scaled(7.5), _scaled(0.05),
                      _scaled(0.45), _scaled(0.02))
row = st.one_of(realistic, realistic,
                st.tuples(name, lattice, number, number, number, number, number, number))
encoding = st.sampled_from(["utf-8", "utf-8", "utf-8-sig", "utf-16", "latin-1", "cp1252"])


CODES = []     # exit statuses seen, for a look at the spread (pytest -s)


def _files(base):
    return {p.relative_to(base).as_posix() for p in base.rglob("*")}


_GOOD = ("G1", "tetragonal", "10.0", "0.05", "7.5", "0.05", "0.45", "0.02")
_HEX = ("\u00c51", "unknown", "10.0", "0.05", "7.5", "0.05", "0.45", "0.02")


@example(rows=[_GOOD, _HEX], enc="utf-8-sig", keep_going=False, extra=[])
@example(rows=[_GOOD, ("s/1", "hexagonal", "1e308", "1e306", "1e308", "1e306", "0.45", "0.02"),
               ("s_1",) + _GOOD[1:]], enc="utf-8", keep_going=True, extra=["--json"])
@example(rows=[("B\u20281",) + _GOOD[1:], ("x" * 260,) + _GOOD[1:]], enc="utf-8",
         keep_going=True, extra=[])
@settings(max_examples=150, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(rows=st.lists(row, min_size=0, max_size=3), enc=encoding, keep_going=st.booleans(),
       extra=st.sampled_from([[], ["--json"], ["--seed", "3"]]))
def test_assess_never_crashes_and_writes_only_its_folder(rows, enc, keep_going, extra):
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        (base / "in").mkdir()
        text = io.StringIO()
        csv.writer(text, lineterminator="\n").writerows([COLUMNS, *rows])
        data = text.getvalue().encode(enc, errors="replace")
        (base / "in" / "f.csv").write_bytes(data)
        before = _files(base)
        argv = ["assess", str(base / "in" / "f.csv"), "--out", str(base / "out" / "rep"),
                "--no-plots", "--max-steps", "20", "--walkers", "8", *extra]
        if keep_going:
            argv.append("--keep-going")
        sink = io.StringIO()
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            code = main(argv)
        assert code in (0, 1, 2), sink.getvalue()
        CODES.append(code)
        assert "Traceback" not in sink.getvalue()
        new = _files(base) - before
        outside = {p for p in new if not (p == "out/rep" or p.startswith("out/rep/"))}
        assert outside <= {"out", "out/.rep.lock"}, outside
        if code == 2:
            assert not (base / "out" / "rep").exists()      # a refused run writes no report
        else:
            assert (base / "out" / "rep" / "phasefit-manifest.json").is_file()
        assert os.listdir(base / "in") == ["f.csv"]
