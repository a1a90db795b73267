"""Reading and validating measured samples (the input of ``phasefit assess``).

One sample per CSV row. Columns (case-insensitive names):

============== ======== ==================================================================
column         required meaning
============== ======== ==================================================================
sample         yes      text id, unique (a leading ' before = + - @, as spreadsheet-safe
                        files have it, is dropped)
lattice        yes      tetragonal / P4/mmm / 123, hexagonal / P6/mmm / 191, a cubic
                        lattice of a cubic surface (cubic-Im3m / Im-3m / Q229 / 229 for P,
                        cubic-Pn3m / Pn-3m / Q224 / 224 / diamond for D, cubic-Ia3d / Ia-3d
                        / Q230 / 230 / gyroid for G), unknown (every candidate judged), or
                        another lattice (not applicable): a name or symbol ``phasefit
                        index`` prints, a space-group symbol or number, or a word of
                        OTHER_LATTICE_WORDS (:func:`lattice_meaning`); any other name is a
                        row error
a, a_err       yes      lattice constant a and its 1-sigma error (> 0)
c, c_err       yes      lattice constant c and its 1-sigma error (> 0); may be empty for a
                        cubic lattice, and for ``unknown`` (then only the cubic surfaces are
                        judged); see :data:`CUBIC_C_SIGMAS`
ac_corr        no       correlation of the a and c errors, in (-1, 1); default 0
phi_apolar     one of   volume fraction of the apolar region, in (0, 1)
phi_polar      the two  volume fraction of the polar region, in (0, 1)
phi_err        yes      1-sigma error of the given volume fraction (> 0)
unit           no       nm (default) or A / Å / angstrom, for a, c, chain_length, chain_volume
chain_carbons  no       carbons n_c of a saturated chain (Tanford volume and length)
chain_volume   no       chain volume (unit³); with chain_length, instead of chain_carbons
chain_length   no       fully extended chain length l_max (unit)
============== ======== ==================================================================

With ``cell_from_peaks=True`` (``assess --peaks``) the columns a, a_err, c, c_err and ac_corr
may be absent or empty: each family's cell then comes from the indexing of the sample's peaks
(:func:`with_peak_cells`), and values given in them are checked as usual but not used.

Column names are case-insensitive. A length column may name its unit in the header, in
round or square brackets: ``a (nm)``, ``c [Å]``, ``chain_volume (nm^3)``; that column is then
in that unit whatever ``unit`` or ``--unit`` say (a row whose ``unit`` cell says otherwise is
an error). A column that looks like a misspelling of one of these
(e.g. ``phi_er``) is an error; any other extra column (``notes``, ...) is ignored and listed
in :attr:`SampleFile.ignored_columns`. Every problem is reported with the file, the line,
the sample id, the column and what was expected.

A cubic cell has one length. For a cubic lattice a given c must equal a within
:data:`CUBIC_C_SIGMAS` combined standard errors (|c - a| <= 2 sqrt(a_err² + c_err²)), else
the row is an error; c is then not used. An ``unknown`` row is judged against the cubic
surfaces only when its c is empty or passes the same test, and against the genus-4 families
only when c is given.

No numerics here: the output is a list of validated :class:`Sample` objects, all lengths
converted to nm.
"""

import csv
import difflib
import io
import math
import re
import unicodedata
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import DataFormatError, PhasefitError, UnknownFamilyError
from ..families import CUBIC_SURFACES, FAMILIES, get_family, get_surface

__all__ = ["Sample", "RowError", "read_samples", "tanford_chain", "with_peak_cells", "COLUMNS",
           "LENGTH_UNITS", "CELL_COLUMNS", "lattice_meaning", "OTHER_LATTICE_WORDS",
           "LYOTROPIC_CELL_NM", "CUBIC_C_SIGMAS", "CUBIC_LATTICE_WORDS"]

COLUMNS = ("sample", "lattice", "a", "a_err", "c", "c_err", "ac_corr", "phi_apolar",
           "phi_polar", "phi_err", "unit", "chain_carbons", "chain_volume", "chain_length")
_REQUIRED = ("sample", "lattice", "a", "a_err", "c", "c_err", "phi_err")
#: The cell columns, which ``assess --peaks`` takes from the peaks instead.
CELL_COLUMNS = ("a", "a_err", "c", "c_err", "ac_corr")

#: The largest length of a lyotropic cell, max(a, c), in nm: outside it a row gets a note
#: naming the likely unit mix-up (it is assessed as read).
LYOTROPIC_CELL_NM = (2.0, 50.0)

#: Accepted length units and their size in nm.
LENGTH_UNITS = {"nm": 1.0, "a": 0.1, "å": 0.1, "angstrom": 0.1, "angstroms": 0.1,
                "\u212b": 0.1}

#: A c given for a cubic lattice must lie within this many combined standard errors of a
#: (a 2-sigma test: c is the same length as a, measured twice).
CUBIC_C_SIGMAS = 2.0

