"""One executed copy of each course notebook per test run, shared by every test that reads outputs.

`executed_notebook(path)` runs the notebook top to bottom in a fresh kernel the first time any test
of this run asks for it, and returns that same executed copy afterwards - in this process and in
the other pytest-xdist workers of the run. The copy is a file in a folder of this run (named after
the run's id that tests/suite_plugin.py sets), keyed by the notebook's name and a
hash of its bytes and of the library's source and data, and written under a file lock: a second
worker asking for a notebook that is being executed waits for it instead of running it again.

If the notebook fails, the error is kept as well (a failed run is not repeated by the next test that
asks): every caller gets the same ``CellExecutionError``. Tests must treat the returned notebook as
read-only (take a deep copy before changing it).

The same run audits the notebook's figures (tests/figure_audit.py): the findings are in
``nb.metadata["figure_audit"]`` (a list; empty when every figure hides no data).
"""
import fcntl
import hashlib
import json
import os
import tempfile
from functools import cache
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ("maneuverlib", "data")  # what a notebook's outputs depend on besides itself


RUN_VARIABLE = "MANEUVERLIB_TEST_RUN"  # set by tests/suite_plugin.py in the main pytest process; workers inherit it


def run_folder():
    """Return this test run's folder of executed notebooks (shared by the xdist workers of the run)."""
    run = os.environ.get(RUN_VARIABLE) or f"pid{os.getpid()}"
    folder = Path(tempfile.gettempdir()) / f"maneuverlib-executed-{run}"
    folder.mkdir(exist_ok=True)
    return folder


@cache
def library_hash():
    """Return a hash of the library's source and data files (computed once per process)."""
    digest = hashlib.sha256()
    for top in SOURCES:
        for path in sorted((ROOT / top).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".toml", ".csv"):
                digest.update(path.relative_to(ROOT).as_posix().encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _key(path):
    """Return the cache file stem of the notebook at path: its name and a hash of it and the library."""
    digest = hashlib.sha256(path.read_bytes() + library_hash().encode()).hexdigest()[:16]
    return f"{path.stem}-{digest}"


@cache
def _executed(resolved: str):
    from figure_audit import prelude
    from nbclient.exceptions import CellExecutionError

    from maneuverlib.course.run import execute
    path = Path(resolved)
    stem = run_folder() / _key(path)
    done, failed = stem.with_suffix(".ipynb"), stem.with_suffix(".error.json")
    with open(stem.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if not done.exists() and not failed.exists():
            findings = stem.with_suffix(".figures.json")
            try:
                nb = execute(path, prelude=prelude(findings))
            except CellExecutionError as error:
                failed.write_text(json.dumps({"traceback": error.traceback, "ename": error.ename,
                                              "evalue": error.evalue}), encoding="utf-8")
            else:
                nb.metadata["figure_audit"] = json.loads(findings.read_text()) if findings.exists() else None
                partial = done.with_suffix(".partial")
                nbformat.write(nb, partial)
                partial.replace(done)  # readers never see half a file
    if failed.exists():
        return CellExecutionError(**json.loads(failed.read_text(encoding="utf-8")))
    return nbformat.read(done, as_version=4)


def executed_notebook(path):
    """Return the notebook at path, executed once per test run (read-only)."""
    result = _executed(str(Path(path).resolve()))
    if isinstance(result, Exception):
        raise result
    return result
