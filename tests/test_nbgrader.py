"""nbgrader for real: the release built from the course's markers, autograded, fed back.

A scratch course gets notebooks 01, 04, 06 and 07 as assignment ps1 (nbgrader source written by
`python -m maneuverlib student --nbgrader`: cell metadata derived from the markers, a hidden test of
stored reference values in each check cell). `nbgrader generate_assignment` builds the release;
`nbgrader autograde` grades the submissions: the reference answers (full marks), the release as handed
out (zero), the function answers delegated to the library (those score zero), and every usual mistake
of these notebooks listed in test_mistakes.MISTAKES (the one table of mistakes), injected into the
key's answer cell. `generate_feedback` writes the HTML, which must hold the verdicts and no line of
the library's source and no path. Without nbgrader (the `instructor` extra) the test skips - except
on CI (CI=true), where a skip would hide a failure.

What a mistake costs: the point of the graded cell whose answer it changed, and no other (error
carried forward). 04's abs_eom check accepts an abs_eom that, run with the reference right-hand
sides in place of the student's, gives the reference; its vlcc_rhs check the same over the reference
abs_eom; its 1000 s yaw rate the student's own vlcc_rhs integrated right - in the visible check and in
the hidden test alike - so a wrong sway_rhs costs the sway_rhs point alone. Later cells that need a
simulator take the library's reference when the student's model has not passed (so 04's Nv-halved yaw
rate keeps its point too).

Speed (a notebook's execution, mostly its kernel's imports, is the cost): a submission holds only the
notebooks it changes (nbgrader scores a missing notebook 0 without running it; only the submitted
notebooks' grades are compared), and mistakes that change different answer cells of a notebook share a
submission (each costs only its own cell's point, so each stays attributable; the expected loss is the
union, asserted exactly).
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
from test_mistakes import MISTAKES

from maneuverlib.course.student import EDITION_NOTE, build_nbgrader_source
from maneuverlib.teach.grading import CHECK_CALL, FEEDBACK_CONFIG

ROOT = Path(__file__).resolve().parent.parent
ASSIGNMENT = ["01_free_fall.ipynb", "04_nonlinear_abs_model.ipynb", "06_circle_test.ipynb", "07_zigzag_test.ipynb"]

pytestmark = pytest.mark.slow

# function -> (the check that grades it, code appended to its answer cell: the answer delegated to the
# library - an import, a wrapper, an alias - after the student's own definition)
DELEGATED = {
    "free_fall_rhs": ("free_fall_rhs", "from maneuverlib.balls import free_fall_rhs  # the library's reference"),
    "surge_rhs": ("surge_rhs", "from maneuverlib.teach.checks_abs import reference_forces\n\n\n"
                               "def surge_rhs(u, v, r, ship, u_c, delta):\n"
                               "    return reference_forces(u, v, r, ship, u_c, delta)[0]"),
    "sway_rhs": ("sway_rhs", "from maneuverlib.abs_model import hull_forces\n\n\n"
                             "def sway_rhs(u, v, r, ship, u_c, delta):\n"
                             "    return hull_forces(ship, u, v, r, delta, u_c)[1] - ship.mass_kg * u * r"),
    "yaw_rhs": ("yaw_rhs", "import maneuverlib.abs_model as am\n\n\ndef yaw_rhs(u, v, r, ship, u_c, delta):\n"
                           "    return am.hull_forces(ship, u, v, r, delta, u_c)[2]"),
    "abs_eom": ("abs_eom", "from maneuverlib import accelerations\n\n\ndef abs_eom(t, s, ship, u_c, delta):\n"
                           "    return accelerations(ship, s[0], s[1], s[2], delta, u_c)"),
    "my_circle_test": ("circle_run", "from maneuverlib.teach.selfcheck import reference_circle_run as my_circle_test"),
    "first_overshoot_limit": ("first_overshoot_limit",
                              "from maneuverlib.criteria import first_overshoot_limit_deg as first_overshoot_limit"),
}
# The mistakes' submissions: each group shares one (in a notebook its mistakes change different cells).
ROUNDS = [
    ("z instead of zdot", "delta in degrees", "delta converted twice"),
    ("linear drag", "v'^2 instead of v'|v'|", "loading terms times eta"),
    ("Ys forgotten", "-m u r in yaw"),
    ("m v r in sway", "surge with sets 1-2 only"),
    ("Ydr delta r' without |delta|", "psi in degrees"),
]
# ... and the delegated submission carries the mistakes of the cells it leaves to the student: its
# vlcc_rhs (which then calls the delegated abs_eom) and 06's and 07's other graded functions.
DELEGATED_WITH = ("psi converted twice", "swapped outputs", "straight-line distance", "overshoot from zero",
                  "first rudder to starboard", "metrics: tactical diameter at 90 deg", "overshoots in radians")
NOTEBOOKS = {name: nb for name, nb in ((n, MISTAKES[n][1][0]) for n in MISTAKES) if nb in ASSIGNMENT}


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
    done = subprocess.run([str(exe), *args], cwd=course, env=env, capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done


def _submit(course, release, student, answers, notebooks):
    """Copy the notebooks of the release to submitted/<student>/ps1, with answer cells replaced (by grade_id)."""
    target = course / "submitted" / student / "ps1"
    target.mkdir(parents=True)
    for name in notebooks:
        nb = nbformat.read(release / name, as_version=4)
        for cell in nb.cells:
            grade_id = cell.metadata.get("nbgrader", {}).get("grade_id")
            if grade_id in answers:
                cell.source = answers[grade_id]
        nbformat.write(nb, target / name)


def _answer_of(answers, function):
    """Return the grade_id of the answer cell that defines function."""
    (grade_id,) = [g for g, source in answers.items() if f"def {function}(" in source]
    return grade_id


def _submission(answers, delegate=(), mistakes=()):
    """Return (answers with the functions delegate delegated and the mistakes injected, {notebook: the checks
    expected to score 0}); assert that each change's own point stays attributable (no other change costs it)."""
    out, costs = dict(answers), []   # costs: (notebook, own check, the checks it costs)
    for function in delegate:
        check, code = DELEGATED[function]
        grade_id = _answer_of(answers, function)
        out[grade_id] += f"\n\n\n{code}\n"
        costs.append((f"{grade_id.split('-answer-')[0]}.ipynb", check, {check}))
    for name in mistakes:
        check, (notebook, function, old, new, count, _), _ = MISTAKES[name]
        grade_id = _answer_of(answers, function)
        assert out[grade_id] == answers[grade_id], f"two changes of one submission change the cell of {function}"
        assert out[grade_id].count(old) >= count, f"{old!r} is not in the answer cell of {function}"
        out[grade_id] = out[grade_id].replace(old, new)
        costs.append((notebook, check.__name__, {check.__name__}))
    lost = {}
    for k, (notebook, own, cost) in enumerate(costs):
        others = [c for j, (nb, _, c) in enumerate(costs) if j != k and nb == notebook]
        assert own not in set().union(*others), f"{own}: its point is also lost to another change of its submission"
        lost.setdefault(notebook, set()).update(cost)
    return out, lost


