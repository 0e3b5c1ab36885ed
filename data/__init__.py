"""The course's data files, installed as the package ``maneuverlib.data`` (see pyproject.toml)."""
