"""Benchmark script: `python benchmarks/bench.py` (the same as `python -m maneuverlib bench`)."""
import sys

from maneuverlib.bench import main

if __name__ == "__main__":
    sys.exit(main())
