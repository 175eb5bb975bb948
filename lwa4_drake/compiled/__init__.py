"""Compiled (numba) kernels of the control tick: plain arrays in, arrays out, no Drake types.

`jit` is numba's `njit(cache=True)`. Compiled code is cached on disk; numba
looks for a writable folder (NUMBA_CACHE_DIR, the package's __pycache__, then
the user's cache) and raises at import if it finds none, as on a read-only
install with an unwritable HOME. `ensure_cache_dir` then points numba at a
fresh temporary folder instead: the kernels still work, they compile once per
process.
"""

from __future__ import annotations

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


#: The temporary folder used when no other was writable (None: numba chose its own).
FALLBACK_CACHE_DIR = ensure_cache_dir()

jit = numba.njit(cache=True, nogil=True)
