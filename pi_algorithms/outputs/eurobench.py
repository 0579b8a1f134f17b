"""EUROBENCH PI values: build, write, read and validate the one-YAML-file-per-PI format.

A PI value is a plain dict, exactly as in the YAML file (REFERENCE.md §2), plus an optional
``unit`` string:

- ``{type: scalar, value: 4.2}``
- ``{type: vector, value: [...], label: [...]}``                      (label optional, same length)
- ``{type: matrix, value: [[...], ...], row_label: [...], col_label: [...]}``  (labels optional)
- ``{type: vector_of_vector, values: [{label: [...], value: [...]}, ...]}``   (note ``values``)
- ``{type: vector_of_matrix, value: [{row_label, col_label, value}, ...]}``
- ``{type: string, value: '...'}``

Numbers are plain Python ints or floats (the builders convert numpy values); NaN (an undefined
value) is allowed and written as ``.nan``, infinities are rejected. ``validate_pi`` is meant for
untrusted files (the service validates PI outputs of third-party programs with it): unknown keys,
wrong types, label/value length mismatches, non-numeric values and oversized documents all raise
:class:`InputError` naming the file and key.
"""

from __future__ import annotations

import math
import os
import re
import threading
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import yaml

from pi_algorithms.errors import InputError
from pi_algorithms.safe_yaml import load_yaml

#: the PI types and the keys each allows (``type`` and ``unit`` are allowed for all)
PI_KEYS: dict[str, frozenset[str]] = {
    "scalar": frozenset({"value"}),
    "vector": frozenset({"value", "label"}),
    "matrix": frozenset({"value", "row_label", "col_label"}),
    "vector_of_vector": frozenset({"values"}),
    "vector_of_matrix": frozenset({"value"}),
    "string": frozenset({"value"}),
}
#: the key holding the data of each type (always required)
_DATA_KEY = {t: ("values" if t == "vector_of_vector" else "value") for t in PI_KEYS}
_COMMON_KEYS = frozenset({"type", "unit"})

PI_NAME_PATTERN = re.compile(r"[a-z0-9_]+")
MAX_NAME_LENGTH = 128
#: size bounds for untrusted input
MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_NUMBERS = 2_000_000
MAX_STRING_LENGTH = 10_000


# --------------------------------------------------------------------------------------------
# builders


def scalar(value: float, unit: str | None = None) -> dict:
    """A ``scalar`` PI value."""
    return _finish({"type": "scalar", "value": float(value)}, unit)


def vector(value: Sequence[float] | np.ndarray, label: Sequence | None = None,
           unit: str | None = None) -> dict:
    """A ``vector`` PI value; ``label`` (optional) names each element."""
    doc = {"type": "vector", "value": _numbers_1d(value)}
    if label is not None:
        doc["label"] = _labels(label)
    return _finish(doc, unit)


def matrix(value: Sequence[Sequence[float]] | np.ndarray, row_label: Sequence | None = None,
           col_label: Sequence | None = None, unit: str | None = None) -> dict:
    """A ``matrix`` PI value (list of rows); optional row and column labels."""
    doc = {"type": "matrix", "value": _numbers_2d(value)}
    if row_label is not None:
        doc["row_label"] = _labels(row_label)
    if col_label is not None:
        doc["col_label"] = _labels(col_label)
    return _finish(doc, unit)


def vector_of_vector(values: Iterable[tuple[Sequence | None, Sequence[float]]],
                     unit: str | None = None) -> dict:
    """A ``vector_of_vector`` PI value from ``(label, value)`` pairs (label may be None)."""
    entries = []
    for label, value in values:
        entry = {} if label is None else {"label": _labels(label)}
        entry["value"] = _numbers_1d(value)
        entries.append(entry)
    return _finish({"type": "vector_of_vector", "values": entries}, unit)


