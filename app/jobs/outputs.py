"""Collect a PI program's outputs: ``<pi>.yaml`` values (validated) and other files (stored)."""

from __future__ import annotations

import math
from pathlib import Path

from app.core.errors import Invalid
from app.storage.filestore import Blob, FileStore
from app.storage.names import safe_name
from pi_algorithms.errors import InputError
from pi_algorithms.outputs.eurobench import read_pi


def json_safe(value):
    """``value`` with NaN (an undefined PI value) as None: JSON, and PostgreSQL, have no NaN."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [json_safe(v) for v in value]
    return value


def collect_outputs(out_dir: Path, store: FileStore, max_file_bytes: int
                    ) -> tuple[dict[str, dict], list[tuple[str, Blob]]]:
    """PI values by name and every output file as a blob; ``InputError`` on a malformed output.

    Each ``*.yaml`` is read with ``yaml.safe_load`` and checked against the EUROBENCH types; NaN
    becomes None (the file itself is kept as an output file, byte for byte).
    """
    pis: dict[str, dict] = {}
    files: list[tuple[str, Blob]] = []
    for path in sorted(out_dir.iterdir()):
        try:
            name = safe_name(path.name, field="output")
        except Invalid as exc:
            raise InputError(exc.message, file=path.name) from None
        if path.is_symlink() or not path.is_file():
            raise InputError("outputs must be regular files", file=name)
        if path.suffix == ".yaml":
            pis[path.stem] = json_safe(read_pi(path))
        with open(path, "rb") as src:
            files.append((name, store.put(src, max_file_bytes, name)))
    return pis, files
