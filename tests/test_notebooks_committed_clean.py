"""Notebooks are committed without outputs, and the warning guard (tests/suite_plugin.py) really fails a cell.

The check reads what git holds (the index: what the next commit will contain), not the working files,
so outputs that a Lab autosaved into a working copy do not count until they are staged.
"""
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent


def committed_notebooks(repo):
    """Return {path relative to repo: notebook as git's index holds it} for notebooks/*.ipynb."""
    if shutil.which("git") is None or not (Path(repo) / ".git").exists():
        # Not a git checkout (e.g. an unpacked archive): the files are what there is.
        return {str(p.relative_to(repo)): nbformat.read(p, as_version=4)
                for p in sorted((Path(repo) / "notebooks").glob("*.ipynb"))}
    names = subprocess.run(["git", "ls-files", "--", "notebooks/*.ipynb"], cwd=repo, check=True,
                           capture_output=True, text=True).stdout.split()
    return {name: nbformat.reads(subprocess.run(["git", "show", f":{name}"], cwd=repo, check=True,
                                                capture_output=True, text=True).stdout, as_version=4)
            for name in sorted(names)}


def output_problems(name, nb):
    """Return one line per code cell of nb that holds outputs or an execution count."""
    problems = []
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            if cell.outputs:
                problems.append(f"{name} cell {index} holds outputs")
            if cell.execution_count is not None:
                problems.append(f"{name} cell {index} holds an execution count")
    return problems


COMMITTED = committed_notebooks(ROOT)
NOTEBOOKS = sorted(COMMITTED)
EXPECTED = ["00_course", "01_free_fall", "02_ball_path", "03_linear_model", "04_nonlinear_abs_model",
            "05_sideslip_penalty", "06_circle_test", "07_zigzag_test", "08_course_stability",
            "09_wind_current_autopilot", "m1_full_scale_trial",
            "m2_own_problem", "m3_report"]


def test_the_course_is_exactly_its_notebooks_in_order():
    assert [Path(name).stem for name in NOTEBOOKS] == EXPECTED


@pytest.mark.parametrize("name", NOTEBOOKS, ids=lambda name: Path(name).name)
def test_notebook_has_no_outputs_or_execution_counts(name):
    assert output_problems(name, COMMITTED[name]) == []


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_the_check_reads_the_index_not_the_working_file(tmp_path):
    def git(*args):
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path, check=True,
                       capture_output=True)
    git("init", "-q")
    (tmp_path / "notebooks").mkdir()
    path = tmp_path / "notebooks" / "x.ipynb"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1")])
    nbformat.write(nb, path)
    git("add", "notebooks/x.ipynb")
    git("commit", "-qm", "clean")
    nb.cells[0].outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "2"}, execution_count=1)]
    nb.cells[0].execution_count = 1
    nbformat.write(nb, path)  # what a Lab's autosave does to a served notebook
    assert output_problems("x", committed_notebooks(tmp_path)["notebooks/x.ipynb"]) == []
    git("add", "notebooks/x.ipynb")  # staged, it would be committed: now the check sees it
    assert len(output_problems("x", committed_notebooks(tmp_path)["notebooks/x.ipynb"])) == 2


# A ship 5 % off in one derivative: a notebook whose asserts pin its numbers must stop.
WRONG_SHIP = """
import maneuverlib, maneuverlib.ship
_right = maneuverlib.ship.load_ship
def _wrong(path=None):
    return maneuverlib.ship.modified(_right(path), scale={"Nv": 1.05})
maneuverlib.ship.load_ship = maneuverlib.load_ship = _wrong
"""


@pytest.mark.slow
@pytest.mark.parametrize("name", ["06_circle_test", "07_zigzag_test"])
def test_notebook_asserts_fail_when_the_physics_is_wrong(name):
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError
    path = ROOT / "notebooks" / f"{name}.ipynb"
    nb = nbformat.read(path, as_version=4)
    nb.cells.insert(0, nbformat.v4.new_code_cell(WRONG_SHIP))
    client = NotebookClient(nb, timeout=120, startup_timeout=180, kernel_name="python3", shutdown_kernel="immediate",
                            resources={"metadata": {"path": str(path.parent)}})
    with pytest.raises(CellExecutionError) as failure:
        client.execute()
    assert failure.value.ename == "AssertionError"


@pytest.mark.slow
@pytest.mark.parametrize("runner", [[], ["--nbval-lax", "--nbval-current-env"]], ids=["notebook item", "nbval"])
def test_warning_in_a_notebook_output_fails_the_run(tmp_path, runner):
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("import warnings\nwarnings.warn('deprecated thing', UserWarning)")])
    (tmp_path / "warns.ipynb").write_text(nbformat.writes(nb))
    # the guard as the suite loads it: tests/suite_plugin.py, for every path
    (tmp_path / "conftest.py").write_text(f"import sys\nsys.path.insert(0, {str(ROOT / 'tests')!r})\n"
                                          "pytest_plugins = ['suite_plugin']\n")
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *runner,
         "-c", "/dev/null", "--rootdir", str(tmp_path), str(tmp_path / "warns.ipynb")],
        capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "printed a warning" in run.stdout
