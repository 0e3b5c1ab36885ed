"""The student edition: placeholders instead of solutions, every notebook with a marker, a stop at the
first exercise, readable past it cell by cell, verdicts instead of tracebacks, and nothing overwritten."""
import hashlib
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from maneuverlib.cli import main
from maneuverlib.course.student import (
    BEGIN,
    EDITION_NOTE,
    END,
    MARKER_FILE,
    build_student_edition,
    is_answer_cell,
    nbgrader_notebook,
    strip_solutions,
    student_notebook,
)

ROOT = Path(__file__).resolve().parent.parent
ALL = sorted((ROOT / "notebooks").glob("*.ipynb"))
MARKED = [p for p in ALL if any(c.cell_type == "code" and BEGIN in c.source
                                for c in nbformat.read(p, as_version=4).cells)]
HINT = re.compile(r"# HINT:(.*)")
PLACEHOLDER = re.compile(r'raise NotImplementedError\("(.*)"\)')


def placeholder_messages(nb):
    """Return the messages of the placeholders of a student notebook."""
    return [m.group(1) for c in nb.cells for m in PLACEHOLDER.finditer(c.source)]


def solution_lines(nb):
    """Return the code lines between the solution markers of a notebook (hints excluded)."""
    lines = []
    for cell in nb.cells:
        inside = False
        for line in cell.source.splitlines():
            if line.strip() == BEGIN:
                inside = True
            elif line.strip() == END:
                inside = False
            elif inside and line.strip() and "# HINT:" not in line:
                lines.append(line.strip())
    return lines


def run(nb, allow_errors=False):
    """Execute nb in a fresh kernel from the repository root (raises CellExecutionError unless allow_errors)."""
    client = NotebookClient(nb, timeout=120, startup_timeout=180, kernel_name="python3", allow_errors=allow_errors,
                            shutdown_kernel="immediate", resources={"metadata": {"path": str(ROOT)}})
    client.execute()
    return nb


def errors(nb):
    """Return {cell index: error output} of an executed notebook."""
    return {k: o for k, c in enumerate(nb.cells) if c.cell_type == "code"
            for o in c.outputs if o.output_type == "error"}


def digest(folder):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(Path(folder).glob("*.ipynb"))}


@pytest.fixture(scope="module")
def edition(tmp_path_factory):
    out = tmp_path_factory.mktemp("student")
    return {p.name: p for p in build_student_edition(out, ROOT / "notebooks", wheel=False)}


# The editions run cell by cell past every blank (a kernel each, shared by the tests of this file).
RUN_THROUGH = ("01_free_fall.ipynb", "02_ball_path.ipynb", "04_nonlinear_abs_model.ipynb")


@pytest.fixture(scope="module")
def run_through(edition):
    """Return name -> the edition's notebook of that name run to its end past every error (each run once)."""
    runs = {}

    def get(name):
        if name not in runs:
            runs[name] = run(nbformat.read(edition[name], as_version=4), allow_errors=True)
        return runs[name]
    return get


def test_every_notebook_with_a_marker_is_in_the_edition(edition):
    assert sorted(edition) == sorted([p.name for p in MARKED] + ["00_course.ipynb"])   # and the course map
    assert {"m2_own_problem.ipynb", "m3_report.ipynb"} <= set(edition)   # the assignments' templates
    assert {p.name for p in ALL if p.name[:2].isdigit() and p.stem != "00_course"} <= set(edition)  # the map has none


@pytest.mark.parametrize("path", MARKED, ids=lambda p: p.name)
def test_student_edition_holds_no_solution_line(edition, path):
    solution = nbformat.read(path, as_version=4)
    student = nbformat.read(edition[path.name], as_version=4)
    text = "\n".join(c.source for c in student.cells)
    lines = solution_lines(solution)
    assert lines, f"{path.name} marks no solution"
    for line in lines:
        assert line not in text, f"solution line left in the student {path.name}: {line}"
    assert "YOUR CODE HERE" in text and "raise NotImplementedError" in text
    assert "Exercise: write" not in text
    assert all(c.get("outputs", []) == [] for c in student.cells if c.cell_type == "code")
    assert student.cells[0].source.startswith(EDITION_NOTE)  # it says that maneuverlib holds the solutions
    assert "reference solutions" in EDITION_NOTE
    body = [c for c in student.cells[1:] if "selfcheck.install_cell_guard()" not in c.source]
    kept = [c for c in solution.cells if not is_answer_cell(c)]   # the key's answer cells are left out
    assert len(body) == len(kept)
    for a, b in zip(body, kept):                             # everything outside the regions is unchanged
        if BEGIN not in b.source:
            assert a.source == b.source


