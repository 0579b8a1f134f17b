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
``ingest.compliance``). The file is validated by the pydantic model ``RobotYaml``
(``pi_algorithms.yaml_model``): an unknown key (a misspelt ``foot_left``) is an error naming it and
the closest known key. That joint and frame names exist is checked by ``model.RobotModel``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from pi_algorithms.errors import InputError
from pi_algorithms.geometry import rotation_from_normal, tangent_hint
from pi_algorithms.ingest.compliance import Compliance, ComplianceYaml, compliance_config
from pi_algorithms.ingest.contacts_config import ContactsConfig, ContactsYaml, contacts_config
from pi_algorithms.safe_yaml import load_yaml_mapping
from pi_algorithms.yaml_model import (
    Finite,
    Name,
    Names,
    Point3,
    Polygon,
    Positive,
    YamlModel,
    check_distinct,
    parse,
)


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


class ChairContactYaml(YamlModel):
    """robot.yaml ``chair_contact``."""

    frames: Names
    point: Point3


class HandContactYaml(YamlModel):
    """robot.yaml ``hand_contacts[i]`` (see ``HandContact``)."""

    frame: Name
    type: Literal["point", "rectangle"] = "point"
    point: Point3 | None = None
    normal: Point3 | None = None
    half_size: Annotated[list[Positive], Field(min_length=2, max_length=2)] | None = None
    friction: Positive | None = None


class RobotYaml(YamlModel):
    """robot.yaml as written (see the module docstring for the keys and their units)."""

    robotmodel: Name
    base_link: Annotated[list[Name], Field(min_length=6, max_length=6)]
    leg_length: Positive
    mass: Positive
    gravity: Point3
    foot_l: Name
    foot_r: Name
    sole_shape_l: Polygon
    sole_shape_r: Polygon
    sole_pos: Point3
    robotname: Name | None = None
    modelformat: str = "urdf"
    base_rotation_order: str = "zyx"
    knee_height: Positive | None = None
    torso_link: Name | None = None
    sole_frame_l: Name | None = None
    sole_frame_r: Name | None = None
    ft_sensor_height: Finite = 0.0
    bos_scale: Annotated[float, Field(gt=0, le=1)] | None = None
    bos_polygon_l: Polygon | None = None
    bos_polygon_r: Polygon | None = None
    friction: Positive | None = None
    sts_joints: Names | None = None
    chair_contact: ChairContactYaml | None = None
    hand_contacts: Annotated[list[HandContactYaml], Field(min_length=1)] | None = None
    contacts: ContactsYaml | None = None
    compliance: ComplianceYaml | None = None


REQUIRED_KEYS = tuple(name for name, field in RobotYaml.model_fields.items() if field.is_required())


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
    doc = parse(RobotYaml, load_yaml_mapping(path.read_text(encoding="utf-8"), path), path)
    if urdf_path is None:
        reference = model_reference(doc.robotmodel, path)
        urdf_path = path.parent.joinpath(*reference.parts)
        if not urdf_path.is_file():
            raise InputError(
                f"robot model {str(reference)!r} not found in robot.yaml's folder",
                file=path,
                key="robotmodel",
            )
    urdf_path = Path(urdf_path).resolve()
    order = doc.base_rotation_order.lower()
    if sorted(order) != ["x", "y", "z"]:
        raise InputError(
            f"must be a permutation of 'xyz', got {order!r}", file=path, key="base_rotation_order"
        )
    if doc.modelformat.lower() != "urdf":
        raise InputError(
            f"only 'urdf' models are read, got {doc.modelformat!r}", file=path, key="modelformat"
        )
    return RobotConfig(
        path=path,
        urdf_path=urdf_path,
        robotname=doc.robotname or urdf_path.stem,
        base_columns=tuple(doc.base_link),
        base_rotation_order=order,
        leg_length=doc.leg_length,
        mass=doc.mass,
        gravity=np.array(doc.gravity),
        foot_l=doc.foot_l,
        foot_r=doc.foot_r,
        sole_shape_l=np.array(doc.sole_shape_l),
        sole_shape_r=np.array(doc.sole_shape_r),
        sole_pos=np.array(doc.sole_pos),
        knee_height=doc.knee_height,
        torso_link=doc.torso_link,
        sole_frame_l=doc.sole_frame_l,
        sole_frame_r=doc.sole_frame_r,
        ft_sensor_height=doc.ft_sensor_height,
        bos_scale=doc.bos_scale,
        bos_polygon_l=_array(doc.bos_polygon_l),
        bos_polygon_r=_array(doc.bos_polygon_r),
        friction=doc.friction,
        sts_joints=check_distinct(doc.sts_joints, "sts_joints", path) if doc.sts_joints else None,
        chair_contact=_chair_contact(doc.chair_contact, path) if doc.chair_contact else None,
        hand_contacts=tuple(
            _hand_contact(spec, f"hand_contacts[{i}]", path)
            for i, spec in enumerate(doc.hand_contacts or ())
        ),
        contacts=contacts_config(doc.contacts) if doc.contacts else None,
        compliance=compliance_config(doc.compliance, path) if doc.compliance else None,
    )


def _array(points: list | None) -> np.ndarray | None:
    return None if points is None else np.array(points)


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


def _chair_contact(spec: ChairContactYaml, file: Path) -> ChairContact:
    return ChairContact(
        frames=check_distinct(spec.frames, "chair_contact.frames", file), point=np.array(spec.point)
    )


def _hand_contact(spec: HandContactYaml, key: str, file: Path) -> HandContact:
    if (spec.type == "rectangle") != (spec.half_size is not None):
        raise InputError(
            "required for a rectangle, not allowed for a point contact",
            file=file,
            key=f"{key}.half_size",
        )
    normal = np.array(spec.normal if spec.normal is not None else [0.0, 0.0, 1.0])
    if np.linalg.norm(normal) == 0:
        raise InputError("must not be zero", file=file, key=f"{key}.normal")
    return HandContact(
        frame=spec.frame,
        point=np.array(spec.point if spec.point is not None else [0.0] * 3),
        # frame_R_contact: z = the normal, x = the frame's x (else y) axis projected onto the plane
        rotation=rotation_from_normal(normal, tangent_hint(normal / np.linalg.norm(normal))),
        half_size=_array(spec.half_size),
        friction=spec.friction,
    )


