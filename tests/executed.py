"""One executed copy of each course notebook per test run, shared by every test that reads outputs.

`executed_notebook(path)` runs the notebook top to bottom in a fresh kernel the first time it is
asked for in this process and returns that same executed copy afterwards. Tests must treat the
returned notebook as read-only (take a deep copy before changing it).

The same run audits the notebook's figures (tests/figure_audit.py): the findings are in
``nb.metadata["figure_audit"]`` (a list; empty when every figure hides no data).
"""
import json
import tempfile
from functools import cache
from pathlib import Path


@cache
def _executed(resolved: str):
    from figure_audit import prelude

    from maneuverlib.course.run import execute
    with tempfile.TemporaryDirectory() as tmp:
        findings = Path(tmp) / "figure_audit.json"
        nb = execute(Path(resolved), prelude=prelude(findings))
        nb.metadata["figure_audit"] = json.loads(findings.read_text()) if findings.exists() else None
    return nb


def executed_notebook(path):
    """Return the notebook at path, executed once per test process (read-only)."""
    return _executed(str(Path(path).resolve()))
