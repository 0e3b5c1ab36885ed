"""The cell guard, in an in-process IPython shell: after a wrong or blank answer, later cells end with one
line naming the exercise to fix (the failed-check and blank paths also run in kernels: test_student.py)."""
import re

import pytest
from IPython.core.interactiveshell import InteractiveShell

from maneuverlib.teach import compare, guard


@pytest.fixture
def shell():
    for registry in (guard._PENDING, guard._BROKEN, guard.EXERCISES, guard.BLAME, guard._SHOWN, compare.FAILED,
                     compare.PASSED):
        registry.clear()
    sh = InteractiveShell.instance()
    guard.install_cell_guard(sh)
    yield sh
    sh.set_custom_exc((), None)
    sh.events.unregister("post_run_cell", guard._record_placeholder)
    InteractiveShell.clear_instance()


def last_line(shell, source, capsys):
    """Run source as a cell; return the last line the guard showed (the cell must fail)."""
    capsys.readouterr()
    result = shell.run_cell(source, store_history=True)
    assert result.error_in_exec is not None, source
    text = re.sub(r"\x1b\[[0-9;]*m", "", capsys.readouterr().out)   # the traceback's colours
    shown = [line for line in text.splitlines() if line.strip()]
    return shown[-1]


METRICS = '''def my_metrics(marks):
    """Return {advance_m, transfer_m} from marks."""
    # HINT: Read both from the marks.
    return marks["advance"]
'''


def test_a_type_error_inside_an_unchecked_exercise_names_it_in_the_last_line(shell, capsys):
    shell.run_cell(METRICS, store_history=True)
    line = last_line(shell, 'table = my_metrics(3.0)', capsys)
    assert "raised inside your my_metrics" in line and "fix my_metrics" in line and "TypeError" in line


def test_an_empty_assertion_after_an_unchecked_exercise_names_the_exercise_it_uses(shell, capsys):
    shell.run_cell(METRICS, store_history=True)
    line = last_line(shell, 'x = my_metrics({"advance": 3.0})\nassert x == 4.0', capsys)
    assert line.startswith("AssertionError - this cell uses your my_metrics") and "fix my_metrics" in line


def test_an_exercise_cell_that_raised_is_named_by_the_cells_that_need_its_names(shell, capsys):
    shell.run_cell('# HINT: Put the final yaw rate into r_end.\nr_end = float("x")', store_history=True)
    line = last_line(shell, "print(r_end * 2)", capsys)
    assert "NameError" in line and "defines r_end stopped with ValueError" in line
    shell.run_cell('# HINT: Put the final yaw rate into r_end.\nr_end = 2.0', store_history=True)
    line = last_line(shell, "print(r_end + 'a')", capsys)          # fixed: its old error is forgotten
    assert "stopped with" not in line and line.startswith("TypeError")


def test_a_blank_exercise_still_stops_later_cells_with_its_hint(shell, capsys):
    shell.run_cell('def f(x):\n    # YOUR CODE HERE\n    raise NotImplementedError("return twice x")\n\nf(1)',
                   store_history=True)
    assert last_line(shell, "y = f(2) + 1", capsys) == "NotImplementedError: return twice x"
    line = last_line(shell, "print(y)", capsys)
    assert line.startswith("NotImplementedError: NameError: name 'y' is not defined - this cell needs an exercise")
    assert "return twice x" in line


def test_an_error_of_the_cells_own_code_is_not_blamed_on_an_exercise(shell, capsys):
    shell.run_cell(METRICS, store_history=True)
    compare.PASSED["my_metrics"] = object()                          # as if its check had passed
    line = last_line(shell, "def g():\n    return [][1]\ng()", capsys)
    assert line.startswith("IndexError") and "exercise" not in line


def test_a_value_read_from_an_unchecked_exercise_in_the_cell_itself_names_it(shell, capsys):
    shell.run_cell(METRICS, store_history=True)
    line = last_line(shell, 'table = my_metrics({"advance": 3.0})["advance_m"]', capsys)
    assert line.startswith("TypeError: 'float' object is not subscriptable - this cell uses your my_metrics")


def test_a_checks_verdict_is_shown_alone_even_in_a_cell_using_an_unchecked_exercise(shell, capsys):
    shell.run_cell(METRICS, store_history=True)
    line = last_line(shell, 'assert my_metrics({"advance": 3.0}) == 4.0, "my_metrics: looks like a mistake."',
                     capsys)
    assert line == "AssertionError: my_metrics: looks like a mistake."


def test_a_name_a_failed_cell_could_not_make_is_put_down_to_the_exercise_behind_it(shell, capsys):
    shell.run_cell(METRICS, store_history=True)
    last_line(shell, 'table = my_metrics({"advance": 3.0})["advance_m"]', capsys)
    line = last_line(shell, "print(table)", capsys)
    assert line.startswith("NameError: name 'table' is not defined - this cell needs table")
    assert "because of your my_metrics: fix my_metrics" in line
