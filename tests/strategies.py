"""Hypothesis strategies for scenario documents: valid ones, and invalid mutations of the
shipped files.

`scenario_documents()` draws plain data (a dict that `scenario_from_document` takes,
or `yaml_dump` writes as a scenario file): short runs with every key drawn in range,
obstacles anywhere including inside the links, random active-joint subsets and task
axes. `invalid_scenario_files()` draws (YAML text, a fragment the one-line error must
contain): a shipped file with one mutation that no valid scenario has.
"""

from __future__ import annotations

import json
import math
import re
import typing

import numpy as np
from hypothesis import strategies as st
from pydrake.common.yaml import yaml_load

from lwa4_drake.common.yaml_input import MAX_NESTING
from lwa4_drake.robot.lwa4 import NUM_JOINTS, default_joint_limits
from lwa4_drake.simulation.scenario import YAML_TAG_KEY, Scenario, shipped_scenarios
from lwa4_drake.studies.experiments import yaml_number

#: Valid ranges drawn (documented in docs/guide/troubleshooting.md).
DURATION_S = (0.05, 0.2)
CONTROL_PERIODS_S = (0.001, 0.002, 0.005, 0.01)
OBSTACLE_BOX_M = ((-0.7, 0.7), (-0.7, 0.7), (-0.2, 1.3))
RADIUS_M = (0.0, 0.15)
GAIN = (0.5, 1000.0)
ESCAPE_VELOCITY = (0.0, 30.0)
_LIMITS = default_joint_limits()
JOINT_LIMITS_DEG = tuple(zip(np.degrees(_LIMITS.position_lower),
                             np.degrees(_LIMITS.position_upper), strict=True))

def _inside_link_one() -> st.SearchStrategy[list[float]]:
    """A point inside paper link one (the column from the base to the shoulder, 0.04 m
    capsule), which no joint moves: the obstacle starts inside a link."""
    near_axis = st.floats(-0.02, 0.02)
    return st.tuples(near_axis, near_axis, st.floats(0.05, 0.3)).map(list)


def obstacles() -> st.SearchStrategy[list[dict]]:
    position = st.one_of(st.tuples(*(st.floats(*b) for b in OBSTACLE_BOX_M)).map(list),
                         _inside_link_one(),
                         st.just([0.0, 0.0, 0.2]))  # exactly on link one's axis
    obstacle = st.fixed_dictionaries({"position": position, "radius": st.floats(*RADIUS_M)})
    return st.lists(obstacle, max_size=4).map(
        lambda items: [dict(item, name=f"ob{i}") for i, item in enumerate(items)])


@st.composite
def scenario_documents(draw) -> dict:
    """A valid, short scenario document (see the module docstring)."""
    active = sorted(draw(st.lists(st.integers(1, NUM_JOINTS), min_size=2, max_size=NUM_JOINTS,
                                  unique=True)))
    axes = draw(st.lists(st.sampled_from(["x", "y", "z"]), min_size=1,
                         max_size=min(3, len(active) - 1), unique=True))
    period = draw(st.sampled_from(CONTROL_PERIODS_S))
    gain = st.floats(*GAIN)
    q0 = [draw(st.floats(*limits)) for limits in JOINT_LIMITS_DEG]
    return {
        "name": "fuzz",
        "duration": draw(st.floats(*DURATION_S)),
        "log_period": period * draw(st.integers(1, 3)),
        "q0_deg": q0,
        "obstacles": draw(obstacles()),
        "trajectory": draw(st.fixed_dictionaries({}, optional={
            "displacement": st.tuples(*[st.floats(-0.5, 0.5)] * 3).map(list),
            "peak_speed": st.floats(0.01, 1.0),
            "acceleration": st.floats(0.05, 5.0),
            "start_time": st.floats(0.0, 0.1),
        })),
        "control": draw(st.fixed_dictionaries({
            "period": st.just(period),
            "active_joints": st.just(active),
            "task_axes": st.just(axes),
        }, optional={
            "gains": st.fixed_dictionaries({"kp": gain, "kv": gain, "kn": gain}),
            "nonlinear_terms": st.sampled_from(["full", "gravity"]),
            "null_space": st.sampled_from(["paper", "strict"]),
            "damping_threshold": st.floats(1e-3, 0.2),
            "max_damping": st.floats(1e-3, 0.2),
        })),
        "avoidance": draw(st.fixed_dictionaries({}, optional={
            "objective": st.sampled_from(["exponential", "reciprocal", "distance_sum",
                                          "distance_squared"]),
            "escape_velocity": st.floats(*ESCAPE_VELOCITY),
            "decay_length": st.floats(0.01, 2.0),
            "gain": st.one_of(st.none(), st.floats(0.0, 100.0)),
            "distance_floor": st.floats(1e-4, 1e-2),
            "distance_model": st.sampled_from(["capsule", "line"]),
            "links": st.lists(st.integers(1, 4), max_size=4, unique=True),
        })),
        "safety": draw(safety_sections()),
    }