def vector_of_matrix(values: Iterable[tuple[Sequence | None, Sequence | None, Sequence]],
                     unit: str | None = None) -> dict:
    """A ``vector_of_matrix`` PI value from ``(row_label, col_label, matrix)`` triples."""
    entries = []
    for row_label, col_label, value in values:
        entry = {}
        if row_label is not None:
            entry["row_label"] = _labels(row_label)
        if col_label is not None:
            entry["col_label"] = _labels(col_label)
        entry["value"] = _numbers_2d(value)
        entries.append(entry)
    return _finish({"type": "vector_of_matrix", "value": entries}, unit)


def string(value: str) -> dict:
    """A ``string`` PI value."""
    return _finish({"type": "string", "value": str(value)}, None)


def _finish(doc: dict, unit: str | None) -> dict:
    if unit is not None:
        doc["unit"] = str(unit)
    validate_pi(doc)
    return doc


def _numbers_1d(value) -> list[float]:
    array = np.asarray(value, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"expected a 1-D sequence of numbers, got shape {array.shape}")
    return [float(x) for x in array]


def _numbers_2d(value) -> list[list[float]]:
    array = np.asarray(value, dtype=float)
    if array.ndim != 2:
        raise ValueError(f"expected a 2-D sequence of numbers, got shape {array.shape}")
    return [[float(x) for x in row] for row in array]


def _labels(label) -> list[str]:
    return [str(x) for x in label]


# --------------------------------------------------------------------------------------------
# files


def write_pi(out_dir: str | Path, name: str, doc: dict) -> Path:
    """Validate ``doc`` and write it to ``out_dir/<name>.yaml`` (atomically); return the path.

    ``name`` must match ``[a-z0-9_]+`` (it becomes a file name and a database key).
    """
    if (
        not isinstance(name, str)
        or len(name) > MAX_NAME_LENGTH
        or not PI_NAME_PATTERN.fullmatch(name)
    ):
        raise InputError(f"invalid PI name {name!r}: use 1-{MAX_NAME_LENGTH} characters [a-z0-9_]",
                         key="name")
    validate_pi(doc, source=name)
    data = pi_yaml_text(doc).encode("utf-8")
    out_dir = Path(out_dir)
    path = out_dir / f"{name}.yaml"
    # a name of this process and thread: no other writer opens it (O_EXCL checks); os.open and one
    # write cost half the syscalls of mkstemp + a text file object (a protocol writes ~170 per run)
    tmp = out_dir / f".{name}.{os.getpid()}.{threading.get_ident()}.tmp"
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL
    try:
        fd = os.open(tmp, flags, 0o644)
    except FileNotFoundError:  # the folder is made on the first write only
        out_dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(tmp, flags, 0o644)
    try:
        try:
            # a plain file's mode whatever the umask: a service running as another user than the
            # PI program (the docker runner's container uid) reads it
            os.fchmod(fd, 0o644)
            if os.write(fd, data) != len(data):
                raise OSError(f"short write to {tmp}")
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def read_pi(path: str | Path) -> dict:
    """Read and validate one PI YAML file (``yaml.safe_load``, at most ``MAX_FILE_BYTES``)."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"cannot read PI file: {exc.strerror}", file=path) from None
    if size > MAX_FILE_BYTES:
        raise InputError(
            f"PI file is {size} bytes, more than the limit {MAX_FILE_BYTES}", file=path
        )
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError("PI file is not UTF-8 text", file=path) from None
    doc = load_yaml(text, path, max_bytes=MAX_FILE_BYTES, max_nodes=2 * MAX_NUMBERS, finite=False)
    validate_pi(doc, source=path)
    return doc


def pi_yaml_text(doc: dict) -> str:
    """The YAML text of a validated PI value: block mapping, flow lists of numbers and labels
    (``value: [1.0, .nan]``), rows and entries as block sequences. Written directly (~10x faster
    than ``yaml.dump``: a protocol writes ~170 files a run); a document with a string that is
    neither a plain word nor single-line printable text goes through ``yaml.dump`` (``pi_dumper``).
    ``yaml.safe_load`` of the text gives ``doc`` back.
    """
    try:
        return "".join(_block(doc, 0))
    except _NeedsDumper:
        return yaml.dump(doc, Dumper=_PiDumper, sort_keys=False, allow_unicode=True,
                         width=1_000_000)


class _NeedsDumper(Exception):
    """A string ``pi_yaml_text`` leaves to PyYAML's emitter."""


