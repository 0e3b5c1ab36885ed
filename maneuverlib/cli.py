"""The command line: `python -m maneuverlib SUBCOMMAND [options]` (see --help)."""
import argparse
import json
import math
import sys
from pathlib import Path

import pandas as pd

from . import validate
from .autopilot import TARGET_HEADING_RANGE_DEG
from .environment import DIRECTION_RANGE_DEG, MAX_CURRENT_KN, MAX_WIND_KN
from .units import DEFAULT_RUDDER_RATE_DEG_S, MAX_RUDDER_DEG, MAX_SPEED_KN, MIN_SPEED_KN, rudder_range_text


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


def _number(low, high, unit=""):
    """Return an argparse type: text -> float within [low, high] (the library's own range)."""
    def parse(text):
        value = _finite_float(text)
        try:
            return validate.in_range("value", value, low, high, unit)
        except validate.InputError as error:
            raise argparse.ArgumentTypeError(str(error).removeprefix("value ")) from None
    parse.__name__ = "number"
    return parse


def _size(high, unit, side_note):
    """Return an argparse type: text -> float with 0 < value <= high (a size; the side is another option)."""
    def parse(text):
        value = _finite_float(text)
        if not 0 < value <= high:
            raise argparse.ArgumentTypeError(f"must be more than 0 and at most {high:g} {unit} ({side_note}), "
                                             f"got {value!r}")
        return value
    parse.__name__ = "size"
    return parse


