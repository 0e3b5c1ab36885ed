"""Notebooks are committed without outputs, and the warning guard of conftest really fails a cell."""
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
EXPECTED = ["00_course", "01_free_fall", "02_ball_path", "03_linear_model", "04_nonlinear_abs_model",
            "05_sideslip_penalty", "06_circle_test", "07_zigzag_test", "08_course_stability", "m1_full_scale_trial",
            "m2_own_problem", "m3_report"]


def test_the_course_is_exactly_its_notebooks_in_order():
    assert [p.stem for p in NOTEBOOKS] == EXPECTED


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_has_no_outputs_or_execution_counts(path):
    nb = nbformat.read(path, as_version=4)
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name} cell {index} holds outputs"
            assert cell.execution_count is None, f"{path.name} cell {index} holds an execution count"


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
    client = NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    with pytest.raises(CellExecutionError) as failure:
        client.execute()
    assert failure.value.ename == "AssertionError"


def test_warning_in_a_notebook_output_fails_the_run(tmp_path):
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("import warnings\nwarnings.warn('deprecated thing', UserWarning)")])
    (tmp_path / "warns.ipynb").write_text(nbformat.writes(nb))
    (tmp_path / "conftest.py").write_text((ROOT / "tests" / "conftest.py").read_text())
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--nbval-lax",
         "--nbval-current-env", "-c", "/dev/null", "--rootdir", str(tmp_path), str(tmp_path / "warns.ipynb")],
        capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "printed a warning" in run.stdout
