"""Reading the course's TOML data files, where every number carries a unit and a source."""
import math
import tomllib
from importlib import resources
from pathlib import Path

from . import validate
from .units import KNOT_M_S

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


def data_dir():
    """Return the folder of the course's data files: the checkout's data/ or the installed copy."""
    # pyproject maps the package maneuverlib.data onto the top-level data/: an editable install
    # reads the checkout's files, a wheel its own copy of them.
    return Path(str(resources.files("maneuverlib.data")))


def data_path(*parts):
    """Return the path of a file in the course's data folder, e.g. data_path("trials", "x.csv")."""
    return data_dir().joinpath(*parts)


def read_toml(path, what="data file"):
    """Return the parsed TOML file at path, or raise InputError in one line naming the file."""
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise validate.InputError(f"{what} must be the path of a TOML file, got {path!r}")
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
        return tomllib.loads(text)
    except FileNotFoundError:
        problem = "not found"
    except IsADirectoryError:
        problem = "is a folder, not a file"
    except PermissionError:
        problem = "cannot be read (permission denied)"
    except UnicodeDecodeError as error:
        problem = f"is not UTF-8 text (byte {error.start} is 0x{error.object[error.start]:02x}); is it a TOML file?"
    except tomllib.TOMLDecodeError as error:
        problem = f"is not valid TOML ({str(error).splitlines()[0]})"
    except OSError as error:
        problem = f"cannot be read ({error.strerror or error})"
    except ValueError as error:  # e.g. a path with a NUL character
        problem = f"is not a usable path ({error})"
    raise validate.InputError(f"{what} {path}: {problem}")


def entry_value(table, key, path, unit=None):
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


def check_fields(entry, key, path):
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


def entry_unit(entry, key, path):
    """Return the entry's unit string, or raise InputError listing the known units."""
    unit = entry["unit"].strip()
    if unit not in UNITS:
        raise validate.InputError(f"{path}: '{key}' has unit {entry['unit']!r}, which is not one of "
                                  f"{', '.join(repr(u) for u in UNITS)}")
    return unit


def convert(value, from_unit, to_unit, key, path):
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


def number(value, key, path):
    """Return value as a float, or raise InputError naming the key and file if it is not a finite number."""
    return validate.finite(f"{path}: '{key}'", value)


def check_keys(table, expected, path, section, optional=()):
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