def _ship_file(text):
    """Return text as the path of a ship file for argparse, or raise ArgumentTypeError if empty."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must name a ship file (a TOML file like data/vlcc.toml), got {text!r}")
    return text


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
    return load_ship(args.ship) if args.ship is not None else None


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
    _print(result.metrics, args.json, f"Final state after {result.settings['duration_s']:g} s (Exercise 4)")


def _environment(args):
    """Return the Environment of --current-kn/--current-to-deg/--wind-kn/--wind-from-deg (None if calm)."""
    from .environment import Environment
    if args.current_kn == 0 and args.wind_kn == 0:
        return None
    return Environment(current_kn=args.current_kn, current_to_deg=args.current_to_deg, wind_kn=args.wind_kn,
                       wind_from_deg=args.wind_from_deg)


def cmd_circle(args):
    from .maneuvers import circle_test
    result = circle_test(_ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                         execute_s=args.execute_s, rate_deg_s=_rate(args), duration_s=args.duration_s,
                         environment=_environment(args))
    _print({**result.metrics, "turn_side": result.turn_side}, args.json, "Turning circle (Exercise 6)")


def cmd_zigzag(args):
    from .maneuvers import zigzag_test
    result = zigzag_test(_ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg,
                         heading_deg=args.heading_deg, rate_deg_s=_rate(args), first_rudder=args.first_rudder,
                         environment=_environment(args))
    _print({**result.metrics, "first_rudder": args.first_rudder}, args.json,
           f"Zig-zag {args.rudder_deg:g}/{args.heading_deg:g}, first rudder to {args.first_rudder} (Exercise 7)")


def cmd_autopilot(args):
    from .autopilot import autopilot_test, holds_heading
    result = autopilot_test(_ship(args), speed_kn=args.speed_kn, heading_deg=args.heading_deg,
                            duration_s=args.duration_s, environment=_environment(args), rate_deg_s=_rate(args))
    what = "course keeping" if args.heading_deg == 0 else f"course change of {args.heading_deg:+g} deg"
    values = dict(result.metrics)
    if args.heading_deg == 0:
        values["verdict"] = holds_heading(result)[1]
    if not args.json:
        values = {k: v for k, v in values.items() if not (isinstance(v, float) and math.isnan(v))}
    _print(_json_safe(values) if args.json else values, args.json, f"Heading autopilot: {what} (notebook 09)")


def _float_list(text):
    """Return a comma-separated list of finite floats for argparse, e.g. "10,5,0,-5,-10"."""
    try:
        values = [_finite_float(part) for part in text.split(",") if part.strip()]
    except argparse.ArgumentTypeError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r} ({error})") from None
    if not values:
        raise argparse.ArgumentTypeError(f"an empty list: {text!r}")
    return values


def _json_safe(values):
    """Return values with NaN (a metric that does not apply, e.g. no loop) replaced by None (null)."""
    def clean(x):
        if isinstance(x, float) and math.isnan(x):
            return None
        if isinstance(x, list):
            return [clean(v) for v in x]
        return x
    return {key: clean(value) for key, value in values.items()}


def _not_steady(args, result, what):
    """Print a one-line warning and return exit code 1 if a stability trial had points that never
    became steady within its time limit (their numbers are not steady turns); else return 0."""
    count, total = result.metrics["unsteady_points"], len(result.points)
    if not count:
        return 0
    hold = result.settings["max_hold_s"]
    print(f"{args.prog_name} {args.command}: warning: {count} of {total} {what} did not become steady within "
          f"max_hold_s = {hold:.0f} s; their values are not steady turns", file=sys.stderr)
    return 1


def cmd_spiral(args):
    from .stability_trials import DEFAULT_SPIRAL_STEPS_DEG, spiral_test
    steps = args.rudder_steps_deg or DEFAULT_SPIRAL_STEPS_DEG
    result = spiral_test(_ship(args), speed_kn=args.speed_kn, rudder_steps_deg=steps, rate_deg_s=_rate(args))
    values = {**result.metrics, "hold_s": result.points["hold_s"].tolist(), "leg": result.points["leg"].tolist()}
    if args.json:
        _print(_json_safe(values), True, "")
    else:
        _print({k: v for k, v in values.items() if k != "leg"}, False, "Direct (Dieudonne) spiral")
    return _not_steady(args, result, "rudder steps")


def cmd_reverse_spiral(args):
    from .stability_trials import reverse_spiral_test
    result = reverse_spiral_test(_ship(args), speed_kn=args.speed_kn, yaw_rates_deg_s=args.yaw_rates_deg_s,
                                 rate_deg_s=_rate(args))
    _print(_json_safe(result.metrics), args.json, "Reverse (Bech) spiral: mean rudder at each yaw rate")
    return _not_steady(args, result, "yaw-rate targets")


def cmd_pullout(args):
    from .stability_trials import pullout_test
    result = pullout_test(_ship(args), speed_kn=args.speed_kn, rudder_deg=args.rudder_deg, rate_deg_s=_rate(args))
    _print(_json_safe(result.metrics), args.json, f"Pull-out from +-{abs(args.rudder_deg):g} deg turns")
    return _not_steady(args, result, "sides")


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
    from .course.nbcourse import resolve_notebooks
    from .course.student import build_nbgrader_source, build_student_edition
    if args.nbgrader:
        names = resolve_notebooks(args.notebooks) if args.notebooks else None   # paths, names or numbers
        written = build_nbgrader_source(args.out, names=names, force=args.force)
    elif args.notebooks:
        raise validate.InputError("naming notebooks needs --nbgrader (the student edition holds every notebook "
                                  "with exercises)")
    else:
        written = build_student_edition(args.out, force=args.force, wheel=not args.no_wheel)
    for path in written:
        print(path)


def cmd_course(args):
    from .course.nbcourse import setup_course
    config = setup_course(args.out, args.assignment, args.notebooks, students_csv=args.students,
                          exchange_dir=args.exchange, force=args.force)
    print(config)
    print(f"next: cd {config.parent} && nbgrader generate_assignment {args.assignment} && "
          f"nbgrader release_assignment {args.assignment}   (docs/instructor.md)")


def cmd_report(args):
    from .course.report import build_report
    files = build_report(args.out, force=args.force)
    print(files.html)
    print(files.pdf if files.pdf else "no PDF: no Chromium found (Debian: apt-get install chromium)")


def _record_path(text):
    """Return the record's path: a file, or else the name of a sample record shipped with the library."""
    from .datafiles import data_path
    sample = data_path("trials", text)
    return sample if not Path(text).exists() and Path(text).name == text and sample.is_file() else text


