"""Benchmarks of the model, the trials, the explorers and the course tooling: `make bench`.

    python benchmarks/bench.py [--profile] [--grading] [--site] [--browser]

Reports medians of repeated timings - wall clock and, because the course's machines are shared,
also the process's CPU time - and, for the circle and the zig-zag, the ratio to the naive reference
(benchmarks/naive.py) timed in the same run: a loaded machine slows both alike. It checks in the same
run that the timed trials' metrics agree with a tight-tolerance run to 1e-4 (relative). The explorer
figures are the kernel side of one slider move: the trial, moving the artists and the PNG the
browser receives. The direct and reverse spirals come from benchmarks/bench_stability.py.

``--profile`` prints where a turning circle's time goes; ``--grading`` times nbgrader's autograde
per student (about a minute); ``--site`` times the whole `make site` build (several minutes);
``--browser`` first runs tests/test_browser_latency.py (the explorers in Chromium, one core kept busy;
about 2.5 minutes), whose table is printed at the end.
"""
import argparse
import contextlib
import cProfile
import io
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bench_stability
import naive
import numpy as np

from maneuverlib import circle_test, default_ship, knots_to_m_s, prepare, straight_run, zigzag_test

TIGHT = dict(rtol=1e-10, atol=1e-12)
AGREEMENT = 1e-4  # largest relative difference of any metric from the tight-tolerance run


def timings(func, repeats):
    """Return (median wall s, median CPU s, max wall s) of func() over repeats calls after a warm-up."""
    func()
    wall, cpu = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        func()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    return statistics.median(wall), statistics.median(cpu), max(wall)


def _max_relative_difference(a, b):
    """Return the largest relative difference between the float metrics of two trials.

    The steadiness residuals (``*_change_pct``, a few hundredths of a percent that say how steady the
    final turn was) are compared as fractions, i.e. their absolute difference / 100: relative to
    themselves they are noise on a near-zero number, not a result.
    """
    worst = 0.0
    for key, value in a.items():
        x, y = np.atleast_1d(value), np.atleast_1d(b[key])
        if x.dtype.kind == "f":
            finite = np.isfinite(y)
            scale = 100.0 if key.endswith("_change_pct") else np.maximum(np.abs(y[finite]), 1e-12)
            worst = max(worst, float(np.max(np.abs(x - y)[finite] / scale, initial=0.0)))
    return worst


def explorer_updates(repeats=15):
    """Return {name: (median wall ms, median CPU ms, max wall ms, full redraws)} of one update per
    slider move of every explorer (the main slider, moved one step and back)."""
    from maneuverlib.teach import explorers

    cases = [("run_explorer", explorers.RunExplorer, "rudder_deg"),
             ("variant_explorer", explorers.VariantExplorer, "Nv_scale"),
             ("circle_explorer", explorers.CircleExplorer, "rudder_deg"),
             ("zigzag_explorer", explorers.ZigzagExplorer, "rudder_deg"),
             ("stability_explorer", explorers.StabilityExplorer, "Nv_scale")]
    out = {}
    for name, cls, key in cases:
        explorer = cls()
        slider = explorer.controls[key]
        step = -slider.step if slider.value >= slider.max else slider.step
        values = [slider.value, slider.value + step]
        state = {"k": 0}

        def move(explorer=explorer, slider=slider, values=values, state=state):
            state["k"] += 1
            slider.value = values[state["k"] % 2]   # observe() runs the update (no event loop here)

        redraws = explorer.full_redraws
        wall, cpu, worst = timings(move, repeats)
        out[name] = (1e3 * wall, 1e3 * cpu, 1e3 * worst, explorer.full_redraws - redraws)
    return out


def circle_rendering(repeats=10):
    """Return {approach: median wall ms} of drawing the circle explorer's plot to PNG three ways:
    the old way (a new plot on a cleared figure, tight_layout, tight-bbox PNG as the inline backend),
    a full draw of the persistent figure, and the cached background with the moving artists."""
    import matplotlib
    from matplotlib.figure import Figure

    from maneuverlib import plots
    from maneuverlib.teach import explorers

    explorer = explorers.CircleExplorer()
    result = explorer.result
    figure = Figure(figsize=(7.5, 5.5), dpi=80)

    def old():
        figure.clear()
        ax = figure.subplots()
        plots.track(result.series, ax=ax)
        plots.circle_marks(result, ax)
        ax.legend(loc="lower right", fontsize=7)
        figure.tight_layout()
        figure.savefig(io.BytesIO(), format="png", dpi=80, bbox_inches="tight")

    def full():
        explorer._background = None
        with matplotlib.rc_context(explorer.rc):
            explorer._render()

    def blit():
        with matplotlib.rc_context(explorer.rc):
            explorer._render()

    return {name: 1e3 * timings(f, repeats)[0] for name, f in
            (("old: clear + tight_layout + tight bbox", old), ("persistent canvas, full draw", full),
             ("persistent canvas, cached background", blit))}


