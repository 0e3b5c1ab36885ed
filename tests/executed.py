"""One executed copy of each course notebook per test run, shared by every test that reads outputs.

`executed_notebook(path)` runs the notebook top to bottom in a fresh kernel the first time it is
asked for in this process and returns that same executed copy afterwards. Tests must treat the
returned notebook as read-only (take a deep copy before changing it).
"""
from functools import cache
from pathlib import Path


@cache
def _executed(resolved: str):
    from maneuverlib.course.run import execute
    return execute(Path(resolved))


def executed_notebook(path):
    """Return the notebook at path, executed once per test process (read-only)."""
    return _executed(str(Path(path).resolve()))