@st.composite
def safety_sections(draw) -> dict:
    """The safety filter's section: on or off, any gains and clearances in range."""
    clearance = draw(st.floats(0.0, 0.05))
    section = draw(st.fixed_dictionaries({
        "enabled": st.booleans(),
        "clearance": st.just(clearance),
        "activation_distance": st.floats(clearance + 0.01, 0.3),
    }, optional={
        "k0": st.floats(10.0, 1e4),
        "k1": st.one_of(st.none(), st.floats(1.0, 200.0)),
        "task_may_yield": st.booleans(),
        "yield_weight": st.floats(1.0, 1e4),
        "joint_speed_limits": st.booleans(),
        "speed_gain": st.floats(1.0, 100.0),
    }))
    if section["enabled"] and draw(st.booleans()):  # the arm's limits as hard rows
        section["joint_limits"] = True
        section["position_k1"] = draw(st.floats(0.5, section.get("speed_gain", 20.0)))
    return section


# ---- invalid mutations of the shipped files --------------------------------------------

SHIPPED = {name: yaml_load(filename=str(path), private=True)
           for name, path in sorted(shipped_scenarios().items())}
SHIPPED_TEXT = {name: path.read_text() for name, path in sorted(shipped_scenarios().items())}


def flow_yaml(node, marks: dict[tuple, str] | None = None, path: tuple = ()) -> str:
    """`node` as one line of flow YAML; `marks` maps a path (keys and indices) to raw
    text: put before the node when it ends with a space (an anchor, "&a "), else in
    place of it (an alias "*a", a number past a double's range)."""
    mark = (marks or {}).get(path, "")
    if mark and not mark.endswith(" "):
        return mark
    if isinstance(node, dict):
        text = "{" + ", ".join(f"{json.dumps(str(k))}: {flow_yaml(v, marks, path + (k,))}"
                               for k, v in node.items()) + "}"
    elif isinstance(node, list):
        text = "[" + ", ".join(flow_yaml(v, marks, path + (i,)) for i, v in enumerate(node)) + "]"
    elif isinstance(node, float):
        text = yaml_number(node)
    else:  # str, int, bool, None
        text = json.dumps(node)
    return mark + text


def dotted(path: tuple) -> str:
    """A document path as the error messages name it: control.gains.kp, q0_deg[2]."""
    return "".join(f"[{step}]" if isinstance(step, int) else f".{step}" for step in path)[1:]


def _hint_at(path: tuple):
    """The schema type at a document path (an optional list: the list)."""
    hint = Scenario
    for step in path:
        hint = (typing.get_args(hint)[0] if isinstance(step, int)
                else typing.get_type_hints(hint)[step])
        listed = [a for a in typing.get_args(hint) if typing.get_origin(a) is list]
        if type(None) in typing.get_args(hint) and listed:
            hint = listed[0]
    return hint


def _paths(node, path: tuple = ()) -> list[tuple]:
    """Every path in a document, the root's () first."""
    children = (node.items() if isinstance(node, dict)
                else enumerate(node) if isinstance(node, list) else ())
    return [path] + [p for key, child in children for p in _paths(child, path + (key,))]


def _at(document, path: tuple):
    for step in path:
        document = document[step]
    return document


def _put(document, path: tuple, value) -> None:
    """Set the node at `path`, creating the mappings on the way."""
    node = document
    for step in path[:-1]:
        node = node[step] if isinstance(node, list) else node.setdefault(step, {})
    node[path[-1]] = value


def _shipped() -> st.SearchStrategy[dict]:
    return st.sampled_from(sorted(SHIPPED)).map(lambda name: json.loads(json.dumps(SHIPPED[name])))


def _float_paths(document) -> list[tuple]:
    return [p for p in _paths(document)[1:] if _hint_at(p) in (float, float | None)]


