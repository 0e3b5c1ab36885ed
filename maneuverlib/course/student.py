"""The student edition: the same notebooks with every solution region replaced by a placeholder,
and the nbgrader source of an assignment, derived from the same markers.

Solution code is marked as nbgrader marks it::

    ### BEGIN SOLUTION
    # HINT: What to write, as a sentence (kept for the student).
    ...the solution...
    ### END SOLUTION

In the student edition the region becomes ``# YOUR CODE HERE``, its HINT lines, and a
``raise NotImplementedError`` whose message is the hint. Outputs are stripped. Every notebook with at
least one region is in the edition, with the course map (00_course), the data files, the model
reference (docs/model.md), the run-time pins (requirements.txt), the library's wheel and a README: a
folder that stands on its own (:func:`build_student_edition`).

The guard (:func:`_check_target`): an edition is written only into a folder that is new, empty, or an
earlier edition (marked by the file :data:`MARKER_FILE`); existing files are replaced only with
``force=True``. Never, even with ``force``: the checkout's root, its notebooks/, data/, docs/, tests/ or
package folders (nor a folder inside them), the installed package's data, and an nbgrader source folder
(the solutions) for a student edition.
"""
import re
import secrets
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat

from .._version import __version__
from ..datafiles import data_dir
from ..teach.grading import with_hidden_test
from ..validate import InputError
from .paths import notebooks_dir as default_notebooks_dir
from .paths import repository_root

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
HINT = re.compile(r"^\s*# HINT:")
MARKER_FILE = ".student-edition"
# A markdown cell tagged so is an answer of the key (to a "why" or "reflect" question): the lesson asks,
# the key answers. The edition and the nbgrader source drop it.
ANSWER_TAG = "solution"
NBGRADER_MARKER = "nbgrader source"     # the first words of the marker file of an nbgrader source folder
COURSE_MAP = "00_course.ipynb"
WHEEL = f"maneuverlib-{__version__}-py3-none-any.whl"
# a check cell (the choice of simulator is not one)
CHECK = re.compile(r"\b(?:selfcheck|stability_check|autopilot_check)\.(?!own_or_reference\()\w+\(")
EXPLORER = "maneuverlib.teach.explorers"

EDITION_NOTE = """\
**Student edition.** The solutions of this notebook's exercises were taken out: each cell marked
`# YOUR CODE HERE` is yours to write (its hint says what), and the check cell after it tells you whether
it is right - or which mistake it recognises. *Run All* stops at the first exercise you have not written
yet; run the cells one by one to read past it.

The course library `maneuverlib`, which the notebooks import, is the course's physics, so it also holds
the reference solutions the checks compare with (e.g. `maneuverlib.balls.free_fall_rhs`). Write your own
before you look there: graded work is marked on your cells, not on the library's."""

INSTALL_NOTE = f"""\
**Installing the library.** On the course's hub or on Binder it is installed already. On your own
computer (Python 3.11 or newer), in a terminal in this hand-out's folder:

    python -m venv .venv
    .venv/bin/python -m pip install -r requirements.txt {WHEEL}
    .venv/bin/jupyter lab 00_course.ipynb

(on Windows `.venv\\Scripts\\python` and `.venv\\Scripts\\jupyter`). `README.md` says what else is here:
the data files in `data/` and the model reference `docs/model.md`."""

# What a notebook says from inside the hand-out, where the course repository's commands do not exist.
HANDOUT_NOTES = {
    "m1_full_scale_trial.ipynb": """\
**Your own record, in this hand-out.** The folder `data/trials/` beside this notebook holds copies of the
sample records. Put your CSV file there (the same columns as the samples) and, in section 9, set
`my_file = "data/trials/your_record.csv"`: a path relative to this notebook.""",
    "m3_report.ipynb": """\
**Exporting the report from this hand-out** (there is no `make report` here). In a terminal in this
folder (in the Lab: File > New > Terminal) run

    jupyter nbconvert --to html --no-input --execute m3_report.ipynb

which writes `m3_report.html` beside the notebook, without the code cells; print it from the browser
to a PDF.""",
}

