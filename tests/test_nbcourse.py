"""An nbgrader course in one command: config, source/<assignment> of the chosen notebooks, the students.

`python -m maneuverlib course` takes notebooks by file name, stem, number or path, reads the students
of a CSV (nbgrader's import format) into the gradebook, and writes a config that keeps autograding
quiet. The course folder is git-ignored. (The full release-to-feedback cycle: tests/test_hub.py.)
"""
import os
import subprocess
from pathlib import Path

import nbformat
import pytest

from maneuverlib.cli import main
from maneuverlib.course.nbcourse import COURSE_ID, CourseError, read_students, resolve_notebooks

ROOT = Path(__file__).resolve().parent.parent
CLASS = "id,first_name,last_name,email\nada,Ada,Lovelace,ada@example.org\nbob,Bob,Builder,\ncyd,Cyd,Charisse,c@x.org\n"


def test_notebooks_are_named_by_file_name_stem_number_or_path():
    assert resolve_notebooks(["01_free_fall.ipynb", "06_circle_test", "07", "notebooks/m1_full_scale_trial.ipynb",
                              str(ROOT / "notebooks" / "02_ball_path.ipynb")]) == [
        "01_free_fall.ipynb", "06_circle_test.ipynb", "07_zigzag_test.ipynb", "m1_full_scale_trial.ipynb",
        "02_ball_path.ipynb"]
    with pytest.raises(CourseError, match="'ps1': no notebook of the course matches; choose from 00_course"):
        resolve_notebooks(["ps1"])


@pytest.mark.parametrize("text, message", [
    ("name,email\nada,a@x.org\n", "no 'id' column"),
    ("id,first_name\nada,Ada\nada,Ada\n", "line 3: id 'ada' appears twice"),
    ("id\nann smith\n", "line 2: id 'ann smith' must be a user name"),
])
def test_a_bad_students_file_is_refused_with_the_line_and_the_reason(tmp_path, text, message, capsys):
    csv = tmp_path / "class.csv"
    csv.write_text(text, encoding="utf-8")
    with pytest.raises(CourseError, match=message):
        read_students(csv)
    assert main(["course", "--out", str(tmp_path / "course"), "--assignment", "m1", "--students", str(csv), "01"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "course").exists()            # nothing half-written


def test_the_course_folder_and_dist_are_ignored_by_git():
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    done = subprocess.run(["git", "check-ignore", "course/gradebook.db", "course/source/m1/" + "01_free_fall.ipynb",
                           "dist/maneuverlib-0.1.0-py3-none-any.whl"], cwd=ROOT, capture_output=True, text=True)
    assert len(done.stdout.split()) == 3, done.stdout + done.stderr


@pytest.mark.slow
def test_one_command_sets_up_config_source_and_students(tmp_path, capsys):
    pytest.importorskip("nbgrader") if not os.environ.get("CI") else None
    from nbgrader.api import Gradebook

    csv = tmp_path / "class.csv"
    csv.write_text(CLASS, encoding="utf-8")
    course = tmp_path / "course"
    args = ["course", "--out", str(course), "--assignment", "m1", "--students", str(csv),
            "01", "06_circle_test", "notebooks/07_zigzag_test.ipynb"]
    assert main(args) == 0
    assert "nbgrader generate_assignment m1" in capsys.readouterr().out
    source = course / "source" / "m1"
    assert sorted(p.name for p in source.glob("*.ipynb")) == ["01_free_fall.ipynb", "06_circle_test.ipynb",
                                                             "07_zigzag_test.ipynb"]
    cells = [c for p in source.glob("*.ipynb") for c in nbformat.read(p, as_version=4).cells]
    assert sum(bool(c.metadata.get("nbgrader", {}).get("grade")) for c in cells) >= 6
    config = (course / "nbgrader_config.py").read_text(encoding="utf-8")
    for setting in (f"c.CourseDirectory.course_id = {COURSE_ID!r}", f"c.CourseDirectory.root = {str(course)!r}",
                    f"c.Exchange.root = {str(course / 'exchange')!r}", 'transport_encryption = "auto"',
                    "not in session", "Alternative text is missing", '".student-edition"',
                    'c.ExecutePreprocessor.shutdown_kernel = "immediate"'):
        assert setting in config, setting
    compile(config, "nbgrader_config.py", "exec")
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        students = {s.id: (s.first_name, s.last_name, s.email) for s in gradebook.students}
    assert students == {"ada": ("Ada", "Lovelace", "ada@example.org"), "bob": ("Bob", "Builder", None),
                        "cyd": ("Cyd", "Charisse", "c@x.org")}
    assert main(args) == 2                                # a second set-up does not overwrite the source
    assert "pass --force" in capsys.readouterr().err
