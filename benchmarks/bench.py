"""Benchmarks of the model, the trials and the explorers: `make bench` (or `python benchmarks/bench.py`).

Reports medians of repeated wall-clock timings and, in the same run, checks that the timed trials'
metrics agree with a tight-tolerance run to 0.1 %.
"""
import statistics
import sys
import time

import numpy as np

from maneuverlib import circle_test, knots_to_m_s, load_ship, prepare, straight_run, zigzag_test


def median_time(func, repeats):
    """Return the median wall time (s) of func() over repeats calls (after one warm-up call)."""
    func()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _max_relative_difference(a, b):
    """Return the largest relative difference between the float metrics of two trials."""
    worst = 0.0
    for key, value in a.items():
        x, y = np.atleast_1d(value), np.atleast_1d(b[key])
        if x.dtype.kind == "f":
            worst = max(worst, float(np.max(np.abs(x - y) / np.maximum(np.abs(y), 1e-12))))
    return worst


def widget_update_ms(repeats=7):
    """Return the median time (ms) of one explorer update including rendering its figure to PNG,
    which is what the browser receives after a slider change."""
    import contextlib
    import io

    from maneuverlib.teach import explorers

    figures = {}
    cases = [("circle_explorer_update_ms", explorers.CircleExplorer, "rudder_deg", (34, 35)),
             ("zigzag_explorer_update_ms", explorers.ZigzagExplorer, "rudder_deg", (11, 10)),
             ("variant_explorer_update_ms", explorers.VariantExplorer, "Nv_scale", (1.1, 1.0))]
    for name, cls, control, values in cases:
        with contextlib.redirect_stdout(io.StringIO()):
            explorer = cls()
        slider = explorer.controls[control]
        toggle = iter(values * repeats)

        def once(slider=slider, toggle=toggle, explorer=explorer):
            with contextlib.redirect_stdout(io.StringIO()):  # outside a kernel display() prints
                slider.value = next(toggle)  # observe() runs the update
            explorer.figure.savefig(io.BytesIO(), format="png", dpi=80)

        figures[name] = median_time(once, repeats) * 1e3
    return figures


def run():
    """Return a dict of benchmark figures (seconds and relative differences)."""
    ship = load_ship()
    model = prepare(ship)
    u_c = knots_to_m_s(15.0)
    state = np.array([0.8 * u_c, 0.4, -0.002, 0.0, 0.0, 0.1, 0.3])
    n = 20000
    start = time.perf_counter()
    for _ in range(n):
        model.rhs(0.0, state, u_c, 0.0)
    rhs_s = (time.perf_counter() - start) / n
    figures = {
        "rhs_evaluation_us": rhs_s * 1e6,
        "straight_run_1000s_ms": median_time(lambda: straight_run(ship), 15) * 1e3,
        "circle_test_ms": median_time(lambda: circle_test(ship), 15) * 1e3,
        "zigzag_10_10_ms": median_time(lambda: zigzag_test(ship), 15) * 1e3,
    }
    figures.update(widget_update_ms())
    figures["circle_vs_tight_rel"] = _max_relative_difference(
        circle_test(ship).metrics, circle_test(ship, rtol=1e-10, atol=1e-12).metrics)
    figures["zigzag_vs_tight_rel"] = _max_relative_difference(
        zigzag_test(ship).metrics, zigzag_test(ship, rtol=1e-10, atol=1e-12).metrics)
    return figures


def main():
    """Print the benchmark figures; fail (exit 1) if a trial disagrees with its tight run by > 0.1 %."""
    figures = run()
    for key, value in figures.items():
        print(f"{key:<26} {value:10.4g}")
    ok = figures["circle_vs_tight_rel"] < 1e-3 and figures["zigzag_vs_tight_rel"] < 1e-3
    print("metrics agree with the tight-tolerance runs to 0.1 %" if ok else
          "WARNING: metrics differ from the tight-tolerance runs by more than 0.1 %")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
