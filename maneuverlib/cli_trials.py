"""The subcommands of the exercises and trials, in the course's order: the balls (Exercises 1-2), the
straight run, the turning circle, the zig-zag, the autopilot, the course-stability trials and the
IMO criteria."""
import argparse
import json
import math
import sys
from collections.abc import Callable

import pandas as pd

from . import validate
from .autopilot import TARGET_HEADING_RANGE_DEG
from .cli_options import (
    environment,
    environment_options,
    float_list,
    json_safe,
    number,
    print_values,
    rate,
    rate_options,
    ship,
    ship_file_option,
    ship_options,
    size,
    speed_option,
)
from .results import TrialResult
from .units import MAX_RUDDER_DEG

Add = Callable[[str, Callable, str], argparse.ArgumentParser]


def cmd_drop(args: argparse.Namespace) -> None:
    """Print the fall time and terminal speed of the dropped ball (Exercise 1)."""
    from .balls import drop
    result = drop()
    print_values({"fall_time_s": result.fall_time_s, "terminal_speed_m_s": result.terminal_speed_m_s},
                 args.json, "Table-tennis ball dropped from 10 m (Exercise 1)")


def cmd_throw(args: argparse.Namespace) -> None:
    """Print the range, flight time and apex of the thrown ball (Exercise 2)."""
    from .balls import throw
    result = throw(drag=args.drag)
    print_values({"range_m": result.range_m, "flight_time_s": result.flight_time_s, "apex_m": result.apex_m},
                 args.json, f"Thrown ball, {'with' if args.drag else 'without'} drag (Exercise 2)")


def cmd_run(args: argparse.Namespace) -> None:
    """Print the final state of a straight run with a fixed rudder (Exercise 4)."""
    from .maneuvers import straight_run
    result = straight_run(ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                          duration_s=args.duration_s)
    print_values(result.metrics, args.json, f"Final state after {result.settings['duration_s']:g} s (Exercise 4)")


def cmd_circle(args: argparse.Namespace) -> None:
    """Print the turning circle's metrics (Exercise 6)."""
    from .maneuvers import circle_test
    result = circle_test(ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                         execute_s=args.execute_s, rate_deg_s=rate(args), duration_s=args.duration_s,
                         environment=environment(args))
    print_values({**result.metrics, "turn_side": result.turn_side}, args.json, "Turning circle (Exercise 6)")


def cmd_zigzag(args: argparse.Namespace) -> None:
    """Print the zig-zag's metrics (Exercise 7)."""
    from .maneuvers import zigzag_test
    result = zigzag_test(ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                         heading_deg=args.heading_deg, rate_deg_s=rate(args), first_rudder=args.first_rudder,
                         environment=environment(args))
    print_values({**result.metrics, "first_rudder": args.first_rudder}, args.json,
                 f"Zig-zag {args.rudder_deg:g}/{args.heading_deg:g}, first rudder to {args.first_rudder} "
                 f"(Exercise 7)")


def cmd_autopilot(args: argparse.Namespace) -> None:
    """Print the autopilot's course keeping or course change (notebook 09)."""
    from .autopilot import autopilot_test, holds_heading
    result = autopilot_test(ship(args), speed_kn=args.speed_kn, heading_deg=args.heading_deg,
                            duration_s=args.duration_s, environment=environment(args), rate_deg_s=rate(args))
    what = "course keeping" if args.heading_deg == 0 else f"course change of {args.heading_deg:+g} deg"
    values = dict(result.metrics)
    if args.heading_deg == 0:
        values["verdict"] = holds_heading(result)[1]
    if not args.json:
        values = {k: v for k, v in values.items() if not (isinstance(v, float) and math.isnan(v))}
    print_values(json_safe(values) if args.json else values, args.json, f"Heading autopilot: {what} (notebook 09)")


def not_steady(args: argparse.Namespace, result: TrialResult, what: str) -> int:
    """Print a one-line warning and return exit code 1 if a stability trial had points that never
    became steady within its time limit (their numbers are not steady turns); else return 0."""
    count = result.metrics["unsteady_points"]
    if not count or result.points is None:
        return 0
    hold = result.settings["max_hold_s"]
    print(f"{args.prog_name} {args.command}: warning: {count} of {len(result.points)} {what} did not become steady "
          f"within max_hold_s = {hold:.0f} s; their values are not steady turns", file=sys.stderr)
    return 1


def cmd_spiral(args: argparse.Namespace) -> int:
    """Print the direct spiral's metrics; return 1 if a step never became steady."""
    from .stability_trials import DEFAULT_SPIRAL_STEPS_DEG, spiral_test
    steps = args.rudder_steps_deg or DEFAULT_SPIRAL_STEPS_DEG
    result = spiral_test(ship(args), speed_kn=args.speed_kn, rudder_steps_deg=steps, rate_deg_s=rate(args))
    points = result.points
    assert points is not None  # a spiral's result always has its points
    values = {**result.metrics, "hold_s": points["hold_s"].tolist(), "leg": points["leg"].tolist()}
    if args.json:
        print_values(json_safe(values), True, "")
    else:
        print_values({k: v for k, v in values.items() if k != "leg"}, False, "Direct (Dieudonne) spiral")
    return not_steady(args, result, "rudder steps")


