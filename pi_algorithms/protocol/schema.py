"""Protocol YAML files: the dataclasses and the validating loader (schema in docs/protocols.md)."""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

from pi_algorithms.bundled import PROTOCOLS, bundled_path
from pi_algorithms.errors import InputError
from pi_algorithms.safe_yaml import load_yaml

#: inter-run aggregation operators of the EUROBENCH platform
OPERATORS = ("mean", "median", "mode", "std", "min", "max", "var", "sum", "abs", "none")
PI_TYPES = ("scalar", "vector", "matrix", "vector_of_vector", "vector_of_matrix", "string")
SCORING_RULES = ("hardest_level",)
PROTOCOLS_ENV = "PIBENCH_PROTOCOLS_DIR"


def protocols_dir() -> Path:
    """Folder of the protocol YAML files: ``$PIBENCH_PROTOCOLS_DIR`` or the package's bundled
    protocols (:mod:`pi_algorithms.bundled`). The service's ``protocols_dir`` setting is the same
    variable (``app.core.config``)."""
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
        variables) or a string or number (the others)."""
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if self.range is not None:
            low, high = self.range
            if not (number and math.isfinite(value) and low <= value <= high):
                raise InputError(f"must be a number in [{low:g}, {high:g}] ({self.unit}), got {value!r}",
                                 file=file, key=self.name)
        elif not (number and math.isfinite(value) or isinstance(value, str) and 0 < len(value) <= 200):
            raise InputError(f"must be a name or a number, got {value!r}", file=file, key=self.name)


@dataclass(frozen=True)
class PISpec:
    """One PI of the protocol; ``inter_run`` is a list of ``(axis, operator)`` applied across runs."""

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
        number for the others; ``repetition``, when given, is a whole number >= 1."""
        for variable in self.controlled_variables:
            if variable.name in condition:
                variable.check(condition[variable.name], file)
        repetition = condition.get("repetition", 1)
        if isinstance(repetition, bool) or not isinstance(repetition, int) or not 1 <= repetition <= 10**6:
            raise InputError(f"must be a whole number in [1, 1000000], got {repetition!r}", file=file,
                             key="repetition")

    def pi(self, name: str) -> PISpec:
        for spec in self.pis:
            if spec.name == name:
                return spec
        raise KeyError(name)

    def to_dict(self) -> dict:
        """JSON-ready form (lists instead of tuples)."""
        return yaml.safe_load(yaml.safe_dump(asdict(self), sort_keys=False))


class _Reader:
    """Typed access to a YAML mapping that raises InputError naming the file and key path."""

    def __init__(self, file: Path, data, prefix: str = ""):
        self.file, self.data, self.prefix = file, data, prefix

    def error(self, key: str, message: str) -> InputError:
        return InputError(message, file=self.file, key=f"{self.prefix}{key}")

    def get(self, key: str, kind, default=...):
        if key not in self.data:
            if default is ...:
                raise self.error(key, "missing required key")
            return default
        value = self.data[key]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            name = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
            raise self.error(key, f"expected {name}, got {type(value).__name__}")
        return value

    def sub(self, key: str, value) -> "_Reader":
        if not isinstance(value, dict):
            raise self.error(key, f"expected a mapping, got {type(value).__name__}")
        return _Reader(self.file, value, f"{self.prefix}{key}.")

    def items(self, key: str) -> list["_Reader"]:
        values = self.get(key, list)
        return [self.sub(f"{key}[{i}]", v) for i, v in enumerate(values)]


def _strings(r: _Reader, key: str, default=...) -> tuple[str, ...]:
    values = r.get(key, list, default)
    for i, v in enumerate(values):
        if not isinstance(v, str):
            raise r.error(f"{key}[{i}]", "expected a string")
    return tuple(values)


def _variable(r: _Reader) -> ControlledVariable:
    rng = r.get("range", list, None)
    if rng is not None and (len(rng) != 2 or not all(isinstance(x, (int, float)) for x in rng)):
        raise r.error("range", "expected [min, max] numbers")
    return ControlledVariable(
        name=r.get("name", str),
        unit=str(r.get("unit", (str, int, float))),
        description=r.get("description", str, ""),
        range=tuple(float(x) for x in rng) if rng is not None else None,
        start=r.get("start", float, None),
        step=r.get("step", float, None),
    )