HANDOUT_README = f"""\
# Ship maneuverability: the student hand-out

Open `00_course.ipynb`, the course map, first. The notebooks 01-08 are the exercises, m1-m3 the
assignments; your code goes where a cell says `# YOUR CODE HERE`.

## Installing the library

On the course's hub or on Binder nothing needs installing. On your own computer (Python 3.11 or newer),
in a terminal in this folder:

```sh
python -m venv .venv
.venv/bin/python -m pip install -r requirements.txt {WHEEL}
.venv/bin/jupyter lab 00_course.ipynb
```

`requirements.txt` pins the versions the course was tested with; `{WHEEL}` is the course's library
`maneuverlib`, the physics the notebooks import (with the ship's and the balls' data).

## What is here

- `00_course.ipynb` and the notebooks of the exercises and assignments;
- `data/`: the ship (`vlcc.toml`), the balls (`balls.toml`) and sample trial records (`trials/`);
- `docs/model.md`: the model reference the notebooks cite as `docs/model.md §N`.
"""

GUARD_IMPORT = ("from maneuverlib.teach import selfcheck\n"
                "selfcheck.install_cell_guard()  # a cell that needs an unwritten or failed exercise names it")


class EditionError(InputError):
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
                raise EditionError("nested '### BEGIN SOLUTION'")
            inside, hints, indent = True, [], line[: len(line) - len(line.lstrip())]
            continue
        if stripped == END:
            if not inside:
                raise EditionError("'### END SOLUTION' without a BEGIN")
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
        raise EditionError("'### BEGIN SOLUTION' without an END")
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


def student_notebook(nb, name=None):
    """Return (a copy of notebook nb for students, number of solution regions replaced).

    The copy opens with the edition's note, how to install the library, and what the notebook name
    asks of a student in the hand-out (:data:`HANDOUT_NOTES`); a notebook with exercises that does
    not import the self-checks gets that import (second cell), so that cells depending on an
    unwritten exercise name it.
    """
    nb = nbformat.from_dict(nb)
    nb.cells = [c for c in nb.cells if not is_answer_cell(c)]
    total = 0
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.source, count = strip_solutions(cell.source)
            total += count
            cell.outputs, cell.execution_count = [], None
    note = "\n\n".join(n for n in (EDITION_NOTE, INSTALL_NOTE, HANDOUT_NOTES.get(name)) if n)
    head = [nbformat.v4.new_markdown_cell(note)]
    head[0].id = _new_id(nb)
    if total:   # the course map has no exercise to guard
        guard = nbformat.v4.new_code_cell(GUARD_IMPORT)
        guard.id = _new_id(nb)
        head.append(guard)
    nb.cells[:0] = head
    return nb, total


def _protected_folders(sources_dir):
    """Return {folder: why} of the folders no edition may be written into (nor into a folder inside them)."""
    root = repository_root().resolve()
    folders = {Path(sources_dir).resolve(): "the course's notebooks folder (the solution key)",
               data_dir().resolve(): "the course's data folder (packaged with the library)",
               Path(__file__).resolve().parents[1]: "the library's package folder"}
    if (root / "pyproject.toml").is_file():
        folders[root / "notebooks"] = "the course's notebooks folder (the solution key)"
        for name in ("data", "docs", "tests", ".git", "binder", "hub", "scripts", "benchmarks", "demo"):
            folders.setdefault(root / name, f"the checkout's {name}/ folder")
    return root, folders


def _is_nbgrader_source(folder):
    """Return whether folder is an nbgrader source folder (its marker, its metadata, or course/source/NAME)."""
    marker = folder / MARKER_FILE
    if marker.is_file() and marker.read_text(encoding="utf-8").startswith(NBGRADER_MARKER):
        return True
    if folder.parent.name == "source" and (folder.parent.parent / "nbgrader_config.py").is_file():
        return True
    for path in folder.glob("*.ipynb"):
        try:
            cells = nbformat.read(path, as_version=4).cells
        except Exception:  # noqa: BLE001 - an unreadable notebook is judged by the other rules
            continue
        if any("nbgrader" in c.metadata for c in cells):
            return True
    return False


