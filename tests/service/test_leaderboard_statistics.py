"""The leaderboard with statistics across repetitions, on a real database: four robots with three
repetitions per level, stored as succeeded jobs with their PI values (the PI programs themselves
are tested elsewhere); ranks with ties, bootstrap intervals and sample SDs in the API and the page.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers.api import create_experiment, make_settings, upload_robot
from helpers.auth import api_client
from helpers.data import STS_EXPERIMENT

from app.db.models import Job, Result, Run
from pi_algorithms.protocol.statistics import bootstrap_interval

#: robot -> {chair height level: sts_success of its 3 repetitions} (P1: lower is harder)
LADDERS = {
    "robot-a": {120: [1, 1, 1], 115: [1, 1, 1], 110: [1, 1, 1]},  # 110, interval [110, 110]
    "robot-b": {
        120: [1, 1, 1],
        115: [1, 1, 1],
        110: [1, 1, 0],
    },  # 115, interval [110, 115]: tie with a
    "robot-c": {120: [1, 1, 1], 115: [0, 0, 0]},  # 120, clearly worse than a and b
    "robot-d": {120: [0, 0, 0]},  # no level passed: no rank
}
DURATIONS = [1.52, 1.61, 1.47]  # s, sts_duration of the 3 repetitions of every level


def store_runs(session, experiment_id: int, lab_id: int, ladder: dict) -> None:
    """Runs of the ladder with one succeeded ``sit_to_stand`` job holding their PI values."""
    for level, outcomes in ladder.items():
        for repetition, (ok, duration) in enumerate(zip(outcomes, DURATIONS, strict=True), start=1):
            run = Run(
                experiment_id=experiment_id,
                lab_id=lab_id,
                condition={
                    "chair_height_pct": level,
                    "foot_position_pct": 25,
                    "repetition": repetition,
                },
            )
            session.add(run)
            session.flush()
            job = Job(run_id=run.id, pi_program="sit_to_stand", status="succeeded", attempts=1)
            session.add(job)
            session.flush()
            for name, value in (("sts_success", float(ok)), ("sts_duration", duration)):
                session.add(
                    Result(
                        run_id=run.id,
                        job_id=job.id,
                        pi_program="sit_to_stand",
                        pi_name=name,
                        pi_type="scalar",
                        value={"type": "scalar", "value": value},
                    )
                )
    session.commit()


@pytest.fixture(scope="module")
def board(db_url, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("board")
    settings = make_settings(tmp, db_url, job_backend="none")
    robot_yaml = (STS_EXPERIMENT / "robot.yaml").read_text()
    with api_client(settings) as client:
        robots = {}
        for name, ladder in LADDERS.items():
            path = tmp / f"{name}.yaml"
            path.write_text(robot_yaml.replace("robotname: 'reemc'", f"robotname: '{name}'"))
            response = upload_robot(client, path)
            assert response.status_code == 201, response.text
            robots[name] = response.json()["id"]
            experiment = create_experiment(client, robots[name])
            with client.app.state.runtime.sessions() as session:
                store_runs(session, experiment["id"], experiment["lab_id"], ladder)
        yield client, robots


def test_leaderboard_ranks_ties_and_intervals(board):
    client, robots = board
    body = client.get("/api/v1/protocols/sts_chair_height/leaderboard").json()
    assert (
        body["statistics"]["resamples"] == 2000
        and body["statistics"]["method"] == "percentile bootstrap"
    )
    entries = {e["robot_id"]: e for e in body["entries"]}
    a, b, c, d = (entries[robots[n]] for n in LADDERS)
    assert (a["score"], b["score"], c["score"], d["score"]) == (110.0, 115.0, 120.0, None)
    assert a["statistics"]["ci"] == [110.0, 110.0] and b["statistics"]["ci"] == [110.0, 115.0]
    assert c["statistics"]["ci"] == [120.0, 120.0] and a["statistics"]["n"] == 3
    assert [(e["rank"], e["tie"]) for e in (a, b, c, d)] == [
        (1, True),
        (1, True),
        (3, False),
        (None, False),
    ]
    assert [e["robot_id"] for e in body["entries"]] == [
        robots[n] for n in LADDERS
    ]  # rank, then score
    # the PIs of the scored level: mean, sample SD, interval of the mean over its 3 repetitions
    duration = a["explained_by"]["pis"]["sts_duration"]
    assert duration["mean"] == pytest.approx(np.mean(DURATIONS))
    assert duration["sd"] == pytest.approx(np.std(DURATIONS, ddof=1))
    assert duration["ci"]["mean"] == pytest.approx(
        list(bootstrap_interval(np.array(DURATIONS), np.nanmean))
    )


def test_leaderboard_page_marks_ties_and_intervals(board):
    client, robots = board
    html = client.get("/protocols/sts_chair_height/leaderboard").text
    rows = {
        int(m.group(1)): m.group(2)
        for m in re.finditer(r'<tr data-robot="(\d+)">(.*?)</tr>', html, re.S)
    }
    assert "tie" in rows[robots["robot-a"]] and "tie" in rows[robots["robot-b"]]
    assert (
        "tie" not in rows[robots["robot-c"]]
        and "[110, 115] % knee height" in rows[robots["robot-b"]]
    )
    assert re.search(r'<td class="num"><span class="muted">—</span></td>', rows[robots["robot-d"]])
    assert "2000 resamples" in html
