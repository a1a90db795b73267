"""Reading peak lists and 1D profiles; writing ``assess`` input rows.

No fitting here: unit conversion and, for profiles without sigma, a robust noise estimate.

Peak list CSV (one peak per row; column names case-insensitive):

=========== ======== ===================================================================
column      required meaning
=========== ======== ===================================================================
sample      yes      text id; the rows of one sample need not be adjacent
q or d      yes      peak position: scattering vector q or spacing d = 2 pi / q; the name
                     may carry the unit: ``q_nm^-1``, ``q [1/A]``, ``d_nm``, ``d [A]``
q_err/d_err yes      its 1-sigma error (> 0), same unit (or its own: ``q_err_nm^-1``)
unit        no       per row: nm^-1 or A^-1 (Å⁻¹, 1/nm, 1/A, ...) for q; nm or A (Å) for
                     d. Without it the unit comes from the column name, else (q only)
                     from the caller (``--q-unit``)
intensity   no       integrated intensity (any unit), carried along
hkl         no       user-assigned reflection, read and reported: ``1 0 1``; ``1 1`` or
                     ``(1,1)`` for 2D lattices, read as (h, k, 0); ``2`` for lamellar,
                     read as (h, 0, 0) (as :mod:`.lattices` labels lines)
=========== ======== ===================================================================

1D profile (pyFAI ``.dat``, ``.chi``, ``.xy``, ``.csv`` ...): whitespace-, comma- or
semicolon-separated columns

=========== ======== ===================================================================
column      required meaning
=========== ======== ===================================================================
q or 2theta yes      q (unit from the header or the caller), or 2theta (degrees unless
                     the header says ``rad``; needs the wavelength: q = 4 pi sin(theta) /
                     lambda)
I           yes      intensity (any unit); NaN/inf marks a masked bin
sigma       no       1-sigma error of I; NaN/inf or <= 0 marks a masked bin. Without it,
                     sigma is estimated from the scatter of I
                     (:func:`~.peaks.estimate_sigma`)
(more)      no       columns after the third are ignored
=========== ======== ===================================================================

Header lines are ``#`` lines and, before the first data row, lines of text. The last one
whose first name is an axis names the columns: ``# q_nm^-1 I sigma``, ``# q [1/nm]``,
``# q(nm-1) I(q) err``, ``# q_A^-1 I sigma``, ``q [A^-1]``, ``Q,I,Di`` (no unit: the caller
gives it), ``# 2theta I sigma``, ``# 2th_deg I``, ``tth I``. q units are written ``nm^-1``,
``nm-1``, ``1/nm``, ``A^-1``, ``A-1``, ``1/A``, ``Å^-1``, ``1/Å`` (see ``Q_UNITS``). Masked bins
are skipped and counted (``Profile.meta["masked_bins"]``); a profile needs at least
``MIN_PROFILE_POINTS`` usable points. Text in a number column below the first data row is an
error.

All positions are returned in 1/nm. Every problem raises :class:`DataFormatError` naming
the file, the line, the column and what was wrong.

Ranges (checked on reading, before any numerics): a peak's q (from d: 2 pi / d) lies in
[1e-4, 1e3] 1/nm (d from 6.3e-3 to 6.3e4 nm), its error q_err in [1e-9, 1] x q. A profile's
points have |I| / sigma at most 1e12 (sigma > 0 as given). A wavelength lies in [1e-3, 10]
nm. A CSV field is at most 131,072 characters.
"""

import csv
import math
from array import array
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import replaced_file
from ..errors import DataFormatError
from .peaks import SIGMA_WINDOW, estimate_sigma

__all__ = ["PeakList", "Profile", "read_peak_list", "read_profile", "is_peak_list",
           "expand_inputs", "Q_UNITS", "D_UNITS", "ANGLE_UNITS", "parse_q_unit",
           "parse_wavelength", "check_q_range", "write_assess_rows",
           "ASSESS_COLUMNS", "spreadsheet_cell", "FORMULA_START", "MIN_PROFILE_POINTS"]

#: q units and their size in 1/nm.
Q_UNITS = {"nm^-1": 1.0, "nm-1": 1.0, "1/nm": 1.0, "nm⁻¹": 1.0, "a^-1": 10.0, "a-1": 10.0,
           "1/a": 10.0, "å^-1": 10.0, "å-1": 10.0, "1/å": 10.0, "å⁻¹": 10.0, "a⁻¹": 10.0,
           "angstrom^-1": 10.0, "1/angstrom": 10.0, "angstrom-1": 10.0, "1/ang": 10.0,
           "ang^-1": 10.0, "ang-1": 10.0}
#: d units and their size in nm.
D_UNITS = {"nm": 1.0, "a": 0.1, "å": 0.1, "angstrom": 0.1, "\u212b": 0.1}