#: Names of the cubic surfaces' lattices besides the ``index`` names and the space-group
#: symbols and numbers: the Q numbering of lyotropic cubic phases and the surfaces' names.
#: Single letters (P, D, G) are not read: "P" is also the primitive-centring letter.
CUBIC_LATTICE_WORDS = {"q229": "p", "schwarz p": "p", "q224": "d", "diamond": "d",
                       "schwarz d": "d", "q230": "g", "gyroid": "g", "schoen g": "g"}

#: Lattice words that name no space group but certainly neither family's lattice (judged not
#: applicable); besides them, every name and symbol ``phasefit index`` prints, space-group
#: symbols and numbers are read (:func:`lattice_meaning`).
OTHER_LATTICE_WORDS = ("cubic", "columnar", "rectangular", "oblique", "orthorhombic",
                       "monoclinic", "triclinic", "trigonal")
#: Crystal-system words that may precede a space-group symbol ("cubic Ia3d").
_SYSTEM_WORDS = ("tetragonal", "hexagonal", "cubic", "rhombohedral", "trigonal",
                 "orthorhombic", "monoclinic", "triclinic")
_CENTRING = {"p": "primitive", "i": "body-centred", "f": "face-centred", "c": "base-centred",
             "a": "base-centred", "b": "base-centred"}
#: A Hermann-Mauguin symbol: a centring letter, then digits, mirrors/glides, bars, screws.
_SPACE_GROUP = re.compile(r"[pifcabr](?=.*\d)[0-9mnabcdge/_\-]+", re.ASCII)


def tanford_chain(n_carbons):
    """Tanford (1972) volume (nm³) and fully extended length (nm) of a saturated chain.

    v = 27.4 + 26.9 n_c Å³ and l_max = 1.5 + 1.265 n_c Å.
    """
    return (27.4 + 26.9 * n_carbons) * 1e-3, (1.5 + 1.265 * n_carbons) * 0.1


@dataclass(frozen=True)
class Sample:
    """One validated measurement, lengths in nm.

    Attributes
    ----------
    sample : str
        Id.
    line : int
        Line of the CSV file (the header is line 1).
    lattice : str
        As written in the file.
    families : tuple of str
        Genus-4 family keys to judge (``"ss"``, ``"ht"``).
    surfaces : tuple of str
        Cubic-surface keys to judge (``"p"``, ``"d"``, ``"g"``); a sample is not applicable
        when both tuples are empty.
    a, a_err, c, c_err : float
        Lattice constants and 1-sigma errors (nm); c and c_err are None for a cubic or
        ``unknown`` row that left them empty.
    ac_corr : float
        Correlation of the a and c errors.
    phi_apolar, phi_err : float
        Apolar volume fraction and its 1-sigma error (converted from ``phi_polar`` if given).
    phi_given : str
        ``"phi_apolar"`` or ``"phi_polar"``: which column the file gave.
    chain_volume, chain_length : float or None
        Chain volume (nm³) and fully extended length (nm), if given.
    chain_source : str or None
        ``"chain_carbons = N (Tanford)"`` or ``"chain_volume, chain_length"``.
    unit_given : str
        The unit the row was written in.
    peak_cells : dict or None
        ``assess --peaks``: family key -> the cell of that family's own lattice indexed from
        the sample's peaks (a, a_err, c, c_err in nm, ac_corr, log_peak_evidence, ...); each
        family is then judged with its own cell (:meth:`for_family`) and a, a_err, c, c_err,
        ac_corr above are None (the CSV's values are not used).
    peaks_source : str or None
        Where the peaks came from (the ``--peaks`` path).
    lattice_meaning : str or None
        What the lattice name means (:func:`lattice_meaning`), e.g. ``"body-centred
        tetragonal (I4/mmm)"``.
    notes : tuple of str
        Notes on values that are read but implausible: a cell outside
        :data:`LYOTROPIC_CELL_NM` (a likely nm/Å mix-up); assessed as read.
    """

    sample: str
    line: int
    lattice: str
    families: tuple
    a: float
    a_err: float
    c: float
    c_err: float
    ac_corr: float
    phi_apolar: float
    phi_err: float
    phi_given: str
    chain_volume: float = None
    chain_length: float = None
    chain_source: str = None
    unit_given: str = "nm"
    peak_cells: dict = None
    peaks_source: str = None
    lattice_meaning: str = None
    notes: tuple = ()
    surfaces: tuple = ()

    @property
    def applicable(self):
        """Whether at least one family or cubic surface has this lattice's symmetry."""
        return bool(self.families or self.surfaces)

    def for_family(self, family):
        """The sample as judged under ``family``: with that family's cell from the peaks
        (and no ``peak_cells``; ``peaks_source`` kept) if there are peak cells, else the
        sample itself."""
        if not self.peak_cells:
            return self
        cell = self.peak_cells[family]
        return replace(self, peak_cells=None, **{k: float(cell[k]) for k in CELL_COLUMNS})


