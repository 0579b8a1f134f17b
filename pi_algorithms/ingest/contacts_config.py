"""robot.yaml ``contacts:``: the contact geometry and friction the wrench-cone margin uses, per
contact.

For example::

    contacts:
      # polygon in the foot frame (like sole_shape_l), m
      foot_l: {polygon: [[x, y, z], ...], friction: 1.0}
      foot_r: {polygon: [[x, y, z], ...], friction: 1.0}
      chair:  {friction: 0.5}   # optional: the seat contacts (chair_contact)
      hands:  {friction: 1.0}   # optional: the declared hand_contacts

Every entry is optional and needs ``friction`` (friction-pyramid coefficient mu > 0); a foot's
``polygon`` (>= 3 corners in order around it, like ``sole_shape_*``) is optional too. What an entry
leaves out keeps the behaviour without ``contacts`` (``stability.contacts``: the usable base of
support ``bos_polygon_*``/``bos_scale``, robot.yaml ``friction`` or its default), and the cone's
notes say which geometry and friction each contact used. The section is validated by the pydantic
model ``ContactsYaml`` (``pi_algorithms.yaml_model``): unknown keys are an ``InputError`` naming
them (``contacts.<entry>.<key>``) and the closest known one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pi_algorithms.yaml_model import Polygon, Positive, YamlModel, parse


class FrictionYaml(YamlModel):
    """A ``contacts`` entry without geometry (``chair``, ``hands``)."""

    friction: Positive


class FootContactYaml(FrictionYaml):
    """A foot's ``contacts`` entry: ``polygon`` in the foot frame, m (optional)."""

    polygon: Polygon | None = None


class ContactsYaml(YamlModel):
    """robot.yaml ``contacts:`` as written."""

    foot_l: FootContactYaml | None = None
    foot_r: FootContactYaml | None = None
    chair: FrictionYaml | None = None
    hands: FrictionYaml | None = None


@dataclass(frozen=True)
class DeclaredContact:
    """One ``contacts`` entry: ``friction`` mu, ``polygon`` (k, 3) m in the foot frame (feet only;
    None when not given).
    """

    friction: float
    polygon: np.ndarray | None = None


@dataclass(frozen=True)
class ContactsConfig:
    """Parsed ``contacts`` section: the declared entries, None where absent."""

    foot_l: DeclaredContact | None = None
    foot_r: DeclaredContact | None = None
    chair: DeclaredContact | None = None
    hands: DeclaredContact | None = None

    def foot(self, side: str) -> DeclaredContact | None:
        """The entry of foot ``side`` (``l`` or ``r``)."""
        return self.foot_l if side == "l" else self.foot_r


def parse_contacts(raw, file: str | Path | None = None) -> ContactsConfig:
    """Validate a robot.yaml ``contacts`` mapping; ``InputError`` names the key
    (``contacts.foot_l.friction``).
    """
    return contacts_config(parse(ContactsYaml, raw, file, prefix="contacts"))


def contacts_config(section: ContactsYaml) -> ContactsConfig:
    """The validated section as arrays."""

    def declared(entry: FrictionYaml | None) -> DeclaredContact | None:
        if entry is None:
            return None
        polygon = getattr(entry, "polygon", None)
        return DeclaredContact(entry.friction, None if polygon is None else np.array(polygon))

    return ContactsConfig(
        **{name: declared(getattr(section, name)) for name in ContactsYaml.model_fields}
    )
