"""Protocol YAML files: the dataclasses and the validating loader (schema in docs/protocols.md)."""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import Field

from pi_algorithms.bundled import PROTOCOLS, bundled_path
from pi_algorithms.errors import InputError
from pi_algorithms.safe_yaml import load_yaml
from pi_algorithms.yaml_model import Finite, Name, YamlModel, parse

#: inter-run aggregation operators of the EUROBENCH platform
OPERATORS = ("mean", "median", "mode", "std", "min", "max", "var", "sum", "abs", "none")
PI_TYPES = ("scalar", "vector", "matrix", "vector_of_vector", "vector_of_matrix", "string")
SCORING_RULES = ("hardest_level",)
PROTOCOLS_ENV = "PIBENCH_PROTOCOLS_DIR"


def protocols_dir() -> Path:
    """Folder of the protocol YAML files: ``$PIBENCH_PROTOCOLS_DIR`` or the package's bundled
    protocols (:mod:`pi_algorithms.bundled`). The service's ``protocols_dir`` setting is the same
    variable (``app.core.config``).
    """
    env = os.environ.get(PROTOCOLS_ENV)
    return Path(env) if env else bundled_path(PROTOCOLS)


@dataclass(frozen=True)
class ControlledVariable:
    """A testbed setting varied or fixed by the protocol. Numeric ones have range/start/step."""

    name: str
    unit: str
    description: str = ""
    range: tuple[float, float] | None = None
    start: float | None = None
    step: float | None = None

    def check(self, value, file: str | Path | None = None) -> None:
        """``InputError`` naming this variable unless ``value`` is a number in ``range`` (numeric
        variables) or a string or number (the others).
        """
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if self.range is not None:
            low, high = self.range
            if not (number and math.isfinite(value) and low <= value <= high):
                raise InputError(
                    f"must be a number in [{low:g}, {high:g}] ({self.unit}), got {value!r}",
                    file=file,
                    key=self.name,
                )
        elif not (
            number and math.isfinite(value) or isinstance(value, str) and 0 < len(value) <= 200
        ):
            raise InputError(f"must be a name or a number, got {value!r}", file=file, key=self.name)


@dataclass(frozen=True)
class PISpec:
    """One PI of the protocol; ``inter_run`` is a list of ``(axis, operator)`` applied across
    runs.
    """

    name: str
    unit: str
    type: str
    intra_run: str = "none"
    inter_run: tuple[tuple[int, str], ...] = ((0, "mean"),)


@dataclass(frozen=True)
class PIAlgo:
    """A PI program (``run_pi NAME ...``) the protocol runs once per run."""

    name: str
    description: str = ""


@dataclass(frozen=True)
class Scoring:
    """Score = hardest level of ``variable`` whose runs all have ``success_pi`` 1 (the paper's rule:
    every repetition of a level succeeds), or at least ``min_successes`` of them when the protocol
    file says so (``min_successes: K``; ``all`` or absent = every run, stored as None).

    Levels are walked from the easiest; the first level missing the quota ends the walk.
    ``harder`` is ``lower`` or ``higher``; with ``group_by``, one score per group value.
    """

    variable: str
    harder: str
    success_pi: str
    min_successes: int | None
    unit: str
    rule: str = "hardest_level"
    group_by: tuple[str, ...] = ()


