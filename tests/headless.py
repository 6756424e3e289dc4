"""Screenshots of replay HTML files in headless Chromium (shared by the replay tests)."""

import shutil
import subprocess
from pathlib import Path

import numpy as np

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists()
                                        else None)
#: Attempts and the time each may take [s]: headless Chromium now and then hangs after (or
#: instead of) writing its screenshot on a loaded machine.
ATTEMPTS, TIMEOUT_S = 3, 90


def screenshot(html: Path, png: Path, tmp: Path) -> np.ndarray:
    """RGB pixels (float, 0-255) of ``html`` rendered at 800 x 600 after 10 s of virtual
    time; a run that times out is retried with a fresh profile unless it wrote the file."""
    from PIL import Image

    for attempt in range(ATTEMPTS):
        profile = tmp / f"profile_{png.stem}_{attempt}"
        cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
               f"--screenshot={png}", "--window-size=800,600", "--virtual-time-budget=10000",
               html.resolve().as_uri()]
        try:
            subprocess.run(cmd, check=True, capture_output=True, timeout=TIMEOUT_S)
            break
        except subprocess.TimeoutExpired:
            if png.exists() and png.stat().st_size > 0:
                break
            if attempt == ATTEMPTS - 1:
                raise
    return np.asarray(Image.open(png).convert("RGB"), dtype=float)
