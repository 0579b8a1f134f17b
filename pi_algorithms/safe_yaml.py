"""YAML from untrusted files, parsed within a budget: every problem is an ``InputError`` naming the
file, the 1-based line (``row``) and, where a value is refused, its key path (``key``).

The documents are plain JSON-like data: mappings, lists, strings, booleans, null, integers of at
most ``MAX_INT_DIGITS`` digits and finite floats. Refused, so that nothing a file says can build
objects, exhaust memory or break a JSON column later:

- aliases (``*name``): the carrier of "billion laughs" expansion bombs (anchors alone are harmless);
- more than ``max_nodes`` nodes, nesting deeper than ``MAX_DEPTH``, more than ``max_bytes`` bytes;
- tags and scalars JSON has no form for: dates and timestamps, ``!!binary``, ``!!set``, ``!!omap``,
  ``!!pairs``, any other explicit tag (``!!python/...``, ``!foo``), integers of more than
  ``MAX_INT_DIGITS`` digits and, unless ``finite=False``, ``.nan`` / ``.inf``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer, ComposerError
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from pi_algorithms.errors import InputError

#: default budgets: a robot.yaml or condition.yaml is a few KB with a few hundred nodes (PyYAML's
#: composer, whose hooks enforce the caps, reads ~50k nodes/s with its pure-Python parser and ~4x
#: that on libyaml's events: these bound it to < 1 s)
MAX_BYTES = 256 * 1024
MAX_NODES = 10_000
MAX_DEPTH = 64
#: integers up to 10^18 - 1 fit a 64-bit integer (a database column, numpy's int64)
MAX_INT_DIGITS = 18

_INT_SPELLING = re.compile(r"[-+]?(0b[01_]+|0x[0-9a-fA-F_]+|0o?[0-7_]+|[0-9][0-9_:]*)")


class _Refused:
    """A scalar or tagged node that has no JSON form; reported with its key path after loading."""

    def __init__(self, what: str, node: yaml.Node) -> None:
        self.what = what
        self.row = node.start_mark.line + 1


class _Budget:
    """The composer and constructor hooks of a safe loader without aliases, with node-count and
    depth caps; values JSON cannot hold are constructed as ``_Refused`` markers (so that the
    error can name their key). Mixed in before a loader whose composer is PyYAML's.
    """

    max_nodes: int
    finite: bool
    nodes: int
    depth: int

    def budget(self, max_nodes: int, finite: bool) -> None:
        """Start counting against ``max_nodes``; refuse non-finite floats when ``finite``."""
        self.max_nodes, self.finite = max_nodes, finite
        self.nodes = self.depth = 0

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            raise ComposerError(
                None, None, f"aliases (*{event.anchor}) are not allowed", event.start_mark
            )
        self.nodes += 1
        if self.nodes > self.max_nodes:
            raise ComposerError(None, None, f"more than {self.max_nodes} values", event.start_mark)
        if self.depth >= MAX_DEPTH:
            raise ComposerError(
                None, None, f"nested deeper than {MAX_DEPTH} levels", event.start_mark
            )
        self.depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1

    def construct_yaml_int(self, node):
        text = str(node.value).replace("_", "")
        digits = len(text.lstrip("+-"))
        if not _INT_SPELLING.fullmatch(text) or digits > MAX_INT_DIGITS + 2:
            return _Refused(f"an integer of {digits} digits (at most {MAX_INT_DIGITS})", node)
        value = super().construct_yaml_int(node)
        if abs(value) >= 10 ** MAX_INT_DIGITS:
            return _Refused(f"an integer beyond ±10^{MAX_INT_DIGITS}", node)
        return value

    def construct_yaml_float(self, node):
        value = super().construct_yaml_float(node)
        if self.finite and not math.isfinite(value):
            return _Refused(f"the non-finite number {node.value!r}", node)
        return value

    def construct_refused(self, node):
        kinds = {
            "timestamp": "a date or time (quote it to keep it as text)",
            "binary": "binary data (!!binary)",
            "set": "a set (!!set)",
            "omap": "an ordered map (!!omap)",
            "pairs": "pairs (!!pairs)",
        }
        kind = node.tag.rsplit(":", 1)[-1]
        return _Refused(kinds.get(kind, f"the tag {node.tag!r}"), node)


class _BudgetLoader(_Budget, yaml.SafeLoader):
    """``yaml.SafeLoader`` within the budget (pure-Python parser)."""

    def __init__(self, stream, max_nodes: int, finite: bool) -> None:
        yaml.SafeLoader.__init__(self, stream)
        self.budget(max_nodes, finite)


try:
    from yaml.cyaml import CParser as _CParser
except ImportError:  # PyYAML built without libyaml
    _CParser = None

if _CParser is not None:
    class _CBudgetLoader(_Budget, Composer, _CParser, SafeConstructor, Resolver):
        """The same loader on libyaml's events (its C scanner and parser; the composer, whose
        hooks count and refuse, and the constructors stay PyYAML's): the same documents and
        refusals, ~4x faster.
        """

        def __init__(self, stream, max_nodes: int, finite: bool) -> None:
            _CParser.__init__(self, stream)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)
            Composer.__init__(self)
            self.budget(max_nodes, finite)

#: the loader of ``load_yaml``: on libyaml's parser when PyYAML was built with it
LOADER: type = _CBudgetLoader if _CParser is not None else _BudgetLoader

for _loader in {_BudgetLoader, LOADER}:
    for _tag in ("timestamp", "binary", "set", "omap", "pairs"):
        _loader.add_constructor(f"tag:yaml.org,2002:{_tag}", _Budget.construct_refused)
    _loader.add_constructor("tag:yaml.org,2002:int", _Budget.construct_yaml_int)
    _loader.add_constructor("tag:yaml.org,2002:float", _Budget.construct_yaml_float)
    _loader.add_constructor(None, _Budget.construct_refused)


def _check_values(value: Any, file, key: str = "") -> None:
    """Raise the ``InputError`` of the first ``_Refused`` in ``value`` (depth-first), naming its
    key.
    """
    if isinstance(value, _Refused):
        raise InputError(
            f"{value.what} is not allowed: use a number, a string, a list or a mapping",
            file=file,
            row=value.row,
            key=key or None,
        )
    if isinstance(value, dict):
        for name, item in value.items():
            path = f"{key}.{name}" if key else str(name)
            if isinstance(name, _Refused):
                _check_values(name, file, f"{key}.<key>" if key else "<key>")
            _check_values(item, file, path)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _check_values(item, file, f"{key}[{i}]")


def load_yaml(text: str | bytes, file: str | Path | None, *, max_bytes: int = MAX_BYTES,
              max_nodes: int = MAX_NODES, finite: bool = True) -> Any:
    """The plain-data document in ``text`` within the budgets above (``finite=False`` lets
    ``.nan``/``.inf`` through, e.g. for PI output files that mark missing values with NaN).
    """
    if len(text) > max_bytes:
        raise InputError(
            f"YAML file of {len(text)} bytes is larger than the limit of {max_bytes}", file=file
        )
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"not UTF-8 text (byte {exc.start})", file=file) from None
    loader = None
    try:
        loader = LOADER(text, max_nodes, finite)
        doc = loader.get_single_data()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"invalid YAML: {problem}", file=file,
                         row=mark.line + 1 if mark is not None else None) from None
    except RecursionError:
        raise InputError("invalid YAML: nested too deeply", file=file) from None
    finally:
        if loader is not None:
            loader.dispose()
    _check_values(doc, file)
    return doc


def load_yaml_mapping(text: str | bytes, file: str | Path | None, empty_ok: bool = False) -> dict:
    """A document that must be a mapping of keys; an empty document is ``{}`` when ``empty_ok``."""
    doc = load_yaml(text, file)
    if doc is None and empty_ok:
        return {}
    if not isinstance(doc, dict):
        raise InputError("expected a mapping of keys", file=file)
    return doc
