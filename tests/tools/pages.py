"""What the browser tests and the screenshot tool share: the browser, and finding buttons."""

from __future__ import annotations

import re
from typing import Any

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium, which the tests drive (Playwright's own is not installed)."""


def launch(playwright: Any) -> Any:
    """Headless system Chromium with software WebGL, as every browser test opens it."""
    return playwright.chromium.launch(
        executable_path=CHROMIUM,
        args=["--no-sandbox", "--disable-gpu", "--disable-background-networking"],
    )


def button(page: Any, text: str) -> Any:
    """The visible buttons reading exactly ``text``."""
    return page.locator("button:visible").filter(has_text=re.compile(f"^{re.escape(text)}$"))


DISMISS_JS = """() => { for (const n of document.querySelectorAll('.mantine-Notification-root'))
  if (n.innerText.includes('Software WebGL')) {
    const b = n.querySelector('button.mantine-Notification-closeButton'); if (b) b.click(); } }"""
"""Closes viser's "Software WebGL rendering detected" notice (headless Chromium's alone)."""
