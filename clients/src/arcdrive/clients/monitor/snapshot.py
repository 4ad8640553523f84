"""The picture a browser shows of the monitor's web viewer, taken in headless Chromium.

The page is ready once the viewer has shown its canvas (the loading screen is the page's
centre text, and so is any reason it stopped). The viewer then catches up on what the monitor
has logged; its picture is saved when two in a row are equal (it has drawn everything), or,
since a live stream keeps it moving, once the canvas has been up ``settle_s``. A renderer too
starved of CPU to answer counts as not ready."""
from __future__ import annotations

import time
from pathlib import Path

from arcdrive.protocol.errors import TransportTimeout
from arcdrive.clients.monitor.browser import Chromium

SETTLE_S = 60.0    # for the viewer to catch up on a short run, in software on two busy cores
EVERY_S = 3.0


def take(url: str, out: Path, timeout_s: float, settle_s: float = SETTLE_S) -> float:
    """Save the viewer's picture at ``url`` to ``out``; the seconds it took. TransportTimeout
    when the viewer has not drawn within ``timeout_s``, with what the page showed."""
    start = time.monotonic()
    deadline = start + timeout_s
    state: dict = {"shown": False, "text": ""}
    stalled = False    # the page's last answer is older than its last question
    with Chromium() as browser:
        browser.open(url)
        shown_at, previous = None, None
        while (left := deadline - time.monotonic()) > 0:
            try:
                state = browser.viewer_state(timeout_s=left)
                if state["shown"]:
                    shown_at = shown_at or time.monotonic()
                    shot = browser.screenshot(timeout_s=max(deadline - time.monotonic(), 0.1))
                    if shot == previous or time.monotonic() - shown_at >= settle_s:
                        out.write_bytes(shot)
                        return time.monotonic() - start
                    previous = shot
            except TransportTimeout:
                stalled = True
                continue
            stalled = False
            time.sleep(min(EVERY_S, max(deadline - time.monotonic(), 0.0)))
    shows = ("the viewer, which did not draw a picture" if state["shown"]
             else state["text"] or "an empty page")
    if stalled:
        shows += ", then it stopped answering"
    raise TransportTimeout(
        f"the web viewer at {url} did not render within {timeout_s:g} s; the page shows: "
        f"{shows}. Accepted: a page of a running `arcdrive monitor --web PORT`, and CPU for "
        "the browser (the viewer starts in about 20 s with a core free; beside a real-time "
        "daemon and twin on two cores it gets a few percent of one): a longer "
        "--timeout-s, or a browser on another machine")