@pytest.mark.slow  # a kernel per notebook
@pytest.mark.parametrize("path", MARKED, ids=lambda p: p.name)
def test_student_notebook_stops_at_its_first_exercise(edition, run_through, path):
    nb = nbformat.read(edition[path.name], as_version=4)
    first = next(k for k, c in enumerate(nb.cells) if c.cell_type == "code" and "YOUR CODE HERE" in c.source)
    if path.name in RUN_THROUGH:
        # Run All stops at the first cell that fails, and the cells before it ran as in any run: the
        # notebook run past every error shows where that is, without a kernel of its own.
        whole = run_through(path.name)
        assert errors(whole), f"{path.name}: the edition ran to its end without an error"
        nb = nbformat.v4.new_notebook(cells=whole.cells[:min(errors(whole)) + 1])
    else:
        with pytest.raises(CellExecutionError):
            run(nb)
    # What the student reads (the cell's error output, as the cell guard shows it): the first blank's hint.
    (shown,) = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert shown.ename == "NotImplementedError"
    assert placeholder_messages(nbformat.read(edition[path.name], as_version=4))[0] in shown.evalue
    ran = [k for k, c in enumerate(nb.cells) if c.cell_type == "code" and c.execution_count is not None]
    # A blank number stops its own cell; a blank function stops the next code cell, which calls it.
    after = next((k for k, c in enumerate(nb.cells) if k > first and c.cell_type == "code"), first)
    assert max(ran) in (first, after), f"stopped at cell {max(ran)}, first exercise is cell {first}"


@pytest.mark.slow  # a kernel per notebook
@pytest.mark.parametrize("name", RUN_THROUGH)
def test_cell_by_cell_past_a_blank_every_dependent_cell_gives_the_placeholders_message(run_through, name):
    nb = run_through(name)
    failed, messages = errors(nb), placeholder_messages(nb)
    assert len(failed) >= 2, "no cell depends on the blank?"
    for k, error in failed.items():
        assert error.ename == "NotImplementedError", f"cell {k}: {error.ename}: {error.evalue}"
        assert any(m in error.evalue for m in messages), f"cell {k}: {error.evalue}"
    if name.startswith("04"):   # the example: the figure cell after the 1000 s run
        figure = next(k for k, c in enumerate(nb.cells) if "your abs_eom" in c.source and "plots.track" in c.source)
        assert figure in failed and "name 'mine' is not defined" in failed[figure].evalue


@pytest.mark.slow  # a kernel per notebook
def test_a_failed_check_ends_the_cell_with_its_verdict():
    solution = nbformat.read(ROOT / "notebooks" / "01_free_fall.ipynb", as_version=4)
    check_cell = next(c for c in solution.cells if "selfcheck.free_fall_rhs(" in c.source)
    wrong = ("import numpy as np\nfrom maneuverlib.teach import selfcheck\n\n"
             "def free_fall_rhs(t, state, m, rho, A, Cd, g):\n"
             "    z, zdot = state\n    return np.array([zdot, -g - rho * A * Cd * zdot**2 / (2 * m)])")
    cells = [nbformat.v4.new_code_cell(wrong), nbformat.v4.new_code_cell(check_cell.source)]
    nb = nbformat.v4.new_notebook(cells=cells)
    with pytest.raises(CellExecutionError) as failure:
        run(nb)
    verdict = ("free_fall_rhs: looks like the drag uses zdot**2 without abs(): then it pushes the ball down "
               "while it falls.")
    assert failure.value.ename == "AssertionError"
    assert failure.value.evalue == verdict
    last_line = [line for line in nb.cells[1].outputs[0].traceback if line.strip()][-1]
    assert re.sub(r"\x1b\[[0-9;]*m", "", last_line) == f"AssertionError: {verdict}"


@pytest.mark.parametrize("path", MARKED, ids=lambda p: p.name)
def test_hints_read_as_sentences(path):
    hints = [m.group(1).strip() for c in nbformat.read(path, as_version=4).cells for m in HINT.finditer(c.source)]
    assert hints, path.name
    for hint in hints:
        assert hint[0].isupper() and hint.endswith(".") and len(hint.split()) >= 6, hint


def test_strip_solutions_keeps_indentation_and_hints():
    source = ("def f(x):\n    ### BEGIN SOLUTION\n    # HINT: Return the square of x.\n    return x * x\n"
              "    ### END SOLUTION\n")
    student, count = strip_solutions(source)
    assert count == 1
    assert student.splitlines() == ["def f(x):", "    # YOUR CODE HERE", "    # HINT: Return the square of x.",
                                    '    raise NotImplementedError("Return the square of x.")']


def test_unbalanced_markers_are_rejected():
    with pytest.raises(ValueError, match="without an END"):
        strip_solutions("### BEGIN SOLUTION\nx = 1\n")


# ---------------------------------------------------------------- nothing overwritten

def test_student_refuses_the_repository_notebooks_folder(capsys):
    before = digest(ROOT / "notebooks")
    assert main(["student", "--out", str(ROOT / "notebooks"), "--force"]) == 2
    assert "refusing to write into" in capsys.readouterr().err
    assert digest(ROOT / "notebooks") == before
    assert not (ROOT / "notebooks" / MARKER_FILE).exists()


