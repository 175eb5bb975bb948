"""The scenario reference: every key of the schema with its type, default, bounds and
meaning, read from the code (the documentation's scenario reference renders it).

- A key's meaning is the `#:` comment above its field (Sphinx's attribute-comment
  convention, which autodoc reads too); a key with none has an empty meaning, which a test
  refuses.
- Its bounds are read from the range checks: every `check.<method>(KEY, ...)` call in the
  check functions of this folder's modules (checks.RangeCheck), each bound with the function
  it comes from. A key may be an f-string over a loop's strings or over a parameter the
  module's calls pass a string (a helper checking the section it is given).
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import re
import types
import typing
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from lwa4_drake.simulation.scenario.checks import MAX_DURATION_S
from lwa4_drake.simulation.scenario.schema import Scenario

#: The modules whose check functions hold the bounds, by module name in this folder.
CHECK_MODULES = ("schema", "task", "control", "person", "perception", "model_error", "station")
#: A list's members are documented once, under KEY[].
MEMBER = "[]"


@dataclass(frozen=True)
class Bound:
    text: str
    #: "module.py: function", where the check is written.
    where: str


@dataclass(frozen=True)
class KeyDoc:
    #: The dotted key, as `--set` and the checks' messages name it.
    key: str
    type: str
    default: str
    meaning: str
    bounds: tuple[Bound, ...] = ()


@dataclass(frozen=True)
class Section:
    """A dataclass of the schema: its dotted key ('' for the top level), what it is, its keys."""

    key: str
    title: str
    summary: str
    keys: tuple[KeyDoc, ...]


def field_comments(cls: type) -> dict[str, str]:
    """field name -> the `#:` comment lines right above it in the class body, joined."""
    lines, first = inspect.getsourcelines(cls)
    tree = ast.parse("".join(lines).expandtabs())  # class bodies start at column 0 here
    body = tree.body[0].body  # type: ignore[attr-defined]
    comments = {}
    for node in body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            above = []
            row = node.lineno - 2
            while row >= 0 and lines[row].strip().startswith("#:"):
                above.insert(0, lines[row].strip().removeprefix("#:").strip())
                row -= 1
            comments[node.target.id] = " ".join(above)
    return comments


def type_name(annotation: object) -> str:
    """A field's type as a YAML writer reads it."""
    origin = typing.get_origin(annotation)
    if origin in (types.UnionType, typing.Union):
        kinds = [type_name(a) for a in typing.get_args(annotation) if a is not type(None)]
        return " or ".join(kinds) + " or empty"
    if origin is list:
        (member,) = typing.get_args(annotation)
        return f"list of {type_name(member)}"
    if dataclasses.is_dataclass(annotation):
        return "mapping"
    return {bool: "bool", int: "int", float: "float", str: "string"}.get(annotation,  # type: ignore[call-overload]
                                                                          str(annotation))


def shown_default(value: object) -> str:
    """A default as it would be written in YAML."""
    if value is None:
        return "empty"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        if value and dataclasses.is_dataclass(value[0]):
            return f"{len(value)} entries"
        return "[" + ", ".join(shown_default(v) for v in value) + "]"
    if isinstance(value, str):
        return value if value else '""'
    return str(value)


def default_of(f: dataclasses.Field) -> object:
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return f.default


def member_type(annotation: object) -> type | None:
    """The dataclass a field holds, alone or as a list's members."""
    if dataclasses.is_dataclass(annotation):
        return annotation  # type: ignore[return-value]
    if typing.get_origin(annotation) is list:
        (member,) = typing.get_args(annotation)
        if dataclasses.is_dataclass(member):
            return member
    return None


def schema_sections(cls: type = Scenario, key: str = "") -> list[Section]:
    """The schema's sections, depth first from `cls`, with their keys (no bounds yet)."""
    comments = field_comments(cls)
    leaves, nested = [], []
    for f in dataclasses.fields(cls):
        dotted = f"{key}.{f.name}" if key else f.name
        inner = member_type(f.type)
        if inner is not None:
            suffix = MEMBER if typing.get_origin(f.type) is list else ""
            nested += schema_sections(inner, dotted + suffix)
            if not suffix:
                continue
        leaves.append(KeyDoc(dotted, type_name(f.type), shown_default(default_of(f)),
                             comments.get(f.name, "")))
    doc = inspect.getdoc(cls) or ""
    title, _, summary = doc.partition("\n\n")
    section = Section(key, " ".join(title.split()), summary.strip(), tuple(leaves))
    return [section, *nested]


def key_patterns(node: ast.expr, names: dict[str, list[str]]) -> list[str]:
    """The dotted keys a check's first argument names: a string, or an f-string whose
    placeholders are names bound to strings (others are a list's index: KEY[])."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if not isinstance(node, ast.JoinedStr):
        return []
    keys = [""]
    for part in node.values:
        if isinstance(part, ast.Constant):
            keys = [k + str(part.value) for k in keys]
        elif isinstance(part, ast.FormattedValue) and isinstance(part.value, ast.Name):
            keys = [k + v for k in keys for v in names.get(part.value.id, [""])]
    return keys


def message_text(node: ast.expr, module: types.ModuleType) -> str | None:
    """A check's message as a bound: module constants filled in, anything computed at check
    time shown as …, and the trailing "got VALUE" left out."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        text = node.value
    elif isinstance(node, ast.JoinedStr):
        text = "".join(str(part.value) if isinstance(part, ast.Constant)
                       else constant_text(part, module)  # type: ignore[arg-type]
                       for part in node.values)
    else:
        return None
    return re.split(r"[,;] got ", text)[0].replace(" (…)", "").strip()