#: strings written plain: a word that YAML 1.1 does not read as a bool, null or number
_PLAIN_WORD = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_YAML_WORDS = frozenset("yes no on off true false null".split())
#: single-line text YAML reads back as is between single quotes (no line break or control)
_QUOTABLE = re.compile("[\x20-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]*")


def _block(mapping: dict, column: int, first: str | None = None):
    """Lines of a block mapping whose keys start at ``column``; ``first``: the first key's prefix
    (``"- "`` at ``column - 2``, an entry of a sequence).
    """
    pad = " " * column
    for k, (key, value) in enumerate(mapping.items()):
        head = f"{first if k == 0 and first is not None else pad}{key}:"
        if isinstance(value, list) and value and isinstance(value[0], (list, dict)):
            yield head + "\n"
            for item in value:
                if isinstance(item, dict):
                    yield from _block(item, column + 2, pad + "- ")
                else:
                    yield f"{pad}- {_flow(item)}\n"
        else:
            yield f"{head} {_flow(value) if isinstance(value, list) else _scalar(value)}\n"


def _flow(items: list) -> str:
    return "[" + ", ".join(_scalar(item) for item in items) + "]"


def _scalar(value) -> str:
    if type(value) is float:
        if math.isnan(value):
            return ".nan"
        text = repr(value)
        return text.replace("e", ".0e", 1) if "e" in text and "." not in text else text
    if type(value) is int:
        return str(value)
    if _PLAIN_WORD.fullmatch(value) and value.lower() not in _YAML_WORDS:
        return value
    if _QUOTABLE.fullmatch(value):
        return "'" + value.replace("'", "''") + "'"
    raise _NeedsDumper


def _represent_list(dumper: yaml.SafeDumper, data: list):
    leaf = all(not isinstance(item, (list, dict)) for item in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=leaf)


def pi_dumper(base: type | None = None) -> type:
    """A safe dumper (libyaml's C emitter when PyYAML has it, ~5x faster; else the Python one)
    with block style for mappings and flow style for lists of numbers/labels:
    ``value: [1.0, .nan]``. Both emitters write the same text.
    """
    base = base or getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    dumper = type(f"Pi{base.__name__}", (base,), {})
    dumper.add_representer(list, _represent_list)
    return dumper


_PiDumper = pi_dumper()


# --------------------------------------------------------------------------------------------
# validation


def validate_pi(doc, source: str | Path | None = None) -> None:
    """Check that ``doc`` is a well-formed EUROBENCH PI value; raise InputError otherwise.

    ``source`` (a path or a name) is reported as the file of the error.
    """
    _Validator(source).document(doc)


