"""Benchmark of the distances inside the labyrinths: the two methods and the shipped tables.

Run:  python benchmarks/distances.py [--quick]

Prints the machine, then for members of both families (ω0 between the tables' nodes):
the farthest-point distance of each labyrinth by nearest points on the exact mesh against
the voxel distance transform (target: within 1.5 voxels of 1/64 a), the grid's φ against the
exact φ (target: 0.01), the shipped table's PCHIP interpolation against a fresh computation
(target: 1e-3 a), and the time per member. The test suite checks one member per property;
this sweep covers both families across the range (about 3 minutes on 2 cores).
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit import compute_member, get_family  # noqa: E402
from phasefit.mesh import labyrinth_distances, load_distance_table  # noqa: E402

MEMBERS = [("ss", 0.3), ("ss", 0.8), ("ht", 0.15), ("ht", 0.6)]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="one member per family")
    args = p.parse_args(argv)
    members = MEMBERS[::2] if args.quick else MEMBERS
    print(describe())
    print("\nmember            labyrinth  nearest (a)  voxel (a)  gap/voxel  table-fresh (a)"
          "   targets: gap < 1.5 voxels, table within 1e-3 a")
    worst_gap, worst_table, worst_phi = 0.0, 0.0, 0.0
    for family, omega0 in members:
        t0 = time.perf_counter()
        r = labyrinth_distances(family, omega0)
        elapsed = time.perf_counter() - t0
        table = load_distance_table(family)
        for name in ("first", "second"):
            exact, voxel = getattr(r, f"max_{name}"), getattr(r, f"max_{name}_voxel")
            off = abs(float(table(f"max_{name}", omega0)) - exact)
            gap = abs(exact - voxel) / r.voxel
            worst_gap, worst_table = max(worst_gap, gap), max(worst_table, off)
            print(f"{get_family(family).name:7s} {omega0:<8g}  {name:9s}  {exact:11.5f}  "
                  f"{voxel:9.5f}  {gap:9.2f}  {off:15.1e}")
        phi_gap = abs(r.phi_grid - compute_member(family, omega0).phi)
        worst_phi = max(worst_phi, phi_gap)
        print(f"{'':16s}  grid φ − exact φ {phi_gap:.1e} (target 0.01); {elapsed:.1f} s")
    print(f"\nworst: gap {worst_gap:.2f} voxels (target 1.5), table {worst_table:.1e} a "
          f"(target 1e-3), grid φ {worst_phi:.1e} (target 0.01)")


if __name__ == "__main__":
    main()
