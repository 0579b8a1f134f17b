"""The data shipped inside the package, found through ``importlib.resources`` from any folder.

``pi_algorithms/data/`` holds the protocol definitions (``protocols/``) and the sample runs
(``sample_data/``: the REEM-C robot with its two real trials, the simulated ladders and series).
In the source tree both are links to the repository's top-level ``protocols/`` and
``sample_data/`` folders; a built wheel carries the files themselves (pyproject.toml
``package-data``), so an installed package needs no checkout.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

#: folder of the protocol YAML files (``<id>.yaml``)
PROTOCOLS = "protocols"
#: folder of the sample runs
SAMPLES = "sample_data"


def bundled_path(*parts: str) -> Path:
    """File-system path of ``data/<parts...>`` inside the installed package (e.g.
    ``bundled_path(SAMPLES, "reemc_sts", "robot.yaml")``). The package is installed as files
    (wheel or editable install), so the resource is a real path that subprocesses can open.
    """
    resource = resources.files("pi_algorithms").joinpath("data", *parts)
    if not isinstance(resource, Path):
        raise RuntimeError(f"pibench's data must be installed as files, found {resource!r}")
    return resource.resolve()
