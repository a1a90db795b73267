"""Reading peak lists and 1D profiles; writing ``assess`` input rows. No numerics here.

Peak list CSV (one peak per row; column names case-insensitive):

=========== ======== ===================================================================
column      required meaning
=========== ======== ===================================================================
sample      yes      text id; the rows of one sample need not be adjacent
q or d      yes      peak position: scattering vector q or spacing d = 2 pi / q
q_err/d_err yes      its 1-sigma error (> 0), same unit
unit        yes      nm^-1 or A^-1 (Å⁻¹, 1/nm, 1/A, ...) for q; nm or A (Å) for d
intensity   no       integrated intensity (any unit), carried along
hkl         no       user-assigned reflection, e.g. ``1 0 1`` (read and reported)
=========== ======== ===================================================================

1D profile: whitespace- or comma-separated columns q, I, sigma(I), as written by azimuthal
integration (pyFAI ``.dat``): ``#`` header lines, the last of which names the columns, e.g.
``# q_nm^-1 I sigma``; the q unit is read from there or given by the caller.

All positions are returned in 1/nm. Every problem raises :class:`DataFormatError` naming
the file, the line, the column and what was wrong.

Ranges (checked on reading, before any numerics): a peak's q (from d: 2 pi / d) lies in
[1e-4, 1e3] 1/nm (d from 6.3e-3 to 6.3e4 nm), its error q_err in [1e-9, 1] x q. A profile's
points have |I| / sigma at most 1e12 (sigma > 0). A CSV field is at most 131,072 characters.
"""

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DataFormatError

__all__ = ["PeakList", "Profile", "read_peak_list", "read_profile", "is_peak_list",
           "expand_inputs", "Q_UNITS", "D_UNITS", "parse_q_unit", "write_assess_rows",
           "ASSESS_COLUMNS", "spreadsheet_cell", "FORMULA_START"]

#: q units and their size in 1/nm.
Q_UNITS = {"nm^-1": 1.0, "nm-1": 1.0, "1/nm": 1.0, "nm⁻¹": 1.0, "a^-1": 10.0, "a-1": 10.0,
           "1/a": 10.0, "å^-1": 10.0, "å-1": 10.0, "1/å": 10.0, "å⁻¹": 10.0, "a⁻¹": 10.0,
           "angstrom^-1": 10.0, "1/angstrom": 10.0}
#: d units and their size in nm.
D_UNITS = {"nm": 1.0, "a": 0.1, "å": 0.1, "angstrom": 0.1, "\u212b": 0.1}

#: The q range of a peak (1/nm) and the range of its relative error q_err / q.
Q_RANGE = (1e-4, 1e3)
REL_ERR_RANGE = (1e-9, 1.0)
#: Largest |I| / sigma of a profile point: beyond it sigma is not an error of I (and the
#: squared residuals of the fit overflow).
MAX_SNR = 1e12

_PEAK_COLUMNS = ("sample", "q", "d", "q_err", "d_err", "unit", "intensity", "hkl")
PROFILE_SUFFIXES = (".dat", ".txt", ".chi", ".csv", ".xy")



def _read_text(path):
    """The file's text (a BOM dropped); DataFormatError for a missing or non-text file."""
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DataFormatError(f"{path}: no such file") from None
    except UnicodeDecodeError as exc:
        raise DataFormatError(f"{path}: not a text file ({exc.reason})") from None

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


@dataclass
class Profile:
    """One 1D profile: q (1/nm), I and sigma(I); ``sample`` is the file stem."""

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


def read_peak_list(path):
    """Read a peak-list CSV into one :class:`PeakList` per sample (file order of first rows).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    list of PeakList

    Raises
    ------
    DataFormatError
        Missing or unreadable file, missing columns, bad values (file, line, column).
    """
    path = Path(path)
    text = _read_text(path)
    rows = []
    reader = csv.reader(text.splitlines())
    try:
        for i, r in enumerate(reader):
            if any(c.strip() for c in r) and not r[0].lstrip().startswith("#"):
                rows.append((i + 1, r))
    except csv.Error as exc:
        raise DataFormatError(f"{_where(path, reader.line_num)}: not valid CSV ({exc})") from None
    if not rows:
        raise DataFormatError(f"{path}: the file is empty; expected a header line with the "
                              f"columns sample, q (or d), q_err (or d_err), unit")
    hline, header = rows[0]
    header = [h.strip().lower() for h in header]
    for need in ("sample", "unit"):
        if need not in header:
            raise DataFormatError(f"{_where(path, hline)}: missing column {need!r}")
    kind = [k for k in ("q", "d") if k in header]
    if len(kind) != 1:
        raise DataFormatError(f"{_where(path, hline)}: expected exactly one of the columns "
                              f"'q' and 'd', found {len(kind)}")
    kind = kind[0]
    if f"{kind}_err" not in header:
        raise DataFormatError(f"{_where(path, hline)}: missing column {kind + '_err'!r}")
    units = Q_UNITS if kind == "q" else D_UNITS
    peaks = {}
    for line, cells in rows[1:]:
        if len(cells) != len(header):
            raise DataFormatError(f"{_where(path, line)}: expected {len(header)} fields as in "
                                  f"the header, found {len(cells)}")
        rec = {h: c.strip() for h, c in zip(header, cells)}
        if not rec["sample"]:
            raise DataFormatError(f"{_where(path, line, 'sample')}: expected a non-empty id")
        unit_text = rec["unit"].lower().replace("\u212b", "å").replace(" ", "")
        if unit_text not in units:
            other = "d" if kind == "q" else "q"
            hint = (f" (that is a unit of {other}; this file gives {kind})"
                    if unit_text in (D_UNITS if kind == "q" else Q_UNITS) else "")
            raise DataFormatError(f"{_where(path, line, 'unit')}: unknown unit "
                                  f"{rec['unit']!r}{hint}; expected "
                                  f"{'nm^-1 or A^-1' if kind == 'q' else 'nm or A'}")
        scale = units[unit_text]
        x = _number(rec[kind], path, line, kind, positive=True)
        xe = _number(rec[f"{kind}_err"], path, line, f"{kind}_err", positive=True)
        if kind == "q":
            q, qe = x * scale, xe * scale
        else:
            d, de = x * scale, xe * scale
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
        hkl = None
        if rec.get("hkl"):
            parts = re.split(r"[\s,;]+", rec["hkl"].strip("()[] "))
            try:
                hkl = tuple(int(p) for p in parts)
            except ValueError:
                hkl = ()
            if len(hkl) != 3:
                raise DataFormatError(f"{_where(path, line, 'hkl')}: expected three whole "
                                      f"numbers such as '1 0 1', got {rec['hkl']!r}")
        peaks.setdefault(rec["sample"], []).append((q, qe, inten, hkl, line))
    if not peaks:
        raise DataFormatError(f"{path}: no peaks below the header")
    out = []
    for name, rows_ in peaks.items():
        rows_.sort(key=lambda r: r[0])
        q = np.array([r[0] for r in rows_])
        dup = np.nonzero(np.diff(q) == 0)[0]
        if len(dup):
            raise DataFormatError(f"{_where(path, rows_[dup[0] + 1][4], kind)}: sample "
                                  f"{name!r} has the same peak twice (line "
                                  f"{rows_[dup[0]][4]})")
        out.append(PeakList(name, q, np.array([r[1] for r in rows_]),
                            np.array([r[2] for r in rows_]), [r[3] for r in rows_],
                            [r[4] for r in rows_], str(path)))
    return out