def _wrong_for(hint) -> st.SearchStrategy:
    """Values that cannot stand for `hint`."""
    mapping = st.dictionaries(st.sampled_from(["a", "b"]), st.integers(), min_size=1)
    if hint in (float, float | None):
        return st.one_of(st.booleans(), st.sampled_from(["soon", "1e3", "", "inf"]),
                         st.lists(st.integers(), max_size=2), mapping)
    if hint is int:
        return st.one_of(st.booleans(), st.floats(0.5, 6.5).filter(lambda x: x != int(x)),
                         st.sampled_from(["two", "3"]), st.lists(st.integers(), max_size=2))
    if hint is str:
        return st.one_of(st.booleans(), st.integers(), st.floats(allow_nan=False),
                         st.lists(st.text(max_size=3), max_size=2), mapping)
    if typing.get_origin(hint) is list:
        return st.one_of(st.integers(), st.sampled_from(["1, 2, 3", "none"]), mapping)
    return st.one_of(st.integers(), st.text(max_size=5), st.lists(st.integers(), max_size=2))


@st.composite
def wrong_types(draw) -> tuple[str, str]:
    document = draw(_shipped())
    path = draw(st.sampled_from(_paths(document)[1:]))
    _put(document, path, draw(_wrong_for(_hint_at(path))))
    return flow_yaml(document), f"{dotted(path)}: expected "


@st.composite
def unknown_keys(draw) -> tuple[str, str]:
    document = draw(_shipped())
    path = draw(st.sampled_from([p for p in _paths(document) if isinstance(_at(document, p), dict)]))
    known = set(typing.get_type_hints(_hint_at(path))) | {YAML_TAG_KEY}
    key = draw(st.from_regex(r"[a-z_]{1,12}", fullmatch=True).filter(lambda k: k not in known))
    _at(document, path)[key] = draw(st.integers())
    return flow_yaml(document), f"{dotted(path + (key,))}: unknown key"


#: Values check_scenario refuses, by key.
OUT_OF_RANGE = {
    ("name",): st.sampled_from(["../up", "a/b", ".hidden", "x" * 65, "tab\tname", ""]),
    ("duration",): st.one_of(st.floats(max_value=0.0), st.floats(3600.5, 1e300)),
    ("log_period",): st.floats(max_value=0.0),
    ("divergence_speed",): st.floats(max_value=0.0),
    ("robot",): st.sampled_from(["kuka_iiwa", "lwa4.urdf", "no/such.robot.yaml"]),
    ("q0_deg",): st.lists(st.floats(-90, 90), max_size=12).filter(lambda q: len(q) != 7),
    ("obstacles",): st.just([{"name": "a"}, {"name": "a"}]),
    ("trajectory", "peak_speed"): st.floats(max_value=0.0),
    ("trajectory", "acceleration"): st.floats(max_value=0.0),
    ("trajectory", "start_time"): st.floats(max_value=-1e-9),
    ("trajectory", "displacement"): st.lists(st.floats(-1, 1), max_size=5).filter(
        lambda d: len(d) != 3),
    ("control", "gains", "kv"): st.floats(max_value=0.0),
    ("control", "period"): st.floats(max_value=9e-6),
    ("control", "max_damping"): st.floats(max_value=-1e-9),
    ("control", "active_joints"): st.one_of(
        st.just([]), st.lists(st.integers(1, 7), min_size=2).filter(lambda j: len(set(j)) < len(j)),
        st.lists(st.integers(), min_size=1).filter(lambda j: any(x < 1 or x > 7 for x in j))),
    ("control", "task_axes"): st.sampled_from([[], ["x", "w"], ["x", "x"]]),
    ("control", "nonlinear_terms"): st.sampled_from(["none", "FULL", ""]),
    ("control", "null_space"): st.sampled_from(["loose", ""]),
    ("avoidance", "objective"): st.sampled_from(["magnetic", "Exponential"]),
    ("avoidance", "distance_model"): st.sampled_from(["sphere", ""]),
    ("avoidance", "escape_velocity"): st.one_of(st.floats(max_value=-1e-9),
                                                st.sampled_from([math.nan, math.inf])),
    ("avoidance", "decay_length"): st.floats(max_value=0.0),
    ("avoidance", "distance_floor"): st.floats(max_value=0.0),
    ("avoidance", "links"): st.sampled_from([[0], [5], [2, 2]]),
    ("safety", "k0"): st.floats(max_value=0.0),
    ("safety", "activation_distance"): st.floats(-1.0, 0.01),
}


@st.composite
def out_of_range(draw) -> tuple[str, str]:
    document = draw(_shipped())
    path = draw(st.sampled_from(sorted(OUT_OF_RANGE)))
    _put(document, path, draw(OUT_OF_RANGE[path]))
    return flow_yaml(document), dotted(path)


@st.composite
def huge_numbers(draw) -> tuple[str, str]:
    """Numbers past a double's range, as floats (1.0e+400: inf) or integers (10**400),
    in a number field; 10**k past Python's 4300-digit limit does not even parse."""
    document = draw(_shipped())
    path = draw(st.sampled_from(_float_paths(document) + [("duration",)]))
    digits = draw(st.integers(309, 6000))
    text = draw(st.sampled_from([f"1.0e+{digits}", "1" + "0" * digits]))
    expected = "malformed YAML" if digits > 4300 and "e" not in text else dotted(path)
    return flow_yaml(document, {path: text}), expected