class _Validator:
    def __init__(self, source) -> None:
        self.source = source
        self.numbers = 0

    def fail(self, message: str, key: str | None) -> None:
        raise InputError(message, file=self.source, key=key)

    def document(self, doc) -> None:
        if not isinstance(doc, dict):
            self.fail(f"a PI value must be a mapping with a 'type' key, got {_kind(doc)}", None)
        pi_type = doc.get("type")
        if not isinstance(pi_type, str) or pi_type not in PI_KEYS:
            self.fail(f"'type' must be one of {', '.join(PI_KEYS)}, got {pi_type!r}", "type")
        allowed = PI_KEYS[pi_type] | _COMMON_KEYS
        for key in doc:
            if key not in allowed:
                self.fail(
                    f"key not allowed for type {pi_type} (allowed: {', '.join(sorted(allowed))})",
                    str(key),
                )
        data_key = _DATA_KEY[pi_type]
        if data_key not in doc:
            self.fail(f"missing key for type {pi_type}", data_key)
        if "unit" in doc:
            self.text(doc["unit"], "unit")
        getattr(self, pi_type)(doc)

    # one method per type ------------------------------------------------------------------
    def scalar(self, doc) -> None:
        self.number(doc["value"], "value")

    def string(self, doc) -> None:
        self.text(doc["value"], "value")

    def vector(self, doc, key: str = "") -> None:
        n = self.vector_values(doc["value"], f"{key}value")
        self.labels(doc, "label", n, key)

    def matrix(self, doc, key: str = "") -> None:
        rows, cols = self.matrix_values(doc["value"], f"{key}value")
        self.labels(doc, "row_label", rows, key)
        self.labels(doc, "col_label", cols, key)

    def vector_of_vector(self, doc) -> None:
        for i, entry in enumerate(self.entries(doc["values"], "values")):
            self.entry_keys(entry, {"label", "value"}, f"values[{i}]")
            self.vector(entry, f"values[{i}].")

    def vector_of_matrix(self, doc) -> None:
        for i, entry in enumerate(self.entries(doc["value"], "value")):
            self.entry_keys(entry, {"row_label", "col_label", "value"}, f"value[{i}]")
            self.matrix(entry, f"value[{i}].")

    # building blocks ----------------------------------------------------------------------
    def entries(self, value, key: str) -> list:
        if not isinstance(value, list):
            self.fail(f"expected a list of mappings, got {_kind(value)}", key)
        return value

    def entry_keys(self, entry, allowed: set[str], key: str) -> None:
        if not isinstance(entry, dict):
            self.fail(f"expected a mapping, got {_kind(entry)}", key)
        for name in entry:
            if name not in allowed:
                self.fail(
                    f"key not allowed (allowed: {', '.join(sorted(allowed))})", f"{key}.{name}"
                )
        if "value" not in entry:
            self.fail("missing key", f"{key}.value")

    def number(self, value, key: str) -> None:
        self.numbers += 1
        if self.numbers > MAX_NUMBERS:
            self.fail(f"more than {MAX_NUMBERS} numbers in one PI value", key)
        if type(value) not in (int, float):  # plain Python numbers only (not bool, not numpy)
            self.fail(f"expected a number, got {_kind(value)}", key)
        if math.isinf(value):
            self.fail("infinite values are not allowed (use .nan for an undefined value)", key)

    def text(self, value, key: str) -> None:
        if type(value) is not str:
            self.fail(f"expected a string, got {_kind(value)}", key)
        if len(value) > MAX_STRING_LENGTH:
            self.fail(f"string longer than {MAX_STRING_LENGTH} characters", key)

    def vector_values(self, value, key: str) -> int:
        if not isinstance(value, list):
            self.fail(f"expected a list of numbers, got {_kind(value)}", key)
        for i, item in enumerate(value):
            self.number(item, f"{key}[{i}]")
        return len(value)

    def matrix_values(self, value, key: str) -> tuple[int, int]:
        if not isinstance(value, list):
            self.fail(f"expected a list of rows, got {_kind(value)}", key)
        cols = None
        for i, row in enumerate(value):
            n = self.vector_values(row, f"{key}[{i}]")
            if cols is not None and n != cols:
                self.fail(f"row has {n} values, row 0 has {cols}", f"{key}[{i}]")
            cols = n
        return len(value), (cols or 0)

    def labels(self, doc: dict, name: str, expected: int, key: str) -> None:
        if name not in doc:
            return
        label = doc[name]
        where = f"{key}{name}"
        if not isinstance(label, list):
            self.fail(f"expected a list of labels, got {_kind(label)}", where)
        if len(label) != expected:
            self.fail(f"{len(label)} labels for {expected} values", where)
        for i, item in enumerate(label):
            if type(item) is str:
                self.text(item, f"{where}[{i}]")
            elif type(item) not in (int, float):
                self.fail(
                    f"a label must be a string or a number, got {_kind(item)}", f"{where}[{i}]"
                )


def _kind(value) -> str:
    return "null" if value is None else type(value).__name__
