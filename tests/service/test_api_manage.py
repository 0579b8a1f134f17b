"""Managing results after upload (issue 15, item 3) over REST: rename and label robots and
experiments, robot versions (same files -> 409 with the robot's link, changed files -> its next
version), retracting a run with DELETE (kept for audit, out of the summary and the leaderboard),
unscored robots left unranked; hostile callers and bad names.

One module-wide service (SQLite, embedded worker): lab A uploads REEM-C and runs the real trial
477_104 at chair heights 100 % and 95 % (two successes: score 95), then retracts them.
"""

from __future__ import annotations

import pytest
from helpers.api import URDF, create_experiment, make_settings, upload_robot, upload_run, wait_run
from helpers.auth import api_client, lab_client, make_member, make_token, token_client
from helpers.data import STS_EXPERIMENT

TRIAL = STS_EXPERIMENT / "477_104"
BOARD = "/api/v1/protocols/sts_chair_height/leaderboard"
#: a URDF that differs from the bundled one by a comment only: the same model, changed files
CHANGED_URDF = URDF.read_bytes() + b"<!-- re-identified inertias -->\n"


def post_robot(client, urdf: bytes = URDF.read_bytes()):
    files = {
        "robot_yaml": ("robot.yaml", (STS_EXPERIMENT / "robot.yaml").read_bytes()),
        "urdf": (URDF.name, urdf),
    }
    return client.post("/api/v1/robots", files=files)


def two_levels(client, experiment_id: int) -> list[dict]:
    """The trial uploaded at chair heights 100 % and 95 % (it succeeds: score 95)."""
    runs = []
    for level in ("100", "95"):
        condition = {"chair_height_pct": level, "foot_position_pct": "25", "repetition": "1"}
        response = upload_run(client, experiment_id, TRIAL, condition=condition)
        assert response.status_code == 201, response.text
        runs.append(response.json())
    return [wait_run(client, run["id"], timeout=180) for run in runs]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("manage")
    settings = make_settings(
        tmp, f"sqlite:///{tmp / 'pibench.db'}", auth="tokens", workers=2, write_burst=10_000
    )
    with api_client(settings) as admin:
        member = make_member(admin, "lab-a")
        a = token_client(admin, make_token(admin, member["user_id"], "write"))
        robot = upload_robot(a)
        assert robot.status_code == 201, robot.text
        experiment = create_experiment(a, robot.json()["id"])
        runs = two_levels(a, experiment["id"])
        assert [r["status"] for r in runs] == ["succeeded", "succeeded"]
        yield {
            "admin": admin,
            "a": a,
            "b": lab_client(admin, "lab-b"),
            "a_read": token_client(admin, make_token(admin, member["user_id"], "read")),
            "anon": token_client(admin, None),
            "robot": robot.json(),
            "experiment": experiment,
            "runs": runs,
        }


def test_the_same_files_again_are_409_with_the_existing_robots_link(lab):
    robot = lab["robot"]
    assert (robot["version"], robot["lineage_id"], robot["label"]) == (1, robot["id"], None)
    again = upload_robot(lab["a"])
    assert again.status_code == 409, again.text
    error = again.json()["error"]
    assert (error["robot_id"], error["link"], error["api"]) == (
        robot["id"],
        f"/robots/{robot['id']}",
        f"/api/v1/robots/{robot['id']}",
    )
    assert f"robot {robot['id']}" in again.json()["detail"]
    names = [r["id"] for r in lab["a"].get("/api/v1/robots").json()["items"]]
    assert names.count(robot["id"]) == 1 and len(names) == 1  # nothing was stored
    # another lab cannot see lab A's unpublished robot: its copy is its own robot, version 1
    other = post_robot(lab["b"])
    assert other.status_code == 201 and other.json()["version"] == 1
    assert other.json()["lineage_id"] == other.json()["id"] != robot["id"]


def test_changed_files_under_the_same_name_are_the_next_version(lab):
    a, robot = lab["a"], lab["robot"]
    assert (
        a.patch(f"/api/v1/robots/{robot['id']}", json={"name": "REEM-C lab A"}).status_code == 200
    )
    second = post_robot(a, CHANGED_URDF)
    assert second.status_code == 201, second.text
    body = second.json()
    # the new version continues the lineage under the name the lab gave it
    assert (body["version"], body["lineage_id"], body["name"]) == (2, robot["id"], "REEM-C lab A")
    assert body["facts"]["mass_model"] == pytest.approx(robot["facts"]["mass_model"])
    assert post_robot(a, CHANGED_URDF).status_code == 409  # version 2's files again
    versions = a.get(f"/api/v1/robots/{body['id']}/versions").json()
    assert [(v["id"], v["version"]) for v in versions] == [(robot["id"], 1), (body["id"], 2)]
    assert lab["b"].get(f"/api/v1/robots/{body['id']}/versions").status_code == 404


def test_rename_and_label_are_audited_and_a_label_can_be_removed(lab):
    a, exp = lab["a"], f"/api/v1/experiments/{lab['experiment']['id']}"
    response = a.patch(exp, json={"name": "  P1 in the basement ", "label": "identified model"})
    assert response.status_code == 200, response.text
    assert (response.json()["name"], response.json()["label"]) == (
        "P1 in the basement",
        "identified model",
    )
    assert a.patch(exp, json={"label": ""}).json()["label"] is None
    assert a.get(exp).json()["name"] == "P1 in the basement"
    events = (
        lab["admin"]
        .get("/api/v1/admin/audit", params={"action": "experiment.update"})
        .json()["items"]
    )
    assert [e["detail"] for e in events][::-1] == [
        {
            "via": "token",
            "name": ["test", "P1 in the basement"],
            "label": [None, "identified model"],
        },
        {"via": "token", "label": ["identified model", None]},
    ]


