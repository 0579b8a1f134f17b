"""The browser tests' tabs and checks: a fresh Chromium tab, files dropped as a user drops them,
and what a screen reader would miss on a page (the ``browser`` fixture: conftest.py).
"""

from __future__ import annotations

import base64
import os
from pathlib import Path

import pytest

from helpers.data import REPO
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


SCREENSHOTS = REPO / "docs" / "screenshots"
#: what screenshots show instead of the wall clock: every <time> reads this, job durations are blank
FROZEN_CLOCK = "2026-01-01 12:00"


def shoot(page, name: str) -> None:
    """Full-page screenshot, reproducible: timestamps frozen, volatile cells hidden, no hover."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.mouse.move(0, 0)
    page.evaluate("""(clock) => {
        document.querySelectorAll('time').forEach((t) => { t.textContent = clock; });
        document.querySelectorAll('[data-volatile]')
          .forEach((e) => { e.style.visibility = 'hidden'; });
    }""", FROZEN_CLOCK)
    page.screenshot(
        path=str(SCREENSHOTS / f"{name}.png"), full_page=True, animations="disabled", caret="hide"
    )


#: WCAG contrast ratio of each visible element's text against the first opaque background behind it
CONTRAST_JS = """(selector) => {
  const rgb = (c) => (c.match(/[\\d.]+/g) || []).map(Number);
  const channel = (v) => {
    v /= 255;
    return v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4;
  };
  const lum = ([r, g, b]) => 0.2126 * channel(r) + 0.7152 * channel(g) + 0.0722 * channel(b);
  const behind = (el) => {
    for (; el; el = el.parentElement) {
      const c = rgb(getComputedStyle(el).backgroundColor);
      if (c.length === 3 || c[3] > 0) return c;
    }
    return [255, 255, 255];
  };
  return Array.from(document.querySelectorAll(selector))
    .filter((el) => el.offsetParent !== null && el.textContent.trim())
    .map((el) => {
      const [a, b] = [lum(rgb(getComputedStyle(el).color)), lum(behind(el))];
      const ratio = (Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05);
      return [el.textContent.trim().slice(0, 40), ratio];
    });
}"""
TEXT_SELECTOR = (
    ".badge, .muted, .hint, .file-error, .alert, a, button, label, th, td, caption, summary"
)


def low_contrast(page, minimum: float = 4.5) -> list:
    """Texts of the page whose contrast ratio is under ``minimum`` (WCAG AA for normal text)."""
    return [
        (text, round(ratio, 2))
        for text, ratio in page.evaluate(CONTRAST_JS, TEXT_SELECTOR)
        if ratio < minimum
    ]
