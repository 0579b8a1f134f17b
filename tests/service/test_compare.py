"""Runs compared side by side: ``GET /api/v1/compare`` and the ``/compare`` page.

One real server on loopback (module scope, embedded worker) computes the PIs of three real runs
of two robots, two experiments per protocol kind and three protocols: the REEM-C sit-to-stand
trials 477_104 (P1) and 498_125 (P2), and the simulated push 10 N s (push recovery). The API is
checked against the stored PIs and per-frame tables of those runs (seat-off at t = 0, differences
equal to the differences of the stored values), the access rules against a member of another lab,
and the page in Chromium (runs picked on two experiment pages, overlays drawn, table shown).
"""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

import httpx
import numpy as np
import pytest
from helpers.api import upload_robot
from helpers.auth import bearer, make_member, make_token
from helpers.browser import accessibility_problems, low_contrast, new_page, shoot
from helpers.data import SAMPLE_DATA, STS_EXPERIMENT
from helpers.devserver import running_server

from app.services.compare import resample, time_grid

PUSH = SAMPLE_DATA / "generated" / "push_recovery" / "hyon"
KINEMATICS = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv")
STS_FILES = (*KINEMATICS, "chair_z_pre.csv", "condition.yaml")
PUSH_FILES = (*KINEMATICS, "ext_wrench.csv", "condition.yaml")


def test_time_grid_holds_zero_and_resample_interpolates_frames():
    grid = time_grid([(-1.23, 2.0), (-0.5, 3.01)], finest_step=0.01, points=100)
    assert 0.0 in grid and grid[0] <= -1.23 and grid[-1] >= 3.01 and len(grid) <= 100
    assert np.allclose(np.diff(grid), grid[1] - grid[0]) and grid[1] - grid[0] >= 0.01
    time = np.array([0.0, 0.1, 0.2, 0.3])
    values = np.array([[0.0, 1.0], [1.0, np.nan], [2.0, 3.0], [3.0, 4.0]])
    out = resample(time, values, np.array([-0.05, 0.0, 0.05, 0.1, 0.25, 0.3, 0.35]))
    np.testing.assert_allclose(out[:, 0], [np.nan, 0.0, 0.5, 1.0, 2.5, 3.0, np.nan])
    np.testing.assert_allclose(
        out[:, 1], [np.nan, 1.0, np.nan, np.nan, 3.5, 4.0, np.nan]
    )  # next to NaN: NaN


def upload(client: httpx.Client, experiment_id: int, folder: Path, names) -> int:
    with ExitStack() as stack:
        files = [("files", (n, stack.enter_context(open(folder / n, "rb")))) for n in names]
        response = client.post(f"/api/v1/experiments/{experiment_id}/runs", files=files)
    assert response.status_code == 201, response.text
    return response.json()["id"]


def experiment(client: httpx.Client, robot_id: int, protocol_id: str, name: str) -> int:
    response = client.post(
        "/api/v1/experiments", json={"protocol_id": protocol_id, "robot_id": robot_id, "name": name}
    )
    assert response.status_code == 201, response.text
    return response.json()["id"]


def wait_succeeded(client: httpx.Client, run_ids: list[int], timeout: float = 240.0) -> None:
    import time

    deadline = time.monotonic() + timeout
    while True:
        statuses = [client.get(f"/api/v1/runs/{r}").json()["status"] for r in run_ids]
        if all(s in ("succeeded", "failed") for s in statuses) or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    assert statuses == ["succeeded"] * len(run_ids), statuses


@pytest.fixture(scope="module")
def platform(tmp_path_factory):
    """``(base_url, client, ids)``: the local admin's client and the runs ``p1``, ``p2`` (robot
    reemc, published experiments) and ``push`` (robot of the simulator, unpublished).
    """
    with (
        running_server(tmp_path_factory.mktemp("compare-data")) as base,
        httpx.Client(base_url=base, timeout=60) as client,
    ):
        reemc = upload_robot(client).json()["id"]
        simulated = upload_robot(client, PUSH / "robot.yaml", PUSH / "reemc_identified.urdf")
        assert simulated.status_code == 201, simulated.text
        p1 = experiment(client, reemc, "sts_chair_height", "P1 compare")
        p2 = experiment(client, reemc, "sts_foot_position", "P2 compare")
        push = experiment(client, simulated.json()["id"], "push_recovery", "push compare")
        ids = {
            "p1": upload(client, p1, STS_EXPERIMENT / "477_104", STS_FILES),
            "p2": upload(client, p2, STS_EXPERIMENT / "498_125", STS_FILES),
            "push": upload(client, push, PUSH / "forward_10Ns", PUSH_FILES),
            "experiments": {"p1": p1, "p2": p2, "push": push},
        }
        assert client.patch(f"/api/v1/robots/{reemc}", json={"published": True}).status_code == 200
        for key in ("p1", "p2"):
            assert (
                client.patch(
                    f"/api/v1/experiments/{ids['experiments'][key]}", json={"published": True}
                ).status_code
                == 200
            )
        wait_succeeded(client, [ids["p1"], ids["p2"], ids["push"]])
        yield base, client, ids


