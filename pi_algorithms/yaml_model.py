"""pydantic models of the YAML input files (robot.yaml and its sections, protocols), and the
``InputError`` a validation failure becomes.

Every model forbids unknown keys and is strict (a number is never a string or a bool, a list is
never a mapping). The first problem is reported, naming the file and the key path (``contacts.
foot_l.friction``, ``pis[2].type``); an unknown key gets the closest known one
(``unknown key (did you mean 'foot_l'?)``). The command line and the API read the files through
the same models (the API answers 422 with the error's ``to_dict``). The YAML text itself is
parsed first by ``pi_algorithms.safe_yaml`` (size and nesting budgets).
"""

from __future__ import annotations

import difflib
import types
import typing
from pathlib import Path
from typing import Annotated, Any, TypeVar, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from pi_algorithms.errors import InputError

#: a finite number (an int is accepted), in the unit the key documents
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: a finite number > 0
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
#: a non-empty string (a joint, frame or file name)
Name = Annotated[str, Field(min_length=1)]
#: a non-empty list of names
Names = Annotated[list[Name], Field(min_length=1)]
#: [x, y, z], m
Point3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
#: >= 3 points [x, y, z] in order around a polygon, m
Polygon = Annotated[list[Point3], Field(min_length=3)]

_SHOWN_INPUT = 80  # characters of an offending value repeated in the message
M = TypeVar("M", bound="YamlModel")


class YamlModel(BaseModel):
    """A mapping of a YAML file: unknown keys are errors, values are not coerced."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def parse(model: type[M], data: Any, file: str | Path | None, prefix: str = "") -> M:
    """``data`` validated as ``model``; an ``InputError`` naming ``file`` and the key path
    (below ``prefix``, e.g. ``compliance``) otherwise.
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise _input_error(exc, model, file, prefix) from None


def _input_error(exc: ValidationError, model: type[YamlModel], file, prefix: str) -> InputError:
    """The first problem of ``exc``, an unknown key before any other (a misspelt required key is
    missing too); of the alternatives of a union, the one validated deepest.
    """
    errors = sorted(exc.errors(include_url=False), key=lambda e: e["type"] != "extra_forbidden")
    first = _fields(model, errors[0]["loc"])
    candidates = [e for e in errors if _fields(model, e["loc"])[: len(first)] == first]
    error = max(candidates, key=lambda e: len(_fields(model, e["loc"])))
    loc = _fields(model, error["loc"])
    key = _key_path(prefix, loc)
    kind = error["type"]
    if kind == "extra_forbidden":
        known = _known_keys(model, loc[:-1])
        close = difflib.get_close_matches(str(loc[-1]), known, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else f" (known: {', '.join(known)})"
        message = f"unknown key{hint}"
    elif kind == "missing":
        message = "required key missing"
    else:
        shown = repr(error["input"])
        shown = shown if len(shown) <= _SHOWN_INPUT else shown[:_SHOWN_INPUT] + "..."
        message = f"{error['msg'].removeprefix('Value error, ')}, got {shown}"
    return InputError(message, file=file, key=key or None)


def _fields(model: type[YamlModel], loc: tuple) -> tuple:
    """``loc`` without the union members' tags pydantic inserts (``'float'``, ``'list[...]'``):
    the keys and list indices of the document only.
    """
    out: list = []
    current: Any = model
    for part in loc:
        if isinstance(part, int):
            out.append(part)
            current = _item(current)
        elif _is_model(current) and part in current.model_fields:
            out.append(part)
            current = _unwrap(current.model_fields[part].annotation)
        elif _is_model(current) or current is None:  # an unknown key (extra_forbidden)
            out.append(part)
            current = None
    return tuple(out)


def _known_keys(model: type[YamlModel], loc: tuple) -> list[str]:
    """The keys the mapping at ``loc`` may have."""
    current: Any = model
    for part in loc:
        current = (
            _item(current)
            if isinstance(part, int)
            else _unwrap(current.model_fields[part].annotation)
        )
    return [name for name, field in current.model_fields.items() if not field.exclude]


def _key_path(prefix: str, loc: tuple) -> str:
    path = prefix
    for part in loc:
        path += f"[{part}]" if isinstance(part, int) else f"{'.' if path else ''}{part}"
    return path


def _is_model(kind: Any) -> bool:
    return isinstance(kind, type) and issubclass(kind, BaseModel)


def _unwrap(annotation: Any) -> Any:
    """The model (or list of models) inside ``Annotated``/``Optional``; else the annotation."""
    while typing.get_origin(annotation) is Annotated:
        annotation = typing.get_args(annotation)[0]
    if typing.get_origin(annotation) in (Union, types.UnionType):
        members = [_unwrap(a) for a in typing.get_args(annotation) if a is not type(None)]
        return next(
            (m for m in members if _is_model(m) or typing.get_origin(m) is list), members[0]
        )
    return annotation


def _item(annotation: Any) -> Any:
    """The element type of a list annotation (unwrapped); None for anything else."""
    annotation = _unwrap(annotation)
    if typing.get_origin(annotation) is list:
        return _unwrap(typing.get_args(annotation)[0])
    return None


def check_distinct(names: list[str], key: str, file: str | Path | None) -> tuple[str, ...]:
    """``names`` as a tuple; ``InputError`` at ``key[i]`` for the first name listed twice."""
    for i, name in enumerate(names):
        if name in names[:i]:
            raise InputError(
                f"must be a name listed once, got {name!r} again", file=file, key=f"{key}[{i}]"
            )
    return tuple(names)
