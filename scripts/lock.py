"""Write the course's two pin lists from one resolved environment (run by `make lock`).

Run with the Python of a venv into which the course and all its extras were just installed:

- ``constraints.txt``: every package of that venv (what `make test`, `make lab` and CI install);
- ``binder/requirements.txt``: the subset the library and the Lab need at run time (the closure of
  maneuverlib's own dependencies, without extras), which repo2docker installs for Binder and a hub.

Both come from the same installed versions, so a pin in one list always equals the other's.
"""
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from packaging.markers import default_environment
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parent.parent
PROJECT = "maneuverlib"
CONSTRAINTS_HEAD = """\
# Exact versions CI and `make lab` install (pip install -c constraints.txt).
# Refresh with `make lock` (see README, 'Keeping the course reproducible'); binder/requirements.txt is
# written from the same resolve.
"""
RUNTIME_HEAD = """\
# The course at run time: the library's dependencies and the Lab, pinned (repo2docker, Binder, a hub image).
# Written by `make lock` from the same resolve as constraints.txt; binder/postBuild installs the library.
"""


def canonical(name):
    """Return a distribution name normalised as PEP 503 does (for comparing names)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def runtime_closure(project=PROJECT, extras=("lab",)):
    """Return the canonical names of the distributions the project needs with the Lab (itself excluded)."""
    env = default_environment()
    seen, todo = set(), [(project, tuple(extras))]
    while todo:
        name, wanted = todo.pop()
        for text in metadata.distribution(name).requires or []:
            req = Requirement(text)
            # A requirement applies without extras, or under one of the extras asked of this distribution.
            if req.marker and not any(req.marker.evaluate({**env, "extra": e}) for e in ("", *wanted)):
                continue
            key = (canonical(req.name), tuple(sorted(req.extras)))
            if key[0] == canonical(project):
                todo.append((req.name, tuple(req.extras)))
            elif key not in seen:
                seen.add(key)
                todo.append((req.name, tuple(req.extras)))
    return {name for name, _ in seen}


def frozen():
    """Return the pip freeze lines of this Python's environment (editable installs excluded)."""
    out = subprocess.run([sys.executable, "-m", "pip", "freeze", "--exclude-editable"], check=True,
                         capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if line and canonical(line.split("==")[0]) != PROJECT]


def main():
    lines = frozen()
    runtime = runtime_closure()
    pinned = {canonical(line.split("==")[0]) for line in lines}
    missing = runtime - pinned
    if missing:
        raise SystemExit(f"lock: runtime packages not pinned by pip freeze: {sorted(missing)}")
    (ROOT / "constraints.txt").write_text(CONSTRAINTS_HEAD + "\n".join(lines) + "\n", encoding="utf-8")
    chosen = [line for line in lines if canonical(line.split("==")[0]) in runtime]
    (ROOT / "binder" / "requirements.txt").write_text(RUNTIME_HEAD + "\n".join(chosen) + "\n", encoding="utf-8")
    print(f"constraints.txt: {len(lines)} pins; binder/requirements.txt: {len(chosen)} pins")


if __name__ == "__main__":
    main()