def stored(client: httpx.Client, run_id: int) -> tuple[dict, dict]:
    """The run's stored PIs and its per-frame table (columns), as the API gives them."""
    pis = client.get(f"/api/v1/runs/{run_id}/results").json()["pis"]
    columns = client.get(f"/api/v1/runs/{run_id}/metrics").json()["columns"]
    return pis, {k: np.array([np.nan if v is None else v for v in c]) for k, c in columns.items()}


def test_seat_off_of_each_run_is_at_t_zero(platform):
    _, client, ids = platform
    response = client.get(
        "/api/v1/compare", params={"runs": f"{ids['p1']},{ids['p2']}", "align": "seat_off"}
    )
    assert response.status_code == 200, response.text
    body = response.json()
    time = np.array(body["time"])
    zero = int(np.flatnonzero(time == 0.0)[0])  # t = 0 is a grid point
    assert len(time) <= 600 and np.allclose(np.diff(time), body["time_step"])
    for run in body["runs"]:
        pis, columns = stored(client, run["run_id"])
        seat_off = pis["sts_seat_off_time"]["value"]
        assert run["event"] == {
            "name": "seat_off",
            "time": seat_off,
            "source": "PI sts_seat_off_time",
        }
        assert run["time_range"] == pytest.approx(
            [columns["time"][0] - seat_off, columns["time"][-1] - seat_off]
        )
        assert run["frames"] == len(columns["time"])
        for name in ("com_z", "zmp_x", "d_bos_zmp", "am_y"):
            # the value at t = 0 is the run's own value at its seat-off instant
            expected = np.interp(seat_off, columns["time"], columns[name])
            assert run["series"][name][zero] == pytest.approx(expected, abs=2e-6), name
            assert len(run["series"][name]) == len(time)
        # each run its own base of support: a closed convex polygon around its start CoP
        polygon = np.array(run["bos"][0]["polygon"])
        assert len(polygon) >= 4 and np.ptp(polygon[:, 0]) > 0.1
    units = body["units"]
    assert (units["time"], units["d_bos_zmp"], units["am_x"], units["com_vx"]) == (
        "s",
        "m",
        "1/s",
        "m/s",
    )


def test_pi_differences_are_the_differences_of_the_stored_pis(platform):
    _, client, ids = platform
    runs = [ids["p1"], ids["p2"]]
    body = client.get(
        "/api/v1/compare", params={"runs": ",".join(map(str, runs)), "reference": ids["p2"]}
    ).json()
    assert body["reference_run_id"] == ids["p2"]
    stored_pis = [stored(client, r)[0] for r in runs]
    rows = {row["name"]: row for row in body["pis"]}
    # the PIs of both protocols (P1 and P2 list the same sit-to-stand PIs), units shown
    assert rows["sts_duration"]["unit"] == "s" and rows["chair_max_load"]["unit"] == "N"
    for name in (
        "sts_duration",
        "sts_phase1_duration",
        "chair_max_load",
        "zmp_bos_distance_min_phase2",
    ):
        values = [p[name]["value"] for p in stored_pis]
        assert rows[name]["values"] == values
        assert rows[name]["differences"] == [pytest.approx(values[0] - values[1]), 0.0]
        assert rows[name]["relative"][0] == pytest.approx(
            100 * (values[0] - values[1]) / abs(values[1])
        )
    everything = client.get(
        "/api/v1/compare", params={"runs": ",".join(map(str, runs)), "pis": "all"}
    ).json()
    names = {row["name"] for row in everything["pis"]}
    assert "sts_seat_off_time" in names and len(names) > len(rows)


def test_runs_of_different_protocols_align_at_their_own_events(platform):
    _, client, ids = platform
    body = client.get(
        "/api/v1/compare", params={"runs": f"{ids['push']},{ids['p1']}", "points": 50}
    ).json()
    push, sts = body["runs"]
    assert push["event"] == {
        "name": "push",
        "time": 1.0,
        "source": "condition push_time",
    }  # condition.yaml
    assert sts["event"]["name"] == "seat_off" and push["protocol_id"] == "push_recovery"
    assert len(body["time"]) <= 50 and push["robot_id"] != sts["robot_id"]
    assert (
        body["pis"][0]["name"] == "push_recovered" and body["pis"][0]["values"][1] is None
    )  # not a PI of P1
    starts = client.get(
        "/api/v1/compare", params={"runs": f"{ids['push']},{ids['p1']}", "align": "start"}
    ).json()
    assert [r["event"]["time"] for r in starts["runs"]] == [
        r["time_range"][0] + r["event"]["time"] for r in body["runs"]
    ]
    refused = client.get(
        "/api/v1/compare", params={"runs": f"{ids['push']},{ids['p1']}", "align": "seat_off"}
    )
    assert (
        refused.status_code == 422
        and f"run {ids['push']} has no seat-off time" in refused.json()["detail"]
    )


