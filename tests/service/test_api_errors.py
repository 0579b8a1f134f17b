"""Bad input through the HTTP API: 4xx with a clear message (never 500) and no partial records.
Pagination, filters, conflicts and CSV export escaping. No workers run here (jobs stay queued).
"""

from __future__ import annotations

import io
import zipfile

import pytest
from helpers.api import (
    CONDITION,
    TRIAL_FILES,
    URDF,
    create_experiment,
    make_settings,
    upload_robot,
    upload_run,
)
from helpers.auth import api_client
from helpers.data import STS_EXPERIMENT
from sqlalchemy import func, select

from app.db.models import Job, Robot, Run, RunFile, StoredFile
from app.jobs.queue import JobOutcome

TRIAL = STS_EXPERIMENT / "477_104"


@pytest.fixture(scope="module")
def client(tmp_path_factory, db_url):
    settings = make_settings(
        tmp_path_factory.mktemp("errors"),
        db_url,
        job_backend="none",
        max_file_bytes=2_000_000,
        max_request_bytes=8_000_000,
    )
    with api_client(settings, raise_server_exceptions=True) as c:
        yield c


def counts(client) -> dict[str, int]:
    with client.app.state.runtime.sessions() as session:
        return {m.__tablename__: session.scalar(select(func.count()).select_from(m))
                for m in (Robot, Run, RunFile, StoredFile, Job)}


@pytest.fixture(scope="module")
def experiment(client) -> dict:
    robot = upload_robot(client)
    assert robot.status_code == 201, robot.text
    return create_experiment(client, robot.json()["id"])


def post_robot(client, yaml_bytes: bytes, urdf_bytes: bytes, urdf_name="reemc_identified.urdf",
               yaml_name="robot.yaml"):
    return client.post("/api/v1/robots", files={"robot_yaml": (yaml_name, yaml_bytes),
                                                 "urdf": (urdf_name, urdf_bytes)})


ROBOT_YAML = (STS_EXPERIMENT / "robot.yaml").read_bytes()
URDF_BYTES = URDF.read_bytes()


@pytest.mark.parametrize(
    "yaml_bytes, urdf_bytes, urdf_name, status, where",
    [
        (
            b"robotname: reemc\nmass: 77.5\n  bad: indent\n",
            URDF_BYTES,
            "reemc_identified.urdf",
            422,
            {"row": 3, "file": "robot.yaml"},
        ),
        (
            ROBOT_YAML.replace(b"leg_length: 0.85853", b"leg_length: -1"),
            URDF_BYTES,
            "reemc_identified.urdf",
            422,
            {"key": "leg_length"},
        ),
        (
            ROBOT_YAML.replace(b"mass: 77.5\n", b""),
            URDF_BYTES,
            "reemc_identified.urdf",
            422,
            {"key": "mass"},
        ),
        (
            ROBOT_YAML,
            b"<robot name='x'><link name=",
            "reemc_identified.urdf",
            422,
            {"file": "reemc_identified.urdf"},
        ),
        (ROBOT_YAML, URDF_BYTES, "reemc.txt", 422, {"field": "urdf"}),
        (
            ROBOT_YAML.replace(b"'leg_left_6_joint'", b"'no_such_joint'"),
            URDF_BYTES,
            "reemc_identified.urdf",
            422,
            {"key": "foot_l"},
        ),
        (  # the CLI's model: the misspelt key, its closest known one
            ROBOT_YAML.replace(b"\nfoot_l: ", b"\nfoot_left: "),
            URDF_BYTES,
            "reemc_identified.urdf",
            422,
            {
                "key": "foot_left",
                "file": "robot.yaml",
                "detail": "robot.yaml, key 'foot_left': unknown key (did you mean 'foot_l'?)",
            },
        ),
    ],
    ids=[
        "yaml-syntax",
        "negative-leg",
        "missing-mass",
        "broken-urdf",
        "urdf-extension",
        "bad-joint",
        "misspelt-key",
    ],
)
def test_bad_robot_is_422_and_leaves_nothing(
    client, yaml_bytes, urdf_bytes, urdf_name, status, where
):
    before = counts(client)
    response = post_robot(client, yaml_bytes, urdf_bytes, urdf_name)
    assert response.status_code == status, response.text
    body = response.json()
    assert body["detail"]
    for key, value in where.items():
        assert body["error"][key] == value, body
    assert counts(client) == before