def constant_text(part: ast.FormattedValue, module: types.ModuleType) -> str:
    names = {n.id for n in ast.walk(part.value) if isinstance(n, ast.Name)}
    if any(isinstance(n, ast.Call) for n in ast.walk(part.value)) \
            or not names <= set(vars(module)):
        return "…"
    value = eval(compile(ast.Expression(part.value), "<bound>", "eval"), vars(module))  # noqa: S307
    spec = part.format_spec.values[0].value if part.format_spec else ""  # type: ignore[attr-defined]
    return format(value, spec)


def call_bound(call: ast.Call, module: types.ModuleType) -> str | None:
    """What one check call asks of its key."""
    method = call.func.attr  # type: ignore[attr-defined]
    args = call.args
    if method == "positive":
        return "> 0"
    if method == "non_negative":
        return "≥ 0"
    if method == "finite":
        return "finite"
    if method == "time":
        return f"0 to {MAX_DURATION_S:g} s"
    if method == "choice":
        enum = getattr(module, ast.unparse(args[2]))
        return "one of " + ", ".join(m.value for m in enum) if issubclass(enum, Enum) else None
    if method == "vector":
        size = args[2]
        if isinstance(size, ast.Constant):
            return f"{size.value} finite numbers"
        return f"finite numbers, as many as `{ast.unparse(size)}`"
    if method == "distinct":
        return message_text(args[3], module)
    if method == "fail":
        return message_text(args[1], module)
    return None


CHECK_METHODS = {"positive", "non_negative", "finite", "time", "choice", "vector", "distinct",
                 "fail"}


def loop_constants(loop: ast.For) -> dict[str, list[str]]:
    """`for name in ("a", "b")`: name -> ["a", "b"]."""
    if isinstance(loop.target, ast.Name) and isinstance(loop.iter, ast.Tuple) \
            and all(isinstance(e, ast.Constant) for e in loop.iter.elts):
        return {loop.target.id: [str(e.value) for e in loop.iter.elts]}  # type: ignore[attr-defined]
    return {}


def call_site_strings(tree: ast.Module) -> dict[str, dict[str, list[str]]]:
    """function -> parameter -> the strings the module's calls pass it (a helper that checks
    the keys of the section it is given)."""
    parameters = {n.name: [a.arg for a in n.args.args] for n in tree.body
                  if isinstance(n, ast.FunctionDef)}
    found: dict[str, dict[str, list[str]]] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                and node.func.id in parameters:
            for parameter, arg in zip(parameters[node.func.id], node.args):
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                    found.setdefault(node.func.id, {}).setdefault(parameter, []).append(arg.value)
    return found


def module_bounds(name: str) -> list[tuple[str, Bound]]:
    """(key, bound) for every check call in one module's functions."""
    module = importlib.import_module(f"lwa4_drake.simulation.scenario.{name}")
    tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))  # type: ignore[arg-type]
    found = []

    def visit(node: ast.AST, function: str, names: dict[str, list[str]]) -> None:
        """names: the loop variables and parameters bound to strings where `node` is."""
        if isinstance(node, ast.For):
            names = {**names, **loop_constants(node)}
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and isinstance(node.func.value, ast.Name) and node.func.value.id == "check" \
                and node.func.attr in CHECK_METHODS:
            text = call_bound(node, module)
            if text:
                for key in key_patterns(node.args[0], names):
                    found.append((key.replace("[]", MEMBER), Bound(text, f"{name}.py: {function}")))
        for child in ast.iter_child_nodes(node):
            visit(child, function, names)

    callers = call_site_strings(tree)
    for top in tree.body:
        if isinstance(top, ast.FunctionDef):
            visit(top, top.name, callers.get(top.name, {}))
    return found


def normal_key(key: str) -> str:
    """obstacles[0].radius -> obstacles[].radius."""
    head, bracket, rest = key.partition("[")
    return head + MEMBER + rest.partition("]")[2] if bracket else key


def scenario_reference() -> list[Section]:
    """The schema's sections and keys, each key with the bounds its checks name."""
    bounds: dict[str, list[Bound]] = {}
    for name in CHECK_MODULES:
        for key, bound in module_bounds(name):
            listed = bounds.setdefault(normal_key(key), [])
            if bound not in listed:
                listed.append(bound)
    return [dataclasses.replace(section, keys=tuple(
                dataclasses.replace(k, bounds=tuple(bounds.get(k.key, ()))) for k in section.keys))
            for section in schema_sections()]


def checked_keys() -> set[str]:
    """Every key a range check names (a test holds them to the schema's)."""
    return {normal_key(key) for name in CHECK_MODULES for key, _ in module_bounds(name)}
