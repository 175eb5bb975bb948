"""Loading a scenario: YAML → checked dataclasses.

Loading goes through `pydrake.common.yaml.yaml_load_typed`; before it, the
untyped document is checked key by key so that an unknown key or a wrong type
is reported with its dotted path, and after it the values are range-checked
(schema.check_scenario). The presets the document names (presets.py) are loaded first,
as the defaults the document is loaded onto. Every problem raises `ScenarioError` with a one-line
message naming the file, the key and what is wrong.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import sys
import types
import typing
from importlib.resources import files
from pathlib import Path

from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load, yaml_load_typed

from lwa4_drake.common.errors import ScenarioError, one_line, shown
from lwa4_drake.common.yaml_input import load_yaml_file
from lwa4_drake.simulation.scenario.presets import check_presets, preset_document
from lwa4_drake.simulation.scenario.schema import Scenario, check_scenario

YAML_TAG_KEY = "_tag"
#: A number YAML 1.2 reads but PyYAML (YAML 1.1) leaves as text: 1e3, 1.0e3, 1e-3.
_YAML12_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def shipped_scenarios() -> dict[str, Path]:
    """The experiments shipped with the package, by name."""
    folder = files("lwa4_drake.scenarios")
    return {
        Path(str(entry)).stem: Path(str(entry))
        for entry in folder.iterdir()
        if str(entry).endswith(".yaml")
    }


def resolve(name_or_path: str) -> Path:
    """A shipped scenario's name, or a path to a YAML file."""
    shipped = shipped_scenarios()
    if name_or_path in shipped:
        return shipped[name_or_path]
    path = Path(name_or_path)
    if not path.is_file():
        names = ", ".join(sorted(shipped))
        raise ScenarioError(f"{name_or_path}: no such file or shipped scenario (shipped: {names})")
    return path


def load_scenario(name_or_path: str, overrides: list[str] = (),
                  presets: list[str] = ()) -> Scenario:
    """Load, apply `key=value` overrides (dotted keys, YAML values), check, return;
    `presets` are named after the file's own (`--preset`)."""
    path = resolve(name_or_path)
    return scenario_from_document(load_yaml_file(path) or {}, str(path), overrides, presets)


def scenario_from_document(document, source: str, overrides: list[str] = (),
                           presets: list[str] = ()) -> Scenario:
    """The checked Scenario of an untyped YAML document with `key=value` overrides applied
    (to a copy: the caller's document is left as it was), loaded onto its presets' settings
    and then `presets`'."""
    if not isinstance(document, dict):
        raise ScenarioError(f"{source}: the document must be a mapping of scenario keys")
    document = copy.deepcopy(document)
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ScenarioError(f"--set {item!r}: expected key=value")
        try:
            value = yaml_load(data=f"value: {text}", private=True)["value"]
        except Exception as error:  # noqa: BLE001
            raise ScenarioError(f"--set {key}: malformed value: {one_line(error)}") from None
        _assign(document, key.split("."), value, f"--set {key}")
    _check_keys(document, Scenario, source, "")
    check_presets(document.get("presets", []), f"{source}: presets")
    check_presets(presets, "--preset")
    if presets:
        document["presets"] = [*document.get("presets", []), *presets]
    try:
        defaults = yaml_load_typed(schema=Scenario,
                                   data=yaml_dump(preset_document(document.get("presets", []))))
        scenario = yaml_load_typed(schema=Scenario, data=yaml_dump(document), defaults=defaults)
    except Exception as error:  # noqa: BLE001
        raise ScenarioError(f"{source}: {one_line(error)}") from None
    check_scenario(scenario, source)
    return scenario


def scenario_yaml(scenario: Scenario) -> str:
    """The resolved scenario as YAML (every key, defaults included). Its presets' settings
    are spelt out, so it names none (a comment says which it had): named again, they would
    fill an optional key the scenario left empty."""
    text = yaml_dump_typed(dataclasses.replace(scenario, presets=[]))
    return f"# presets applied: {', '.join(scenario.presets)}\n{text}" if scenario.presets else text


def _assign(document: dict, keys: list[str], value, where: str) -> None:
    node = document
    for key in keys[:-1]:
        child = node.setdefault(key, {})
        if not isinstance(child, dict):
            raise ScenarioError(f"{where}: {key} is not a mapping")
        node = child
    node[keys[-1]] = value


def _check_keys(node, schema, source: str, prefix: str) -> None:
    """Unknown keys and wrong shapes, named by dotted path."""
    hints = typing.get_type_hints(schema)
    where = prefix.rstrip(".") or "document"
    if not isinstance(node, dict):
        raise ScenarioError(f"{source}: {where}: expected a mapping")
    if YAML_TAG_KEY in node:  # pydrake's yaml_load keeps a mapping's tag under this key
        raise ScenarioError(f"{source}: {where}: YAML tags are not supported, got "
                            f"{shown(node[YAML_TAG_KEY])}")
    for key, value in node.items():
        path = f"{prefix}{key}"
        if key not in hints:
            known = ", ".join(hints)
            raise ScenarioError(f"{source}: {path}: unknown key (known: {known})")
        _check_value(value, hints[key], source, path)


def _check_value(value, hint, source: str, path: str) -> None:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if dataclasses.is_dataclass(hint):
        _check_keys(value, hint, source, f"{path}.")
    elif origin is list:
        if not isinstance(value, list):
            raise ScenarioError(f"{source}: {path}: expected a list, got {shown(value)}")
        for i, item in enumerate(value):
            _check_value(item, args[0], source, f"{path}[{i}]")
    elif origin in (typing.Union, types.UnionType):
        if value is not None:
            _check_value(value, next(a for a in args if a is not type(None)), source, path)
    elif hint is float:
        if isinstance(value, str) and _YAML12_FLOAT.fullmatch(value):
            raise ScenarioError(f"{source}: {path}: expected a number, got {shown(value)} "
                                "(YAML reads an exponent without '.' and sign as text: "
                                "write 1.0e+3, 1.0e-3)")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{source}: {path}: expected a number, got {shown(value)}")
        if isinstance(value, int) and abs(value) > sys.float_info.max:
            raise ScenarioError(f"{source}: {path}: must be finite, got an integer too large "
                                "for a number")
    elif hint is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{source}: {path}: expected true or false, got {shown(value)}")
    elif hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{source}: {path}: expected an integer, got {shown(value)}")
    elif hint is str and not isinstance(value, str):
        raise ScenarioError(f"{source}: {path}: expected a string, got {shown(value)}")