def circle_profile(repeats=20, top=12):
    """Return the text of a profile of repeats turning circles: the functions with the most own time,
    and the share of the circle spent inside scipy's RK45 steps (the floor of this design)."""
    ship = default_ship()
    circle_test(ship)
    profile = cProfile.Profile()
    profile.enable()
    for _ in range(repeats):
        circle_test(ship)
    profile.disable()
    stats = pstats.Stats(profile)
    total = stats.total_tt
    step = next(v[3] for k, v in stats.stats.items() if k[2] == "step" and "scipy" in k[0])
    rhs = next(v[3] for k, v in stats.stats.items() if k[2] == "rhs" and k[0].endswith("abs_model.py"))
    out = io.StringIO()
    pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(top)
    lines = [line for line in out.getvalue().splitlines() if line.strip()][-(top + 1):]
    summary = (f"circle profile ({repeats} runs): scipy's RK45 steps {100 * step / total:.0f} % of the time, "
               f"of which the model's right-hand side {100 * rhs / total:.0f} % (its stepping overhead the rest); "
               f"everything else (events, dense output, metrics) {100 * (1 - step / total):.0f} %")
    return summary + "\n" + "\n".join(lines)


def stability():
    """Return the course-stability figures of benchmarks/bench_stability.py (spirals, pull-out)."""
    return bench_stability.run()


def autograde_per_student(students=4):
    """Return (seconds per student, seconds of generate_assignment) of nbgrader on notebooks 01 and 06:
    a scratch course, the release handed in unchanged by `students` students, one autograde."""
    from maneuverlib.course.student import build_nbgrader_source
    exe = Path(sys.executable).parent / "nbgrader"
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    with tempfile.TemporaryDirectory() as scratch:
        course = Path(scratch) / "course"
        build_nbgrader_source(course / "source" / "ps1", names=["01_free_fall.ipynb", "06_circle_test.ipynb"])
        (course / "nbgrader_config.py").write_text(
            f"c = get_config()\nc.CourseDirectory.root = {str(course)!r}\n"
            f"c.CourseDirectory.db_url = 'sqlite:///{course / 'gradebook.db'}'\n"
            f"c.Exchange.root = {str(Path(scratch) / 'exchange')!r}\n"
            "c.ExecutePreprocessor.kernel_name = 'python3'\n"
            "c.ExecutePreprocessor.shutdown_kernel = 'immediate'\n", encoding="utf-8")   # as the course's config

        def nbgrader(*args):
            start = time.perf_counter()
            subprocess.run([str(exe), *args], cwd=course, env=env, check=True, capture_output=True, timeout=900)
            return time.perf_counter() - start
        generate = nbgrader("generate_assignment", "ps1", "--force")
        for k in range(students):
            target = course / "submitted" / f"student{k}" / "ps1"
            target.mkdir(parents=True)
            for path in (course / "release" / "ps1").glob("*.ipynb"):
                (target / path.name).write_bytes(path.read_bytes())
        return nbgrader("autograde", "ps1", "--force") / students, generate


def site_build_s():
    """Return the seconds of the whole `make site` build (every notebook executed) into a scratch folder."""
    from maneuverlib.course.site import build_site
    with tempfile.TemporaryDirectory() as scratch:
        return build_site(Path(scratch) / "site").seconds


