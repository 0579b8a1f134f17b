"""PI programs: what ``run_pi PI_NAME <inputs...> <out_dir>`` and ``pibench list-pis`` offer.

A program declares its input roles (recognised by file name, see ``classify_inputs``), the PI
names it writes and a ``run(inputs, out_dir)`` callable. Programs live in the modules listed in
``PROGRAM_MODULES``; each exposes ``PI_PROGRAMS: list[PIProgram]``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from pi_algorithms.errors import InputError

#: modules exposing ``PI_PROGRAMS``
PROGRAM_MODULES: list[str] = [
    "pi_algorithms.programs",
    "pi_algorithms.scenarios.programs",
    "pi_algorithms.stability.programs",
]

#: input role -> how a file of that role is recognised (see ``classify_inputs``)
INPUT_ROLES = (
    "pos",
    "vel",
    "acc",
    "trq",
    "ftl",
    "ftr",
    "ext_wrench",
    "chair",
    "reference",
    "condition",
    "robot",
    "urdf",
)


@dataclass(frozen=True)
class PIProgram:
    """One PI program: ``run(inputs, out_dir)`` writes ``<pi>.yaml`` files (and maybe metrics.csv)
    into ``out_dir``; ``inputs`` maps roles of ``INPUT_ROLES`` to files. ``outputs`` lists the PI
    names (or name patterns such as ``zmp_bos_distance_*``) it writes.
    """

    name: str
    description: str
    required_inputs: tuple[str, ...]
    optional_inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    run: Callable[[dict[str, Path], Path], None]


def list_programs() -> list[PIProgram]:
    """All programs of all ``PROGRAM_MODULES``, sorted by name (names are unique)."""
    programs: dict[str, PIProgram] = {}
    for module_name in PROGRAM_MODULES:
        for program in importlib.import_module(module_name).PI_PROGRAMS:
            if program.name in programs:
                raise RuntimeError(f"PI program {program.name!r} defined twice ({module_name})")
            programs[program.name] = program
    return [programs[name] for name in sorted(programs)]


def get_program(name: str) -> PIProgram:
    """The program called ``name``; ``InputError`` (key ``PI_NAME``) listing the known ones."""
    programs = {p.name: p for p in list_programs()}
    if name not in programs:
        raise InputError(
            f"unknown PI program {name!r}; known: {', '.join(programs)}", key="PI_NAME"
        )
    return programs[name]


def classify_inputs(paths: list[str | Path]) -> dict[str, Path]:
    """Map input files to roles by name: ``pos/vel/acc/trq/ftl/ftr.csv`` (also EUROBENCH-style
    names ending in ``_pos.csv`` etc.), ``ext_wrench.csv`` (also ``*_ext_wrench.csv``),
    ``chair*.csv``, ``reference*.csv`` (a reference joint trajectory, pos.csv-like:
    ``reference.csv``, ``reference_pos.csv``), ``condition*.yaml``,
    ``robot*.yaml``, ``*.urdf``. Unknown or duplicated roles are an ``InputError`` naming the file.
    """
    roles: dict[str, Path] = {}
    for raw in paths:
        path = Path(raw)
        role = _role_of(path.name.lower())
        if role is None:
            raise InputError(f"cannot tell the role of this input from its name (expected one of "
                             f"{', '.join(INPUT_ROLES)})", file=path)
        if role in roles:
            raise InputError(f"second '{role}' input (first: {roles[role].name})", file=path)
        roles[role] = path
    return roles


def _role_of(name: str) -> str | None:
    stem, _, ext = name.rpartition(".")
    if ext == "urdf":
        return "urdf"
    if ext in ("yaml", "yml"):
        if stem.startswith("robot"):
            return "robot"
        if stem.startswith("condition"):
            return "condition"
        return None
    if ext != "csv":
        return None
    for role in ("chair", "reference"):
        if stem.startswith(role):
            return role
    for role in ("pos", "vel", "acc", "trq", "ftl", "ftr", "ext_wrench"):
        if stem == role or stem.endswith(f"_{role}"):
            return role
    return None


def check_inputs(program: PIProgram, inputs: dict[str, Path]) -> None:
    """``InputError`` for a missing required input or a file that does not exist."""
    for role in program.required_inputs:
        if role not in inputs:
            raise InputError(f"{program.name} needs a '{role}' input file", key=role)
    for path in inputs.values():
        if not Path(path).is_file():
            raise InputError("file not found", file=path)
