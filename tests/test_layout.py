"""Buffer layouts come from their tables: offsets in order, sizes summed, names unique."""

from __future__ import annotations

import pytest

from gyrodemo.law import kernels
from gyrodemo.law.layout import SIZE, offsets


def test_offsets_follow_the_table_in_order_and_the_size_is_the_sum():
    assert offsets([("a", 1), ("b", 3), ("c", 9)]) == {"a": 0, "b": 1, "c": 4, SIZE: 13}


@pytest.mark.parametrize("fields", [[("a", 1), ("a", 2)], [(SIZE, 1)], [("a", 0)]])
def test_a_repeated_name_the_reserved_name_or_an_empty_field_is_refused(fields):
    with pytest.raises(ValueError):
        offsets(fields)


@pytest.mark.parametrize(
    ("table", "prefix", "size"),
    [
        (kernels.LAW_FIELDS, "LAW_", kernels.LAW_SIZE),
        (kernels.STATE_FIELDS, "ST_", kernels.ST_SIZE),
        (kernels.OBSTACLE_FIELDS, "OBS_", None),
    ],
)
def test_every_kernel_offset_is_its_table_s(table, prefix, size):
    # the compiled law reads these module constants; each must be what its table says
    found = offsets(table)
    for name, offset in found.items():
        if name != SIZE:
            assert getattr(kernels, prefix + name) == offset, name
    if size is not None:
        assert size == found[SIZE]
    assert kernels.OUT_TAU == kernels.ST_SIZE + 4 * 6 + 2 * 6  # state, wrench, two twists
