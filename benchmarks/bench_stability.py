"""Benchmarks of the course-stability trials: `python benchmarks/bench_stability.py`.

Reports the median wall-clock time of each trial and of one explorer update (with its PNG), and
checks in the same run that the direct spiral's steady yaw rates do not move (< 0.001 deg/s) with
a hundred times tighter integration.
"""
import contextlib
import io
import statistics
import sys
import time

import numpy as np

from maneuverlib import load_ship, pullout_test, reverse_spiral_test, spiral_test, steady_turn_curve


def median_time(func, repeats):
    """Return the median wall time (s) of func() over repeats calls (after one warm-up call)."""
    func()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def explorer_update_ms(repeats=7):
    """Return the median time (ms) of one StabilityExplorer update, PNG for the browser included."""
    from maneuverlib.teach.stability_explorer import StabilityExplorer

    with contextlib.redirect_stdout(io.StringIO()):
        explorer = StabilityExplorer()
    toggle = iter((1.1, 1.0) * (repeats + 1))

    times = []
    for _ in range(repeats):
        with contextlib.redirect_stdout(io.StringIO()):  # outside a kernel display() prints
            explorer.controls["Nr_scale"].value = next(toggle)  # observe() runs the update and its PNG
        times.append(explorer.last_update_s)
    return statistics.median(times) * 1e3


def run():
    """Return a dict of benchmark figures (milliseconds and a yaw-rate difference in deg/s)."""
    ship = load_ship()
    figures = {
        "steady_turn_curve_ms": median_time(lambda: steady_turn_curve(ship), 7) * 1e3,
        "spiral_test_ms": median_time(lambda: spiral_test(ship), 5) * 1e3,
        "reverse_spiral_test_ms": median_time(lambda: reverse_spiral_test(ship), 3) * 1e3,
        "pullout_test_ms": median_time(lambda: pullout_test(ship), 5) * 1e3,
        "stability_explorer_update_ms": explorer_update_ms(),
    }
    normal = spiral_test(ship).points.r_deg_s.to_numpy()
    tight = spiral_test(ship, rtol=1e-8, atol=1e-10).points.r_deg_s.to_numpy()
    figures["spiral_vs_tight_deg_s"] = float(np.max(np.abs(normal - tight)))
    return figures


def main():
    """Print the figures; fail (exit 1) if the spiral moves with tighter integration or takes >= 1 s."""
    figures = run()
    for key, value in figures.items():
        print(f"{key:<30} {value:10.4g}")
    ok = figures["spiral_vs_tight_deg_s"] < 1e-3 and figures["spiral_test_ms"] < 1000
    print("direct spiral under 1 s and converged in the integration tolerance" if ok else
          "WARNING: the direct spiral is slow or moves with tighter integration")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
