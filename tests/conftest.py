"""Shared set-up of the unit tests (the notebooks' is tests/suite_plugin.py, loaded by ../conftest.py)."""
import matplotlib

matplotlib.use("Agg")  # unit tests that plot need no display (the notebooks use the inline backend)
