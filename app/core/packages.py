"""Files shipped inside installed packages (Swagger UI, Plotly), found without importing them."""

from __future__ import annotations

from importlib import util
from pathlib import Path


def package_dir(name: str) -> Path:
    """Folder of the installed package ``name``; ``RuntimeError`` when it is not installed."""
    spec = util.find_spec(name)
    if spec is None or spec.origin is None:
        raise RuntimeError(f"package {name!r} is not installed (pip install -e '.[service]')")
    return Path(spec.origin).parent
