"""Headless Chromium for the viewer's tests and benchmark (selenium with the
system's chromium and chromedriver; nothing is downloaded)."""

from __future__ import annotations

import shutil
import time
from pathlib import Path

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")


def find_browser() -> tuple[str, str] | None:
    """(chromium, chromedriver) paths, or None when either is missing."""
    browser = next((p for p in map(shutil.which, CHROMIUM_NAMES) if p), None)
    driver = shutil.which("chromedriver") or next(
        (p for p in ("/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver") if Path(p).exists()), None)
    return (browser, driver) if browser and driver else None


def headless_chrome(width: int = 1100, height: int = 1000, downloads: str | Path | None = None):
    """A selenium driver of headless Chromium that keeps the console log. Its
    viewport is exactly ``width`` x ``height`` CSS pixels (the window's toolbar
    would take some); files it downloads go to ``downloads``."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    found = find_browser()
    if found is None:
        raise RuntimeError("chromium and chromedriver are not installed (on Debian: apt-get install chromium "
                           "chromium-driver)")
    options = webdriver.ChromeOptions()
    options.binary_location = found[0]
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                f"--window-size={width},{height}", "--force-device-scale-factor=1", "--hide-scrollbars"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(found[1]), options=options)
    set_viewport(driver, width, height)
    if downloads is not None:
        driver.execute_cdp_cmd("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(Path(downloads).resolve())})
    return driver


def set_viewport(driver, width: int, height: int) -> None:
    """Make the page's viewport ``width`` x ``height`` CSS pixels at 1 device pixel each."""
    driver.set_window_size(width, height + 200)  # room for the toolbar, so the override is not clipped
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})


def open_viewer(driver, path: str | Path, timeout: float = 20.0) -> None:
    """Load a viewer page and wait until it has decoded its data and drawn."""
    driver.get(Path(path).resolve().as_uri())
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if driver.execute_script("return !!(window.uavViewer && window.uavViewer.ready)"):
            return
        time.sleep(0.05)
    raise TimeoutError(f"the viewer {path} was not ready after {timeout:.0f} s")


def screenshot(html: str | Path, png: str | Path, step: int | None = None, window=(1280, 720)) -> Path:
    """A screenshot of a viewer page at ``step`` in a ``window`` viewport (how docs/viewer.png is made)."""
    d = headless_chrome(*window)
    try:
        open_viewer(d, html)
        if step is not None:
            d.execute_script("window.uavViewer.setStep(arguments[0])", int(step))
        errors = [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]
        if errors:
            raise RuntimeError(f"the viewer logged errors: {errors}")
        Path(png).parent.mkdir(parents=True, exist_ok=True)
        d.save_screenshot(str(png))
    finally:
        d.quit()
    return Path(png)


if __name__ == "__main__":  # python -m uavsearch.replay.browser VIEWER.html SHOT.png [STEP] [1280x720]
    import sys

    args = sys.argv[1:]
    if not 2 <= len(args) <= 4:
        raise SystemExit("usage: python -m uavsearch.replay.browser VIEWER.html SHOT.png [STEP] [WIDTHxHEIGHT]")
    size = tuple(int(v) for v in (args[3] if len(args) > 3 else "1280x720").split("x"))
    print(screenshot(args[0], args[1], int(args[2]) if len(args) > 2 else None, size))
