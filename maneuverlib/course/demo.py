"""`make demo`: serve the class dashboard (demo/dashboard.ipynb) with Voila on 127.0.0.1, offline,
warm and clean.

- Offline: Voila's stock "lab" page links Font Awesome from a CDN; the page served here uses a copy of
  that template without those links, so the browser fetches nothing from the internet.
- Warm: a pool of pre-heated kernels has run the dashboard before anyone asks for it
  (``--preheat_kernel``), so a page shows its first explorer within a few seconds, not after the
  ~10 s of a kernel start and the notebook's run.
- Clean: a closed or reloaded page asks Voila to shut its kernel down (its ``beforeunload`` beacon;
  the beacon carries no XSRF cookie, Voila sets none, so the check is off on this loopback-only,
  comm-only server), and a kernel left without a page is culled after :data:`CULL_IDLE_S` anyway.
  A pre-heated kernel may have sat idle for minutes when a page takes it, and the page needs a few
  seconds to connect: the culler counts its idle time from the moment it left the pool
  (:mod:`maneuverlib.course.voila_kernels`), so it never shuts a kernel down under a connecting page.
- Quiet: the dashboard is signed as trusted in a signature store of its own (no "not trusted" per
  page) and the kernels' channels are encrypted with CurveZMQ (no "TCP without encryption").
"""
import argparse
import json
import os
import sys
from pathlib import Path

TEMPLATE = "maneuverlib-offline"
POOL_SIZE = 2          # pre-heated kernels: a page and its reload are both served warm
CULL_IDLE_S = 20       # a kernel with no page and no work for this long is shut down ...
CULL_INTERVAL_S = 10   # ... at the next check: within 30 s of the page's end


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


def notary_options(root):
    """Return the Voila options of the dashboard's own signature store (files under root)."""
    root = Path(root).resolve()
    return [f"--NotebookNotary.db_file={root / 'nbsignatures.db'}",
            f"--NotebookNotary.secret_file={root / 'notebook_secret'}"]


def sign(notebook, root):
    """Sign notebook as trusted in the signature store under root (the one Voila is told to use)."""
    import nbformat
    from nbformat.sign import NotebookNotary
    root = Path(root).resolve()
    root.mkdir(parents=True, exist_ok=True)
    notary = NotebookNotary(db_file=str(root / "nbsignatures.db"), secret_file=str(root / "notebook_secret"))
    notary.sign(nbformat.read(notebook, as_version=4))


def voila_command(notebook, port, root, pool_size=POOL_SIZE):
    """Return (argv, environment) that serve notebook with Voila on 127.0.0.1:port, offline, warm and
    clean (see the module's docstring); root holds the template and the signature store."""
    share = write_offline_template(root)
    env = dict(os.environ)
    env["JUPYTER_PATH"] = os.pathsep.join([str(share)] + [p for p in [env.get("JUPYTER_PATH")] if p])
    argv = [sys.executable, "-m", "voila", str(notebook), "--no-browser", f"--port={port}",
            "--Voila.ip=127.0.0.1", f"--template={TEMPLATE}",
            "--preheat_kernel=True", f"--pool_size={pool_size}",
            f"--MappingKernelManager.cull_idle_timeout={CULL_IDLE_S}",
            f"--MappingKernelManager.cull_interval={CULL_INTERVAL_S}",
            "--VoilaConfiguration.multi_kernel_manager_class="
            "maneuverlib.course.voila_kernels.PageKernelManager",
            "--KernelManager.transport_encryption=auto",
            "--Voila.tornado_settings=disable_check_xsrf=True",
            *notary_options(root)]
    return argv, env


def main(argv=None):
    """Sign the dashboard and serve it until interrupted (replaces this process by Voila)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebook", nargs="?", default="demo/dashboard.ipynb")
    parser.add_argument("--port", type=int, default=8866)
    parser.add_argument("--build", default="build/demo", help="folder for the offline template and signatures")
    parser.add_argument("--pool-size", type=int, default=POOL_SIZE, help="pre-heated kernels (default 2)")
    args = parser.parse_args(argv)
    sign(args.notebook, args.build)
    command, env = voila_command(args.notebook, args.port, args.build, args.pool_size)
    print(f"dashboard: http://127.0.0.1:{args.port}/ (Ctrl-C stops it)", flush=True)
    os.execve(command[0], command, env)


if __name__ == "__main__":
    main()
