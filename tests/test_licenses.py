"""No strong-copyleft (GPL, AGPL) runtime dependency in a BSD-2-Clause project.

For the base install and each extra but the development ones, the closure of pyproject.toml's
requirements is walked through the installed distributions' metadata (with the extras each is
asked for; CI installs them all through ``[test]``, and a missing one fails the walk); each
licence is read from ``License-Expression`` (SPDX), else the trove classifiers, else the
``License`` field. Weak
copyleft (LGPL, MPL: used unmodified, as libraries) is allowed; an expression with ``OR`` passes
when one alternative is not strong copyleft.
"""

from __future__ import annotations

import functools
import importlib.util
import re
from importlib import metadata
from pathlib import Path

import pytest
import tomllib

REPO = Path(__file__).resolve().parents[1]
#: extras that are development tools, not something the project runs with
DEVELOPMENT_EXTRAS = {"test", "dev", "lint", "docs"}
_STRONG_SPDX = re.compile(r"^(A?GPL)-|^GPL[v-]?\d|^AGPL", re.IGNORECASE)
_STRONG_TEXT = re.compile(r"(?<![L\w])A?GPL|GNU (Affero )?General Public", re.IGNORECASE)


def strong_copyleft(
    expression: str = "", classifiers: tuple[str, ...] = (), text: str = ""
) -> bool:
    """Whether a distribution's licence (SPDX ``expression``, trove ``classifiers``, or free
    ``text`` when neither is given) is strong copyleft.
    """
    if expression.strip():
        alternatives = re.split(r"\s+OR\s+", expression.strip("() "))
        return all(
            any(
                _STRONG_SPDX.match(term.strip("() "))
                for term in re.split(r"\s+(?:AND|WITH)\s+", alternative)
            )
            for alternative in alternatives
        )
    licences = [c for c in classifiers if c.startswith("License ::")]
    if licences:
        return all(_STRONG_TEXT.search(c) and "Lesser" not in c for c in licences)
    first_line = text.strip().splitlines()[0] if text.strip() else ""
    return bool(_STRONG_TEXT.search(first_line)) and "LGPL" not in first_line.upper()


def _load_freeze_constraints():
    """docker/freeze_constraints.py, whose requirement walk constraints.txt is made with."""
    spec = importlib.util.spec_from_file_location(
        "freeze_constraints", REPO / "docker" / "freeze_constraints.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


FREEZE = _load_freeze_constraints()


@functools.cache
def runtime_closure(extra: str | None = None) -> dict[str, metadata.Distribution]:
    """Installed distributions that the base install (``extra`` None) or ``pibench[extra]``
    requires at run time, by name: requirements walked through the installed metadata, with the
    extras each one is asked for (``uvicorn[standard]`` brings uvloop), as constraints.txt's
    (``freeze_constraints.installed_closure``).
    """
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    extra_roots = FREEZE.extra_requirements(project, extra) if extra else []
    names = FREEZE.installed_closure(list(project["dependencies"]) + extra_roots)
    return {name: metadata.distribution(name) for name in names}


@pytest.mark.parametrize(
    "licence, strong",
    [
        ({"expression": "GPL-2.0-or-later"}, True),
        ({"expression": "AGPL-3.0-only"}, True),
        ({"expression": "LGPL-3.0-only"}, False),
        ({"expression": "MIT OR GPL-2.0-only"}, False),
        ({"expression": "BSD-3-Clause AND GPL-3.0-only"}, True),
        ({"expression": "MPL-2.0 AND MIT"}, False),
        (
            {
                "classifiers": (
                    "License :: OSI Approved :: GNU General Public License v2 or later (GPLv2+)",
                )
            },
            True,
        ),
        (
            {
                "classifiers": (
                    "License :: OSI Approved :: GNU Lesser General Public License v3 (LGPLv3)",
                )
            },
            False,
        ),
        ({"classifiers": ("License :: OSI Approved :: BSD License",)}, False),
        ({"text": "GPLv2+"}, True),
        ({"text": "LGPLv3"}, False),
        ({"text": "Copyright (c) 2015, matplotlib project\nAll rights reserved."}, False),
    ],
)
def test_licence_classification(licence, strong):
    assert strong_copyleft(**licence) is strong


def runtime_extras() -> list[str]:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    return [e for e in project["optional-dependencies"] if e not in DEVELOPMENT_EXTRAS]


def test_the_walk_follows_nested_extras():
    base, service = runtime_closure(), runtime_closure("service")
    assert {"numpy", "pin", "pydantic"} <= base.keys() and "mujoco" not in base
    assert {"fastapi", "starlette", "uvloop", "httptools"} <= service.keys()  # uvicorn[standard]
    assert runtime_closure("all").keys() >= {"mujoco", "daqp", "celery", "docker", "uvloop"}


@pytest.mark.parametrize("extra", [None, *runtime_extras()])
def test_no_strong_copyleft_runtime_dependency(extra):
    offending = {}
    for name, dist in runtime_closure(extra).items():
        meta = dist.metadata
        expression = meta.get("License-Expression") or ""
        classifiers = tuple(meta.get_all("Classifier") or ())
        if strong_copyleft(expression, classifiers, meta.get("License") or ""):
            offending[name] = expression or meta.get("License") or classifiers
    assert not offending, (
        f"strong-copyleft runtime dependencies of {extra or 'the base'}: {offending}"
    )