def run():
    """Return a dict of benchmark figures."""
    ship = default_ship()
    model = prepare(ship)
    u_c = knots_to_m_s(15.0)
    state = np.array([0.8 * u_c, 0.4, -0.002, 0.0, 0.0, 0.1, 0.3])
    n = 20000
    start = time.perf_counter()
    for _ in range(n):
        model.rhs(0.0, state, u_c, 0.0)
    figures = {"rhs_evaluation_us": (time.perf_counter() - start) / n * 1e6}
    for name, func in (("straight_run_1000s", lambda: straight_run(ship)), ("circle_test", lambda: circle_test(ship)),
                       ("zigzag_10_10", lambda: zigzag_test(ship))):
        wall, cpu, _ = timings(func, 21)
        figures[f"{name}_ms"] = 1e3 * wall
        figures[f"{name}_cpu_ms"] = 1e3 * cpu
    duration = circle_test(ship).settings["duration_s"]
    for name, func in (("naive_circle", lambda: naive.circle(ship, duration)),
                       ("naive_zigzag_10_10", lambda: naive.zigzag(ship))):
        wall, cpu, _ = timings(func, 5)
        figures[f"{name}_ms"] = 1e3 * wall
        figures[f"{name}_cpu_ms"] = 1e3 * cpu
    figures["circle_speedup_vs_naive_cpu"] = figures["naive_circle_cpu_ms"] / figures["circle_test_cpu_ms"]
    figures["zigzag_speedup_vs_naive_cpu"] = figures["naive_zigzag_10_10_cpu_ms"] / figures["zigzag_10_10_cpu_ms"]
    figures["naive_circle_vs_library_rel"] = _max_relative_difference(
        naive.circle(ship, duration), {k: v for k, v in circle_test(ship).metrics.items() if "steady" not in k})
    figures["circle_vs_tight_rel"] = _max_relative_difference(circle_test(ship).metrics,
                                                              circle_test(ship, **TIGHT).metrics)
    figures["zigzag_vs_tight_rel"] = _max_relative_difference(zigzag_test(ship).metrics,
                                                              zigzag_test(ship, **TIGHT).metrics)
    with contextlib.redirect_stdout(io.StringIO()):
        updates = explorer_updates()
        rendering = circle_rendering()
    return figures, updates, rendering


def main(argv=None):
    """Print the benchmark figures; fail (exit 1) if a trial disagrees with its tight run by > 1e-4."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--profile", action="store_true", help="also profile the turning circle")
    parser.add_argument("--grading", action="store_true", help="also time nbgrader's autograde (about 1 min)")
    parser.add_argument("--site", action="store_true", help="also time the whole `make site` (minutes)")
    parser.add_argument("--browser", action="store_true",
                        help="first measure the explorers in Chromium under load (tests/test_browser_latency.py, "
                             "about 2.5 min)")
    args = parser.parse_args(argv)
    root = Path(__file__).resolve().parent.parent
    if args.browser:   # before the rest: its busy core and browser would load the timings below
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-m", "bench",
                               "tests/test_browser_latency.py"], cwd=root, capture_output=True, text=True)
        print(f"tests/test_browser_latency.py: {done.stdout.strip().splitlines()[-1] if done.stdout.strip() else ''}")
        if done.returncode != 0:
            print(done.stdout[-3000:] + done.stderr[-2000:])
            return 1
    print(f"load average (1, 5, 15 min): {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    figures, updates, rendering = run()
    for key, value in figures.items():
        print(f"{key:<32} {value:10.4g}")
    print("\nexplorer update (kernel side)   median ms   CPU ms   max ms   full redraws / 15")
    for name, (wall, cpu, worst, redraws) in updates.items():
        print(f"{name:<30} {wall:9.1f} {cpu:8.1f} {worst:8.1f} {redraws:8d}")
    print("\ncircle plot to PNG, median ms")
    for name, ms in rendering.items():
        print(f"  {name:<40} {ms:7.1f}")
    print("\ncourse stability (benchmarks/bench_stability.py)")
    for key, value in stability().items():
        print(f"  {key:<32} {value:10.4g}")
    artifacts = root / "artifacts"
    latency = artifacts / "browser_latency.txt"
    if latency.exists():   # written by tests/test_browser_latency.py (a real browser, under load)
        print(f"\nexplorers in the browser, last run of tests/test_browser_latency.py, ms\n{latency.read_text()}")
    else:
        print("\nexplorers in the browser: `make bench BENCH_ARGS=--browser` measures them")
    if args.grading:
        per_student, generate = autograde_per_student()
        print(f"\nnbgrader: generate_assignment {generate:.1f} s, autograde {per_student:.1f} s per student")
    if args.site:
        print(f"\nmake site (every notebook executed): {site_build_s():.0f} s")
    if args.profile:
        print("\n" + circle_profile())
    ok = figures["circle_vs_tight_rel"] < AGREEMENT and figures["zigzag_vs_tight_rel"] < AGREEMENT
    print("\nmetrics agree with the tight-tolerance runs to 1e-4" if ok else
          "\nWARNING: metrics differ from the tight-tolerance runs by more than 1e-4")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