def cmd_evaluate(args):
    from . import records
    from .criteria import judge
    evaluation = records.evaluate(_record_path(args.record), args.trial, angle_deg=args.angle_deg,
                                  execute_s=args.execute_s, length_m=args.length_m)
    m = evaluation.metrics
    values = {**m, "turn_side": evaluation.turn_side, "execute_found_by": evaluation.execute.how,
              "smoothing_window_s": evaluation.record.smooth_s}
    if args.length_m:
        L = args.length_m
        values.update({f"{k[:-2]}_L": v / L for k, v in m.items() if k.endswith("_m")})
        speed = evaluation.speed_m_s
        if "speed_kn" in evaluation.record.data and math.isfinite(speed) and speed > 0:
            ten = args.trial == "zigzag" and evaluation.settings["heading_deg"] == 10 \
                and len(m["overshoots_deg"]) >= 2
            found = judge(L, speed, circle=m if args.trial == "circle" else None, zigzag_10=m if ten else None)
            values["imo"] = [{"criterion": c.name, "value": c.value, "limit": c.limit, "unit": c.unit,
                              "result": "pass" if c.passed else "FAIL"} for c in found]
    # The metrics are printed before the figure is drawn: a plot path that cannot be written loses nothing.
    if args.json:
        clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in values.items()}
        print(json.dumps(clean, indent=2))
    else:
        imo = values.pop("imo", [])
        _print({k: v for k, v in values.items() if not isinstance(v, str) or k == "turn_side"}, False,
               f"{args.trial} record {args.record} (execute: {evaluation.execute.how})")
        for note in evaluation.notes:
            print(f"  note: {note}")
        for c in imo:
            print(f"  IMO {c['criterion']}: {c['value']:.3g} {c['unit']} (limit {c['limit']:.3g}) {c['result']}")
    if args.plot:
        sys.stdout.flush()
        _save_record_plot(evaluation, args.plot)


def _plot_path(text):
    """Return the path a figure may be written to, or raise InputError naming --plot and the reason."""
    path = Path(text)
    if path.is_dir():
        raise validate.InputError(f"--plot {text}: is a folder; give a file name such as {path / 'record.png'}")
    folder = path.parent
    if not folder.is_dir():
        raise validate.InputError(f"--plot {text}: the folder {folder} does not exist (the metrics above are "
                                  "complete; only the figure was not written)")
    if path.suffix.lower().lstrip(".") not in ("png", "pdf", "svg", "jpg", "jpeg"):
        raise validate.InputError(f"--plot {text}: the file name must end in .png, .pdf, .svg or .jpg")
    return path


