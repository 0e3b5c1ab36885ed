"""The ship: particulars and nondimensional derivatives, loaded from a TOML file in `data/`.

A ship is a frozen dataclass. To try a variant (Exercise 5), derive a new ship with
:func:`modified` - the data file is never edited and nothing is changed in place.
"""
import dataclasses
import functools
import os
from dataclasses import dataclass
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

from . import validate
from .datafiles import check_fields, check_keys, data_path, entry_unit, entry_value, number, read_toml
from .units import KNOT_M_S, MAX_SPEED_KN, MIN_SPEED_KN
from .wind import Windage, read_windage

SURGE_NAMES = ("Xup", "Xvr", "Xvv", "Xdd", "Xrr", "Xvvn", "Xddnn")
SWAY_NAMES = ("Yvp", "Ys", "Yv", "Yvv", "Yr", "Ydr", "Yvr", "Yrp", "Yd", "Ydn", "Yrn", "Yvn",
              "Yvvn", "Ysn")
YAW_NAMES = ("Nrp", "Ns", "Nv", "Nvv", "Nr", "Nrr", "Nrn", "Nvr", "Nvp", "Nd", "Ndn", "Nvn",
             "Nvvn", "Ndr", "Nsn")
DERIVATIVE_NAMES = SURGE_NAMES + SWAY_NAMES + YAW_NAMES
PARTICULAR_NAMES = ("L", "B", "m_prime", "Iz_prime", "xG", "rho", "approach_speed")

# Each particular of the file: (Ship field, unit it is converted to, plausible low, high). The
# ranges keep the ship a ship (no 1e200 m hull) and every product of the model finite.
PARTICULARS = {
    "L": ("L_m", "m", 1.0, 600.0),
    "B": ("B_m", "m", 0.1, 150.0),
    "m_prime": ("m_prime", "1", 1e-4, 0.2),
    "Iz_prime": ("Iz_prime", "1", 1e-6, 0.02),
    "rho": ("rho_kg_m3", "kg/m^3", 900.0, 1100.0),
    "approach_speed": ("approach_speed_kn", "kn", MIN_SPEED_KN, MAX_SPEED_KN),
}
FIELD_RANGES = {field: (low, high, unit) for field, unit, low, high in PARTICULARS.values()}
# Nondimensional derivatives are of order 1e-2 (docs/model.md §7); |value| > 1 is a typing error.
DERIVATIVE_LIMIT = 1.0
SHIP_KEYS = ("name",)
SHIP_OPTIONAL_KEYS = ("note",)

# Named groups of derivatives for "switch some derivatives off" experiments (Exercise 5).
DERIVATIVE_GROUPS = {
    "single_screw": ("Ys", "Ysn", "Ns", "Nsn"),
    "propeller_loading": tuple(n for n in DERIVATIVE_NAMES if n.endswith("n")),
    "rudder": ("Xdd", "Xddnn", "Yd", "Ydn", "Ydr", "Nd", "Ndn", "Ndr"),
    "nonlinear_hull": ("Xvr", "Xvv", "Xrr", "Xvvn", "Yvv", "Yvr", "Yvvn", "Nvv", "Nrr", "Nvr",
                       "Nvvn"),
    "added_mass": ("Xup", "Yvp", "Yrp", "Nvp", "Nrp"),
}


@dataclass(frozen=True)
class Derivatives:
    """The ABS model's nondimensional derivatives; a, b, c are the four thrust-resistance sets."""

    a: tuple
    b: tuple
    c: tuple
    Xup: float
    Xvr: float
    Xvv: float
    Xdd: float
    Xrr: float
    Xvvn: float
    Xddnn: float
    Yvp: float
    Ys: float
    Yv: float
    Yvv: float
    Yr: float
    Ydr: float
    Yvr: float
    Yrp: float
    Yd: float
    Ydn: float
    Yrn: float
    Yvn: float
    Yvvn: float
    Ysn: float
    Nrp: float
    Ns: float
    Nv: float
    Nvv: float
    Nr: float
    Nrr: float
    Nrn: float
    Nvr: float
    Nvp: float
    Nd: float
    Ndn: float
    Nvn: float
    Nvvn: float
    Ndr: float
    Nsn: float


