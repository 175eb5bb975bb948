"""Python's cyclic garbage collector kept out of the real-time loop. A full
collection scans every object the process holds (in the station: the plant, its diagram and
the growing logs) and stops the loop while it runs: measured with `gc.callbacks`, 60-250 ms
per full collection in the station and in the controller, the 45-49 ms status gap the
benchmark showed at t = 4.43 s of every 1 kHz run. What the loop drops, reference counting
still frees at once; only cycles wait for the end of the run. The same practice as any
real-time Python loop: collect and freeze what setup built, then pause the collector."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def collector_paused() -> Iterator[None]:
    """Collect, freeze what exists (no later collection scans it), and pause the collector
    until the block ends."""
    enabled = gc.isenabled()
    gc.collect()
    gc.freeze()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()
