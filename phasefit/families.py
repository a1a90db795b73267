"""The surface families, their names, and the range where they are computed accurately.

Two one-parameter (ω0) families and three single cubic surfaces:

* the genus-4 families S'-S'' and H'-T (:data:`FAMILIES`, :func:`get_family`), every command
  that takes ``--omega0`` works on these;
* the cubic bicontinuous surfaces P, D and G of the Bonnet family of Schwarz's D surface
  (:data:`CUBIC_SURFACES`), which have no ω0; :func:`get_surface` accepts either kind, while
  :func:`get_family` refuses the cubic names in one line.

Definition
----------
Both families are Schoen's unbalanced genus-4 triply periodic minimal surfaces, with the
Weierstrass data of Fogden (1996), eq. 2.4, for an integer ``n``:

* ``n = 4``: S'-S'' (tetragonal, P4/mmm, space group 123), key ``"ss"``;
* ``n = 6``: H'-T (hexagonal, P6/mmm, space group 191), key ``"ht"``.

The labyrinths
--------------
The basic piece sits in a prism with base triangle O P Q (O on the vertical axis through the
point A, P at the foot of the vertical edge carrying no vertex on the far side, Q at the
corner where the CD mirror meets the EA mirror) and height c/2. The surface meets five prism
edges, at the vertices A (on OO'), B (on OP), C (on PQ), D (on P'Q') and E (on Q'O'); the four
edges it does not meet belong to the two labyrinths:

* the **first-listed** labyrinth (S' resp. H') contains the vertical edge through P and the top
  edge O'P' (and the part of the axis OO' above A);
* the **second-listed** labyrinth (S'' resp. T) contains the vertical edge through Q and the
  bottom edge OQ (and the part of OO' below A). The unit normal of the parametrization points
  into it. Its volume fraction is ``phi``; it rises with ``omega0``.

References
----------
A. Fogden, Phil. Trans. R. Soc. Lond. A 354 (1996) 2159-2172.
"""

from dataclasses import dataclass

from .errors import UnknownFamilyError

__all__ = ["Family", "FAMILIES", "get_family", "FAMILY_NAMES", "CubicSurface", "CUBIC_SURFACES",
           "CUBIC_NAMES", "SURFACE_NAMES", "get_surface"]


@dataclass(frozen=True)
class Family:
    """Static description of one surface family.

    Attributes
    ----------
    key : str
        Short name used in files and JSON (``"ss"`` or ``"ht"``).
    n : int
        The integer of Fogden's eq. 2.4 (4 or 6).
    name : str
        Printable name (``"S'-S''"`` or ``"H'-T"``).
    lattice : str
        ``"tetragonal"`` or ``"hexagonal"``.
    space_group : str
        Hermann-Mauguin symbol.
    space_group_number : int
        International Tables number.
    labyrinths : tuple of str
        Names of the first- and second-listed labyrinths.
    omega0_min, omega0_max : float
        The range of ``omega0`` over which the exact computation meets its accuracy target
        (relative error <= 1e-10), established by order doubling and a 40-digit mpmath
        reference (``benchmarks/geometry.py``, ``tests/accuracy``): the measured error is
        below 1e-11 at both ends. Outside it phasefit refuses to compute.
    aliases : tuple of str
        Accepted names, lower case (the first is the key).
    """

    key: str
    n: int
    name: str
    lattice: str
    space_group: str
    space_group_number: int
    labyrinths: tuple
    omega0_min: float
    omega0_max: float
    aliases: tuple

    @property
    def pieces_per_cell(self) -> int:
        """Number of basic pieces in the genus-4 translational unit cell (4n)."""
        return 4 * self.n


FAMILIES = {
    "ss": Family(
        key="ss", n=4, name="S'-S''", lattice="tetragonal", space_group="P4/mmm",
        space_group_number=123, labyrinths=("S'", "S''"),
        omega0_min=1e-4, omega0_max=0.9999,
        aliases=("ss", "s'-s''", "tetragonal", "p4/mmm", "123"),
    ),
    "ht": Family(
        key="ht", n=6, name="H'-T", lattice="hexagonal", space_group="P6/mmm",
        space_group_number=191, labyrinths=("H'", "T"),
        omega0_min=1e-4, omega0_max=0.9999,
        aliases=("ht", "h'-t", "hexagonal", "p6/mmm", "191"),
    ),
}