@dataclass(frozen=True)
class Ship:
    """A ship: length L_m, beam B_m, prime mass and inertia, water density, approach speed, derivatives."""

    name: str
    L_m: float
    B_m: float
    m_prime: float
    Iz_prime: float
    rho_kg_m3: float
    approach_speed_kn: float
    derivatives: Derivatives
    windage: Windage | None = None  # the optional [windage] table: above-water areas for wind loads

    @property
    def mass_kg(self) -> float:
        """Displacement mass m = (rho/2) L^3 m' in kg."""
        return 0.5 * self.rho_kg_m3 * self.L_m**3 * self.m_prime

    @property
    def Iz_kg_m2(self) -> float:
        """Yaw moment of inertia I_z = (rho/2) L^5 Iz' in kg m^2."""
        return 0.5 * self.rho_kg_m3 * self.L_m**5 * self.Iz_prime

    @property
    def approach_speed_m_s(self) -> float:
        """Approach speed in m/s."""
        return self.approach_speed_kn * KNOT_M_S


def default_ship_path() -> Traversable:
    """Return the path of the course's default ship file, data/vlcc.toml."""
    return data_path("vlcc.toml")


@functools.cache
def default_ship() -> Ship:
    """Return the course's VLCC, read from data/vlcc.toml once (a Ship is immutable, so one serves all).

    Returns
    -------
    Ship
        The ship of data/vlcc.toml.
    """
    return load_ship()


def ship_or_default(ship: "Ship | None", name: str = "ship") -> "Ship":
    """Return ship, or the course's default VLCC when ship is None; raise InputError for a non-Ship."""
    if ship is None:
        return default_ship()
    if not isinstance(ship, Ship):
        raise validate.InputError(f"{name} must be a Ship (from load_ship or modified) or None, "
                                  f"got {type(ship).__name__} {validate.shown(ship)}")
    return ship


def load_ship(path: str | os.PathLike[str] | None = None) -> Ship:
    """Return the Ship described by a TOML ship file.

    Parameters
    ----------
    path : str, path-like or None, optional
        The ship file (each value with its unit and source, as data/vlcc.toml); None, the default,
        is the course's VLCC.

    Returns
    -------
    Ship
        Particulars (SI) and nondimensional derivatives, checked for plausible ranges and a
        physical mass matrix.

    Raises
    ------
    InputError
        For a missing or malformed file, an unknown key or unit, or an implausible value (the
        message names the file, the key and the value).
    """
    if path is None:
        path = Path(str(default_ship_path()))
    doc = read_toml(path, what="ship file")
    path = Path(path)
    check_keys(doc, ["ship", "sources", "particulars", "derivatives"], path, "top level", optional=("windage",))
    check_keys(doc["ship"], SHIP_KEYS, path, "ship", optional=SHIP_OPTIONAL_KEYS)
    sources = doc["sources"]
    if not isinstance(sources, dict) or not all(isinstance(v, str) for v in sources.values()):
        raise validate.InputError(f"{path}: [sources] must map each source's name to a text")
    check_keys(doc["particulars"], PARTICULAR_NAMES, path, "particulars")
    check_keys(doc["derivatives"], ("a", "b", "c") + DERIVATIVE_NAMES, path, "derivatives")
    for section in ("particulars", "derivatives"):
        for key, entry in doc[section].items():
            if isinstance(entry, dict) and entry.get("source") not in sources:
                raise validate.InputError(f"{path}: '{key}' cites source {entry.get('source')!r}, "
                                          f"which is not listed in [sources]")
    fields = {}
    for key, (field, unit, low, high) in PARTICULARS.items():
        value = entry_value(doc["particulars"], key, path, unit=unit)
        fields[field] = _plausible(f"{path}: '{key}'", value, low, high, unit)
    xG = entry_value(doc["particulars"], "xG", path, unit="m")
    if xG != 0.0:
        raise validate.InputError(f"{path}: 'xG' must be 0: the course's equations put the centre of "
                                  f"gravity at midships (docs/model.md §2), got {xG!r}")
    d: dict[str, Any] = {}
    for key in ("a", "b", "c"):
        entry = doc["derivatives"][key]
        values = entry.get("value") if isinstance(entry, dict) else None
        if not isinstance(values, list) or len(values) != 4:
            raise validate.InputError(f"{path}: '{key}' must hold a list of 4 numbers (sets 1-4)")
        check_fields(entry, key, path)
        _dimensionless(entry, key, path)
        d[key] = tuple(_derivative(f"{path}: '{key}[{i}]'", number(v, f"{key}[{i}]", path))
                       for i, v in enumerate(values))
    for key in DERIVATIVE_NAMES:
        d[key] = _derivative(f"{path}: '{key}'", entry_value(doc["derivatives"], key, path, unit="1"))
    name = doc["ship"].get("name")
    if not isinstance(name, str):
        raise validate.InputError(f"{path}: [ship] needs a 'name' string")
    windage = read_windage(doc["windage"], sources, path) if "windage" in doc else None
    ship = Ship(name=name, derivatives=Derivatives(**d), windage=windage, **fields)
    check_physics(ship, f"{path}: ")
    return ship


