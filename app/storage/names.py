"""Client-supplied file names: validated, never used to form a path on their own."""

from __future__ import annotations

import mimetypes
import re

from app.core.errors import Invalid

#: the run condition file of a run folder (EUROBENCH), beside the data files
CONDITION_YAML = "condition.yaml"

_SAFE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")
_MEDIA = {".csv": "text/csv", ".yaml": "application/yaml", ".yml": "application/yaml",
          ".urdf": "application/xml", ".xml": "application/xml", ".zip": "application/zip",
          ".stl": "model/stl", ".dae": "model/vnd.collada+xml", ".obj": "model/obj"}


def safe_name(name: str | None, field: str = "files") -> str:
    """``name`` if it is a plain file name (letters, digits, ``._-``, no path), else ``Invalid``."""
    if not name or not _SAFE.match(name):
        raise Invalid(f"file name {name!r} is not allowed: use a plain name of letters, digits, "
                      "'.', '_' or '-' (no directories)", field=field, file=name)
    return name


def media_type(name: str) -> str:
    """Media type from the file extension."""
    ext = name[name.rfind("."):].lower() if "." in name else ""
    return _MEDIA.get(ext) or mimetypes.guess_type(name)[0] or "application/octet-stream"
