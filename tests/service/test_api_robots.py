"""Robot upload: the URDF is parsed safely (no DTD, no entities), checked with yourdfpy, and every
mesh it references must be uploaded (a file or a zip member, matched by base name).
"""

from __future__ import annotations

import hashlib
import io
import zipfile

import pytest
from helpers.api import URDF, make_settings
from helpers.auth import api_client
from helpers.data import STS_EXPERIMENT
from sqlalchemy import func, select

from app.db.models import Robot, StoredFile

ROBOT_YAML = (STS_EXPERIMENT / "robot.yaml").read_bytes()
URDF_BYTES = URDF.read_bytes()
VISUAL = b'<link name="base_link">'
#: the sample URDF with a visual mesh on base_link and a collision mesh on leg_left_1_link
MESHED = URDF_BYTES.replace(
    VISUAL,
    VISUAL + b'\n    <visual><geometry><mesh filename="package://reemc/meshes/'
    b'base_link.stl" scale="1 1 1"/></geometry></visual>',
    1,
).replace(
    b'<link name="leg_left_1_link">',
    b'<link name="leg_left_1_link">\n    <collision>'
    b'<geometry><mesh filename="meshes/leg_1.dae"/></geometry></collision>',
    1,
)
# the line of the inserted <mesh>
MESH_LINE = URDF_BYTES[:URDF_BYTES.index(VISUAL)].count(b"\n") + 2
STL = b"solid base\nendsolid base\n"
DAE = b"<COLLADA/>"


@pytest.fixture(scope="module")
def client(tmp_path_factory, db_url):
    settings = make_settings(tmp_path_factory.mktemp("robots"), db_url, job_backend="none")
    with api_client(settings) as c:
        yield c


def post(client, urdf: bytes, meshes=()):
    files = [("robot_yaml", ("robot.yaml", ROBOT_YAML)), ("urdf", ("reemc_identified.urdf", urdf)),
             *(("meshes", mesh) for mesh in meshes)]
    return client.post("/api/v1/robots", files=files)


def count(client, model) -> int:
    with client.app.state.runtime.sessions() as session:
        return session.scalar(select(func.count()).select_from(model))


def stored_names(client, robot_id: int) -> dict[str, str]:
    """``{logical name: storage key}`` of a robot's files."""
    with client.app.state.runtime.sessions() as session:
        return {f.name: f.file.storage_key for f in session.get(Robot, robot_id).files}


def test_meshes_as_files_are_stored_content_addressed(client):
    response = post(client, MESHED, [("base_link.stl", STL), ("leg_1.dae", DAE)])
    assert response.status_code == 201, response.text
    assert response.json()["facts"]["dof"] == 36
    files = stored_names(client, response.json()["id"])
    assert set(files) == {"robot.yaml", "reemc_identified.urdf", "base_link.stl", "leg_1.dae"}
    store = client.app.state.runtime.store
    assert store.read_bytes(files["base_link.stl"]) == STL
    sha = hashlib.sha256(STL).hexdigest()
    assert files["base_link.stl"] == f"objects/{sha[:2]}/{sha}"  # the client's name forms no path


def test_meshes_in_a_zip_match_by_base_name(client):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as archive:
        archive.writestr("reemc/meshes/base_link.stl", STL)
        archive.writestr("collision/leg_1.dae", DAE + b"<!-- zip -->")  # not the robot above
    response = post(client, MESHED, [("meshes.zip", buf.getvalue())])
    assert response.status_code == 201, response.text
    assert {"base_link.stl", "leg_1.dae"} <= set(stored_names(client, response.json()["id"]))


def test_a_missing_mesh_is_422_naming_mesh_line_and_element(client):
    before = (count(client, Robot), count(client, StoredFile))
    response = post(client, MESHED, [("leg_1.dae", DAE), ("other.stl", STL)])
    assert response.status_code == 422, response.text
    body = response.json()
    assert body["error"] | {"message": None} == {
        "message": None,
        "file": "reemc_identified.urdf",
        "row": MESH_LINE,
        "mesh": "base_link.stl",
        "key": "link[base_link]/visual/geometry/mesh",
        "field": "meshes",
    }
    assert "base_link.stl" in body["detail"] and f"line {MESH_LINE}" in body["detail"]
    assert (count(client, Robot), count(client, StoredFile)) == before


def test_without_meshes_the_meshed_urdf_is_refused(client):
    response = post(client, MESHED)
    assert response.status_code == 422 and response.json()["error"]["mesh"] == "base_link.stl"


@pytest.mark.parametrize(
    "urdf, message",
    [
        (
            b'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>\n'
            b'<robot name="x"><link name="a">&xxe;</link></robot>',
            "DOCTYPE",
        ),
        (
            b'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>\n'
            b'<robot name="&xxe;"><link name="a"/></robot>',
            "external entity",
        ),
        (
            b'<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b '
            b'"&a;&a;&a;&a;&a;&a;">'
            b'<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;">]>\n<robot name="x"><link '
            b'name="l">&c;</link></robot>',
            "DOCTYPE",
        ),
        (
            b'<?xml version="1.0"?>\n<!DOCTYPE robot SYSTEM "http://127.0.0.1:9/robot.dtd">\n'
            b'<robot name="x"><link name="a"/></robot>',
            "DOCTYPE",
        ),
        (b"<model name='x'><link name='a'/></model>", "root element must be <robot>"),
        (
            b"<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent "
            b"link='a'/></joint></robot>",
            "not a valid URDF model",
        ),
    ],
    ids=[
        "external-entity",
        "entity-in-attribute",
        "billion-laughs",
        "external-dtd",
        "not-robot",
        "joint-without-child",
    ],
)
def test_unsafe_or_invalid_urdf_is_422(client, urdf, message):
    before = count(client, Robot)
    response = post(client, urdf)
    assert response.status_code == 422, response.text
    body = response.json()
    assert message in body["detail"] and body["error"]["file"] == "reemc_identified.urdf"
    assert "root:" not in body["detail"]  # nothing of /etc/passwd leaks into the message
    assert count(client, Robot) == before
