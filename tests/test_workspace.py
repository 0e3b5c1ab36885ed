"""`make lab`: the student works on a personal copy (workspace/), never on the course's notebooks.

Unit tests pin the sync rules and the Lab's command line; one browser test starts the Lab the way
`make lab` does, runs a notebook to the end in Chromium, saves it, and checks that only the
student's copy changed.
"""
import contextlib
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest
from helpers import free_port as _free_port
from offline_browser import CHROMIUM, require_browser

from maneuverlib.course import lab
from maneuverlib.course.workspace import BASE, describe, sync_workspace

ROOT = Path(__file__).resolve().parent.parent


def make_course(folder, names=("01_a", "02_b")):
    """Write a tiny course (notebooks/ and data/) into folder; return (notebooks, data)."""
    notebooks, data = folder / "notebooks", folder / "data"
    notebooks.mkdir(parents=True)
    (data / "trials").mkdir(parents=True)
    for name in names:
        nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(f"print('{name}')")]),
                       notebooks / f"{name}.ipynb")
    return notebooks, data


def test_first_sync_copies_every_notebook_and_links_the_data(tmp_path):
    notebooks, data = make_course(tmp_path)
    sync = sync_workspace(tmp_path / "ws", notebooks, data, today="2027-01-10")
    assert [p.name for p in sync.created] == ["01_a.ipynb", "02_b.ipynb"] and sync.offered == ()
    assert (tmp_path / "ws" / "01_a.ipynb").read_bytes() == (notebooks / "01_a.ipynb").read_bytes()
    assert (tmp_path / "ws" / "data").resolve() == data.resolve()
    assert (tmp_path / "ws" / "data" / "trials").is_dir()
    assert "2 course notebook(s) copied" in describe(sync, tmp_path)[0]


def test_a_students_copy_is_never_overwritten_and_an_update_is_offered_beside_it_once(tmp_path):
    notebooks, data = make_course(tmp_path)
    ws = tmp_path / "ws"
    sync_workspace(ws, notebooks, data, today="2027-01-10")
    (ws / "01_a.ipynb").write_text("my work")                     # the student ran and saved it
    assert sync_workspace(ws, notebooks, data).created == ()      # nothing new, nothing offered
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print('v2')")]),
                   notebooks / "01_a.ipynb")                      # the course changed (git pull)
    sync = sync_workspace(ws, notebooks, data, today="2027-02-01")
    assert [p.name for p in sync.offered] == ["01_a.updated-2027-02-01.ipynb"]
    assert (ws / "01_a.ipynb").read_text() == "my work"
    assert "v2" in (ws / "01_a.updated-2027-02-01.ipynb").read_text()
    assert "beside your copy" in describe(sync, tmp_path)[0]
    assert sync_workspace(ws, notebooks, data, today="2027-02-01").offered == ()   # offered once
    (notebooks / "01_a.ipynb").write_text((notebooks / "01_a.ipynb").read_text().replace("v2", "v3"))
    again = sync_workspace(ws, notebooks, data, today="2027-02-01")
    assert [p.name for p in again.offered] == ["01_a.updated-2027-02-01-2.ipynb"]   # the first offer stays


def test_an_unchanged_copy_gets_no_offer_and_a_new_course_notebook_is_copied(tmp_path):
    notebooks, data = make_course(tmp_path)
    ws = tmp_path / "ws"
    sync_workspace(ws, notebooks, data)
    (ws / BASE / "02_b.ipynb").unlink()                           # e.g. a workspace from before the base record
    make_course(tmp_path / "more", names=("03_c",))
    (notebooks / "03_c.ipynb").write_bytes((tmp_path / "more" / "notebooks" / "03_c.ipynb").read_bytes())
    sync = sync_workspace(ws, notebooks, data)
    assert [p.name for p in sync.created] == ["03_c.ipynb"] and sync.offered == ()


def test_lab_command_serves_the_workspace_on_localhost_with_a_fixed_port_and_token(tmp_path):
    argv = lab.lab_command(tmp_path, 8888, "abc", open_browser=False, is_root=True)
    assert argv[:3] == [sys.executable, "-m", "jupyterlab"]
    for option in (f"--ServerApp.root_dir={tmp_path}", "--ServerApp.ip=localhost", "--ServerApp.port=8888",
                   "--ServerApp.port_retries=0", "--IdentityProvider.token=abc", "--no-browser", "--allow-root"):
        assert option in argv
    assert "--no-browser" not in lab.lab_command(tmp_path, 8888, "abc", open_browser=True, is_root=False)


