"""lwa4_drake: null-space obstacle avoidance for a redundant arm serving a person, in Drake.

The public face. Notebooks, the documentation and users import from here, so that a module's
move inside the package breaks none of them:

    from lwa4_drake import load_scenario, build_diagram, simulate, run_to_folder

The names are loaded on first use (PEP 562), so `import lwa4_drake` costs nothing and the
command line starts without Drake until a command needs it.
"""

from __future__ import annotations

import importlib

#: Public name -> the module that defines it.
_PUBLIC = {
    # a run, end to end
    "Scenario": "simulation.scenario",
    "load_scenario": "simulation.scenario",
    "build_diagram": "simulation.diagram",
    "simulate": "simulation.simulate",
    "TimeSeries": "simulation.timeseries",
    "run_to_folder": "results.run_folder",
    "load_series": "results.run_folder",
    "compute_metrics": "results.metrics",
    # the diagram's blocks and what wires them (notebook 01)
    "add_scene": "simulation.scene",
    "controller_settings": "simulation.diagram",
    "distance_weight": "simulation.diagram",
    "spoon_target": "simulation.diagram",
    "trapezoidal_line": "control.trajectory",
    "TaskSpaceController": "control.law.system",
    "unpack_log": "control.law.system",
    "NullSpaceObjective": "control.objective.system",
    "SafetyFilter": "control.safety.system",
    "ChainKinematics": "robot.kinematics",
    "DistanceModel": "geometry.critical_points",
    "PairTable": "geometry.critical_points",
    "TOOL_FRAME": "robot.lwa4",
    "default_joint_limits": "robot.lwa4",
    # the person (notebook 03)
    "Percentile": "person.anthropometry",
    "dimensions": "person.anthropometry",
    "seated_body": "person.motion_source",
    "person_separation": "results.metrics",
    "person_approach_speeds": "results.metrics",
    "separation_figure": "results.figures",
    # studies (notebook 02)
    "Job": "studies.experiments",
    "run_jobs": "studies.experiments",
    "link_two_comparison": "results.figures",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name not in _PUBLIC:
        raise AttributeError(f"module 'lwa4_drake' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"lwa4_drake.{_PUBLIC[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
