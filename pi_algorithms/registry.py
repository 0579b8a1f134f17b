"""PI programs: what ``run_pi PI_NAME <inputs...> <out_dir>`` and ``pibench list-pis`` offer.

A program declares its input roles (recognised by file name, see ``classify_inputs``), the PI
names it writes and a ``run(inputs, out_dir)`` callable. Programs live in the modules listed in
``PROGRAM_MODULES``; each exposes ``PI_PROGRAMS: list[PIProgram]``.

``program_catalog.json`` (beside this module) is the static list of the programs' names,
descriptions, inputs, outputs and modules, generated from the modules by
``python -m pi_algorithms.registry`` (a test checks it is current): ``pibench list-pis`` reads it
without importing the programs (Pinocchio, pandas, scipy), and ``get_program`` imports only the
module of the program asked for.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from pi_algorithms.errors import InputError
from pi_algorithms.roles import KINEMATIC_ROLES, OPTIONAL_FRAME_ROLES, PREFIX_ROLES, InputRole

#: modules exposing ``PI_PROGRAMS``
PROGRAM_MODULES: list[str] = [
    "pi_algorithms.programs",
    "pi_algorithms.scenarios.programs",
    "pi_algorithms.stability.programs",
]

#: every input role, in the order ``list-pis`` and the errors name them
INPUT_ROLES = tuple(InputRole)


#: the static list of programs (``program_catalog``)
CATALOG_PATH = Path(__file__).with_name("program_catalog.json")


@dataclass(frozen=True)
class ProgramInfo:
    """What ``pibench list-pis`` shows of a program, and the module defining it."""

    name: str
    description: str
    required_inputs: tuple[str, ...]
    optional_inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    module: str


@dataclass(frozen=True)
class PIProgram:
    """One PI program: ``run(inputs, out_dir)`` writes ``<pi>.yaml`` files (and maybe metrics.csv)
    into ``out_dir`` and returns the PI values it wrote (name -> EUROBENCH dict, as in the files);
    ``inputs`` maps roles of ``INPUT_ROLES`` to files. ``outputs`` lists the PI names (or name
    patterns such as ``zmp_bos_distance_*``) it writes.
    """

    name: str
    description: str
    required_inputs: tuple[str, ...]
    optional_inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    run: Callable[[dict[str, Path], Path], dict[str, dict]]


def list_programs() -> list[PIProgram]:
    """All programs of all ``PROGRAM_MODULES`` (each imported), sorted by name (names are
    unique).
    """
    return [program for program, _ in _defined_programs()]


def _defined_programs() -> list[tuple[PIProgram, str]]:
    """(program, its module) of all ``PROGRAM_MODULES``, sorted by name."""
    programs: dict[str, tuple[PIProgram, str]] = {}
    for module_name in PROGRAM_MODULES:
        for program in importlib.import_module(module_name).PI_PROGRAMS:
            if program.name in programs:
                raise RuntimeError(f"PI program {program.name!r} defined twice ({module_name})")
            programs[program.name] = (program, module_name)
    return [programs[name] for name in sorted(programs)]


def program_catalog() -> list[ProgramInfo]:
    """The programs as listed in ``program_catalog.json``, sorted by name (imports none of them)."""
    entries = json.loads(CATALOG_PATH.read_text(encoding="utf-8"))
    return [ProgramInfo(**{key: tuple(value) if isinstance(value, list) else value
                           for key, value in entry.items()}) for entry in entries]


def catalog_of_modules() -> list[ProgramInfo]:
    """The catalog as the modules define it now (what ``program_catalog.json`` must hold)."""
    return [ProgramInfo(name=p.name, description=p.description, required_inputs=p.required_inputs,
                        optional_inputs=p.optional_inputs, outputs=p.outputs, module=module)
            for p, module in _defined_programs()]


def write_catalog(path: Path = CATALOG_PATH) -> Path:
    """Write ``catalog_of_modules()`` to ``path`` (JSON, one object per program)."""
    entries = [asdict(info) for info in catalog_of_modules()]
    path.write_text(json.dumps(entries, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def get_program(name: str) -> PIProgram:
    """The program called ``name``, importing only its module; ``InputError`` (key ``PI_NAME``)
    listing the known ones.
    """
    modules = {info.name: info.module for info in program_catalog()}
    if name not in modules:
        raise InputError(f"unknown PI program {name!r}; known: {', '.join(modules)}", key="PI_NAME")
    programs = {p.name: p for p in importlib.import_module(modules[name]).PI_PROGRAMS}
    if name not in programs:
        raise RuntimeError(
            f"{CATALOG_PATH.name} places {name!r} in {modules[name]}, which does not define it: "
            f"run python -m pi_algorithms.registry"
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
    for role in PREFIX_ROLES:
        if stem.startswith(role):
            return role
    for role in (*KINEMATIC_ROLES, *OPTIONAL_FRAME_ROLES):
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


if __name__ == "__main__":
    print(f"wrote {write_catalog()}")
