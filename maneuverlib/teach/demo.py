"""`make demo`: serve the class dashboard (demo/dashboard.ipynb) with Voila on 127.0.0.1, offline.

Voila's stock "lab" page links Font Awesome from a CDN. The page served here uses a copy of that
template without those two links, so the browser fetches nothing from the internet.
"""
import argparse
import json
import os
import sys
from pathlib import Path

TEMPLATE = "maneuverlib-offline"


def lab_template_file():
    """Return the path of the installed Voila "lab" template's index.html.j2."""
    from jupyter_core.paths import jupyter_path
    for root in jupyter_path("voila", "templates", "lab"):
        candidate = Path(root) / "index.html.j2"
        if candidate.exists():
            return candidate
    raise FileNotFoundError("Voila's 'lab' template was not found: install the demo extra "
                            "(pip install -e '.[demo]')")


def write_offline_template(root):
    """Write the offline template under root/share/jupyter (a JUPYTER_PATH entry); return that entry."""
    share = Path(root) / "share" / "jupyter"
    folder = share / "voila" / "templates" / TEMPLATE
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "conf.json").write_text(json.dumps({"base_template": "lab"}))
    lines = lab_template_file().read_text().splitlines(keepends=True)
    (folder / "index.html.j2").write_text("".join(line for line in lines if "fontawesome" not in line))
    return share


def voila_command(notebook, port, root):
    """Return (argv, environment) that serve notebook with Voila on 127.0.0.1:port, offline."""
    share = write_offline_template(root)
    env = dict(os.environ)
    env["JUPYTER_PATH"] = os.pathsep.join([str(share)] + [p for p in [env.get("JUPYTER_PATH")] if p])
    argv = [sys.executable, "-m", "voila", str(notebook), "--no-browser", f"--port={port}",
            "--Voila.ip=127.0.0.1", f"--template={TEMPLATE}"]
    return argv, env


def main(argv=None):
    """Serve the dashboard until interrupted (replaces this process by Voila)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebook", nargs="?", default="demo/dashboard.ipynb")
    parser.add_argument("--port", type=int, default=8866)
    parser.add_argument("--build", default="build/demo", help="folder for the offline template")
    args = parser.parse_args(argv)
    command, env = voila_command(args.notebook, args.port, args.build)
    print(f"dashboard: http://127.0.0.1:{args.port}/ (Ctrl-C stops it)", flush=True)
    os.execve(command[0], command, env)


if __name__ == "__main__":
    main()
