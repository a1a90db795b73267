"""Benchmark of the surface meshes: speed and accuracy.

Run:  python benchmarks/surface.py

Targets (2-core machine): unit-cell mesh at the default resolution <= 2 s; export <= 1 s.
Accuracy: σ and φ from the mesh within 1e-4 of the exact values at the default resolution.
"""

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit import compute_member, get_family  # noqa: E402
from phasefit.mesh.export import write_mesh  # noqa: E402
from phasefit.mesh.meshing import DEFAULT_EDGE_LENGTH, cell_mesh, piece_mesh, piece_phi, piece_sigma  # noqa: E402


def main():
    print(describe())
    print(f"\ndefault edge length {DEFAULT_EDGE_LENGTH} a")
    print("\n1. unit-cell mesh (piece + assembly + welding) and export   (targets 2 s, 1 s)")
    with tempfile.TemporaryDirectory() as tmp:
        for family, omega0 in (("ss", 0.5), ("ht", 0.45)):
            t0 = time.perf_counter()
            piece = piece_mesh(family, omega0)
            t1 = time.perf_counter()
            cell = cell_mesh(piece)
            t2 = time.perf_counter()
            times = []
            for ext in ("stl", "ply", "obj"):
                t3 = time.perf_counter()
                write_mesh(cell, Path(tmp) / f"{family}_cell.{ext}")
                times.append(f"{ext} {time.perf_counter() - t3:.2f} s")
            print(f"   {get_family(family).name:7s} omega0 = {omega0}: piece {t1 - t0:.2f} s "
                  f"({len(piece.faces)} triangles), cell {t2 - t0:.2f} s in all "
                  f"({len(cell.faces)} triangles); export {', '.join(times)}")

    print("\n2. accuracy of the mesh at the default resolution (relative to the exact values)")
    for family in ("ss", "ht"):
        for omega0 in (1e-4, 0.01, 0.1, 0.5, 0.9, 0.99, 0.9999):
            m = compute_member(family, omega0)
            mesh = piece_mesh(family, omega0)
            print(f"   {get_family(family).name:7s} omega0 = {omega0:<7g} sigma "
                  f"{piece_sigma(mesh) / m.sigma - 1:+.1e}, phi {piece_phi(mesh) / m.phi - 1:+.1e}"
                  f"   (target |.| <= 1e-4)")


if __name__ == "__main__":
    main()
