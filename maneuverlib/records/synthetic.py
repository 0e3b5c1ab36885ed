"""Synthetic full-scale trial records for Assignment M1, made from the simulator.

No real record can be shipped with the course, so the samples in data/trials/ are simulated
trials with realistic imperfections added: GNSS position noise, heading noise, a heading that
wraps through 360 deg, a short dropout, and a constant rudder-sensor offset. They are labelled
SYNTHETIC in the files. ``scripts/make_synthetic_trials.py`` writes them.
"""
import math
import os
from typing import Any

import numpy as np
import pandas as pd

from ..maneuvers import circle_test, zigzag_test
from ..units import m_s_to_knots
from .geodesy import to_lat_lon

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


def make_record(series: pd.DataFrame, heading0_deg: float, seed: int, gnss_sigma_m: float = 1.5,
                heading_sigma_deg: float = 0.3,
                rudder_offset_deg: float = 0.5, dropout: tuple[int, int] = (300, 4),
                lat_lon_origin: tuple[float, float] | None = None) -> pd.DataFrame:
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
    record["speed_kn"] = np.asarray(m_s_to_knots(series["speed_m_s"]), dtype=float)
    start, length = dropout
    keep = ~((record["time_s"] > start) & (record["time_s"] <= start + length))
    return record[keep].reset_index(drop=True)


def circle_record(seed: int = 1) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record DataFrame, header text, clean metrics) of a synthetic 35 deg port circle."""
    trial = circle_test(rudder_deg=35, execute_s=60, duration_s=900, sample_s=1.0)
    record = make_record(trial.series, heading0_deg=20.0, seed=seed, lat_lon_origin=(57.70, 11.90))
    what = ("35 deg port turning circle at 15 kn, rudder executed at t = 60 s, approach heading 20 deg; "
            "GNSS latitude/longitude.")
    header = HEADER.format(what=what, gnss=1.5, hdg=0.3, offset=0.5, drop=4, drop_at=300)
    return record, header, {**trial.metrics, "execute_s": 60.0}


def zigzag_record(seed: int = 2) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record DataFrame, header text, clean metrics) of a synthetic 10/10 zig-zag."""
    trial = zigzag_test(rudder_deg=10, heading_deg=10, reversals=4, sample_s=1.0)
    series = _with_approach(trial.series, 30.0)
    record = make_record(series, heading0_deg=350.0, seed=seed)
    what = ("10/10 zig-zag at 15 kn (first rudder to port), rudder executed at t = 30 s after a straight "
            "approach, approach heading 350 deg; local north/east metres.")
    header = HEADER.format(what=what, gnss=1.5, hdg=0.3, offset=0.5, drop=4, drop_at=300)
    return record, header, {**trial.metrics, "execute_s": 30.0}


def write(path: str | os.PathLike[str], record: pd.DataFrame, header: str) -> None:
    """Write a record with its header comment lines to a CSV file."""
    with open(path, "w") as handle:
        handle.write(header)
        record.to_csv(handle, index=False, float_format="%.8f")


# --------------------------------------------------------------------------------------------
# Realistic records: helm corrections, a step rudder, heading drift, a Froude-scaled model.

MODEL_L_M = 3.5         # the free-running model of the VLCC
MODEL_RATE_HZ = 10.0

REALISTIC_HEADER = ("# SYNTHETIC trial record made by the course's simulator (maneuverlib.synthetic), not a "
                    "measurement.\n# {what}\n# Imperfections added: {imperfections}\n")


def _smoothstep(x):
    """Return 0 below x = 0, 1 above x = 1 and a smooth cubic ramp between."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def _approach(t, execute_s, u_m_s, rng, helm_gain=2.5, wander_deg=1.2, drift_deg=0.0, time_scale=1.0):
    """Return (heading_deg, rudder_deg, x0_m, y0_m) of an approach sampled at t (< execute_s), relative
    to the execute point and heading: a heading that wanders (and drifts slowly from wind), a
    helmsman's corrections against it (up to +-5 deg), all settled 20 s before the execute."""
    before = (execute_s - t) / time_scale
    taper = _smoothstep((before - 20.0) / 40.0)
    phases = rng.uniform(0, 2 * math.pi, 3)
    periods = rng.uniform(50.0, 140.0, 3)
    wander = sum(wander_deg / (k + 1) * np.sin(2 * math.pi * t / time_scale / p + f)
                 for k, (p, f) in enumerate(zip(periods, phases)))
    drift = drift_deg * before / max(before.max(), 1.0)
    heading = taper * (wander + drift)
    # The helmsman answers the heading error a few seconds late, in half-degree steps.
    lag = np.interp(t - 4.0 * time_scale, t, heading)
    rudder = np.clip(np.round(2 * helm_gain * lag) / 2, -5.0, 5.0) * taper
    # positions: integrate back from the execute point along the approach heading
    psi = np.radians(heading)
    dt = np.diff(np.append(t, execute_s))
    x = -np.cumsum((u_m_s * np.cos(psi) * dt)[::-1])[::-1]
    y = -np.cumsum((u_m_s * np.sin(psi) * dt)[::-1])[::-1]
    return heading, rudder, x, y


