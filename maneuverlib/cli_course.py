"""The course tooling's subcommands: the student edition (or an nbgrader source), an nbgrader course
set-up and the M3 report. They need the `course` extra and a source checkout, and are imported only
when run."""
import argparse
from typing import Any

from . import validate


def cmd_student(args: argparse.Namespace) -> None:
    """Write the student edition (or, with --nbgrader, an nbgrader source); print the files written."""
    from .course.nbcourse import resolve_notebooks
    from .course.student import build_nbgrader_source, build_student_edition
    if args.nbgrader:
        names = resolve_notebooks(args.notebooks) if args.notebooks else None   # paths, names or numbers
        written = build_nbgrader_source(args.out, names=names, force=args.force)
    elif args.notebooks:
        raise validate.InputError("naming notebooks needs --nbgrader (the student edition holds every notebook "
                                  "with exercises)")
    else:
        written = build_student_edition(args.out, force=args.force, wheel=not args.no_wheel)
    for path in written:
        print(path)


def cmd_course(args: argparse.Namespace) -> None:
    """Set up an nbgrader course; print its configuration file and the next commands."""
    from .course.nbcourse import setup_course
    config = setup_course(args.out, args.assignment, args.notebooks, students_csv=args.students,
                          exchange_dir=args.exchange, force=args.force)
    print(config)
    print(f"next: cd {config.parent} && nbgrader generate_assignment {args.assignment} && "
          f"nbgrader release_assignment {args.assignment}   (docs/instructor.md)")


def cmd_report(args: argparse.Namespace) -> None:
    """Build the M3 report; print the HTML file and the PDF (or why there is none)."""
    from .course.report import build_report
    files = build_report(args.out, force=args.force)
    print(files.html)
    print(files.pdf if files.pdf else "no PDF: no Chromium found (Debian: apt-get install chromium)")


def add_commands(sub: Any) -> None:
    """Add the `student`, `course` and `report` subcommands to the subparsers sub (they take no --json)."""
    p = sub.add_parser("student", help="write the student edition of the notebooks (or an nbgrader source)")
    p.add_argument("--out", default="build/student", help="output folder (default build/student); never "
                   "notebooks/ or a folder of notebooks it did not write")
    p.add_argument("--force", action="store_true", help="replace files of an earlier edition in --out")
    p.add_argument("--no-wheel", action="store_true", help="leave the library's wheel out of the hand-out (for a "
                   "hub or Binder, where the library is installed)")
    p.add_argument("--nbgrader", action="store_true", help="write nbgrader source notebooks (solutions kept, "
                   "cell metadata from the markers) into --out, e.g. course/source/ps1")
    p.add_argument("notebooks", nargs="*", help="with --nbgrader: the notebooks of the assignment (default: all "
                   "with exercises), e.g. 01_free_fall.ipynb 06_circle_test.ipynb")
    p.set_defaults(func=cmd_student)
    p = sub.add_parser("course", help="set up an nbgrader course: nbgrader_config.py, source/ASSIGNMENT from the "
                       "chosen notebooks, the students of a CSV (docs/instructor.md)")
    p.add_argument("notebooks", nargs="+", help="the assignment's notebooks: names, stems, numbers or paths, e.g. "
                   "01_free_fall 06 notebooks/07_zigzag_test.ipynb")
    p.add_argument("--out", default="course", help="the course folder (default course/, ignored by git)")
    p.add_argument("--assignment", required=True, help="the assignment's name, e.g. m1 or week1")
    p.add_argument("--students", metavar="CSV", help="students to import: a CSV with a header id,first_name,"
                   "last_name,email")
    p.add_argument("--exchange", metavar="DIR", help="nbgrader's exchange folder (default OUT/exchange; on a "
                   "hub, one folder every user can reach)")
    p.add_argument("--force", action="store_true", help="replace the source notebooks of an earlier set-up")
    p.set_defaults(func=cmd_course)
    p = sub.add_parser("report", help="run the M3 report notebook and export it to HTML and PDF without code")
    p.add_argument("--out", default="build/report", help="output folder (default build/report)")
    p.add_argument("--force", action="store_true", help="overwrite a report already in the folder")
    p.set_defaults(func=cmd_report)