def _dimensionless(entry, key, path):
    """Raise InputError unless the entry's unit is the dimensionless '1'."""
    if entry_unit(entry, key, path) != "1":
        raise validate.InputError(f"{path}: '{key}' is a nondimensional derivative: its unit must be "
                                  f"'1', got {entry['unit']!r}")


def _plausible(label, value, low, high, unit, what=""):
    """Return value, or raise InputError naming label unless low <= value <= high."""
    unit = "" if unit == "1" else f" {unit}"
    if not low <= value <= high:
        raise validate.InputError(f"{label} = {value:g}{unit} is outside the plausible range "
                                  f"{low:g} to {high:g}{unit}{what}")
    return value


def _derivative(label, value):
    """Return a nondimensional derivative, or raise InputError if |value| > DERIVATIVE_LIMIT."""
    return _plausible(label, value, -DERIVATIVE_LIMIT, DERIVATIVE_LIMIT, "1",
                      " of a nondimensional derivative (docs/model.md §7)")


def check_physics(ship: "Ship", where: str = "") -> "Ship":
    """Return ship, or raise InputError naming the derivative that makes its mass matrix non-physical.

    The effective masses m' - Xup, m' - Yvp, Iz' - Nrp must be positive and the sway-yaw block
    [[m' - Yvp, -Yrp], [-Nvp, Iz' - Nrp]] must have a positive determinant (docs/model.md §4);
    otherwise an acceleration would point against its force, or the matrix could not be inverted.
    """
    d, m, iz = ship.derivatives, ship.m_prime, ship.Iz_prime
    if not ship.B_m < ship.L_m:
        raise validate.InputError(f"{where}the beam B = {ship.B_m:g} m must be smaller than the "
                                  f"length L = {ship.L_m:g} m")
    for name, inertia, label, symbol in (("Xup", m, "surge mass", "m'"), ("Yvp", m, "sway mass", "m'"),
                                         ("Nrp", iz, "yaw inertia", "Iz'")):
        added = getattr(d, name)
        effective = inertia - added
        if not effective > 1e-9 * inertia:
            raise validate.InputError(
                f"{where}{name} = {added:g} makes the {label} {symbol} - {name} = {effective:.4g} "
                f"({symbol} = {inertia:g}); it must be > 0, i.e. {name} < {inertia:g} "
                f"(docs/model.md §4)")
    sway, yaw = m - d.Yvp, iz - d.Nrp
    det = sway * yaw - d.Yrp * d.Nvp
    if not det > 1e-9 * sway * yaw:
        raise validate.InputError(
            f"{where}Yrp = {d.Yrp:g} and Nvp = {d.Nvp:g} make the sway-yaw mass matrix singular or "
            f"not positive definite: (m' - Yvp)(Iz' - Nrp) - Yrp Nvp = {det:.4g}; it must be > 0, "
            f"i.e. Yrp Nvp < {sway * yaw:.4g} (docs/model.md §4)")
    return ship


