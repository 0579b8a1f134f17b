"""The browser tests' tabs and checks: a fresh Chromium tab, files dropped as a user drops them,
and what a screen reader would miss on a page (the ``browser`` fixture: conftest.py).
"""

from __future__ import annotations

import base64
import os
from pathlib import Path

import pytest

from helpers.devserver import chromium_executable


def chromium_path() -> str:
    """Debian's Chromium (``PIBENCH_CHROMIUM``): a skip locally, a failure in CI when missing."""
    path = chromium_executable()
    if not Path(path).exists():
        if os.environ.get("PIBENCH_REQUIRE_SERVICES"):
            pytest.fail(f"chromium not found at {path}")
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    return path


def new_page(browser, base_url: str):
    """A tab of a fresh browser context (own cache and cookies); ``page.js_errors`` collects
    errors.
    """
    context = browser.new_context(base_url=base_url, viewport={"width": 1280, "height": 900})
    page = context.new_page()
    page.set_default_timeout(30_000)
    page.js_errors = []
    page.on("pageerror", lambda exc: page.js_errors.append(str(exc)))
    # file choosers are intercepted from the start (else the first one may open before it is)
    page.on("filechooser", lambda chooser: None)
    return page


def drop_files(page, selector: str, files: dict[str, str | bytes]) -> None:
    """Drag-and-drop ``{name: text or bytes}`` files onto the element, as a user dropping them
    does.
    """
    encoded = {name: base64.b64encode(data.encode() if isinstance(data, str) else data).decode()
               for name, data in files.items()}
    page.evaluate("""([selector, files]) => {
        const transfer = new DataTransfer();
        for (const [name, b64] of Object.entries(files)) {
            const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
            transfer.items.add(new File([bytes], name));
        }
        const zone = document.querySelector(selector);
        zone.dispatchEvent(new DragEvent('dragover', {dataTransfer: transfer, bubbles: true}));
        zone.dispatchEvent(new DragEvent('drop', {dataTransfer: transfer, bubbles: true}));
    }""", [selector, encoded])


#: roles of the controls a user operates (Chromium's accessibility tree)
CONTROL_ROLES = {
    "button",
    "textbox",
    "spinbutton",
    "combobox",
    "listbox",
    "checkbox",
    "radio",
    "slider",
    "searchbox",
    "link",
}
LANDMARKS = {"banner", "navigation", "main", "contentinfo"}


#: form fields named by nothing the author wrote (Chromium names a file input "Choose File" by
#: itself)
UNLABELLED_JS = """() => Array.from(
    document.querySelectorAll('input:not([type=hidden]), select, textarea'))
  .filter((el) => !el.labels.length && !el.getAttribute('aria-label')
                  && !el.getAttribute('aria-labelledby'))
  .map((el) => el.id || el.name || el.outerHTML.slice(0, 60))"""


def accessibility_problems(page) -> list[str]:
    """Form fields without a label, controls without an accessible name and missing landmarks,
    from the DOM and the accessibility tree Chromium computes (what a screen reader announces).
    """
    problems = [f"field {name} has no label" for name in page.evaluate(UNLABELLED_JS)]
    cdp = page.context.new_cdp_session(page)
    try:
        nodes = cdp.send("Accessibility.getFullAXTree")["nodes"]
    finally:
        cdp.detach()
    roles = set()
    for node in nodes:
        if node.get("ignored"):
            continue
        role = node.get("role", {}).get("value")
        roles.add(role)
        if role in CONTROL_ROLES and not node.get("name", {}).get("value", "").strip():
            problems.append(f"{role} without a name (DOM node {node.get('backendDOMNodeId')})")
    problems += [f"no {landmark} landmark" for landmark in sorted(LANDMARKS - roles)]
    return problems
