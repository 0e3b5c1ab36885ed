"""Where the course's own files live in a checkout: the notebooks beside the package."""
from pathlib import Path


def repository_root():
    """Return the folder that holds the package, the notebooks and the data (a source checkout)."""
    return Path(__file__).resolve().parents[2]


def notebooks_dir():
    """Return the course's notebooks folder of the checkout."""
    return repository_root() / "notebooks"
