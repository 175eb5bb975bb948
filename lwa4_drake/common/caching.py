"""Cache-entry helpers shared by the blocks.

A block that needs the model's dynamics (M, C, G) at the simulated state
evaluates them on a scratch plant Context held in a cache entry of its own
Context, which it sets to its state input first. Each block computes all its
results once per tick in one cache entry, and its output ports read from it.
"""

from __future__ import annotations

from collections.abc import Callable

from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import CacheEntry, LeafSystem, ValueProducer


def declare_scratch_plant_context(system: LeafSystem, plant: MultibodyPlant) -> CacheEntry:
    """Declare on `system` a cache entry holding a scratch plant Context, allocated once.

    The block sets it to its state input at the start of each computation and reads M
    and N from it; nothing it holds outlives that computation.
    """
    model_value = AbstractValue.Make(plant.CreateDefaultContext())
    return system.DeclareCacheEntry(
        "scratch_plant_context",
        ValueProducer(allocate=model_value.Clone, calc=lambda context, value: None),
        {system.nothing_ticket()})


def declare_result_cache(system: LeafSystem, name: str, compute: Callable,
                         prerequisites: set | None = None) -> CacheEntry:
    """Declare a cache entry holding `compute(context)`, recomputed when any of its
    `prerequisites` changes (default: any source: inputs, parameters, time, state)."""

    def calc(context, value) -> None:
        value.set_value(compute(context))

    return system.DeclareCacheEntry(
        name,
        ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=calc),
        prerequisites or {system.all_sources_ticket()},
    )