def _check_target(out_dir, sources_dir, names, force, kind="edition"):
    """Raise EditionError unless writing names (an edition, or kind="nbgrader") into out_dir is safe."""
    out = Path(out_dir).resolve()
    root, protected = _protected_folders(sources_dir)
    if out == root or (root / "pyproject.toml").is_file() and root.is_relative_to(out):
        raise EditionError(f"refusing to write into {out}: that is the course's checkout (or holds it); choose a "
                           f"new folder, e.g. --out build/student")
    for folder, why in protected.items():
        if out == folder or out.is_relative_to(folder):
            raise EditionError(f"refusing to write into {out}: that is {why}; choose another folder, e.g. "
                               f"--out build/student")
    if out.exists() and not out.is_dir():
        raise EditionError(f"refusing to write into {out}: it is a file, not a folder")
    if kind == "edition" and out.is_dir() and _is_nbgrader_source(out):
        raise EditionError(f"refusing to write into {out}: it is an nbgrader source folder (the solutions), never "
                           f"replaced by a student edition, not even with --force; choose another folder")
    marker = out / MARKER_FILE
    ours = marker.is_file() and marker.read_text(encoding="utf-8").startswith(NBGRADER_MARKER) == (kind == "nbgrader")
    if out.is_dir() and not ours:
        foreign = sorted(p.name for p in out.iterdir())
        if foreign:
            raise EditionError(f"refusing to write into {out}: it holds files this command did not write "
                               f"({', '.join(foreign[:3])}{', ...' if len(foreign) > 3 else ''}; no {MARKER_FILE} "
                               f"marker of its own); choose a new or empty folder")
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


def _handout_files(folder):
    """Return {relative path: source file} of what the hand-out carries beside its notebooks."""
    root = repository_root()
    files = {Path("data") / p.relative_to(data_dir()): p for p in sorted(data_dir().rglob("*"))
             if p.suffix in (".toml", ".csv")}
    for rel, src in ((Path("docs") / "model.md", root / "docs" / "model.md"),
                     (Path("requirements.txt"), root / "binder" / "requirements.txt")):
        if not src.is_file():
            raise FileNotFoundError(f"the hand-out needs {src} (a source checkout of the course)")
        files[rel] = src
    return files


def build_wheel(out_dir):
    """Build the library's wheel into out_dir (no dependencies, no download); return its path."""
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--quiet",
                           "--wheel-dir", str(out_dir), str(repository_root())], capture_output=True, text=True,
                          timeout=600, env=None)
    wheel = Path(out_dir) / WHEEL
    if done.returncode != 0 or not wheel.is_file():
        raise EditionError(f"could not build the library's wheel ({WHEEL}): {done.stderr.strip()[-400:]}")
    return wheel


def build_student_edition(out_dir, notebooks_dir=None, force=False, wheel=True):
    """Write the stand-alone student hand-out to out_dir; return the paths of its notebooks.

    The hand-out holds the course map and the student edition of every notebook with a solution
    region, the data files, docs/model.md, requirements.txt (the run-time pins), a README and, with
    ``wheel``, the library's wheel: a student needs nothing else (INSTALL_NOTE says how to start).
    """
    folder, sources = _sources(notebooks_dir)
    if (folder / COURSE_MAP).is_file():
        sources = {COURSE_MAP: nbformat.read(folder / COURSE_MAP, as_version=4), **sources}
    extras = _handout_files(folder)
    names = [*sources, *(str(p) for p in extras), "README.md", *([WHEEL] if wheel else [])]
    _check_target(out_dir, folder, names, force)
    editions = {name: student_notebook(nb, name)[0] for name, nb in sources.items()}
    written = _write_all(out_dir, editions, "The student edition, written by `python -m maneuverlib student`.\n")
    out = Path(out_dir)
    for rel, src in extras.items():
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, out / rel)
    (out / "README.md").write_text(HANDOUT_README, encoding="utf-8")
    if wheel:
        build_wheel(out)
    return written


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
    _check_target(out_dir, folder, list(sources), force, kind="nbgrader")
    graded = {name: nbgrader_notebook(nb, Path(name).stem)[0] for name, nb in sources.items()}
    return _write_all(out_dir, graded, f"{NBGRADER_MARKER}, written by `python -m maneuverlib student --nbgrader`.\n")
