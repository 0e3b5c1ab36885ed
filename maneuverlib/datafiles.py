"""Reading the course's TOML data files, where every number carries a unit and a source."""
import errno
import math
import os
import stat
import tomllib
from collections.abc import Iterable
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

from . import validate
from .units import KNOT_M_S

FilePath = str | os.PathLike[str] | Traversable  # a data file: a path, or a packaged resource

# The units a data file may name: unit -> (quantity, factor to the SI unit of that quantity).
UNITS = {
    "m": ("length", 1.0),
    "ft": ("length", 0.3048),
    "kg": ("mass", 1.0),
    "t": ("mass", 1000.0),
    "kg/m^3": ("density", 1.0),
    "m^2": ("area", 1.0),
    "m/s": ("speed", 1.0),
    "kn": ("speed", KNOT_M_S),
    "km/h": ("speed", 1 / 3.6),
    "m/s^2": ("acceleration", 1.0),
    "m^2/s": ("kinematic viscosity", 1.0),
    "rad": ("angle", 1.0),
    "deg": ("angle", math.pi / 180),
    "rad/s": ("angular rate", 1.0),
    "deg/s": ("angular rate", math.pi / 180),
    "1": ("dimensionless", 1.0),
}
ENTRY_FIELDS = ("value", "unit", "source", "note")


def data_dir() -> Path:
    """Return the folder of the course's data files: the checkout's data/ or the installed copy."""
    # pyproject maps the package maneuverlib.data onto the top-level data/: an editable install
    # reads the checkout's files, a wheel its own copy of them.
    return Path(str(resources.files("maneuverlib.data")))


def data_path(*parts: str) -> Traversable:
    """Return the path of a file in the course's data folder, e.g. data_path("trials", "x.csv").

    Parameters
    ----------
    *parts : str
        Path components below the data folder.

    Returns
    -------
    importlib.resources.abc.Traversable
        The file (a pathlib.Path in a checkout or an installed package).
    """
    return data_dir().joinpath(*parts)


# The largest data file read (bytes): the ship and ball files are a few kB, a trial record at 10 Hz
# for ten hours about 30 MB. Anything larger (e.g. /dev/zero) is refused before it is read.
MAX_TOML_BYTES = 1_000_000
MAX_RECORD_BYTES = 200_000_000


def _kind_of(mode):
    """Return what a file that is not a regular file is, from its stat mode."""
    for test, name in ((stat.S_ISDIR, "is a folder, not a file"),
                       (stat.S_ISFIFO, "is a FIFO (named pipe), not a regular file"),
                       (stat.S_ISCHR, "is a character device, not a regular file"),
                       (stat.S_ISBLK, "is a block device, not a regular file"),
                       (stat.S_ISSOCK, "is a socket, not a regular file")):
        if test(mode):
            return name
    return "is not a regular file"