def modified(ship: Ship | None, scale: dict[str, float] | None = None, values: dict[str, float] | None = None,
             name: str | None = None) -> Ship:
    """Return a copy of ship with derivatives or particulars scaled by factors and/or set to values.

    A name is a derivative (``"Yv"``, ``"a"``), a group of :data:`DERIVATIVE_GROUPS`
    (``"single_screw"``), or a particular field of Ship (``"m_prime"``, ``"Iz_prime"``).
    ``scale={"nonlinear_hull": 0}`` switches a group off.

    Parameters
    ----------
    ship : Ship or None
        The ship to start from; None is the course's VLCC.
    scale : dict of str to float, optional
        Factors by name.
    values : dict of str to float, optional
        New values by name (nondimensional derivatives; particulars in their field's unit).
    name : str or None, optional
        Name of the variant; None keeps the ship's name.

    Returns
    -------
    Ship
        The variant, checked as a loaded file is: plausible ranges and a physical mass matrix.

    Raises
    ------
    InputError
        For an unknown name, a value that is not a number, or a non-physical result.
    """
    ship = ship_or_default(ship)
    if name is not None:
        name = validate.text("name", name)
    derivative_changes: dict[str, Any] = {}  # a float, or a tuple for a, b, c
    ship_changes: dict[str, Any] = {}

    def expand(key):
        if key in DERIVATIVE_GROUPS:
            return DERIVATIVE_GROUPS[key]
        return (key,)

    allowed_ship = tuple(FIELD_RANGES)
    known = ", ".join(DERIVATIVE_NAMES + ("a", "b", "c") + tuple(DERIVATIVE_GROUPS) + allowed_ship)
    for label, mapping, is_scale in (("scale", scale, True), ("values", values, False)):
        if mapping is None:
            continue
        if not isinstance(mapping, dict):
            raise validate.InputError(f"{label} must be a dict of name -> number, got {validate.shown(mapping)}")
        for key, amount in mapping.items():
            if not isinstance(key, str) or (key not in DERIVATIVE_GROUPS and key not in DERIVATIVE_NAMES
                                            and key not in ("a", "b", "c") and key not in allowed_ship):
                raise validate.InputError(f"{label}: unknown derivative, group or particular "
                                          f"{validate.shown(key)}; known: {known}")
            amount = validate.finite(f"{label}['{key}']", amount)
            for field in expand(key):
                if field in ("a", "b", "c"):
                    old = derivative_changes.get(field, getattr(ship.derivatives, field))
                    new = tuple(x * amount for x in old) if is_scale else (amount,) * 4
                    derivative_changes[field] = new
                elif field in DERIVATIVE_NAMES:
                    old = derivative_changes.get(field, getattr(ship.derivatives, field))
                    derivative_changes[field] = old * amount if is_scale else amount
                else:
                    old = ship_changes.get(field, getattr(ship, field))
                    ship_changes[field] = old * amount if is_scale else amount
    for field, value in ship_changes.items():
        low, high, unit = FIELD_RANGES[field]
        _plausible(f"{field}", value, low, high, unit)
    for field, value in derivative_changes.items():
        for i, x in enumerate(value if isinstance(value, tuple) else (value,)):
            _derivative(f"{field}[{i}]" if isinstance(value, tuple) else field, x)
    derivatives = dataclasses.replace(ship.derivatives, **derivative_changes)
    label = name or (ship.name if not (derivative_changes or ship_changes) else f"{ship.name} (modified)")
    return check_physics(dataclasses.replace(ship, derivatives=derivatives, name=label, **ship_changes))
