"""Output folders: which ones are ours, and how a run folder is replaced whole.

Every folder lwa4-sim writes holds a marker, `lwa4-sim.json`, that names its
kind: "run" (one run's files) or "batch" (a sweep's or a reproduction's members
and summary). Writing into an existing folder that is neither empty nor ours of
that kind is refused with a one-line ScenarioError, unless forced.

A run is written into a fresh folder beside its target, `.NAME.partial-XXXX`,
then swapped in: the old folder is renamed away, the new one renamed in, the
old one deleted. The target holds the previous run or the new one, never a
mix; a process killed outright leaves its partial folder hidden beside it.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from lwa4_drake.common.atomic import set_ordinary_mode, write_text_atomically
from lwa4_drake.common.errors import ScenarioError

MARKER_FILE = "lwa4-sim.json"
RUN = "run"
BATCH = "batch"


def kind_of(folder: Path) -> str | None:
    """The kind named by `folder`'s marker; None when it has none."""
    try:
        marker = json.loads((folder / MARKER_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return marker.get("kind") if isinstance(marker, dict) else None


def claim(folder: Path, kind: str, force: bool = False) -> Path:
    """`folder`, absolute, once it may be written as a `kind` folder: absent, empty, ours
    of that kind, or `force` (a run replaces anything; a batch needs a folder);
    otherwise ScenarioError."""
    target = Path(os.path.abspath(folder))
    is_folder = target.is_dir() and not target.is_symlink()
    if not (target.exists() or target.is_symlink()) or force and (kind == RUN or is_folder):
        return target
    if not is_folder:
        what = "is not a folder"
    elif not any(target.iterdir()) or (found := kind_of(target)) == kind:
        return target
    elif found:
        what = f"is a {found} folder of lwa4-sim, not a {kind} folder"
    else:
        what = f"holds files but no {MARKER_FILE}, the mark of a folder lwa4-sim wrote"
    hint = "" if force else "; use --force to write there anyway"
    raise ScenarioError(f"{folder}: {what}{hint}")


def mark(folder: Path, kind: str) -> None:
    """Make `folder` (created if need be) a `kind` folder of ours."""
    folder.mkdir(parents=True, exist_ok=True)
    write_text_atomically(folder / MARKER_FILE,
                          json.dumps({"written_by": "lwa4-sim", "kind": kind}) + "\n")


@contextmanager
def replaced(target: Path, force: bool = False) -> Iterator[Path]:
    """A fresh run folder beside `target` to write into, swapped in for `target` when
    the block ends; if the block raises, `target` is left as it was."""
    target = claim(target, RUN, force)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    set_ordinary_mode(staging, 0o777)  # mkdtemp makes 0700
    mark(staging, RUN)
    yield staging
    _swap_in(staging, target)


def _swap_in(staging: Path, target: Path) -> None:
    if not (target.exists() or target.is_symlink()):
        os.rename(staging, target)
        return
    old = staging.with_name(staging.name.replace(".partial-", ".old-", 1))
    os.rename(target, old)
    os.rename(staging, target)
    if old.is_dir() and not old.is_symlink():
        shutil.rmtree(old)
    else:
        old.unlink()