def read_text(path: FilePath, what: str, expected: str, max_bytes: int) -> str:
    """Return the UTF-8 text of a regular file (a leading BOM dropped), or raise InputError in one
    line naming what and the path: missing, a folder, a FIFO or device (never opened, so never
    waited on), a symlink loop, larger than max_bytes, unreadable, or not UTF-8 (expected says what
    the file should be, e.g. "a TOML file")."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise validate.InputError(f"{what} must be the path of {expected}, got {path!r}")
    path = Path(path)
    try:
        info = os.stat(path)  # follows symlinks; a FIFO is recognised here, before any open() blocks on it
        if not stat.S_ISREG(info.st_mode):
            problem = _kind_of(info.st_mode)
        elif info.st_size > max_bytes:
            problem = f"is {info.st_size:,} bytes, more than the {max_bytes:,} that {expected} may have"
        else:
            with open(path, "rb") as handle:
                data = handle.read(max_bytes + 1)
            if len(data) > max_bytes:
                problem = f"holds more than the {max_bytes:,} bytes that {expected} may have"
            else:
                return data.decode("utf-8-sig")
    except FileNotFoundError:
        problem = "not found"
    except IsADirectoryError:
        problem = "is a folder, not a file"
    except PermissionError:
        problem = "cannot be read (permission denied)"
    except UnicodeDecodeError as error:
        problem = (f"is not UTF-8 text (byte {error.start} is 0x{error.object[error.start]:02x}); "
                   f"expected {expected}")
    except OSError as error:
        if error.errno == errno.ELOOP:
            problem = "is a symlink loop (too many levels of symbolic links)"
        else:
            problem = f"cannot be read ({error.strerror or error})"
    except ValueError as error:  # e.g. a path with a NUL character
        problem = f"is not a usable path ({error})"
    raise validate.InputError(f"{what} {path}: {problem}")


def read_toml(path: FilePath, what: str = "data file") -> dict[str, Any]:
    """Return the parsed TOML file at path, or raise InputError in one line naming the file."""
    text = read_text(path, what, "a TOML file", MAX_TOML_BYTES)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise validate.InputError(f"{what} {path}: is not valid TOML ({str(error).splitlines()[0]})") from None


def entry_value(table: dict[str, Any], key: str, path: FilePath, unit: str | None = None) -> float:
    """Return the float `value` of an entry `{value, unit, source}`, or raise naming key and file.

    With ``unit`` (a key of UNITS) the entry's unit must measure the same quantity and the value is
    converted to ``unit``; every entry's unit must be one of UNITS.
    """
    if key not in table:
        raise validate.InputError(f"{path}: missing key '{key}'")
    entry = table[key]
    if not isinstance(entry, dict) or "value" not in entry:
        raise validate.InputError(f"{path}: '{key}' must be a table {{ value = ..., unit = ..., source = ... }}")
    check_fields(entry, key, path)
    value = number(entry["value"], key, path)
    return convert(value, entry_unit(entry, key, path), unit, key, path)


def check_fields(entry: dict[str, Any], key: str, path: FilePath) -> None:
    """Raise InputError naming the file unless entry has unit and source strings and no unknown field."""
    unknown = sorted(set(entry) - set(ENTRY_FIELDS))
    if unknown:
        raise validate.InputError(f"{path}: '{key}' has unknown field(s) {', '.join(unknown)}; "
                                  f"known: {', '.join(ENTRY_FIELDS)}")
    for field in ("unit", "source"):
        if not isinstance(entry.get(field), str):
            raise validate.InputError(f"{path}: '{key}' has no '{field}' string")
    if "note" in entry and not isinstance(entry["note"], str):
        raise validate.InputError(f"{path}: '{key}' has a 'note' that is not a string")


def entry_unit(entry: dict[str, Any], key: str, path: FilePath) -> str:
    """Return the entry's unit string, or raise InputError listing the known units."""
    unit = entry["unit"].strip()
    if unit not in UNITS:
        raise validate.InputError(f"{path}: '{key}' has unit {entry['unit']!r}, which is not one of "
                                  f"{', '.join(repr(u) for u in UNITS)}")
    return unit


def convert(value: float, from_unit: str, to_unit: str | None, key: str, path: FilePath) -> float:
    """Return value (in from_unit) in to_unit (None: unchanged), or raise if the quantities differ."""
    if to_unit is None:
        return value
    quantity, factor = UNITS[from_unit]
    wanted, to_factor = UNITS[to_unit]
    if quantity != wanted and wanted == "dimensionless":
        raise validate.InputError(f"{path}: '{key}' is dimensionless: its unit must be '1', got {from_unit!r}")
    if quantity != wanted:
        known = ", ".join(repr(u) for u, (q, _) in UNITS.items() if q == wanted)
        raise validate.InputError(f"{path}: '{key}' has unit {from_unit!r} ({quantity}); it needs a "
                                  f"unit of {wanted}: {known}")
    return value * factor / to_factor


def number(value: Any, key: str, path: FilePath) -> float:
    """Return value as a float, or raise InputError naming the key and file if it is not a finite number."""
    return validate.finite(f"{path}: '{key}'", value)


def check_keys(table: Any, expected: Iterable[str], path: FilePath, section: str, optional: Iterable[str] = ()) -> None:
    """Raise InputError naming the file if table lacks an expected key or has an unknown one."""
    if not isinstance(table, dict):
        raise validate.InputError(f"{path}: [{section}] must be a table, got {table!r}")
    missing = sorted(set(expected) - set(table))
    unknown = sorted(set(table) - set(expected) - set(optional))
    if missing:
        raise validate.InputError(f"{path}: [{section}] is missing key(s) {', '.join(missing)}")
    if unknown:
        raise validate.InputError(f"{path}: [{section}] has unknown key(s) {', '.join(unknown)}; "
                                  f"known: {', '.join(list(expected) + list(optional))}")
