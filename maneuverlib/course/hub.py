"""A JupyterHub for a class on this machine (`make hub`): students, an instructor, nbgrader's exchange.

Everything lives in one folder (default ``build/hub``)::

    proxy/       configurable-http-proxy from npm (hub/package.json, installed on first use)
    handout/     the stand-alone student hand-out; each student's home starts as a copy of it
    course/      the instructor's nbgrader course (nbgrader_config.py, source/, gradebook.db, ...)
    exchange/    nbgrader's exchange: releases, submissions, feedback
    config/      the students' Jupyter config: nbgrader's exchange, their id, the assignment list
    home/NAME/   each user's folder (SimpleLocalProcessSpawner: every server runs as this OS user)
    jupyterhub_config.py, the passwords file, jupyterhub.sqlite, jupyterhub.log

Students log in with the class password and land on the course map; the instructor logs in with the
admin password and lands on nbgrader's formgrader in the course folder. SimpleLocalProcessSpawner
does not separate users from each other: this hub is for trying the course and its grading on one
machine. A real class uses The Littlest JupyterHub or Zero to JupyterHub (docs/instructor.md).
"""
import argparse
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from .nbcourse import COURSE_ID, import_students, setup_course
from .paths import repository_root
from .student import build_student_edition

STUDENTS = ("student1", "student2", "student3")
INSTRUCTOR = "instructor"
ASSIGNMENT = "m1"
NOTEBOOKS = ("01_free_fall",)
PROXY = Path("node_modules") / ".bin" / "configurable-http-proxy"
ADMIN_SERVICE = "course-admin"
NBGRADER_EXTENSIONS = ("assignment_list", "course_list", "formgrader", "validate_assignment")

STUDENT_NBGRADER_CONFIG = '''\
"""nbgrader for the students of the hub: the exchange, the course, and who submits (the hub's user)."""
import os

c = get_config()  # noqa: F821 - nbgrader provides it
c.Exchange.root = {exchange!r}
c.CourseDirectory.course_id = {course_id!r}
# Every server of this hub runs as one OS user: the student id is the hub's user name.
c.CourseDirectory.student_id = os.environ.get("JUPYTERHUB_USER", "*")
'''

HUB_CONFIG = '''\
"""JupyterHub for the course (written by `python -m maneuverlib.course.hub`; see docs/instructor.md)."""
import json
import os
import shutil
from pathlib import Path

c = get_config()  # noqa: F821 - JupyterHub provides it
ROOT = Path({root!r})
SETTINGS = json.loads((ROOT / "settings.json").read_text())

c.JupyterHub.bind_url = f"http://127.0.0.1:{{SETTINGS['port']}}"
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.hub_port = SETTINGS["hub_port"]
c.ConfigurableHTTPProxy.api_url = f"http://127.0.0.1:{{SETTINGS['proxy_api_port']}}"
c.ConfigurableHTTPProxy.command = [SETTINGS["proxy"]]
c.ConfigurableHTTPProxy.auth_token = SETTINGS["proxy_token"]
c.ConfigurableHTTPProxy.pid_file = str(ROOT / "proxy.pid")
c.JupyterHub.db_url = f"sqlite:///{{ROOT / 'jupyterhub.sqlite'}}"
c.JupyterHub.cookie_secret_file = str(ROOT / "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = str(ROOT / "jupyterhub.pid")
c.JupyterHub.tornado_settings = {{"slow_spawn_timeout": 0}}   # answer a spawn request at once (202)

c.JupyterHub.authenticator_class = "shared-password"
c.SharedPasswordAuthenticator.user_password = SETTINGS["student_password"]
c.SharedPasswordAuthenticator.admin_password = SETTINGS["instructor_password"]
c.Authenticator.allowed_users = set(SETTINGS["students"])
c.Authenticator.admin_users = {{SETTINGS["instructor"]}}
if SETTINGS.get("service_token"):   # an API token for scripts and tests, with the admin role
    c.JupyterHub.services = [{{"name": {service!r}, "api_token": SETTINGS["service_token"]}}]
    c.JupyterHub.load_roles = [{{"name": "admin", "services": [{service!r}]}}]

c.JupyterHub.spawner_class = "simple"
c.SimpleLocalProcessSpawner.home_dir_template = str(ROOT / "home" / "{{username}}")
c.Spawner.cmd = [SETTINGS["singleuser"]]
c.Spawner.start_timeout = 120
c.Spawner.http_timeout = 90
c.Spawner.environment = {{"PATH": SETTINGS["path"]}}


def prepare_home(spawner):
    """A student starts on a copy of the hand-out, the instructor in the nbgrader course."""
    name = spawner.user.name
    off = ["--ServerApp.jpserver_extensions=voila.server_extension=False"]
    if os.geteuid() == 0:       # CI and containers run everything as root
        off.append("--allow-root")
    if name == SETTINGS["instructor"]:
        # The formgrader finds nbgrader_config.py in the server's folder, which must hold the course.
        spawner.home_dir = spawner.notebook_dir = SETTINGS["course"]
        spawner.default_url = "/formgrader"
        keep = {{"formgrader"}}
    else:
        home = Path(spawner.home_dir)
        if not (home / "00_course.ipynb").exists():
            shutil.copytree(SETTINGS["handout"], home, dirs_exist_ok=True)
        spawner.environment = {{**spawner.environment, "JUPYTER_CONFIG_PATH": SETTINGS["student_config"]}}
        spawner.default_url = "/lab/tree/00_course.ipynb"
        keep = {{"assignment_list"}}
    off += [f"--ServerApp.jpserver_extensions=nbgrader.server_extensions.{{ext}}=False"
            for ext in {extensions!r} if ext not in keep]
    spawner.args = off


c.Spawner.pre_spawn_hook = prepare_home
'''


