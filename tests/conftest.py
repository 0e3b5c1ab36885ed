"""Shared test setup: notebooks fail on any Python warning in their outputs."""
import contextlib
import re

import matplotlib
import pytest

# One Lab, one dashboard and one browser per worker, for every browser test (session fixtures); absent
# where this file is copied alone (a test of its warning check).
with contextlib.suppress(ModuleNotFoundError):
    from browser_session import browser, dashboard, lab, scratch  # noqa: F401

matplotlib.use("Agg")  # unit tests that plot need no display (the notebooks use the inline backend)

WARNING_PATTERN = re.compile(r"\b\w*Warning\b")


def warnings_in_outputs(outputs):
    """Return the text of every output of a notebook cell that carries a Python warning."""
    found = []
    for output in outputs or []:
        if output.get("output_type") == "stream" and output.get("name") == "stderr":
            text = output.get("text", "")
            if WARNING_PATTERN.search(text):
                found.append(text)
    return found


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