def test_robot_form_errors(client):
    robots = client.get("/api/v1/robots").json()["total"]
    missing = client.post("/api/v1/robots", files={"robot_yaml": ("robot.yaml", ROBOT_YAML)})
    assert missing.status_code == 422 and "urdf" in missing.text
    changed = URDF_BYTES + b"<!-- another version -->\n"  # the fixture's files would be a 409
    path_like = post_robot(client, ROBOT_YAML, changed, yaml_name="../../etc/robot.yaml")
    # the robot.yaml name is fixed by the service; a path-like URDF name is refused
    assert path_like.status_code == 201, path_like.text
    bad_mesh = client.post("/api/v1/robots", files=[
        ("robot_yaml", ("robot.yaml", ROBOT_YAML)), ("urdf", ("r.urdf", URDF_BYTES)),
        ("meshes", ("../foot.stl", b"solid"))])
    assert bad_mesh.status_code == 422 and "not allowed" in bad_mesh.json()["detail"]
    assert client.get("/api/v1/robots").json()["total"] == robots + 1


def test_bad_run_uploads(client, experiment):
    eid = experiment["id"]
    before = counts(client)
    pos = (TRIAL / "pos.csv").read_text().splitlines()
    cells = pos[4].split(";")
    cells[3] = "abc"
    broken = "\n".join(pos[:4] + [";".join(cells)] + pos[5:]).encode()
    column = pos[0].split(";")[3]

    def post(files, data=CONDITION):
        return client.post(f"/api/v1/experiments/{eid}/runs", files=files, data=data)

    def trial(replace=None, drop=()):
        replace = replace or {}
        return [("files", (n, replace.get(n, (TRIAL / n).read_bytes()))) for n in TRIAL_FILES
                if n not in drop]

    malformed = post(trial({"pos.csv": broken}))
    assert malformed.status_code == 422, malformed.text
    err = malformed.json()["error"]
    assert (err["file"], err["row"], err["column"]) == ("pos.csv", 5, column)

    missing = post(trial(drop=("pos.csv",)))
    assert missing.status_code == 422 and missing.json()["error"]["file"] == "pos.csv"
    no_chair = post(trial(drop=("chair_z_pre.csv",)))
    assert no_chair.status_code == 422 and "chair" in no_chair.json()["detail"]
    wrong_type = post(trial() + [("files", ("notes.txt", b"hello"))])
    assert wrong_type.status_code == 422 and wrong_type.json()["error"]["file"] == "notes.txt"
    path_like = post([("files", ("../pos.csv", b"x"))])
    assert path_like.status_code == 422 and "not allowed" in path_like.json()["detail"]
    twice = post(trial() + [("files", ("pos.csv", (TRIAL / "pos.csv").read_bytes()))])
    assert twice.status_code == 422 and "twice" in twice.json()["detail"]
    no_condition = post(trial(), data={"repetition": "1"})
    assert (
        no_condition.status_code == 422
        and no_condition.json()["error"]["key"] == "chair_height_pct"
    )
    bad_zip = post([("files", ("run.zip", b"PK\x03\x04 not a zip"))])
    assert bad_zip.status_code == 422 and "zip" in bad_zip.json()["detail"]
    evil = io.BytesIO()
    with zipfile.ZipFile(evil, "w") as z:
        z.writestr("../../pos.csv", "x")
    assert post([("files", ("run.zip", evil.getvalue()))]).status_code == 422
    not_multipart = client.post(f"/api/v1/experiments/{eid}/runs", json={"files": []})
    assert not_multipart.status_code == 422
    assert post(trial(), data=CONDITION).status_code == 201  # the same files are fine
    after = counts(client)
    assert after["runs"] == before["runs"] + 1 and after["run_files"] == before["run_files"] + 7


def test_oversized_uploads_are_413(client, experiment):
    before = counts(client)
    big = b"0" * 2_100_000
    response = client.post(f"/api/v1/experiments/{experiment['id']}/runs",
                           files=[("files", ("pos.csv", big))], data=CONDITION)
    assert response.status_code == 413 and "limit" in response.json()["detail"]
    huge = client.post(f"/api/v1/experiments/{experiment['id']}/runs",
                       files=[("files", (f"f{i}.csv", big[:1_900_000])) for i in range(5)])
    assert huge.status_code == 413 and "exceeds" in huge.json()["detail"]
    bomb = io.BytesIO()
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("pos.csv", b"0" * 50_000_000)
    assert len(bomb.getvalue()) < 100_000
    zipped = client.post(f"/api/v1/experiments/{experiment['id']}/runs",
                         files=[("files", ("run.zip", bomb.getvalue()))], data=CONDITION)
    assert zipped.status_code == 413
    assert counts(client) == before


