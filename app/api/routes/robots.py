from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, File, Query, UploadFile

from app.api.deps import PageDep, RuntimeDep, SessionDep
from app.schemas.common import Page
from app.schemas.resources import RobotOut, robot_out
from app.services import robots as service

router = APIRouter(prefix="/robots", tags=["robots"])


@router.post("", status_code=201, response_model=RobotOut)
def create_robot(session: SessionDep, runtime: RuntimeDep,
                 robot_yaml: Annotated[UploadFile, File(description="robot.yaml")],
                 urdf: Annotated[UploadFile, File(description="the URDF robot.yaml names")],
                 meshes: Annotated[list[UploadFile], File(description="mesh files or a zip")] = []):
    """Upload a robot; answers with its facts (mass, DoF, joints, foot frames) as the PI core sees it."""
    robot = service.create_robot(session, runtime.store, runtime.settings,
                                 (robot_yaml.filename, robot_yaml.file), (urdf.filename, urdf.file),
                                 [(m.filename, m.file) for m in meshes])
    return robot_out(robot)


@router.get("", response_model=Page[RobotOut])
def list_robots(session: SessionDep, page: PageDep, name: Annotated[str | None, Query()] = None):
    result = service.list_robots(session, page.limit, page.offset, name)
    return Page(items=[robot_out(r) for r in result.items], total=result.total,
                limit=result.limit, offset=result.offset)


@router.get("/{robot_id}", response_model=RobotOut)
def get_robot(robot_id: int, session: SessionDep):
    return robot_out(service.get_robot(session, robot_id))
