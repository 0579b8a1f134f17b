"""``/api/v1/robots``: upload a robot (robot.yaml, URDF, meshes), list and read robots."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, File, Query, Request, UploadFile

from app.api.auth import ReaderDep, WriterDep
from app.api.deps import PageDep, RuntimeDep, SessionDep, upload_bytes
from app.db.models import Robot
from app.schemas.common import Page
from app.schemas.resources import OwnedUpdate, RobotOut, robot_out
from app.services import moderation, quotas
from app.services import robots as service
from app.services.access import readable, visible

router = APIRouter(prefix="/robots", tags=["robots"])


@router.post("", status_code=201, response_model=RobotOut)
def create_robot(request: Request, session: SessionDep, runtime: RuntimeDep, principal: WriterDep,
                 robot_yaml: Annotated[UploadFile, File(description="robot.yaml")],
                 urdf: Annotated[UploadFile, File(description="the URDF robot.yaml names")],
                 meshes: Annotated[list[UploadFile], File(description="mesh files or a zip")] = []):  # noqa: B006 (FastAPI copies defaults per request)
    """Upload a robot of the caller's lab (unpublished); answers with its facts (mass, DoF,
    joints, foot frames) as the PI core sees it. Files identical to a robot the caller may read:
    409 with that robot's id and link; changed files under a name the lab already uploaded: the
    next ``version`` of that robot (same ``lineage_id``).
    """
    quotas.check_upload(session, runtime.settings, principal.lab_id, upload_bytes(request, runtime),
                        is_run=False)
    robot = service.create_robot(session, runtime.store, runtime.settings, principal,
                                 (robot_yaml.filename, robot_yaml.file), (urdf.filename, urdf.file),
                                 [(m.filename, m.file) for m in meshes])
    return robot_out(robot)


@router.get("", response_model=Page[RobotOut])
def list_robots(session: SessionDep, page: PageDep, principal: ReaderDep,
                name: Annotated[str | None, Query()] = None):
    """The robots the caller may read: published ones and its lab's."""
    result = service.list_robots(session, page.limit, page.offset, name, visible(Robot, principal))
    return Page(items=[robot_out(r) for r in result.items], total=result.total,
                limit=result.limit, offset=result.offset)


@router.get("/{robot_id}", response_model=RobotOut)
def get_robot(robot_id: int, session: SessionDep, principal: ReaderDep):
    """One robot the caller may read: its facts and files."""
    return robot_out(readable(session, principal, Robot, robot_id, "robot"))


@router.patch("/{robot_id}", response_model=RobotOut)
def update_robot(robot_id: int, body: OwnedUpdate, session: SessionDep, principal: WriterDep):
    """Rename, label or (un)publish a robot of the caller's lab (any robot for an admin)."""
    return robot_out(moderation.update(session, principal, Robot, robot_id, "robot", body.name,
                                       body.published, body.label))


@router.get("/{robot_id}/versions", response_model=list[RobotOut])
def list_versions(robot_id: int, session: SessionDep, principal: ReaderDep):
    """Every version of the robot the caller may read (uploads of changed files under its name
    in its lab), version 1 first.
    """
    robot = readable(session, principal, Robot, robot_id, "robot")
    return [robot_out(r) for r in service.versions(session, robot, visible(Robot, principal))]
