"""Each lesson 01-08 (and the assignment M1) carries at most 1,200 words of prose outside its solution cells.

How the words are counted. The prose is the markdown the student edition keeps: every markdown cell
except those tagged ``solution`` (the key's answers to "why" and "reflect" questions, which the edition
drops). From it are taken out what is not prose: HTML comments, fenced code, display equations
(``$$...$$``), link targets (the ``(url)`` of ``[text](url)``) and the references section (citations).
A word is then a whitespace-separated token holding a letter or a digit; inline math (``$C < 0$``) and
inline code count as words, headings and table cells too.
"""
import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
LESSONS = sorted((ROOT / "notebooks").glob("0[1-8]_*.ipynb")) + sorted((ROOT / "notebooks").glob("m1_*.ipynb"))
LIMIT = 1200
ANSWER_TAG = "solution"  # the tag maneuverlib.course.student drops from the edition
REFERENCES = re.compile(r"^#+\s*(?:\d+\.\s*)?References\b", re.M)


def prose(markdown):
    """Return the prose of a markdown cell: without comments, code, display math, link targets, references."""
    text = REFERENCES.split(markdown)[0]
    for pattern in (r"<!--.*?-->", r"```.*?```", r"\$\$.*?\$\$"):
        text = re.sub(pattern, " ", text, flags=re.S)
    return re.sub(r"\]\([^)]*\)", "]", text)


def word_count(markdown):
    """Return the number of words of prose in a markdown cell."""
    return sum(1 for token in prose(markdown).split() if re.search(r"[A-Za-z0-9]", token))


def lesson_words(nb):
    """Return the words of prose of a notebook outside its solution (answer) cells."""
    return sum(word_count(c.source) for c in nb.cells
               if c.cell_type == "markdown" and ANSWER_TAG not in c.get("metadata", {}).get("tags", []))


@pytest.mark.parametrize("path", LESSONS, ids=[p.stem for p in LESSONS])
def test_the_lesson_has_at_most_1200_words_of_prose_outside_solution_cells(path):
    words = lesson_words(nbformat.read(path, as_version=4))
    assert words <= LIMIT, f"{path.name}: {words} words of prose outside solution cells (limit {LIMIT})"


def test_the_count_leaves_out_equations_code_links_references_and_answers():
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("## A title\nThe ship turns if $C < 0$, see [the map](00_course.ipynb)."
                                      "\n$$\nm \\dot u = X\n$$\n```\ncode here\n```\n<!-- a note -->\n"
                                      "## References\n1. Someone, A book, 2006."),
        nbformat.v4.new_markdown_cell("Because the rudder force is small.", metadata={"tags": [ANSWER_TAG]}),
        nbformat.v4.new_code_cell("x = 1  # not prose"),
    ]
    # '##' and '<' hold no letter or digit; the equation, code, comment, link target and references go
    assert lesson_words(nb) == len(["A", "title", "The", "ship", "turns", "if", "$C", "0$,", "see", "[the", "map]."])


def test_a_lesson_over_the_limit_fails():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("word " * (LIMIT + 1))]
    assert lesson_words(nb) == LIMIT + 1 > LIMIT
