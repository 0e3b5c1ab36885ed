"""What every subcommand shares: a parser whose errors are one line, argument types that check the
library's own ranges, the common options (ship, speed, rudder rate, environment) and the printing."""
import argparse
import json
import math
from collections.abc import Callable
from typing import Any, NoReturn

from . import validate
from .environment import DIRECTION_RANGE_DEG, MAX_CURRENT_KN, MAX_WIND_KN, Environment
from .ship import Ship
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, MAX_SPEED_KN, MIN_SPEED_KN, rudder_range_text


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        """Exit with code 2 and the one-line message."""
        self.exit(2, f"{self.prog}: error: {message}\n")


def finite_float(text: str) -> float:
    """Return text as a finite float for argparse, or raise ArgumentTypeError."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def number(low: float, high: float, unit: str = "") -> Callable[[str], float]:
    """Return an argparse type: text -> float within [low, high] (the library's own range)."""
    def parse(text: str) -> float:
        value = finite_float(text)
        try:
            return validate.in_range("value", value, low, high, unit)
        except validate.InputError as error:
            raise argparse.ArgumentTypeError(str(error).removeprefix("value ")) from None
    parse.__name__ = "number"
    return parse


def size(high: float, unit: str, side_note: str) -> Callable[[str], float]:
    """Return an argparse type: text -> float with 0 < value <= high (a size; the side is another option)."""
    def parse(text: str) -> float:
        value = finite_float(text)
        if not 0 < value <= high:
            raise argparse.ArgumentTypeError(f"must be more than 0 and at most {high:g} {unit} ({side_note}), "
                                             f"got {value!r}")
        return value
    parse.__name__ = "size"
    return parse


def float_list(text: str) -> list[float]:
    """Return a comma-separated list of finite floats for argparse, e.g. "10,5,0,-5,-10"."""
    try:
        values = [finite_float(part) for part in text.split(",") if part.strip()]
    except argparse.ArgumentTypeError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r} ({error})") from None
    if not values:
        raise argparse.ArgumentTypeError(f"an empty list: {text!r}")
    return values


def ship_file(text: str) -> str:
    """Return text as the path of a ship file for argparse, or raise ArgumentTypeError if empty."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must name a ship file (a TOML file like data/vlcc.toml), got {text!r}")
    return text


def print_values(values: dict[str, Any], as_json: bool, title: str) -> None:
    """Print a dict of results as JSON or as an aligned table."""
    if as_json:
        print(json.dumps(values, indent=2))
        return
    print(title)
    for key, value in values.items():
        if isinstance(value, float):
            value = f"{value:.4g}"
        elif isinstance(value, list):
            value = ", ".join(f"{v:.4g}" for v in value)
        print(f"  {key:<28} {value}")


def json_safe(values: dict[str, Any]) -> dict[str, Any]:
    """Return values with NaN (a metric that does not apply, e.g. no loop) replaced by None (null)."""
    def clean(x: Any) -> Any:
        if isinstance(x, float) and math.isnan(x):
            return None
        if isinstance(x, list):
            return [clean(v) for v in x]
        return x
    return {key: clean(value) for key, value in values.items()}


def rate(args: argparse.Namespace) -> float | None:
    """Return the rudder rate in deg/s from --rate-deg-s / --instant (None for instantaneous)."""
    return None if args.instant else args.rate_deg_s


def ship(args: argparse.Namespace) -> Ship | None:
    """Return the ship of --ship FILE, or None (the default)."""
    from .ship import load_ship
    return load_ship(args.ship) if args.ship is not None else None


def environment(args: argparse.Namespace) -> Environment | None:
    """Return the Environment of --current-kn/--current-to-deg/--wind-kn/--wind-from-deg (None if calm)."""
    if args.current_kn == 0 and args.wind_kn == 0:
        return None
    return Environment(current_kn=args.current_kn, current_to_deg=args.current_to_deg, wind_kn=args.wind_kn,
                       wind_from_deg=args.wind_from_deg)


def ship_file_option(p: argparse.ArgumentParser) -> None:
    """Add --ship FILE."""
    p.add_argument("--ship", metavar="FILE", type=ship_file,
                   help="ship data file (default: the course's VLCC, vlcc.toml packaged with the library)")


def speed_option(p: argparse.ArgumentParser) -> None:
    """Add --speed-kn."""
    p.add_argument("--speed-kn", type=number(MIN_SPEED_KN, MAX_SPEED_KN, "kn"), default=15.0,
                   help=f"command speed in knots, {MIN_SPEED_KN:g} to {MAX_SPEED_KN:g}")


def ship_options(p: argparse.ArgumentParser, rudder_default: float) -> None:
    """Add --speed-kn, --rudder-deg (signed) and --ship."""
    speed_option(p)
    p.add_argument("--rudder-deg", type=number(-MAX_RUDDER_DEG, MAX_RUDDER_DEG, "deg"), default=rudder_default,
                   help=f"rudder angle in deg, {rudder_range_text()} (positive to port)")
    ship_file_option(p)


def rate_options(p: argparse.ArgumentParser) -> None:
    """Add --rate-deg-s or --instant."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--rate-deg-s", type=number(*validate.RATE_RANGE_DEG_S, "deg/s"),
                   default=DEFAULT_RUDDER_RATE_DEG_S, help="rudder rate, deg/s")
    g.add_argument("--instant", action="store_true", help="instantaneous rudder")


def environment_options(p: argparse.ArgumentParser) -> None:
    """Add the current's and the wind's options (notebook 09)."""
    p.add_argument("--current-kn", type=number(0.0, MAX_CURRENT_KN, "kn"), default=0.0,
                   help=f"uniform current in kn, 0 to {MAX_CURRENT_KN:g} and below --speed-kn")
    p.add_argument("--current-to-deg", type=number(*DIRECTION_RANGE_DEG, "deg"), default=0.0,
                   help="direction the current sets towards, deg clockwise from north")
    p.add_argument("--wind-kn", type=number(0.0, MAX_WIND_KN, "kn"), default=0.0,
                   help=f"true wind speed in kn, 0 to {MAX_WIND_KN:g}")
    p.add_argument("--wind-from-deg", type=number(*DIRECTION_RANGE_DEG, "deg"), default=0.0,
                   help="direction the wind blows from, deg clockwise from north (90: from the east)")