def test_zip_run_upload(client, experiment):
    archive = io.BytesIO()
    with zipfile.ZipFile(archive, "w") as z:
        for name in TRIAL_FILES:
            z.write(TRIAL / name, f"477_104/{name}")
        z.writestr("__MACOSX/._pos.csv", "junk")
    response = client.post(f"/api/v1/experiments/{experiment['id']}/runs",
                           files=[("files", ("trial.zip", archive.getvalue()))], data=CONDITION)
    assert response.status_code == 201, response.text
    run = response.json()
    assert sorted(f["name"] for f in run["inputs"]) == sorted(TRIAL_FILES)
    assert run["status"] == "queued"
    assert [j["pi_program"] for j in run["jobs"]] == [
        "balance",
        "sit_to_stand",
        "wrench_cone_margin",
    ]
    # the same blobs as a plain upload: content-addressed, stored once
    blobs = counts(client)["files"]
    again = upload_run(client, experiment["id"], TRIAL)
    assert again.status_code == 201
    assert counts(client)["files"] == blobs


def test_unknown_ids_are_404(client, experiment):
    for url in ("/api/v1/robots/999", "/api/v1/experiments/999", "/api/v1/runs/999",
                "/api/v1/runs/999/results", "/api/v1/runs/999/metrics", "/api/v1/jobs/999",
                "/api/v1/experiments/999/summary", "/api/v1/protocols/nope",
                "/api/v1/protocols/nope/leaderboard", "/api/v1/runs/999/files/pos.csv"):
        response = client.get(url)
        assert response.status_code == 404, url
        assert "does not exist" in response.json()["detail"]
    assert client.post("/api/v1/jobs/999/retry").status_code == 404
    assert client.post("/api/v1/experiments/999/runs", files=[("files", ("pos.csv", b"x"))],
                       data=CONDITION).status_code == 404
    bad_ref = client.post("/api/v1/experiments", json={"protocol_id": "sts_chair_height",
                                                       "robot_id": 999, "name": "x"})
    assert bad_ref.status_code == 422 and bad_ref.json()["error"]["field"] == "robot_id"
    assert client.get("/api/v1/robots/abc").status_code == 422
    run = upload_run(client, experiment["id"], TRIAL).json()
    assert client.get(f"/api/v1/runs/{run['id']}/files/nothere.csv").status_code == 404
    assert client.get(f"/api/v1/runs/{run['id']}/files/..%2Frobot.yaml").status_code in (404, 422)
    assert client.get(f"/api/v1/runs/{run['id']}/metrics").status_code == 404


def test_pagination_filters_and_job_conflicts(client, experiment):
    robot_id = experiment["robot_id"]
    created = [create_experiment(client, robot_id, "sts_foot_position")["id"] for _ in range(3)]
    total = client.get("/api/v1/experiments").json()["total"]
    page = client.get(f"/api/v1/experiments?limit=2&offset={total - 2}").json()
    assert (page["total"], page["limit"], page["offset"]) == (total, 2, total - 2)
    assert [e["id"] for e in page["items"]] == created[1:]
    assert client.get("/api/v1/experiments?protocol_id=sts_foot_position").json()["total"] == 3
    assert client.get(f"/api/v1/experiments?robot_id={robot_id}&protocol_id=sts_chair_height"
                      ).json()["items"][0]["id"] == experiment["id"]
    assert client.get("/api/v1/experiments?robot_id=999").json()["total"] == 0
    assert client.get("/api/v1/experiments?created_after=2999-01-01T00:00:00Z").json()["total"] == 0
    assert client.get("/api/v1/experiments?created_before=2999-01-01T00:00:00Z"
                      ).json()["total"] == total
    assert client.get("/api/v1/experiments?limit=0").status_code == 422
    protocols = client.get("/api/v1/protocols").json()
    assert {"sts_chair_height", "sts_foot_position"} <= {p["id"] for p in protocols["items"]}
    assert client.get("/api/v1/protocols/sts_chair_height").json()["pi_programs"] == [
        "sit_to_stand", "wrench_cone_margin"]

    run = upload_run(client, experiment["id"], TRIAL).json()
    job_id = run["jobs"][0]["id"]
    assert client.post(f"/api/v1/jobs/{job_id}/retry").status_code == 409
    cancelled = client.post(f"/api/v1/jobs/{job_id}/cancel")
    assert cancelled.status_code == 200 and cancelled.json()["status"] == "cancelled"
    assert client.post(f"/api/v1/jobs/{job_id}/cancel").status_code == 409
    retried = client.post(f"/api/v1/jobs/{job_id}/retry").json()
    assert retried["status"] == "queued" and retried["attempts"] == 0


