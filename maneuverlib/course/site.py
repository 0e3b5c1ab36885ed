"""`make site`: the whole course, executed, as a static website (Jupyter Book 1.x) that needs no network.

The pages are staged in ``OUT/src``: the front page (``notebooks/00_course.ipynb`` if the course has
one, else README.md), every notebook of ``notebooks/`` in order, executed here in fresh kernels, and
docs/model.md, and the API reference (docs/site/api.md: Sphinx autodoc of the library's
numpydoc docstrings). The table of contents is written from the notebooks that exist. Explorers (widgets)
become their static figure and metrics with a note that they are live in the Lab; no widget script
is loaded. MathJax 3 is served from the site. The HTML is in ``OUT/_build/html``.
"""
import argparse
import concurrent.futures
import copy
import dataclasses
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat

from .mathjax import install_mathjax
from .paths import notebooks_dir, repository_root
from .run import execute

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
FRONT_NOTEBOOK = "00_course"
LIVE_NOTE = ("<p class='explorer-note'><em>This explorer is live in JupyterLab (<code>make lab</code>): there its "
             "controls rerun the trial and redraw. Here it shows the figure and numbers of its default settings."
             "</em></p>")


@dataclasses.dataclass(frozen=True)
class SiteBuild:
    """A built site: its HTML folder, front page, lesson pages (stems) and the build time in s."""

    html_dir: Path
    front_page: Path
    lessons: tuple
    seconds: float


def course_notebooks(folder=None):
    """Return the course's notebooks in order (the front-page notebook, if any, first)."""
    return sorted(Path(folder or notebooks_dir()).glob("*.ipynb"))


def _widget_outputs(model_id, state, seen=None):
    """Return the static outputs inside a widget: its Output widgets' outputs, its images and its HTML
    tables, in order."""
    seen = set() if seen is None else seen
    if model_id in seen or model_id not in state:
        return []
    seen.add(model_id)
    model = state[model_id]
    name, values = model.get("model_name", ""), model.get("state", {})
    if name == "OutputModel":
        return [nbformat.from_dict(o) for o in values.get("outputs", []) if o.get("output_type") != "stream"]
    if name == "ImageModel":  # the explorers draw into an Image: its PNG travels as a base64 buffer
        data = next((b.get("data") for b in model.get("buffers", [])
                     if b.get("path") == ["value"] and b.get("encoding") == "base64"), None)
        fmt = values.get("format", "png")
        return [nbformat.v4.new_output("display_data", {f"image/{fmt}": data})] if data else []
    if name == "HTMLModel" and "<table" in values.get("value", ""):
        return [nbformat.v4.new_output("display_data", {"text/html": values["value"]})]
    found = []
    for child in values.get("children", []):
        if isinstance(child, str) and child.startswith("IPY_MODEL_"):
            found.extend(_widget_outputs(child[len("IPY_MODEL_"):], state, seen))
    return found


def static_explorers(nb):
    """Return (a copy of the executed nb with every widget replaced by its static outputs and a note, count)."""
    nb = copy.deepcopy(nb)
    state = nb.metadata.get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    count = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outputs = []
        for output in cell.get("outputs", []):
            view = output.get("data", {}).get(WIDGET_VIEW)
            if view is None:
                outputs.append(output)
                continue
            count += 1
            outputs.extend(_widget_outputs(view.get("model_id"), state))
            outputs.append(nbformat.v4.new_output("display_data", {"text/html": LIVE_NOTE}))
        cell.outputs = outputs
    nb.metadata.pop("widgets", None)  # with widget state in it, a page would load widget scripts from a CDN
    return nb, count


def execute_all(paths, workers=2, timeout_s=300):
    """Return {stem: executed notebook} for the notebooks at paths, run `workers` at a time."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        runs = {Path(p).stem: pool.submit(execute, p, timeout_s) for p in paths}
        return {stem: run.result() for stem, run in runs.items()}


def write_toc(src, root, chapters):
    """Write src/_toc.yml with root and one chapter per page (paths without suffix)."""
    lines = ["# Written by maneuverlib/course/site.py from the notebooks that exist.", "format: jb-book",
             f"root: {root}", "chapters:"]
    lines += [f"- file: {chapter}" for chapter in chapters]
    (src / "_toc.yml").write_text("\n".join(lines) + "\n", encoding="utf-8")


def stage(src, executed, repo=None):
    """Lay out the book's sources in src from the executed notebooks; return (root page, lesson pages)."""
    repo = Path(repo) if repo else repository_root()
    if src.exists():
        shutil.rmtree(src)
    (src / "notebooks").mkdir(parents=True)
    (src / "docs").mkdir()
    shutil.copyfile(repo / "docs" / "site" / "_config.yml", src / "_config.yml")
    shutil.copyfile(repo / "docs" / "site" / "favicon.svg", src / "favicon.svg")
    for stem, nb in executed.items():
        nbformat.write(static_explorers(nb)[0], src / "notebooks" / f"{stem}.ipynb")
    shutil.copyfile(repo / "docs" / "model.md", src / "docs" / "model.md")
    shutil.copyfile(repo / "docs" / "site" / "api.md", src / "docs" / "api.md")
    lessons = [f"notebooks/{stem}" for stem in executed if stem != FRONT_NOTEBOOK]
    if FRONT_NOTEBOOK in executed:
        root = f"notebooks/{FRONT_NOTEBOOK}"
    else:  # the README is the course map until the course has its own front-page notebook
        root = "index"
        shutil.copyfile(repo / "README.md", src / "index.md")
    write_toc(src, root, [*lessons, "docs/model", "docs/api"])
    install_mathjax(src / "_extra" / "mathjax3")
    return root, lessons


def build_site(out_dir, executed=None, workers=2, run_only=None):
    """Execute the course, stage it and build the static site into out_dir; return a SiteBuild.

    executed: {stem: executed notebook} already at hand (not run again). run_only: stems to execute;
    the other notebooks become pages as committed, without outputs (a quick build, e.g. for a test).
    """
    start = time.perf_counter()
    out_dir = Path(out_dir).resolve()
    executed = dict(executed or {})
    pending = [p for p in course_notebooks() if p.stem not in executed]
    to_run = [p for p in pending if run_only is None or p.stem in run_only]
    executed.update(execute_all(to_run, workers))
    executed.update({p.stem: nbformat.read(p, as_version=4) for p in pending if p not in to_run})
    executed = {p.stem: executed[p.stem] for p in course_notebooks()}  # in course order
    root, lessons = stage(out_dir / "src", executed)
    book = Path(sys.executable).parent / "jupyter-book"
    run = subprocess.run([str(book), "build", str(out_dir / "src"), "--path-output", str(out_dir), "--quiet"],
                         capture_output=True, text=True, timeout=600)
    if run.returncode != 0:
        raise RuntimeError(f"jupyter-book build failed:\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}")
    html = out_dir / "_build" / "html"
    return SiteBuild(html, html / f"{root}.html", tuple(lessons), time.perf_counter() - start)


def main(argv=None):
    """Build the site from the command line (`python -m maneuverlib.course.site`); return 0."""
    parser = argparse.ArgumentParser(prog="python -m maneuverlib.course.site", description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="build/site", help="output folder (default build/site)")
    args = parser.parse_args(argv)
    site = build_site(args.out)
    print(f"{len(site.lessons) + 1} pages in {site.seconds:.0f} s; open {site.html_dir / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