def _inter_run(r: _Reader) -> tuple[tuple[int, str], ...]:
    ops = r.get("inter_run", list, [[0, "mean"]])
    out = []
    for i, op in enumerate(ops):
        if not (isinstance(op, list) and len(op) == 2 and isinstance(op[0], int) and op[1] in OPERATORS):
            raise r.error(f"inter_run[{i}]", f"expected [axis, operator] with operator in {OPERATORS}")
        out.append((op[0], op[1]))
    return tuple(out)


def _pi(r: _Reader) -> PISpec:
    kind = r.get("type", str)
    if kind not in PI_TYPES:
        raise r.error("type", f"unknown PI type '{kind}' (one of {PI_TYPES})")
    intra = r.get("intra_run", str, "none")
    return PISpec(
        name=r.get("name", str),
        unit=str(r.get("unit", (str, int, float))),
        type=kind,
        intra_run=intra,
        inter_run=_inter_run(r),
    )


def _scoring(r: _Reader, variables: set[str], pis: set[str]) -> Scoring:
    rule = r.get("rule", str, "hardest_level")
    if rule not in SCORING_RULES:
        raise r.error("rule", f"unknown scoring rule '{rule}' (one of {SCORING_RULES})")
    variable = r.get("variable", str)
    if variable not in variables:
        raise r.error("variable", f"'{variable}' is not a controlled variable")
    harder = r.get("harder", str)
    if harder not in ("lower", "higher"):
        raise r.error("harder", "expected 'lower' or 'higher'")
    success = r.get("success_pi", str)
    if success not in pis:
        raise r.error("success_pi", f"'{success}' is not one of the protocol's pis")
    group_by = _strings(r, "group_by", [])
    for i, g in enumerate(group_by):
        if g not in variables:
            raise r.error(f"group_by[{i}]", f"'{g}' is not a controlled variable")
    min_successes = parse_min_successes(r.get("min_successes", (int, str), "all"),
                                        lambda message: r.error("min_successes", message))
    return Scoring(
        variable=variable,
        harder=harder,
        success_pi=success,
        min_successes=min_successes,
        unit=str(r.get("unit", (str, int, float))),
        rule=rule,
        group_by=group_by,
    )


def parse_min_successes(value, error) -> int | None:
    """``all`` -> None (every run of a level must succeed), an int >= 1 -> itself; otherwise the
    ``InputError`` made by ``error(message)``."""
    if value == "all":
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise error(f"expected 'all' or an integer >= 1, got {value!r}")
    return value


def parse_protocol(data, file: Path) -> Protocol:
    """Validate a parsed protocol document; InputError names ``file`` and the offending key."""
    if not isinstance(data, dict):
        raise InputError("a protocol file must hold a mapping", file=file)
    r = _Reader(file, data)
    variables = tuple(_variable(v) for v in r.items("controlled_variables"))
    pis = tuple(_pi(p) for p in r.items("pis"))
    names = [p.name for p in pis]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise r.error("pis", f"duplicate PI names {duplicates}")
    files = r.sub("input_files", r.get("input_files", dict))
    repetitions = r.get("repetitions", int)
    scoring = _scoring(r.sub("scoring", r.get("scoring", dict)), {v.name for v in variables}, set(names))
    if scoring.min_successes is not None and scoring.min_successes > repetitions:
        raise r.error("scoring.min_successes", f"exceeds repetitions ({repetitions})")
    plot = _strings(r, "plot", [])
    for i, name in enumerate(plot):
        if name not in names:
            raise r.error(f"plot[{i}]", f"'{name}' is not one of the protocol's pis")
    algos = tuple(PIAlgo(name=a.get("name", str), description=a.get("description", str, ""))
                  for a in r.items("pi_algo"))
    return Protocol(
        id=r.get("id", str),
        name=r.get("name", str),
        description=r.get("description", str),
        controlled_variables=variables,
        repetitions=repetitions,
        testbed=r.get("testbed", dict),
        required_files=_strings(files, "required"),
        optional_files=_strings(files, "optional", []),
        pi_algo=algos,
        pis=pis,
        scoring=scoring,
        plot=plot,
        reference=r.get("reference", str, ""),
        aliases=_strings(r, "aliases", []),
        source=str(file),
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
        raise InputError(f"id '{protocol.id}' differs from the file name '{path.stem}'", file=path, key="id")
    return protocol


def list_protocols() -> list[Protocol]:
    """Every protocol in :func:`protocols_dir`, sorted by id."""
    return [load_protocol(p) for p in sorted(protocols_dir().glob("*.yaml"))]
