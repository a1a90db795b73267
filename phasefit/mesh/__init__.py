"""Triangle meshes of the exact surfaces and what is made from them.

Pieces, unit cells and blocks (:mod:`.meshing`), cells and blocks of the cubic P, D and G
surfaces (:mod:`.cubic_mesh`), STL/OBJ/PLY files (:mod:`.export`), pictures
of a member (:mod:`.render`), and distances to the surface inside the labyrinths with their
shipped tables (:mod:`.distances`, package data in ``mesh/data/``). Triangle, trimesh and
matplotlib are imported only inside the functions that need them.
"""

from .cubic_mesh import (
                        CubicMesh,
                        cubic_cell_mesh,
                        cubic_estimated_triangles,
                        periodic_euler_characteristic,
                        periodic_labyrinth_fraction,
                        periodic_weld,
)
from .distances import (
                        DISTANCE_TABLE_NODES,
                        DistanceTable,
                        LabyrinthDistances,
                        build_distance_table,
                        distance_table_filename,
                        labyrinth_distances,
                        load_distance_table,
                        write_distance_table,
)
from .export import MESH_FORMATS, write_mesh
from .meshing import (
                        DEFAULT_EDGE_LENGTH,
                        MAX_TRIANGLES,
                        SurfaceMesh,
                        cell_mesh,
                        estimated_triangles,
                        euler_characteristic,
                        lattice_vectors,
                        mesh_area,
                        piece_mesh,
                        piece_phi,
                        piece_sigma,
)
from .render import render_cubic, render_member

__all__ = [
    "CubicMesh", "cubic_cell_mesh", "cubic_estimated_triangles", "periodic_euler_characteristic",
    "periodic_labyrinth_fraction", "periodic_weld",
    "DISTANCE_TABLE_NODES", "DistanceTable", "LabyrinthDistances", "build_distance_table",
    "distance_table_filename", "labyrinth_distances", "load_distance_table",
    "write_distance_table", "MESH_FORMATS", "write_mesh", "DEFAULT_EDGE_LENGTH", "MAX_TRIANGLES",
    "SurfaceMesh", "cell_mesh", "estimated_triangles", "euler_characteristic", "lattice_vectors",
    "mesh_area", "piece_mesh", "piece_phi", "piece_sigma", "render_member", "render_cubic",
]