#: The q range of a peak (1/nm) and the range of its relative error q_err / q.
Q_RANGE = (1e-4, 1e3)
REL_ERR_RANGE = (1e-9, 1.0)
#: Largest |I| / sigma of a profile point: beyond it sigma is not an error of I (and the
#: squared residuals of the fit overflow).
MAX_SNR = 1e12
#: Fewest usable points of a profile: fewer cannot hold a peak and its background.
MIN_PROFILE_POINTS = 10
#: Accepted wavelengths (nm) of 2theta profiles: hard X-rays to cold neutrons.
WAVELENGTH_RANGE = (1e-3, 10.0)

_PEAK_COLUMNS = ("sample", "q", "d", "q_err", "d_err", "unit", "intensity", "hkl")
PROFILE_SUFFIXES = (".dat", ".txt", ".chi", ".csv", ".xy", ".pdh")
#: The X units a PDH file's XML footer may name, as q units of :data:`Q_UNITS`.
PDH_UNITS = {"n_m^-1": "nm^-1", "a_^-1": "A^-1", "a^-1": "A^-1"}



def _read_text(path):
    """The file's text (a BOM dropped); DataFormatError for a missing, unreadable or
    non-text file."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DataFormatError(f"{path}: no such file") from None
    except UnicodeDecodeError as exc:
        raise DataFormatError(f"{path}: not a text file ({exc.reason})") from None
    except OSError as exc:
        raise DataFormatError(f"{path}: cannot read it ({exc.strerror or exc})") from None
    if "\x00" in text:        # valid UTF-8, but no text file holds NUL characters
        raise DataFormatError(f"{path}: not a text file (it holds NUL bytes)")
    return text


def _given_q_unit(q_unit, found, where, what):
    """The size in 1/nm of the q unit the caller gave, checked against ``found``, the one the
    file names (None when it names none); ``where`` and ``what`` name the latter."""
    given = parse_q_unit(q_unit)
    if given is None:
        raise DataFormatError(f"unknown q unit {q_unit!r}; expected nm^-1 or A^-1")
    if found is not None and given != found:
        raise DataFormatError(f"{where}: {what} differs from the given q unit {q_unit!r}")
    return given


def parse_q_unit(text):
    """Size in 1/nm of the q unit ``text`` (``nm^-1``, ``A^-1``, ...), or None."""
    t = text.strip().lower().replace("\u212b", "å").replace(" ", "")
    return Q_UNITS.get(t)


@dataclass
class PeakList:
    """The peaks of one sample, q in 1/nm, ascending; ``lines`` are the file's line numbers."""

    sample: str
    q: np.ndarray
    q_err: np.ndarray
    intensity: np.ndarray
    hkl: list
    lines: list
    source: str = ""
    meta: dict = field(default_factory=dict)


@dataclass
class Profile:
    """One 1D profile: q (1/nm), I and sigma(I); ``sample`` is the file stem; ``meta`` says
    how it was read (see :func:`read_profile`)."""

    sample: str
    q: np.ndarray
    I: np.ndarray
    sigma: np.ndarray
    source: str = ""
    meta: dict = field(default_factory=dict)


def _where(path, line, column=None):
    return f"{path}, line {line}" + (f", column {column!r}" if column else "")


def is_peak_list(path):
    """Whether ``path`` is a peak-list CSV (its first non-comment line names a ``sample``)."""
    try:
        with open(path, encoding="utf-8-sig", errors="replace") as fh:
            for line in fh:
                s = line.strip()
                if s and not s.startswith("#"):
                    return "sample" in [c.strip().lower() for c in s.split(",")]
    except OSError:
        return False
    return False


def _number(text, path, line, column, positive=False):
    try:
        value = float(text)
    except ValueError:
        raise DataFormatError(f"{_where(path, line, column)}: expected a number, got "
                              f"{text!r}") from None
    if not math.isfinite(value):
        raise DataFormatError(f"{_where(path, line, column)}: expected a finite number, got "
                              f"{text!r}")
    if positive and not value > 0:
        raise DataFormatError(f"{_where(path, line, column)}: expected a value > 0, got "
                              f"{text!r}")
    return value


_PEAK_UNIT_COLUMN = re.compile(r"(q_err|d_err|q|d)[\s_]*[\[(]?\s*(.+?)\s*[\])]?")


def _peak_column(cell):
    """(name, unit size or None) of a peak-list header cell: ``q``, ``q_nm^-1``,
    ``q [1/A]``, ``d_nm``, ``d [A]``, ``q_err (nm^-1)``; other cells as they are."""
    name = cell.strip().lower()
    if name in _PEAK_COLUMNS:
        return name, None
    m = _PEAK_UNIT_COLUMN.fullmatch(name.replace("\u212b", "å"))
    if m:
        units = Q_UNITS if m.group(1).startswith("q") else D_UNITS
        size = units.get(m.group(2).replace(" ", ""))
        if size is not None:
            return m.group(1), size
    return name, None


