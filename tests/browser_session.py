"""One JupyterLab and one Chromium per pytest worker, shared by every browser test (session scope).

``tests/conftest.py`` imports the fixtures below, so that each worker starts them once:

- ``scratch``: a scratch folder (HOME, TMPDIR, Chromium's profile, the served copy).
- ``browser``: a Playwright persistent context of Debian's Chromium at 1280x720.
- ``lab``: a :class:`Lab` serving a temporary copy of ``notebooks/`` on 127.0.0.1. A test (or a
  module's fixture, as in test_browser.py, whose tests share one page and each move only their own
  explorer) writes its own copy of the notebook it runs (``lab.copy``, ``lab.write``), opens it in a
  fresh Lab layout with the file browser open (the Lab's default), and shuts its kernels down after
  it (``lab.shutdown_kernels()``), so no test sees another test's or module's kernel, layout or edits.

Without Chromium or Playwright the fixtures skip the test, except on CI (CI=true), where a skip would
hide a failure (``offline_browser.require_browser``).
"""
import contextlib
import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from helpers import free_port
from offline_browser import CHROMIUM, require_browser

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts"
TOKEN = "maneuverlib-browser-test"
VIEWPORT = {"width": 1280, "height": 720}
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def wait_for_url(url, process, timeout_s=90):
    """Return once url answers (any HTTP status); raise if process exits or time runs out."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"server exited early with code {process.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except urllib.error.HTTPError:   # an answer, even "not found", means the server is up
            return
        except OSError:
            time.sleep(0.2)
    raise TimeoutError(f"{url} did not answer within {timeout_s} s")


def scratch_env(scratch):
    """Return the environment of the servers: HOME and TMPDIR in scratch, quiet Lab settings."""
    home = scratch / "home"
    settings = home / ".jupyter" / "lab" / "user-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True, exist_ok=True)
    (settings / "notification.jupyterlab-settings").write_text(
        json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    (scratch / "tmp").mkdir(exist_ok=True)
    env = dict(os.environ, HOME=str(home), TMPDIR=str(scratch / "tmp"),
               JUPYTERLAB_SETTINGS_DIR=str(home / ".jupyter" / "lab" / "user-settings"))
    env.pop("MPLBACKEND", None)
    return env


def start(command, env, log_path, url, cwd=None):
    """Start a server in its own process group; return (process, log file) once url answers."""
    log = open(log_path, "w")  # noqa: SIM115 - the server writes to it until it is stopped
    process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                               cwd=cwd)
    try:
        wait_for_url(url, process)
    except Exception:
        stop(process, log)
        raise
    return process, log


def stop(process, log):
    """Stop a server started by start (SIGTERM to its group, SIGKILL after 15 s)."""
    os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=5)
    log.close()


class Lab:
    """A JupyterLab on 127.0.0.1 serving a copy of the notebooks (one per pytest worker)."""

    def __init__(self, port, served):
        self.port, self.served = port, served
        self._copies = itertools.count(1)

    def url(self, path, **query):
        """Return the URL of path on this Lab, with the token."""
        extra = "".join(f"&{k}" if v is True else f"&{k}={v}" for k, v in query.items())
        return f"http://127.0.0.1:{self.port}/{path}?token={TOKEN}{extra}"

    def api(self, method, path):
        """Return the decoded JSON answer of a REST call (None for an empty answer)."""
        request = urllib.request.Request(self.url(f"api/{path}"), method=method)
        with urllib.request.urlopen(request, timeout=30) as answer:
            body = answer.read()
        return json.loads(body) if body else None

    def copy(self, notebook, source=None):
        """Copy a notebook of notebooks/ (or the file source) under a new name; return its path on the Lab."""
        stem = Path(notebook).stem
        name = f"{stem}-{next(self._copies)}.ipynb"
        shutil.copyfile(source or self.served / "notebooks" / notebook, self.served / "notebooks" / name)
        return f"notebooks/{name}"

    def write(self, name, notebook):
        """Write an nbformat notebook into the served notebooks/ under a new name; return its Lab path."""
        import nbformat
        stem = Path(name).stem
        path = self.served / "notebooks" / f"{stem}-{next(self._copies)}.ipynb"
        nbformat.write(notebook, path)
        return f"notebooks/{path.name}"

    def shutdown_kernels(self):
        """Shut down every kernel of this Lab (a test's kernels must not outlive it: 200 MB each)."""
        for kernel in self.api("GET", "kernels") or []:
            with contextlib.suppress(urllib.error.HTTPError):
                self.api("DELETE", f"kernels/{kernel['id']}")


@pytest.fixture(scope="session")
def scratch(tmp_path_factory):
    """Return the scratch folder of this worker's browser tests (skips without Chromium)."""
    require_browser()
    return tmp_path_factory.mktemp("browser")


@pytest.fixture(scope="session")
def browser(scratch):
    """Yield this worker's Playwright browser context (Debian's Chromium, 1280x720)."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(scratch / "profile"), executable_path=CHROMIUM, headless=True, viewport=VIEWPORT,
            args=CHROMIUM_ARGS)
        context.set_default_timeout(60_000)
        try:
            yield context
        finally:
            context.close()


@pytest.fixture(scope="session")
def lab(scratch):
    """Yield this worker's Lab (a copy of notebooks/ served on a free port); stop it at the end."""
    served = scratch / "course"
    shutil.copytree(ROOT / "notebooks", served / "notebooks")
    port = free_port()
    command = [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", f"--port={port}",
               "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={TOKEN}",
               f"--ServerApp.root_dir={served}", "--LabApp.news_url=None", "--ServerApp.open_browser=False"]
    process, log = start(command, scratch_env(scratch), scratch / "lab.log",
                         f"http://127.0.0.1:{port}/api/status?token={TOKEN}")
    try:
        yield Lab(port, served)
    finally:
        stop(process, log)


def kernels_of(pid):
    """Return the pids of the kernel processes a server process started (its ipykernel children)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            command = (entry / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid and b"ipykernel" in command:
            found.append(int(entry.name))
    return sorted(found)


def cpu_ticks(pids):
    """Return the CPU time (clock ticks) the processes have used so far."""
    total = 0
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += int(fields[11]) + int(fields[12])
    return total


class Dashboard:
    """demo/dashboard.ipynb served by Voila as `make demo` serves it (one per pytest worker)."""

    def __init__(self, process, log_path, port, pool_size):
        self.process, self.log_path, self.pool_size = process, log_path, pool_size
        self.url = f"http://127.0.0.1:{port}/"

    def kernels(self):
        """Return the pids of the server's kernels (the pre-heated pool and the pages')."""
        return kernels_of(self.process.pid)

    def wait_until_warm(self, timeout_s=300):
        """Return once the pool is full and no kernel has used CPU for 2 s (the dashboard has run)."""
        deadline = time.monotonic() + timeout_s
        last, quiet_since = None, None
        while time.monotonic() < deadline:
            kernels = self.kernels()
            if len(kernels) >= self.pool_size and "is filled" in self.log_path.read_text():
                ticks = cpu_ticks(kernels)
                if ticks != last:
                    last, quiet_since = ticks, time.monotonic()
                elif time.monotonic() - quiet_since >= 2.0:
                    return
            time.sleep(0.25)
        raise TimeoutError(f"the dashboard's kernel pool was not warm within {timeout_s} s")

    def settled_kernels(self, count, timeout_s, quiet_s=2.0):
        """Return the set of the server's kernels once there are count of them and none came or went
        for quiet_s; raise AssertionError after timeout_s."""
        start_s, last, since = time.monotonic(), None, None
        while time.monotonic() - start_s < timeout_s:
            kernels = set(self.kernels())
            if kernels != last:
                last, since = kernels, time.monotonic()
            elif len(kernels) == count and time.monotonic() - since >= quiet_s:
                return kernels
            time.sleep(0.25)
        raise AssertionError(f"{len(self.kernels())} kernels, not a settled {count}, within {timeout_s:.0f} s")

    def wait_for_kernels(self, count, timeout_s):
        """Return the seconds until the server has count kernels; raise AssertionError after timeout_s."""
        start_s = time.monotonic()
        while time.monotonic() - start_s < timeout_s:
            if len(self.kernels()) == count:
                return time.monotonic() - start_s
            time.sleep(0.5)
        raise AssertionError(f"{len(self.kernels())} kernels {timeout_s:.0f} s after the pages closed, "
                             f"expected the pool's {count}")


@pytest.fixture(scope="session")
def dashboard(scratch):
    """Yield this worker's Dashboard (Voila on a free port, signed, pre-heated); stop it at the end."""
    pytest.importorskip("voila", reason="the demo extra is not installed (pip install -e '.[demo]')")
    from maneuverlib.course import demo
    port, folder, notebook = free_port(), scratch / "voila", ROOT / "demo" / "dashboard.ipynb"
    demo.sign(notebook, folder)   # as `make demo` does before it starts Voila
    command, env = demo.voila_command(notebook, port, folder)
    env.update({k: v for k, v in scratch_env(scratch).items() if k in ("HOME", "TMPDIR")})
    log_path = scratch / "voila.log"
    process, log = start(command, env, log_path, f"http://127.0.0.1:{port}/voila/static/")
    server = Dashboard(process, log_path, port, demo.POOL_SIZE)
    try:
        yield server
    finally:
        kernels = server.kernels()
        stop(process, log)
        for pid in kernels:   # a kernel the server did not stop in time
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
