"""Exercise 5: "turn some derivatives off" - compare variants of a ship in the standard trials.

A variant is a name and the arguments of :func:`maneuverlib.ship.modified` (``scale`` and/or
``values``). Every variant runs the 35 deg port turning circle and the 10/10 zig-zag.
"""
from collections.abc import Callable, Sequence
from typing import Any

import pandas as pd

from .maneuvers import circle_test, zigzag_test
from .results import TrialResult
from .ship import DERIVATIVE_NAMES, Ship, modified, ship_or_default

# The key numbers of each trial that a comparison table shows.
TRIAL_METRICS = ("advance_L", "tactical_diameter_L", "steady_speed_ratio", "overshoot_1_deg",
                 "overshoot_2_deg")


def default_variants(ship: Ship) -> list[tuple[str, dict[str, Any], str]]:
    """Return the course's list of (name, modified() kwargs, what it shows) for the comparison."""
    d = ship.derivatives
    return [
        ("default", {}, "the ship as listed in the guide"),
        ("no propeller-loading terms", {"scale": {"propeller_loading": 0.0}},
         "the terms with (eta - 1): how the forces change as the ship slows in the turn"),
        ("no single-screw constants", {"scale": {"single_screw": 0.0}},
         "Ys, Ysn, Ns, Nsn: the port/starboard asymmetry of a single propeller"),
        ("Ndn = Nd", {"values": {"Ndn": d.Nd}},
         "a rudder moment that grows with propeller loading, like the rudder's side force"),
        ("nonlinear hull terms x 0.5", {"scale": {"nonlinear_hull": 0.5}},
         "halved cross-flow drag: what limits the yaw rate in a hard turn"),
        ("no Xvr (surge from sway x yaw)", {"scale": {"Xvr": 0.0}},
         "Xvr v'r' is the hydrodynamic part of the speed loss in a turn"),
        ("mass + 10 %", {"scale": {"m_prime": 1.1, "Iz_prime": 1.1}},
         "a heavier ship (mass and inertia) with the same hull forces"),
        ("Nr x 1.3 (more yaw damping)", {"scale": {"Nr": 1.3}},
         "more yaw damping: C becomes less negative, the ship closer to stable"),
    ]


def trial_metrics(ship: Ship, circle: TrialResult | None = None, zigzag: TrialResult | None = None) -> dict[str, float]:
    """Return the comparison metrics of a ship: 35 deg port circle and 10/10 zig-zag (2 reversals).

    ``circle`` and ``zigzag`` are those trials' results for the ship, if they have been run already.
    """
    turn = (circle if circle is not None else circle_test(ship)).metrics
    zz = (zigzag if zigzag is not None else zigzag_test(ship, reversals=2)).metrics
    L = ship.L_m
    return {"advance_L": turn["advance_m"] / L, "tactical_diameter_L": turn["tactical_diameter_m"] / L,
            "steady_speed_ratio": turn["steady_speed_ratio"],
            "overshoot_1_deg": zz["overshoots_deg"][0], "overshoot_2_deg": zz["overshoots_deg"][1]}


def compare_variants(variants: Sequence[tuple[str, dict[str, Any], str]], ship: Ship | None = None,
                     progress: Callable[[int, int], object] | None = None,
                     trials: dict[str, tuple[TrialResult, TrialResult]] | None = None) -> pd.DataFrame:
    """Return a DataFrame: one row per variant with its metrics and percent change from the first.

    A variant whose trial leaves the model's validity gets NaN metrics and the reason in ``note``.
    ``progress(k, n)`` is called after each variant (for a progress bar). If ``trials`` is a dict,
    it receives name -> (circle result, zig-zag result) of every variant that ran (for plots).
    """
    ship = ship_or_default(ship)
    rows = []
    for k, (name, changes, meaning) in enumerate(variants):
        row: dict[str, Any] = {"variant": name, "what it shows": meaning, "note": ""}
        try:
            variant = modified(ship, **changes)
            circle, zigzag = circle_test(variant), zigzag_test(variant, reversals=2)
            row.update(trial_metrics(variant, circle, zigzag))
            if trials is not None:
                trials[name] = (circle, zigzag)
        except (ValueError, RuntimeError) as error:  # ModelValidityError is a ValueError
            row.update({key: float("nan") for key in TRIAL_METRICS})
            row["note"] = str(error)
        rows.append(row)
        if progress:
            progress(k + 1, len(variants))
    table = pd.DataFrame(rows).set_index("variant")
    base = table.iloc[0]
    for key in TRIAL_METRICS:
        table[f"{key} change %"] = 100 * (table[key] / base[key] - 1)
    return table


def sensitivity(ship: Ship | None = None, names: Sequence[str] = DERIVATIVE_NAMES, step: float = 0.1,
                progress: Callable[[int, int], object] | None = None) -> pd.DataFrame:
    """Return a DataFrame of percent changes of tactical diameter and first 10/10 overshoot when
    each named derivative is scaled by (1 + step) and (1 - step). Zero-valued derivatives are skipped.
    """
    ship = ship_or_default(ship)
    base = trial_metrics(ship)
    active = [n for n in names if getattr(ship.derivatives, n) != 0.0]
    rows, total = [], 2 * len(active)
    for k, name in enumerate(active):
        row: dict[str, Any] = {"derivative": name}
        for sign, label in ((1, "+"), (-1, "-")):
            try:
                m = trial_metrics(modified(ship, scale={name: 1 + sign * step}))
                row[f"tactical_diameter {label}10 %"] = 100 * (
                    m["tactical_diameter_L"] / base["tactical_diameter_L"] - 1)
                row[f"overshoot_1 {label}10 %"] = 100 * (m["overshoot_1_deg"] / base["overshoot_1_deg"] - 1)
            except (ValueError, RuntimeError):
                row[f"tactical_diameter {label}10 %"] = row[f"overshoot_1 {label}10 %"] = float("nan")
            if progress:
                progress(2 * k + (2 if sign < 0 else 1), total)
        rows.append(row)
    table = pd.DataFrame(rows).set_index("derivative")
    table["influence"] = table.abs().max(axis=1)
    return table.sort_values("influence", ascending=False)
