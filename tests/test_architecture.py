"""The import contracts of pyproject.toml hold (``lint-imports``), and docs/architecture.md lists
the same service layers as the layers contract.
"""

from __future__ import annotations

import re
import subprocess
import sys

import tomllib
from helpers.data import REPO

DOC = REPO / "docs" / "architecture.md"


def _contract_layers() -> list[list[str]]:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]
    (layers,) = [c["layers"] for c in config["contracts"] if c["type"] == "layers"]
    return [[name.strip() for name in line.split("|")] for line in layers]


def _documented_layers() -> list[list[str]]:
    text = DOC.read_text()
    block = text[text.index("<!-- layers: begin"):text.index("<!-- layers: end -->")]
    rows = re.findall(r"^\d+\. (.+)$", block, flags=re.MULTILINE)
    return [re.findall(r"`(app\.[a-z_.]+)`", row.split(":")[0]) for row in rows]


def test_documented_layers_are_the_contracts():
    assert _documented_layers() == _contract_layers()


def test_import_contracts_hold():
    """``lint-imports`` (import-linter, in the [test] extra) on the repository: all kept."""
    done = subprocess.run(
        [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports_command; "
         "sys.exit(lint_imports_command())"],
        cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 broken" in done.stdout
