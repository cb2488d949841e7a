"""The drive page's screenshots for docs/drive.md, made in headless Chromium (Debian's, as the
browser tests): docs/img/drive.png (what the driver sees: the robot's senses only) and
docs/img/drive-map.png (with --show-map). Each drives the robot forward for a while in
the city, then photographs the page with the key still held; the run goes to a temporary
folder.

    python docs/drive_screenshot.py
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.browser_support import chromium, missing, wait_for  # noqa: E402

SHOTS = {"drive.png": [], "drive-map.png": ["--show-map"]}


def screenshot(target: Path, options: list[str]) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    out = Path(tempfile.mkdtemp(prefix="drive-shot-")) / "drive"
    command = [sys.executable, "-m", "appraisal_flow", "drive", "--world", "city"]
    command += ["--graph", "exp2", "--steps", "100000", "--out", str(out), *options]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        url = re.search(r"http://\S+/", process.stdout.readline())[0]
        with chromium() as browser:
            browser.set_window_size(1150, 900)
            browser.get(url)
            wait_for(browser, "return window.drive.frames > 3")
            keys = ActionChains(browser)
            keys.key_down(Keys.ARROW_UP).pause(3.0).key_down(Keys.ARROW_LEFT).pause(1.0)
            keys.key_up(Keys.ARROW_LEFT).pause(1.2).perform()
            time.sleep(0.3)
            browser.save_screenshot(str(target))
            ActionChains(browser).key_up(Keys.ARROW_UP).perform()
    finally:
        process.terminate()
        process.wait(120)
    print(f"wrote {target}")


def main() -> None:
    why = missing()
    if why:
        sys.exit(f"cannot make the screenshots: {why}")
    for name, options in SHOTS.items():
        screenshot(ROOT / "docs" / "img" / name, options)


if __name__ == "__main__":
    main()
