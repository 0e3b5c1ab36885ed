"""The command line: `python -m maneuverlib SUBCOMMAND [options]` (see --help)."""
import argparse
import json
import math
import sys

import pandas as pd

from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, rudder_range_text


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are a single line and exit code 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _finite_float(text):
    """Return text as a finite float for argparse, or raise ArgumentTypeError."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def _print(values, as_json, title):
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


def _rate(args):
    """Return the rudder rate in deg/s from --rate-deg-s / --instant (None for instantaneous)."""
    return None if args.instant else args.rate_deg_s


def _ship(args):
    """Return the ship of --ship FILE, or the default."""
    from .ship import load_ship
    return load_ship(args.ship) if args.ship else None


def cmd_drop(args):
    from .balls import drop
    result = drop()
    _print({"fall_time_s": result.fall_time_s, "terminal_speed_m_s": result.terminal_speed_m_s},
           args.json, "Table-tennis ball dropped from 10 m (Exercise 1)")


def cmd_throw(args):
    from .balls import throw
    result = throw(drag=args.drag)
    _print({"range_m": result.range_m, "flight_time_s": result.flight_time_s, "apex_m": result.apex_m},
           args.json, f"Thrown ball, {'with' if args.drag else 'without'} drag (Exercise 2)")


def cmd_run(args):
    from .maneuvers import straight_run
    result = straight_run(_ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                          duration_s=args.duration_s)
    _print(result.metrics, args.json, f"Final state after {args.duration_s:g} s (Exercise 4)")


def cmd_circle(args):
    from .maneuvers import circle_test
    result = circle_test(_ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                         execute_s=args.execute_s, rate_deg_s=_rate(args), duration_s=args.duration_s)
    _print({**result.metrics, "turn_side": result.turn_side}, args.json, "Turning circle (Exercise 6)")


def cmd_zigzag(args):
    from .maneuvers import zigzag_test
    result = zigzag_test(_ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                         heading_deg=args.heading_deg, rate_deg_s=_rate(args))
    _print(result.metrics, args.json, f"Zig-zag {args.rudder_deg:g}/{args.heading_deg:g} (Exercise 7)")


def cmd_criteria(args):
    from .criteria import imo_criteria
    table = imo_criteria(_ship(args)).table
    if args.json:
        rows = table.reset_index().to_dict(orient="records")
        print(json.dumps(rows, indent=2))
    else:
        with pd.option_context("display.width", 160, "display.max_columns", 10):
            print(table.round(3).to_string())


def cmd_student(args):
    from .course.student import build_student_edition
    written = build_student_edition(args.out)
    for path in written:
        print(path)


def cmd_report(args):
    from .course.report import build_report
    files = build_report(args.out, force=args.force)
    print(files.html)
    print(files.pdf if files.pdf else "no PDF: no Chromium found (Debian: apt-get install chromium)")


def build_parser():
    """Return the argument parser with every subcommand."""
    parser = _Parser(prog="python -m maneuverlib",
                     description="The ship-maneuverability course from the command line. "
                                 "Positive rudder turns the ship to port.")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=_Parser)
    sub.required = True

    def add(name, func, help_text):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(func=func)
        p.add_argument("--json", action="store_true", help="print JSON instead of a table")
        return p

    add("drop", cmd_drop, "Exercise 1: fall time and terminal speed of the table-tennis ball")
    p = add("throw", cmd_throw, "Exercise 2: range, flight time and apex of the thrown ball")
    p.add_argument("--drag", dest="drag", action="store_true", default=True, help="with air drag (default)")
    p.add_argument("--no-drag", dest="drag", action="store_false", help="without air drag")

    def ship_options(p, rudder_default):
        p.add_argument("--speed-kn", type=_finite_float, default=15.0, help="command speed in knots")
        p.add_argument("--rudder-deg", type=_finite_float, default=rudder_default,
                       help=f"rudder angle in deg, {rudder_range_text()} (positive to port)")
        p.add_argument("--ship", metavar="FILE", help="ship data file (default: data/vlcc.toml)")

    def rate_options(p):
        g = p.add_mutually_exclusive_group()
        g.add_argument("--rate-deg-s", type=_finite_float, default=DEFAULT_RUDDER_RATE_DEG_S,
                       help="rudder rate, deg/s")
        g.add_argument("--instant", action="store_true", help="instantaneous rudder")

    p = add("run", cmd_run, "Exercise 4: run the ABS model with a fixed rudder; print the final state")
    ship_options(p, 0.0)
    p.add_argument("--duration-s", type=_finite_float, default=1000.0, help="duration in s")
    p = add("circle", cmd_circle, "Exercise 6: turning circle test")
    ship_options(p, MAX_RUDDER_DEG)
    p.add_argument("--execute-s", type=_finite_float, default=60.0, help="rudder execute time in s")
    rate_options(p)
    p.add_argument("--duration-s", type=_finite_float, default=1200.0, help="duration in s")
    p = add("zigzag", cmd_zigzag, "Exercise 7: zig-zag test")
    ship_options(p, 10.0)
    p.add_argument("--heading-deg", type=_finite_float, default=10.0, help="check heading in deg")
    rate_options(p)
    p = add("criteria", cmd_criteria, "IMO MSC.137(76) criteria for the ship (runs all trials)")
    p.add_argument("--ship", metavar="FILE", help="ship data file (default: data/vlcc.toml)")
    p = sub.add_parser("student", help="write the student edition of the notebooks")
    p.add_argument("--out", default="build/student", help="output folder (default build/student)")
    p.set_defaults(func=cmd_student)
    p = sub.add_parser("report", help="run the M3 report notebook and export it to HTML and PDF without code")
    p.add_argument("--out", default="build/report", help="output folder (default build/report)")
    p.add_argument("--force", action="store_true", help="overwrite a report already in the folder")
    p.set_defaults(func=cmd_report)
    return parser


def main(argv=None):
    """Run the command line; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except (ValueError, KeyError, FileNotFoundError) as error:  # ModelValidityError is a ValueError
        message = error.args[0] if error.args else str(error)
        print(f"{parser.prog} {args.command}: error: {message}", file=sys.stderr)
        return 2
    return 0
