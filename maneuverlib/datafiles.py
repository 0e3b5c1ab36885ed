"""Reading the course's TOML data files, where every number carries a unit and a source."""
import tomllib
from importlib import resources
from pathlib import Path

from . import validate


def data_dir():
    """Return the folder of the course's data files: the checkout's data/ or the installed copy."""
    # pyproject maps the package maneuverlib.data onto the top-level data/: an editable install
    # reads the checkout's files, a wheel its own copy of them.
    return Path(str(resources.files("maneuverlib.data")))


def data_path(*parts):
    """Return the path of a file in the course's data folder, e.g. data_path("trials", "x.csv")."""
    return data_dir().joinpath(*parts)


def read_toml(path):
    """Return the parsed TOML file at path, with a clear error if it is missing or malformed."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise FileNotFoundError(f"data file not found: {path}") from None
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: not valid TOML ({error})") from None


def entry_value(table, key, path):
    """Return the float `value` of an entry `{value, unit, source}`, or raise naming key and file."""
    if key not in table:
        raise KeyError(f"{path}: missing key '{key}'")
    entry = table[key]
    if not isinstance(entry, dict) or "value" not in entry:
        raise ValueError(f"{path}: '{key}' must be a table {{ value = ..., unit = ..., source = ... }}")
    for field in ("unit", "source"):
        if not isinstance(entry.get(field), str):
            raise ValueError(f"{path}: '{key}' has no '{field}' string")
    return number(entry["value"], key, path)


def number(value, key, path):
    """Return value as a float, or raise ValueError naming the key and file if it is not a finite number."""
    return validate.finite(f"{path}: '{key}'", value)


def check_keys(table, expected, path, section):
    """Raise KeyError naming the file if table lacks an expected key or has an unknown one."""
    missing = sorted(set(expected) - set(table))
    unknown = sorted(set(table) - set(expected))
    if missing:
        raise KeyError(f"{path}: [{section}] is missing key(s) {', '.join(missing)}")
    if unknown:
        raise KeyError(f"{path}: [{section}] has unknown key(s) {', '.join(unknown)}")
