"""An nbgrader course in one command: the configuration, an assignment's source and the students.

``python -m maneuverlib course --out course --assignment m1 --students class.csv 01_free_fall 06 ...``
writes

- ``course/nbgrader_config.py``: the course id, the gradebook, the exchange, and the settings that keep
  autograding quiet (kernels with CurveZMQ keys: no "TCP without encryption" warning per notebook; a
  cell timeout; the gradebook's SAWarning and nbconvert's "Alternative text is missing" silenced);
- ``course/source/<assignment>/``: the nbgrader source of the chosen notebooks (given as names,
  stems, numbers or paths), derived from the solution markers (:func:`student.build_nbgrader_source`);
- the students of a CSV in the gradebook (columns ``id`` and, optionally, ``first_name``, ``last_name``,
  ``email``: the format of ``nbgrader db student import``), so exports carry names.

The folder is git-ignored in the course's repository (it holds the solutions and the grades).
"""
import csv
import os
import sys
from contextlib import contextmanager
from pathlib import Path

from .paths import notebooks_dir
from .student import build_nbgrader_source

COURSE_ID = "maneuverability"
STUDENT_FIELDS = ("first_name", "last_name", "email", "lms_user_id")
CELL_TIMEOUT_S = 120

CONFIG = '''\
"""nbgrader's configuration of this course (written by `python -m maneuverlib course`)."""
import warnings
import logging

c = get_config()  # noqa: F821 - nbgrader provides it
c.CourseDirectory.root = {root!r}
c.CourseDirectory.course_id = {course_id!r}
c.CourseDirectory.db_url = {db_url!r}
c.Exchange.root = {exchange!r}
# Kernels get CurveZMQ keys from the manager: no "Kernel is running over TCP without encryption"
# warning per executed notebook. (IPC sockets would too, but their relative paths break autograde.)
c.KernelManager.transport_encryption = "auto"
# The folder's marker file is no part of a release.
c.CourseDirectory.ignore = [".ipynb_checkpoints", "*.pyc", "__pycache__", "feedback", ".student-edition"]
c.ExecutePreprocessor.kernel_name = "python3"
c.ExecutePreprocessor.timeout = {timeout}
# A graded notebook's kernel is stopped at once when its run is over: a graceful shutdown waits about
# 0.5 s per notebook, a fifth of a short notebook's autograde.
c.ExecutePreprocessor.shutdown_kernel = "immediate"
# Noise an instructor cannot act on: the gradebook's SQLAlchemy warning, and nbconvert's alt-text
# warning for every figure of the feedback pages.
warnings.filterwarnings("ignore", message=".*not in session.*")


class _NoAltTextWarning(logging.Filter):
    def filter(self, record):
        return "Alternative text is missing" not in record.getMessage()


for _name in ("", "NbGrader", "GenerateFeedbackApp", "traitlets"):
    logging.getLogger(_name).addFilter(_NoAltTextWarning())
'''


class CourseError(ValueError):
    """Raised when a course cannot be set up as asked (the message says why and what to do)."""


def resolve_notebooks(specs, folder=None):
    """Return the file names in the course's notebooks folder that specs name (names, stems, numbers or paths)."""
    folder = Path(folder) if folder else notebooks_dir()
    known = sorted(p.name for p in folder.glob("*.ipynb"))
    names = []
    for spec in specs:
        name = Path(spec).name
        stem = name.removesuffix(".ipynb")
        found = [n for n in known if n == name or n.removesuffix(".ipynb") == stem or n.split("_")[0] == stem]
        if len(found) != 1:
            raise CourseError(f"notebook {spec!r}: {'no' if not found else 'more than one'} notebook of the course "
                              f"matches; choose from {', '.join(n.removesuffix('.ipynb') for n in known)}")
        if found[0] not in names:
            names.append(found[0])
    return names


def read_students(path):
    """Return the students of a CSV as [{'id': ..., 'first_name': ..., ...}] (raises CourseError on a bad file)."""
    path = Path(path)
    if not path.is_file():
        raise CourseError(f"students file {path} does not exist (a CSV with a header line: id,first_name,last_name,"
                          f"email)")
    with path.open(newline="", encoding="utf-8-sig") as handle:
        reader = csv.DictReader(handle)
        fields = [f.strip() for f in reader.fieldnames or []]
        if "id" not in fields:
            raise CourseError(f"students file {path}: no 'id' column in its header {fields} (expected id,first_name,"
                              f"last_name,email)")
        students, seen = [], set()
        for line, row in enumerate(reader, start=2):
            row = {k.strip(): (v or "").strip() for k, v in row.items() if k}
            sid = row["id"]
            if not sid or any(ch in sid for ch in "*+/ "):
                raise CourseError(f"students file {path}, line {line}: id {sid!r} must be a user name without "
                                  f"spaces, '*', '+' or '/'")
            if sid in seen:
                raise CourseError(f"students file {path}, line {line}: id {sid!r} appears twice")
            seen.add(sid)
            students.append({"id": sid, **{k: row[k] for k in STUDENT_FIELDS if row.get(k)}})
    return students


@contextmanager
def _venv_on_path():
    """Put this Python's bin folder first on PATH (nbgrader's gradebook runs `alembic` as a subprocess)."""
    old = os.environ.get("PATH", "")
    os.environ["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{old}"
    try:
        yield
    finally:
        os.environ["PATH"] = old


def import_students(course_dir, students):
    """Add or update the students in the course's gradebook; return their ids."""
    from nbgrader.api import Gradebook

    db_url = f"sqlite:///{Path(course_dir).resolve() / 'gradebook.db'}"
    with _venv_on_path(), Gradebook(db_url, COURSE_ID) as gradebook:
        for student in students:
            gradebook.update_or_create_student(student["id"], **{k: v for k, v in student.items() if k != "id"})
    return [s["id"] for s in students]


def write_config(course_dir, exchange_dir, course_id=COURSE_ID):
    """Write course_dir/nbgrader_config.py (absolute paths, so any working folder finds the course)."""
    root = Path(course_dir).resolve()
    path = root / "nbgrader_config.py"
    path.write_text(CONFIG.format(root=str(root), course_id=course_id, db_url=f"sqlite:///{root / 'gradebook.db'}",
                                  exchange=str(Path(exchange_dir).resolve()), timeout=CELL_TIMEOUT_S), encoding="utf-8")
    return path


def setup_course(course_dir, assignment, notebooks, students_csv=None, exchange_dir=None, force=False):
    """Create an nbgrader course: config, source/<assignment> of the notebooks, students; return the config path."""
    if not assignment or any(ch in assignment for ch in "*+/ ") or assignment.startswith("."):
        raise CourseError(f"assignment name {assignment!r}: use letters, digits, '-' or '_' (e.g. m1 or week1)")
    if not notebooks:
        raise CourseError("name the assignment's notebooks, e.g. 01_free_fall 06_circle_test 07")
    students = read_students(students_csv) if students_csv else []
    root = Path(course_dir)
    names = resolve_notebooks(notebooks)
    build_nbgrader_source(root / "source" / assignment, names=names, force=force)
    exchange = Path(exchange_dir) if exchange_dir else root / "exchange"
    (exchange / COURSE_ID).mkdir(parents=True, exist_ok=True)
    config = write_config(root, exchange)
    if students:
        import_students(root, students)
    return config
