"""The student edition: placeholders instead of solutions, and each notebook stops at its first exercise."""
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from maneuverlib.course.student import BEGIN, END, build_student_edition, strip_solutions

ROOT = Path(__file__).resolve().parent.parent
# the exercises and M1's own-record and hours-spent regions (the course map 00_course has none)
NOTEBOOKS = [p for p in sorted((ROOT / "notebooks").glob("[0-9]*.ipynb")) if p.stem != "00_course"] + [
    ROOT / "notebooks" / "m1_full_scale_trial.ipynb"]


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


@pytest.fixture(scope="module")
def edition(tmp_path_factory):
    out = tmp_path_factory.mktemp("student")
    return {p.name: p for p in build_student_edition(out, ROOT / "notebooks")}


def test_every_course_notebook_has_a_student_edition(edition):
    assert sorted(edition) == [p.name for p in NOTEBOOKS]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_student_edition_holds_no_solution_line(edition, path):
    solution = nbformat.read(path, as_version=4)
    student = nbformat.read(edition[path.name], as_version=4)
    text = "\n".join(c.source for c in student.cells)
    lines = solution_lines(solution)
    assert lines, f"{path.name} marks no solution"
    for line in lines:
        assert line not in text, f"solution line left in the student {path.name}: {line}"
    assert "YOUR CODE HERE" in text and "raise NotImplementedError" in text
    assert all(c.get("outputs", []) == [] for c in student.cells if c.cell_type == "code")
    # everything outside the regions is unchanged
    assert len(student.cells) == len(solution.cells)
    for a, b in zip(student.cells, solution.cells):
        if BEGIN not in b.source:
            assert a.source == b.source


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_student_notebook_stops_at_its_first_exercise(edition, path):
    nb = nbformat.read(edition[path.name], as_version=4)
    first = next(k for k, c in enumerate(nb.cells) if "YOUR CODE HERE" in c.source)
    client = NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}})
    with pytest.raises(CellExecutionError) as failure:
        client.execute()
    assert failure.value.ename == "NotImplementedError"
    assert "Exercise: write" in failure.value.evalue
    ran = [k for k, c in enumerate(nb.cells) if c.cell_type == "code" and c.execution_count is not None]
    assert max(ran) == first, f"stopped at cell {max(ran)}, first exercise is cell {first}"


def test_strip_solutions_keeps_indentation_and_hints():
    source = "def f(x):\n    ### BEGIN SOLUTION\n    # HINT: the square of x\n    return x * x\n    ### END SOLUTION\n"
    student, count = strip_solutions(source)
    assert count == 1
    assert student.splitlines() == ["def f(x):", "    # YOUR CODE HERE", "    # HINT: the square of x",
                                    '    raise NotImplementedError("Exercise: write the square of x")']


def test_unbalanced_markers_are_rejected():
    with pytest.raises(ValueError, match="without an END"):
        strip_solutions("### BEGIN SOLUTION\nx = 1\n")
