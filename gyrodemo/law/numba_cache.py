"""Numba's on-disk cache, kept from serving code compiled against another kernel layout.

Numba keys a cached function by its own source file's stamp only. The functions of
:mod:`gyrodemo.law.fused` and :mod:`gyrodemo.law.task_law` read the law's layout constants from
:mod:`gyrodemo.law.kernels` as compile-time constants, so an edit of ``kernels.py`` alone (a new
slot in the law's buffer) would leave their cached code reading the old offsets: wrong
numbers, no error. Each of them calls :func:`drop_if_stale` as it is imported.
:func:`drop_if_stale` records a digest of the files a cache depends on beside the cache
and deletes the cached code of the listed modules when the digest changes. Installed
packages are not affected (an upgrade rewrites every file); an edited checkout is.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path


def drop_if_stale(package_dir: Path, modules: Sequence[str]) -> bool:
    """Delete the cached code of ``modules`` (file stems in ``package_dir``) if any changed.

    Call it before the modules' compiled functions are first called. Errors writing the
    cache folder are ignored (a read-only install keeps no cache of its own).

    Args:
        package_dir: The folder of the modules (their cache is its ``__pycache__``).
        modules: File stems whose sources the cached code depends on, e.g. ``("kernels",
            "fused")``; each one's cached functions are deleted together.

    Returns:
        True if stale cached code was found and deleted.

    """
    digest = hashlib.sha256()
    for stem in modules:
        digest.update((package_dir / f"{stem}.py").read_bytes())
    cache = package_dir / "__pycache__"
    stamp = cache / f"numba-layout-{'-'.join(modules)}.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest.hexdigest():
            return False
        stale = [p for stem in modules for p in cache.glob(f"{stem}.*.nb[ic]")]
        for p in stale:
            p.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest.hexdigest())
        return bool(stale)
    except OSError:
        return False