def test_student_refuses_a_folder_inside_the_notebooks_folder(capsys):
    assert main(["student", "--out", str(ROOT / "notebooks" / "student")]) == 2
    assert "the course's notebooks folder" in capsys.readouterr().err
    assert not (ROOT / "notebooks" / "student").exists()


def test_student_refuses_a_folder_of_notebooks_it_did_not_write(tmp_path, capsys):
    (tmp_path / "my_work.ipynb").write_text("{}", encoding="utf-8")
    assert main(["student", "--out", str(tmp_path), "--force"]) == 2
    err = capsys.readouterr().err
    assert "holds files this command did not write (my_work.ipynb" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my_work.ipynb"]


def test_student_never_overwrites_without_force(tmp_path, capsys):
    out = tmp_path / "edition"
    assert main(["student", "--out", str(out), "--no-wheel"]) == 0
    assert (out / MARKER_FILE).exists()
    mine = out / "01_free_fall.ipynb"
    mine.write_text(mine.read_text(encoding="utf-8").replace("YOUR CODE HERE", "my answer"), encoding="utf-8")
    capsys.readouterr()
    assert main(["student", "--out", str(out), "--no-wheel"]) == 2
    assert "pass --force to replace them" in capsys.readouterr().err
    assert "my answer" in mine.read_text(encoding="utf-8")        # the student's work is still there
    assert main(["student", "--out", str(out), "--force", "--no-wheel"]) == 0
    assert "my answer" not in mine.read_text(encoding="utf-8")


def test_nbgrader_source_obeys_the_same_rules(tmp_path, capsys):
    out = tmp_path / "source" / "ps1"
    args = ["student", "--nbgrader", "--out", str(out), "01_free_fall.ipynb", "06_circle_test.ipynb"]
    assert main(args) == 0
    assert sorted(p.name for p in out.glob("*.ipynb")) == ["01_free_fall.ipynb", "06_circle_test.ipynb"]
    assert main(args) == 2 and "pass --force" in capsys.readouterr().err
    assert main(["student", "--nbgrader", "--out", str(ROOT / "notebooks")]) == 2


# ---------------------------------------------------------------- nbgrader metadata from the markers

def test_nbgrader_metadata_is_derived_from_the_markers():
    nb, points = nbgrader_notebook(nbformat.read(ROOT / "notebooks" / "06_circle_test.ipynb", as_version=4),
                                   "06_circle_test")
    graded = [c for c in nb.cells if "nbgrader" in c.metadata]
    answers = [c for c in graded if c.metadata.nbgrader.solution]
    checks = [c for c in graded if c.metadata.nbgrader.grade]
    assert len(answers) == 6 and len(checks) == 6 and points == 6
    for cell in answers:
        assert BEGIN in cell.source and not cell.metadata.nbgrader.locked
        # the hint stays above the region, where nbgrader's own placeholder keeps it
        assert cell.source.index("# HINT:") < cell.source.index(BEGIN)
    for cell in checks:
        meta = cell.metadata.nbgrader
        assert "verdict.message" in cell.source and meta.locked and meta.points == 1
        assert "### BEGIN HIDDEN TESTS" in cell.source          # the stored reference values decide
    assert len({c.metadata.nbgrader.grade_id for c in graded}) == len(graded)
    assert not any("explorers" in c.source for c in nb.cells)          # no widgets in a graded notebook


def test_m2s_worked_example_runs_in_the_edition_and_only_the_students_own_cell_is_blank(edition):
    nb = run(nbformat.read(edition["m2_own_problem.ipynb"], as_version=4), allow_errors=True)
    failed = errors(nb)
    assert len(failed) == 1, {k: e.evalue for k, e in failed.items()}
    (k,) = failed
    assert "YOUR CODE HERE" in nb.cells[k].source and "def kick_rhs" not in nb.cells[k].source


def test_answer_cells_of_the_key_are_dropped_from_the_edition_and_the_nbgrader_source():
    nb = nbformat.v4.new_notebook()
    question = nbformat.v4.new_markdown_cell("**Why does it turn?** Think of the single screw.")
    answer = nbformat.v4.new_markdown_cell("Because the single screw pushes the stern sideways.")
    answer.metadata["tags"] = ["solution"]
    code = nbformat.v4.new_code_cell(f"{BEGIN}\n# HINT: write x.\nx = 1\n{END}")
    nb.cells = [question, answer, code]
    edition, regions = student_notebook(nb)
    texts = [c.source for c in edition.cells]
    assert regions == 1 and question.source in texts and answer.source not in texts
    graded, _ = nbgrader_notebook(nb, "demo")
    assert question.source in [c.source for c in graded.cells]
    assert answer.source not in [c.source for c in graded.cells]