def _hkl(text, path, line):
    """A user's reflection: ``1 0 1``, ``(1,1)`` (2D: h k 0), ``2`` (lamellar: h 0 0)."""
    parts = [p for p in re.split(r"[\s,;]+", text.strip().strip("()[] ")) if p]
    try:
        hkl = tuple(int(p) for p in parts)
    except ValueError:
        hkl = ()
    if not 1 <= len(hkl) <= 3:
        raise DataFormatError(f"{_where(path, line, 'hkl')}: expected one, two or three whole "
                              f"numbers such as '1 0 1', '1 1' (2D lattices: h k 0) or '2' "
                              f"(lamellar: h 0 0), got {text!r}")
    if len(parts) == 1 and len(parts[0].lstrip("+-")) > 1:
        # '110' could be (1 1 0) or the 110th order: hkl are constraints, so ask
        raise DataFormatError(f"{_where(path, line, 'hkl')}: {text!r} is one number; write "
                              f"the indices apart, e.g. '{' '.join(parts[0].lstrip('+-'))}'")
    if not any(hkl):
        raise DataFormatError(f"{_where(path, line, 'hkl')}: (0 0 0) is no reflection")
    return hkl + (0,) * (3 - len(hkl))       # as lattices.py labels lines: (h, k, 0), (h, 0, 0)


class _SamplePeaks:
    """One sample's peaks while a peak list is read, packed: 32 bytes a peak (q, q_err,
    intensity, line) instead of a tuple of Python objects (~200 bytes), so that a peak list
    of millions of rows costs about its own size in memory. ``hkl`` holds only the rows
    that give one (row index -> 3-tuple)."""

    __slots__ = ("q", "q_err", "intensity", "lines", "hkl")

    def __init__(self):
        self.q, self.q_err, self.intensity = array("d"), array("d"), array("d")
        self.lines = array("q")
        self.hkl = {}

    def add(self, q, q_err, intensity, hkl, line):
        if hkl is not None:
            self.hkl[len(self.q)] = hkl
        self.q.append(q)
        self.q_err.append(q_err)
        self.intensity.append(intensity)
        self.lines.append(line)

    def columns(self):
        """q, q_err, intensity (float arrays) and the file's line numbers (int array)."""
        return (np.frombuffer(self.q, float).copy(), np.frombuffer(self.q_err, float).copy(),
                np.frombuffer(self.intensity, float).copy(),
                np.frombuffer(self.lines, np.int64).copy())


def read_peak_list(path, q_unit=None, q_range=None):
    """Read a peak-list CSV into one :class:`PeakList` per sample (file order of first rows).

    Parameters
    ----------
    path : str or Path
    q_unit : str, optional
        q unit (``nm^-1`` or ``A^-1``) of a q column when the file has no ``unit`` column and
        the column name carries none (``q_nm^-1``, ``q [1/A]``); must agree with a unit in
        the column name. A ``unit`` column, when present, is used instead.
    q_range : (float, float), optional
        Keep only the peaks with QMIN <= q <= QMAX (1/nm); a sample may be left with none.

    Returns
    -------
    list of PeakList
        ``hkl`` entries are 3-tuples (``(h, k, 0)`` for two indices, ``(h, 0, 0)`` for one)
        or None.

    Raises
    ------
    DataFormatError
        Missing or unreadable file, missing columns or unit, bad values (file, line, column).
    """
    path = Path(path)
    fh = _open_text(path)
    with fh:
        return _read_peak_rows(path, fh, q_unit, q_range)


def _open_text(path):
    """``path`` opened for reading text (a BOM dropped); DataFormatError for a missing or
    unreadable file. Decoding errors and NUL bytes are found by :func:`_text_lines`."""
    try:
        return open(path, encoding="utf-8-sig", newline="")
    except FileNotFoundError:
        raise DataFormatError(f"{path}: no such file") from None
    except OSError as exc:
        raise DataFormatError(f"{path}: cannot read it ({exc.strerror or exc})") from None


def _text_lines(path, fh):
    """The lines of the open file ``fh`` one at a time, as ``str.splitlines`` of its whole
    text gives them, without holding the text: a peak list of hundreds of MB stays on disk.

    Raises DataFormatError as :func:`_read_text` does (not text, NUL bytes, unreadable).
    """
    try:
        for physical in fh:
            if "\x00" in physical:    # valid UTF-8, but no text file holds NUL characters
                raise DataFormatError(f"{path}: not a text file (it holds NUL bytes)")
            # newline="" splits at \n, \r and \r\n only; splitlines also at \v, \f, ...
            yield from physical.splitlines()
    except UnicodeDecodeError as exc:
        raise DataFormatError(f"{path}: not a text file ({exc.reason})") from None
    except OSError as exc:
        raise DataFormatError(f"{path}: cannot read it ({exc.strerror or exc})") from None