@dataclass(frozen=True)
class RowError:
    """A problem with one row (the row is skipped under ``--keep-going``)."""

    line: int
    sample: str
    message: str

    def __str__(self):
        return self.message


def _key(text):
    """A lattice name as looked up: lower case, one space between words, a Unicode minus as
    '-' and combining overbars dropped (``Ia3\u0305d`` -> ``ia3d``)."""
    text = unicodedata.normalize("NFC", text).replace("\u2212", "-").replace("\u0305", "")
    return " ".join(text.lower().split())


def _index_lattice_meaning(lat):
    """What a lattice of ``phasefit index`` is, in words: ``body-centred tetragonal (I4/mmm)``."""
    if lat.dim == 1:
        return "lamellar (one-dimensional)"
    if lat.dim == 2:
        shape = "hexagonal" if lat.metric == "hex2d" else "centred rectangular"
        return f"two-dimensional {shape} ({lat.symbol})"
    if lat.symbol.lower().startswith("r"):
        return f"rhombohedral ({lat.symbol})"
    return f"{_CENTRING[lat.symbol[0].lower()]} {lat.metric} ({lat.symbol})"


def _vocabulary():
    """Every lattice name read: key (see :func:`_key`) -> (family keys, meaning)."""
    from ..scattering import LATTICES

    words = {"unknown": (("ss", "ht", *CUBIC_SURFACES),
                         "unknown: every family and cubic surface judged")}
    for lat in LATTICES:
        try:
            fam = get_family(lat.symbol)
            entry = ((fam.key,), f"primitive {fam.lattice} ({fam.space_group})")
        except UnknownFamilyError:
            entry = (_cubic_keys(lat.symbol), _index_lattice_meaning(lat))
        symbol = lat.symbol.split(" (")[0]          # "R-3m (hexagonal setting)" -> "R-3m"
        # Cubic symbols also in the older notation without the bar (Ia3d, Pn3m, ...).
        old = symbol.replace("-", "") if lat.metric == "cubic" else symbol
        for name in (lat.name, lat.symbol, symbol, old, f"{lat.name} ({lat.symbol})"):
            words[_key(name)] = entry
            words[_key(name).replace(" ", "")] = entry
    for word in OTHER_LATTICE_WORDS:
        words[word] = ((), word)
    for surface in CUBIC_SURFACES.values():
        entry = words[_key(surface.space_group)]
        words[str(surface.space_group_number)] = entry
        for word, key in CUBIC_LATTICE_WORDS.items():
            if key == surface.key:
                words[word] = words[word.replace(" ", "")] = entry
    return words


def _cubic_keys(symbol):
    """``("g",)`` for the space group of a cubic surface (``Ia-3d``), else ``()``."""
    for surface in CUBIC_SURFACES.values():
        if surface.space_group.lower() == symbol.lower():
            return (surface.key,)
    return ()


_WORDS = {}


def lattice_meaning(text):
    """The families a lattice name is judged under, and what the name means.

    Read are: the family names (``tetragonal``, ``P4/mmm``, ``123``, ``hexagonal``,
    ``P6/mmm``, ``191``, ...), ``unknown`` (both families), every lattice name and symbol
    ``phasefit index`` prints, alone or as ``name (symbol)`` (``tetragonal-I``,
    ``hexagonal (P6/mmm)``, ``R-3m (hexagonal setting)``), the words in
    :data:`OTHER_LATTICE_WORDS`, any Hermann-Mauguin space-group symbol (``Ia3d``, ``Im-3m``),
    a crystal-system word before one (``cubic Pn3m``) and space-group numbers 1-230.

    Returns
    -------
    families : tuple of str
        Family keys (``"ss"``, ``"ht"``) and cubic-surface keys (``"p"``, ``"d"``, ``"g"``:
        Im-3m, Pn-3m, Ia-3d, also as Q229, Q224, Q230, gyroid, diamond); empty for a lattice
        of none of them (not applicable).
    meaning : str
        E.g. ``"body-centred tetragonal (I4/mmm)"``.

    Raises
    ------
    ValueError
        For any other name, with the names it may have meant.
    """
    if not _WORDS:
        _WORDS.update(_vocabulary())
    key = _key(text)
    if key in _WORDS:
        return _WORDS[key]
    try:
        fam = get_family(key)
        return (fam.key,), f"primitive {fam.lattice} ({fam.space_group})"
    except UnknownFamilyError:
        pass
    bare = key.replace(" ", "")
    if bare in _WORDS:
        return _WORDS[bare]
    if bare.isascii() and bare.isdigit() and 1 <= int(bare) <= 230:
        return (), f"space group No. {int(bare)}"
    if _SPACE_GROUP.fullmatch(bare):
        return (), f"space group {text.strip()}"
    first, _, rest = text.strip().replace("-", " ", 1).partition(" ")
    first = first.lower()
    if first in _SYSTEM_WORDS and rest.strip():
        try:
            families, meaning = lattice_meaning(rest)
        except ValueError:
            families, meaning = None, None
        if families:
            surface = get_surface(families[0])
            if getattr(surface, "lattice", "cubic") != first:
                raise ValueError(f"lattice {text!r}: {rest.strip()} is not {first}")
            return families, meaning
        if meaning is not None:
            return families, meaning if first in meaning else f"{first}, {meaning}"
    raise ValueError(f"unrecognised lattice {text!r}{_did_you_mean(key)}; expected "
                     f"tetragonal / P4/mmm / 123, hexagonal / P6/mmm / 191, unknown (both "
                     f"families judged), or another lattice (judged not applicable): a name "
                     f"'phasefit index' prints ({', '.join(_index_names())}), a space-group "
                     f"symbol or number (e.g. I4/mmm, 229), or "
                     f"{', '.join(OTHER_LATTICE_WORDS)}")


