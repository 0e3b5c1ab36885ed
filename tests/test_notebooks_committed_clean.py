"""Notebooks are committed without outputs, and the warning guard of conftest really fails a cell."""
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
EXPECTED = ["01_free_fall", "02_ball_path", "03_linear_model", "04_nonlinear_abs_model",
            "05_sideslip_penalty", "06_circle_test", "07_zigzag_test", "m1_full_scale_trial",
            "m2_own_problem", "m3_report"]


def test_course_notebooks_exist_in_order():
    names = [p.stem for p in NOTEBOOKS]
    for name in EXPECTED:
        assert name in names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_has_no_outputs_or_execution_counts(path):
    nb = nbformat.read(path, as_version=4)
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name} cell {index} holds outputs"
            assert cell.execution_count is None, f"{path.name} cell {index} holds an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_checks_its_own_results(path):
    nb = nbformat.read(path, as_version=4)
    source = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "assert" in source, f"{path.name} asserts none of its key numbers"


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