def _read_peak_rows(path, fh, q_unit, q_range):
    """:func:`read_peak_list` on the open file ``fh``: one row in memory at a time, each
    sample's peaks kept as packed columns (:class:`_SamplePeaks`)."""
    reader = csv.reader(_text_lines(path, fh))

    def data_rows():
        try:
            for i, r in enumerate(reader):
                if any(c.strip() for c in r) and not r[0].lstrip().startswith("#"):
                    yield i + 1, r
        except csv.Error as exc:
            raise DataFormatError(f"{_where(path, reader.line_num)}: not valid CSV "
                                  f"({exc})") from None

    rows = data_rows()
    first = next(rows, None)
    if first is None:
        raise DataFormatError(f"{path}: the file is empty; expected a header line with the "
                              f"columns sample, q (or d), q_err (or d_err), unit")
    hline, header = first
    columns = [_peak_column(h) for h in header]
    header = [c[0] for c in columns]
    header_units = {c[0]: c[1] for c in columns if c[1] is not None}
    if "sample" not in header:
        raise DataFormatError(f"{_where(path, hline)}: missing column 'sample'")
    kind = [k for k in ("q", "d") if k in header]
    if len(kind) != 1:
        raise DataFormatError(f"{_where(path, hline)}: expected exactly one of the columns "
                              f"'q' and 'd', found {len(kind)}")
    kind = kind[0]
    if f"{kind}_err" not in header:
        raise DataFormatError(f"{_where(path, hline)}: missing column {kind + '_err'!r}: "
                              f"each peak needs the 1-sigma error of its position {kind} "
                              f"(same unit), e.g. the error of the fitted peak centre; or "
                              f"give index the 1D profile, whose peaks it fits itself")
    units = Q_UNITS if kind == "q" else D_UNITS
    # The unit: a unit column (per row), else the column name's, else --q-unit (q only).
    file_scale = header_units.get(kind)
    if q_unit is not None and "unit" not in header and kind == "q":
        file_scale = _given_q_unit(q_unit, file_scale, _where(path, hline),
                                   "the q unit in the column name")
    if "unit" not in header and file_scale is None:
        how = ("a column 'unit' (nm^-1 or A^-1), a unit in the column name ('q_nm^-1', "
               "'q [1/A]') or --q-unit" if kind == "q" else
               "a column 'unit' (nm or A) or a unit in the column name ('d_nm', 'd [A]'); "
               "--q-unit is for q columns")
        raise DataFormatError(f"{_where(path, hline)}: no unit for {kind}: give it with {how}")
    peaks = {}
    for line, cells in rows:
        if len(cells) != len(header):
            raise DataFormatError(f"{_where(path, line)}: expected {len(header)} fields as in "
                                  f"the header, found {len(cells)}")
        rec = {h: c.strip() for h, c in zip(header, cells)}
        if not rec["sample"]:
            raise DataFormatError(f"{_where(path, line, 'sample')}: expected a non-empty id")
        if "unit" in rec:
            unit_text = rec["unit"].lower().replace("\u212b", "å").replace(" ", "")
            if unit_text not in units:
                other = "d" if kind == "q" else "q"
                hint = (f" (that is a unit of {other}; this file gives {kind})"
                        if unit_text in (D_UNITS if kind == "q" else Q_UNITS) else "")
                raise DataFormatError(f"{_where(path, line, 'unit')}: unknown unit "
                                      f"{rec['unit']!r}{hint}; expected "
                                      f"{'nm^-1 or A^-1' if kind == 'q' else 'nm or A'}")
            scale = units[unit_text]
            if kind in header_units and header_units[kind] != scale:
                raise DataFormatError(f"{_where(path, line, 'unit')}: the unit {rec['unit']!r} "
                                      f"differs from the unit in the column name {kind!r}")
        else:
            scale = file_scale
        err_scale = header_units.get(f"{kind}_err", scale)
        x = _number(rec[kind], path, line, kind, positive=True)
        xe = _number(rec[f"{kind}_err"], path, line, f"{kind}_err", positive=True)
        if kind == "q":
            q, qe = x * scale, xe * err_scale
        else:
            d, de = x * scale, xe * err_scale
            q, qe = 2 * math.pi / d, 2 * math.pi / d * (de / d)     # no overflow in d ** 2
        if not Q_RANGE[0] <= q <= Q_RANGE[1]:
            raise DataFormatError(f"{_where(path, line, kind)}: q = {q:.3g} 1/nm is outside "
                                  f"[{Q_RANGE[0]:g}, {Q_RANGE[1]:g}] 1/nm (d from "
                                  f"{2 * math.pi / Q_RANGE[1]:.2g} to "
                                  f"{2 * math.pi / Q_RANGE[0]:.2g} nm)")
        if not REL_ERR_RANGE[0] * q <= qe <= REL_ERR_RANGE[1] * q:
            raise DataFormatError(f"{_where(path, line, kind + '_err')}: the relative error "
                                  f"{qe / q:.3g} is outside [{REL_ERR_RANGE[0]:g}, "
                                  f"{REL_ERR_RANGE[1]:g}]")
        inten = math.nan
        if rec.get("intensity"):
            inten = _number(rec["intensity"], path, line, "intensity")
        hkl = _hkl(rec["hkl"], path, line) if rec.get("hkl") else None
        sample = peaks.get(rec["sample"])
        if sample is None:
            sample = peaks[rec["sample"]] = _SamplePeaks()
        sample.add(q, qe, inten, hkl, line)
    if not peaks:
        raise DataFormatError(f"{path}: no peaks below the header")
    q_range = check_q_range(q_range)
    out = []
    for name in list(peaks):
        sample = peaks.pop(name)     # its packed rows go once its PeakList is made
        q, q_err, inten, lines = sample.columns()
        # stable, as sorting the rows by q: equal q keep their file order for the message
        order = np.argsort(q, kind="stable")
        q, q_err, inten, lines = q[order], q_err[order], inten[order], lines[order]
        given = sample.hkl
        del sample
        hkl = [given.get(int(j)) for j in order]
        dup = np.nonzero(np.diff(q) == 0)[0]
        if len(dup):
            raise DataFormatError(f"{_where(path, int(lines[dup[0] + 1]), kind)}: sample "
                                  f"{name!r} has the same peak twice (line "
                                  f"{int(lines[dup[0]])})")
        meta = {}
        if q_range is not None:
            kept = (q >= q_range[0]) & (q <= q_range[1])
            meta = {"q_range": list(q_range), "outside_q_range": int(len(q) - kept.sum())}
            q, q_err, inten, lines = q[kept], q_err[kept], inten[kept], lines[kept]
            hkl = [h for h, k in zip(hkl, kept) if k]
        out.append(PeakList(name, q, q_err, inten, hkl, [int(v) for v in lines], str(path),
                            meta))
    return out


