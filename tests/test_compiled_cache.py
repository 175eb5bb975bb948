"""The numba cache folder: a read-only install with an unwritable HOME still works."""

from __future__ import annotations

import os
from pathlib import Path

import numba

from lwa4_drake.compiled import ensure_cache_dir, writable


def test_no_writable_candidate_falls_back_to_a_temporary_folder(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)  # restored after
    unwritable = [blocker / "numba", blocker / "__pycache__"]  # below a file: never creatable
    assert not any(writable(folder) for folder in unwritable)
    folder = ensure_cache_dir(unwritable)
    assert folder is not None and writable(Path(folder))
    assert os.environ["NUMBA_CACHE_DIR"] == folder


def test_a_writable_candidate_is_left_to_numba(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    assert ensure_cache_dir([tmp_path / "cache"]) is None
    assert "NUMBA_CACHE_DIR" not in os.environ
