"""Tests of the constant-mean-curvature solvers (phasefit.cmc)."""

import csv
from pathlib import Path

#: The independent reference points: the exact-mesh solver on refined meshes, h² extrapolation
#: (benchmarks/cmc_reference.py wrote them; provenance in the file's header).
REFERENCE_CSV = Path(__file__).resolve().parents[1] / "data" / "cmc_reference.csv"


def reference_rows(family=None):
    """The rows of tests/data/cmc_reference.csv (strings), one family's or all."""
    text = REFERENCE_CSV.read_text()
    rows = csv.DictReader(ln for ln in text.splitlines() if not ln.startswith("#"))
    return [r for r in rows if family is None or r["family"] == family]
