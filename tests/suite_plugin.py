"""The suite's own plugin: the course notebooks as tests, their executed copies shared by the run,
the warning guard, and the ``slow`` marks that keep ``make check`` quick.

Loaded for every path of the checkout by the root conftest.py (``pytest_plugins``; pyproject puts
tests/ on the path): a conftest in tests/ would not reach notebooks/.

Every notebook is a test item (``pytest notebooks/06_circle_test.ipynb``): it runs top to bottom in
a fresh kernel through tests/executed.py - the same executed copy that the site, report and other
tests read, so a notebook runs once per test run whichever test asks first - and fails on an error
or on any Python warning in a cell's output. nbval is still there for a run cell by cell
(``pytest --nbval-lax --nbval-current-env notebooks/06_circle_test.ipynb``); this file then adds its warning
check. Quick tier: ``make check`` = ``-m "not slow and not browser"``; a notebook is ``slow`` except
the one short lesson in QUICK_NOTEBOOKS. A test is marked slow in its file (``@pytest.mark.slow``) or,
for the files below that other work keeps changing, here in SLOW (measured with --durations).
"""
import os
import re
import shutil
import uuid

import pytest

WARNING_PATTERN = re.compile(r"\b\w*Warning\b")
QUICK_NOTEBOOKS = {"01_free_fall.ipynb"}  # the short lesson of `make check`
# file -> test names (prefixes of the item name) that are slow; an empty tuple: the whole file.
SLOW = {
    "test_fuzz.py": (),                          # hypothesis: hundreds of trials
    "test_claims.py": (),                        # reads every lesson's executed copy (runs each once)
    "test_figures.py": (),                       # the same, and executes its own audit notebooks
    "test_report.py": (),                        # executes m3 and typesets the PDF
    "test_dependencies.py": ("test_the_physics_imports_and_runs_without_jupyter",),  # a fresh interpreter
    "test_explorers.py": (),                     # the explorers: widgets drawn to PNG, every slider value
    "test_course_stability_explorer.py": (),     # the explorer's curve and figure per test
    "test_records_realistic.py": ("test_nomoto_fit_recovers", "test_independent_circle_record",
                                  "test_circle_evaluation_draws"),
    "test_records_cli.py": ("test_evaluate_zigzag_model_record_with_given_angle_and_plot",),
    "test_cli.py": ("test_python_dash_m_maneuverlib_runs_a_subcommand",),  # a fresh interpreter
    # The course tooling's own tests (student edition, hand-out, Binder files, self-checks) sit
    # outside the quick tier, which is the library's (CONTRIBUTING, "Running tests").
    "test_student.py": (),
    "test_handout.py": (),
    "test_binder.py": (),
    "test_selfcheck.py": (),
    "test_autopilot_teach.py": ("test_the_explorer_shows_course_keeping",),
    "test_autopilot.py": ("test_cli_autopilot_json",),
    "test_course_stability.py": ("test_reverse_spiral", "test_a_course_stable_ship_has_no_loop",
                                 "test_direct_spiral_does_not_move_with_tighter_integration",
                                 "test_cli_reverse_spiral", "test_cli_spiral_json"),
}
# The longest test files, longest first (pytest --durations, December 2026): handed out first, the
# longest-processing-time-first rule, so that no long file starts last beside an idle worker.
LONGEST_FIRST = ("test_nbgrader.py", "test_binder.py", "test_browser.py", "test_student.py",
                 "test_hub.py", "test_browser_dashboard.py", "test_explorers.py", "test_claims.py",
                 "test_figures.py", "test_wheel.py", "test_site.py", "test_workspace.py",
                 "test_notebooks_committed_clean.py")
RUN_VARIABLE = "MANEUVERLIB_TEST_RUN"     # the same name as in tests/executed.py (which imports no pytest)


def warnings_in_outputs(outputs):
    """Return the text of every output of a notebook cell that carries a Python warning."""
    found = []
    for output in outputs or []:
        if output.get("output_type") == "stream" and output.get("name") == "stderr":
            text = output.get("text", "")
            if WARNING_PATTERN.search(text):
                found.append(text)
    return found


