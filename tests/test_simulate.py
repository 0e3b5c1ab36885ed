"""Integration in phases (maneuverlib.simulate): events, the gear's ramp, validity, dense output."""
import math

import numpy as np
import pytest

from maneuverlib import KNOT_M_S, ModelValidityError, circle_test, load_ship, prepare
from maneuverlib.rudder import SteeringGear
from maneuverlib.simulate import Crossing, Phase, Trajectory, run_phase

SHIP = load_ship()
UC = 15 * KNOT_M_S


def straight_state():
    return np.array([UC, 0, 0, 0, 0, 0, 0.0])


def test_a_simulation_that_reaches_u_zero_stops_with_a_validity_error():
    with pytest.raises(ModelValidityError, match="u > 0"):
        run_phase(prepare(SHIP), Trajectory(), 0.0, straight_state(), Phase(7200.0, -UC, 0.0, SteeringGear(None)))


def test_end_at_rest_ends_the_phase_where_u_reaches_the_limit():
    trajectory = Trajectory()
    phase = Phase(7200.0, -UC, 0.0, SteeringGear(None), end_at_rest=True, max_step=0.5)
    t, state, stopped = run_phase(prepare(SHIP), trajectory, 0.0, straight_state(), phase)
    assert stopped and state[0] == pytest.approx(0.01, abs=1e-9) and 100 < t < 7200


def test_the_gear_ramps_at_its_rate_and_stops_exactly_at_the_command():
    trajectory = Trajectory()
    command = math.radians(20.0)
    run_phase(prepare(SHIP), trajectory, 0.0, straight_state(), Phase(30.0, UC, command, SteeringGear(2.0)))
    # 20 deg at 2 deg/s: 10 deg after 5 s, exactly 20 deg from 10 s on.
    assert math.degrees(trajectory.state_at(5.0)[6]) == pytest.approx(10.0, abs=1e-9)
    assert math.degrees(trajectory.state_at(10.0)[6]) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(trajectory.state_at(25.0)[6]) == 20.0


def test_a_straight_run_at_self_propulsion_sails_u_times_t():
    # With the single-screw constants off the ship at u = u_c stays exactly on its course.
    from maneuverlib import modified
    ship = modified(SHIP, scale={"single_screw": 0.0})
    trajectory = Trajectory()
    t, state, _ = run_phase(prepare(ship), trajectory, 0.0, straight_state(),
                            Phase(100.0, UC, 0.0, SteeringGear(None)))
    assert state[3] == pytest.approx(100.0 * UC, rel=1e-9) and abs(state[4]) < 1e-9
    assert trajectory.track_length_m() == pytest.approx(100.0 * UC, rel=1e-9)


def test_watched_crossings_are_located_by_events_not_samples():
    trajectory = Trajectory()
    target = -math.radians(30.0)
    watch = (Crossing("turned_30", lambda t, y: y[5] - target),)
    run_phase(prepare(SHIP), trajectory, 0.0, straight_state(),
              Phase(600.0, UC, math.radians(35), SteeringGear(None), watch=watch))
    t30, state = trajectory.first("turned_30")
    assert math.degrees(state[5]) == pytest.approx(-30.0, abs=1e-8)
    assert trajectory.first("never") is None


def test_the_frame_samples_on_the_grid_and_ends_at_the_last_instant():
    frame = circle_test(sample_s=7.0, duration_s=601.0).series
    assert frame.index[0] == 0.0 and frame.index[-1] == pytest.approx(601.0)
    assert np.allclose(np.diff(frame.index[:-1]), 7.0)