def _library_lines():
    """Return the stripped lines of the teaching aids' source that are long enough to be recognised."""
    lines = set()
    for path in (ROOT / "maneuverlib").rglob("*.py"):
        lines |= {line.strip() for line in path.read_text(encoding="utf-8").splitlines() if len(line.strip()) > 30}
    return lines


def _course(tmp_path):
    """Write a scratch nbgrader course with ASSIGNMENT as ps1; return (course folder, source folder)."""
    course = tmp_path / "course"
    source = course / "source" / "ps1"
    build_nbgrader_source(source, names=ASSIGNMENT, notebooks_dir=ROOT / "notebooks")
    (course / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.root = {str(course)!r}\n"
        "c.CourseDirectory.course_id = 'maneuverability'\n"
        f"c.CourseDirectory.db_url = 'sqlite:///{course / 'gradebook.db'}'\n"
        f"c.Exchange.root = {str(tmp_path / 'exchange')!r}\n"
        "c.ExecutePreprocessor.kernel_name = 'python3'\n"
        # nbgrader's default of 30 s a cell is met by a kernel's first import only on a quiet machine
        "c.Execute.timeout = 300\n"
        "c.ExecutePreprocessor.shutdown_kernel = 'immediate'\n" + FEEDBACK_CONFIG, encoding="utf-8")
    return course, source


def test_every_listed_mistake_of_01_04_06_07_is_submitted():
    assert sorted([*DELEGATED_WITH, *(n for group in ROUNDS for n in group)]) == sorted(NOTEBOOKS)


