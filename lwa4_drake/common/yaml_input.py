"""Reading a YAML file that may come from anyone: bounded in size and nesting, no key
given twice.

PyYAML keeps the last of two equal keys without a word, so a reader of the file and
the program would see different values; here that is an error. Loading itself is
pydrake's `yaml_load` (PyYAML's SafeLoader: a tag builds no object, it is kept as a
"_tag" key), and the parse is PyYAML's compose step, which shares aliased nodes,
so an alias bomb costs no more than its text. The parser recurses and slows down
with nesting, so brackets nested past a bound are refused before it runs.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load

from lwa4_drake.common.errors import ScenarioError, one_line

#: A scenario file is a few kB; anything past this is not one.
MAX_FILE_BYTES = 1_000_000
MAX_NESTING = 64


def load_yaml_file(path: Path):
    """The untyped document in `path` (None if empty); ScenarioError, one line, if it is
    too large or too deeply nested, not UTF-8, malformed, or repeats a key in a mapping."""
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: {size} bytes: larger than a scenario file can be "
                            f"({MAX_FILE_BYTES})")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ScenarioError(f"{path}: not UTF-8 text: {one_line(error)}") from None
    if _nesting(text) > MAX_NESTING:
        raise ScenarioError(f"{path}: brackets nested more than {MAX_NESTING} levels deep")
    try:
        repeated = _repeated_key(yaml.compose(text, Loader=yaml.SafeLoader))
        document = yaml_load(data=text, private=True) if text else None
    except Exception as error:  # noqa: BLE001 - any parser error becomes one line
        raise ScenarioError(f"{path}: malformed YAML: {one_line(error)}") from None
    if repeated:
        raise ScenarioError(f"{path}: {repeated}: key given twice")
    return document


def _nesting(text: str) -> int:
    """How deep [ and { nest in `text`, counted without regard to quotes or comments."""
    depth = deepest = 0
    for bracket in re.findall(r"[\[\]{}]", text):
        depth = depth + 1 if bracket in "[{" else max(depth - 1, 0)
        deepest = max(deepest, depth)
    return deepest


def _repeated_key(root: yaml.Node | None) -> str | None:
    """The dotted path of the first key a mapping gives twice; None if none does."""
    stack, seen = [(root, "")], set()
    while stack:
        node, path = stack.pop()
        if node is None or id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            children = [(key.value if isinstance(key, yaml.ScalarNode) else None, value)
                        for key, value in node.value]
            counts = Counter(key for key, _ in children if key is not None)
            twice = [key for key, count in counts.items() if count > 1]
            if twice:
                return f"{path}.{twice[0]}" if path else twice[0]
            stack += [(value, f"{path}.{key}" if path else str(key)) for key, value in children]
        elif isinstance(node, yaml.SequenceNode):
            stack += [(item, f"{path}[{i}]") for i, item in enumerate(node.value)]
    return None
