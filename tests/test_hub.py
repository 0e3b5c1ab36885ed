"""A class on a JupyterHub: release, fetch, answer, submit, collect, autograde, feedback, through the hub.

`maneuverlib.course.hub.prepare` lays out the hub of `make hub` (jupyterhub from PyPI, the proxy from
npm, three students and an instructor, nbgrader's exchange); the test starts it and, with the hub's
REST API, starts every user's server and gets each student a token. The instructor works with
nbgrader's commands in the course folder; each student works only through their own server behind
the hub's proxy: the contents API to read and write notebooks, nbgrader's assignment-list API to
fetch, submit and fetch feedback. One student answers right, one wrong (the drag without abs()), one
leaves the blanks: 2, 1 and 0 of 2 points. Without jupyterhub or npm the test skips - except on CI
(CI=true), where a skip would hide a failure.
"""
import os
import secrets
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

import nbformat
import pytest

from maneuverlib.course.hub import ASSIGNMENT, COURSE_ID, INSTRUCTOR, free_port, prepare

ROOT = Path(__file__).resolve().parent.parent
STUDENTS = ("ada", "bob", "cyd")
pytestmark = pytest.mark.slow


def _skip_or_fail(reason):
    if os.environ.get("CI"):
        pytest.fail(f"hub test cannot run on CI: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def hub(tmp_path_factory):
    """Yield (Hub, requests session with the admin service token) of a running hub; stop it afterwards."""
    requests = pytest.importorskip("requests")
    if not (Path(sys.executable).parent / "jupyterhub").exists():
        _skip_or_fail("jupyterhub is not installed: pip install -c constraints.txt -e '.[hub]'")
    proxy_dir = ROOT / "build" / "cache" / "hub-proxy"
    if shutil.which("npm") is None and not (proxy_dir / "node_modules").exists():
        _skip_or_fail("npm is needed once to install configurable-http-proxy (Debian: apt-get install npm)")
    root = tmp_path_factory.mktemp("hub")
    hub = prepare(root, students=STUDENTS, port=free_port(), service_token=secrets.token_hex(16),
                  proxy_dir=proxy_dir)
    log = open(root / "jupyterhub.log", "w", encoding="utf-8")  # noqa: SIM115 - closed at teardown
    process = subprocess.Popen(hub.command(), cwd=root, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    session = requests.Session()
    session.headers["Authorization"] = f"token {hub.service_token}"
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                if session.get(f"{hub.url}/hub/api/", timeout=5).status_code == 200:
                    break
            except requests.ConnectionError:
                pass
            if process.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"the hub did not start:\n{(root / 'jupyterhub.log').read_text()[-3000:]}")
            time.sleep(0.3)
        yield hub, session
    finally:
        process.send_signal(signal.SIGTERM)        # the hub stops the users' servers and the proxy
        try:
            process.wait(timeout=120)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()                          # reaped: no zombie, no ResourceWarning
        log.close()


def _start_servers(hub, session, users):
    """Start each user's server through the hub's REST API; return {user: a token of that user}."""
    for user in users:
        r = session.post(f"{hub.url}/hub/api/users/{user}/server", timeout=30)
        assert r.status_code in (201, 202), (user, r.status_code, r.text)
    deadline, pending = time.monotonic() + 180, set(users)
    while pending:
        for user in sorted(pending):
            servers = session.get(f"{hub.url}/hub/api/users/{user}", timeout=10).json()["servers"]
            if servers.get("", {}).get("ready"):
                pending.discard(user)
        assert time.monotonic() < deadline, f"servers not ready: {pending}\n" + \
            (hub.root / "jupyterhub.log").read_text()[-3000:]
        time.sleep(0.5)
    tokens = {}
    for user in users:
        r = session.post(f"{hub.url}/hub/api/users/{user}/tokens", json={"note": "hub test", "expires_in": 900},
                         timeout=10)
        assert r.status_code == 201, r.text
        tokens[user] = r.json()["token"]
    return tokens


def _as(session_factory, token):
    s = session_factory()
    s.headers["Authorization"] = f"token {token}"
    return s


def _nbgrader(hub, *args):
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    done = subprocess.run([str(Path(sys.executable).parent / "nbgrader"), *args], cwd=hub.course, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout + done.stderr


def test_a_class_goes_from_release_to_feedback_through_the_hub(hub):
    import requests
    hub, admin = hub
    tokens = _start_servers(hub, admin, [*STUDENTS, INSTRUCTOR])
    students = {name: _as(requests.Session, tokens[name]) for name in STUDENTS}
    base = {name: f"{hub.url}/user/{name}" for name in [*STUDENTS, INSTRUCTOR]}

    # every student's server opens on the course map of the hand-out; the instructor's on the course
    for name, s in students.items():
        r = s.get(f"{base[name]}/", allow_redirects=False, timeout=30)
        assert r.status_code in (301, 302), r.status_code
        assert urlsplit(r.headers["Location"]).path == f"/user/{name}/lab/tree/00_course.ipynb", r.headers
        listing = {item["name"] for item in s.get(f"{base[name]}/api/contents/", timeout=30).json()["content"]}
        assert {"00_course.ipynb", "01_free_fall.ipynb", "data", "docs"} <= listing
    teacher = _as(requests.Session, tokens[INSTRUCTOR])
    r = teacher.get(f"{base[INSTRUCTOR]}/api/contents/nbgrader_config.py", timeout=30)
    assert r.status_code == 200
    assert students["ada"].get(f"{base[INSTRUCTOR]}/api/contents/", timeout=30).status_code in (403, 404)

    # the instructor releases
    _nbgrader(hub, "generate_assignment", ASSIGNMENT, "--force")
    _nbgrader(hub, "release_assignment", ASSIGNMENT, "--force")
    source = {}
    for path in (hub.course / "source" / ASSIGNMENT).glob("*.ipynb"):
        for cell in nbformat.read(path, as_version=4).cells:
            meta = cell.metadata.get("nbgrader", {})
            if meta.get("solution"):
                source[meta["grade_id"]] = cell.source
    assert len(source) == 2

    # the students fetch, answer (right, wrong, blank) and submit - each through their own server
    wrong = {gid: text.replace("abs(zdot) * zdot", "zdot**2") for gid, text in source.items()}
    assert wrong != source
    answers = {"ada": source, "bob": wrong, "cyd": {}}
    body = {"assignment_id": ASSIGNMENT, "course_id": COURSE_ID}
    for name, s in students.items():
        r = s.post(f"{base[name]}/assignments/fetch", json=body, timeout=60)
        assert r.status_code == 200, r.text
        assert any(a["assignment_id"] == ASSIGNMENT and a["status"] == "fetched" for a in r.json()["value"]), r.text
        url = f"{base[name]}/api/contents/{ASSIGNMENT}/01_free_fall.ipynb"
        model = s.get(url, timeout=30).json()
        nb = nbformat.from_dict(model["content"])
        for cell in nb.cells:
            gid = cell.metadata.get("nbgrader", {}).get("grade_id")
            if gid in answers[name]:
                cell.source = answers[name][gid]
        r = s.put(url, json={"type": "notebook", "format": "json", "content": nb}, timeout=30)
        assert r.status_code == 200, r.text
        r = s.post(f"{base[name]}/assignments/submit", json=body, timeout=60)
        assert r.status_code == 200 and '"success": false' not in r.text, r.text
    inbound = sorted(p.name.split("+")[0] for p in (hub.exchange / COURSE_ID / "inbound").iterdir())
    assert inbound == sorted(STUDENTS)                    # each submission carries its hub user's name

    # the instructor collects, autogrades, generates and releases feedback
    _nbgrader(hub, "collect", ASSIGNMENT)
    start = time.perf_counter()
    out = _nbgrader(hub, "autograde", ASSIGNMENT, "--force")
    autograde_s = time.perf_counter() - start
    out += _nbgrader(hub, "generate_feedback", ASSIGNMENT, "--force")
    out += _nbgrader(hub, "release_feedback", ASSIGNMENT)
    for noise in ("SAWarning", "without encryption", "Alternative text is missing"):
        assert noise not in out, noise
    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{hub.course / 'gradebook.db'}") as gradebook:
        scores = {name: (gradebook.find_submission(ASSIGNMENT, name).score,
                         gradebook.find_submission(ASSIGNMENT, name).max_score) for name in STUDENTS}
    print(f"hub: autograde {autograde_s:.1f} s for {len(STUDENTS)} students ({autograde_s / len(STUDENTS):.1f} s "
          f"each), load {os.getloadavg()[0]:.1f}; scores {scores}")
    assert scores == {"ada": (2.0, 2.0), "bob": (1.0, 2.0), "cyd": (0.0, 2.0)}

    # the students fetch their feedback
    for name, s in students.items():
        r = s.post(f"{base[name]}/assignments/fetch_feedback", json=body, timeout=60)
        assert r.status_code == 200, r.text
        folder = s.get(f"{base[name]}/api/contents/{ASSIGNMENT}/feedback", timeout=30).json()["content"]
        assert len(folder) == 1, folder                  # one timestamped feedback folder
        page = s.get(f"{base[name]}/api/contents/{folder[0]['path']}/01_free_fall.html", timeout=30)
        assert page.status_code == 200, page.text
        expected = scores[name][0]
        assert f"{expected:g} / 2" in page.json()["content"] or f"Score: {expected}" in page.json()["content"]
