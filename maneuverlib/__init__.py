"""maneuverlib: the library behind the ship-maneuverability notebook course.

From a falling ball (Exercises 1-2) to the nonlinear ABS model of a VLCC and the IMO trials.
Units: SI and radians inside; names at the boundary carry the unit (``speed_kn``, ``rudder_deg``).
Positive rudder turns the ship to port. The model is described in docs/model.md of the course's
repository (and of the student hand-out), not in this package; the data ship with the package:
``data_path('vlcc.toml')``, ``data_path('trials', NAME)``.

``__all__`` is what a user of the course needs: the ship, the trials and their results, the
steady-turn curve, the record evaluation, the IMO criteria and the errors. Every refusal of bad
input raises :class:`InputError` (a ``ValueError``); :class:`RecordError` (a record that cannot be
evaluated) and :class:`ModelValidityError` (a state outside the model, u <= 0) are kinds of it.
The modules stay importable for more (``maneuverlib.linear``, ``maneuverlib.records``, ...).

Subpackages: ``maneuverlib.teach`` (self-checks, explorers; the ``lab`` extra) and
``maneuverlib.course`` (student edition, report, website; the ``course`` extra).
"""
from ._version import __version__ as __version__  # one place: maneuverlib/_version.py
from .abs_model import ModelValidityError, accelerations, hull_forces, prepare
from .balls import drop, throw
from .criteria import IMOAssessment, criteria_table, imo_criteria, judge
from .datafiles import data_path
from .linear import eigenvalues, nomoto, stability_index
from .maneuvers import (
                        NeutralRudder,
                        circle_test,
                        crash_stop_test,
                        initial_turning_test,
                        neutral_rudder,
                        straight_run,
                        zigzag_test,
)
from .records import Record, RecordError, RecordEvaluation, evaluate, fit_nomoto, read_record
from .results import Mark, TrialResult
from .ship import Ship, default_ship, load_ship, modified
from .stability_trials import is_steady, pullout_test, reverse_spiral_test, spiral_test
from .steady_turn import SteadyTurnCurve, steady_turn_curve
from .units import DEFAULT_RUDDER_RATE_DEG_S, KNOT_M_S, MAX_RUDDER_DEG, knots_to_m_s, m_s_to_knots
from .validate import InputError

__all__ = [
    # the ship
    "Ship", "default_ship", "load_ship", "modified", "data_path",
    # the trials and what they return
    "TrialResult", "Mark", "straight_run", "circle_test", "zigzag_test", "initial_turning_test",
    "crash_stop_test", "neutral_rudder", "NeutralRudder", "spiral_test", "reverse_spiral_test",
    "pullout_test", "is_steady",
    # the steady turns and the linear model
    "SteadyTurnCurve", "steady_turn_curve", "stability_index", "eigenvalues", "nomoto",
    # the model itself (Exercises 3-5 call it directly)
    "prepare", "hull_forces", "accelerations",
    # the IMO criteria
    "IMOAssessment", "imo_criteria", "judge", "criteria_table",
    # measured records (Assignment M1)
    "Record", "RecordEvaluation", "read_record", "evaluate", "fit_nomoto",
    # the balls (Exercises 1-2)
    "drop", "throw",
    # units
    "KNOT_M_S", "DEFAULT_RUDDER_RATE_DEG_S", "MAX_RUDDER_DEG", "knots_to_m_s", "m_s_to_knots",
    # the errors
    "InputError", "RecordError", "ModelValidityError",
]
