"""What the browser tests and the screenshot tool share: the browser, and finding buttons."""

from __future__ import annotations

import re
from typing import Any

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium, which the tests drive (Playwright's own is not installed)."""
PASSCODE = "24681357"
"""The presenter passcode of :data:`CLASSROOM`."""


CLASSROOM: dict[str, Any] = {
    "host": "127.0.0.1",
    "classroom": True,
    "passcode": PASSCODE,
    "urls": ("http://192.0.2.7:8080",),
}
"""A classroom on loopback, as the tests and the screenshot tool serve it: a browser on its
machine presents with one press, and the QR code's address is a documentation address
(192.0.2.7) so that no page shows this machine's."""


def serve_classroom() -> Any:
    """A classroom app (:data:`CLASSROOM`), in process and not blocking, on a free port."""
    from gyrodemo.app.server import serve

    from .waits import free_port

    return serve(port=free_port(), block=False, print_status=False, **CLASSROOM)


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