def test_a_browser_is_opened_only_where_there_is_a_display():
    assert not lab.has_display({}, "linux")
    assert lab.has_display({"DISPLAY": ":0"}, "linux") and lab.has_display({"WAYLAND_DISPLAY": "w"}, "linux")
    assert lab.has_display({}, "darwin")


def test_news_and_update_checks_are_switched_off_in_the_environment_not_the_home(tmp_path):
    path = lab.overrides_path(tmp_path)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"@jupyterlab/other:plugin": {"x": 1}}))
    lab.write_overrides(tmp_path)
    settings = json.loads(path.read_text())
    assert settings["@jupyterlab/apputils-extension:notification"] == {"fetchNews": "false", "checkForUpdates": False}
    assert settings["@jupyterlab/other:plugin"] == {"x": 1}
    assert path.is_relative_to(tmp_path)


def test_dry_run_prints_the_url_the_tunnel_and_how_to_stop(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("COURSE_LAB_TOKEN", "t0ken")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(lab, "write_overrides", lambda: None)
    assert lab.main(["--workspace", str(tmp_path / "ws"), "--port", "8899", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "    http://localhost:8899/lab?token=t0ken\n" in out
    assert "ssh -L 8899:localhost:8899" in out and "Ctrl-C twice" in out and "--no-browser" in out


def _digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.mark.browser
@pytest.mark.slow
def test_run_all_and_save_in_the_lab_changes_only_the_students_copy(tmp_path):
    require_browser()
    from playwright.sync_api import sync_playwright
    course = {p.name: _digest(p) for p in (ROOT / "notebooks").glob("*.ipynb")}
    ws, port, token = tmp_path / "workspace", _free_port(), "workspace-test"
    home = tmp_path / "home"
    (home / "tmp").mkdir(parents=True)
    env = dict(os.environ, HOME=str(home), TMPDIR=str(home / "tmp"), COURSE_LAB_TOKEN=token)
    env.pop("MPLBACKEND", None)
    env.pop("DISPLAY", None)
    log = open(tmp_path / "lab.log", "w")  # noqa: SIM115 - the server writes to it until it is killed
    server = subprocess.Popen([sys.executable, "-m", "maneuverlib.course.lab", "--workspace", str(ws),
                               "--port", str(port)], env=env, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/contents/data/trials?token={token}",
                                            timeout=2) as answer:
                    trials = [item["name"] for item in json.load(answer)["content"]]
                break
            except OSError:
                assert server.poll() is None and time.monotonic() < deadline, (tmp_path / "lab.log").read_text()
                time.sleep(0.3)
        assert any(name.endswith(".csv") for name in trials)      # the file browser reaches data/trials
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True,
                                        args=["--no-sandbox", "--disable-gpu", "--no-first-run",
                                              "--disable-background-networking", "--disable-component-update"])
            try:
                page = browser.new_page(viewport={"width": 1300, "height": 900})
                page.set_default_timeout(90_000)
                page.goto(f"http://127.0.0.1:{port}/lab/tree/01_free_fall.ipynb?token={token}")
                page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for()
                page.get_by_role("menuitem", name="Run", exact=True).click()
                page.locator('li[data-command="runmenu:run-all"]').click()
                page.locator(".jp-OutputArea-output img").first.wait_for()
                page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for()
                page.keyboard.press("Control+s")                    # what autosave does after 120 s
                deadline = time.monotonic() + 30
                while not any(c.get("outputs") for c in json.loads((ws / "01_free_fall.ipynb").read_text())["cells"]):
                    assert time.monotonic() < deadline, "the notebook was not saved"
                    page.wait_for_timeout(200)
            finally:
                browser.close()
    finally:
        server.send_signal(signal.SIGTERM)        # the server shuts its kernels down itself
        try:
            server.wait(timeout=20)
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(server.pid, signal.SIGKILL)   # anything left of the session
        log.close()
    assert {p.name: _digest(p) for p in (ROOT / "notebooks").glob("*.ipynb")} == course
    output = (tmp_path / "lab.log").read_text().split("received signal")[0]   # what a student saw while working
    assert "http://localhost:" in output and "Ctrl-C twice" in output
    assert "WARNING" not in output and "[W " not in output and "Warning" not in output, output
