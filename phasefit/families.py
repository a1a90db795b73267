"""The two surface families, their names, and the range where they are computed accurately.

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

__all__ = ["Family", "FAMILIES", "get_family", "FAMILY_NAMES"]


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
        If the name matches neither family.
    """
    if isinstance(name, Family):
        return name
    key = str(name).strip().lower().replace("\u2032", "'").replace("\u2033", "''")
    for fam in FAMILIES.values():
        if key in fam.aliases:
            return fam
    raise UnknownFamilyError(f"unknown family {name!r}; valid names: {', '.join(FAMILY_NAMES)}")