@st.composite
def deep_nesting(draw) -> tuple[str, str]:
    """A node nested in lists past the bound (the parser would recurse and slow down)."""
    document = draw(_shipped())
    path = draw(st.sampled_from(_paths(document)[1:]))
    depth = draw(st.integers(MAX_NESTING + 1, 50_000))
    return flow_yaml(document, {path: "[" * depth + "]" * depth}), "levels deep"


@st.composite
def truncated(draw) -> tuple[str, str]:
    """A shipped file cut inside a flow collection ([...] or {...}): never parses."""
    text = draw(st.sampled_from(sorted(SHIPPED_TEXT.values())))
    spans = [(m.start(1), m.end(1)) for m in re.finditer(r"^[ -]*(?:\w+: )?(\[[^\n]*\]|\{[^\n]*\})$",
                                                       text, re.MULTILINE)]
    start, end = draw(st.sampled_from(spans))
    return text[:draw(st.integers(start + 1, end - 1))], "malformed YAML"


#: (anchored path, the node an alias of it replaces): every pair is refused, the
#: anchor (a string, a list or a mapping) coming before the alias in every shipped file
#: that has it (the serving scenes have no obstacles).
ALIAS_PAIRS = [(anchor, alias) for anchor in (("description",), ("obstacles",), ("trajectory",))
               for alias in (("control", "period"), ("control", "gains"),
                             ("avoidance", "escape_velocity"), ("avoidance", "links"))]


@st.composite
def aliases(draw) -> tuple[str, str]:
    """Anchors and aliases: an alias of a node of the wrong type, an undefined alias, a
    node containing itself, and an alias bomb (each level 9 aliases of the one below)."""
    document = draw(_shipped())
    kind = draw(st.sampled_from(["wrong type", "undefined", "recursive", "bomb"]))
    if kind == "wrong type":
        present = set(_paths(document))
        anchor, alias = draw(st.sampled_from([pair for pair in ALIAS_PAIRS
                                              if pair[0] in present]))
        _put(document, alias, 0.0)
        return flow_yaml(document, {anchor: "&a ", alias: "*a"}), dotted(alias)
    if kind == "undefined":
        path = draw(st.sampled_from(_paths(document)[1:]))
        return flow_yaml(document, {path: "*nowhere"}), "malformed YAML"
    if kind == "recursive":
        path, inner = draw(st.sampled_from([(("q0_deg",), 0), (("obstacles",), 0),
                                            (("control",), "gains")]))
        _put(document, path, [0.0] if inner == 0 else {inner: 0.0})
        return flow_yaml(document, {path: "&r ", path + (inner,): "*r"}), dotted(path)
    path = draw(st.sampled_from([("description",), ("q0_deg",), ("obstacles",), ("trajectory",),
                                 ("avoidance", "links")]))
    levels = draw(st.integers(5, 12))
    bomb = "[&l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol], " + ", ".join(
        f"&l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, levels)) + "]"
    _put(document, path, 0.0)
    return flow_yaml(document, {path: bomb}), dotted(path)


@st.composite
def tags(draw) -> tuple[str, str]:
    """A YAML tag on a node: pydrake keeps a mapping's tag as a key and refuses it on a
    scalar or a list; none builds an object."""
    document = draw(_shipped())
    path = draw(st.sampled_from(_paths(document)))
    tag = draw(st.sampled_from(["!Foo", "!!python/object/apply:os.system",
                                "!!python/name:os.system"]))
    expected = ("YAML tags are not supported" if isinstance(_at(document, path), dict)
                else "malformed YAML")
    return flow_yaml(document, {path: f"{tag} "}), expected


@st.composite
def repeated_keys(draw) -> tuple[str, str]:
    """A shipped file with one of its top-level keys given again at its end."""
    name = draw(st.sampled_from(sorted(SHIPPED)))
    key = draw(st.sampled_from(sorted(SHIPPED[name])))
    return f"{SHIPPED_TEXT[name]}{key}: {flow_yaml(SHIPPED[name][key])}\n", f"{key}: key given twice"


def invalid_scenario_files() -> st.SearchStrategy[tuple[str, str]]:
    """(text, a fragment its one-line error contains): a shipped file, mutated once."""
    return st.one_of(wrong_types(), unknown_keys(), out_of_range(), huge_numbers(),
                     deep_nesting(), truncated(), aliases(), tags(), repeated_keys())
