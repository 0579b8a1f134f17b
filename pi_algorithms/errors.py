"""Errors raised on bad input, always naming where the problem is."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass
class InputError(ValueError):
    """A problem in user input: names the file and, where known, the row, column or key.

    ``row`` is the 1-based line number in the file (the header is line 1), so a user can jump
    to it in an editor. ``column`` is a CSV column name; ``key`` a YAML key path such as
    ``sole_shape_l[2]``.
    """

    message: str
    file: str | Path | None = None
    row: int | None = None
    column: str | None = None
    key: str | None = None

    def __post_init__(self) -> None:
        super().__init__(str(self))

    def location(self) -> str:
        """Where the error is, e.g. ``pos.csv row 12, column q1``; empty without a place."""
        parts = []
        if self.file is not None:
            parts.append(Path(self.file).name)
        if self.row is not None:
            parts.append(f"row {self.row}")
        if self.column is not None:
            parts.append(f"column '{self.column}'")
        if self.key is not None:
            parts.append(f"key '{self.key}'")
        return ", ".join(parts)

    def __str__(self) -> str:
        where = self.location()
        return f"{where}: {self.message}" if where else self.message

    def to_dict(self) -> dict:
        """JSON-ready form used by the API (422 responses) and the web pages."""
        return {
            "message": self.message,
            "file": Path(self.file).name if self.file is not None else None,
            "row": self.row,
            "column": self.column,
            "key": self.key,
            "detail": str(self),
        }