def _index_names():
    from ..scattering import LATTICE_NAMES

    return [n for n in LATTICE_NAMES if n not in ("tetragonal", "hexagonal")]


def _did_you_mean(key):
    """' (did you mean ...?)' for a name that starts one or more known names or is close to
    one, else ''."""
    from ..scattering import get_lattice

    names = ["tetragonal", "hexagonal", "unknown", *_index_names(), *OTHER_LATTICE_WORDS]
    close = [n for n in names if len(key) >= 2 and n.lower().startswith(key)] or \
        difflib.get_close_matches(key, [n.lower() for n in names], n=1, cutoff=0.75)
    if not close:
        return ""
    shown = {n.lower(): n for n in names}

    def one(name):
        name = shown[name.lower()]
        if name in ("unknown", *OTHER_LATTICE_WORDS) or name == get_lattice(name).symbol:
            return repr(name)
        return f"{name!r} ({get_lattice(name).symbol})"

    return f" (did you mean {' or '.join(one(n) for n in close)}?)"


def read_samples(path, default_unit="nm", cell_from_peaks=False):
    """Read and validate a samples CSV file.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    default_unit : str
        Length unit of rows without a ``unit`` value (``nm`` or ``A``).
    cell_from_peaks : bool
        The cell will come from peaks (``assess --peaks``): the columns a, a_err, c, c_err
        may be absent, and a row may leave all four empty (its cell is then None).

    Returns
    -------
    samples : list of Sample
        The valid rows, in file order.
    errors : list of RowError
        One entry per invalid row (empty if all rows are valid).

    Raises
    ------
    DataFormatError
        For problems with the whole file: missing, unreadable, empty, not CSV, a missing or
        unknown column, an unknown ``default_unit``.
    """
    path = Path(path)
    if default_unit.strip().lower() not in LENGTH_UNITS:
        raise DataFormatError(f"unknown unit {default_unit!r}; expected nm or A (angstrom)")
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise DataFormatError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise DataFormatError(f"{path}: is a folder, not a CSV file") from None
    except OSError as exc:
        raise DataFormatError(f"{path}: cannot read ({exc.strerror})") from None
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")) or (b"\0" in raw and _looks_utf16(raw)):
        raise DataFormatError(f"{path}: the file is UTF-16 text; save it as UTF-8 CSV "
                              f"(e.g. 'CSV UTF-8' in a spreadsheet's Save As)")
    if b"\0" in raw:
        raise DataFormatError(f"{path}: not a text CSV file (contains binary data)")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise DataFormatError(f"{path}, line {line}: not UTF-8 text (byte "
                              f"0x{raw[exc.start]:02x}); save the file as UTF-8 CSV") from None
    rows = _rows(text, path)
    first = rows[0][1] if rows else []
    if first and first[0].strip().lower().startswith("sep=") and \
            not any(c.strip() for c in first[2:]):
        # A spreadsheet's delimiter hint ("sep=," on the first line; the comma splits it
        # into "sep=" and ""): not data.
        sep = ",".join(first)[4:].strip()
        if sep not in ("", ","):
            raise DataFormatError(f"{path}, line 1: the file declares {sep!r} as its "
                                  f"separator; phasefit reads comma-separated files")
        rows = rows[1:]
    if not rows:
        raise DataFormatError(f"{path}: the file is empty; expected a header line with the "
                              f"columns {', '.join(_REQUIRED)} and phi_apolar or phi_polar")
    header_line, header_cells = rows[0]
    header = [h.strip().lower() for h in header_cells]
    # Spreadsheets often add empty header cells at the end: unnamed, empty columns.
    while header and header[-1] == "":
        header.pop()
    header, header_units = _header_units(path, header, header_line)
    _check_header(path, header, header_line, cell_from_peaks)
    ignored = [h for h in header if h not in COLUMNS]
    if len(rows) == 1:
        raise DataFormatError(f"{path}: no samples below the header line")

    samples, errors, seen = [], [], {}
    for line, cells in rows[1:]:
        if len(cells) > len(header) and not any(c.strip() for c in cells[len(header):]):
            cells = cells[:len(header)]          # the empty cells under unnamed columns
        if len(cells) != len(header):
            errors.append(RowError(line, None, f"{path}, line {line}: expected {len(header)} "
                                   f"comma-separated values, found {len(cells)}"))
            continue
        record = {h: cell.strip() for h, cell in zip(header, cells) if h in COLUMNS}
        sid = record["sample"]
        if sid[:1] == "'" and sid[1:2] in ("=", "+", "-", "@"):
            # A spreadsheet-safe cell (index --to-assess writes them): the name without "'".
            sid = record["sample"] = sid[1:]
        where = f"{path}, line {line}" + (f" (sample {sid!r})" if sid else "")
        try:
            if not sid:
                raise ValueError("column 'sample': expected a non-empty id")
            bad = [ch for ch in sid if unicodedata.category(ch) in _BAD_NAME_CATEGORIES]
            if bad:
                raise ValueError(f"column 'sample': the id contains the control or "
                                 f"line-separator character U+{ord(bad[0]):04X}; use "
                                 f"printable characters only")
            if sid in seen:
                raise ValueError(f"column 'sample': duplicate id {sid!r} (first on line "
                                 f"{seen[sid]})")
            seen[sid] = line
            samples.append(_parse_row(record, line, default_unit, cell_from_peaks,
                                      header_units))
        except ValueError as exc:
            errors.append(RowError(line, sid or None, f"{where}, {exc}"))
    return SampleFile(samples, errors, ignored)