@pytest.mark.parametrize(
    "params, message",
    [
        ({"runs": "1"}, "compare 2 to 12 runs, got 1"),
        ({"runs": "1,abc"}, "'abc' is not a run id"),
        ({"runs": "1,1"}, "run 1 is listed twice"),
        ({"runs": ",".join(str(i) for i in range(1, 14))}, "got 13"),
    ],
)
def test_bad_run_lists_are_422_naming_the_problem(platform, params, message):
    _, client, _ = platform
    response = client.get("/api/v1/compare", params=params)
    assert response.status_code == 422 and message in response.json()["detail"], response.text


def test_a_run_the_caller_may_not_read_is_a_404(platform):
    _, client, ids = platform
    member = make_member(client, "compare-other-lab")
    other = httpx.Client(
        base_url=str(client.base_url), headers=bearer(make_token(client, member["user_id"], "read"))
    )
    published = f"{ids['p1']},{ids['p2']}"
    assert other.get("/api/v1/compare", params={"runs": published}).status_code == 200
    hidden = other.get("/api/v1/compare", params={"runs": f"{ids['p1']},{ids['push']}"})
    assert (
        hidden.status_code == 404 and hidden.json()["detail"] == f"run {ids['push']} does not exist"
    )
    assert "push compare" not in hidden.text and "hyon" not in hidden.text
    missing = other.get("/api/v1/compare", params={"runs": f"{ids['p1']},999999"})
    assert missing.status_code == 404 and missing.json()["detail"] == "run 999999 does not exist"
    wrong_reference = client.get(
        "/api/v1/compare", params={"runs": published, "reference": ids["push"]}
    )
    assert (
        wrong_reference.status_code == 422
        and "not one of the compared runs" in wrong_reference.text
    )


def test_compare_page_picks_runs_on_two_experiments_and_draws_them(platform, browser):
    base, client, ids = platform
    page = new_page(browser, base)
    for key in ("p1", "p2"):
        page.goto(f"/experiments/{ids['experiments'][key]}")
        page.check(f"input.compare-pick[value='{ids[key]}']")
    assert "2 runs picked" in page.inner_text("#compare-count")
    page.click("#compare-link")
    page.wait_for_url(f"**/compare?runs={ids['p1']},{ids['p2']}")
    page.wait_for_selector("body[data-plots-ready='1']")
    plots = page.evaluate("pibench.plots")
    names = [t["name"] for t in plots["compare-bos"]]
    trajectories = [n for n in names if n.endswith((" CoM", " ZMP", " CoP"))]
    assert len(trajectories) == 6, names  # 3 quantities of 2 runs, over their own polygons
    assert sum("base of support" in n for n in names) >= 2
    assert [t["name"].split()[0] for t in plots["compare-dist"]] == [
        f"#{ids['p1']}",
        f"#{ids['p2']}",
    ]
    assert len(plots["compare-am"]) == 2 and all(t["points"] > 100 for t in plots["compare-am"])
    drawn = page.evaluate("document.getElementById('compare-dist').layout.shapes.map(s => s.x0)")
    assert drawn == [0]  # the event line at t = 0
    row = page.locator("#compare-table tbody tr[data-pi='sts_duration'] td")
    values = [
        p["sts_duration"]["value"]
        for p in (stored(client, ids["p1"])[0], stored(client, ids["p2"])[0])
    ]
    assert row.nth(0).inner_text() == "s"
    assert float(row.nth(3).get_attribute("data-value")) == pytest.approx(values[1] - values[0])
    assert accessibility_problems(page) == [] and low_contrast(page) == []
    shoot(page, "compare")
    # one quantity off: the overlay redraws with 2 traces fewer; another event: fetched again
    page.uncheck("input[name=point][value=com]")
    assert (
        len(
            [t for t in page.evaluate("pibench.plots['compare-bos']") if t["name"].endswith(" CoM")]
        )
        == 0
    )
    page.select_option("#compare-align", "start")
    page.wait_for_function(
        "() => document.body.dataset.plotsReady === '1' && location.search.includes('align=start')"
    )
    assert "first frame" in page.inner_text("#compare-runs-table")
    assert not page.js_errors, page.js_errors
    page.context.close()


def test_compare_page_says_why_a_comparison_fails(platform, browser):
    base, _, ids = platform
    page = new_page(browser, base)
    page.goto(f"/compare?runs={ids['p1']},999999")
    page.wait_for_selector("body[data-plots-ready='error']")
    assert "run 999999 does not exist" in page.inner_text("#compare-error")
    page.goto("/compare")
    assert "No runs chosen yet" in page.inner_text("main .empty")
    page.context.close()