def _nbval_active(config):
    return bool(getattr(config.option, "nbval", False) or getattr(config.option, "nbval_lax", False))


def pytest_configure(config):
    """In the main process, name this run: the xdist workers inherit the name and share one folder
    of executed notebooks (tests/executed.py)."""
    if not hasattr(config, "workerinput"):
        os.environ[RUN_VARIABLE] = uuid.uuid4().hex[:12]


def pytest_ignore_collect(collection_path, config):
    """When slow tests are deselected (make check), do not even import a file that SLOW marks whole."""
    if SLOW.get(collection_path.name) == () and "not slow" in (config.option.markexpr or ""):
        return True
    return None


def pytest_collection_modifyitems(items):
    """Mark the tests that SLOW lists as slow, and order the run for 2 workers: the notebook runs
    first (each is one long item, a kernel, and its executed copy then serves the tests that read it),
    then the files of LONGEST_FIRST, then the rest as collected - and the files of the shared browser
    after all others, in the same order among themselves. The Makefile passes
    ``--no-loadscope-reorder``: xdist's own order (the files with the most tests first) handed the
    long one-test files out last, and one worker ran them alone while the other waited."""
    for item in items:
        names = SLOW.get(item.path.name)
        if names is not None and (not names or item.name.startswith(names)):
            item.add_marker(pytest.mark.slow)
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    # The files that use the worker's shared browser go last: while that browser lives, Playwright's
    # sync API leaves its event loop set as the running loop of the thread, so a later test of the
    # same worker that calls asyncio.run() (a notebook run) or starts a Playwright of its own fails.
    shared_browser = {item.path for item in items if "browser" in getattr(item, "fixturenames", ())}
    items.sort(key=lambda item: (not isinstance(item, NotebookRun), item.path in shared_browser,
                                 rank.get(item.path.name, len(rank))))


def pytest_sessionfinish(session):
    """In the main process, remove this run's executed notebooks."""
    if not hasattr(session.config, "workerinput") and os.environ.get(RUN_VARIABLE):
        import tempfile
        shutil.rmtree(os.path.join(tempfile.gettempdir(), f"maneuverlib-executed-{os.environ[RUN_VARIABLE]}"),
                      ignore_errors=True)


class NotebookRun(pytest.Item):
    """A course notebook run top to bottom; fails on an error or a warning in any cell's output."""

    def runtest(self):
        from executed import executed_notebook
        from nbclient.exceptions import CellExecutionError
        try:
            nb = executed_notebook(self.path)
        except CellExecutionError as error:
            pytest.fail(f"{self.path.name}: a cell failed\n{error}", pytrace=False)
        for k, cell in enumerate(nb.cells):
            bad = warnings_in_outputs(cell.get("outputs")) if cell.cell_type == "code" else []
            if bad:
                pytest.fail(f"{self.path.name}: cell {k} printed a warning:\n{bad[0][:2000]}", pytrace=False)

    def reportinfo(self):
        return self.path, 0, f"{self.path.name} (run top to bottom)"


class NotebookFile(pytest.File):
    def collect(self):
        item = NotebookRun.from_parent(self, name="run")
        item.add_marker(pytest.mark.notebook)
        if self.path.name not in QUICK_NOTEBOOKS:
            item.add_marker(pytest.mark.slow)
        yield item


def pytest_collect_file(file_path, parent):
    """Collect each notebook as one NotebookRun (unless nbval was asked for: then nbval collects it)."""
    if file_path.suffix != ".ipynb" or ".ipynb_checkpoints" in file_path.parts or _nbval_active(parent.config):
        return None
    return NotebookFile.from_parent(parent, path=file_path)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    """After an nbval cell has run, fail it if its output holds a warning (lax mode ignores them)."""
    result = yield
    outputs = getattr(item, "test_outputs", None)
    if outputs:
        bad = warnings_in_outputs(outputs)
        if bad:
            pytest.fail(f"notebook cell printed a warning:\n{bad[0][:2000]}", pytrace=False)
    return result