def read_profile(path, q_unit=None):
    """Read a 1D profile (q, I, sigma) such as a pyFAI ``.dat`` file.

    Parameters
    ----------
    path : str or Path
    q_unit : str, optional
        q unit (``nm^-1`` or ``A^-1``) when the header does not name it; if both are given
        they must agree.

    Returns
    -------
    Profile
        q converted to 1/nm, ascending.

    Raises
    ------
    DataFormatError
    """
    path = Path(path)
    text = _read_text(path)
    header_unit, header_line, data = None, None, []
    for i, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s:
            continue
        if s.startswith("#"):
            found = None
            for tok in re.split(r"[\s,]+", s.lstrip("#").strip()):
                t = tok.lower().replace("\u212b", "å")
                if t.startswith("q_") or t.startswith("q(") or t.startswith("q["):
                    found = parse_q_unit(t[2:].strip("()[]"))
            if found is not None:
                header_unit, header_line = found, i
            continue
        cells = [c for c in re.split(r"[\s,;]+", s) if c]
        if len(cells) < 3:
            raise DataFormatError(f"{_where(path, i)}: expected three columns q, I, sigma, "
                                  f"found {len(cells)}")
        data.append((i, [_number(c, path, i, name) for c, name in
                         zip(cells[:3], ("q", "I", "sigma"))]))
    if not data:
        raise DataFormatError(f"{path}: no data lines (expected columns q, I, sigma)")
    scale = header_unit
    if q_unit is not None:
        given = parse_q_unit(q_unit)
        if given is None:
            raise DataFormatError(f"unknown q unit {q_unit!r}; expected nm^-1 or A^-1")
        if header_unit is not None and given != header_unit:
            raise DataFormatError(f"{_where(path, header_line)}: the header's q unit differs "
                                  f"from the given q unit {q_unit!r}")
        scale = given
    if scale is None:
        raise DataFormatError(f"{path}: the q unit is not named in the header (e.g. "
                              f"'# q_nm^-1 I sigma'); give it with --q-unit nm^-1 or A^-1")
    lines = np.array([d[0] for d in data])
    arr = np.array([d[1] for d in data])
    for col, name in ((0, "q"), (2, "sigma")):
        bad = np.nonzero(~(arr[:, col] > 0))[0]
        if len(bad):
            raise DataFormatError(f"{_where(path, lines[bad[0]], name)}: expected a value > 0, "
                                  f"got {arr[bad[0], col]:g}")
    with np.errstate(over="ignore"):
        bad = np.nonzero(~(np.abs(arr[:, 1]) <= MAX_SNR * arr[:, 2]))[0]
    if len(bad):
        raise DataFormatError(f"{_where(path, lines[bad[0]], 'sigma')}: |I| / sigma = "
                              f"{abs(arr[bad[0], 1]) / arr[bad[0], 2]:.3g} is above "
                              f"{MAX_SNR:g}; sigma must be the error of I")
    order = np.argsort(arr[:, 0])
    if np.any(np.diff(arr[order, 0]) == 0):
        raise DataFormatError(f"{path}: repeated q values")
    arr = arr[order]
    return Profile(path.stem, arr[:, 0] * scale, arr[:, 1], arr[:, 2], str(path))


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
    (sample, notes) are spreadsheet-safe (:func:`spreadsheet_cell`).
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise DataFormatError(f"{path} already exists; pass --force to overwrite")
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(ASSESS_COLUMNS)
        for r in rows:
            w.writerow(["" if r.get(c) is None else spreadsheet_cell(r.get(c))
                        if c in ("sample", "notes") else r.get(c) for c in ASSESS_COLUMNS])
