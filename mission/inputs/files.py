"""Reading input files within :mod:`mission.model.limits`: only regular files of bounded size, as UTF-8 text,
and YAML that refuses alias bombs. Every error is a :class:`~mission.errors.ScenarioError` naming the file."""

from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path

import yaml

from mission.errors import ScenarioError
from mission.model.limits import MAX_INPUT_BYTES, MAX_YAML_NODES

#: digits of the longest whole number a file may give (a float's range ends at 309; Python refuses to read
#: more than 4300)
MAX_DIGITS = 309


class NotANumber(str):
    """What a JSON number no float holds reads as (``NaN``, ``Infinity``, ``1e400``, a whole number of more than
    :data:`MAX_DIGITS` digits): how it is described, so a check refuses it naming the field."""


class DuplicateKey(ValueError):
    """A JSON object that gives one key twice (JSON allows it, ``json.loads`` keeps the last: a typo would pass)."""


def json_document(text: str):
    """``json.loads`` of ``text`` with its numbers checked: those no float holds are :class:`NotANumber`; an object
    giving a key twice raises :class:`DuplicateKey` (``json.JSONDecodeError`` and ``RecursionError`` as
    ``json.loads`` raises them)."""
    return json.loads(text, parse_constant=lambda name: NotANumber(f"a non-finite number ({name})"),
                      parse_float=_finite_float, parse_int=_bounded_int, object_pairs_hook=_unique_pairs)


def _unique_pairs(pairs: list) -> dict:
    out = dict(pairs)
    if len(out) < len(pairs):
        seen = set()
        key = next(k for k, _ in pairs if k in seen or seen.add(k))
        raise DuplicateKey(f"the key {key[:40]!r} is given twice in one object")
    return out


def _finite_float(text: str) -> float | NotANumber:
    value = float(text)
    if math.isfinite(value):
        return value
    return NotANumber(f"a number out of range ({text if len(text) <= 24 else text[:21] + '...'})")


def _bounded_int(text: str) -> int | NotANumber:
    digits = len(text.lstrip("-"))
    return int(text) if digits <= MAX_DIGITS else NotANumber(f"a whole number of {digits} digits")


def read_text(path: str | Path) -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_INPUT_BYTES`.

    Devices, FIFOs and folders are refused before they are opened (a FIFO is never opened, so nothing
    blocks); errors are :class:`ScenarioError` naming the file.
    """
    data = read_bytes(path)
    where = str(path)
    if b"\x00" in data:
        raise ScenarioError(where, "", "not a UTF-8 text file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(where, "", "not a UTF-8 text file") from None


def read_bytes(path: str | Path) -> bytes:
    """The bytes of a regular file of at most :data:`MAX_INPUT_BYTES` (checked as :func:`read_text` does)."""
    path = Path(path)
    where = str(path)
    try:
        info = os.stat(path)
    except OSError as exc:
        raise ScenarioError(where, "", exc.strerror or str(exc)) from None
    _check_kind(where, info)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ScenarioError(where, "", exc.strerror or str(exc)) from None
    with os.fdopen(fd, "rb") as file:
        _check_kind(where, os.fstat(file.fileno()))  # the file may have been swapped since the stat
        data = file.read(MAX_INPUT_BYTES + 1)
    if len(data) > MAX_INPUT_BYTES:
        raise ScenarioError(where, "", f"larger than the {MAX_INPUT_BYTES // 1_000_000} MB input limit")
    return data


def _check_kind(where: str, info: os.stat_result) -> None:
    if stat.S_ISDIR(info.st_mode):
        raise ScenarioError(where, "", "is a folder, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError(where, "", "not a regular file (a device, FIFO or socket is not read)")
    if info.st_size > MAX_INPUT_BYTES:
        raise ScenarioError(where, "", f"larger than the {MAX_INPUT_BYTES // 1_000_000} MB input limit")


class _BoundedLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's safe loader (libyaml's when installed: ten times faster) refusing documents that expand past
    :data:`MAX_YAML_NODES` or refer to themselves, and whole numbers of more than :data:`MAX_DIGITS` digits."""

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None:
            _expanded_size(node, {}, set())
        return node


def _bounded_yaml_int(loader, node):
    digits = sum(c.isdigit() for c in node.value)
    if digits > MAX_DIGITS:
        raise yaml.constructor.ConstructorError(None, None, f"a whole number of {digits} digits (at most "
                                                f"{MAX_DIGITS})", node.start_mark)
    return loader.construct_yaml_int(node)


def _unique_keys_mapping(loader, node):
    """A mapping whose keys are each given once (YAML says they must be; PyYAML keeps the last of two silently, so a
    key typed twice would pass): merged keys (``<<``) may be given again, as YAML's merge says."""
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge" or not isinstance(key_node, yaml.ScalarNode):
            continue
        if key_node.value in seen:
            raise yaml.constructor.ConstructorError(None, None, f"the key {key_node.value[:40]!r} is given twice",
                                                    key_node.start_mark)
        seen.add(key_node.value)
    return loader.construct_yaml_map(node)


_BoundedLoader.add_constructor("tag:yaml.org,2002:int", _bounded_yaml_int)
_BoundedLoader.add_constructor("tag:yaml.org,2002:map", _unique_keys_mapping)


def _expanded_size(node, sizes: dict, open_nodes: set) -> int:
    key = id(node)
    if key in sizes:
        return sizes[key]
    if key in open_nodes:
        raise yaml.YAMLError("a recursive alias (a node containing itself)")
    open_nodes.add(key)
    size = 1
    if isinstance(node, yaml.SequenceNode):
        size += sum(_expanded_size(child, sizes, open_nodes) for child in node.value)
    elif isinstance(node, yaml.MappingNode):
        size += sum(_expanded_size(k, sizes, open_nodes) + _expanded_size(v, sizes, open_nodes)
                    for k, v in node.value)
    open_nodes.discard(key)
    if size > MAX_YAML_NODES:
        raise yaml.YAMLError(f"expands to more than {MAX_YAML_NODES} nodes (aliases counted each time they "
                             f"are used)")
    sizes[key] = size
    return size


def load_yaml(text: str, where: str):
    """The document of a YAML text, refusing alias bombs; errors are :class:`ScenarioError` naming ``where``."""
    try:
        return yaml.load(text, Loader=_BoundedLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f"line {mark.line + 1}" if mark is not None else "yaml"
        problem = getattr(exc, "problem", None) or str(exc) or "malformed YAML"
        raise ScenarioError(where, line, f"malformed YAML: {problem}") from None
    except RecursionError:
        raise ScenarioError(where, "yaml", "malformed YAML: nested too deeply") from None
