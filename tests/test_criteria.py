"""The IMO criteria (docs/model.md §9)."""
import pytest

from maneuverlib import criteria, imo_criteria


@pytest.mark.parametrize("l_over_v, first, second", [(5, 10, 25), (10, 10, 25), (20, 15, 32.5),
                                                      (29.9, 19.95, 39.925), (30, 20, 40), (45, 20, 40)])
def test_overshoot_limits_follow_l_over_v(l_over_v, first, second):
    assert criteria.first_overshoot_limit_deg(l_over_v) == pytest.approx(first)
    assert criteria.second_overshoot_limit_deg(l_over_v) == pytest.approx(second)


def test_vlcc_passes_every_criterion_and_the_table_is_complete():
    assessment = imo_criteria()
    table, results = assessment.table, assessment.trials
    assert assessment.passed and all(c.passed for c in assessment.criteria)
    assert list(table.index) == [
        "turning: advance", "turning: tactical diameter", "initial turning: track to 10 deg heading change",
        "yaw checking: 10/10 first overshoot", "yaw checking: 10/10 second overshoot",
        "yaw checking: 20/20 first overshoot", "stopping: track reach"]
    assert (table["result"] == "pass").all()
    assert table.loc["yaw checking: 10/10 first overshoot", "limit"] == 20.0   # L/V = 45 s >= 30 s
    assert table.loc["yaw checking: 10/10 second overshoot", "limit"] == 40.0
    assert table.loc["turning: advance", "limit"] == 4.5
    assert table.loc["turning: tactical diameter", "value"] == pytest.approx(
        results["circle_starboard"].metrics["tactical_diameter_m"] / 349.87)


def test_a_failing_value_is_reported_as_fail():
    found = criteria.judge(100.0, 5.0, circle={"advance_m": 460.0, "tactical_diameter_m": 400.0})
    table = criteria.criteria_table(found)
    assert table.loc["turning: advance", "result"] == "FAIL"
    assert table.loc["turning: tactical diameter", "result"] == "pass"