@dataclass(frozen=True)
class Hub:
    """The folder of a prepared hub and what a client needs to reach it."""

    root: Path
    url: str
    students: tuple
    instructor: str
    student_password: str
    instructor_password: str
    service_token: str
    course: Path
    exchange: Path

    def command(self):
        """Return the command line that starts this hub."""
        return [str(Path(sys.executable).parent / "jupyterhub"), "-f", str(self.root / "jupyterhub_config.py")]


def free_port():
    """Return a TCP port on 127.0.0.1 that is free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def proxy_executable(proxy_dir):
    """Return configurable-http-proxy, installing it from hub/package.json with npm on first use."""
    proxy_dir = Path(proxy_dir)
    exe = proxy_dir / PROXY
    if exe.exists():
        return exe
    npm = shutil.which("npm")
    if npm is None:
        raise FileNotFoundError("the hub's proxy comes from npm: install Node.js and npm (Debian: apt-get install "
                                "npm), then run make hub again")
    proxy_dir.mkdir(parents=True, exist_ok=True)
    for name in ("package.json", "package-lock.json"):
        shutil.copy2(repository_root() / "hub" / name, proxy_dir / name)
    done = subprocess.run([npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"], cwd=proxy_dir,
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0 or not exe.exists():
        raise FileNotFoundError(f"npm could not install configurable-http-proxy into {proxy_dir}: "
                                f"{(done.stderr or done.stdout).strip()[-500:]}")
    return exe


def _write_student_config(folder, exchange):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "nbgrader_config.py").write_text(
        STUDENT_NBGRADER_CONFIG.format(exchange=str(exchange), course_id=COURSE_ID), encoding="utf-8")


def prepare(root="build/hub", students=STUDENTS, instructor=INSTRUCTOR, port=8000, assignment=ASSIGNMENT,
            notebooks=NOTEBOOKS, service_token=None, proxy_dir=None):
    """Lay out a hub in root (course, hand-out, exchange, configs, passwords); return its Hub.

    The proxy is installed into proxy_dir (default root/proxy) unless it is there already.
    """
    root = Path(root).resolve()
    root.mkdir(parents=True, exist_ok=True)
    proxy = proxy_executable(Path(proxy_dir) if proxy_dir else root / "proxy")
    handout = root / "handout"
    if not handout.exists():
        build_student_edition(handout, wheel=False)
    course, exchange = root / "course", root / "exchange"
    if not (course / "nbgrader_config.py").exists():
        setup_course(course, assignment, list(notebooks), exchange_dir=exchange)
    import_students(course, [{"id": name} for name in students])
    exchange.chmod(0o777)
    _write_student_config(root / "config" / "student", exchange)
    settings_file = root / "settings.json"
    old = json.loads(settings_file.read_text()) if settings_file.exists() else {}
    bindir = Path(sys.executable).parent
    settings = {
        "port": port, "hub_port": free_port(), "proxy_api_port": free_port(), "proxy": str(proxy),
        "proxy_token": secrets.token_hex(16), "students": list(students), "instructor": instructor,
        "student_password": old.get("student_password") or secrets.token_urlsafe(9),
        "instructor_password": old.get("instructor_password") or secrets.token_urlsafe(32),
        "service_token": service_token or "", "singleuser": str(bindir / "jupyterhub-singleuser"),
        "path": f"{bindir}{os.pathsep}{os.environ.get('PATH', '/usr/bin:/bin')}",
        "handout": str(handout), "course": str(course), "student_config": str(root / "config" / "student"),
    }
    settings_file.write_text(json.dumps(settings, indent=1), encoding="utf-8")
    settings_file.chmod(0o600)
    (root / "jupyterhub_config.py").write_text(
        HUB_CONFIG.format(root=str(root), service=ADMIN_SERVICE, extensions=NBGRADER_EXTENSIONS), encoding="utf-8")
    return Hub(root=root, url=f"http://127.0.0.1:{port}", students=tuple(students), instructor=instructor,
               student_password=settings["student_password"], instructor_password=settings["instructor_password"],
               service_token=service_token or "", course=course, exchange=exchange)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="make hub", description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", default="build/hub", help="the hub's folder (default build/hub)")
    parser.add_argument("--port", type=int, default=8000, help="the port on 127.0.0.1 (default 8000)")
    parser.add_argument("--students", default=",".join(STUDENTS), help="comma-separated student user names")
    args = parser.parse_args(argv)
    try:
        hub = prepare(args.root, students=tuple(s for s in args.students.split(",") if s), port=args.port)
    except (ValueError, FileNotFoundError) as error:
        print(f"make hub: error: {error}", file=sys.stderr)
        return 2
    print(f"JupyterHub for the course on {hub.url}  (Ctrl-C stops it)\n"
          f"  students   {', '.join(hub.students)}: password {hub.student_password}\n"
          f"  instructor {hub.instructor}: password {hub.instructor_password}\n"
          f"  course     {hub.course}  (nbgrader; docs/instructor.md)\n"
          f"  log        {hub.root / 'jupyterhub.log'}", flush=True)
    with open(hub.root / "jupyterhub.log", "a", encoding="utf-8") as log:
        try:
            return subprocess.call(hub.command(), cwd=hub.root, stdout=log, stderr=log)
        except KeyboardInterrupt:
            return 0


if __name__ == "__main__":
    sys.exit(main())
