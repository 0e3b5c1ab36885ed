"""pytest for the whole checkout: the course notebooks are tests too (tests/notebooks_plugin.py)."""
pytest_plugins = ["notebooks_plugin"]  # tests/ is on pytest's pythonpath (pyproject.toml)