def _save_record_plot(evaluation, text):
    """Write the diagnostic figure of a record evaluation to the file text, or raise InputError."""
    from . import plots, records
    path = _plot_path(text)
    import matplotlib.pyplot as plt
    figure = (plots.record_circle(evaluation).figure if evaluation.kind == "circle"
              else plots.record_zigzag(evaluation, fit=records.fit_nomoto(
                  evaluation.record, execute_s=evaluation.metrics["execute_s"])))
    try:
        figure.savefig(path, dpi=120, bbox_inches="tight")
    except OSError as error:
        raise validate.InputError(f"--plot {text}: cannot be written ({error.strerror or error})") from None
    finally:
        plt.close(figure)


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

    duration = _number(*validate.DURATION_RANGE_S, "s")

    def ship_file_option(p):
        p.add_argument("--ship", metavar="FILE", type=_ship_file,
                       help="ship data file (default: the course's VLCC, vlcc.toml packaged with the library)")

    def speed_option(p):
        p.add_argument("--speed-kn", type=_number(MIN_SPEED_KN, MAX_SPEED_KN, "kn"), default=15.0,
                       help=f"command speed in knots, {MIN_SPEED_KN:g} to {MAX_SPEED_KN:g}")

    def ship_options(p, rudder_default):
        speed_option(p)
        p.add_argument("--rudder-deg", type=_number(-MAX_RUDDER_DEG, MAX_RUDDER_DEG, "deg"), default=rudder_default,
                       help=f"rudder angle in deg, {rudder_range_text()} (positive to port)")
        ship_file_option(p)

    def rate_options(p):
        g = p.add_mutually_exclusive_group()
        g.add_argument("--rate-deg-s", type=_number(*validate.RATE_RANGE_DEG_S, "deg/s"),
                       default=DEFAULT_RUDDER_RATE_DEG_S, help="rudder rate, deg/s")
        g.add_argument("--instant", action="store_true", help="instantaneous rudder")

    def environment_options(p):
        p.add_argument("--current-kn", type=_number(0.0, MAX_CURRENT_KN, "kn"), default=0.0,
                       help=f"uniform current in kn, 0 to {MAX_CURRENT_KN:g} and below --speed-kn")
        p.add_argument("--current-to-deg", type=_number(*DIRECTION_RANGE_DEG, "deg"), default=0.0,
                       help="direction the current sets towards, deg clockwise from north")
        p.add_argument("--wind-kn", type=_number(0.0, MAX_WIND_KN, "kn"), default=0.0,
                       help=f"true wind speed in kn, 0 to {MAX_WIND_KN:g}")
        p.add_argument("--wind-from-deg", type=_number(*DIRECTION_RANGE_DEG, "deg"), default=0.0,
                       help="direction the wind blows from, deg clockwise from north (90: from the east)")

    p = add("run", cmd_run, "Exercise 4: run the ABS model with a fixed rudder; print the final state")
    ship_options(p, 0.0)
    p.add_argument("--duration-s", type=duration, default=1000.0, help="duration in s")
    p = add("circle", cmd_circle, "Exercise 6: turning circle test")
    ship_options(p, MAX_RUDDER_DEG)
    p.add_argument("--execute-s", type=_number(*validate.EXECUTE_RANGE_S, "s"), default=60.0,
                   help="rudder execute time in s")
    rate_options(p)
    p.add_argument("--duration-s", type=duration, default=None,
                   help="duration in s (default: until the turn is steady, the model reference §9)")
    environment_options(p)
    p = add("zigzag", cmd_zigzag, "Exercise 7: zig-zag test")
    speed_option(p)
    p.add_argument("--rudder-deg", type=_size(MAX_RUDDER_DEG, "deg", "the side is --first-rudder"), default=10.0,
                   help=f"size of the rudder angle in deg, more than 0 up to {MAX_RUDDER_DEG:g} (the side is "
                        "--first-rudder; a rudder smaller than the unstable ship's loop is refused with the reason)")
    p.add_argument("--first-rudder", choices=("port", "starboard"), default="port",
                   help="side of the first rudder and so of the first turn (default port)")
    ship_file_option(p)
    p.add_argument("--heading-deg", type=_number(*validate.HEADING_RANGE_DEG, "deg"), default=10.0,
                   help="check heading in deg")
    rate_options(p)
    environment_options(p)
    p = add("autopilot", cmd_autopilot, "Notebook 09: the heading autopilot, course keeping (--heading-deg 0) "
            "or a course change, in a wind and a current")
    speed_option(p)
    ship_file_option(p)
    p.add_argument("--heading-deg", type=_number(*TARGET_HEADING_RANGE_DEG, "deg"), default=0.0,
                   help="the heading to hold, deg from the start's (north); 0 = course keeping, "
                        "else a course change (positive to starboard)")
    p.add_argument("--duration-s", type=_number(60.0, validate.DURATION_RANGE_S[1], "s"), default=1000.0,
                   help="duration in s")
    rate_options(p)
    environment_options(p)
    p = add("spiral", cmd_spiral, "Course stability: direct (Dieudonne) spiral, loop width and height")
    speed_option(p)
    ship_file_option(p)
    p.add_argument("--rudder-steps-deg", type=_float_list, default=None, metavar="LIST",
                   help="rudder angles in deg from one extreme to the other, comma-separated "
                        "(positive to port; default 10 ... -10)")
    rate_options(p)
    p = add("reverse-spiral", cmd_reverse_spiral,
            "Course stability: reverse (Bech) spiral, the mean rudder that holds each yaw rate")
    speed_option(p)
    ship_file_option(p)
    p.add_argument("--yaw-rates-deg-s", type=_float_list, default=None, metavar="LIST",
                   help="yaw rates to hold in deg/s, comma-separated (negative to port; default -0.28 ... 0.28 "
                        "at 15 kn, scaled with --speed-kn: the same turns in ship lengths)")
    rate_options(p)
    p = add("pullout", cmd_pullout, "Course stability: pull-out test to port and to starboard")
    speed_option(p)
    p.add_argument("--rudder-deg", type=_size(MAX_RUDDER_DEG, "deg", "both sides are run"), default=20.0,
                   help=f"size of the rudder angle of the turns before the return, in deg, more than 0 up to "
                        f"{MAX_RUDDER_DEG:g} (both sides are run)")
    ship_file_option(p)
    rate_options(p)
    p = add("criteria", cmd_criteria, "IMO MSC.137(76) criteria for the ship (runs all trials)")
    ship_file_option(p)
    p = add("evaluate", cmd_evaluate, "Assignment M1: evaluate a measured (or synthetic) trial record")
    p.add_argument("record", metavar="RECORD.csv", help="the trial record (columns: the course's model reference, "
                   "§12), or the name of a sample shipped with the library, e.g. synthetic_zigzag_10_10.csv")
    p.add_argument("--trial", choices=("circle", "zigzag"), required=True, help="the maneuver in the record")
    p.add_argument("--angle-deg", type=_size(MAX_RUDDER_DEG, "deg", "the side is read from the record"), default=None,
                   help=f"size of the commanded rudder angle in deg, more than 0 up to {MAX_RUDDER_DEG:g} (zig-zag: "
                        "rudder = check heading, e.g. 10 for 10/10); default: read from the record")
    p.add_argument("--length-m", type=_number(0.1, 1000.0, "m"), default=None,
                   help="ship (or model) length in m: lengths also in L, and the IMO verdict if speed_kn is recorded")
    p.add_argument("--execute-s", type=_number(0.0, 1e7, "s"), default=None,
                   help="execute time in s (default: detected)")
    p.add_argument("--plot", metavar="OUT.png", help="write the diagnostic figure")
    p = sub.add_parser("student", help="write the student edition of the notebooks (or an nbgrader source)")
    p.add_argument("--out", default="build/student", help="output folder (default build/student); never "
                   "notebooks/ or a folder of notebooks it did not write")
    p.add_argument("--force", action="store_true", help="replace files of an earlier edition in --out")
    p.add_argument("--no-wheel", action="store_true", help="leave the library's wheel out of the hand-out (for a "
                   "hub or Binder, where the library is installed)")
    p.add_argument("--nbgrader", action="store_true", help="write nbgrader source notebooks (solutions kept, "
                   "cell metadata from the markers) into --out, e.g. course/source/ps1")
    p.add_argument("notebooks", nargs="*", help="with --nbgrader: the notebooks of the assignment (default: all "
                   "with exercises), e.g. 01_free_fall.ipynb 06_circle_test.ipynb")
    p.set_defaults(func=cmd_student)
    p = sub.add_parser("course", help="set up an nbgrader course: nbgrader_config.py, source/ASSIGNMENT from the "
                       "chosen notebooks, the students of a CSV (docs/instructor.md)")
    p.add_argument("notebooks", nargs="+", help="the assignment's notebooks: names, stems, numbers or paths, e.g. "
                   "01_free_fall 06 notebooks/07_zigzag_test.ipynb")
    p.add_argument("--out", default="course", help="the course folder (default course/, ignored by git)")
    p.add_argument("--assignment", required=True, help="the assignment's name, e.g. m1 or week1")
    p.add_argument("--students", metavar="CSV", help="students to import: a CSV with a header id,first_name,"
                   "last_name,email")
    p.add_argument("--exchange", metavar="DIR", help="nbgrader's exchange folder (default OUT/exchange; on a "
                   "hub, one folder every user can reach)")
    p.add_argument("--force", action="store_true", help="replace the source notebooks of an earlier set-up")
    p.set_defaults(func=cmd_course)
    p = sub.add_parser("report", help="run the M3 report notebook and export it to HTML and PDF without code")
    p.add_argument("--out", default="build/report", help="output folder (default build/report)")
    p.add_argument("--force", action="store_true", help="overwrite a report already in the folder")
    p.set_defaults(func=cmd_report)
    return parser


def main(argv=None):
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