@dataclass(frozen=True)
class Protocol:
    """A benchmark protocol (protocols/<id>.yaml): its conditions, PI programs, PIs and scoring."""

    id: str
    name: str
    description: str
    controlled_variables: tuple[ControlledVariable, ...]
    repetitions: int
    testbed: dict
    required_files: tuple[str, ...]
    optional_files: tuple[str, ...]
    pi_algo: tuple[PIAlgo, ...]
    pis: tuple[PISpec, ...]
    scoring: Scoring
    plot: tuple[str, ...] = ()
    reference: str = ""
    aliases: tuple[str, ...] = ()
    source: str = field(default="", compare=False)

    def names(self) -> set[str]:
        """The id and the aliases a run's condition.yaml ``protocol`` may use (e.g. ``P1``)."""
        return {self.id, *self.aliases}

    def check_condition(self, condition: dict, file: str | Path | None = None) -> None:
        """Raise an ``InputError`` naming the key unless every controlled variable in ``condition``
        has the protocol's type: a finite number within ``range`` for a numeric one, a string or a
        number for the others; ``repetition``, when given, is a whole number >= 1.
        """
        for variable in self.controlled_variables:
            if variable.name in condition:
                variable.check(condition[variable.name], file)
        repetition = condition.get("repetition", 1)
        if (
            isinstance(repetition, bool)
            or not isinstance(repetition, int)
            or not 1 <= repetition <= 10**6
        ):
            raise InputError(
                f"must be a whole number in [1, 1000000], got {repetition!r}",
                file=file,
                key="repetition",
            )

    def pi(self, name: str) -> PISpec:
        """The PI called ``name``; ``KeyError`` if the protocol has none."""
        for spec in self.pis:
            if spec.name == name:
                return spec
        raise KeyError(name)

    def to_dict(self) -> dict:
        """The PI called ``name``; ``KeyError`` if the protocol has none."""
        return yaml.safe_load(yaml.safe_dump(asdict(self), sort_keys=False))


Unit = str | int | float  # written as text or a bare number (``unit: 1``)


class VariableYaml(YamlModel):
    """A ``controlled_variables`` entry as written (``range``: [min, max])."""

    name: Name
    unit: Unit
    description: str = ""
    range: Annotated[list[Finite], Field(min_length=2, max_length=2)] | None = None
    start: Finite | None = None
    step: Finite | None = None


class PIYaml(YamlModel):
    """A ``pis`` entry as written (``inter_run``: [[axis, operator], ...])."""

    name: Name
    unit: Unit
    type: Literal[PI_TYPES]
    intra_run: str = "none"
    inter_run: list[list[int | str]] = [[0, "mean"]]


class PIAlgoYaml(YamlModel):
    """A ``pi_algo`` entry as written."""

    name: Name
    description: str = ""


class InputFilesYaml(YamlModel):
    """``input_files`` as written: file names of a run."""

    required: list[str]
    optional: list[str] = []


class ScoringYaml(YamlModel):
    """``scoring`` as written (``min_successes``: ``all`` or an integer)."""

    variable: Name
    harder: Literal["lower", "higher"]
    success_pi: Name
    unit: Unit
    rule: Literal[SCORING_RULES] = "hardest_level"
    min_successes: int | str = "all"
    group_by: list[str] = []


class ProtocolYaml(YamlModel):
    """A protocol file as written (schema in docs/protocols.md)."""

    id: Name
    name: Name
    description: str
    controlled_variables: list[VariableYaml]
    repetitions: Annotated[int, Field(ge=1)]
    testbed: dict[str, Any]
    input_files: InputFilesYaml
    pi_algo: list[PIAlgoYaml]
    pis: list[PIYaml]
    scoring: ScoringYaml
    plot: list[str] = []
    reference: str = ""
    aliases: list[str] = []


def parse_min_successes(value, error) -> int | None:
    """``all`` -> None (every run of a level must succeed), an int >= 1 -> itself; otherwise the
    ``InputError`` made by ``error(message)``.
    """
    if value == "all":
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise error(f"expected 'all' or an integer >= 1, got {value!r}")
    return value


