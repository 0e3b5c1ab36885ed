"""The student edition: the same notebooks with every solution region replaced by a placeholder.

Solution code is marked as nbgrader marks it::

    ### BEGIN SOLUTION
    # HINT: what to write, in one line (kept for the student)
    ...the solution...
    ### END SOLUTION

In the student edition the region becomes ``# YOUR CODE HERE``, its HINT lines, and a
``raise NotImplementedError`` that says what is missing. Outputs are stripped.
"""
import re
from pathlib import Path

import nbformat

from .paths import notebooks_dir as default_notebooks_dir

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
HINT = re.compile(r"^\s*# HINT:")


def strip_solutions(source):
    """Return (source with every solution region replaced by a placeholder, number of regions)."""
    out, inside, count, hints, indent = [], False, 0, [], ""
    for line in source.splitlines():
        stripped = line.strip()
        if stripped == BEGIN:
            if inside:
                raise ValueError("nested '### BEGIN SOLUTION'")
            inside, hints, indent = True, [], line[: len(line) - len(line.lstrip())]
            continue
        if stripped == END:
            if not inside:
                raise ValueError("'### END SOLUTION' without a BEGIN")
            what = "; ".join(h.split("# HINT:", 1)[1].strip() for h in hints) or "the missing lines"
            message = f"Exercise: write {what}".replace('"', "'")
            out.append(f"{indent}# YOUR CODE HERE")
            out.extend(hints)
            out.append(f'{indent}raise NotImplementedError("{message}")')
            inside, count = False, count + 1
            continue
        if inside:
            if HINT.match(line):
                hints.append(line)
        else:
            out.append(line)
    if inside:
        raise ValueError("'### BEGIN SOLUTION' without an END")
    return "\n".join(out), count


def student_notebook(nb):
    """Return (a copy of notebook nb for students, number of solution regions replaced)."""
    nb = nbformat.from_dict(nb)
    total = 0
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.source, count = strip_solutions(cell.source)
            total += count
            cell.outputs, cell.execution_count = [], None
    return nb, total


def build_student_edition(out_dir, notebooks_dir=None):
    """Write the student edition of every notebook with exercises to out_dir; return the paths."""
    notebooks_dir = Path(notebooks_dir) if notebooks_dir else default_notebooks_dir()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(notebooks_dir.glob("*.ipynb")):
        nb, count = student_notebook(nbformat.read(path, as_version=4))
        if count == 0:
            continue
        target = out_dir / path.name
        nbformat.write(nb, target)
        written.append(target)
    return written