def _with_realistic_approach(series, execute_s, approach_s, rng, sample_s, mirror=False, **approach):
    """Return a series (starting at 0 with the execute at approach_s) of a trial that executes at
    its t = execute_s, with a realistic approach of approach_s seconds in place of its straight run."""
    s = series[["x0_m", "y0_m", "heading_deg", "rudder_deg", "speed_m_s"]].copy()
    s = s[s.index >= execute_s]
    s.index = s.index - execute_s + approach_s
    at = s.iloc[0]
    s[["x0_m", "y0_m"]] -= at[["x0_m", "y0_m"]].to_numpy()
    t = np.arange(0.0, approach_s - 1e-9, sample_s)
    heading, rudder, x, y = _approach(t, approach_s, float(at["speed_m_s"]), rng, **approach)
    head = pd.DataFrame({"x0_m": x, "y0_m": y, "heading_deg": heading + at["heading_deg"],
                         "rudder_deg": rudder, "speed_m_s": at["speed_m_s"]}, index=pd.Index(t, name="t_s"))
    both = pd.concat([head, s])
    if mirror:  # the same trial to the other side: east, heading and rudder change sign
        both[["y0_m", "heading_deg", "rudder_deg"]] *= -1
    return both


def _froude(series, scale):
    """Return a full-scale series Froude-scaled to a model scale lambda: lengths / lambda,
    times and speeds / sqrt(lambda), angles unchanged."""
    s = series.copy()
    s.index = s.index / math.sqrt(scale)
    s[["x0_m", "y0_m"]] /= scale
    s["speed_m_s"] /= math.sqrt(scale)
    return s


def _scaled_truth(metrics, scale):
    """Return simulator metrics Froude-scaled: *_m by lambda, *_s by sqrt(lambda), angles unchanged."""
    root = math.sqrt(scale)

    def one(key, value):
        if isinstance(value, list):
            return [one(key, v) for v in value]
        if key.endswith("_m"):
            return value / scale
        if key.endswith("_s"):
            return value / root
        return value
    return {k: one(k, v) for k, v in metrics.items()}


def _imperfections(gnss, hdg, rudder_sigma, offset, dropout, unit="m"):
    """Return the header's list of imperfections."""
    return (f"position noise sigma {gnss} {unit}, heading noise sigma {hdg} deg, rudder noise sigma "
            f"{rudder_sigma} deg, rudder offset {offset:+} deg, a {dropout[1]:g} s dropout after "
            f"t = {dropout[0]:g} s, heading wrapped to [0, 360).")


def _noisy(series, heading0_deg, seed, gnss, hdg, rudder_sigma, offset, dropout, lat_lon_origin=None):
    """Return a noisy record DataFrame (see make_record) with a rudder noise of rudder_sigma."""
    record = make_record(series, heading0_deg, seed, gnss_sigma_m=gnss, heading_sigma_deg=hdg,
                         rudder_offset_deg=offset, dropout=dropout, lat_lon_origin=lat_lon_origin)
    rng = np.random.default_rng(seed + 1000)
    record["rudder_deg"] += rng.normal(0, max(rudder_sigma - 0.1, 0.0), len(record))
    return record


def circle_helm_record(seed: int = 3) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record, header, true metrics) of a 35 deg starboard circle after an approach of
    300 s with helm corrections; GNSS at 1 Hz, execute at t = 300 s."""
    trial = circle_test(rudder_deg=-35, execute_s=60, duration_s=900, sample_s=1.0)
    series = _with_realistic_approach(trial.series, 60.0, 300.0, np.random.default_rng(seed), 1.0)
    noise = dict(gnss=1.5, hdg=0.3, rudder_sigma=0.2, offset=-0.4, dropout=(500, 3))
    record = _noisy(series, 75.0, seed, lat_lon_origin=(57.60, 11.70), **noise)
    header = REALISTIC_HEADER.format(
        what="35 deg starboard turning circle at 15 kn, rudder executed at t = 300 s after an approach with "
             "helm corrections of up to 5 deg; approach heading 75 deg; GNSS latitude/longitude, 1 Hz.",
        imperfections=_imperfections(**noise))
    return record, header, {**trial.metrics, "execute_s": 300.0}


def circle_step_record(seed: int = 4) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record, header, true metrics) of a 35 deg port circle with a step rudder (the
    whole angle between two samples) at t = 60.4 s; local metres at 1 Hz."""
    trial = circle_test(rudder_deg=35, execute_s=60.4, rate_deg_s=None, duration_s=900, sample_s=0.2)
    series = trial.series.iloc[::5]  # 1 Hz, samples on whole seconds
    noise = dict(gnss=1.0, hdg=0.2, rudder_sigma=0.1, offset=0.3, dropout=(400, 2))
    record = _noisy(series, 200.0, seed, **noise)
    header = REALISTIC_HEADER.format(
        what="35 deg port turning circle at 15 kn with a step rudder (instantaneous) at t = 60.4 s; approach "
             "heading 200 deg; local north/east metres, 1 Hz.", imperfections=_imperfections(**noise))
    return record, header, {**trial.metrics, "execute_s": 60.4}


