"""Write the synthetic trial records of Assignment M1 to data/trials/ (run from the repository root).

    .venv/bin/python scripts/make_synthetic_trials.py

Every record is seeded: running this again writes the same bytes (tests/test_records.py checks it).
"""
from maneuverlib import data_path
from maneuverlib.records.synthetic import SHIPPED, write

if __name__ == "__main__":
    folder = data_path("trials")
    folder.mkdir(exist_ok=True)
    for name, make in SHIPPED.items():
        record, header, _ = make()
        write(folder / name, record, header)
        print("wrote", folder / name, len(record), "rows")
