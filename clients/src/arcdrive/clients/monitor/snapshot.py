"""The picture a browser shows of the monitor's web viewer, taken in headless Chromium.

The viewer has started once it shows its canvas (until then the page's centre text shows the
bundle's loading progress, or why it stopped). It has drawn the monitor once the picture holds
the blueprint's estimate colour (``ESTIMATE_COLOR``, the θ̂ and ripple panels; rerun's welcome
screen, shown until data arrives, has none). It then catches up on what the monitor has
logged: the picture is saved when two in a row are equal, or, since a live stream keeps it
moving, ``settle_s`` after it was first drawn (or at the deadline). A renderer too starved of
CPU to answer counts as not started."""
from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np
from PIL import Image

from arcdrive.protocol.errors import TransportTimeout
from arcdrive.clients.monitor.browser import Chromium
from arcdrive.clients.monitor.sink import ESTIMATE_COLOR

SETTLE_S = 30.0      # for the viewer to catch up on a short run, in software on two busy cores
EVERY_S = 3.0
DRAWN_SHARE = 1e-3   # of the picture in the estimate colour; rerun's own orange (the software
                     # rasterizer's warning) is about 1e-4, the monitor's panels 3e-3 and more


def drawn(png: bytes) -> bool:
    """Whether the picture shows the monitor's estimates."""
    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)
    near = np.all(np.abs(rgb - np.array(ESTIMATE_COLOR)) <= 40, axis=-1)
    return float(np.mean(near)) >= DRAWN_SHARE


def take(url: str, out: Path, timeout_s: float, settle_s: float = SETTLE_S) -> float:
    """Save the viewer's picture at ``url`` to ``out``; the seconds it took. TransportTimeout
    when the viewer has not drawn the monitor within ``timeout_s``, with what the page showed."""
    start = time.monotonic()
    deadline = start + timeout_s
    state: dict = {"shown": False, "text": ""}
    stalled = False    # the page's last answer is older than its last question
    with Chromium() as browser:
        browser.open(url)
        drawn_at, previous = None, None
        while (left := deadline - time.monotonic()) > 0:
            try:
                state = browser.viewer_state(timeout_s=left)
                if state["shown"]:
                    shot = browser.screenshot(timeout_s=max(deadline - time.monotonic(), 0.1))
                    if drawn(shot):
                        drawn_at = drawn_at or time.monotonic()
                        if shot == previous or time.monotonic() - drawn_at >= settle_s:
                            out.write_bytes(shot)
                            return time.monotonic() - start
                        previous = shot
            except TransportTimeout:
                stalled = True
                continue
            stalled = False
            time.sleep(min(EVERY_S, max(deadline - time.monotonic(), 0.0)))
        if previous is not None:    # drawn, and still moving at the deadline
            out.write_bytes(previous)
            return time.monotonic() - start
    shows = ("the viewer with nothing of the monitor drawn (its welcome screen: no data "
             "reached it)" if state["shown"] else state["text"] or "an empty page")
    if stalled:
        shows += ", then it stopped answering"
    raise TransportTimeout(
        f"the web viewer at {url} did not render within {timeout_s:g} s; the page shows: "
        f"{shows}. Accepted: a page of a running `arcdrive monitor --web PORT`, and CPU for "
        "the browser (the viewer starts in about 20 s with a core free; beside a real-time "
        "daemon and twin on two cores it gets a few percent of one): a longer "
        "--timeout-s, or a browser on another machine")