def zigzag_drift_record(seed: int = 5) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record, header, true metrics) of a 10/10 zig-zag with the first rudder to starboard
    (the port zig-zag mirrored) after an approach of 240 s with a slow heading drift from wind and
    helm corrections; GNSS at 1 Hz, execute at t = 240 s."""
    trial = zigzag_test(rudder_deg=10, heading_deg=10, reversals=4, sample_s=1.0)
    series = _with_realistic_approach(trial.series, 0.0, 240.0, np.random.default_rng(seed), 1.0,
                                      mirror=True, drift_deg=4.0)
    noise = dict(gnss=1.5, hdg=0.3, rudder_sigma=0.2, offset=0.5, dropout=(700, 4))
    record = _noisy(series, 130.0, seed, lat_lon_origin=(57.65, 11.80), **noise)
    header = REALISTIC_HEADER.format(
        what="10/10 zig-zag at 15 kn, first rudder to STARBOARD (the simulated port zig-zag mirrored), "
             "executed at t = 240 s after an approach with a slow heading drift from wind (4 deg) and helm "
             "corrections; approach heading 130 deg; GNSS latitude/longitude, 1 Hz.",
        imperfections=_imperfections(**noise))
    return record, header, {**trial.metrics, "execute_s": 240.0}


def model_scale(ship_L_m: float | None = None) -> float:
    """Return lambda, the Froude scale of the VLCC's free-running model (MODEL_L_M long)."""
    from ..ship import default_ship
    return (default_ship().L_m if ship_L_m is None else ship_L_m) / MODEL_L_M


def _model_sample_s(scale):
    """Return the full-scale sample interval (s) that becomes MODEL_RATE_HZ at model scale."""
    return math.sqrt(scale) / MODEL_RATE_HZ


def _model_record(trial, execute_s, heading0_deg, seed, noise, maneuver):
    """Return (record, header, true metrics at model scale) of a full-scale trial executed at
    execute_s, given a helm-corrected approach of 200 s, Froude-scaled to the 3.5 m model at 10 Hz."""
    scale = model_scale()
    root = math.sqrt(scale)
    dt = _model_sample_s(scale)
    series = _froude(_with_realistic_approach(trial.series, execute_s, 200.0, np.random.default_rng(seed), dt),
                     scale)
    record = _noisy(series, heading0_deg, seed, **noise)
    header = REALISTIC_HEADER.format(
        what=f"{maneuver} of a {MODEL_L_M} m model of the VLCC (Froude scale 1:{scale:.2f}) at "
             f"{15 / root:.2f} kn, rudder executed at t = {200 / root:.4f} s after helm corrections; approach "
             f"heading {heading0_deg:g} deg; tank coordinates north/east in metres, 10 Hz.",
        imperfections=_imperfections(**noise))
    return record, header, {**_scaled_truth(trial.metrics, scale), "execute_s": 200.0 / root}


def model_circle_record(seed: int = 6) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record, header, true metrics at model scale) of the 35 deg port circle of the VLCC's
    3.5 m model: Froude-scaled, 10 Hz, helm corrections before the execute, local metres."""
    trial = circle_test(rudder_deg=35, execute_s=60, duration_s=900, sample_s=_model_sample_s(model_scale()))
    noise = dict(gnss=0.005, hdg=0.3, rudder_sigma=0.2, offset=0.3, dropout=(40, 0.3))
    return _model_record(trial, 60.0, 10.0, seed, noise, "35 deg port turning circle")


def model_zigzag_record(seed: int = 7) -> tuple[pd.DataFrame, str, dict[str, Any]]:
    """Return (record, header, true metrics at model scale) of the 10/10 zig-zag of the VLCC's
    3.5 m model: Froude-scaled, 10 Hz, helm corrections before the execute, local metres."""
    trial = zigzag_test(rudder_deg=10, heading_deg=10, reversals=4, sample_s=_model_sample_s(model_scale()))
    noise = dict(gnss=0.005, hdg=0.3, rudder_sigma=0.2, offset=-0.3, dropout=(60, 0.3))
    return _model_record(trial, 0.0, 300.0, seed, noise, "10/10 zig-zag (first rudder to port)")


# name of the shipped file -> the function that makes it
SHIPPED = {
    "synthetic_circle_35_port.csv": circle_record,
    "synthetic_zigzag_10_10.csv": zigzag_record,
    "synthetic_circle_35_starboard_helm.csv": circle_helm_record,
    "synthetic_circle_35_port_step.csv": circle_step_record,
    "synthetic_zigzag_10_10_starboard_drift.csv": zigzag_drift_record,
    "synthetic_model_circle_35_port.csv": model_circle_record,
    "synthetic_model_zigzag_10_10.csv": model_zigzag_record,
}
