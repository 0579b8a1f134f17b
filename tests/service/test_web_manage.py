"""Managing and exporting on the pages (issue 15, items 3-5) in a real headless Chromium against a
real uvicorn server (local mode: the browser gets the local admin's page session and its CSRF
token): rename, label and publish a robot and an experiment, robot versions listed, retract and
restore a run, plot downloads as PNG and SVG (file signatures checked), the printable experiment
report (``page.pdf()``), the leaderboard's PI list and unranked robots, and the plot polish
(titles clear of the toolbar, the reversed level axis labelled, no ±1 axis).

Setup through the REST API (one run of the real trial 477_104 at 100 %, its jobs run by the
server's embedded worker); screenshots to docs/screenshots/ (``shoot``).
"""

from __future__ import annotations

import re
import time

import httpx
import pytest
from helpers.api import URDF, create_experiment, upload_robot, upload_run
from helpers.browser import accessibility_problems, new_page, shoot
from helpers.data import STS_EXPERIMENT
from helpers.devserver import running_server

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(300)]

TRIAL = STS_EXPERIMENT / "477_104"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The server, with REEM-C (version 1 and a changed version 2 without runs), an experiment
    with one succeeded run and one without runs on version 2.
    """
    with running_server(tmp_path_factory.mktemp("web-manage")) as url:
        client = httpx.Client(base_url=url, timeout=120)
        robot = upload_robot(client).json()
        files = {
            "robot_yaml": ("robot.yaml", (STS_EXPERIMENT / "robot.yaml").read_bytes()),
            "urdf": (URDF.name, URDF.read_bytes() + b"<!-- version 2 -->\n"),
        }
        second = client.post("/api/v1/robots", files=files).json()
        experiment = create_experiment(client, robot["id"])
        unscored = create_experiment(client, second["id"])
        run = upload_run(client, experiment["id"], TRIAL).json()
        deadline = time.monotonic() + 240
        while client.get(f"/api/v1/runs/{run['id']}").json()["status"] in ("queued", "running"):
            assert time.monotonic() < deadline, "the run's jobs did not finish"
            time.sleep(0.5)
        assert client.get(f"/api/v1/runs/{run['id']}").json()["status"] == "succeeded"
        yield {
            "url": url,
            "api": client,
            "robot": robot,
            "second": second,
            "experiment": experiment,
            "unscored": unscored,
            "run": run,
        }
        client.close()


@pytest.fixture(scope="module")
def page(browser, site):
    page = new_page(browser, site["url"])
    yield page
    assert page.js_errors == []
    page.context.close()


def test_robot_rename_label_publish_and_versions(page, site):
    robot, second = site["robot"], site["second"]
    # not waiting for the load event: the kinematic tree image takes ~20 s under heavy load
    page.goto(f"/robots/{robot['id']}", wait_until="domcontentloaded")
    assert accessibility_problems(page) == []
    versions = page.locator("#versions tbody tr")
    assert versions.count() == 2
    assert (
        versions.nth(0).inner_text().startswith("1")
        and "(this page)" in versions.nth(0).inner_text()
    )
    assert versions.nth(1).locator("a").get_attribute("href") == f"/robots/{second['id']}"
    page.fill("#manage-name", "REEM-C lab A")
    page.fill("#manage-label", "identified inertias")
    with page.expect_navigation(wait_until="domcontentloaded"):
        page.click("text=Save name and label")
    assert page.inner_text("h1").startswith("Robot REEM-C lab A")
    assert page.inner_text("#robot-label") == "identified inertias"
    with page.expect_navigation(wait_until="domcontentloaded"):
        page.click("text=Publish robot")
    assert page.inner_text("#publication") == "published"
    assert site["api"].get(f"/api/v1/robots/{robot['id']}").json()["published"] is True
    tree = page.locator("img[alt^='Kinematic tree']")
    page.wait_for_function("img => img.complete && img.naturalWidth > 0", arg=tree.element_handle(),
                           timeout=120_000)
    shoot(page, "robot-manage")
    page.fill("#manage-name", "   ")  # the server's 422, shown in the form
    page.click("text=Save name and label")
    alert = page.locator("form[data-manage] [role=alert]").first
    alert.wait_for()
    assert "422" in alert.inner_text() and "blank" in alert.inner_text()


def test_retract_and_restore_a_run(page, site):
    run, experiment = site["run"], site["experiment"]
    page.goto(f"/runs/{run['id']}")
    page.fill("#retract-reason", "chair slipped")
    with page.expect_navigation():
        page.click(f"text=Retract run #{run['id']}")
    assert "chair slipped" in page.inner_text("#retracted")
    assert site["api"].get(f"/api/v1/experiments/{experiment['id']}/summary").json()["runs"] == {}
    page.goto(f"/experiments/{experiment['id']}")
    assert page.locator(f"tr[data-run='{run['id']}'] .badge.retracted").count() == 1
    page.goto(f"/runs/{run['id']}")
    with page.expect_navigation():
        page.click(f"text=Restore run #{run['id']}")
    assert page.locator("#retracted").count() == 0
    assert site["api"].get(f"/api/v1/experiments/{experiment['id']}/summary").json()["runs"] == {
        "succeeded": 1
    }


def boxes_overlap(a: dict, b: dict) -> bool:
    return not (
        a["x"] + a["width"] <= b["x"]
        or b["x"] + b["width"] <= a["x"]
        or a["y"] + a["height"] <= b["y"]
        or b["y"] + b["height"] <= a["y"]
    )


def download(page, plot: str, title: str) -> tuple[bytes, str]:
    page.hover(f"#{plot}")
    with page.expect_download() as info:
        page.click(f"#{plot} .modebar-btn[data-title='{title}']")
    return open(info.value.path(), "rb").read(), info.value.suggested_filename


def test_run_plots_download_as_png_and_svg_and_titles_clear_the_toolbar(page, site):
    run = site["run"]
    page.goto(f"/runs/{run['id']}")
    page.wait_for_selector("body[data-plots-ready='1']")
    for plot in ("plot-bos", "plot-dist", "plot-am", "plot-chair"):
        page.hover(f"#{plot}")
        title = page.locator(f"#{plot} .gtitle").bounding_box()
        toolbar = page.locator(f"#{plot} .modebar").bounding_box()
        assert title and toolbar and not boxes_overlap(title, toolbar), (plot, title, toolbar)
    svg, name = download(page, "plot-dist", "Download plot as an SVG")
    assert svg.startswith(b"<svg") and b"Distance to the BoS" in svg and len(svg) > 20_000, svg[
        :200
    ]
    assert name == f"run-{run['id']}-dist.svg"
    png, name = download(page, "plot-bos", "Download plot as a PNG")
    assert (
        png.startswith(b"\x89PNG\r\n\x1a\n")
        and len(png) > 20_000
        and name == f"run-{run['id']}-bos.png"
    )
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    assert height == 2 * 440 and width > 600  # scale 2 of the drawn figure


def test_level_plot_axes_and_unranked_leaderboard_entries(page, site):
    page.goto(f"/experiments/{site['experiment']['id']}")
    page.wait_for_selector("body[data-plots-ready='1']")
    layout = page.evaluate("document.getElementById('plot-levels').layout")
    assert "reversed axis: lower is harder" in layout["xaxis"]["title"]["text"]
    assert layout["xaxis"]["range"] == pytest.approx(
        [110, 90]
    )  # one level, 100 %: ± 10 %, reversed
    low, high = layout["yaxis4"]["range"]  # zmp_bos_distance_min_phase2, a few cm: not ± 1 m
    value = (
        site["api"]
        .get(f"/api/v1/runs/{site['run']['id']}/results")
        .json()["pis"]["zmp_bos_distance_min_phase2"]["value"]
    )
    assert low < value < high and high - low == pytest.approx(0.2 * abs(value))
    assert "m]" in layout["yaxis4"]["title"]["text"]
    page.goto("/protocols/sts_chair_height/leaderboard")
    rows = page.locator("#leaderboard tbody tr")
    assert rows.count() == 2
    assert rows.nth(0).locator("td").nth(0).inner_text() == "1"
    assert rows.nth(1).locator("td").nth(0).inner_text() == "—"  # no level passed: unranked, last
    assert f"experiment #{site['unscored']['id']}" in rows.nth(1).inner_text()
    items = rows.nth(0).locator("ul.pi-stats li")
    assert items.count() >= 10 and ";" not in rows.nth(0).inner_text()
    item = items.filter(has_text="zmp_bos_distance_mean_phase1").inner_text()
    assert re.search(r"zmp_bos_distance_mean_phase1 = -?[\d.]+(e-?\d+)?( ± \S+)? m\b", item), item
    shoot(page, "leaderboard-unranked")


def test_experiment_report_is_one_printable_page(page, site):
    experiment, run = site["experiment"], site["run"]
    page.goto(f"/experiments/{experiment['id']}")
    page.click("text=report (all plots and PI tables")
    page.wait_for_url(re.compile(rf"/experiments/{experiment['id']}/report$"))
    page.wait_for_selector("body[data-plots-ready='1']")
    plots = page.evaluate("pibench.plots")
    assert set(plots) == {
        "report-plot-levels",
        *(f"run-{run['id']}-plot-{k}" for k in ("bos", "dist", "am", "chair")),
    }
    assert page.locator("#report-aggregates tbody tr").count() == 14  # every PI of the protocol
    assert page.locator(".report-pis tbody tr").count() == 14
    assert (
        "score" in page.inner_text("#score-h").lower()
        and page.inner_text("#report-score") == "100 % knee height"
    )
    shoot(page, "experiment-report")
    pdf = page.pdf(format="A4", print_background=True)
    assert pdf.startswith(b"%PDF-") and len(pdf) > 50_000
    pages = len(re.findall(rb"/Type\s*/Page[^s]", pdf))
    assert 2 <= pages <= 12, pages  # the run on a page of its own; no plot cut into strips
