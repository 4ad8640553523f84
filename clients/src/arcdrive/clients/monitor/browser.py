"""Headless Chromium (Debian's package) driven over ``--remote-debugging-pipe``: the DevTools
protocol as NUL-separated JSON on fds 3 and 4, standard library only.

A plain ``chromium --headless --screenshot URL`` cannot take the web viewer's picture: it
shoots at the page's load event, before the viewer's WebAssembly has started, and with
``--virtual-time-budget`` it never shoots at all, because virtual time waits for the fetch of
the viewer's data stream, which stays open while the monitor runs. So the page is opened over
DevTools and asked whether the viewer has shown its canvas (``viewer_state``). The flags are
those a machine with no GPU and no network needs: SwiftShader for WebGL (headless Chromium no
longer falls back to it by itself, and the viewer does not start without WebGL), no sandbox
as root, no background networking, and a fresh profile."""
from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from arcdrive.protocol.errors import ConfigError, TransportError, TransportTimeout
from arcdrive.clients.compose.processes import end_group

FLAGS = ["--headless", "--no-sandbox", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--remote-debugging-pipe"]

# what the viewer's page shows: its canvas once the viewer runs, else the centre text (the
# bundle's loading progress, or why it stopped)
VIEWER_STATE_JS = """(() => {
  const canvas = document.getElementById("the_canvas_id");
  const text = document.getElementById("center_text");
  return JSON.stringify({shown: !!canvas && canvas.classList.contains("visible"),
                         text: text ? text.innerText.replace(/\\s+/g, " ").trim() : ""});
})()"""


def chromium_path() -> str:
    """The browser, or a ConfigError that says how to get one."""
    found = shutil.which("chromium")
    if found is None:
        raise ConfigError("chromium is not on PATH; accepted: Debian's chromium package "
                          "(apt-get install chromium)")
    return found


class Chromium:
    """One headless browser with one page. ``tmp`` holds the temporary files the browser makes
    (its singleton socket outlives a browser ended by its group) and goes with it; it is not
    under a caller's folder, since a Unix socket's path may have at most 107 bytes."""

    def __init__(self, profile: Path | None = None, size: tuple[int, int] = (1600, 1000)) -> None:
        self.tmp = Path(tempfile.mkdtemp(prefix="arcdrive-chromium-"))
        profile = profile or self.tmp / "profile"
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def fds() -> None:   # the child reads on fd 3, writes on fd 4 (dup'd out of the way
            read_end, write_end = os.dup(to_chrome_r), os.dup(from_chrome_w)   # first)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)
        self.proc = subprocess.Popen(
            [chromium_path(), *FLAGS, f"--user-data-dir={profile}",
             f"--window-size={size[0]},{size[1]}", "about:blank"], preexec_fn=fds,
            close_fds=False, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, env={**os.environ, "TMPDIR": str(self.tmp)},
            start_new_session=True)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf, self._id, self.session = b"", 0, None
        self.console: list[str] = []

    def call(self, method: str, timeout_s: float = 30.0, **params) -> dict:
        """One DevTools command and its result; TransportTimeout when no reply comes in time
        (a renderer starved of CPU answers nothing)."""
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if self.session and not method.startswith("Target."):
            msg["sessionId"] = self.session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while (reply := self._read(deadline)) is not None:
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise TransportError(f"chromium refused {method}: {reply['error']}")
                return reply.get("result", {})
        raise TransportTimeout(f"chromium did not answer {method} within {timeout_s:g} s")

    def _read(self, deadline: float) -> dict | None:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._from_chrome], [], [], left)[0]:
                return None
            chunk = os.read(self._from_chrome, 1 << 20)
            if not chunk:
                raise TransportError(f"chromium ended (exit {self.proc.poll()}); accepted: "
                                     "Debian's chromium, which runs headless here")
            self._buf += chunk
        raw, self._buf = self._buf.split(b"\0", 1)
        msg = json.loads(raw)
        if msg.get("method") == "Runtime.consoleAPICalled":
            self.console.append(" ".join(str(a.get("value", "")) for a in msg["params"]["args"]))
        return msg

    def open(self, url: str) -> None:
        pages = [t for t in self.call("Target.getTargets")["targetInfos"] if t["type"] == "page"]
        target = (pages[0]["targetId"] if pages else
                  self.call("Target.createTarget", url="about:blank")["targetId"])
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.call("Runtime.enable")
        self.call("Page.enable")
        self.call("Page.navigate", url=url)

    def evaluate(self, expression: str, timeout_s: float = 30.0):
        return self.call("Runtime.evaluate", timeout_s, expression=expression,
                         returnByValue=True).get("result", {}).get("value")

    def viewer_state(self, timeout_s: float = 30.0) -> dict:
        """{"shown": the viewer's canvas is up, "text": the page's centre text}."""
        raw = self.evaluate(VIEWER_STATE_JS, timeout_s)
        return json.loads(raw) if isinstance(raw, str) else {"shown": False, "text": ""}

    def screenshot(self, timeout_s: float = 30.0) -> bytes:
        return base64.b64decode(self.call("Page.captureScreenshot", timeout_s, format="png")["data"])

    def close(self) -> None:
        end_group(self.proc, 20.0, kill_wait_s=20.0)
        for fd in (self._to_chrome, self._from_chrome):
            os.close(fd)
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> "Chromium":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
