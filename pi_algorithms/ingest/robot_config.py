"""``robot.yaml``: the robot description of the original EUROBENCH tool, validated.

Required keys: ``robotmodel`` (the URDF: a relative path inside robot.yaml's folder, usually a bare
file name beside it; absolute paths and ``..`` are refused, see ``model_reference``), ``base_link``
(the 6 base column names: translation x, y, z in m, then 3 Euler angles in rad in the order of
``base_rotation_order``), ``leg_length`` (m), ``mass`` (kg, used for normalisation), ``gravity``
(3 floats, m/s², world frame), ``foot_l``/``foot_r`` (a URDF joint name, meaning its child link,
or a frame name), ``sole_shape_l``/``sole_shape_r`` (>= 3 sole corners in the foot frame, m, in
order around the sole) and ``sole_pos`` (sole centre in the foot frame, m).

Optional: ``robotname`` (str), ``modelformat`` (``urdf``, the only format read),
``base_rotation_order`` (default ``zyx``: R = Rz(rz) Ry(ry) Rx(rx)), ``knee_height`` (m),
``torso_link`` (joint or frame name), ``sole_frame_l``/``sole_frame_r`` (frames whose axes express
the F/T wrenches, z up; default: the foot frame), ``ft_sensor_height`` (m above the sole, default
0), ``bos_scale`` (0 < s <= 1: the usable base of support is each sole polygon scaled about its
centre), ``bos_polygon_l``/``bos_polygon_r`` (explicit usable polygons, foot frame, like
``sole_shape``; a foot without one uses ``bos_scale`` or its sole), ``friction`` (friction-pyramid
coefficient μ > 0 of the contact wrench cone), ``sts_joints`` (joint names defining the sit-to-stand
events), ``chair_contact`` (``{frames: [frame, ...], point: [x, y, z]}``: the seat contact point, m,
in each frame, e.g. the thighs), ``hand_contacts`` (a list of point or rectangle contacts fixed to
URDF frames, see ``HandContact``), ``contacts`` (per-contact geometry and friction of the wrench
cone, see ``ingest.contacts_config``) and ``compliance`` (series-elastic joints and gains, see
``ingest.compliance``). Other keys are ignored. That joint and frame names exist is checked by
``model.RobotModel``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path, PurePosixPath

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.geometry import rotation_from_normal, tangent_hint
from pi_algorithms.ingest.compliance import Compliance, parse_compliance
from pi_algorithms.ingest.contacts_config import ContactsConfig, parse_contacts
from pi_algorithms.ingest.yaml_keys import KeyReader
from pi_algorithms.safe_yaml import load_yaml_mapping


@dataclass(frozen=True)
class ChairContact:
    """robot.yaml ``chair_contact``: the seat contact ``point`` (3,) m, the same in each of
    ``frames``.
    """

    frames: tuple[str, ...]
    point: np.ndarray


@dataclass(frozen=True)
class HandContact:
    """robot.yaml ``hand_contacts[i]``: a contact the environment may apply to a hand (a wall, a
    table).

    ``frame``: the URDF frame it is fixed to. ``rotation`` (3, 3): frame_R_contact, the contact
    frame's axes in ``frame``'s: z is the unit ``normal`` (the direction of the force the
    environment applies to the robot; default the frame's z), x the frame's x axis projected onto
    the contact plane (its y axis when x is along the normal). ``point`` (3,) m: the contact point
    or rectangle centre in ``frame``. ``half_size`` (2,) m: a rectangle's half length along the
    contact x and half width along y, None for a point contact. ``friction``: friction-pyramid
    coefficient, None for robot.yaml ``friction``.
    """

    frame: str
    point: np.ndarray
    rotation: np.ndarray
    half_size: np.ndarray | None
    friction: float | None


HAND_CONTACT_KEYS = {"frame", "type", "point", "normal", "half_size", "friction"}

REQUIRED_KEYS = ("robotmodel", "base_link", "leg_length", "mass", "gravity", "foot_l", "foot_r",
                 "sole_shape_l", "sole_shape_r", "sole_pos")


@dataclass(frozen=True)
class RobotConfig:
    """Validated robot.yaml. Lengths in m, mass in kg, gravity in m/s² (world frame, z up)."""

    path: Path
    urdf_path: Path
    robotname: str
    base_columns: tuple[str, ...]
    base_rotation_order: str
    leg_length: float
    mass: float
    gravity: np.ndarray
    foot_l: str
    foot_r: str
    sole_shape_l: np.ndarray
    sole_shape_r: np.ndarray
    sole_pos: np.ndarray
    knee_height: float | None = None
    torso_link: str | None = None
    sole_frame_l: str | None = None
    sole_frame_r: str | None = None
    ft_sensor_height: float = 0.0
    bos_scale: float | None = None
    bos_polygon_l: np.ndarray | None = None
    bos_polygon_r: np.ndarray | None = None
    friction: float | None = None
    sts_joints: tuple[str, ...] | None = None
    chair_contact: ChairContact | None = None
    hand_contacts: tuple[HandContact, ...] = ()
    contacts: ContactsConfig | None = None
    compliance: Compliance | None = None


def load_robot_config(path: str | Path, urdf_path: str | Path | None = None) -> RobotConfig:
    """Read and validate ``robot.yaml``; every problem is an ``InputError`` naming the key.

    ``urdf_path`` (optional) replaces the ``robotmodel`` file (e.g. a URDF given to ``run_pi``).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", file=path)
    doc = load_yaml_mapping(path.read_text(encoding="utf-8"), path)
    for key in REQUIRED_KEYS:
        if key not in doc:
            raise InputError("required key missing", file=path, key=key)
    get = KeyReader(path, doc)
    if urdf_path is None:
        reference = model_reference(get.string("robotmodel"), path)
        urdf_path = path.parent.joinpath(*reference.parts)
        if not urdf_path.is_file():
            raise InputError(
                f"robot model {str(reference)!r} not found in robot.yaml's folder",
                file=path,
                key="robotmodel",
            )
    urdf_path = Path(urdf_path).resolve()
    order = str(doc.get("base_rotation_order", "zyx")).lower()
    if sorted(order) != ["x", "y", "z"]:
        raise InputError(f"must be a permutation of 'xyz', got {order!r}", file=path,
                         key="base_rotation_order")
    base = doc["base_link"]
    if not (isinstance(base, list) and len(base) == 6 and all(isinstance(b, str) for b in base)):
        raise InputError("must list the 6 base column names", file=path, key="base_link")
    bos_scale = get.number("bos_scale") if "bos_scale" in doc else None
    if bos_scale is not None and not 0.0 < bos_scale <= 1.0:
        raise InputError("must be in (0, 1]", file=path, key="bos_scale")
    if str(doc.get("modelformat", "urdf")).lower() != "urdf":
        raise InputError(
            f"only 'urdf' models are read, got {doc['modelformat']!r}", file=path, key="modelformat"
        )
    return RobotConfig(
        path=path,
        urdf_path=urdf_path,
        robotname=get.string("robotname") if "robotname" in doc else urdf_path.stem,
        base_columns=tuple(base),
        base_rotation_order=order,
        leg_length=get.positive("leg_length"),
        mass=get.positive("mass"),
        gravity=get.points("gravity", shape=(3,)),
        foot_l=get.string("foot_l"),
        foot_r=get.string("foot_r"),
        sole_shape_l=get.points("sole_shape_l", shape=(-1, 3)),
        sole_shape_r=get.points("sole_shape_r", shape=(-1, 3)),
        sole_pos=get.points("sole_pos", shape=(3,)),
        knee_height=get.positive("knee_height") if "knee_height" in doc else None,
        torso_link=get.string("torso_link") if "torso_link" in doc else None,
        sole_frame_l=get.string("sole_frame_l") if "sole_frame_l" in doc else None,
        sole_frame_r=get.string("sole_frame_r") if "sole_frame_r" in doc else None,
        ft_sensor_height=get.number("ft_sensor_height") if "ft_sensor_height" in doc else 0.0,
        bos_scale=bos_scale,
        bos_polygon_l=get.points("bos_polygon_l", shape=(-1, 3))
        if "bos_polygon_l" in doc
        else None,
        bos_polygon_r=get.points("bos_polygon_r", shape=(-1, 3))
        if "bos_polygon_r" in doc
        else None,
        friction=get.positive("friction") if "friction" in doc else None,
        sts_joints=get.names("sts_joints") if "sts_joints" in doc else None,
        chair_contact=_chair_contact(get) if "chair_contact" in doc else None,
        hand_contacts=_hand_contacts(get) if "hand_contacts" in doc else (),
        contacts=parse_contacts(doc["contacts"], path) if "contacts" in doc else None,
        compliance=parse_compliance(doc["compliance"], path) if "compliance" in doc else None,
    )


def model_reference(robotmodel: str, file: str | Path | None) -> PurePosixPath:
    """robot.yaml ``robotmodel`` as a relative path inside robot.yaml's folder (``/`` separated).

    A robot file never names a place elsewhere on the machine that reads it: an absolute path, a
    drive, a backslash or a ``..`` component is an ``InputError`` (the same whether or not such a
    file exists). A local robot.yaml may name a URDF beside it or in a subfolder.
    """
    reference = PurePosixPath(robotmodel)
    if (
        "\\" in robotmodel
        or ":" in robotmodel
        or reference.is_absolute()
        or ".." in reference.parts
        or not reference.name
    ):
        raise InputError(
            f"must be a relative path inside robot.yaml's folder (no absolute path, drive, "
            f"backslash or '..'), got {robotmodel!r}",
            file=file,
            key="robotmodel",
        )
    return reference


def _chair_contact(get: KeyReader) -> ChairContact:
    spec = get.doc["chair_contact"]
    if not isinstance(spec, dict) or set(spec) != {"frames", "point"}:
        raise get.fail(
            "chair_contact", f"expected {{frames: [frame, ...], point: [x, y, z]}}, got {spec!r}"
        )
    sub = KeyReader(get.path, spec, prefix="chair_contact.")
    return ChairContact(frames=sub.names("frames"), point=sub.points("point", shape=(3,)))


def _hand_contacts(get: KeyReader) -> tuple[HandContact, ...]:
    specs = get.doc["hand_contacts"]
    if not isinstance(specs, list) or not specs:
        raise get.fail("hand_contacts", f"must be a non-empty list of contacts, got {specs!r}")
    return tuple(_hand_contact(get, spec, f"hand_contacts[{i}]") for i, spec in enumerate(specs))


def _hand_contact(get: KeyReader, spec, key: str) -> HandContact:
    if not isinstance(spec, dict) or "frame" not in spec or not set(spec) <= HAND_CONTACT_KEYS:
        raise get.fail(
            key,
            "expected a mapping with 'frame' and optional "
            f"{sorted(HAND_CONTACT_KEYS - {'frame'})}, "
            f"got {spec!r}",
        )
    sub = KeyReader(get.path, spec, prefix=f"{key}.")
    kind = spec.get("type", "point")
    if kind not in ("point", "rectangle"):
        raise sub.fail("type", f"must be 'point' or 'rectangle', got {kind!r}")
    if (kind == "rectangle") != ("half_size" in spec):
        raise sub.fail("half_size", "required for a rectangle, not allowed for a point contact")
    half_size = sub.points("half_size", shape=(2,)) if "half_size" in spec else None
    if half_size is not None and not np.all(half_size > 0):
        raise sub.fail("half_size", f"must be positive, got {spec['half_size']!r}")
    normal = sub.points("normal", shape=(3,)) if "normal" in spec else np.array([0.0, 0.0, 1.0])
    if np.linalg.norm(normal) == 0:
        raise sub.fail("normal", "must not be zero")
    return HandContact(
        frame=sub.string("frame"),
        point=sub.points("point", shape=(3,)) if "point" in spec else np.zeros(3),
        # frame_R_contact: z = the normal, x = the frame's x (else y) axis projected onto the plane
        rotation=rotation_from_normal(normal, tangent_hint(normal / np.linalg.norm(normal))),
        half_size=half_size,
        friction=sub.positive("friction") if "friction" in spec else None,
    )


