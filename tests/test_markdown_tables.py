"""Math inside a markdown table cell must not contain a bare `|`: it would end the cell.

nbconvert (the report, mistune) then drops the whole table to raw text and the site (myst) splits the
cell; the notebooks write an absolute value as \\lvert x \\rvert instead.
"""
import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
MATH = re.compile(r"\$[^$]*\$")


def table_cells_with_pipes(markdown):
    """Return the table rows of markdown whose inline math holds a `|`."""
    return [line for line in markdown.splitlines()
            if line.lstrip().startswith("|") and any("|" in m for m in MATH.findall(line))]


def tables(markdown):
    """Return the markdown tables of a cell, each as its list of lines."""
    found, current = [], []
    for line in markdown.splitlines() + [""]:
        if line.lstrip().startswith("|"):
            current.append(line)
        elif current:
            found.append(current)
            current = []
    return found


def test_the_check_finds_a_pipe_in_table_math():
    assert table_cells_with_pipes("| a | $2U/|r|$ |\n|---|---|") == ["| a | $2U/|r|$ |"]
    assert table_cells_with_pipes("| a | $2U/\\lvert r \\rvert$ |") == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_table_cell_math_holds_a_pipe(path):
    nb = nbformat.read(path, as_version=4)
    rows = [row for cell in nb.cells if cell.cell_type == "markdown" for row in table_cells_with_pipes(cell.source)]
    assert rows == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_markdown_table_renders_as_a_table_in_nbconvert(path):
    from nbconvert.filters.markdown_mistune import markdown2html_mistune
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for table in tables(cell.source):
            html = markdown2html_mistune("\n".join(table))
            assert html.count("<tr") == len(table) - 1, f"{path.name}: {table[0]}"   # header + rows, no raw pipes
