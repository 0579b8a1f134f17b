"""Typed, validated access to the keys of a YAML mapping (robot.yaml and its sections)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pi_algorithms.errors import InputError


class KeyReader:
    """Typed access to the keys of a YAML mapping ``doc`` read from ``path``: every problem is an
    ``InputError`` naming the file and the key path (``prefix`` + key, e.g.
    ``compliance.joints[2]``).
    """

    def __init__(self, path: Path | None, doc: dict, prefix: str = ""):
        self.path, self.doc, self.prefix = path, doc, prefix

    def fail(self, key: str, message: str) -> InputError:
        """The error to raise for ``key`` (not raised here)."""
        return InputError(message, file=self.path, key=self.prefix + key)

    def string(self, key: str) -> str:
        """A non-empty string."""
        value = self.doc[key]
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"must be a non-empty string, got {value!r}")
        return value

    def number(self, key: str) -> float:
        """A finite number (not a bool), as float."""
        value = self.doc[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise self.fail(key, f"must be a finite number, got {value!r}")
        return float(value)

    def positive(self, key: str) -> float:
        """A finite number > 0."""
        value = self.number(key)
        if value <= 0:
            raise self.fail(key, f"must be positive, got {value!r}")
        return value

    def names(self, key: str) -> tuple[str, ...]:
        """A non-empty list of distinct non-empty strings (joint or frame names)."""
        value = self.doc[key]
        if not isinstance(value, list) or not value:
            raise self.fail(key, f"must be a non-empty list of names, got {value!r}")
        for i, name in enumerate(value):
            if not isinstance(name, str) or not name or name in value[:i]:
                raise self.fail(f"{key}[{i}]", f"must be a name listed once, got {name!r}")
        return tuple(value)

    def points(self, key: str, shape: tuple[int, ...]) -> np.ndarray:
        """A list (shape (n,)) or list of lists (shape (-1, 3), at least 3 rows) of numbers."""
        value = self.doc[key]
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise self.fail(key, f"must be numbers, got {value!r}") from None
        if len(shape) == 1 and array.shape != shape:
            raise self.fail(key, f"must be a list of {shape[0]} numbers, got {value!r}")
        if len(shape) == 2 and (array.ndim != 2 or array.shape[1] != shape[1] or len(array) < 3):
            raise self.fail(key, f"must be a list of at least 3 points [x, y, z], got {value!r}")
        if not np.isfinite(array).all():
            raise self.fail(key, "must be finite numbers")
        return array
