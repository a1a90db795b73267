"""Output helpers shared by the command modules: JSON numbers and printing, the units note."""

import json
import math

__all__ = ["json_float", "print_json", "UNITS_NOTE", "printable", "save_figure"]

#: Said beside every table of dimensionless geometry the commands print.
UNITS_NOTE = "all quantities dimensionless; lengths in units of the lattice constant a"


def json_float(x):
    """``x`` as a JSON number; None (null) for None, NaN and ±inf, which JSON cannot hold."""
    return None if x is None or not math.isfinite(x) else float(x)


def printable(text):
    """``text`` safe for a terminal: control characters (ESC, CR, BEL, ...; all of Unicode
    category Cc but newline and tab) and line separators shown as ``\\xNN``/``\\uNNNN``
    escapes, so that no name in the input can move the cursor or recolour the screen."""
    import unicodedata

    def esc(ch):
        if ch in "\n\t" or unicodedata.category(ch) not in ("Cc", "Zl", "Zp"):
            return ch
        return repr(ch)[1:-1] if ord(ch) < 0x100 else f"\\u{ord(ch):04x}"

    return "".join(map(esc, text))


def print_json(obj):
    print(json.dumps(obj, indent=2))


def save_figure(fig, target, dpi):
    """``fig`` as PNG into ``target`` (a checked :class:`phasefit.report.OutputFile`): staged
    beside it and renamed over it only when complete; no software stamp, so runs compare."""
    with target.staging():
        fig.savefig(target.stage, dpi=dpi, metadata={"Software": None})
