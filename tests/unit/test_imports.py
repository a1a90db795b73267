"""Layering: the numerical modules do not pull in plotting."""

import subprocess
import sys


def test_geometry_and_tables_do_not_import_matplotlib():
    code = ("import sys, phasefit, phasefit.minimal.tables, phasefit.minimal.landmarks; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