#: Unicode categories refused in a sample id: controls (newline, form feed, NEL, ...),
#: line and paragraph separators (U+2028, U+2029), unassigned and surrogate code points.
_BAD_NAME_CATEGORIES = ("Cc", "Cf", "Zl", "Zp", "Cs", "Co", "Cn")


def _looks_utf16(raw):
    # Every other byte zero over the start of the file: UTF-16 without a byte-order mark.
    head = raw[:200]
    return len(head) >= 4 and (head[1::2].count(0) > 0.9 * len(head[1::2])
                               or head[0::2].count(0) > 0.9 * len(head[0::2]))


def _rows(text, path):
    """``(line, cells)`` for every non-blank CSV record of ``text``.

    Records end only at ``\\n``, ``\\r`` or ``\\r\\n`` (not at U+2028, NEL or form feed,
    which ``str.splitlines`` would split at), a quoted cell may span lines, and ``line`` is
    the physical line where the record starts (the header is line 1).
    """
    reader = csv.reader(io.StringIO(text, newline=""))
    out, last = [], 0
    try:
        for cells in reader:
            start, last = last + 1, reader.line_num
            if any(cell.strip() for cell in cells):
                out.append((start, cells))
    except csv.Error as exc:
        raise DataFormatError(f"{path}, line {reader.line_num}: not valid CSV ({exc})") from None
    return out


class SampleFile(tuple):
    """``(samples, errors)`` of :func:`read_samples`, with the ignored extra columns."""

    def __new__(cls, samples, errors, ignored_columns):
        self = super().__new__(cls, (samples, errors))
        self.ignored_columns = list(ignored_columns)
        return self


#: Columns that are lengths (their unit may be given in the header: ``a (nm)``, ``a [Å]``).
_LENGTH_COLUMNS = ("a", "a_err", "c", "c_err", "chain_length")
_HEADER_UNIT = re.compile(r"(.*?)\s*[(\[]\s*([^()\[\]]*?)\s*[)\]]")


def _header_units(path, header, line):
    """Column names with a unit in brackets split off: ``a (nm)`` -> ``a`` in nm.

    Returns the names and ``{column: (size of its length unit in nm, header text)}``; a
    unit on a known column that is not a length (``phi_apolar (%)``) or an unknown unit is
    an error. Other columns keep their full header text.
    """
    names, units = [], {}
    for text in header:
        m = _HEADER_UNIT.fullmatch(text)
        name = m.group(1) if m else text
        if not m or name not in COLUMNS:
            names.append(text)
            continue
        unit = m.group(2).replace("\u212b", "å")
        where = f"{path}, line {line}, column {text!r}"
        if name == "chain_volume":
            base = re.sub(r"(\^3|3|³)$", "", unit)
            if base == unit or base not in LENGTH_UNITS:
                raise DataFormatError(f"{where}: unknown volume unit {m.group(2)!r}; expected "
                                      f"nm^3 or A^3")
        elif name in _LENGTH_COLUMNS:
            base = unit
            if base not in LENGTH_UNITS:
                raise DataFormatError(f"{where}: unknown length unit {m.group(2)!r}; expected "
                                      f"nm or A (angstrom)")
        else:
            raise DataFormatError(f"{where}: {name!r} takes no unit (a unit in the header is "
                                  f"read only for the lengths {', '.join(_LENGTH_COLUMNS)} "
                                  f"and for chain_volume); name the column {name!r}")
        names.append(name)
        units[name] = (LENGTH_UNITS[base], text)
    return names, units


