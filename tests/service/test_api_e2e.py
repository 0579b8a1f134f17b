"""End to end through the HTTP API (ASGI client, real app, real workers and PI programs):
upload the REEM-C robot and a real sit-to-stand run, wait for the jobs, and find exactly what
``pibench compute`` writes for the same files. Runs on SQLite and PostgreSQL.
"""

from __future__ import annotations

import csv
import io

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from helpers.api import (
    TRIAL_FILES,
    create_experiment,
    make_settings,
    upload_robot,
    upload_run,
    wait_run,
)
from helpers.auth import api_client
from helpers.data import STS_EXPERIMENT

from app.jobs.outputs import json_safe

TRIAL = STS_EXPERIMENT / "477_104"


def test_upload_run_results_equal_pibench_compute(tmp_path, db_url, computed):
    with api_client(make_settings(tmp_path, db_url)) as client:
        assert client.get("/api/v1/health").json()["status"] == "ok"
        robot = upload_robot(client)
        assert robot.status_code == 201, robot.text
        facts = robot.json()["facts"]
        assert facts["dof"] == 36 and facts["actuated_joints"] == 30
        assert facts["mass_model"] == pytest.approx(77.6, abs=1e-3)
        assert facts["mass_nominal"] == 77.5
        assert facts["foot_frames"] == {"left": "leg_left_6_link", "right": "leg_right_6_link"}

        experiment = create_experiment(client, robot.json()["id"])
        response = upload_run(client, experiment["id"], TRIAL)
        assert response.status_code == 201, response.text
        run = response.json()
        assert run["condition"] == {
            "chair_height_pct": 100,
            "foot_position_pct": 25,
            "repetition": 1,
        }
        assert [j["pi_program"] for j in run["jobs"]][0] == "balance"
        assert {f["name"] for f in run["inputs"]} == set(TRIAL_FILES)

        run = wait_run(client, run["id"])
        for brief in run["jobs"]:
            job = client.get(f"/api/v1/jobs/{brief['id']}").json()
            assert job["status"] == "succeeded", job
            assert job["exit_code"] == 0 and job["attempts"] == 1 and job["runner"] == "local", job
            assert job["program"].endswith(f"run_pi {job['pi_program']}")
            assert job["program_version"].startswith("pibench ")
            assert job["started_at"] <= job["finished_at"]
        assert run["status"] == "succeeded"

        results = client.get(f"/api/v1/runs/{run['id']}/results").json()
        assert results["status"] == "succeeded"
        expected = computed["pis"]
        assert len(expected) > 50
        assert results["by_program"]["balance"] == expected
        # sit_to_stand repeats the balance PIs (same pipeline, other code path) and wins the merge
        sts = results["by_program"]["sit_to_stand"]
        assert results["pis"]["sts_success"] == sts["sts_success"]
        assert results["pis"]["cwc_inside_pct"] == results["by_program"]["wrench_cone_margin"][
            "cwc_inside_pct"]
        for name, value in expected.items():
            assert results["pis"][name] == sts.get(name, value)
            if name in sts and value["type"] == "scalar" and value["value"] is not None:
                assert sts[name]["value"] == pytest.approx(value["value"], rel=1e-9, abs=1e-12)

        metrics_csv = client.get(f"/api/v1/runs/{run['id']}/metrics?format=csv")
        assert metrics_csv.status_code == 200 and metrics_csv.text == computed["metrics"]
        metrics = client.get(f"/api/v1/runs/{run['id']}/metrics").json()
        rows = list(csv.DictReader(io.StringIO(computed["metrics"])))
        assert metrics["frames"] == len(rows) == 774 and list(metrics["columns"]) == list(rows[0])
        for name, values in metrics["columns"].items():  # every cell: the CSV's float, NaN as null
            assert values == [None if r[name] == "nan" else float(r[name]) for r in rows], name
        assert any(None in values for values in metrics["columns"].values())  # the table has NaN
        assert client.get(f"/api/v1/runs/{run['id']}/metrics").json() == metrics  # cached
        parquet = client.get(f"/api/v1/runs/{run['id']}/metrics?format=parquet")
        assert parquet.status_code == 200
        assert parquet.headers["content-type"] == "application/vnd.apache.parquet"
        table = pq.read_table(io.BytesIO(parquet.content))
        assert table.column_names == list(metrics["columns"])
        for name, values in metrics["columns"].items():  # the same floats as the CSV and JSON
            assert [None if np.isnan(v) else v for v in table[name].to_numpy()] == values, name

        pos = client.get(f"/api/v1/runs/{run['id']}/files/pos.csv")
        assert pos.status_code == 200 and pos.content == (TRIAL / "pos.csv").read_bytes()
        raw = client.get(f"/api/v1/runs/{run['id']}/files/zmp_bos_distance_mean.yaml")
        assert raw.status_code == 200
        assert json_safe(yaml.safe_load(raw.text)) == results["pis"]["zmp_bos_distance_mean"]

        summary = client.get(f"/api/v1/experiments/{experiment['id']}/summary").json()
        assert summary["runs"] == {"succeeded": 1} and summary["complete"] is True
        assert [c["condition"]["chair_height_pct"] for c in summary["conditions"]] == [100.0]
        board = client.get("/api/v1/protocols/sts_chair_height/leaderboard").json()
        assert [e["robot_id"] for e in board["entries"]] == [robot.json()["id"]]
