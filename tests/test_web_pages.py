"""The web front end in a real headless Chromium against a real uvicorn server on loopback.

One browser journey, in order (module-scoped server and data dir): home empty state, robot upload
with a rejected robot.yaml first, experiment creation, a run rejected (unknown file flagged in the
browser, missing condition and a bad cell flagged by the server next to the field / file with its
row and column), the real REEM-C run uploaded by drag-and-drop, live status until the PIs are
stored, plots checked for data, summary, leaderboard. Screenshots go to docs/screenshots/.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import httpx
import pytest

from app.web.devserver import running_server
from conftest import REPO, STS_EXPERIMENT

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(240)]

SCREENSHOTS = REPO / "docs" / "screenshots"
TRIAL = STS_EXPERIMENT / "477_104"
RUN_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv", "chair_z_pre.csv")
TRIAL_FRAMES = sum(1 for _ in open(TRIAL / "pos.csv")) - 1
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium_path() -> str:
    path = os.environ.get("PIBENCH_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(path).exists():
        if os.environ.get("PIBENCH_REQUIRE_SERVICES"):
            pytest.fail(f"chromium not found at {path}")
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    return path


@pytest.fixture(scope="module")
def base_url(tmp_path_factory):
    with running_server(tmp_path_factory.mktemp("web-data")) as url:
        yield url


@pytest.fixture(scope="module")
def page(base_url):
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS)
        context = browser.new_context(base_url=base_url, viewport={"width": 1280, "height": 900})
        page = context.new_page()
        page.set_default_timeout(30_000)
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.js_errors = errors
        yield page
        browser.close()


def shoot(page, name: str) -> None:
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / f"{name}.png"), full_page=True)


def drop_files(page, selector: str, files: dict[str, str]) -> None:
    """Drag-and-drop ``{name: text}`` files onto the element, as a user dropping them does."""
    page.evaluate("""([selector, files]) => {
        const transfer = new DataTransfer();
        for (const [name, text] of Object.entries(files)) transfer.items.add(new File([text], name));
        const zone = document.querySelector(selector);
        zone.dispatchEvent(new DragEvent('dragover', {dataTransfer: transfer, bubbles: true}));
        zone.dispatchEvent(new DragEvent('drop', {dataTransfer: transfer, bubbles: true}));
    }""", [selector, files])


def test_home_shows_protocols_and_empty_state(page):
    page.goto("/")
    assert page.locator("h3", has_text="decreasing chair height").count() == 1
    assert "No experiments yet" in page.locator("#experiments-h + .empty").inner_text()
    shoot(page, "home-empty")


def test_robot_upload_shows_rejection_then_robot_page(page, tmp_path):
    broken = tmp_path / "robot.yaml"
    broken.write_text((STS_EXPERIMENT / "robot.yaml").read_text().replace("robotmodel:", "robot_model:"))
    page.goto("/robots")
    page.set_input_files("#robot_yaml", str(broken))
    page.set_input_files("#urdf", str(STS_EXPERIMENT / "reemc_identified.urdf"))
    page.click("button[type=submit]")
    message = page.locator("#robot_yaml ~ .file-error")
    message.wait_for()
    assert "robotmodel" in message.inner_text()
    assert page.get_attribute("#robot_yaml", "aria-invalid") == "true"
    shoot(page, "robot-upload-error")

    page.set_input_files("#robot_yaml", str(STS_EXPERIMENT / "robot.yaml"))
    page.click("button[type=submit]")
    page.wait_for_url(re.compile(r"/robots/\d+$"))
    facts = page.locator("dl.facts").inner_text()
    assert re.search(r"Mass, URDF \[kg\]\s+77\.6", facts), facts  # reemc_identified.urdf sums to 77.59998 kg
    tree = page.locator("img[alt^='Kinematic tree']")
    tree.scroll_into_view_if_needed()
    page.wait_for_function("img => img.complete && img.naturalWidth > 0", arg=tree.element_handle())
    shoot(page, "robot")


def test_experiment_creation(page):
    page.goto("/")
    page.click("text=New experiment >> nth=0")
    page.select_option("#protocol_id", "sts_chair_height")
    page.fill("#name", "REEM-C chair height, browser test")
    page.fill("#metadata", '{"lab": "test"}')
    shoot(page, "experiment-new")
    page.click("button[type=submit]")
    page.wait_for_url(re.compile(r"/experiments/\d+$"))
    assert "No run yet" in page.locator("#summary-h + .empty").inner_text()


def test_run_validation_error_is_shown_next_to_the_file(page):
    files = {name: (TRIAL / name).read_text() for name in RUN_FILES}
    lines = files["pos.csv"].splitlines()
    cells = lines[5].split(";")
    cells[8] = "abc"  # row 6 of pos.csv, column leg_left_2_joint
    lines[5] = ";".join(cells)
    files["pos.csv"] = "\n".join(lines) + "\n"
    files["notes.txt"] = "not a run file"
    drop_files(page, ".dropzone", files)
    page.wait_for_selector("#run-upload[data-checked='1']")
    client_side = page.locator('li[data-file="notes.txt"] .file-error')
    assert "not a file of the unified format" in client_side.inner_text()
    page.click('li[data-file="notes.txt"] button')
    page.wait_for_selector("#run-upload[data-checked='1']")
    assert page.locator("ul.files li.has-error").count() == 0  # the bad cell is for the server to find
    page.click("#run-upload button[type=submit]")  # without the chair height the protocol scores by
    missing = page.locator("#cond-chair_height_pct ~ .file-error")
    missing.wait_for()
    assert "chair_height_pct" in missing.inner_text()
    assert page.get_attribute("#cond-chair_height_pct", "aria-invalid") == "true"
    page.fill("#cond-chair_height_pct", "100")
    page.click("#run-upload button[type=submit]")
    marked = page.locator('li[data-file="pos.csv"] .file-error')
    marked.wait_for()
    text = marked.inner_text()
    assert "row 6" in text and "leg_left_2_joint" in text, text
    assert "rejected" in page.locator("#run-upload [role=alert]").inner_text()
    shoot(page, "run-upload-error")


def test_real_run_upload_status_results_and_plots(page):
    files = {name: (TRIAL / name).read_text() for name in RUN_FILES}
    page.reload()
    page.fill("#cond-chair_height_pct", "100")
    drop_files(page, ".dropzone", files)
    page.wait_for_selector("#run-upload[data-checked='1']")
    assert page.locator("ul.files li").count() == len(RUN_FILES)
    assert page.locator("ul.files li.has-error").count() == 0
    page.click("#run-upload button[type=submit]")
    page.wait_for_url(re.compile(r"/runs/\d+$"))
    assert page.inner_text("#run-status") in ("queued", "running")  # jobs take seconds
    assert "updates by itself" in page.inner_text("#live-note")
    polls = []
    page.on("request", lambda request: polls.append(request.url) if "/api/v1/runs/" in request.url else None)
    # the status badge updates by polling, then the page reloads with the results
    page.wait_for_selector("#run-status.succeeded, #run-status.failed", timeout=180_000)
    assert page.inner_text("#run-status") == "succeeded", page.inner_text("#jobs")
    assert polls, "the status was not polled"
    page.wait_for_selector("body[data-plots-ready='1']")
    plots = page.evaluate("pibench.plots")
    trajectories = {t["name"]: t["points"] for t in plots["plot-bos"]}
    for name in ("ZMP", "CoP", "capture point", "FPE"):
        assert trajectories[name] == TRIAL_FRAMES, plots
    assert trajectories["base of support at start (t = 0.00 s)"] >= 4  # a closed polygon
    assert {t["name"] for t in plots["plot-dist"]} == {"ZMP", "CoP", "capture point", "FPE"}
    assert all(t["points"] == TRIAL_FRAMES for t in plots["plot-dist"] + plots["plot-am"] + plots["plot-chair"])
    # Plotly really drew the lines: the rendered figure holds the same data
    drawn = page.evaluate("document.getElementById('plot-dist').data.map(t => t.y.filter(Number.isFinite).length)")
    assert min(drawn) > TRIAL_FRAMES // 2, drawn
    # the protocol's PIs with units, then every other PI; seat-off marked on the time plots
    duration = page.locator("#pi-table tbody tr", has_text="sts_duration").locator("td")
    assert float(duration.nth(1).inner_text()) > 1.0 and duration.nth(2).inner_text() == "s"
    shoot(page, "run-results")
    page.click("details.all-pis summary")
    seat_off = page.locator("#pi-table-all tbody tr", has_text="sts_seat_off_time").locator("td")
    assert seat_off.nth(2).inner_text() == "s"
    marked = page.evaluate("document.getElementById('plot-am').layout.shapes.map(s => s.x0)")
    assert marked == [pytest.approx(float(seat_off.nth(1).inner_text()), rel=1e-3)]
    assert not page.js_errors, page.js_errors


def test_summary_follows_new_runs_and_leaderboard(page, base_url):
    page.click("text=← REEM-C chair height, browser test")
    page.wait_for_selector("body[data-plots-ready='1']")
    assert page.inner_text("#score") not in ("…", "not available")
    assert page.locator("#levels tbody tr").count() == 1
    # a second trial arrives through the API: the page follows its status and refreshes the summary
    experiment = re.search(r"/experiments/(\d+)$", page.url).group(1)
    second = STS_EXPERIMENT / "498_125"
    response = httpx.post(f"{base_url}/api/v1/experiments/{experiment}/runs", timeout=60,
                          files=[("files", (n, (second / n).read_bytes())) for n in RUN_FILES],
                          data={"chair_height_pct": "105", "foot_position_pct": "25", "repetition": "1"})
    assert response.status_code == 201, response.text
    page.reload()
    page.evaluate("window.notReloaded = true")
    badge = f"tr[data-run='{response.json()['id']}'] .badge"
    assert page.inner_text(badge) in ("queued", "running")
    page.wait_for_function(f"document.querySelector(\"{badge}\").textContent === 'succeeded'", timeout=120_000)
    page.wait_for_function("document.querySelectorAll('#levels tbody tr').length === 2")
    assert page.evaluate("window.notReloaded")
    levels = [page.locator("#levels tbody tr").nth(i).locator("td").first.inner_text() for i in range(2)]
    assert levels == ["105", "100"]  # easiest level first (lower is harder)
    assert all(t["points"] == 2 for t in page.evaluate("pibench.plots['plot-levels']"))
    shoot(page, "experiment-summary")
    page.click("text=Sit-to-stand, decreasing chair height (P1)")
    page.wait_for_url(re.compile(r"/protocols/sts_chair_height/leaderboard$"))
    first = page.locator("#leaderboard tbody tr").first
    assert first.locator("td").nth(0).inner_text() == "1"
    assert first.locator("td").nth(1).inner_text() == "reemc"
    shoot(page, "leaderboard")
    page.goto("/")
    shoot(page, "home")


def test_unknown_ids_get_a_page_that_says_what_to_do(page):
    response = page.goto("/runs/999999")
    assert response.status == 404
    assert "run 999999 does not exist" in page.inner_text("main")
    assert page.locator("main a", has_text="create an experiment").count() == 1
