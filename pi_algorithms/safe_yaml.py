"""YAML from untrusted files: ``yaml.safe_load`` only, every problem an ``InputError`` naming the
file and, for a syntax error, its 1-based line (``row``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from pi_algorithms.errors import InputError


def load_yaml(text: str | bytes, file: str | Path | None) -> Any:
    """The document in ``text`` (plain data only: no tags that build objects)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"invalid YAML: {problem}", file=file,
                         row=mark.line + 1 if mark is not None else None) from None
    except RecursionError:
        raise InputError("invalid YAML: nested too deeply", file=file) from None


def load_yaml_mapping(text: str | bytes, file: str | Path | None, empty_ok: bool = False) -> dict:
    """A document that must be a mapping of keys; an empty document is ``{}`` when ``empty_ok``."""
    doc = load_yaml(text, file)
    if doc is None and empty_ok:
        return {}
    if not isinstance(doc, dict):
        raise InputError("expected a mapping of keys", file=file)
    return doc
