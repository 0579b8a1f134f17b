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
notes say which geometry and friction each contact used. Unknown keys are an ``InputError`` naming
them (``contacts.<entry>.<key>``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.yaml_keys import KeyReader

#: entry -> the keys it may have (``friction`` is required in each)
ENTRY_KEYS = {"foot_l": ("polygon", "friction"), "foot_r": ("polygon", "friction"),
              "chair": ("friction",), "hands": ("friction",)}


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
    if not isinstance(raw, dict) or not raw:
        raise InputError(
            f"expected a mapping of contacts ({', '.join(ENTRY_KEYS)}), got {raw!r}",
            file=file,
            key="contacts",
        )
    top = KeyReader(file, raw, prefix="contacts.")
    entries = {}
    for name, spec in raw.items():
        if name not in ENTRY_KEYS:
            raise top.fail(str(name), f"unknown contact (known: {', '.join(ENTRY_KEYS)})")
        if not isinstance(spec, dict):
            raise top.fail(
                name, f"expected a mapping with {' and '.join(ENTRY_KEYS[name])}, got {spec!r}"
            )
        get = KeyReader(file, spec, prefix=f"contacts.{name}.")
        unknown = sorted(set(spec) - set(ENTRY_KEYS[name]), key=str)
        if unknown:
            raise get.fail(str(unknown[0]), f"unknown key (known: {', '.join(ENTRY_KEYS[name])})")
        if "friction" not in spec:
            raise get.fail("friction", "missing required key")
        polygon = get.points("polygon", shape=(-1, 3)) if "polygon" in spec else None
        entries[name] = DeclaredContact(friction=get.positive("friction"), polygon=polygon)
    return ContactsConfig(**entries)