def _lookalikes(column, unknown):
    """Unknown header columns that may have been meant as ``column``: one starts the other,
    or they are close."""
    bare = {h: _HEADER_UNIT.fullmatch(h).group(1) if _HEADER_UNIT.fullmatch(h) else h
            for h in unknown}
    out = [h for h, b in bare.items() if b and (b.startswith(column) or column.startswith(b))]
    return out or [h for h, b in bare.items()
                   if difflib.get_close_matches(column, [b], n=1, cutoff=0.6)]


def _check_header(path, header, line=1, cell_from_peaks=False):
    if len(header) == 1 and any(sep in header[0] for sep in ";\t"):
        sep = "semicolons" if ";" in header[0] else "tabs"
        raise DataFormatError(f"{path}, line {line}: the columns seem to be separated by {sep}; "
                              f"phasefit reads comma-separated files")
    unknown = [h for h in header if h not in COLUMNS]
    misspelt = [(h, difflib.get_close_matches(h, COLUMNS, n=1, cutoff=0.75)) for h in unknown]
    misspelt = [(h, close[0]) for h, close in misspelt if close]
    if misspelt:
        parts = [f"{h!r} (did you mean {close!r}?)" for h, close in misspelt]
        raise DataFormatError(f"{path}, line {line}: unknown column {', '.join(parts)}; valid "
                              f"columns: {', '.join(COLUMNS)}")
    if "" in header:
        raise DataFormatError(f"{path}, line {line}: column {header.index('') + 1} has no "
                              f"name; name it (e.g. 'notes') or delete it")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise DataFormatError(f"{path}, line {line}: column {', '.join(map(repr, dup))} appears twice")
    missing = [c for c in _REQUIRED if c not in header
               and not (cell_from_peaks and c in CELL_COLUMNS)]
    if missing:
        hints = [f"{h!r} is not read: name it {c!r} if that is what it holds"
                 for c in missing for h in _lookalikes(c, unknown)]
        hint = f" ({'; '.join(hints)})" if hints else ""
        raise DataFormatError(f"{path}, line {line}: missing column "
                              f"{', '.join(map(repr, missing))}{hint}")
    has = [c for c in ("phi_apolar", "phi_polar") if c in header]
    if len(has) != 1:
        near = sorted({h for c in ("phi_apolar", "phi_polar") for h in _lookalikes(c, unknown)})
        hint = (f"; column {', '.join(map(repr, near))} is not read: did you mean 'phi_apolar' "
                f"(volume fraction of the apolar region) or 'phi_polar' (of the polar one)?"
                if near and not has else "")
        raise DataFormatError(f"{path}, line {line}: give exactly one of the columns 'phi_apolar' "
                              f"and 'phi_polar' (found {len(has)}){hint}")


#: A plain decimal number: ASCII digits only (float() would also take "1_2.0149" and
#: full-width digits, which are typos or pasted text, not numbers).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)

#: Largest chain_carbons accepted (Tanford's formulas are for ordinary surfactant chains).
MAX_CHAIN_CARBONS = 40


def _number(record, column, *, positive=False, open_unit=False, open_corr=False,
            optional=False, integer=False):
    text = record.get(column, "")
    if text == "":
        if optional:
            return None
        raise ValueError(f"column {column!r}: missing value")
    if not _NUMBER.fullmatch(text):
        if text.lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise ValueError(f"column {column!r}: expected a finite number, got {text!r}")
        raise ValueError(f"column {column!r}: expected a number (digits 0-9, a point, an "
                         f"optional exponent), got {text!r}")
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"column {column!r}: expected a finite number, got {text!r} "
                         f"(too large for a floating-point number)")
    if positive and value <= 0:
        raise ValueError(f"column {column!r}: expected a number > 0, got {text!r}")
    if open_unit and not 0 < value < 1:
        raise ValueError(f"column {column!r}: expected a volume fraction in (0, 1), got {text!r}")
    if open_corr and not -1 < value < 1:
        raise ValueError(f"column {column!r}: expected a correlation in (-1, 1), got {text!r}")
    if integer and (value != int(value) or value < 1):
        raise ValueError(f"column {column!r}: expected a whole number >= 1, got {text!r}")
    return value


