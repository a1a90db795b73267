"""Layering: every import inside phasefit follows the allowed arrows of docs/ARCHITECTURE.md.

The allowed arrows are read from that document (the one place they are stated); the check is
run on the real package and, to show that it can fail, on planted upward, sideways and
deep imports.
"""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "phasefit"
BASICS = {"errors", "families", "_version", "processes", "atomic"}


def allowed_arrows():
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- layering: begin -->(.*?)<!-- layering: end -->", text, re.S).group(1)
    arrows = {}
    for line in block.splitlines():
        if "->" in line:
            src, dst = line.split("->")
            arrows[src.strip()] = set(dst.split())
    return arrows


def unit_of(parts):
    """The layer of a module given its path inside phasefit, e.g. ('mesh', 'export')."""
    if len(parts) == 1:
        return "basics" if parts[0] in BASICS else parts[0]      # __init__, __main__
    return parts[0]


def imported_modules(source, parts):
    """Absolute phasefit module paths (tuples) that ``source`` imports, with line numbers."""
    package = parts[:-1]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "phasefit":
                    yield node.lineno, tuple(alias.name.split(".")[1:])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                target = base + tuple(node.module.split(".")) if node.module else base
            elif node.module and node.module.split(".")[0] == "phasefit":
                target = tuple(node.module.split(".")[1:])
            else:
                continue
            if node.module is None:              # from . import name: each name a module
                for alias in node.names:
                    yield node.lineno, target + (alias.name,)
            else:
                yield node.lineno, target


def violations(source, parts, arrows):
    """Imports of the module at ``parts`` that break the allowed arrows."""
    me = unit_of(parts)
    found = []
    for line, target in imported_modules(source, parts):
        if not target:
            found.append((line, "phasefit", "imports the package facade"))
            continue
        if len(target) == 1 and target[0] in BASICS:
            dest = "basics"
        else:
            dest = target[0]
        if dest == me:
            continue
        name = "phasefit." + ".".join(target)
        if parts == ("__init__",):
            ok = dest in ("minimal", "basics")
        elif parts == ("__main__",):
            ok = dest == "cli"
        else:
            ok = dest in arrows.get(me, set())
        if not ok:
            found.append((line, name, f"{me} may not import {dest}"))
        elif dest != "basics" and len(target) > 1:
            found.append((line, name, f"enter {dest} through its __init__ names"))
    return found


def package_modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        yield path, path.relative_to(PACKAGE).with_suffix("").parts


def test_every_import_follows_the_allowed_arrows():
    arrows = allowed_arrows()
    found = []
    for path, parts in package_modules():
        for line, name, why in violations(path.read_text(encoding="utf-8"), parts, arrows):
            found.append(f"{path.relative_to(ROOT)}:{line}: {name}: {why}")
    assert not found, "\n".join(found)


def test_every_subpackage_has_a_line_in_the_document():
    subpackages = {p.name for p in PACKAGE.iterdir()
                   if (p / "__init__.py").exists() and p.name != "data"}
    assert subpackages <= set(allowed_arrows())


@pytest.mark.parametrize("parts, source, reason", [
    (("minimal", "geometry"), "from ..mesh import piece_mesh\n", "minimal may not import mesh"),
    (("mesh", "export"), "def f():\n    from ..report import plot_plane\n",
     "mesh may not import report"),
    (("inference", "assess"), "from ..cli.main import main\n", "inference may not import cli"),
    (("families",), "from .minimal import compute_member\n", "basics may not import minimal"),
    (("report", "plots"), "from ..mesh.meshing import piece_mesh\n",
     "enter mesh through its __init__ names"),
    (("mesh", "render"), "import phasefit.inference.likelihood\n",
     "mesh may not import inference"),
])
def test_the_check_catches_a_planted_import(parts, source, reason):
    found = violations(source, parts, allowed_arrows())
    assert [why for _, _, why in found] == [reason]


def test_fast_commands_load_no_heavy_library():
    # `phasefit --help` and `phasefit family` must not pay for plotting, meshing or sampling.
    heavy = ["matplotlib", "trimesh", "triangle", "emcee", "corner", "pandas", "xarray",
             "arviz"]
    code = ("import sys; from phasefit.cli import main; "
            "import contextlib, io\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    main(['family', 'ss', '--omega0', '0.5'])\n"
            "    main(['family', 'gyroid', '--json'])\n"
            f"print([m for m in {heavy!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
