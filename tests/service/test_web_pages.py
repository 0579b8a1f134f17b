"""The web front end in a real headless Chromium against a real uvicorn server on loopback.

One browser journey, in order (module-scoped server and data dir): home empty state, robot upload
with a rejected robot.yaml first, experiment creation, the run form by keyboard, a run rejected
(unknown file flagged in the browser, missing condition and a bad cell flagged by the server next
to the field / file with its row and column), the real REEM-C run uploaded by drag-and-drop, live
status until the PIs are stored, plots checked for data, a second trial dropped as one zip in a
second tab while the summary follows it, leaderboard. Then, on a server of its own, a run whose jobs
fail for real (a job timeout too small for the PI program) and the Retry button after a restart with
a normal timeout. Every form page is checked for accessible names of its controls. Screenshots go to
docs/screenshots/, with a frozen clock (``shoot``).
"""

from __future__ import annotations

import io
import re
import time
import zipfile
from pathlib import Path

import httpx
import pytest
from helpers.api import CONDITION, TRIAL_FILES, create_experiment, upload_robot
from helpers.browser import accessibility_problems, drop_files, low_contrast, new_page, shoot
from helpers.data import STS_EXPERIMENT
from helpers.devserver import running_server

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(240)]

TRIAL = STS_EXPERIMENT / "477_104"
SECOND_TRIAL = STS_EXPERIMENT / "498_125"
TRIAL_FRAMES = sum(1 for _ in open(TRIAL / "pos.csv")) - 1
SECOND_FRAMES = sum(1 for _ in open(SECOND_TRIAL / "pos.csv")) - 1


@pytest.fixture(scope="module")
def base_url(tmp_path_factory):
    with running_server(tmp_path_factory.mktemp("web-data")) as url:
        yield url


@pytest.fixture(scope="module")
def page(browser, base_url):
    page = new_page(browser, base_url)
    yield page
    page.context.close()