def test_nbgrader_round_trip_scores_reference_full_mistakes_their_own_points_delegation_and_blank_zero(tmp_path):
    exe = _nbgrader()
    course, source = _course(tmp_path)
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

    answers, check_of, notebook_of = {}, {}, {}      # grade_id -> answer; grade_id -> check; grade_id -> notebook
    for path in source.glob("*.ipynb"):
        for cell in nbformat.read(path, as_version=4).cells:
            meta = cell.metadata.get("nbgrader", {})
            if meta.get("solution"):
                answers[meta["grade_id"]] = cell.source
            if meta.get("grade"):
                check_of[meta["grade_id"]] = CHECK_CALL.search(cell.source).group(1)
                notebook_of[meta["grade_id"]] = path.name
    checks = sorted(check_of)
    assert len(checks) == 2 + 7 + 6 + 5

    # submission -> (answers, {notebook: the checks expected to score 0})
    submissions = {"full": (answers, {nb: set() for nb in ASSIGNMENT}),
                   "empty": ({}, {nb: {check_of[c] for c in checks if notebook_of[c] == nb} for nb in ASSIGNMENT}),
                   "delegated": _submission(answers, DELEGATED, DELEGATED_WITH)}
    for k, names in enumerate(ROUNDS, 1):
        submissions[f"mistakes-{k}"] = _submission(answers, mistakes=names)
    for student, (cells, lost) in submissions.items():
        _submit(course, release, student, cells, sorted(lost))
    _run(exe, course, "autograde", "ps1", "--force")
    _run(exe, course, "generate_feedback", "ps1", "--force")
    elapsed = time.perf_counter() - start

    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        scores = {}
        for student in submissions:
            submission = gradebook.find_submission("ps1", student)
            scores[student] = {g.cell.name: g.score for nb in submission.notebooks for g in nb.grades}
    runs = sum(len(lost) for _, lost in submissions.values())
    print(f"\nnbgrader round trip (generate, autograde of {len(submissions)} submissions = {runs} notebook runs, "
          f"feedback): {elapsed:.1f} s; load {Path('/proc/loadavg').read_text().split()[:3]}")
    for student, (_, lost) in submissions.items():
        print(f"  {student:11s}", "  ".join(f"{nb[:2]}: " + "".join("1" if scores[student][c] == 1.0 else "0"
                                                                 for c in checks if notebook_of[c] == nb)
                                         for nb in sorted(lost)))
    for student, (_, lost) in submissions.items():   # each loses exactly the points stated
        for notebook, failing in lost.items():
            got = {check_of[c]: scores[student][c] for c in checks if notebook_of[c] == notebook}
            assert failing <= set(got), failing - set(got)
            assert got == {c: 0.0 if c in failing else 1.0 for c in got}, (student, notebook)

    # A library line that is also a line of the notebooks (or of an answer) may be shown: it is the student's.
    ours = {line.strip() for path in source.glob("*.ipynb") for c in nbformat.read(path, as_version=4).cells
            for line in re.sub(r"### BEGIN HIDDEN TESTS.*?### END HIDDEN TESTS", "", c.source, flags=re.S).splitlines()
            } | {line.strip() for cells, _ in submissions.values() for text in cells.values()
                 for line in text.splitlines()}
    library, roots = _library_lines() - ours, (str(tmp_path), str(ROOT), sys.prefix, "/home/", "/tmp/")
    feedback = {p: html.unescape(re.sub(r"<[^>]+>", "", p.read_text(encoding="utf-8")))
                for p in (course / "feedback").rglob("*.html")}
    assert len(feedback) == runs
    for path, page in feedback.items():
        shown = {line.strip() for line in page.splitlines()}
        assert not shown & library, f"{path.name}: library source in the feedback: {sorted(shown & library)[:2]}"
        assert not [r for r in roots if r in page], f"{path.parent.parent.name}/{path.name}: a path in the feedback"
        assert "HIDDEN TESTS" not in page and "pickle.loads" not in page

    def page(student, notebook):
        return feedback[course / "feedback" / student / "ps1" / notebook.replace(".ipynb", ".html")]

    assert "free_fall_rhs is not written yet - Compute zddot" in page("empty", ASSIGNMENT[0])
    assert "calls the library's reference (maneuverlib.balls.free_fall_rhs)" in page("delegated", ASSIGNMENT[0])
    for notebook in ASSIGNMENT:
        assert "is not written yet - " in page("empty", notebook) and "not written yet: " not in page("empty", notebook)
        own = "".join(text for grade_id, text in answers.items() if grade_id.startswith(notebook[:-len(".ipynb")]))
        delegated = [f for f in DELEGATED if f"def {f}(" in own]
        assert delegated and page("delegated", notebook).count("calls the library's reference") >= len(delegated)
    rounds = [("delegated", DELEGATED_WITH), *((f"mistakes-{k}", group) for k, group in enumerate(ROUNDS, 1))]
    for student, names in rounds:
        for name in names:            # the verdict naming the mistake reaches the student
            assert MISTAKES[name][2] in page(student, NOTEBOOKS[name]), (student, name)
    shutil.rmtree(tmp_path / "exchange", ignore_errors=True)