@pytest.mark.parametrize(
    "body",
    [
        {"name": ""},
        {"name": "   "},
        {"name": "x" * 201},
        {"name": "two\nlines"},
        {"name": "bell\x07"},
        {"label": "tab\there"},
        {"label": "y" * 201},
        {"name": 5},
    ],
)
def test_bad_names_and_labels_are_422(lab, body):
    for path in (
        f"/api/v1/robots/{lab['robot']['id']}",
        f"/api/v1/experiments/{lab['experiment']['id']}",
    ):
        response = lab["a"].patch(path, json=body)
        assert response.status_code == 422, (path, body, response.text)
        assert response.json()["detail"][0]["loc"] == ["body", next(iter(body))], response.text


def test_other_labs_and_read_only_tokens_cannot_manage(lab):
    robot, experiment, run = lab["robot"]["id"], lab["experiment"]["id"], lab["runs"][0]["id"]
    writes = [
        ("PATCH", f"/api/v1/robots/{robot}", {"json": {"name": "mine"}}),
        ("PATCH", f"/api/v1/experiments/{experiment}", {"json": {"label": "mine"}}),
        ("DELETE", f"/api/v1/runs/{run}", {}),
    ]
    for method, path, body in writes:
        assert (
            lab["b"].request(method, path, **body).status_code == 404
        )  # unpublished: not even seen
        assert lab["a_read"].request(method, path, **body).status_code == 403
        assert lab["anon"].request(method, path, **body).status_code == 401
    assert lab["a"].patch(f"/api/v1/robots/{robot}", json={"published": True}).status_code == 200
    assert (
        lab["a"].patch(f"/api/v1/experiments/{experiment}", json={"published": True}).status_code
        == 200
    )
    for method, path, body in writes:  # published: readable by lab B, still not changeable
        assert lab["b"].request(method, path, **body).status_code == 403
    assert lab["a"].get(f"/api/v1/runs/{run}").json()["retracted_at"] is None
    assert lab["a"].get(f"/api/v1/robots/{robot}").json()["name"] == "REEM-C lab A"
    assert lab["a"].delete("/api/v1/runs/999999").status_code == 404


def test_delete_retracts_the_run_out_of_summary_and_leaderboard(lab):
    a, admin, experiment = lab["a"], lab["admin"], lab["experiment"]["id"]
    summary_path = f"/api/v1/experiments/{experiment}/summary"

    def board_entry() -> dict:
        return next(e for e in a.get(BOARD).json()["entries"] if e["experiment_id"] == experiment)

    summary = a.get(summary_path).json()
    assert summary["runs"] == {"succeeded": 2} and summary["score"]["value"] == 95
    assert (board_entry()["rank"], board_entry()["score"]) == (1, 95)

    at_100, at_95 = (run["id"] for run in lab["runs"])
    response = a.delete(f"/api/v1/runs/{at_95}", params={"reason": "chair slipped"})
    assert response.status_code == 200, response.text
    assert response.json()["retract_reason"] == "chair slipped" and response.json()["retracted_at"]
    assert a.delete(f"/api/v1/runs/{at_95}").status_code == 409  # already retracted
    summary = a.get(summary_path).json()
    assert summary["runs"] == {"succeeded": 1} and summary["score"]["value"] == 100
    assert [(c["level"], c["n_runs"]) for c in summary["conditions"]] == [(100, 1)]
    assert (board_entry()["rank"], board_entry()["score"]) == (1, 100)

    assert (
        a.delete(f"/api/v1/runs/{at_100}")
        .json()["retract_reason"]
        .startswith("deleted by its owner")
    )
    summary = a.get(summary_path).json()
    assert (summary["runs"], summary["conditions"], summary["score"]["value"]) == ({}, [], None)
    assert (board_entry()["rank"], board_entry()["score"]) == (None, None)  # unranked, still listed
    # kept for audit: fetchable by its lab and the admin, its results too, and logged
    for client in (a, admin):
        run = client.get(f"/api/v1/runs/{at_95}").json()
        assert run["retracted_at"] and run["status"] == "succeeded"
        assert (
            client.get(f"/api/v1/runs/{at_95}/results").json()["pis"]["sts_success"]["value"] == 1
        )
    events = admin.get("/api/v1/admin/audit", params={"action": "run.retract"}).json()["items"]
    assert [e["target_id"] for e in events] == [str(at_100), str(at_95)]
    assert events[1]["detail"] == {"via": "token", "reason": "chair slipped"}
    for run_id in (at_100, at_95):
        assert a.post(f"/api/v1/runs/{run_id}/restore").status_code == 200
    assert a.get(summary_path).json()["score"]["value"] == 95


def test_unscored_robots_are_listed_after_the_ranked_ones_without_a_rank(lab):
    a = lab["a"]
    lonely = create_experiment(a, lab["robot"]["id"])  # no run: no score
    version_2 = post_robot(a, CHANGED_URDF.replace(b"re-identified", b"third"))
    third = create_experiment(a, version_2.json()["id"])
    entries = a.get(BOARD).json()["entries"]
    ranked = [(e["rank"], e["robot_id"], e["score"]) for e in entries]
    assert ranked == [(1, lab["robot"]["id"], 95), (None, version_2.json()["id"], None)]
    assert lonely["id"] not in [
        e["experiment_id"] for e in entries
    ]  # the robot's best one is shown
    assert third["id"] in [e["experiment_id"] for e in entries]
