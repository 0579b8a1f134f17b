"""No strong-copyleft (GPL, AGPL) runtime dependency in a BSD-2-Clause project.

The closure of pyproject.toml's runtime requirements (the base list and every extra but the
development ones) is walked through the installed distributions' metadata; each licence is read
from ``License-Expression`` (SPDX), else the trove classifiers, else the ``License`` field. Weak
copyleft (LGPL, MPL: used unmodified, as libraries) is allowed; an expression with ``OR`` passes
when one alternative is not strong copyleft.
"""

from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest
import tomllib
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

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
        return all(any(_STRONG_SPDX.match(term.strip("() "))
                       for term in re.split(r"\s+(?:AND|WITH)\s+", alternative))
                   for alternative in alternatives)
    licences = [c for c in classifiers if c.startswith("License ::")]
    if licences:
        return all(_STRONG_TEXT.search(c) and "Lesser" not in c for c in licences)
    first_line = text.strip().splitlines()[0] if text.strip() else ""
    return bool(_STRONG_TEXT.search(first_line)) and "LGPL" not in first_line.upper()


def runtime_closure() -> dict[str, metadata.Distribution]:
    """Installed distributions required at run time (see module docstring), by name."""
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    roots = list(project["dependencies"])
    for extra, requirements in project.get("optional-dependencies", {}).items():
        if extra not in DEVELOPMENT_EXTRAS:
            roots += [r for r in requirements if not r.startswith(project["name"])]
    found: dict[str, metadata.Distribution] = {}
    todo = [Requirement(r) for r in roots]
    while todo:
        req = todo.pop()
        name = canonicalize_name(req.name)
        if name in found or (req.marker is not None and not req.marker.evaluate({"extra": ""})):
            continue
        found[name] = metadata.distribution(req.name)
        todo += [Requirement(r) for r in found[name].requires or []]
    return found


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


def test_no_strong_copyleft_runtime_dependency():
    closure = runtime_closure()
    assert {"numpy", "mujoco", "daqp", "pin"} <= closure.keys()  # the walk reached the closure
    offending = {}
    for name, dist in closure.items():
        meta = dist.metadata
        expression = meta.get("License-Expression") or ""
        classifiers = tuple(meta.get_all("Classifier") or ())
        if strong_copyleft(expression, classifiers, meta.get("License") or ""):
            offending[name] = expression or meta.get("License") or classifiers
    assert not offending, f"strong-copyleft runtime dependencies: {offending}"
