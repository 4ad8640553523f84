"""Headless Chromium (Debian's package) driven over --remote-debugging-pipe: the DevTools
protocol as NUL-separated JSON on fds 3 and 4, standard library only. Opens a page, waits
until its picture stops changing, and saves a PNG. The flags are those this machine needs
(no sandbox as root, no background networking: the network is closed) and a fresh profile."""
from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from arcdrive.clients.compose.processes import end_group

CHROMIUM = shutil.which("chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--remote-debugging-pipe"]


class Chromium:
    """``tmp`` holds the temporary files the browser makes, and goes with it: its
    singleton-socket folder outlives a browser ended by its group, and in the system's /tmp one
    was left behind per run of the suite. (Not under the test's tmp_path: the socket's path
    there is 111 bytes, beyond the 107 a Unix socket's may have, and the browser did not start.)"""

    def __init__(self, profile: Path, size: tuple[int, int] = (1600, 1000)) -> None:
        self.tmp = Path(tempfile.mkdtemp(prefix="arcdrive-chromium-"))
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()
        # the child reads commands on fd 3 and writes replies on fd 4 (dup'd out of the way
        # first, in case a pipe end already is 3 or 4); dup2 leaves them inheritable
        def fds() -> None:
            read_end, write_end = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)
        self.proc = subprocess.Popen(
            [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
             "about:blank"], preexec_fn=fds, close_fds=False,
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            env={**os.environ, "TMPDIR": str(self.tmp)}, start_new_session=True)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf, self._id, self.session = b"", 0, None
        self.console: list[str] = []

    def call(self, method: str, timeout_s: float = 30.0, **params) -> dict:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if self.session and not method.startswith("Target."):
            msg["sessionId"] = self.session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            reply = self._read(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise AssertionError(f"{method}: {reply['error']}")
                return reply.get("result", {})
        raise AssertionError(f"no reply to {method} within {timeout_s} s")

    def _read(self, deadline: float) -> dict:
        while b"\0" not in self._buf:
            if time.monotonic() > deadline:
                return {}
            chunk = os.read(self._from_chrome, 1 << 20)
            if not chunk:
                raise AssertionError("chromium closed its DevTools pipe")
            self._buf += chunk
        raw, self._buf = self._buf.split(b"\0", 1)
        msg = json.loads(raw)
        if msg.get("method") == "Runtime.consoleAPICalled":
            self.console.append(" ".join(str(a.get("value", "")) for a in msg["params"]["args"]))
        return msg

    def open(self, url: str) -> None:
        pages = [t for t in self.call("Target.getTargets")["targetInfos"] if t["type"] == "page"]
        target = pages[0]["targetId"] if pages else self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.call("Runtime.enable")
        self.call("Page.enable")
        self.call("Page.navigate", url=url)

    def screenshot(self) -> bytes:
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def still_screenshot(self, png: Path, timeout_s: float = 120.0, every_s: float = 2.0) -> None:
        """Save the first screenshot that equals the one before it."""
        previous, deadline = None, time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                shot = self.screenshot()
            except AssertionError:  # between documents while the page navigates
                time.sleep(every_s)
                continue
            if shot == previous:
                png.write_bytes(shot)
                return
            previous = shot
            time.sleep(every_s)
        png.write_bytes(previous or b"")
        raise AssertionError(f"the page kept changing for {timeout_s} s")

    def close(self) -> None:
        end_group(self.proc, 20.0, kill_wait_s=20.0)
        for fd in (self._to_chrome, self._from_chrome):
            os.close(fd)
        self.proc.stderr.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> "Chromium":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
