"""The student hand-out stands on its own, and the guard keeps it out of every folder it must not touch.

The hand-out (`python -m maneuverlib student`) carries the course map, the data, the model reference, the
run-time pins and the library's wheel; every link in it resolves inside it; its first cells say how to
install the library, and m1 and m3 what to do from inside it. The guard refuses, even with --force, the
checkout's root, data/, the packaged data, a non-empty folder it did not write and an nbgrader source.
"""
import hashlib
import re
import zipfile
from pathlib import Path

import nbformat
import pytest

from maneuverlib import __version__
from maneuverlib.cli import main
from maneuverlib.course.student import (
    EDITION_NOTE,
    HANDOUT_NOTES,
    INSTALL_NOTE,
    MARKER_FILE,
    WHEEL,
    build_nbgrader_source,
    build_student_edition,
)
from maneuverlib.datafiles import data_dir

ROOT = Path(__file__).resolve().parent.parent
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


@pytest.fixture(scope="module")
def handout(tmp_path_factory):
    out = tmp_path_factory.mktemp("handout") / "maneuverability"
    build_student_edition(out, wheel=False)
    return out


def tree(folder):
    """Return {relative path: sha256} of every file below folder."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(Path(folder).rglob("*")) if p.is_file() and ".git" not in p.parts}


def test_the_handout_carries_the_course_map_the_data_and_the_model_reference(handout):
    names = set(tree(handout))
    assert {"00_course.ipynb", "01_free_fall.ipynb", "m1_full_scale_trial.ipynb", "m3_report.ipynb"} <= names
    assert {"data/vlcc.toml", "data/balls.toml", "docs/model.md", "requirements.txt", "README.md", MARKER_FILE} <= names
    shipped = {p.relative_to(data_dir()).as_posix() for p in data_dir().rglob("*.csv")}
    assert shipped and {f"data/{n}" for n in shipped} <= names
    assert (handout / "docs" / "model.md").read_bytes() == (ROOT / "docs" / "model.md").read_bytes()
    assert (handout / "requirements.txt").read_bytes() == (ROOT / "binder" / "requirements.txt").read_bytes()


def test_every_link_in_the_handout_resolves_inside_it(handout):
    links = []
    for path in sorted(handout.rglob("*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.cell_type == "markdown":
                links += [(path, target) for target in LINK.findall(cell.source)]
    for path in [handout / "README.md", handout / "docs" / "model.md"]:
        links += [(path, target) for target in LINK.findall(path.read_text(encoding="utf-8"))]
    local = [(path, target) for path, target in links if not re.match(r"[a-z]+:", target)]
    assert len(local) > 20                                # the course map links every notebook
    for path, target in local:
        target = target.split("#")[0]
        if target:
            assert (path.parent / target).resolve().is_relative_to(handout.resolve()), (path.name, target)
            assert (path.parent / target).exists(), f"{path.name} links to {target}, which the hand-out lacks"


def test_every_notebook_opens_with_how_to_install_the_library(handout):
    assert f"pip install -r requirements.txt {WHEEL}" in INSTALL_NOTE and __version__ in WHEEL
    for path in sorted(handout.glob("*.ipynb")):
        first = nbformat.read(path, as_version=4).cells[0]
        assert first.cell_type == "markdown" and first.source.startswith(EDITION_NOTE), path.name
        assert INSTALL_NOTE in first.source, path.name
    readme = (handout / "README.md").read_text(encoding="utf-8")
    assert f"pip install -r requirements.txt {WHEEL}" in readme and "00_course.ipynb" in readme


def test_m1_and_m3_say_what_to_do_from_inside_the_handout(handout):
    m1 = nbformat.read(handout / "m1_full_scale_trial.ipynb", as_version=4).cells[0].source
    m3 = nbformat.read(handout / "m3_report.ipynb", as_version=4).cells[0].source
    assert HANDOUT_NOTES["m1_full_scale_trial.ipynb"] in m1 and 'my_file = "data/trials/' in m1
    assert (handout / "data" / "trials").is_dir()         # the folder m1 names is there
    assert HANDOUT_NOTES["m3_report.ipynb"] in m3
    assert "jupyter nbconvert --to html --no-input --execute m3_report.ipynb" in m3


@pytest.mark.slow
def test_the_handout_ships_the_librarys_wheel_with_its_data(tmp_path):
    out = tmp_path / "handout"
    assert main(["student", "--out", str(out)]) == 0
    wheel = out / WHEEL
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"maneuverlib/__init__.py", "maneuverlib/data/" + "vlcc.toml", "maneuverlib/_version.py"} <= names
    assert not list(ROOT.glob("maneuverlib-*.whl"))        # nothing left in the checkout's root


# ---------------------------------------------------------------- the guard, even with --force

@pytest.mark.parametrize("target", [ROOT, ROOT / "data", ROOT / "data" / "trials", data_dir(), ROOT / "docs"],
                         ids=["checkout-root", "data", "data-trials", "packaged-data", "docs"])
def test_the_guard_refuses_the_checkout_and_its_data_even_with_force(target, capsys):
    before = tree(target) if target != ROOT else None
    assert main(["student", "--out", str(target), "--force", "--no-wheel"]) == 2
    err = capsys.readouterr().err
    assert "refusing to write into" in err and len(err.strip().splitlines()) == 1
    if before is not None:
        assert tree(target) == before
    assert not (target / MARKER_FILE).exists()
    assert not (ROOT / "01_free_fall.ipynb").exists()


@pytest.mark.parametrize("content", ["notes", "subfolder/", ".hidden"])
def test_the_guard_refuses_a_non_empty_folder_it_did_not_write(tmp_path, content, capsys):
    target = tmp_path / "mine"
    (target / content.rstrip("/")).parent.mkdir(parents=True, exist_ok=True)
    if content.endswith("/"):
        (target / content).mkdir()
    else:
        (target / content).write_text("mine", encoding="utf-8")
    before = tree(target)
    assert main(["student", "--out", str(target), "--force", "--no-wheel"]) == 2
    assert "holds files this command did not write" in capsys.readouterr().err
    assert tree(target) == before and sorted(p.name for p in target.iterdir()) == [content.rstrip("/")]


def test_the_guard_refuses_an_nbgrader_source_folder_even_with_force(tmp_path, capsys):
    source = tmp_path / "course" / "source" / "m1"
    build_nbgrader_source(source, names=["01_free_fall.ipynb"])
    before = tree(source)
    assert main(["student", "--out", str(source), "--force", "--no-wheel"]) == 2
    assert "nbgrader source folder (the solutions)" in capsys.readouterr().err
    assert tree(source) == before
    # also without its marker: the notebooks' nbgrader metadata give it away
    (source / MARKER_FILE).unlink()
    before = tree(source)
    assert main(["student", "--out", str(source), "--force", "--no-wheel"]) == 2
    assert "nbgrader source folder" in capsys.readouterr().err
    assert tree(source) == before


def test_an_earlier_edition_is_replaced_with_force_and_the_students_own_files_stay(tmp_path):
    out = tmp_path / "edition"
    assert main(["student", "--out", str(out), "--no-wheel"]) == 0
    (out / "my_notes.md").write_text("mine", encoding="utf-8")
    assert main(["student", "--out", str(out), "--force", "--no-wheel"]) == 0
    assert (out / "my_notes.md").read_text(encoding="utf-8") == "mine"
