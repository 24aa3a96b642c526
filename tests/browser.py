"""Headless Chromium for the browser tests: Debian's ``chromium`` package driven by PyPI
``playwright`` through ``executable_path`` (no browser download), with the flags that keep it
quiet and offline."""

from __future__ import annotations

from contextlib import contextmanager

__all__ = ["CHROMIUM", "CHROMIUM_ARGS", "chromium"]

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 # WebGL without a GPU (the studio's textured preview): ANGLE on SwiftShader, allowed
                 # explicitly rather than by today's defaults (Playwright also adds the second flag).
                 # --disable-gpu leaves WebGL on (checked); --use-gl=swiftshader would turn it off.
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


@contextmanager
def chromium():
    """A launched Playwright ``Browser`` (closed on exit)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()
