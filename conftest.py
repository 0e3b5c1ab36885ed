"""pytest for the whole checkout: the course notebooks are tests too (tests/suite_plugin.py)."""
pytest_plugins = ["suite_plugin"]  # tests/ is on pytest's pythonpath (pyproject.toml)
