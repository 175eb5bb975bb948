"""Compiled (numba) kernels of the control tick: plain arrays in, arrays out, no Drake types.

`jit` is numba's `njit(cache=True)`. Compiled code is cached on disk; numba
looks for a writable folder (NUMBA_CACHE_DIR, the package's __pycache__, then
the user's cache) and raises at import if it finds none, as on a read-only
install with an unwritable HOME. `ensure_cache_dir` then points numba at a
fresh temporary folder instead: the kernels still work, they compile once per
process.

numba checks a cached kernel against its own source file only, not against
the kernels it calls from other files: after an edit or an upgrade, a caller
could keep running the old code of its callee. `purge_stale_cache` stamps the
cache folder with a hash of all kernel sources and empties it when they change.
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


def cache_candidates() -> list[Path]:
    """The folders numba would try, in its order (numba.core.caching's locators)."""
    folders = []
    if os.environ.get("NUMBA_CACHE_DIR"):
        folders.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    folders.append(Path(__file__).parent / "__pycache__")
    folders.append(Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "numba")
    return folders


def ensure_cache_dir(candidates: list[Path] | None = None) -> str | None:
    """If no candidate folder is writable, point numba at a temporary one; return it."""
    if any(writable(folder) for folder in (candidates or cache_candidates())):
        return None
    folder = tempfile.mkdtemp(prefix="lwa4_drake_numba_")
    os.environ["NUMBA_CACHE_DIR"] = folder
    numba.config.CACHE_DIR = folder
    return folder


def kernel_sources_hash() -> str:
    """A hash of every kernel source file of this package."""
    digest = hashlib.sha256()
    for source in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(source.name.encode() + source.read_bytes())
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
FALLBACK_CACHE_DIR = ensure_cache_dir()
if writable(Path(__file__).parent / "__pycache__"):
    purge_stale_cache(Path(__file__).parent / "__pycache__", kernel_sources_hash())

jit = numba.njit(cache=True, nogil=True)
