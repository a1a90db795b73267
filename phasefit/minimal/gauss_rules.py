"""Gauss-Legendre rules with cumulative-integration matrices.

The boundary integrals of :mod:`phasefit.minimal.geometry` need both whole-arc integrals and running
integrals (surface coordinates at every node). On a panel with ``q`` Gauss-Legendre nodes the
running integral at the nodes is ``C @ f``, with ``C[i, j] = ∫_{-1}^{x_i} l_j(x) dx`` and
``l_j`` the Lagrange polynomials of the nodes: exact for polynomials of degree < q, and as
accurate as the rule itself for analytic integrands.
"""

from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre

__all__ = ["gauss_legendre"]


@lru_cache(maxsize=None)
def gauss_legendre(order):
    """Nodes, weights and cumulative matrix of the ``order``-point rule on [-1, 1].

    Parameters
    ----------
    order : int
        Number of nodes (>= 2).

    Returns
    -------
    x : (order,) ndarray
        Nodes, increasing.
    w : (order,) ndarray
        Weights.
    C : (order, order) ndarray
        ``(C @ f)[i]`` approximates ``∫_{-1}^{x[i]} f(x) dx`` from the values ``f[j] = f(x[j])``.
    """
    if order < 2:
        raise ValueError(f"quadrature order must be >= 2, got {order}")
    x, w = legendre.leggauss(order)
    vander = legendre.legvander(x, order - 1)
    antideriv = legendre.legint(np.eye(order), lbnd=-1.0, axis=0)
    C = legendre.legvander(x, order) @ antideriv @ np.linalg.inv(vander)
    for arr in (x, w, C):
        arr.setflags(write=False)
    return x, w, C
