"""`make lab`: sync the student's workspace, then start JupyterLab on it from this environment.

The server runs from the course's venv, so the notebooks' kernel ``python3`` is the venv's Python
(no extra kernel is registered anywhere). It listens on localhost only; the URL with its token is
printed plainly; a browser is opened only where there is a display. Standard library only.
"""
import argparse
import json
import os
import secrets
import sys
from pathlib import Path

from .workspace import default_workspace, describe, sync_workspace

# The news and update checks ask the internet and cover the corner of a new Lab: off.
LAB_OVERRIDES = {"@jupyterlab/apputils-extension:notification": {"fetchNews": "false", "checkForUpdates": False}}


def overrides_path(prefix=None):
    """Return the path of the Lab's settings overrides inside this environment (not the user's home)."""
    return Path(prefix or sys.prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.json"


def write_overrides(prefix=None):
    """Merge the course's Lab settings into the environment's overrides.json; return its path."""
    path = overrides_path(prefix)
    path.parent.mkdir(parents=True, exist_ok=True)
    current = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
    current.update(LAB_OVERRIDES)
    path.write_text(json.dumps(current, indent=2) + "\n", encoding="utf-8")
    return path


def has_display(environ=None, platform=None):
    """Return True where a browser can open a window (a desktop session, macOS, Windows)."""
    environ = os.environ if environ is None else environ
    platform = platform or sys.platform
    return platform in ("darwin", "win32") or bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


# An instructor's venv (the `instructor`, `demo` or `test` extras) also holds nbgrader, whose server
# extensions look for a course folder at every start and warn, and Voila, whose server extension prints
# a DeprecationWarning: the students' Lab loads neither (`make demo` runs Voila on its own).
INSTRUCTOR_EXTENSIONS = tuple(f"nbgrader.server_extensions.{name}" for name in
                              ("formgrader", "validate_assignment", "assignment_list", "course_list")) + (
    "voila.server_extension",)


def lab_command(workspace, port, token, open_browser, is_root=None):
    """Return the argv that starts JupyterLab on the workspace at localhost:port with token."""
    is_root = (hasattr(os, "geteuid") and os.geteuid() == 0) if is_root is None else is_root
    argv = [sys.executable, "-m", "jupyterlab",
            f"--ServerApp.root_dir={workspace}", "--ServerApp.ip=localhost", f"--ServerApp.port={port}",
            "--ServerApp.port_retries=0",  # a busy port is an error, not a silent move to another URL
            f"--IdentityProvider.token={token}", "--LabApp.news_url=None",
            # The server's warnings are not the student's to act on ("notebook not trusted" for a fresh
            # copy, a websocket ping setting of the server itself): errors only. The kernels' own
            # warning about plain-TCP channels goes away by encrypting them where the kernel offers it.
            "--ServerApp.log_level=ERROR", "--LabApp.log_level=ERROR", "--KernelManager.transport_encryption=auto"]
    argv += [f"--ServerApp.jpserver_extensions={name}=False" for name in INSTRUCTOR_EXTENSIONS]
    if not open_browser:
        argv.append("--no-browser")
    if is_root:
        argv.append("--allow-root")
    return argv


def main(argv=None):
    """Sync the workspace, print how to reach the Lab, and replace this process by JupyterLab."""
    parser = argparse.ArgumentParser(prog="python -m maneuverlib.course.lab", description=__doc__.split("\n")[0])
    parser.add_argument("--port", type=int, default=8888, help="port on localhost (default 8888)")
    parser.add_argument("--workspace", help="workspace folder (default: workspace/ of the checkout)")
    parser.add_argument("--dry-run", action="store_true", help="print the command instead of starting the Lab")
    args = parser.parse_args(argv)
    workspace = Path(args.workspace) if args.workspace else default_workspace()
    for line in describe(sync_workspace(workspace)):
        print(line)
    write_overrides()
    token = os.environ.get("COURSE_LAB_TOKEN") or secrets.token_hex(16)
    open_browser = has_display()
    command = lab_command(workspace.resolve(), args.port, token, open_browser)
    url = f"http://localhost:{args.port}/lab?token={token}"
    print(f"\nJupyterLab serves {workspace} at\n\n    {url}\n")
    if not open_browser:
        print(f"No display here: open that URL in your browser. Over SSH, first run on your own computer\n"
              f"    ssh -L {args.port}:localhost:{args.port} USER@HOST\n")
    print("Stop the Lab with Ctrl-C twice.\n", flush=True)
    if args.dry_run:
        print(" ".join(command))
        return 0
    # The environment's own kernels and settings come first (a python3 kernel in ~/.local must not win).
    os.environ["JUPYTER_PREFER_ENV_PATH"] = "1"
    os.execv(sys.executable, command)
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