def _parse_row(record, line, default_unit, cell_from_peaks=False, header_units=None):
    unit_text = record.get("unit", "") or default_unit
    unit = unit_text.strip().lower()
    if unit not in LENGTH_UNITS:
        raise ValueError(f"column 'unit': unknown unit {unit_text!r}; expected nm or "
                         f"A / Å / angstrom")
    header_units = header_units or {}
    for column, (size, text) in header_units.items():
        if record.get("unit") and LENGTH_UNITS[unit] != size:
            raise ValueError(f"column 'unit': {record['unit']!r} contradicts the unit in the "
                             f"header {text!r}")
    scales = {c: header_units.get(c, (LENGTH_UNITS[unit], None))[0]
              for c in (*_LENGTH_COLUMNS, "chain_volume")}
    if not record["lattice"]:
        raise ValueError("column 'lattice': missing value; expected tetragonal, P4/mmm, 123, "
                         "hexagonal, P6/mmm, 191, unknown, or another lattice (a name "
                         "'phasefit index' prints, a space-group symbol or number)")
    try:
        families, meaning = lattice_meaning(record["lattice"])
    except ValueError as exc:
        raise ValueError(f"column 'lattice': {exc}") from None
    surfaces = tuple(k for k in families if k in CUBIC_SURFACES)
    families = tuple(k for k in families if k in FAMILIES)
    no_cell = not any(record.get(k, "") for k in CELL_COLUMNS)
    if no_cell and not cell_from_peaks:
        raise ValueError("columns 'a', 'a_err', 'c', 'c_err': no cell given; give it, or "
                         "pass --peaks with this sample's peaks (each family is then judged "
                         "on its own cell indexed from them)")
    if no_cell:                         # the cell comes from the peaks
        a = a_err = c = c_err = corr = None
    else:
        a = _number(record, "a", positive=True)
        a_err = _number(record, "a_err", positive=True)
        # A cubic cell has one length: c may be left empty (then not used); so may it for a
        # lattice nothing judges (not applicable: no length is used).
        c_optional = (bool(surfaces) and not (families and record.get("c", ""))) \
            or not (families or surfaces)
        c = _number(record, "c", positive=True, optional=c_optional)
        c_err = _number(record, "c_err", positive=True, optional=c is None)
        if c is None and record.get("c_err", ""):
            raise ValueError("column 'c': missing value (c_err is given; for a cubic "
                             "lattice leave both empty)")
        corr = _number(record, "ac_corr", open_corr=True, optional=True) or 0.0
        if surfaces and c is not None and not _c_equals_a(a, a_err, c, c_err, record, scales):
            if not families:
                raise ValueError(
                    f"column 'c': c = {record['c']} differs from a = {record['a']} by more "
                    f"than {CUBIC_C_SIGMAS:g} combined standard errors, but a cubic lattice "
                    f"({meaning}) has one length: leave c and c_err empty or give c = a")
            surfaces = ()              # unknown with c != a: a cubic cell is ruled out
        if c is None:
            families = ()              # unknown without c: only the cubic surfaces
    given = "phi_apolar" if "phi_apolar" in record else "phi_polar"
    phi = _number(record, given, open_unit=True)
    phi_err = _number(record, "phi_err", positive=True)
    if phi_err >= 0.5:
        raise ValueError(f"column 'phi_err': expected an error below 0.5 (an error of "
                         f"{record['phi_err']} on a volume fraction carries no information)")
    for length, err in (() if no_cell else (("a", a), ("c", c)) if c is not None
                        else (("a", a),)):
        if _number(record, f"{length}_err", positive=True) >= err:
            raise ValueError(f"column '{length}_err': expected an error smaller than {length} "
                             f"itself, got {record[f'{length}_err']}")
    phi_apolar = phi if given == "phi_apolar" else 1.0 - phi

    n_c = _number(record, "chain_carbons", optional=True, integer=True)
    if n_c is not None and n_c > MAX_CHAIN_CARBONS:
        raise ValueError(f"column 'chain_carbons': expected at most {MAX_CHAIN_CARBONS} "
                         f"carbons (Tanford's chain volume and length are for ordinary "
                         f"surfactant chains), got {record['chain_carbons']}; give "
                         f"chain_volume and chain_length instead")
    v = _number(record, "chain_volume", optional=True, positive=True)
    l_max = _number(record, "chain_length", optional=True, positive=True)
    if n_c is not None and (v is not None or l_max is not None):
        raise ValueError("give either 'chain_carbons' or 'chain_volume' and 'chain_length', "
                         "not both")
    if (v is None) != (l_max is None):
        col = "chain_length" if l_max is None else "chain_volume"
        raise ValueError(f"column {col!r}: missing value ('chain_volume' and 'chain_length' "
                         f"go together)")
    source = None
    if n_c is not None:
        v, l_max = tanford_chain(n_c)
        source = f"chain_carbons = {int(n_c)} (Tanford)"
    elif v is not None:
        v, l_max = v * scales["chain_volume"] ** 3, l_max * scales["chain_length"]
        source = "chain_volume, chain_length"
    a_nm, c_nm = _scaled(a, scales["a"]), _scaled(c, scales["c"])
    return Sample(sample=record["sample"], line=line, lattice=record["lattice"],
                  families=families, a=a_nm, a_err=_scaled(a_err, scales["a_err"]), c=c_nm,
                  c_err=_scaled(c_err, scales["c_err"]), ac_corr=corr, phi_apolar=phi_apolar,
                  phi_err=phi_err,
                  phi_given=given, chain_volume=v, chain_length=l_max, chain_source=source,
                  unit_given=unit_text, lattice_meaning=meaning, surfaces=surfaces,
                  notes=() if no_cell else _size_notes(a_nm, a_nm if c_nm is None else c_nm,
                                                       scales["a"]))


