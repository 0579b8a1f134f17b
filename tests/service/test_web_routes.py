"""The pages without a browser: every empty state and error page says what to do next (with a
link to do it), and the Plotly bundle is served compressed and cacheable for good.

In-process app (FastAPI TestClient, SQLite, no job worker: uploaded runs stay queued).
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from importlib import metadata

import pytest
from helpers.api import CONDITION, TRIAL_FILES, create_experiment, make_settings, upload_robot
from helpers.auth import api_client
from helpers.data import STS_EXPERIMENT

from app.web.routes import PLOTLY_FILE


class Blocks(HTMLParser):
    """Text and links of the elements with a given class (``.empty``, ``.alert``), in page order."""

    def __init__(self, css_class: str):
        super().__init__()
        self.css_class, self.depth, self.blocks = css_class, 0, []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if self.depth:
            self.depth += 1
            if tag == "a":
                self.blocks[-1]["links"].append(attrs.get("href"))
        elif self.css_class in (attrs.get("class") or "").split():
            self.depth = 1
            self.blocks.append({"text": "", "links": []})

    def handle_endtag(self, tag):
        if self.depth:
            self.depth -= 1

    def handle_data(self, data):
        if self.depth:
            self.blocks[-1]["text"] += data


def blocks(html: str, css_class: str = "empty") -> list[dict]:
    parser = Blocks(css_class)
    parser.feed(html)
    return [
        {"text": re.sub(r"\s+", " ", b["text"]).strip(), "links": b["links"]} for b in parser.blocks
    ]


def page(client, path: str, status: int = 200) -> str:
    response = client.get(path)
    assert response.status_code == status, (path, response.text[:500])
    assert response.headers["content-type"].startswith("text/html")
    return response.text


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    settings = make_settings(tmp_path_factory.mktemp("web-empty"), None, job_backend="none")
    with api_client(settings) as c:
        yield c


def test_no_protocols_loaded(tmp_path):
    empty = tmp_path / "protocols"
    empty.mkdir()
    settings = make_settings(tmp_path, None, job_backend="none", protocols_dir=empty)
    with api_client(settings) as client:
        home, experiments = blocks(page(client, "/"))
        assert "No protocols are loaded" in home["text"] and "restart" in home["text"]
        assert experiments["text"].startswith("No experiments yet")
        upload_robot(client).raise_for_status()
        [new] = blocks(page(client, "/experiments/new"))
        assert "No protocol is loaded" in new["text"] and "protocols/" in new["text"]


def test_empty_service_pages_point_to_the_next_step(client):
    [experiments] = blocks(page(client, "/"))
    assert experiments["text"].startswith("No experiments yet")
    assert experiments["links"] == ["/robots", "/experiments/new"]
    [robots] = blocks(page(client, "/robots"))
    assert "No robot yet" in robots["text"] and "robot.yaml" in robots["text"]
    [new] = blocks(page(client, "/experiments/new"))
    assert "No robot is registered yet" in new["text"] and new["links"] == ["/robots"]
    [board] = blocks(page(client, "/protocols/sts_chair_height/leaderboard"))
    assert "No robot has an experiment under this protocol yet" in board["text"]
    assert board["links"] == ["/experiments/new?protocol_id=sts_chair_height"]


def test_experiment_without_runs_and_run_waiting_for_its_jobs(client):
    robot = upload_robot(client).json()
    experiment = create_experiment(client, robot["id"])
    [summary] = blocks(page(client, f"/experiments/{experiment['id']}"))
    assert summary["text"].startswith("No run yet. Upload the first run below")
    files = [
        ("files", (name, (STS_EXPERIMENT / "477_104" / name).read_bytes())) for name in TRIAL_FILES
    ]
    response = client.post(
        f"/api/v1/experiments/{experiment['id']}/runs", files=files, data=CONDITION
    )
    assert response.status_code == 201, response.text
    run = response.json()["id"]
    html = page(client, f"/runs/{run}")  # no worker here: the jobs stay queued
    assert "This page updates by itself while the jobs run." in html
    assert 'id="run-status" class="badge queued"' in html
    assert "plots-h" not in html and "pis-h" not in html  # no plot or PI table before results
    versioned = f'href="/static/plotly.min.js?v={metadata.version("plotly")}"'
    # preloaded once runs exist
    assert versioned in page(client, f"/experiments/{experiment['id']}")
    data = client.get(f"/runs/{run}/plot-data.json")
    assert data.status_code == 404 and "no per-frame metrics table" in data.json()["detail"]


@pytest.mark.parametrize("path, status, message", [
    ("/runs/999999", 404, "run 999999 does not exist"),
    ("/experiments/999999", 404, "experiment 999999 does not exist"),
    ("/robots/999999", 404, "robot 999999 does not exist"),
    ("/protocols/no_such_protocol/leaderboard", 404, "no_such_protocol"),
    ("/runs/abc", 422, "run_id 'abc'"),
    ("/experiments/new?robot_id=x", 422, "robot_id 'x'"),
])
def test_error_pages_say_what_went_wrong_and_where_to_go(client, path, status, message):
    html = page(client, path, status)
    [alert] = blocks(html, "alert")
    assert message in alert["text"], alert
    main = html.split('<main id="main"')[1].split("</main>")[0]
    # the ways on
    assert re.findall(r'href="([^"]+)"', main) == ["/", "/robots", "/experiments/new"]



def test_plotly_bundle_is_gzipped_and_cached_for_good(client):
    url = f"/static/plotly.min.js?v={metadata.version('plotly')}"
    plain = PLOTLY_FILE.read_bytes()
    packed = client.get(url, headers={"Accept-Encoding": "gzip"})
    assert packed.headers["content-encoding"] == "gzip"
    assert packed.headers["cache-control"] == "public, max-age=31536000, immutable"
    assert int(packed.headers["content-length"]) < len(plain) / 2
    assert packed.content == plain  # httpx decodes the gzip body: the bundle, byte for byte
    identity = client.get(url, headers={"Accept-Encoding": "identity"})
    assert "content-encoding" not in identity.headers and identity.content == plain
