"""One run: the scenario (YAML → dataclasses), the scene in plant + SceneGraph, the wired diagram, the simulator and its TimeSeries, Drake's DiffIK peer."""