def _header_tokens(text):
    """Column names of a header line: ``q [1/nm]`` and ``q (nm^-1)`` stay one name."""
    t = re.sub(r"\s+(?=[\[(])", "", text.strip())               # 'q [1/nm]' -> 'q[1/nm]'
    t = re.sub(r"[\[(][^\])]*[\])]", lambda m: m.group(0).replace(" ", ""), t)
    return [c for c in re.split(r"[\s,;]+", t) if c]


#: Names of a 2theta column (lower case; a unit may follow: ``2theta_deg``, ``tth (rad)``).
_TWO_THETA_NAMES = ("2theta", "two_theta", "twotheta", "2th", "tth", "2θ")
_AXIS = re.compile(r"(?P<name>q|" + "|".join(_TWO_THETA_NAMES) + r")(?![a-z])(?P<rest>.*)")
#: 2theta units and their size in degrees.
ANGLE_UNITS = {"": 1.0, "deg": 1.0, "degree": 1.0, "degrees": 1.0, "°": 1.0,
               "rad": 180 / math.pi, "radian": 180 / math.pi, "radians": 180 / math.pi}


def _axis_of(token):
    """What the first column name ``token`` says: ``("q", size in 1/nm or None, unit text)``,
    ``("2theta", size in degrees or None, unit text)``, or None if it names no axis."""
    m = _AXIS.fullmatch(token.strip().lower().replace("\u212b", "å"))
    if m is None:
        return None
    unit = m.group("rest").strip(" _-:").strip("()[]{}").strip()
    if m.group("name") == "q":
        return ("q", parse_q_unit(unit) if unit else None, unit)
    return ("2theta", ANGLE_UNITS.get(unit), unit)


def parse_wavelength(text):
    """A wavelength with its unit (``0.15406nm``, ``0.15406 nm``, ``1.5406A``, ``1.5406 Å``)
    in nm.

    The unit is required: a bare ``1.54`` could be nm or Å, a factor 10 in every q.

    Raises
    ------
    DataFormatError
        No unit, an unknown unit, or a value outside [1e-3, 10] nm.
    """
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([^\s0-9.]*)\s*", str(text))
    unit = m.group(2).lower().replace("\u212b", "å") if m else ""
    try:
        value = float(m.group(1)) if m else math.nan
    except ValueError:
        value = math.nan
    if not m or not math.isfinite(value):
        raise DataFormatError(f"--wavelength: expected a number with its unit such as "
                              f"0.15406nm or 1.5406A, got {text!r}")
    if not unit:
        raise DataFormatError(f"--wavelength {text}: give its unit, e.g. {text}nm or {text}A "
                              f"(a bare number could be either)")
    if unit not in D_UNITS:
        raise DataFormatError(f"--wavelength: unknown unit {m.group(2)!r}; expected nm or A")
    nm = value * D_UNITS[unit]
    if not WAVELENGTH_RANGE[0] <= nm <= WAVELENGTH_RANGE[1]:
        raise DataFormatError(f"--wavelength: {nm:g} nm is outside [{WAVELENGTH_RANGE[0]:g}, "
                              f"{WAVELENGTH_RANGE[1]:g}] nm")
    return nm


