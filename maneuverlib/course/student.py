"""The student edition: the same notebooks with every solution region replaced by a placeholder,
and the nbgrader source of an assignment, derived from the same markers.

Solution code is marked as nbgrader marks it::

    ### BEGIN SOLUTION
    # HINT: What to write, as a sentence (kept for the student).
    ...the solution...
    ### END SOLUTION

In the student edition the region becomes ``# YOUR CODE HERE``, its HINT lines, and a
``raise NotImplementedError`` whose message is the hint. Outputs are stripped. Every notebook with at
least one region is in the edition. The edition is written only into a folder that is new, empty, or
an earlier edition (marked by the file :data:`MARKER_FILE`); existing files are replaced only with
``force=True``. The course's own notebooks folder is never a target.
"""
import re
import secrets
from pathlib import Path

import nbformat

from ..teach.grading import with_hidden_test
from .paths import notebooks_dir as default_notebooks_dir

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
HINT = re.compile(r"^\s*# HINT:")
MARKER_FILE = ".student-edition"
# A markdown cell tagged so is an answer of the key (to a "why" or "reflect" question): the lesson asks,
# the key answers. The edition and the nbgrader source drop it.
ANSWER_TAG = "solution"
CHECK = re.compile(r"\bselfcheck\.\w+\(")
EXPLORER = "maneuverlib.teach.explorers"

EDITION_NOTE = """\
**Student edition.** The solutions of this notebook's exercises were taken out: each cell marked
`# YOUR CODE HERE` is yours to write (its hint says what), and the check cell after it tells you whether
it is right - or which mistake it recognises. *Run All* stops at the first exercise you have not written
yet; run the cells one by one to read past it.

The course library `maneuverlib`, which the notebooks import, is the course's physics, so it also holds
the reference solutions the checks compare with (e.g. `maneuverlib.balls.free_fall_rhs`). Write your own
before you look there: graded work is marked on your cells, not on the library's."""

GUARD_IMPORT = ("from maneuverlib.teach import selfcheck\n"
                "selfcheck.install_cell_guard()  # a cell that needs an unwritten or failed exercise names it")


class EditionError(ValueError):
    """Raised when an edition would be written where it must not be (the message says why and what to do)."""


def _hint_sentence(hints):
    """Return the placeholder's message: the hint lines as one sentence (or a default)."""
    text = " ".join(h.split("# HINT:", 1)[1].strip() for h in hints).replace('"', "'")
    return text or "Write the missing lines marked YOUR CODE HERE."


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
            out.append(f"{indent}# YOUR CODE HERE")
            out.extend(hints)
            out.append(f'{indent}raise NotImplementedError("{_hint_sentence(hints)}")')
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


def is_answer_cell(cell):
    """Return whether a cell is a markdown answer of the key (tagged ANSWER_TAG)."""
    return cell.cell_type == "markdown" and ANSWER_TAG in cell.get("metadata", {}).get("tags", [])


def has_solutions(nb):
    """Return whether a notebook has at least one solution region in a code cell."""
    return any(c.cell_type == "code" and BEGIN in c.source for c in nb.cells)


def _new_id(nb):
    """Return a cell id that the notebook does not use yet."""
    used = {c.get("id") for c in nb.cells}
    while True:
        cell_id = secrets.token_hex(4)
        if cell_id not in used:
            return cell_id


def student_notebook(nb):
    """Return (a copy of notebook nb for students, number of solution regions replaced).

    The copy opens with the edition's note; a notebook that does not import the self-checks gets
    that import (second cell), so that cells depending on an unwritten exercise name it.
    """
    nb = nbformat.from_dict(nb)
    nb.cells = [c for c in nb.cells if not is_answer_cell(c)]
    total = 0
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.source, count = strip_solutions(cell.source)
            total += count
            cell.outputs, cell.execution_count = [], None
    head = [nbformat.v4.new_markdown_cell(EDITION_NOTE)]
    head[0].id = _new_id(nb)
    guard = nbformat.v4.new_code_cell(GUARD_IMPORT)
    guard.id = _new_id(nb)
    head.append(guard)
    nb.cells[:0] = head
    return nb, total


def _check_target(out_dir, sources_dir, names, force):
    """Raise EditionError unless writing the files names into out_dir is safe."""
    out = Path(out_dir).resolve()
    for protected in {default_notebooks_dir().resolve(), Path(sources_dir).resolve()}:
        if out == protected or out.is_relative_to(protected):
            raise EditionError(f"refusing to write into {out}: that is the course's notebooks folder (the "
                               f"solution key); choose another folder, e.g. --out build/student")
    if out.exists() and not out.is_dir():
        raise EditionError(f"refusing to write into {out}: it is a file, not a folder")
    if out.is_dir() and not (out / MARKER_FILE).exists():
        foreign = sorted(p.name for p in out.glob("*.ipynb"))
        if foreign:
            raise EditionError(f"refusing to write into {out}: it holds notebooks this command did not write "
                               f"({', '.join(foreign[:3])}{', ...' if len(foreign) > 3 else ''}; no {MARKER_FILE} "
                               f"marker); choose a new or empty folder")
    existing = [name for name in names if (out / name).exists()]
    if existing and not force:
        raise EditionError(f"refusing to overwrite {len(existing)} file(s) in {out} ({', '.join(existing[:3])}"
                           f"{', ...' if len(existing) > 3 else ''}); pass --force to replace them")