def parse_protocol(data, file: Path) -> Protocol:
    """Validate a parsed protocol document; InputError names ``file`` and the offending key."""
    if not isinstance(data, dict):
        raise InputError("a protocol file must hold a mapping", file=file)
    doc = parse(ProtocolYaml, data, file)

    def fail(key: str, message: str) -> InputError:
        return InputError(message, file=file, key=key)

    names = [p.name for p in doc.pis]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise fail("pis", f"duplicate PI names {duplicates}")
    variables = {v.name for v in doc.controlled_variables}
    scoring = _scoring(doc.scoring, variables, set(names), fail)
    if scoring.min_successes is not None and scoring.min_successes > doc.repetitions:
        raise fail("scoring.min_successes", f"exceeds repetitions ({doc.repetitions})")
    for i, name in enumerate(doc.plot):
        _require_member(name, names, f"plot[{i}]", PIS, fail)
    return Protocol(
        id=doc.id,
        name=doc.name,
        description=doc.description,
        controlled_variables=tuple(
            ControlledVariable(
                name=v.name,
                unit=str(v.unit),
                description=v.description,
                range=tuple(v.range) if v.range is not None else None,
                start=v.start,
                step=v.step,
            )
            for v in doc.controlled_variables
        ),
        repetitions=doc.repetitions,
        testbed=dict(doc.testbed),
        required_files=tuple(doc.input_files.required),
        optional_files=tuple(doc.input_files.optional),
        pi_algo=tuple(PIAlgo(name=a.name, description=a.description) for a in doc.pi_algo),
        pis=tuple(
            PISpec(
                name=p.name,
                unit=str(p.unit),
                type=p.type,
                intra_run=p.intra_run,
                inter_run=_inter_run(p.inter_run, f"pis[{i}].inter_run", fail),
            )
            for i, p in enumerate(doc.pis)
        ),
        scoring=scoring,
        plot=tuple(doc.plot),
        reference=doc.reference,
        aliases=tuple(doc.aliases),
        source=str(file),
    )


#: what a reference names, in the error of a reference to nothing
PIS, VARIABLES = "one of the protocol's pis", "a controlled variable"


def _require_member(name: str, allowed, key: str, what: str, fail) -> None:
    """Raise ``fail(key, ...)`` unless ``name`` (a reference in the protocol) is in ``allowed``."""
    if name not in allowed:
        raise fail(key, f"'{name}' is not {what}")


def _inter_run(ops: list[list[int | str]], key: str, fail) -> tuple[tuple[int, str], ...]:
    for i, op in enumerate(ops):
        if not (len(op) == 2 and isinstance(op[0], int) and op[1] in OPERATORS):
            raise fail(
                f"{key}[{i}]", f"expected [axis, operator] with operator in {OPERATORS}, got {op!r}"
            )
    return tuple((op[0], op[1]) for op in ops)


def _scoring(spec: ScoringYaml, variables: set[str], pis: set[str], fail) -> Scoring:
    _require_member(spec.variable, variables, "scoring.variable", VARIABLES, fail)
    _require_member(spec.success_pi, pis, "scoring.success_pi", PIS, fail)
    for i, g in enumerate(spec.group_by):
        _require_member(g, variables, f"scoring.group_by[{i}]", VARIABLES, fail)
    return Scoring(
        variable=spec.variable,
        harder=spec.harder,
        success_pi=spec.success_pi,
        min_successes=parse_min_successes(
            spec.min_successes, lambda message: fail("scoring.min_successes", message)
        ),
        unit=str(spec.unit),
        rule=spec.rule,
        group_by=tuple(spec.group_by),
    )


def load_protocol(id_or_path: str | Path) -> Protocol:
    """Load and validate a protocol by id (file ``<protocols_dir>/<id>.yaml``) or by path."""
    path = Path(id_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = protocols_dir() / f"{id_or_path}.yaml"
        if not path.is_file():
            known = ", ".join(p.id for p in list_protocols())
            raise InputError(f"unknown protocol '{id_or_path}' (known: {known})", file=path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read protocol file: {exc.strerror}", file=path) from None
    data = load_yaml(text, path)
    protocol = parse_protocol(data, path)
    if path.parent == protocols_dir() and protocol.id != path.stem:
        raise InputError(
            f"id '{protocol.id}' differs from the file name '{path.stem}'", file=path, key="id"
        )
    return protocol


def list_protocols() -> list[Protocol]:
    """Every protocol in :func:`protocols_dir`, sorted by id."""
    return [load_protocol(p) for p in sorted(protocols_dir().glob("*.yaml"))]
