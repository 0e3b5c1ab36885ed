"""nbgrader for real: the release built from the course's markers, autograded.

A scratch course gets notebooks 01 and 06 as assignment ps1 (nbgrader source written by
`python -m maneuverlib student --nbgrader`, cell metadata derived from the markers). `nbgrader
generate_assignment` builds the release; `nbgrader autograde` grades two submissions: the release
filled in with the reference answers (full marks) and the release as handed out (zero). Without
nbgrader (the `instructor` extra) the test skips - except on CI (CI=true), where a skip would hide a
failure.
"""
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from maneuverlib.course.student import build_nbgrader_source

ROOT = Path(__file__).resolve().parent.parent
ASSIGNMENT = ["01_free_fall.ipynb", "06_circle_test.ipynb"]

pytestmark = pytest.mark.slow


def _nbgrader():
    """Return the nbgrader executable next to this Python, or skip (fail on CI) with the reason."""
    reason = None
    try:
        import nbgrader  # noqa: F401
    except ImportError:
        reason = "nbgrader is not installed: pip install -c constraints.txt -e '.[instructor]'"
    exe = Path(sys.executable).parent / "nbgrader"
    if reason is None and not exe.exists():
        reason = f"no nbgrader executable next to {sys.executable}"
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"nbgrader test cannot run on CI: {reason}")
        pytest.skip(reason)
    return exe


def _run(exe, course, *args):
    # nbgrader runs `alembic` as a subprocess: this venv's bin must come first on PATH.
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    done = subprocess.run([str(exe), *args], cwd=course, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done


def _submit(course, release, student, answers):
    """Copy the release to submitted/<student>/ps1, with the answer cells replaced by answers (by grade_id)."""
    target = course / "submitted" / student / "ps1"
    target.mkdir(parents=True)
    for path in release.glob("*.ipynb"):
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            grade_id = cell.metadata.get("nbgrader", {}).get("grade_id")
            if grade_id in answers:
                cell.source = answers[grade_id]
        nbformat.write(nb, target / path.name)


def test_nbgrader_grades_the_reference_answers_full_and_the_blank_release_zero(tmp_path):
    exe = _nbgrader()
    course = tmp_path / "course"
    source = course / "source" / "ps1"
    build_nbgrader_source(source, names=ASSIGNMENT, notebooks_dir=ROOT / "notebooks")
    (course / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.root = {str(course)!r}\n"
        "c.CourseDirectory.course_id = 'maneuverability'\n"
        f"c.CourseDirectory.db_url = 'sqlite:///{course / 'gradebook.db'}'\n"
        f"c.Exchange.root = {str(tmp_path / 'exchange')!r}\n"
        "c.ExecutePreprocessor.kernel_name = 'python3'\n", encoding="utf-8")

    start = time.perf_counter()
    _run(exe, course, "generate_assignment", "ps1", "--force")
    generated = time.perf_counter() - start
    release = course / "release" / "ps1"
    released = {p.name: nbformat.read(p, as_version=4) for p in release.glob("*.ipynb")}
    assert sorted(released) == ASSIGNMENT
    text = "\n".join(c.source for nb in released.values() for c in nb.cells)
    assert "### BEGIN SOLUTION" not in text and "YOUR CODE HERE" in text
    assert "# HINT:" in text                          # the hints survive nbgrader's placeholder
    assert "explorers" not in text                    # no widget cell in the graded notebooks

    answers = {}
    for path in source.glob("*.ipynb"):
        for cell in nbformat.read(path, as_version=4).cells:
            meta = cell.metadata.get("nbgrader", {})
            if meta.get("solution"):
                answers[meta["grade_id"]] = cell.source
    assert len(answers) == 5
    _submit(course, release, "full", answers)
    _submit(course, release, "empty", {})
    start = time.perf_counter()
    _run(exe, course, "autograde", "ps1", "--force")
    graded = time.perf_counter() - start

    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        full, empty = (gradebook.find_submission("ps1", s) for s in ("full", "empty"))
        scores = {s: (sub.score, sub.max_score) for s, sub in (("full", full), ("empty", empty))}
        per_check = {g.cell.name: g.auto_score for nb in full.notebooks for g in nb.grades}
    print(f"nbgrader: generate {generated:.1f} s, autograde {graded:.1f} s, scores {scores}, {per_check}")
    assert scores == {"full": (5.0, 5.0), "empty": (0.0, 5.0)}
    assert len(per_check) == 5 and all(v == 1.0 for v in per_check.values())
    shutil.rmtree(tmp_path / "exchange", ignore_errors=True)
