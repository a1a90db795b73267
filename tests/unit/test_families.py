"""Family names and metadata."""

import pytest

from phasefit import UnknownFamilyError, get_family


@pytest.mark.parametrize("name", ["ss", "SS", "S'-S''", "s'-s''", "tetragonal", "P4/mmm",
                                  "p4/MMM", "123", " 123 "])
def test_tetragonal_aliases(name):
    fam = get_family(name)
    assert (fam.key, fam.n, fam.space_group_number) == ("ss", 4, 123)


@pytest.mark.parametrize("name", ["ht", "H'-T", "hexagonal", "P6/mmm", "191", "HEXAGONAL"])
def test_hexagonal_aliases(name):
    fam = get_family(name)
    assert (fam.key, fam.n, fam.space_group_number) == ("ht", 6, 191)


@pytest.mark.parametrize("name", ["cubic", "", "P4", "124", "R-3m"])
def test_unknown_family_lists_valid_names(name):
    with pytest.raises(UnknownFamilyError) as info:
        get_family(name)
    message = str(info.value)
    assert "\n" not in message
    for valid in ("ss", "S'-S''", "tetragonal", "P4/mmm", "123", "ht", "H'-T", "191"):
        assert valid in message


def test_unit_cell_has_4n_pieces():
    # Fogden (1996) §2: the translational unit comprises 4n prisms (16 resp. 24).
    assert get_family("ss").pieces_per_cell == 16
    assert get_family("ht").pieces_per_cell == 24
