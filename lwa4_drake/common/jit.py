"""The one policy for compiled (numba) kernels: plain arrays in, arrays out, no Drake types.

The kernels live beside the block they serve (`control/law/kernels.py` beside
`control/law/system.py`, ...); this module is the one place that says how all of
them are compiled and cached. A kernel module is any module of the package that
decorates a function with `@jit`.

`jit` is numba's `njit(cache=True)`. Compiled code is cached on disk; numba
looks for a writable folder (NUMBA_CACHE_DIR, the source folder's __pycache__,
then the user's cache) and raises at import if it finds none, as on a read-only
install with an unwritable HOME. `ensure_cache_dir` then points numba at a
fresh temporary folder instead: the kernels still work, they compile once per
process.

numba checks a cached kernel against its own source file only, not against
the kernels it calls from other files: after an edit or an upgrade, a caller
could keep running the old code of its callee. `purge_stale_cache` stamps each
kernel folder's cache with a hash of all kernel sources and empties it when
they change.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba


def writable(folder: Path) -> bool:
    """Whether a file can be created in `folder` (creating the folder if need be)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


PACKAGE = Path(__file__).resolve().parents[1]


def kernel_sources() -> list[Path]:
    """Every module of the package that compiles a kernel (decorates with `@jit`)."""
    return [source for source in sorted(PACKAGE.rglob("*.py"))
            if "\n@jit" in source.read_text(encoding="utf-8")]


def cache_candidates(sources: list[Path]) -> list[list[Path]]:
    """Where numba can cache every kernel, in its order (numba.core.caching's locators),
    each a list of folders that must all be writable: NUMBA_CACHE_DIR, or the __pycache__
    beside each kernel module, or the user's cache."""
    alternatives = [[Path(os.environ["NUMBA_CACHE_DIR"])]] if os.environ.get(
        "NUMBA_CACHE_DIR") else []
    alternatives.append(sorted({source.parent / "__pycache__" for source in sources}))
    alternatives.append([Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
                         / "numba"])
    return alternatives


def ensure_cache_dir(alternatives: list[list[Path]]) -> str | None:
    """If no alternative is writable whole, point numba at a temporary folder; return it."""
    if any(all(writable(folder) for folder in folders) for folders in alternatives):
        return None
    folder = tempfile.mkdtemp(prefix="lwa4_drake_numba_")
    os.environ["NUMBA_CACHE_DIR"] = folder
    numba.config.CACHE_DIR = folder
    return folder


def kernel_sources_hash(sources: list[Path]) -> str:
    """A hash of the kernel source files (their paths in the package and their text)."""
    digest = hashlib.sha256()
    for source in sources:
        digest.update(str(source.relative_to(PACKAGE)).encode() + source.read_bytes())
    return digest.hexdigest()[:16]


def purge_stale_cache(folder: Path, stamp: str) -> bool:
    """Delete numba's cached kernels in `folder` unless it holds `stamp`; True if purged."""
    marker = folder / "lwa4_drake_kernels.stamp"
    try:
        if marker.read_text() == stamp:
            return False
    except OSError:
        pass
    try:
        for cached in list(folder.glob("*.nbi")) + list(folder.glob("*.nbc")):
            cached.unlink(missing_ok=True)
        marker.write_text(stamp)
    except OSError:
        return False  # not ours to clean (read-only): numba will not use it either
    return True


#: The temporary folder used when no other was writable (None: numba chose its own).
_KERNEL_SOURCES = kernel_sources()
FALLBACK_CACHE_DIR = ensure_cache_dir(cache_candidates(_KERNEL_SOURCES))
_STAMP = kernel_sources_hash(_KERNEL_SOURCES)
for _folder in sorted({source.parent / "__pycache__" for source in _KERNEL_SOURCES}):
    if writable(_folder):
        purge_stale_cache(_folder, _STAMP)

jit = numba.njit(cache=True, nogil=True)