def check_q_range(q_range):
    """``q_range`` as a (QMIN, QMAX) tuple of floats (1/nm), or None.

    Raises
    ------
    DataFormatError
        Unless 0 < QMIN < QMAX, both finite.
    """
    if q_range is None:
        return None
    lo, hi = (float(v) for v in q_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise DataFormatError(f"--q-range {lo:g} {hi:g}: expected 0 < QMIN < QMAX, both "
                              f"finite (1/nm)")
    return lo, hi


def _split_row(text):
    """The cells of a data row: comma- (or semicolon-) separated, else whitespace-separated;
    an empty cell between commas stays (as a missing value)."""
    for sep in (",", ";"):
        if sep in text:
            cells = [c.strip() for c in text.split(sep)]
            while cells and not cells[-1]:
                cells.pop()                                   # a trailing separator
            return cells
    return text.split()


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def _pdh_as_columns(text, path):
    """The text of a PDH file (Anton Paar SAXSess/SAXSpace, PCG) as plain columns, each line
    where it was (so that messages name the file's own lines).

    Lines 1-5 are the header (line 3 starts with the number of points N), lines 6 to 5 + N
    the points q, I, sigma, and an XML block (``<fileinfo>``) after them names the q unit.
    """
    lines = text.splitlines()
    try:
        n = int(lines[2].split()[0])
    except (IndexError, ValueError):
        raise DataFormatError(f"{_where(path, 3)}: a PDH file's third line starts with its "
                              f"number of points") from None
    if not 0 < n <= len(lines) - 5:
        raise DataFormatError(f"{_where(path, 3)}: {n} points announced, {len(lines) - 5} "
                              f"lines follow the header")
    unit = re.search(r'<column key="X">\s*<value key="unit">([^<]*)</value>', text)
    unit = PDH_UNITS.get(unit.group(1).strip().lower()) if unit else None
    header = f"# q_{unit} I sigma" if unit else "# q I sigma"
    return "\n".join(["#"] * 4 + [header] + lines[5:5 + n])


def read_profile(path, q_unit=None, wavelength=None, q_range=None, sigma_from_scatter=False):
    """Read a 1D profile: columns q (or 2theta), I and optionally sigma(I).

    Parameters
    ----------
    path : str or Path
    q_unit : str, optional
        q unit (``nm^-1`` or ``A^-1``) when the header does not name it; if both are given
        they must agree. Not used for a 2theta profile.
    wavelength : float, optional
        Wavelength in nm, needed for a profile in 2theta (q = 4 pi sin(theta) / lambda).
    q_range : (float, float), optional
        Keep only the points with QMIN <= q <= QMAX (1/nm, after conversion).
    sigma_from_scatter : bool
        Estimate sigma from the scatter of I even where the file gives it (its sigma column
        still marks masked bins).

    Returns
    -------
    Profile
        q converted to 1/nm, ascending; the masked bins left out. ``meta`` holds
        ``sigma_over_scatter`` (the median of the file's sigma over the scatter of I, when
        the file gives sigma),
        ``sigma_estimated`` (bool), ``sigma_method`` (text, when estimated), ``masked_bins``
        (int), ``outside_q_range`` (int), ``axis`` (``q`` or ``2theta``), ``q_unit_from``
        (``header`` or ``argument``; for 2theta ``wavelength``) and for 2theta
        ``wavelength_nm``.

    Raises
    ------
    DataFormatError
        Unreadable or empty file, a text cell below the data's first line (file, line,
        column), no q unit, no wavelength for 2theta, fewer than MIN_PROFILE_POINTS usable
        points.

    Notes
    -----
    Header lines are ``#`` lines and, before the first data row, lines of text. The last of
    them whose first name is an axis names the columns: ``q_nm^-1``, ``q [1/nm]``,
    ``q(nm-1)``, ``q_A^-1``, ``Q`` (no unit), ``2theta``, ``2th_deg``, ``tth``. Columns
    beyond the third are ignored. A ``.pdh`` file (Anton Paar SAXSess/SAXSpace) is read by
    its own layout: the point count on line 3, the points from line 6, the q unit from its
    XML footer. A bin with NaN/inf I or sigma, or sigma <= 0, is a masked
    bin of the integration: it is skipped and counted. Without a sigma column sigma is
    estimated by :func:`~.peaks.estimate_sigma`.
    """
    path = Path(path)
    text = _read_text(path)
    if path.suffix.lower() == ".pdh":
        text = _pdh_as_columns(text, path)
    axis, header_line, unknown_unit, data, ncol = None, None, None, [], None
    text_lines = []                 # (line, text) of the header lines that are not comments
    for i, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s:
            continue
        comment = s.startswith("#")
        cells = None if comment else _split_row(s)
        if cells == []:
            continue                                      # separators only: a blank line
        if comment or (not data and not _is_number(cells[0])):
            if not comment:
                text_lines.append((i, s))
            names = _header_tokens(s.lstrip("#"))
            found = _axis_of(names[0]) if names else None
            if found is not None and not found[2] and len(names) > 1:
                # The unit as a name of its own: '# q nm^-1 I', '2theta deg I'.
                unit = _axis_of(names[0] + "_" + names[1])
                if unit[1] is not None:
                    found = unit
            if found is not None and found[1] is None and found[2]:
                unknown_unit = (i, found[0], found[2])     # kept for the message only
            elif found is not None:
                axis, header_line = found, i
            continue
        if ncol is None:
            if len(cells) < 2:
                raise DataFormatError(f"{_where(path, i)}: expected the columns q, I and "
                                      f"optionally sigma, found {len(cells)} column")
            ncol = min(3, len(cells))
        if len(cells) < ncol:
            what = "three columns q, I, sigma" if ncol == 3 else "two columns q, I"
            raise DataFormatError(f"{_where(path, i)}: expected {what} as in the first data "
                                  f"line, found {len(cells)}")
        row = []
        for c, name in zip(cells[:ncol], ("q", "I", "sigma")):
            if c == "" and name != "q":
                row.append(math.nan)                      # an empty cell: a masked bin
                continue
            try:
                row.append(float(c))
            except ValueError:
                raise DataFormatError(f"{_where(path, i, name)}: expected a number, got "
                                      f"{c!r}") from None
        data.append((i, row))
    if not data:
        seen = ""
        if text_lines:         # rows of text, not a header: say which, so the user sees why
            line, first = text_lines[-1]
            seen = (f"; {len(text_lines)} lines of text, the last line {line}: "
                    f"{first[:40]!r}{'...' if len(first) > 40 else ''}")
        raise DataFormatError(f"{path}: no data lines (expected columns q, I and optionally "
                              f"sigma{seen})")
    lines = np.array([d[0] for d in data])
    arr = np.array([d[1] for d in data])
    meta = {"axis": "q", "sigma_estimated": ncol == 2, "masked_bins": 0,
            "outside_q_range": 0}
    x = arr[:, 0]
    bad = np.nonzero(~(np.isfinite(x) & (x > 0)))[0]
    if len(bad):
        column = "2theta" if axis is not None and axis[0] == "2theta" else "q"
        raise DataFormatError(f"{_where(path, lines[bad[0]], column)}: expected a finite "
                              f"value > 0, got {x[bad[0]]:g}")
    if axis is not None and axis[0] == "2theta":
        if wavelength is None:
            raise DataFormatError(f"{path} is in 2theta (line {header_line}); give "
                                  f"--wavelength, e.g. 0.15406nm")
        deg = x * axis[1]
        bad = np.nonzero(~(deg < 180))[0]
        if len(bad):
            raise DataFormatError(f"{_where(path, lines[bad[0]], '2theta')}: 2theta = "
                                  f"{deg[bad[0]]:g} degrees is not below 180")
        q = 4 * np.pi * np.sin(np.radians(deg) / 2) / float(wavelength)
        meta.update(axis="2theta", q_unit_from="wavelength", wavelength_nm=float(wavelength))
    else:
        header_scale = axis[1] if axis is not None else None
        scale, meta["q_unit_from"] = header_scale, "header"
        if q_unit is not None:
            scale = _given_q_unit(q_unit, header_scale, _where(path, header_line),
                                  "the header's q unit")
            meta["q_unit_from"] = "argument"
        if scale is None and unknown_unit and unknown_unit[1] == "2theta":
            raise DataFormatError(f"{_where(path, unknown_unit[0])}: unknown 2theta unit "
                                  f"{unknown_unit[2]!r}; expected deg or rad")
        if scale is None:
            named = (f" (line {unknown_unit[0]} names the unit {unknown_unit[2]!r}, which is "
                     f"not a known q unit)" if unknown_unit and unknown_unit[1] == "q" else "")
            raise DataFormatError(f"{path}: the q unit is not named in the header (e.g. "
                                  f"'# q_nm^-1 I sigma'){named}; give it with --q-unit nm^-1 "
                                  f"or A^-1")
        q = x * scale
    I = arr[:, 1]
    masked = ~np.isfinite(I)
    if ncol == 3:
        masked |= ~(arr[:, 2] > 0) | ~np.isfinite(arr[:, 2])
    meta["masked_bins"] = int(masked.sum())
    keep = ~masked
    q, I, lines = q[keep], I[keep], lines[keep]
    sigma = arr[keep, 2] if ncol == 3 else None
    if sigma is not None:
        with np.errstate(over="ignore", divide="ignore"):
            bad = np.nonzero(~(np.abs(I) <= MAX_SNR * sigma))[0]
        if len(bad):
            raise DataFormatError(f"{_where(path, lines[bad[0]], 'sigma')}: |I| / sigma = "
                                  f"{abs(I[bad[0]]) / sigma[bad[0]]:.3g} is above "
                                  f"{MAX_SNR:g}; sigma must be the error of I")
    order = np.argsort(q, kind="stable")
    q, I = q[order], I[order]
    if np.any(np.diff(q) == 0):
        raise DataFormatError(f"{path}: repeated q values")
    if sigma is not None and len(q) >= 3:
        scatter = estimate_sigma(I)
        meta["sigma_over_scatter"] = float(np.median(sigma[order] / scatter))
        if sigma_from_scatter:
            sigma, meta["sigma_estimated"] = None, True
    if sigma is None:
        if len(q) >= 3:
            sigma = estimate_sigma(I)
        else:
            sigma = np.ones(len(q))                         # refused below: too few points
        meta["sigma_method"] = (f"scaled MAD of the second differences of I in a sliding "
                                f"window of {SIGMA_WINDOW} points")
    else:
        sigma = sigma[order]
    q_range = check_q_range(q_range)
    if q_range is not None:
        inside = (q >= q_range[0]) & (q <= q_range[1])
        meta["outside_q_range"] = int((~inside).sum())
        meta["q_range"] = list(q_range)
        q, I, sigma = q[inside], I[inside], sigma[inside]
    if len(q) < MIN_PROFILE_POINTS:
        why = f"{meta['masked_bins']} masked bins: NaN/inf I or sigma <= 0"
        if q_range is not None:
            why += (f"; {meta['outside_q_range']} outside the q range {q_range[0]:g}-"
                    f"{q_range[1]:g} 1/nm")
        raise DataFormatError(f"{path}: {len(q)} usable points of {len(data)} ({why}); at "
                              f"least {MIN_PROFILE_POINTS} are needed")
    return Profile(path.stem, q, I, sigma, str(path), meta)


def _natural_key(path):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", path.name)]


def expand_inputs(paths):
    """Files from ``paths``: files as given, folders as their profile files in natural order."""
    out = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted((f for f in p.iterdir()
                            if f.is_file() and f.suffix.lower() in PROFILE_SUFFIXES),
                           key=_natural_key)
            if not found:
                raise DataFormatError(f"{p}: the folder holds no profile files "
                                      f"({', '.join(PROFILE_SUFFIXES)})")
            out.extend(found)
        elif p.exists():
            out.append(p)
        else:
            raise DataFormatError(f"{p}: no such file or folder")
    return out


#: Characters that make a spreadsheet read a cell as a formula (and tab/CR, which some
#: spreadsheets strip before looking).
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def spreadsheet_cell(text):
    """A text cell that a spreadsheet shows as text: one beginning with ``= + - @`` (or a
    tab or carriage return) gets a leading ``'`` (the OWASP advice against CSV formula
    injection); ``assess`` drops that ``'`` again when it reads a sample name."""
    text = str(text)
    return "'" + text if text.startswith(FORMULA_START) else text


ASSESS_COLUMNS = ("sample", "lattice", "a", "a_err", "c", "c_err", "ac_corr", "unit",
                  "phi_apolar", "phi_err", "notes")


def write_assess_rows(path, rows, overwrite=False):
    """Write ``assess`` input rows (dicts with ASSESS_COLUMNS keys; lengths in nm) as CSV.

    The volume-fraction columns are left empty for the user to fill; the text cells
    (sample, notes) are spreadsheet-safe (:func:`spreadsheet_cell`). The file is written
    whole or not at all (:func:`phasefit.atomic.replaced_file`); a symbolic link is refused.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise DataFormatError(f"{path} already exists; pass --force to overwrite")
    with replaced_file(path, overwrite=True, what="assess input file") as stage, \
            open(stage, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(ASSESS_COLUMNS)
        for r in rows:
            w.writerow(["" if r.get(c) is None else spreadsheet_cell(r.get(c))
                        if c in ("sample", "notes") else r.get(c) for c in ASSESS_COLUMNS])
