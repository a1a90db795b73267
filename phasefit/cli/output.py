"""Output helpers shared by the command modules: JSON numbers and printing, the units note."""

import json
import math

__all__ = ["json_float", "print_json", "UNITS_NOTE"]

#: Said beside every table of dimensionless geometry the commands print.
UNITS_NOTE = "all quantities dimensionless; lengths in units of the lattice constant a"


def json_float(x):
    """``x`` as a JSON number; None (null) for None, NaN and ±inf, which JSON cannot hold."""
    return None if x is None or not math.isfinite(x) else float(x)


def print_json(obj):
    print(json.dumps(obj, indent=2))
