"""What the browser tests and the screenshot tool share: the browser, and finding buttons."""

from __future__ import annotations

import os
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


FRAME_MS = int(os.environ.get("GYRODEMO_TEST_FRAME_MS", "250"))
"""The frame interval of a test page (4 frames a second). Headless Chromium draws WebGL in
software here, about 0.25 s of CPU a frame whatever the canvas size: at 20 frames a second
one page kept Chromium's GPU process at 140-150 % of the two cores, at 4 it is 70-100 %,
and every wait of a test on the server it shares them with stretches less (the browser
tests: 713 s at 20, 421 s at 4). A person's device draws on its GPU.
``GYRODEMO_TEST_FRAME_MS=0`` draws at the display's rate."""

PACED_FRAMES_JS = """(() => {
  const raf = window.requestAnimationFrame.bind(window);
  const caf = window.cancelAnimationFrame.bind(window);
  const frameMs = %d;
  const pending = new Map();
  let next = 1;
  window.requestAnimationFrame = (callback) => {
    const id = next++;
    const now = performance.now();
    const wait = Math.ceil((now + 1) / frameMs) * frameMs - now;
    const timer = setTimeout(() => {
      pending.set(id, { frame: raf((t) => { pending.delete(id); callback(t); }) });
    }, wait);
    pending.set(id, { timer });
    return id;
  };
  window.cancelAnimationFrame = (id) => {
    const entry = pending.get(id);
    if (!entry) return;
    if (entry.timer !== undefined) clearTimeout(entry.timer);
    if (entry.frame !== undefined) caf(entry.frame);
    pending.delete(id);
  };
})()"""
"""Paces ``requestAnimationFrame`` to :data:`FRAME_MS`: every callback asked for within one
slot runs in the same frame at its end, and cancelling works as before."""


class _PacedBrowser:
    """A Playwright browser whose every new page draws at most one frame per FRAME_MS."""

    def __init__(self, browser: Any, frame_ms: int) -> None:
        self._browser = browser
        self._script = PACED_FRAMES_JS % frame_ms

    def new_context(self, *args: Any, **kwargs: Any) -> Any:
        context = self._browser.new_context(*args, **kwargs)
        context.add_init_script(self._script)
        return context

    def new_page(self, *args: Any, **kwargs: Any) -> Any:
        # a page of its own context, as Browser.new_page makes one (closed with the browser)
        return self.new_context(*args, **kwargs).new_page()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._browser, name)


def launch(playwright: Any, frame_ms: int | None = FRAME_MS) -> Any:
    """Headless system Chromium with software WebGL, as every browser test opens it.

    ``frame_ms``: its pages' frame interval (:data:`FRAME_MS`); None draws at the display's
    rate, as a tool that measures what a viewer sees does.
    """
    browser = playwright.chromium.launch(
        executable_path=CHROMIUM,
        args=["--no-sandbox", "--disable-gpu", "--disable-background-networking"],
    )
    return browser if not frame_ms else _PacedBrowser(browser, frame_ms)


def button(page: Any, text: str) -> Any:
    """The visible buttons reading exactly ``text``."""
    return page.locator("button:visible").filter(has_text=re.compile(f"^{re.escape(text)}$"))


DISMISS_JS = """() => { for (const n of document.querySelectorAll('.mantine-Notification-root'))
  if (n.innerText.includes('Software WebGL')) {
    const b = n.querySelector('button.mantine-Notification-closeButton'); if (b) b.click(); } }"""
"""Closes viser's "Software WebGL rendering detected" notice (headless Chromium's alone)."""


def arm_share(page: Any, shot: Any, rows: slice = slice(None), cols: slice = slice(None)) -> float:
    """The share of a new screenshot's pixels (within ``rows`` × ``cols``) in the arm's blue.

    What a browser test waits on instead of a settle sleep: the page has drawn the arm
    where it should be (a software-WebGL page may take seconds to). The screenshot is
    written to ``shot``.
    """
    import numpy as np
    from PIL import Image

    page.screenshot(path=str(shot), timeout=120_000)
    pixels = np.asarray(Image.open(shot).convert("RGB")).astype(int)[rows, cols]
    blue = (pixels[:, :, 2] - pixels[:, :, 0] > 40) & (pixels[:, :, 2] > 120)
    return float(blue.mean())


def still_picture(page: Any, shot: Any, timeout: float = 60.0, tolerance: float = 0.002) -> bool:
    """Wait until two screenshots of ``page`` in a row agree (the last saved to ``shot``).

    At most ``tolerance`` of the pixels may differ by more than 24 in a channel. What a
    test waits on before it takes a picture to compare: a software-WebGL page still
    drawing what arrived shows a changing picture. True once two agree.
    """
    import time

    import numpy as np
    from PIL import Image

    end = time.monotonic() + timeout
    page.screenshot(path=str(shot), timeout=120_000)
    last = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    while time.monotonic() < end:
        time.sleep(0.5)
        page.screenshot(path=str(shot), timeout=120_000)
        now = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        if now.shape == last.shape and (np.abs(now - last).max(axis=2) > 24).mean() < tolerance:
            return True
        last = now
    return False