def _c_equals_a(a, a_err, c, c_err, record, scales):
    """Whether c equals a within :data:`CUBIC_C_SIGMAS` combined standard errors (both
    converted to nm)."""
    a, a_err = a * scales["a"], a_err * scales["a_err"]
    c, c_err = c * scales["c"], c_err * scales["c_err"]
    return abs(c - a) <= CUBIC_C_SIGMAS * math.hypot(a_err, c_err)


def _size_notes(a, c, scale):
    """A note when the cell (a, c in nm; given in a unit of ``scale`` nm) lies outside
    :data:`LYOTROPIC_CELL_NM`, naming the likely nm/Å mix-up."""
    lo, hi = LYOTROPIC_CELL_NM
    largest = max(a, c)
    if lo <= largest <= hi:
        return ()
    given, other, factor = ("nm", "A", 0.1) if scale == 1.0 else ("A", "nm", 10.0)
    cell = f"a = {a:.4g} nm, c = {c:.4g} nm"
    text = (f"{cell} (read in {given}) is {'larger' if largest > hi else 'smaller'} than "
            f"lyotropic cells, whose largest length is {lo:g}-{hi:g} nm")
    if lo <= largest * factor <= hi and (factor < 1) == (largest > hi):
        return (f"{text}; were the numbers in {'Å' if other == 'A' else 'nm'} (a = "
                f"{a * factor:.4g} nm, c = {c * factor:.4g} nm)? Then give unit {other} (the "
                f"'unit' column, --unit {other}, or 'a ({other})' in the header); assessed "
                f"as read",)
    return (f"{text}; check the values and their unit; assessed as read",)


def _scaled(length, scale):
    return None if length is None else length * scale


def with_peak_cells(sample, cells, source):
    """The sample with each of its families judged on that family's own indexed cell.

    Parameters
    ----------
    sample : Sample
    cells : dict
        Lattice name (``"tetragonal"``, ``"hexagonal"``) -> dict with a, a_err, c, c_err
        (nm), ac_corr and log_peak_evidence (plain numbers; more keys are kept), e.g.
        :func:`phasefit.scattering.family_cells` of the sample's indexing.
    source : str
        Where the peaks came from (stated in the output).

    Returns
    -------
    Sample
        With ``peak_cells`` (family key -> cell, plus ``lattice`` and ``source``) and the
        sample-level a, a_err, c, c_err, ac_corr set to None: the CSV's cell is not used.

    Raises
    ------
    PhasefitError
        When a family the sample is judged under has no cell among ``cells`` (its lattice
        does not index the peaks).
    """
    out = {}
    for family in sample.families:
        fam = get_family(family)
        lattice = next((name for name in cells if _family_key(name) == family), None)
        if lattice is None:
            word = "tetragonal" if fam.n == 4 else "hexagonal"
            raise PhasefitError(
                f"the peaks in {source} do not index as {word} ({fam.space_group}), the "
                f"lattice of {fam.name}: too few peaks fit such a cell to fix a and c, so "
                f"{fam.name} cannot be judged on them (check the peaks, or give a lattice "
                f"the peaks index as)")
        cell = dict(cells[lattice])
        missing = [k for k in (*CELL_COLUMNS, "log_peak_evidence") if k not in cell]
        if missing:
            raise ValueError(f"cell of {lattice!r} lacks {', '.join(missing)}")
        out[family] = {**cell, "lattice": lattice, "space_group": fam.space_group,
                       "source": str(source)}
    # A cubic surface is judged on its own lattice's cell; under ``unknown`` only the
    # surfaces whose lattice indexes the peaks stay candidates.
    surfaces = []
    for key in sample.surfaces:
        surface = CUBIC_SURFACES[key]
        lattice = next((name for name in cells if _cubic_key(name) == key), None)
        if lattice is None:
            if "ss" in sample.families or len(sample.surfaces) > 1:
                continue                  # unknown: this lattice does not index the peaks
            raise PhasefitError(
                f"the peaks in {source} do not index as cubic {surface.space_group}, the "
                f"lattice of the {surface.name} surface, so it cannot be judged on them "
                f"(check the peaks, or give a lattice the peaks index as)")
        out[key] = {**dict(cells[lattice]), "lattice": lattice,
                    "space_group": surface.space_group, "source": str(source)}
        surfaces.append(key)
    return replace(sample, peak_cells=out, peaks_source=str(source), notes=(),
                   surfaces=tuple(surfaces), **{k: None for k in CELL_COLUMNS})


def _family_key(lattice_name):
    """The genus-4 family of an ``index`` lattice name, or None."""
    try:
        return get_family(lattice_name).key
    except UnknownFamilyError:
        return None


def _cubic_key(lattice_name):
    """The cubic surface of an ``index`` lattice name (``cubic-Ia3d`` -> ``g``), or None."""
    from ..scattering import get_lattice

    try:
        keys = _cubic_keys(get_lattice(lattice_name).symbol)
    except PhasefitError:
        return None
    return keys[0] if keys else None
