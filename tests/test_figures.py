"""Every figure of every lesson hides no data: legends and labels clear of the data and of each other,
axis limits that hold all of it (the audit and its rules: tests/figure_audit.py)."""
from pathlib import Path

import nbformat
import pytest
from executed import executed_notebook

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_no_figure_hides_data(path):
    findings = executed_notebook(path).metadata["figure_audit"]
    assert findings is not None, "the figure audit did not run"
    report = "\n".join(f"cell {f['cell']} ({f['figure']}): {f['problem']}" for f in findings)
    assert not findings, f"{path.name}:\n{report}"


BROKEN = """\
import matplotlib.pyplot as plt
import numpy as np
x = np.linspace(0, 30, 200)
fig, ax = plt.subplots()
ax.plot(x, np.sin(x / 5) * 5, label="a curve")
ax.plot(29.74, 0, "o", label="landing")
ax.text(15, 0, "a label on the curve")
ax.set(xlim=(0, 29), title="broken on purpose")
ax.legend(loc="center");
"""

CLEAN = """\
import matplotlib.pyplot as plt
import numpy as np
x = np.linspace(0, 30, 200)
fig, ax = plt.subplots()
ax.plot(x, np.sin(x / 5) * 5, label="a curve")
ax.set(ylim=(-6, 12), title="clean")
ax.legend(loc="upper right");
"""


def _audit(tmp_path, name, source):
    """Return the figure audit's findings for a one-cell notebook."""
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(source)]
    path = tmp_path / f"{name}.ipynb"
    nbformat.write(nb, path)
    return executed_notebook(path).metadata["figure_audit"]


def test_the_audit_catches_a_covering_legend_a_label_on_data_and_clipped_limits(tmp_path):
    problems = [f["problem"] for f in _audit(tmp_path, "broken", BROKEN)]
    assert any(p.startswith("legend of 'broken on purpose' covers") for p in problems), problems
    assert any(p.startswith("label 'a label on the curve' covers") for p in problems), problems
    assert any("x data [0, 30] beyond xlim (0, 29)" in p for p in problems), problems


def test_the_audit_passes_a_legend_clear_of_the_data(tmp_path):
    assert _audit(tmp_path, "clean", CLEAN) == []