def _write_all(out_dir, notebooks, note):
    """Write {name: notebook} and the marker file into out_dir; return the notebook paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER_FILE).write_text(note, encoding="utf-8")
    written = []
    for name, nb in notebooks.items():
        nbformat.write(nb, out / name)
        written.append(out / name)
    return written


def _sources(notebooks_dir, names=None):
    """Return {name: notebook} of the notebooks with solution regions (only names, if given)."""
    folder = Path(notebooks_dir) if notebooks_dir else default_notebooks_dir()
    paths = [folder / n for n in names] if names else sorted(folder.glob("*.ipynb"))
    out = {}
    for path in paths:
        if not path.exists():
            raise FileNotFoundError(f"no notebook {path}")
        nb = nbformat.read(path, as_version=4)
        if has_solutions(nb):
            out[path.name] = nb
        elif names:
            raise EditionError(f"{path.name} has no solution region ({BEGIN} ... {END}) to hand out")
    return folder, out


def build_student_edition(out_dir, notebooks_dir=None, force=False):
    """Write the student edition of every notebook with a solution region to out_dir; return the paths."""
    folder, sources = _sources(notebooks_dir)
    _check_target(out_dir, folder, list(sources), force)
    editions = {name: student_notebook(nb)[0] for name, nb in sources.items()}
    return _write_all(out_dir, editions, "The student edition, written by `python -m maneuverlib student`.\n")


# ---------------------------------------------------------------- nbgrader

def _nbgrader(**fields):
    """Return the nbgrader cell metadata (schema 3) with fields."""
    return {"schema_version": 3, "task": False, **fields}


def _hints_before_region(source):
    """Return source with each region's HINT lines moved just above its BEGIN marker.

    nbgrader replaces the whole region by its own placeholder; above it, the hint survives.
    """
    out, region, hints = [], None, []
    for line in source.splitlines():
        if line.strip() == BEGIN:
            region, hints = [line], []
        elif region is not None and line.strip() == END:
            out.extend(hints + region + [line])
            region = None
        elif region is not None:
            (hints if HINT.match(line) else region).append(line)
        else:
            out.append(line)
    return "\n".join(out)


def nbgrader_notebook(nb, stem, points=1):
    """Return (a copy of nb with nbgrader metadata derived from the markers, total points).

    Cells with a solution region become answer cells (solution, unlocked); cells that run a
    self-check become autograded test cells (grade, locked, ``points`` each) with a hidden test of
    stored reference values (:mod:`maneuverlib.teach.grading`); every other cell is left alone. The
    edition's note and the cell guard open the notebook. The explorer cells (widgets) and the
    markdown heading just before them are dropped, and so are the key's answer cells (markdown tagged
    ANSWER_TAG).
    """
    nb = nbformat.from_dict(nb)
    cells, total, answers, checks = [], 0, 0, 0
    for cell in nb.cells:
        if cell.cell_type == "code" and EXPLORER in cell.source:
            if cells and cells[-1].cell_type == "markdown" and "Explore" in cells[-1].source:
                cells.pop()
            continue
        if is_answer_cell(cell):
            continue  # the key's written answers stay with the instructor, as in the edition
        cell = nbformat.from_dict(cell)
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
            if BEGIN in cell.source:
                strip_solutions(cell.source)  # raises on unbalanced markers
                answers += 1
                cell.source = _hints_before_region(cell.source)
                cell.metadata["nbgrader"] = _nbgrader(solution=True, grade=False, locked=False,
                                                      grade_id=f"{stem}-answer-{answers}")
            elif CHECK.search(cell.source):
                checks += 1
                total += points
                cell.source = with_hidden_test(cell.source)  # the graded decision: stored reference values
                cell.metadata["nbgrader"] = _nbgrader(solution=False, grade=True, locked=True, points=points,
                                                      grade_id=f"{stem}-check-{checks}")
        cells.append(cell)
    # The release keeps the note on what the library holds, and the guard (after the loop: not a graded cell).
    head = [nbformat.v4.new_markdown_cell(EDITION_NOTE), nbformat.v4.new_code_cell(GUARD_IMPORT)]
    for cell in head:
        cell.id = _new_id(nb)
    nb.cells = head + cells
    return nb, total


def build_nbgrader_source(out_dir, names=None, notebooks_dir=None, force=False):
    """Write nbgrader source notebooks (solutions kept, metadata from the markers) to out_dir; return paths.

    out_dir is an assignment folder of an nbgrader course, e.g. ``course/source/ps1``.
    """
    folder, sources = _sources(notebooks_dir, names)
    _check_target(out_dir, folder, list(sources), force)
    graded = {name: nbgrader_notebook(nb, Path(name).stem)[0] for name, nb in sources.items()}
    return _write_all(out_dir, graded, "nbgrader source, written by `python -m maneuverlib student --nbgrader`.\n")
