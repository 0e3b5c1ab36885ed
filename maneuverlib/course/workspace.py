"""The student's workspace: a personal, git-ignored copy of the course notebooks that `make lab` serves.

The course's own notebooks (``notebooks/``) stay exactly as git holds them. On the first run every
notebook is copied into the workspace; a copy is never overwritten afterwards. When the course
changes a notebook (``git pull``), the new version is put beside the student's copy as
``NAME.updated-YYYY-MM-DD.ipynb``. ``.course-base/`` (hidden in the Lab) remembers the course version
each copy was made from, so an update is offered once. Standard library only: `make lab` runs it
before any course extra is installed.
"""
import argparse
import contextlib
import dataclasses
import datetime
import filecmp
import os
import shutil
import sys
from pathlib import Path

from .paths import notebooks_dir, repository_root

BASE = ".course-base"


@dataclasses.dataclass(frozen=True)
class WorkspaceSync:
    """What a sync did: notebooks copied for the first time, and updates offered beside a copy."""

    workspace: Path
    created: tuple
    offered: tuple


def default_workspace():
    """Return the checkout's workspace/ folder (ignored by git)."""
    return repository_root() / "workspace"


def _free_name(folder, stem, today):
    """Return the first free path NAME.updated-DATE[-N].ipynb in folder."""
    candidate = folder / f"{stem}.updated-{today}.ipynb"
    number = 2
    while candidate.exists():
        candidate = folder / f"{stem}.updated-{today}-{number}.ipynb"
        number += 1
    return candidate


def _link_data(workspace, data):
    """Make workspace/data point at the course's data folder so the Lab's file browser reaches it."""
    link = workspace / "data"
    if link.exists() or link.is_symlink():
        return
    with contextlib.suppress(OSError):  # no symlinks (some Windows setups): the notebooks find the data anyway
        link.symlink_to(os.path.relpath(data, workspace), target_is_directory=True)


def sync_workspace(workspace=None, notebooks=None, data=None, today=None):
    """Copy new course notebooks into the workspace and offer changed ones beside the copies; return a WorkspaceSync."""
    workspace = Path(workspace) if workspace else default_workspace()
    notebooks = Path(notebooks) if notebooks else notebooks_dir()
    data = Path(data) if data else repository_root() / "data"
    today = today or datetime.date.today().isoformat()
    base_dir = workspace / BASE
    base_dir.mkdir(parents=True, exist_ok=True)
    _link_data(workspace, data)
    created, offered = [], []
    for source in sorted(notebooks.glob("*.ipynb")):
        copy, base = workspace / source.name, base_dir / source.name
        if not copy.exists():
            shutil.copyfile(source, copy)
            created.append(copy)
        elif base.exists() and filecmp.cmp(base, source, shallow=False):
            continue  # the course has not changed this notebook since the copy was made
        elif not filecmp.cmp(copy, source, shallow=False):
            offer = _free_name(workspace, source.stem, today)
            shutil.copyfile(source, offer)
            offered.append(offer)
        shutil.copyfile(source, base)
    return WorkspaceSync(workspace, tuple(created), tuple(offered))


def describe(sync, root=None):
    """Return the lines that tell the student what a sync did."""
    root = Path(root) if root else repository_root()

    def show(path):
        try:
            return str(path.relative_to(root))
        except ValueError:
            return str(path)

    lines = []
    if sync.created:
        lines.append(f"{show(sync.workspace)}/: {len(sync.created)} course notebook(s) copied; this is your copy "
                     "of the course (git ignores it, `make lab` never overwrites it).")
    for offer in sync.offered:
        lines.append(f"Course update: the new version of {offer.name.split('.updated-')[0]}.ipynb is "
                     f"{show(offer)}, beside your copy (yours is unchanged).")
    return lines


def main(argv=None):
    """Sync the workspace from the command line (`python -m maneuverlib.course.workspace`); return 0."""
    parser = argparse.ArgumentParser(prog="python -m maneuverlib.course.workspace", description=__doc__.split("\n")[0])
    parser.add_argument("--workspace", help="workspace folder (default: workspace/ of the checkout)")
    args = parser.parse_args(argv)
    for line in describe(sync_workspace(args.workspace)):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