def test_csv_export_escapes_formulas(client, experiment):
    run = upload_run(client, experiment["id"], TRIAL).json()
    queue = client.app.state.runtime.queue
    claim = queue.claim("test-worker", run["jobs"][0]["id"])
    outcome = JobOutcome("local", "test", None, 0, "", pis={
        "note": {"type": "string", "value": "=HYPERLINK(\"http://x\")"},
        "neg": {"type": "scalar", "value": -1.5, "unit": "m"},
        "vec": {"type": "vector", "value": [1.0, 2.0], "label": ["+a", "b"]}})
    assert queue.finish(claim, outcome)
    text = client.get(f"/api/v1/runs/{run['id']}/results?format=csv").text
    lines = text.splitlines()
    # the condition as columns with the protocol's units, not JSON in a cell
    assert lines[0] == ("run_id,chair_height_pct [% knee height],foot_position_pct [% knee height],"
                        "repetition,program,pi,type,unit,value")
    assert lines[1] == f'{run["id"]},100,25,1,balance,neg,scalar,m,-1.5'

    assert lines[2].endswith(",note,string,,\"'=HYPERLINK(\"\"http://x\"\")\"")
    assert lines[3].endswith("vec,vector,,\"[1.0,2.0]\"")
    exported = client.get(f"/api/v1/experiments/{experiment['id']}/results?format=csv").text
    assert exported == text
    table_url = f"/api/v1/experiments/{experiment['id']}/results?format=table"
    table = client.get(table_url).text.splitlines()
    assert table[0] == ("run_id,chair_height_pct [% knee height],foot_position_pct [% knee height],"
                        "repetition,neg [m],vec[+a],vec[b]")
    assert table[-1] == f'{run["id"]},100,25,1,-1.5,1.0,2.0'

    assert client.get(f"/api/v1/runs/{run['id']}/results").json()["pis"]["neg"]["value"] == -1.5


def test_short_file_upload_is_422_naming_it(client, experiment):
    """vel.csv cut to 299 of 774 rows (the core reader's rule): 422 naming the file and both spans,
    nothing stored.
    """
    before = counts(client)
    vel = (TRIAL / "vel.csv").read_text().splitlines()
    files = [
        (
            "files",
            (n, "\n".join(vel[:300]).encode() if n == "vel.csv" else (TRIAL / n).read_bytes()),
        )
        for n in TRIAL_FILES
    ]
    short = client.post(f"/api/v1/experiments/{experiment['id']}/runs", files=files, data=CONDITION)
    assert short.status_code == 422, short.text
    assert short.json()["error"]["file"] == "vel.csv"
    assert "(299 rows)" in short.json()["detail"] and "(774 rows)" in short.json()["detail"]
    assert counts(client) == before


def test_ext_wrench_upload_is_read_with_the_run(client, experiment):
    """ext_wrench.csv is a run input the service accepts (role ``ext_wrench``) and validates with
    the core reader: a frame the URDF lacks is a 422 naming the file, row and column, nothing
    stored; a valid one is stored with the run.
    """
    pos = (TRIAL / "pos.csv").read_text().splitlines()
    t0 = pos[1].split(";")[0]
    header = ("time;source;frame;force_x;force_y;force_z;torque_x;torque_y;torque_z;"
              "point_x;point_y;point_z")

    def post(frame):
        ext = f"{header}\n{t0};push;{frame};10;0;0;0;0;0;0;0;0\n".encode()
        files = [("files", (n, (TRIAL / n).read_bytes())) for n in TRIAL_FILES] + [
            ("files", ("ext_wrench.csv", ext))
        ]
        return client.post(
            f"/api/v1/experiments/{experiment['id']}/runs", files=files, data=CONDITION
        )

    before = counts(client)
    bad = post("no_such_link")
    assert bad.status_code == 422, bad.text
    assert (
        bad.json()["error"]["file"],
        bad.json()["error"]["row"],
        bad.json()["error"]["column"],
    ) == ("ext_wrench.csv", 2, "frame")
    assert counts(client) == before
    good = post("base_link")
    assert good.status_code == 201, good.text
    assert counts(client)["run_files"] == before["run_files"] + len(TRIAL_FILES) + 1
