"""Synthetic full-scale trial records for Assignment M1, made from the simulator.

No real record can be shipped with the course, so the samples in data/trials/ are simulated
trials with realistic imperfections added: GNSS position noise, heading noise, a heading that
wraps through 360 deg, a short dropout, and a constant rudder-sensor offset. They are labelled
SYNTHETIC in the files. ``scripts/make_synthetic_trials.py`` writes them.
"""
import math

import numpy as np
import pandas as pd

from ..maneuvers import circle_test, zigzag_test
from ..records import to_lat_lon
from ..units import m_s_to_knots

HEADER = ("# SYNTHETIC trial record made by the course's simulator (maneuverlib.synthetic), not a "
          "measurement.\n# {what}\n# Imperfections added: GNSS noise sigma {gnss} m, heading noise "
          "sigma {hdg} deg, rudder offset {offset:+} deg, a {drop} s dropout after t = {drop_at} s, "
          "heading wrapped to [0, 360).\n")


def _with_approach(series, approach_s):
    """Return series with a straight approach of approach_s seconds prepended (rudder amidships)."""
    first = series.iloc[0]
    t = np.arange(-approach_s, 0.0, 1.0)
    u = first["u_m_s"]
    approach = pd.DataFrame({"x0_m": u * t, "y0_m": 0.0, "heading_deg": 0.0, "rudder_deg": 0.0,
                             "speed_m_s": u}, index=pd.Index(t, name="t_s"))
    both = pd.concat([approach, series[approach.columns]])
    both.index = both.index + approach_s
    return both


def make_record(series, heading0_deg, seed, gnss_sigma_m=1.5, heading_sigma_deg=0.3,
                rudder_offset_deg=0.5, dropout=(300, 4), lat_lon_origin=None):
    """Return a noisy record DataFrame from a simulated series, rotated to start at heading0_deg."""
    rng = np.random.default_rng(seed)
    rot = math.radians(heading0_deg)
    north = series["x0_m"] * math.cos(rot) - series["y0_m"] * math.sin(rot)
    east = series["x0_m"] * math.sin(rot) + series["y0_m"] * math.cos(rot)
    n = len(series)
    north = north + rng.normal(0, gnss_sigma_m, n)
    east = east + rng.normal(0, gnss_sigma_m, n)
    heading = np.mod(series["heading_deg"] + heading0_deg + rng.normal(0, heading_sigma_deg, n), 360.0)
    rudder = series["rudder_deg"] + rudder_offset_deg + rng.normal(0, 0.1, n)
    record = pd.DataFrame({"time_s": series.index.to_numpy()})
    if lat_lon_origin is None:
        record["north_m"], record["east_m"] = north.to_numpy(), east.to_numpy()
    else:
        lat, lon = to_lat_lon(north.to_numpy(), east.to_numpy(), *lat_lon_origin)
        record["lat_deg"], record["lon_deg"] = lat, lon
    record["heading_deg"] = heading.to_numpy()
    record["rudder_deg"] = rudder.to_numpy()
    record["speed_kn"] = m_s_to_knots(series["speed_m_s"]).to_numpy()
    start, length = dropout
    keep = ~((record["time_s"] > start) & (record["time_s"] <= start + length))
    return record[keep].reset_index(drop=True)


def circle_record(seed=1):
    """Return (record DataFrame, header text, clean metrics) of a synthetic 35 deg port circle."""
    trial = circle_test(rudder_deg=35, execute_s=60, duration_s=900, sample_s=1.0)
    record = make_record(trial.series, heading0_deg=20.0, seed=seed, lat_lon_origin=(57.70, 11.90))
    what = ("35 deg port turning circle at 15 kn, rudder executed at t = 60 s, approach heading 20 deg; "
            "GNSS latitude/longitude.")
    header = HEADER.format(what=what, gnss=1.5, hdg=0.3, offset=0.5, drop=4, drop_at=300)
    return record, header, trial.metrics


def zigzag_record(seed=2):
    """Return (record DataFrame, header text, clean metrics) of a synthetic 10/10 zig-zag."""
    trial = zigzag_test(rudder_deg=10, heading_deg=10, reversals=4, sample_s=1.0)
    series = _with_approach(trial.series, 30.0)
    record = make_record(series, heading0_deg=350.0, seed=seed)
    what = ("10/10 zig-zag at 15 kn (first rudder to port), rudder executed at t = 30 s after a straight "
            "approach, approach heading 350 deg; local north/east metres.")
    header = HEADER.format(what=what, gnss=1.5, hdg=0.3, offset=0.5, drop=4, drop_at=300)
    return record, header, trial.metrics


def write(path, record, header):
    """Write a record with its header comment lines to a CSV file."""
    with open(path, "w") as handle:
        handle.write(header)
        record.to_csv(handle, index=False, float_format="%.8f")
