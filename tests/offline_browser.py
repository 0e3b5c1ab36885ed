"""A headless Chromium (Debian's, driven by Playwright) that may load only local pages.

Used by the report and site tests: every request that is not file:// or to 127.0.0.1/localhost is
aborted and recorded, so a page that needs the network shows it. Without Chromium or Playwright the
tests skip, except on CI (CI=true), where a skip would hide a failure.
"""
import os
import shutil
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlparse

import pytest

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
LOCAL_HOSTS = {"127.0.0.1", "localhost", "[::1]", "::1"}
# Resolves once MathJax 3 has typeset the page (or at once where the page has no MathJax).
WAIT_FOR_MATHJAX = """async () => {
    for (let i = 0; i < 200 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++)
        await new Promise(r => setTimeout(r, 50));
    if (window.MathJax && MathJax.startup) await MathJax.startup.promise;
}"""


def require_browser():
    """Skip the test (fail it on CI) unless Chromium and Python Playwright are there."""
    reason = None
    if CHROMIUM is None:
        reason = "Debian's Chromium (/usr/bin/chromium) is not installed: apt-get install chromium"
    else:
        try:
            import playwright.sync_api  # noqa: F401
        except ImportError:
            reason = "Python Playwright is not installed (pip install -e '.[test]')"
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"browser test cannot run on CI: {reason}")
        pytest.skip(reason)


def is_local(url):
    """Return True for a file:// or data: URL or one on this machine's loopback."""
    parsed = urlparse(url)
    return parsed.scheme in ("file", "data", "blob", "about") or parsed.hostname in LOCAL_HOSTS


@contextmanager
def offline_page():
    """Yield (page, blocked) of a headless Chromium whose non-local requests are aborted into blocked."""
    require_browser()
    from playwright.sync_api import sync_playwright
    blocked = []

    def route(request_route):
        if is_local(request_route.request.url):
            request_route.continue_()
        else:
            blocked.append(request_route.request.url)
            request_route.abort()

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True,
                                    args=["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                                          "--disable-component-update", "--no-first-run", "--disable-sync"])
        try:
            context = browser.new_context()
            context.route("**/*", route)
            yield context.new_page(), blocked
        finally:
            browser.close()


def rendered(page, url):
    """Open url, wait for MathJax; return (number of typeset equations, visible text, number of images)."""
    page.goto(url, wait_until="load")
    page.evaluate(WAIT_FOR_MATHJAX)
    equations = page.locator("mjx-container").count()
    text = page.evaluate("() => document.body.innerText")
    images = page.evaluate("() => [...document.images].filter(i => i.complete && i.naturalWidth > 0).length")
    return equations, text, images
