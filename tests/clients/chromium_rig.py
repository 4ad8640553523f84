"""The product's headless Chromium (``arcdrive.clients.monitor.browser``) with what the tests
add: a screenshot taken once the picture stops changing."""
from __future__ import annotations

import shutil
import time
from pathlib import Path

from arcdrive.protocol.errors import TransportError
from arcdrive.clients.monitor import browser

CHROMIUM = shutil.which("chromium")


class Chromium(browser.Chromium):
    def still_screenshot(self, png: Path, timeout_s: float = 120.0, every_s: float = 2.0) -> None:
        """Save the first screenshot that equals the one before it."""
        previous, deadline = None, time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                shot = self.screenshot()
            except TransportError:  # between documents while the page navigates, or busy
                time.sleep(every_s)
                continue
            if shot == previous:
                png.write_bytes(shot)
                return
            previous = shot
            time.sleep(every_s)
        png.write_bytes(previous or b"")
        raise AssertionError(f"the page kept changing for {timeout_s} s")
