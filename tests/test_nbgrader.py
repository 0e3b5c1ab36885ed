"""nbgrader for real: the release built from the course's markers, autograded, fed back.

A scratch course gets notebook 01 as assignment ps1 (one notebook: it runs four times; nbgrader
source written by `python -m maneuverlib student --nbgrader`: cell metadata derived from the markers, a hidden test
of stored reference values in each check cell). `nbgrader generate_assignment` builds the release;
`nbgrader autograde` grades four submissions: the reference answers (full marks), the release as
handed out (zero), the function answers delegated to the library (those score zero) and the function
answers with one usual mistake each (each loses its own point); `generate_feedback` writes the HTML,
which must hold the verdicts and no line of the library's source and no path. Without
nbgrader (the `instructor` extra) the test skips - except on CI (CI=true), where a skip would hide a
failure.
"""
import html
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from maneuverlib.course.student import EDITION_NOTE, build_nbgrader_source
from maneuverlib.teach.grading import FEEDBACK_CONFIG

ROOT = Path(__file__).resolve().parent.parent
ASSIGNMENT = ["01_free_fall.ipynb"]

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
    done = subprocess.run([str(exe), *args], cwd=course, env=env, capture_output=True, text=True, timeout=600)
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


DELEGATED = {"def free_fall_rhs": "from maneuverlib.balls import free_fall_rhs  # the library's reference"}
MISTAKES = {"def free_fall_rhs": ("abs(zdot) * zdot", "zdot")}                 # linear drag


def _variant(answers, change):
    """Return answers with each answer cell that a key of change defines replaced by change(key, source)."""
    out = {}
    for grade_id, source in answers.items():
        key = next((k for k in DELEGATED if k in source), None)
        out[grade_id] = change(key, source) if key else source
    return out


def _library_lines():
    """Return the stripped lines of the teaching aids' source that are long enough to be recognised."""
    lines = set()
    for path in (ROOT / "maneuverlib").rglob("*.py"):
        lines |= {line.strip() for line in path.read_text(encoding="utf-8").splitlines() if len(line.strip()) > 30}
    return lines


def test_nbgrader_round_trip_scores_reference_full_mistakes_their_own_points_delegation_and_blank_zero(tmp_path):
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
        "c.ExecutePreprocessor.kernel_name = 'python3'\n" + FEEDBACK_CONFIG, encoding="utf-8")

    start = time.perf_counter()
    _run(exe, course, "generate_assignment", "ps1", "--force")
    release = course / "release" / "ps1"
    released = {p.name: nbformat.read(p, as_version=4) for p in release.glob("*.ipynb")}
    assert sorted(released) == ASSIGNMENT
    text = "\n".join(c.source for nb in released.values() for c in nb.cells)
    assert "### BEGIN SOLUTION" not in text and "YOUR CODE HERE" in text
    assert "# HINT:" in text                          # the hints survive nbgrader's placeholder
    assert "HIDDEN TESTS" not in text and "pickle" not in text   # the stored values are not handed out
    assert all(nb.cells[0].source == EDITION_NOTE for nb in released.values())  # the note on the library
    assert "explorers" not in text                    # no widget cell in the graded notebooks

    answers = {}
    for path in source.glob("*.ipynb"):
        for cell in nbformat.read(path, as_version=4).cells:
            meta = cell.metadata.get("nbgrader", {})
            if meta.get("solution"):
                answers[meta["grade_id"]] = cell.source
    assert len(answers) == 2
    submissions = {"full": answers, "empty": {},
                   "delegated": _variant(answers, lambda key, src: DELEGATED[key]),
                   "mistaken": _variant(answers, lambda key, src: src.replace(*MISTAKES[key]))}
    for student, cells in submissions.items():
        _submit(course, release, student, cells)
    _run(exe, course, "autograde", "ps1", "--force")
    _run(exe, course, "generate_feedback", "ps1", "--force")
    elapsed = time.perf_counter() - start

    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        scores = {}
        for student in submissions:
            submission = gradebook.find_submission("ps1", student)
            scores[student] = {g.cell.name: g.score for nb in submission.notebooks for g in nb.grades}
    print(f"nbgrader round trip (generate, autograde x{len(submissions)}, feedback): {elapsed:.1f} s; {scores}")
    checks = sorted(scores["full"])
    function_checks = [c for c in checks if c.endswith("check-1")]   # free_fall_rhs (drop_from_30_m: a number)
    assert len(checks) == 2 and all(scores["full"][c] == 1.0 for c in checks)
    assert all(scores["empty"][c] == 0.0 for c in checks)
    for student in ("delegated", "mistaken"):   # each loses exactly the points of the answers it changed
        assert {c: scores[student][c] for c in checks} == {c: 0.0 if c in function_checks else 1.0 for c in checks}

    # A library line that is also a line of the notebooks (or of an answer) may be shown: it is the student's.
    ours = {line.strip() for path in source.glob("*.ipynb") for c in nbformat.read(path, as_version=4).cells
            for line in re.sub(r"### BEGIN HIDDEN TESTS.*?### END HIDDEN TESTS", "", c.source, flags=re.S).splitlines()
            } | {line.strip() for cells in submissions.values()
                                                  for text in cells.values() for line in text.splitlines()}
    library, roots = _library_lines() - ours, (str(tmp_path), str(ROOT), sys.prefix, "/home/", "/tmp/")
    feedback = {p: html.unescape(re.sub(r"<[^>]+>", "", p.read_text(encoding="utf-8")))
                for p in (course / "feedback").rglob("*.html")}
    assert len(feedback) == len(submissions) * len(ASSIGNMENT)
    for path, page in feedback.items():
        shown = {line.strip() for line in page.splitlines()}
        assert not shown & library, f"{path.name}: library source in the feedback: {sorted(shown & library)[:2]}"
        assert not [r for r in roots if r in page], f"{path.parent.parent.name}/{path.name}: a path in the feedback"
        assert "HIDDEN TESTS" not in page and "pickle.loads" not in page
    empty = "\n".join(page for p, page in feedback.items() if "empty" in p.parts)
    assert "free_fall_rhs is not written yet - Compute zddot" in empty and "not written yet: " not in empty
    delegated = "\n".join(page for p, page in feedback.items() if "delegated" in p.parts)
    assert "calls the library's reference (maneuverlib.balls.free_fall_rhs)" in delegated
    mistaken = "\n".join(page for p, page in feedback.items() if "mistaken" in p.parts)
    assert "linear drag" in mistaken
    shutil.rmtree(tmp_path / "exchange", ignore_errors=True)
