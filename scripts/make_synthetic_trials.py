"""Write the synthetic trial records of Assignment M1 to data/trials/ (run from the repository root).

    .venv/bin/python scripts/make_synthetic_trials.py
"""
from maneuverlib import data_path
from maneuverlib.course.synthetic import circle_record, write, zigzag_record

if __name__ == "__main__":
    folder = data_path("trials")
    folder.mkdir(exist_ok=True)
    for name, make in (("synthetic_circle_35_port.csv", circle_record),
                       ("synthetic_zigzag_10_10.csv", zigzag_record)):
        record, header, _ = make()
        write(folder / name, record, header)
        print("wrote", folder / name, len(record), "rows")
