"""Cache-entry helpers shared by the blocks.

A block that needs the model's dynamics or kinematics (M, C, G, body poses) at
the simulated state evaluates them on a scratch plant Context held in a cache
entry that mirrors its state input; Drake recomputes it only when that input
changes, and it lives in the block's own Context. Each block computes all its
results once per tick in one cache entry, and its output ports read from it.
"""

from __future__ import annotations

from collections.abc import Callable

from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import CacheEntry, InputPort, LeafSystem, ValueProducer


def declare_plant_context_cache(
    system: LeafSystem, plant: MultibodyPlant, state_port: InputPort
) -> CacheEntry:
    """Declare on `system` a cache entry holding a plant Context set to `state_port`'s [q; v]."""
    model_value = AbstractValue.Make(plant.CreateDefaultContext())

    def calc(context, value) -> None:
        plant.SetPositionsAndVelocities(value.get_mutable_value(), state_port.Eval(context))

    return system.DeclareCacheEntry(
        "plant_context", ValueProducer(allocate=model_value.Clone, calc=calc), {state_port.ticket()}
    )


def declare_result_cache(system: LeafSystem, name: str, compute: Callable) -> CacheEntry:
    """Declare a cache entry holding `compute(context)`, recomputed when any source changes
    (inputs, parameters, time, state)."""

    def calc(context, value) -> None:
        value.set_value(compute(context))

    return system.DeclareCacheEntry(
        name,
        ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=calc),
        {system.all_sources_ticket()},
    )

