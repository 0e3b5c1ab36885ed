"""Benchmark of Assignment M1's record evaluation: `python benchmarks/bench_records.py`.

A 10^6-row record (the synthetic 35 deg circle resampled at 1 kHz, with noise) is cleaned and
evaluated; the goal is under 2 s. Reports medians of repeated wall-clock timings; reading the CSV
file is timed apart (pandas' parser, not the evaluation).
"""
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from maneuverlib import records
from maneuverlib.records import synthetic

ROWS = 1_000_000


def median_time(func, repeats=3):
    """Return (median wall time in s, median CPU time of this process in s, last result) of func()
    over repeats calls; on a shared machine the CPU time is the steadier number."""
    wall, cpu, result = [], [], None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = func()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall), statistics.median(cpu), result


def big_record(rows=ROWS, seed=11):
    """Return a DataFrame of the synthetic step-rudder circle resampled to rows samples, with noise."""
    base, _, truth = synthetic.circle_step_record()
    t = np.linspace(base["time_s"].iloc[0], base["time_s"].iloc[-1], rows)
    rng = np.random.default_rng(seed)
    heading = np.degrees(np.unwrap(np.radians(base["heading_deg"])))
    frame = pd.DataFrame({"time_s": t})
    for column, values, sigma in (("north_m", base["north_m"], 1.0), ("east_m", base["east_m"], 1.0),
                                  ("heading_deg", heading, 0.2), ("rudder_deg", base["rudder_deg"], 0.1)):
        frame[column] = np.interp(t, base["time_s"], values) + rng.normal(0, sigma, rows)
    return frame, truth


def main():
    frame, truth = big_record()

    def evaluate():
        return records.evaluate_circle(records.clean_record(frame, "bench"))

    seconds, cpu, result = median_time(evaluate)
    print(f"clean + evaluate a {len(frame):,}-row circle record: {seconds:.2f} s wall, {cpu:.2f} s CPU "
          "(goal < 2 s)")
    print(f"  advance {result.metrics['advance_m']:.1f} m (true {truth['advance_m']:.1f} m), tactical diameter "
          f"{result.metrics['tactical_diameter_m']:.1f} m (true {truth['tactical_diameter_m']:.1f} m), "
          f"execute {result.metrics['execute_s']:.2f} s (true {truth['execute_s']:.2f} s), "
          f"smoothing {result.record.smooth_s:.1f} s")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big.csv"
        frame.to_csv(path, index=False, float_format="%.6f")
        read_s, _, _ = median_time(lambda: pd.read_csv(path, comment="#"), repeats=1)
        print(f"  reading the same record from CSV ({path.stat().st_size / 1e6:.0f} MB): {read_s:.2f} s more")
    return 0 if seconds < 2.0 else 1


if __name__ == "__main__":
    sys.exit(main())
