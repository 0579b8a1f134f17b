"""Robots: upload (robot.yaml + URDF [+ meshes or a zip]), derived facts, queries."""

from __future__ import annotations

from typing import IO

from sqlalchemy import ColumnElement, select, true
from sqlalchemy.orm import Session

from app.core.config import Settings
from app.core.errors import Conflict, Invalid
from app.db.models import Robot, RobotFile, StoredFile
from app.services import audit, pi_core
from app.services.access import Principal, visible
from app.services.isolation import run_isolated
from app.services.lookup import get_or_not_found
from app.services.pagination import Page, paginate
from app.storage.files import register_blob
from app.storage.filestore import FileStore
from app.storage.names import safe_name
from app.storage.uploads import NamedBlob, store_uploads
from pi_algorithms.errors import InputError
from pi_algorithms.ingest.robot_config import model_reference
from pi_algorithms.safe_yaml import load_yaml_mapping

Upload = tuple[str | None, IO[bytes]]
ROBOT_YAML = "robot.yaml"


def _urdf_name(doc: dict) -> str:
    """The URDF's name inside the robot folder: the file name robot.yaml's ``robotmodel`` refers to
    (a relative path inside the robot's folder: the server never resolves it on its own disk).
    """
    model = doc.get("robotmodel")
    if not isinstance(model, str) or not model:
        raise Invalid("robot.yaml: required key missing", file=ROBOT_YAML, key="robotmodel")
    try:
        name = model_reference(model, ROBOT_YAML).name
    except InputError as exc:
        raise pi_core.invalid_from(exc) from None
    if not name.lower().endswith(".urdf"):
        raise Invalid(f"robot.yaml: robotmodel must name a .urdf file, got {model!r}",
                      file=ROBOT_YAML, key="robotmodel")
    return safe_name(name, field="robotmodel")


def create_robot(
    session: Session,
    store: FileStore,
    settings: Settings,
    owner: Principal,
    robot_yaml: Upload,
    urdf: Upload,
    extras: list[Upload],
    published: bool = False,
) -> Robot:
    """Store and validate a robot of ``owner``'s lab (safe URDF, its meshes uploaded); nothing is
    recorded, and no blob kept, unless the PI core loads it (checked in a parse worker).
    """
    with store.scratch() as scratch:
        yaml_blob = scratch.put(robot_yaml[1], settings.max_file_bytes, ROBOT_YAML)
        config = load_yaml_mapping(store.read_bytes(yaml_blob.key), ROBOT_YAML)
        urdf_name = _urdf_name(config)
        if not (urdf[0] or "").lower().endswith(".urdf"):
            raise Invalid(
                f"urdf: expected a .urdf file, got {urdf[0]!r}", field="urdf", file=urdf[0]
            )
        files = [NamedBlob(ROBOT_YAML, yaml_blob),
                 NamedBlob(urdf_name, scratch.put(urdf[1], settings.max_urdf_bytes, urdf_name))]
        files += store_uploads(
            scratch,
            extras,
            settings.max_file_bytes,
            settings.max_files_per_request,
            field="meshes",
            max_total_bytes=settings.max_request_bytes,
        )
        names = [f.name for f in files]
        if len(set(names)) != len(names):
            raise Invalid(
                "file names of robot.yaml, the URDF and the meshes must differ", field="meshes"
            )
        _refuse_same_files(session, owner, files)
        folder = scratch.folder("robot")
        store.materialize([(f.name, f.blob.key) for f in files[:2]], folder)
        facts = run_isolated(settings, "the robot", pi_core.check_robot, folder / ROBOT_YAML,
                             folder / urdf_name, names[2:], settings.max_urdf_links)
        files = [NamedBlob(f.name, scratch.promote(f.blob)) for f in files]
    previous = latest_version(session, owner.lab_id, facts["robotname"])
    robot = Robot(name=previous.name if previous else facts["robotname"], facts=facts,
                  config=config,
                  lab_id=owner.lab_id, published=published,
                  version=previous.version + 1 if previous else 1,
                  lineage_id=previous.lineage_id if previous else None)
    roles = {ROBOT_YAML: "robot_yaml", urdf_name: "urdf"}
    for item in files:
        robot.files.append(RobotFile(name=item.name, role=roles.get(item.name, "mesh"),
                                     file=register_blob(session, item.blob, item.name)))
    session.add(robot)
    session.flush()
    robot.lineage_id = robot.lineage_id or robot.id
    audit.record(session, owner, "robot.create", "robot", robot.id, name=robot.name,
                 version=robot.version, lineage_id=robot.lineage_id)
    session.commit()
    return robot


def file_signature(robot: Robot) -> frozenset[tuple[str, str]]:
    """What makes two uploads the same robot: its files' names and contents (sha256)."""
    return frozenset((f.name, f.file.sha256) for f in robot.files)


def _refuse_same_files(session: Session, owner: Principal, files: list[NamedBlob]) -> None:
    """409 naming the robot (its id and page) when one the owner may read has exactly these files:
    uploading a robot again never makes a second, indistinguishable copy of it.
    """
    wanted = frozenset((f.name, f.blob.sha256) for f in files)
    same_yaml = (select(Robot).join(RobotFile).join(StoredFile)
                 .where(RobotFile.role == "robot_yaml", StoredFile.sha256 == files[0].blob.sha256,
                        visible(Robot, owner)).order_by(Robot.id))
    for robot in session.scalars(same_yaml):
        if file_signature(robot) == wanted:
            raise Conflict(f"robot {robot.id} ({robot.name}, version {robot.version}) has exactly "
                           f"these files: use it, or change a file to upload a new version",
                           robot_id=robot.id, link=f"/robots/{robot.id}",
                           api=f"/api/v1/robots/{robot.id}")


def latest_version(session: Session, lab_id: int | None, robotname: str) -> Robot | None:
    """The newest version among the lab's robots whose robot.yaml names ``robotname`` (the
    lineage a changed upload under that name continues), None for a new name.
    """
    same_lab = Robot.lab_id == lab_id if lab_id is not None else Robot.lab_id.is_(None)
    candidates = session.scalars(select(Robot).where(same_lab).order_by(Robot.id.desc()))
    return next((r for r in candidates if r.facts.get("robotname") == robotname), None)


def versions(session: Session, robot: Robot,
             visible_to: ColumnElement[bool] = true()) -> list[Robot]:
    """Every version of the robot's lineage matching ``visible_to``, oldest first."""
    stmt = select(Robot).where(Robot.lineage_id == robot.lineage_id, visible_to)
    return list(session.scalars(stmt.order_by(Robot.version)))


def get_robot(session: Session, robot_id: int) -> Robot:
    """The robot ``robot_id``; ``NotFound`` otherwise."""
    return get_or_not_found(session, Robot, robot_id, "robot")


def list_robots(session: Session, limit: int, offset: int, name: str | None = None,
                visible: ColumnElement[bool] = true()) -> Page:
    """Robots matching ``visible`` (app.services.access.visible) and the name."""
    stmt = select(Robot).where(visible).order_by(Robot.id)
    if name:
        stmt = stmt.where(Robot.name == name)
    return paginate(session, stmt, limit, offset)


def robot_urdf_name(robot: Robot) -> str:
    """The name of the robot's URDF file in its folder."""
    return next(f.name for f in robot.files if f.role == "urdf")
