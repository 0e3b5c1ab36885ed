"""Where the course's own files live in a checkout: the notebooks beside the package."""
from pathlib import Path


def repository_root():
    """Return the folder that holds the package, the notebooks and the data (a source checkout)."""
    return Path(__file__).resolve().parents[2]


def notebooks_dir():
    """Return the course's notebooks folder of the checkout, or raise FileNotFoundError outside one."""
    folder = repository_root() / "notebooks"
    if not (folder.is_dir() and (repository_root() / "pyproject.toml").is_file()):
        # An installed wheel holds the library and its data, not the course: say so in one line.
        raise FileNotFoundError(
            f"the course tooling needs a source checkout of the course (git clone + make lab); "
            f"no notebooks/ folder beside the package at {repository_root()}")
    return folder
