"""The exact S'-S'' and H'-T minimal-surface families: Weierstrass kernels, quadrature,
one member's geometry, independent cross-checks, landmarks, the inverse map and the shipped
tables (package data in ``minimal/data/``)."""
