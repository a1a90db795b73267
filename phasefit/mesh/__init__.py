"""Triangle meshes of the exact surfaces: pieces, unit cells, blocks; STL/OBJ/PLY export;
pictures; distances to the surface inside the labyrinths (tables in ``mesh/data/``)."""
