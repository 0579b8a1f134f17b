"""pibench's optional parts (pyproject.toml ``optional-dependencies``) and the error naming the
extra to install when one is missing.

The base install is the PI core; ``pibench generate`` needs ``[sim]``,
``pibench serve|worker|admin`` ``[service]``, the Celery job backend ``[celery]``, the docker
runner ``[docker]`` and ``--format parquet`` ``[parquet]``; ``[fastcsv]`` only makes reading long
runs faster (``ingest.csv_reader``). Each part imports its packages
lazily, so the core never loads them (tests/test_packaging.py).
"""

from __future__ import annotations

import sys
from importlib import util

#: extra -> the top-level modules it installs that pibench imports
EXTRA_MODULES: dict[str, tuple[str, ...]] = {
    "parquet": ("pyarrow",),
    "fastcsv": ("polars",),
    "sim": ("mujoco", "daqp"),
    "service": (
        "fastapi",
        "uvicorn",
        "sqlalchemy",
        "alembic",
        "pydantic_settings",
        "python_multipart",
        "jinja2",
        "psycopg",
        "plotly",
        "fastapi_offline",
        "orjson",
        "lxml",
        "yourdfpy",
        "pyarrow",
    ),
    "celery": ("celery", "kombu", "redis"),
    "docker": ("docker",),
}


class MissingExtra(ImportError):
    """A feature needs an optional extra that is not installed; the message says how to add it."""

    def __init__(self, extra: str, feature: str, module: str):
        super().__init__(
            f"{feature} needs pibench's [{extra}] extra (module '{module}' is not "
            f"installed): pip install 'pibench[{extra}]'",
            name=module,
        )
        self.extra = extra


def require_extra(extra: str, feature: str) -> None:
    """Raise :class:`MissingExtra` unless every module of ``extra`` can be imported; ``feature``
    names what needs it in the message (e.g. ``"pibench serve"``).
    """
    for module in EXTRA_MODULES[extra]:
        if not _importable(module):
            raise MissingExtra(extra, feature, module)


def _importable(module: str) -> bool:
    """Whether ``module`` is imported already or an import finder finds it (a finder refusing
    it counts as absent).
    """
    if module in sys.modules:  # e.g. kombu, whose lazy module object has no __spec__
        return True
    try:
        return util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False
