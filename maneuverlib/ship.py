"""The ship: particulars and nondimensional derivatives, loaded from a TOML file in `data/`.

A ship is a frozen dataclass. To try a variant (Exercise 5), derive a new ship with
:func:`modified` - the data file is never edited and nothing is changed in place.
"""
import dataclasses
import functools
from dataclasses import dataclass
from pathlib import Path

from . import validate
from .datafiles import check_keys, data_path, entry_value, number, read_toml
from .units import KNOT_M_S

SURGE_NAMES = ("Xup", "Xvr", "Xvv", "Xdd", "Xrr", "Xvvn", "Xddnn")
SWAY_NAMES = ("Yvp", "Ys", "Yv", "Yvv", "Yr", "Ydr", "Yvr", "Yrp", "Yd", "Ydn", "Yrn", "Yvn",
              "Yvvn", "Ysn")
YAW_NAMES = ("Nrp", "Ns", "Nv", "Nvv", "Nr", "Nrr", "Nrn", "Nvr", "Nvp", "Nd", "Ndn", "Nvn",
             "Nvvn", "Ndr", "Nsn")
DERIVATIVE_NAMES = SURGE_NAMES + SWAY_NAMES + YAW_NAMES
PARTICULAR_NAMES = ("L", "B", "m_prime", "Iz_prime", "xG", "rho", "approach_speed")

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

    @property
    def mass_kg(self):
        """Displacement mass m = (rho/2) L^3 m' in kg."""
        return 0.5 * self.rho_kg_m3 * self.L_m**3 * self.m_prime

    @property
    def Iz_kg_m2(self):
        """Yaw moment of inertia I_z = (rho/2) L^5 Iz' in kg m^2."""
        return 0.5 * self.rho_kg_m3 * self.L_m**5 * self.Iz_prime

    @property
    def approach_speed_m_s(self):
        """Approach speed in m/s."""
        return self.approach_speed_kn * KNOT_M_S


def default_ship_path():
    """Return the path of the course's default ship file, data/vlcc.toml."""
    return data_path("vlcc.toml")


@functools.cache
def default_ship():
    """Return the course's VLCC, read from data/vlcc.toml once (a Ship is immutable, so one serves all)."""
    return load_ship()


def ship_or_default(ship):
    """Return ship, or the course's default VLCC when ship is None."""
    return default_ship() if ship is None else ship


def load_ship(path=None):
    """Return the Ship described by the TOML file at path (default: the course's VLCC)."""
    path = Path(path) if path is not None else default_ship_path()
    doc = read_toml(path)
    check_keys(doc, ["ship", "sources", "particulars", "derivatives"], path, "top level")
    sources = doc["sources"]
    check_keys(doc["particulars"], PARTICULAR_NAMES, path, "particulars")
    check_keys(doc["derivatives"], ("a", "b", "c") + DERIVATIVE_NAMES, path, "derivatives")
    for section in ("particulars", "derivatives"):
        for key, entry in doc[section].items():
            if isinstance(entry, dict) and entry.get("source") not in sources:
                raise ValueError(f"{path}: '{key}' cites source {entry.get('source')!r}, "
                                 f"which is not listed in [sources]")
    p = {key: entry_value(doc["particulars"], key, path) for key in PARTICULAR_NAMES}
    for key in ("L", "B", "m_prime", "Iz_prime", "rho", "approach_speed"):
        if p[key] <= 0:
            raise ValueError(f"{path}: '{key}' must be > 0 (a physical ship), got {p[key]!r}")
    if p["xG"] != 0.0:
        raise ValueError(f"{path}: 'xG' must be 0: the course's equations put the centre of "
                         f"gravity at midships (docs/model.md §2), got {p['xG']!r}")
    d = {}
    for key in ("a", "b", "c"):
        entry = doc["derivatives"][key]
        values = entry.get("value") if isinstance(entry, dict) else None
        if not isinstance(values, list) or len(values) != 4:
            raise ValueError(f"{path}: '{key}' must hold a list of 4 numbers (sets 1-4)")
        d[key] = tuple(number(v, f"{key}[{i}]", path) for i, v in enumerate(values))
    d.update({key: entry_value(doc["derivatives"], key, path) for key in DERIVATIVE_NAMES})
    name = doc["ship"].get("name")
    if not isinstance(name, str):
        raise ValueError(f"{path}: [ship] needs a 'name' string")
    return Ship(name=name, L_m=p["L"], B_m=p["B"], m_prime=p["m_prime"], Iz_prime=p["Iz_prime"],
                rho_kg_m3=p["rho"], approach_speed_kn=p["approach_speed"],
                derivatives=Derivatives(**d))


def modified(ship, scale=None, values=None, name=None):
    """Return a copy of ship with derivatives or particulars scaled by factors and/or set to values.

    ``scale`` and ``values`` map names to numbers. A name is a derivative (``"Yv"``, ``"a"``), a
    group of :data:`DERIVATIVE_GROUPS` (``"single_screw"``), or a particular field of Ship
    (``"m_prime"``, ``"Iz_prime"``). ``scale={"nonlinear_hull": 0}`` switches a group off.
    """
    derivative_changes, ship_changes = {}, {}

    def expand(key):
        if key in DERIVATIVE_GROUPS:
            return DERIVATIVE_GROUPS[key]
        return (key,)

    allowed_ship = ("m_prime", "Iz_prime", "L_m", "B_m", "rho_kg_m3", "approach_speed_kn")
    for mapping, is_scale in ((scale or {}, True), (values or {}, False)):
        for key, amount in mapping.items():
            amount = validate.finite(f"value for '{key}'", amount)
            for field in expand(key):
                if field in ("a", "b", "c"):
                    old = derivative_changes.get(field, getattr(ship.derivatives, field))
                    new = tuple(x * amount for x in old) if is_scale else (amount,) * 4
                    derivative_changes[field] = new
                elif field in DERIVATIVE_NAMES:
                    old = derivative_changes.get(field, getattr(ship.derivatives, field))
                    derivative_changes[field] = old * amount if is_scale else amount
                elif field in allowed_ship:
                    old = ship_changes.get(field, getattr(ship, field))
                    ship_changes[field] = old * amount if is_scale else amount
                else:
                    known = ", ".join(DERIVATIVE_NAMES + tuple(DERIVATIVE_GROUPS) + allowed_ship)
                    raise KeyError(f"unknown derivative, group or particular '{key}'; known: {known}")
    for field in ("m_prime", "Iz_prime", "L_m", "rho_kg_m3", "approach_speed_kn"):
        if field in ship_changes and ship_changes[field] <= 0:
            raise ValueError(f"{field} must be > 0, got {ship_changes[field]!r}")
    derivatives = dataclasses.replace(ship.derivatives, **derivative_changes)
    label = name or (ship.name if not (derivative_changes or ship_changes) else f"{ship.name} (modified)")
    return dataclasses.replace(ship, derivatives=derivatives, name=label, **ship_changes)