#: Every accepted family name, as printed in messages and help texts.
FAMILY_NAMES = ("ss", "S'-S''", "tetragonal", "P4/mmm", "123",
                "ht", "H'-T", "hexagonal", "P6/mmm", "191")


def _normalised(name):
    return str(name).strip().lower().replace("\u2032", "'").replace("\u2033", "''")


def _family_for(key):
    for fam in FAMILIES.values():
        if key in fam.aliases:
            return fam
    return None


def get_family(name) -> Family:
    """Return the :class:`Family` for any accepted name (case-insensitive).

    Parameters
    ----------
    name : str or Family
        ``ss``, ``S'-S''``, ``tetragonal``, ``P4/mmm``, ``123``, or ``ht``, ``H'-T``,
        ``hexagonal``, ``P6/mmm``, ``191``.

    Raises
    ------
    UnknownFamilyError
        If the name matches neither family; also for the cubic surfaces P, D, G, which have
        no ω0 (the message says so and names the ω0 families).
    """
    if isinstance(name, Family):
        return name
    key = _normalised(name)
    fam = _family_for(key)
    if fam is not None:
        return fam
    cubic = _cubic_for(key)
    if cubic is not None:
        raise UnknownFamilyError(
            f"{name!r} is the cubic {cubic.name} surface ({cubic.space_group}), which has no "
            f"omega0; this needs an omega0 family: ss or ht (see `phasefit family "
            f"{cubic.key}` for the cubic surface)")
    raise UnknownFamilyError(f"unknown family {name!r}; valid names: {', '.join(FAMILY_NAMES)}")


@dataclass(frozen=True)
class CubicSurface:
    """Static description of one cubic bicontinuous minimal surface (no family parameter).

    Attributes
    ----------
    key : str
        Short name used in JSON (``"p"``, ``"d"`` or ``"g"``).
    name : str
        Printable name (``"P"``, ``"D"``, ``"G"``).
    long_name : str
        ``"Schwarz P"``, ``"Schwarz D"``, ``"Schoen gyroid G"``.
    space_group : str
        Hermann-Mauguin symbol of the full symmetry group (labyrinth exchange included), whose
        conventional cubic cell of edge ``a`` all per-cell quantities refer to.
    space_group_number : int
        International Tables number.
    aliases : tuple of str
        Accepted names, lower case (the first is the key).
    """

    key: str
    name: str
    long_name: str
    space_group: str
    space_group_number: int
    aliases: tuple


CUBIC_SURFACES = {
    "p": CubicSurface(key="p", name="P", long_name="Schwarz P", space_group="Im-3m",
                      space_group_number=229, aliases=("p", "im3m", "im-3m", "229", "schwarz p")),
    "d": CubicSurface(key="d", name="D", long_name="Schwarz D", space_group="Pn-3m",
                      space_group_number=224, aliases=("d", "pn3m", "pn-3m", "224", "schwarz d",
                                                       "diamond")),
    "g": CubicSurface(key="g", name="G", long_name="Schoen gyroid G", space_group="Ia-3d",
                      space_group_number=230, aliases=("g", "ia3d", "ia-3d", "230", "gyroid")),
}

#: The accepted cubic-surface names, as printed in messages and help texts.
CUBIC_NAMES = ("p", "Im3m", "d", "Pn3m", "g", "Ia3d", "gyroid")

#: Every name :func:`get_surface` accepts (the ω0 families first).
SURFACE_NAMES = FAMILY_NAMES + CUBIC_NAMES


def _cubic_for(key):
    for surface in CUBIC_SURFACES.values():
        if key in surface.aliases:
            return surface
    return None


def get_surface(name):
    """Return the :class:`Family` or the :class:`CubicSurface` for any accepted name.

    Parameters
    ----------
    name : str, Family or CubicSurface
        A family name (see :func:`get_family`) or a cubic-surface name: ``p``, ``Im3m``,
        ``Im-3m``, ``229``; ``d``, ``Pn3m``, ``Pn-3m``, ``224``, ``diamond``; ``g``, ``Ia3d``,
        ``Ia-3d``, ``230``, ``gyroid`` (case-insensitive).

    Raises
    ------
    UnknownFamilyError
        If the name matches no family and no cubic surface.
    """
    if isinstance(name, (Family, CubicSurface)):
        return name
    key = _normalised(name)
    found = _family_for(key) or _cubic_for(key)
    if found is not None:
        return found
    raise UnknownFamilyError(f"unknown surface {name!r}; valid names: {', '.join(SURFACE_NAMES)}")
