"""Shared set-up of the unit tests (the notebooks' is tests/suite_plugin.py, loaded by ../conftest.py).

The browser tests' session fixtures come from browser_session: one Lab, one dashboard and one
browser per pytest worker, shared by every browser test.
"""
import matplotlib
from browser_session import browser, dashboard, lab, scratch  # noqa: F401 - fixtures, used by name

matplotlib.use("Agg")  # unit tests that plot need no display (the notebooks use the inline backend)
