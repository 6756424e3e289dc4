"""Screenshots of replay HTML files in headless Chromium (shared by the replay tests).

Chromium is driven over its DevTools protocol on a pipe (``--remote-debugging-pipe``) in
real time: ``--screenshot`` with ``--virtual-time-budget`` hangs in about one run of eight
on a replay with large meshes, its virtual time never running out. Here the page is
captured once it has stopped changing.
"""

import base64
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists()
                                        else None)
#: Viewport of the screenshots [px].
WIDTH, HEIGHT = 800, 600
#: The page counts as drawn when two captures this far apart [s] are identical, at least
#: MIN_SETTLE_S after its load event; a browser not done after TIMEOUT_S is killed and
#: started again, up to ATTEMPTS times.
INTERVAL_S, MIN_SETTLE_S, TIMEOUT_S, ATTEMPTS = 1.5, 3.0, 90.0, 3


class _DevTools:
    """A headless Chromium and its DevTools protocol: NUL-terminated JSON over fds 3 and 4."""

    def __init__(self, profile: Path, deadline: float):
        self.deadline = deadline
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def wire_pipes():
            os.dup2(to_browser_r, 3)
            os.dup2(from_browser_w, 4)

        cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
               "--disable-dev-shm-usage", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update",
               "--disable-sync", f"--user-data-dir={profile}", "--remote-debugging-pipe",
               "about:blank"]
        self.process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, pass_fds=(3, 4),
                                        preexec_fn=wire_pipes,  # noqa: PLW1509 (only dup2)
                                        start_new_session=True)
        os.close(to_browser_r)
        os.close(from_browser_w)
        os.set_blocking(self._from_browser, False)
        self._buffer = b""
        self._next_id = 0
        self.session = None

    def call(self, method: str, **params) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if self.session is not None:
            message["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        reply = self.wait_for(lambda m, i=self._next_id: m.get("id") == i)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def wait_for(self, wanted) -> dict:
        import select

        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                message = json.loads(raw)
                if wanted(message):
                    return message
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("headless Chromium did not answer in time")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError("headless Chromium closed its DevTools pipe")
                self._buffer += chunk

    def close(self):
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.process.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)


def _capture(html: Path, profile: Path) -> bytes:
    browser = _DevTools(profile, time.monotonic() + TIMEOUT_S)
    try:
        target = browser.call("Target.createTarget", url="about:blank")["targetId"]
        browser.session = browser.call("Target.attachToTarget", targetId=target,
                                       flatten=True)["sessionId"]
        browser.call("Page.enable")
        browser.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT,
                     deviceScaleFactor=1, mobile=False)
        browser.call("Page.navigate", url=html.resolve().as_uri())
        browser.wait_for(lambda m: m.get("method") == "Page.loadEventFired")
        loaded = time.monotonic()
        previous = None
        while True:
            time.sleep(INTERVAL_S)
            png = base64.b64decode(browser.call("Page.captureScreenshot", format="png")["data"])
            if png == previous and time.monotonic() - loaded >= MIN_SETTLE_S:
                return png
            previous = png
    finally:
        browser.close()


def screenshot(html: Path, png: Path, tmp: Path) -> np.ndarray:
    """RGB pixels (float, 0-255) of ``html`` rendered at 800 x 600 once it has stopped
    changing; a browser that does not get there in time is retried with a fresh profile."""
    from PIL import Image

    for attempt in range(ATTEMPTS):
        try:
            png.write_bytes(_capture(html, tmp / f"profile_{png.stem}_{attempt}"))
            break
        except (TimeoutError, RuntimeError):
            if attempt == ATTEMPTS - 1:
                raise
    return np.asarray(Image.open(png).convert("RGB"), dtype=float)
