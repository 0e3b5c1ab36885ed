"""The `evaluate` subcommand (Assignment M1): a measured (or synthetic) trial record's metrics, its
IMO verdict and its diagnostic figure."""
import argparse
import json
import math
import sys
from importlib.resources.abc import Traversable
from pathlib import Path

from . import validate
from .cli_options import number, print_values, size
from .cli_trials import Add
from .records import RecordEvaluation
from .units import MAX_RUDDER_DEG


def record_path(text: str) -> str | Traversable:
    """Return the record's path: a file, or else the name of a sample record shipped with the library."""
    from .datafiles import data_path
    sample = data_path("trials", text)
    return sample if not Path(text).exists() and Path(text).name == text and sample.is_file() else text


def cmd_evaluate(args: argparse.Namespace) -> None:
    """Print a record's metrics (and its IMO verdict with --length-m); write its figure with --plot."""
    from . import records
    from .criteria import judge
    evaluation = records.evaluate(record_path(args.record), args.trial, angle_deg=args.angle_deg,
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
        print_values({k: v for k, v in values.items() if not isinstance(v, str) or k == "turn_side"}, False,
                     f"{args.trial} record {args.record} (execute: {evaluation.execute.how})")
        for note in evaluation.notes:
            print(f"  note: {note}")
        for c in imo:
            print(f"  IMO {c['criterion']}: {c['value']:.3g} {c['unit']} (limit {c['limit']:.3g}) {c['result']}")
    if args.plot:
        sys.stdout.flush()
        save_record_plot(evaluation, args.plot)


def plot_path(text: str) -> Path:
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


def save_record_plot(evaluation: RecordEvaluation, text: str) -> None:
    """Write the diagnostic figure of a record evaluation to the file text, or raise InputError."""
    from . import plots, records
    path = plot_path(text)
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


def add_commands(add: Add) -> None:
    """Add the `evaluate` subcommand through add(name, function, help)."""
    p = add("evaluate", cmd_evaluate, "Assignment M1: evaluate a measured (or synthetic) trial record")
    p.add_argument("record", metavar="RECORD.csv", help="the trial record (columns: the course's model reference, "
                   "§12), or the name of a sample shipped with the library, e.g. synthetic_zigzag_10_10.csv")
    p.add_argument("--trial", choices=("circle", "zigzag"), required=True, help="the maneuver in the record")
    p.add_argument("--angle-deg", type=size(MAX_RUDDER_DEG, "deg", "the side is read from the record"), default=None,
                   help=f"size of the commanded rudder angle in deg, more than 0 up to {MAX_RUDDER_DEG:g} (zig-zag: "
                        "rudder = check heading, e.g. 10 for 10/10); default: read from the record")
    p.add_argument("--length-m", type=number(0.1, 1000.0, "m"), default=None,
                   help="ship (or model) length in m: lengths also in L, and the IMO verdict if speed_kn is recorded")
    p.add_argument("--execute-s", type=number(0.0, 1e7, "s"), default=None,
                   help="execute time in s (default: detected)")
    p.add_argument("--plot", metavar="OUT.png", help="write the diagnostic figure")
