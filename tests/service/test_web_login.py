"""Pages of a service that needs logins (``PIBENCH_AUTH=tokens``), in a real headless Chromium
against a real uvicorn server: an anonymous upload is refused and says so; the admin logs in with
the password the first start wrote; robot, experiment and run are uploaded through the forms
(the scripts send the session's CSRF token); what was uploaded is unpublished, so anonymous
callers do not see it; Swagger UI at /docs renders from local files under the pages' CSP; logout.
"""

from __future__ import annotations

import re

import httpx
import pytest
from helpers.api import CONDITION, TRIAL_FILES
from helpers.browser import accessibility_problems, drop_files, new_page
from helpers.data import STS_EXPERIMENT
from helpers.devserver import running_server

from app.services.accounts import read_credentials

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(300)]

TRIAL = STS_EXPERIMENT / "477_104"


def watch(page, base: str) -> dict[str, list[str]]:
    """CSP violations in the console and requests to any other origin, collected as they happen."""
    seen = {"csp": [], "foreign": []}
    page.on("console", lambda m: "Content Security Policy" in m.text and seen["csp"].append(m.text))
    page.on(
        "request", lambda r: not r.url.startswith((base, "data:")) and seen["foreign"].append(r.url)
    )
    return seen


def test_login_then_uploads_through_the_pages(browser, tmp_path):
    data_dir = tmp_path / "data"
    with running_server(data_dir, env={"PIBENCH_AUTH": "tokens", "PIBENCH_WORKERS": "0"}) as base:
        admin = read_credentials(data_dir / "admin-credentials.txt")
        page = new_page(browser, base)
        seen = watch(page, base)
        page.goto("/robots")
        form = page.locator("form[data-api-form]")
        page.set_input_files("#robot_yaml", str(STS_EXPERIMENT / "robot.yaml"))
        page.set_input_files("#urdf", str(STS_EXPERIMENT / "reemc_identified.urdf"))
        form.locator("button[type=submit]").click()
        refused = form.locator("[role=alert]")
        refused.wait_for()
        assert (
            "HTTP 401" in refused.inner_text() and "login or an API token" in refused.inner_text()
        )

        page.click("header >> text=Log in")
        assert accessibility_problems(page) == []
        page.fill("#username", "admin")
        page.fill("#password", "wrong")
        page.click("main button[type=submit]")
        assert "wrong password" in page.inner_text("main [role=alert]")
        page.fill("#password", admin["password"])
        with page.expect_navigation():
            page.click("main button[type=submit]")
        assert "admin" in page.inner_text("header .account")

        page.goto("/robots")
        page.set_input_files("#robot_yaml", str(STS_EXPERIMENT / "robot.yaml"))
        page.set_input_files("#urdf", str(STS_EXPERIMENT / "reemc_identified.urdf"))
        page.click("form[data-api-form] button[type=submit]")
        page.wait_for_url(re.compile(r"/robots/\d+$"), wait_until="domcontentloaded")
        page.goto("/experiments/new")
        page.select_option("#protocol_id", "sts_chair_height")
        page.fill("#name", "logged-in upload")
        page.click("form[data-api-form] button[type=submit]")
        page.wait_for_url(re.compile(r"/experiments/\d+$"), wait_until="domcontentloaded")
        for key, value in CONDITION.items():
            page.fill(f"#cond-{key}", value)
        drop_files(page, ".dropzone", {name: (TRIAL / name).read_bytes() for name in TRIAL_FILES})
        page.wait_for_selector("#run-upload[data-checked='1']")
        page.click("#run-upload button[type=submit]")
        page.wait_for_url(re.compile(r"/runs/\d+$"), wait_until="domcontentloaded")
        run_id = page.url.rsplit("/", 1)[1]

        auth = {"Authorization": f"Bearer {admin['token']}"}
        run = httpx.get(f"{base}/api/v1/runs/{run_id}", headers=auth, timeout=30).json()
        assert (
            sorted(f["name"] for f in run["inputs"]) == sorted(TRIAL_FILES)
            and run["lab_id"] is not None
        )
        # unpublished
        assert httpx.get(f"{base}/api/v1/runs/{run_id}", timeout=30).status_code == 404
        events = httpx.get(f"{base}/api/v1/admin/audit", headers=auth, timeout=30).json()["items"]
        assert [e["action"] for e in events][:4] == [
            "run.create",
            "experiment.create",
            "robot.create",
            "login",
        ]
        assert {e["detail"]["via"] for e in events[:3]} == {"session"}

        page.goto("/docs")
        page.wait_for_selector(".swagger-ui .info .title")
        assert "pibench" in page.inner_text(".swagger-ui .info .title")
        assert (
            page.locator(".opblock-summary-path", has_text="/api/v1/runs/{run_id}/retract").count()
            == 1
        )
        assert seen == {"csp": [], "foreign": []}, seen

        page.goto("/")
        with page.expect_navigation():
            page.click("header input[value='Log out']")
        assert page.locator("header .account a", has_text="Log in").count() == 1
        assert not page.js_errors, page.js_errors
        page.context.close()