def run_zip(trial: Path) -> bytes:
    """The trial's run files as one zip of its folder, as a lab would send it."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name in TRIAL_FILES:
            archive.write(trial / name, f"{trial.name}/{name}")
    return buffer.getvalue()


def test_home_shows_protocols_and_empty_state(page):
    page.goto("/")
    assert page.locator("h3", has_text="decreasing chair height").count() == 1
    assert "No experiments yet" in page.locator("#experiments-h + .empty").inner_text()
    assert accessibility_problems(page) == []
    shoot(page, "home-empty")


def test_robot_upload_shows_rejection_then_robot_page(page, tmp_path):
    broken = tmp_path / "robot.yaml"
    broken.write_text(
        (STS_EXPERIMENT / "robot.yaml").read_text().replace("robotmodel:", "robot_model:")
    )
    page.goto("/robots")
    assert accessibility_problems(page) == []
    page.set_input_files("#robot_yaml", str(broken))
    page.set_input_files("#urdf", str(STS_EXPERIMENT / "reemc_identified.urdf"))
    page.click("button[type=submit]")
    message = page.locator("#robot_yaml ~ .file-error")
    message.wait_for()
    assert "robotmodel" in message.inner_text()
    assert page.get_attribute("#robot_yaml", "aria-invalid") == "true"
    assert low_contrast(page) == []
    shoot(page, "robot-upload-error")

    page.set_input_files("#robot_yaml", str(STS_EXPERIMENT / "robot.yaml"))
    page.click("button[type=submit]")
    # not the load event: the kinematic tree image takes ~20 s to render at load 16 (2 cores)
    page.wait_for_url(re.compile(r"/robots/\d+$"), wait_until="domcontentloaded")
    facts = page.locator("dl.facts").inner_text()
    # reemc_identified.urdf sums to 77.59998 kg
    assert re.search(r"Mass, URDF \[kg\]\s+77\.6", facts), facts
    tree = page.locator("img[alt^='Kinematic tree']")
    tree.scroll_into_view_if_needed()
    page.wait_for_function("img => img.complete && img.naturalWidth > 0", arg=tree.element_handle(),
                           timeout=120_000)
    files = page.locator("dl.facts dd").last
    assert files.evaluate("dd => dd.scrollWidth <= dd.clientWidth"), "file names overflow the card"
    shoot(page, "robot")


def test_experiment_creation(page):
    page.goto("/")
    page.click("text=New experiment >> nth=0")
    assert accessibility_problems(page) == []
    page.select_option("#protocol_id", "sts_chair_height")
    page.fill("#name", "REEM-C chair height, browser test")
    page.fill("#metadata", '{"lab": "test"}')
    shoot(page, "experiment-new")
    page.click("button[type=submit]")
    page.wait_for_url(re.compile(r"/experiments/\d+$"))
    assert "No run yet" in page.locator("#summary-h + .empty").inner_text()


#: the focused element and whether a focus ring is drawn (on it, or on the drop zone it sits in)
FOCUS_JS = """() => {
  const el = document.activeElement;
  const ring = getComputedStyle(el.closest('.dropzone') || el);
  return {id: el.id, text: el.textContent.trim().slice(0, 40),
          ring: ring.outlineStyle !== 'none' && parseFloat(ring.outlineWidth) >= 2};
}"""


def test_run_form_by_keyboard_only(page):
    """Tab reaches every control with a visible focus ring; Enter on the drop zone opens the file
    chooser; the chosen files are listed and checked like dropped ones.
    """
    assert accessibility_problems(page) == []
    page.locator("body").focus()
    seen = []
    for _ in range(40):  # from the top of the page
        page.keyboard.press("Tab")
        seen.append(page.evaluate(FOCUS_JS))
        if seen[-1]["id"] == "run-files":
            break
    assert seen[0]["text"] == "Skip to content"
    assert seen[-1]["id"] == "run-files", seen
    assert [f for f in seen if not f["ring"]] == []
    with page.expect_file_chooser() as chooser:
        page.keyboard.press("Enter")
    assert chooser.value.is_multiple()
    chooser.value.set_files([str(TRIAL / name) for name in TRIAL_FILES])
    page.wait_for_selector("#run-upload[data-checked='1']")
    assert page.locator("ul.files li").count() == len(TRIAL_FILES)
    assert page.locator("ul.files li.has-error").count() == 0
    page.keyboard.press("Tab")  # on to the first file's remove button
    assert page.evaluate(FOCUS_JS)["text"] == "remove"
    assert (
        page.evaluate("document.activeElement.getAttribute('aria-label')")
        == f"remove {TRIAL_FILES[0]}"
    )
    page.reload()


def test_run_validation_error_is_shown_next_to_the_file(page):
    files = {name: (TRIAL / name).read_text() for name in TRIAL_FILES}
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
    # the bad cell is for the server to find
    assert page.locator("ul.files li.has-error").count() == 0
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
    files = {name: (TRIAL / name).read_text() for name in TRIAL_FILES}
    page.reload()
    page.fill("#cond-chair_height_pct", "100")
    drop_files(page, ".dropzone", files)
    page.wait_for_selector("#run-upload[data-checked='1']")
    assert page.locator("ul.files li").count() == len(TRIAL_FILES)
    assert page.locator("ul.files li.has-error").count() == 0
    page.click("#run-upload button[type=submit]")
    page.wait_for_url(re.compile(r"/runs/\d+$"))
    assert page.inner_text("#run-status") in ("queued", "running")  # jobs take seconds
    assert "updates by itself" in page.inner_text("#live-note")
    polls = []
    page.on(
        "request",
        lambda request: polls.append(request.url) if "/api/v1/runs/" in request.url else None,
    )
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
    assert all(
        t["points"] == TRIAL_FRAMES
        for t in plots["plot-dist"] + plots["plot-am"] + plots["plot-chair"]
    )
    # Plotly really drew the lines: the rendered figure holds the same data
    drawn = page.evaluate(
        "document.getElementById('plot-dist').data.map(t => t.y.filter(Number.isFinite).length)"
    )
    assert min(drawn) > TRIAL_FRAMES // 2, drawn
    # the protocol's PIs with units, then every other PI; seat-off marked on the time plots
    duration = page.locator("#pi-table tbody tr", has_text="sts_duration").locator("td")
    assert float(duration.nth(1).inner_text()) > 1.0 and duration.nth(2).inner_text() == "s"
    assert low_contrast(page) == []
    shoot(page, "run-results")
    page.click("details.all-pis summary")
    seat_off = page.locator("#pi-table-all tbody tr", has_text="sts_seat_off_time").locator("td")
    assert seat_off.nth(2).inner_text() == "s"
    marked = page.evaluate("document.getElementById('plot-am').layout.shapes.map(s => s.x0)")
    assert marked == [pytest.approx(float(seat_off.nth(1).inner_text()), rel=1e-3)]
    assert not page.js_errors, page.js_errors


def test_summary_follows_a_run_dropped_as_one_zip_and_leaderboard(page, base_url):
    page.click("text=← REEM-C chair height, browser test")
    page.wait_for_selector("body[data-plots-ready='1']")
    assert page.inner_text("#score") not in ("…", "not available")
    assert page.locator("#levels tbody tr").count() == 1
    # the second trial, dropped as one zip of its folder in another tab
    upload = page.context.new_page()
    upload.goto(page.url)
    upload.fill("#cond-chair_height_pct", "105")
    drop_files(upload, ".dropzone", {"498_125.zip": run_zip(SECOND_TRIAL)})
    upload.wait_for_selector("#run-upload[data-checked='1']")
    assert upload.locator("ul.files li").all_inner_texts()[0].startswith("498_125.zip")
    assert upload.locator("ul.files li.has-error").count() == 0
    upload.click("#run-upload button[type=submit]")
    upload.wait_for_url(re.compile(r"/runs/\d+$"))
    run_id = upload.url.rsplit("/", 1)[1]
    inputs = httpx.get(f"{base_url}/api/v1/runs/{run_id}", timeout=30).json()["inputs"]
    # the zip's members, folder dropped
    assert sorted(f["name"] for f in inputs) == sorted(TRIAL_FILES)
    # the summary page follows the new run's status and refreshes without a reload
    page.reload()
    page.evaluate("window.notReloaded = true")
    badge = f"tr[data-run='{run_id}'] .badge"
    assert page.inner_text(badge) in ("queued", "running")
    # predicates as functions: a string expression would need eval, which the pages' CSP forbids
    page.wait_for_function("(badge) => document.querySelector(badge).textContent === 'succeeded'",
                           arg=badge, timeout=120_000)
    page.wait_for_function("() => document.querySelectorAll('#levels tbody tr').length === 2")
    assert page.evaluate("window.notReloaded")
    levels = [
        page.locator("#levels tbody tr").nth(i).locator("td").first.inner_text() for i in range(2)
    ]
    assert levels == ["105", "100"]  # easiest level first (lower is harder)
    assert all(t["points"] == 2 for t in page.evaluate("pibench.plots['plot-levels']"))
    # ... and the zip's run page shows its results
    upload.wait_for_selector("body[data-plots-ready='1']", timeout=60_000)
    assert upload.inner_text("#run-status") == "succeeded"
    assert {t["name"]: t["points"] for t in upload.evaluate("pibench.plots['plot-bos']")}[
        "ZMP"
    ] == SECOND_FRAMES
    assert (
        upload.locator("#pi-table tbody tr", has_text="sts_success")
        .locator("td")
        .nth(1)
        .inner_text()
        == "1"
    )
    upload.close()
    assert low_contrast(page) == []
    shoot(page, "experiment-summary")
    page.click("text=Sit-to-stand, decreasing chair height (P1)")
    page.wait_for_url(re.compile(r"/protocols/sts_chair_height/leaderboard$"))
    first = page.locator("#leaderboard tbody tr").first
    assert first.locator("td").nth(0).inner_text() == "1"
    assert first.locator("td").nth(1).inner_text() == "reemc"
    shoot(page, "leaderboard")
    page.goto("/")
    shoot(page, "home")
    assert not page.js_errors, page.js_errors


def test_unknown_ids_get_a_page_that_says_what_to_do(page):
    response = page.goto("/runs/999999")
    assert response.status == 404
    assert "run 999999 does not exist" in page.inner_text("main")
    assert page.locator("main a", has_text="create an experiment").count() == 1


def run_status(base_url: str, run_id: int, wanted: set[str], timeout: float = 120.0) -> dict:
    """The run as the API gives it once its status is one of ``wanted``."""
    deadline = time.monotonic() + timeout
    while True:
        run = httpx.get(f"{base_url}/api/v1/runs/{run_id}", timeout=30).json()
        if run["status"] in wanted or time.monotonic() > deadline:
            return run
        time.sleep(0.3)


def test_failed_jobs_show_their_log_and_retry_reruns_them(browser, tmp_path):
    """Jobs fail for real (a job timeout too small for the PI program to start); the run page says
    so with the log and a Retry button per job; after a restart with the normal timeout, Retry
    re-runs the job, the page follows it live and shows the results it stored.
    """
    data_dir = tmp_path / "data"
    # each program a fresh interpreter (no warm process to start for programs killed at 0.2 s)
    failing = {"PIBENCH_JOB_TIMEOUT": "0.2", "PIBENCH_MAX_ATTEMPTS": "1", "PIBENCH_PI_WARM": "0"}
    with running_server(data_dir, env=failing) as base:
        with httpx.Client(base_url=base, timeout=60) as client:
            robot = upload_robot(client).json()
            experiment = create_experiment(client, robot["id"])
            files = [("files", (name, (TRIAL / name).read_bytes())) for name in TRIAL_FILES]
            response = client.post(
                f"/api/v1/experiments/{experiment['id']}/runs", files=files, data=CONDITION
            )
            assert response.status_code == 201, response.text
        run_id = response.json()["id"]
        assert run_status(base, run_id, {"failed", "succeeded"})["status"] == "failed"
        page = new_page(browser, base)
        page.goto(f"/runs/{run_id}")
        assert page.inner_text("#run-status") == "failed"
        failures = page.locator("section[aria-labelledby=jobs-h] .alert.error")
        assert failures.count() == 3  # balance, sit_to_stand, wrench_cone_margin
        for i in range(3):
            text = failures.nth(i).inner_text()
            assert "stopped (signal 9)" in text and "timed out after 0.2 s" in text, text
            assert "Read the log, then retry the job" in text
        assert page.locator("button[data-retry]").count() == 3
        assert "No PI value was stored for this run" in page.inner_text(
            "section[aria-labelledby=pis-h] .empty"
        )
        assert accessibility_problems(page) == [] and low_contrast(page) == []
        shoot(page, "run-failed")
        page.context.close()
    # the same service restarted with the normal timeout (one worker: one job to retry)
    with running_server(data_dir, env={"PIBENCH_WORKERS": "1"}) as base:
        page = new_page(browser, base)
        page.goto(f"/runs/{run_id}")
        job = page.locator("tr[data-job]", has_text="balance").get_attribute("data-job")
        with page.expect_navigation():
            page.click(f"button[data-retry='{job}']")
        assert page.inner_text(f"tr[data-job='{job}'] .badge") in ("queued", "running")
        assert "updates by itself" in page.inner_text("#live-note")
        # reloaded when it settled
        page.wait_for_selector("body[data-plots-ready='1']", timeout=120_000)
        cells = page.locator(f"tr[data-job='{job}'] td")
        assert cells.nth(2).inner_text() == "succeeded" and cells.nth(3).inner_text() == "1"
        assert page.locator("button[data-retry]").count() == 2  # the other jobs are still failed
        assert "Partial results" in page.inner_text("section[aria-labelledby=pis-h]")
        trajectories = {t["name"]: t["points"] for t in page.evaluate("pibench.plots['plot-bos']")}
        assert trajectories["ZMP"] == TRIAL_FRAMES
        assert not page.js_errors, page.js_errors
        page.context.close()
