"""The one wxyz <-> matrix conversion: correct, and free of eigenpy's native leak."""

from __future__ import annotations

import ctypes
import sys

import numpy as np
import pinocchio as pin
import pytest

from gyrodemo.rotations import matrix_from_wxyz, wxyz_from_matrix


def test_wxyz_round_trips_and_matches_pinocchio():
    rng = np.random.default_rng(3)
    for _ in range(200):
        R = pin.exp3(rng.normal(size=3))
        for layout in (np.ascontiguousarray(R), np.asfortranarray(R)):
            wxyz = wxyz_from_matrix(layout)
            assert np.linalg.norm(wxyz) == pytest.approx(1.0)
            assert np.allclose(matrix_from_wxyz(wxyz), R, atol=1e-12)


class _Mallinfo2(ctypes.Structure):
    _fields_ = [
        (name, ctypes.c_size_t)
        for name in (
            "arena", "ordblks", "smblks", "hblks", "hblkhd",
            "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost",
        )
    ]  # fmt: skip


def _heap_in_use() -> int:
    libc = ctypes.CDLL("libc.so.6")
    if not hasattr(libc, "mallinfo2"):
        pytest.skip("needs glibc >= 2.33 (mallinfo2)")
    libc.mallinfo2.restype = _Mallinfo2
    return int(libc.mallinfo2().uordblks)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads glibc's heap counter")
def test_converting_a_row_major_matrix_does_not_leak_native_memory():
    """eigenpy 3.13 leaks 80 B per Quaternion(C-order matrix): 8 MB over this loop."""
    R = np.ascontiguousarray(np.eye(3))  # what the controller hands the scene (C order)
    for _ in range(1000):
        wxyz_from_matrix(R)
    before = _heap_in_use()
    for _ in range(100_000):
        wxyz_from_matrix(R)
    assert _heap_in_use() - before < 1_000_000
