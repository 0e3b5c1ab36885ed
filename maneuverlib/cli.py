"""The command line: `python -m maneuverlib SUBCOMMAND [options]` (see --help).

The subcommands come in families, a module each: :mod:`maneuverlib.cli_trials` (the exercises and
trials), :mod:`maneuverlib.cli_records` (`evaluate`, Assignment M1) and :mod:`maneuverlib.cli_course`
(the course tooling); :mod:`maneuverlib.cli_options` holds what they share.
"""
import argparse
import sys
from collections.abc import Callable, Sequence

from . import cli_course, cli_records, cli_trials
from .cli_options import Parser

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand."""
    parser = Parser(prog="python -m maneuverlib",
                    description="The ship-maneuverability course from the command line. "
                                "Positive rudder turns the ship to port.")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=Parser)
    sub.required = True

    def add(name: str, func: Callable, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(func=func)
        p.add_argument("--json", action="store_true", help="print JSON instead of a table")
        return p

    cli_trials.add_commands(add)
    cli_records.add_commands(add)
    cli_course.add_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    args.prog_name = parser.prog
    try:
        code = args.func(args)
    except (ValueError, KeyError, FileNotFoundError) as error:  # InputError (every refusal) is a ValueError
        message = error.args[0] if error.args else str(error)
        print(f"{parser.prog} {args.command}: error: {message}", file=sys.stderr)
        return 2
    return code or 0
