"""maneuverlib: the library behind the ship-maneuverability notebook course.

From a falling ball (Exercises 1-2) to the nonlinear ABS model of a VLCC and the IMO trials.
Units: SI and radians inside; names at the boundary carry the unit (``speed_kn``, ``rudder_deg``).
Positive rudder turns the ship to port. The model is described in docs/model.md of the course's
repository (and of the student hand-out), not in this package; the data ship with the package:
``data_path('vlcc.toml')``, ``data_path('trials', NAME)``.

Subpackages: ``maneuverlib.teach`` (self-checks, explorers) and ``maneuverlib.course`` (student
edition, report, synthetic records).
"""
from ._version import __version__ as __version__  # one place: maneuverlib/_version.py
from .abs_model import ModelValidityError, accelerations, hull_forces, hull_forces_prime, prepare
from .balls import drop, throw
from .criteria import imo_criteria, judge
from .datafiles import data_path
from .maneuvers import (
                        circle_test,
                        crash_stop_test,
                        initial_turning_test,
                        neutral_rudder,
                        straight_run,
                        zigzag_test,
)
from .results import TrialResult
from .ship import default_ship, load_ship, modified
from .stability_trials import pullout_test, reverse_spiral_test, spiral_test
from .steady_turn import steady_turn_curve
from .units import DEFAULT_RUDDER_RATE_DEG_S, KNOT_M_S, MAX_RUDDER_DEG, knots_to_m_s, m_s_to_knots

__all__ = [
    "DEFAULT_RUDDER_RATE_DEG_S", "KNOT_M_S", "MAX_RUDDER_DEG", "ModelValidityError", "TrialResult",
    "accelerations", "circle_test", "crash_stop_test", "data_path", "default_ship", "drop",
    "hull_forces", "hull_forces_prime", "imo_criteria", "initial_turning_test", "judge",
    "knots_to_m_s", "load_ship", "m_s_to_knots", "modified", "neutral_rudder", "prepare",
    "pullout_test", "reverse_spiral_test", "spiral_test", "steady_turn_curve", "straight_run", "throw",
    "zigzag_test",
]