def cmd_reverse_spiral(args: argparse.Namespace) -> int:
    """Print the reverse spiral's metrics; return 1 if a target never settled."""
    from .stability_trials import reverse_spiral_test
    result = reverse_spiral_test(ship(args), speed_kn=args.speed_kn, yaw_rates_deg_s=args.yaw_rates_deg_s,
                                 rate_deg_s=rate(args))
    print_values(json_safe(result.metrics), args.json, "Reverse (Bech) spiral: mean rudder at each yaw rate")
    return not_steady(args, result, "yaw-rate targets")


def cmd_pullout(args: argparse.Namespace) -> int:
    """Print the pull-out's metrics; return 1 if a side never became steady."""
    from .stability_trials import pullout_test
    result = pullout_test(ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg, rate_deg_s=rate(args))
    print_values(json_safe(result.metrics), args.json, f"Pull-out from +-{abs(args.rudder_deg):g} deg turns")
    return not_steady(args, result, "sides")


def cmd_criteria(args: argparse.Namespace) -> None:
    """Print the IMO criteria table of the ship."""
    from .criteria import imo_criteria
    table = imo_criteria(ship(args)).table
    if args.json:
        rows = table.reset_index().to_dict(orient="records")
        print(json.dumps(rows, indent=2))
    else:
        with pd.option_context("display.width", 160, "display.max_columns", 10):
            print(table.round(3).to_string())


def add_commands(add: Add) -> None:
    """Add the exercises' and trials' subcommands through add(name, function, help)."""
    add("drop", cmd_drop, "Exercise 1: fall time and terminal speed of the table-tennis ball")
    p = add("throw", cmd_throw, "Exercise 2: range, flight time and apex of the thrown ball")
    p.add_argument("--drag", dest="drag", action="store_true", default=True, help="with air drag (default)")
    p.add_argument("--no-drag", dest="drag", action="store_false", help="without air drag")

    duration = number(*validate.DURATION_RANGE_S, "s")
    p = add("run", cmd_run, "Exercise 4: run the ABS model with a fixed rudder; print the final state")
    ship_options(p, 0.0)
    p.add_argument("--duration-s", type=duration, default=1000.0, help="duration in s")
    p = add("circle", cmd_circle, "Exercise 6: turning circle test")
    ship_options(p, MAX_RUDDER_DEG)
    p.add_argument("--execute-s", type=number(*validate.EXECUTE_RANGE_S, "s"), default=60.0,
                   help="rudder execute time in s")
    rate_options(p)
    p.add_argument("--duration-s", type=duration, default=None,
                   help="duration in s (default: until the turn is steady, the model reference §9)")
    environment_options(p)
    p = add("zigzag", cmd_zigzag, "Exercise 7: zig-zag test")
    speed_option(p)
    p.add_argument("--rudder-deg", type=size(MAX_RUDDER_DEG, "deg", "the side is --first-rudder"), default=10.0,
                   help=f"size of the rudder angle in deg, more than 0 up to {MAX_RUDDER_DEG:g} (the side is "
                        "--first-rudder; a rudder smaller than the unstable ship's loop is refused with the reason)")
    p.add_argument("--first-rudder", choices=("port", "starboard"), default="port",
                   help="side of the first rudder and so of the first turn (default port)")
    ship_file_option(p)
    p.add_argument("--heading-deg", type=number(*validate.HEADING_RANGE_DEG, "deg"), default=10.0,
                   help="check heading in deg")
    rate_options(p)
    environment_options(p)
    p = add("autopilot", cmd_autopilot, "Notebook 09: the heading autopilot, course keeping (--heading-deg 0) "
            "or a course change, in a wind and a current")
    speed_option(p)
    ship_file_option(p)
    p.add_argument("--heading-deg", type=number(*TARGET_HEADING_RANGE_DEG, "deg"), default=0.0,
                   help="the heading to hold, deg from the start's (north); 0 = course keeping, "
                        "else a course change (positive to starboard)")
    p.add_argument("--duration-s", type=number(60.0, validate.DURATION_RANGE_S[1], "s"), default=1000.0,
                   help="duration in s")
    rate_options(p)
    environment_options(p)
    p = add("spiral", cmd_spiral, "Course stability: direct (Dieudonne) spiral, loop width and height")
    speed_option(p)
    ship_file_option(p)
    p.add_argument("--rudder-steps-deg", type=float_list, default=None, metavar="LIST",
                   help="rudder angles in deg from one extreme to the other, comma-separated "
                        "(positive to port; default 10 ... -10)")
    rate_options(p)
    p = add("reverse-spiral", cmd_reverse_spiral,
            "Course stability: reverse (Bech) spiral, the mean rudder that holds each yaw rate")
    speed_option(p)
    ship_file_option(p)
    p.add_argument("--yaw-rates-deg-s", type=float_list, default=None, metavar="LIST",
                   help="yaw rates to hold in deg/s, comma-separated (negative to port; default -0.28 ... 0.28 "
                        "at 15 kn, scaled with --speed-kn: the same turns in ship lengths)")
    rate_options(p)
    p = add("pullout", cmd_pullout, "Course stability: pull-out test to port and to starboard")
    speed_option(p)
    p.add_argument("--rudder-deg", type=size(MAX_RUDDER_DEG, "deg", "both sides are run"), default=20.0,
                   help=f"size of the rudder angle of the turns before the return, in deg, more than 0 up to "
                        f"{MAX_RUDDER_DEG:g} (both sides are run)")
    ship_file_option(p)
    rate_options(p)
    p = add("criteria", cmd_criteria, "IMO MSC.137(76) criteria for the ship (runs all trials)")
    ship_file_option(p)
