"""Records that tell the truth or refuse (issue 24): the check heading from the held rudder, a given
execute checked against the rudder trace, a rudder cleaned without blending its levels at any
sample rate, the execute's placement reported, and every odd input refused in one line."""
import json
import os

import numpy as np
import pandas as pd
import pytest
from helpers import resampled_record

from maneuverlib import cli, records, zigzag_test
from maneuverlib.datafiles import data_dir
from maneuverlib.records import cleaning, synthetic
from maneuverlib.validate import InputError

TRIALS = data_dir() / "trials"
ZIGZAG_10 = TRIALS / "synthetic_zigzag_10_10.csv"  # executed at 30 s
CIRCLE = TRIALS / "synthetic_circle_35_port.csv"
EXECUTE_20_S = 44.0


@pytest.fixture(scope="module")
def zigzag_20():
    """(2 Hz record frame, true metrics) of a real-looking 20/20 zig-zag at 15 kn, executed at 44 s
    after a helm-corrected approach; the noise of the shipped records (GNSS 1.5 m, heading 0.3 deg,
    rudder 0.2 deg and an offset of +0.5 deg), a 3 s dropout."""
    trial = zigzag_test(rudder_deg=20, heading_deg=20, reversals=4, sample_s=0.5)
    series = synthetic._with_realistic_approach(trial.series, 0.0, EXECUTE_20_S, np.random.default_rng(11), 0.5)
    noise = dict(gnss=1.5, hdg=0.3, rudder_sigma=0.2, offset=0.5, dropout=(300, 3))
    return synthetic._noisy(series, 40.0, 11, **noise), trial.metrics


def _every(frame, k):
    return frame.iloc[::k].reset_index(drop=True)


# --- the check heading ---------------------------------------------------------------------------------

def test_check_heading_of_a_20_20_record_is_the_held_rudder_and_is_reported(zigzag_20):
    frame, truth = zigzag_20
    evaluation = records.evaluate(records.clean_record(_every(frame, 2), "zz20"), "zigzag", execute_s=EXECUTE_20_S)
    m = evaluation.metrics
    assert m["check_heading_deg"] == 20.0  # was 21: the smoothed rudder overshot at its steps
    assert m["rudder_held_deg"] == pytest.approx(20.0, abs=0.1)
    np.testing.assert_allclose(m["overshoots_deg"], truth["overshoots_deg"][:3], atol=0.3)  # was about 1 deg low
    assert any(note.startswith("check heading 20 deg (the rudder's held level, rounded; the rudder is held at ")
               for note in evaluation.notes)


def test_cli_prints_the_check_heading(capsys, tmp_path, zigzag_20):
    path = tmp_path / "zz20.csv"
    synthetic.write(path, _every(zigzag_20[0], 2), "# test record\n")
    assert cli.main(["evaluate", str(path), "--trial", "zigzag"]) == 0
    out = capsys.readouterr().out
    assert "check_heading_deg            20" in out and "note: check heading 20 deg" in out


# --- a given execute --------------------------------------------------------------------------------------

def test_a_given_execute_within_the_placement_changes_nothing_beyond_the_noise(zigzag_20):
    record = records.clean_record(_every(zigzag_20[0], 2), "zz20")
    detected = records.evaluate(record, "zigzag")
    assert detected.metrics["execute_s"] == pytest.approx(EXECUTE_20_S, abs=0.1)
    for given in (EXECUTE_20_S - 1.0, EXECUTE_20_S, EXECUTE_20_S + 2.0):  # the 20 deg ramp takes 8.6 s
        evaluation = records.evaluate(record, "zigzag", execute_s=given)
        assert evaluation.turn_side == "port" and evaluation.metrics["check_heading_deg"] == 20.0
        np.testing.assert_allclose(evaluation.metrics["overshoots_deg"], detected.metrics["overshoots_deg"],
                                   atol=0.1)  # the heading noise is 0.3 deg


def test_an_execute_given_2_s_late_that_contradicts_the_rudder_is_refused():
    record = records.read_record(ZIGZAG_10)
    with pytest.raises(records.RecordError) as caught:
        records.evaluate(record, "zigzag", execute_s=32.0)
    assert str(caught.value) == (
        f"{ZIGZAG_10}: execute_s = 32 s contradicts the rudder trace: by then the rudder has moved 46 % of the way "
        "to +10.5 deg; it starts to move at 29.96 s (start of the rudder ramp, placed within +-1.1 s); give that "
        "execute, or none")


def test_an_execute_given_before_the_rudder_moves_is_refused():
    with pytest.raises(records.RecordError, match=r"execute_s = 17 s contradicts the rudder trace: the rudder is "
                                                  r"still held at \+0\.5 deg then; it starts to move at 29\.96 s"):
        records.evaluate(records.read_record(ZIGZAG_10), "zigzag", execute_s=17.0)


# --- sample rates -----------------------------------------------------------------------------------------

def test_a_2_hz_record_places_the_execute_within_half_a_second(zigzag_20):
    native = records.evaluate(records.clean_record(zigzag_20[0], "2 Hz"), "zigzag")
    assert native.metrics["execute_s"] == pytest.approx(EXECUTE_20_S, abs=0.5)  # was 2.1 s early
    frame = pd.read_csv(ZIGZAG_10, comment="#")
    t = np.arange(frame.time_s.iloc[0], frame.time_s.iloc[-1], 0.5)  # the shipped 1 Hz record resampled to 2 Hz
    upsampled = resampled_record(frame, t)
    evaluation = records.evaluate(records.clean_record(upsampled, "10/10 at 2 Hz"), "zigzag")
    assert evaluation.metrics["execute_s"] == pytest.approx(30.0, abs=0.5)
    assert evaluation.metrics["check_heading_deg"] == 10.0


@pytest.mark.parametrize("dt_s", [0.1, 0.5, 1.0, 2.0])
def test_the_rudder_is_cleaned_without_blending_two_levels_at_any_rate(dt_s):
    t = np.arange(0.0, 600.0, dt_s)
    rudder = np.where(t < 100.3, 0.0, np.where(t < 300.3, 20.0, -20.0))  # steps between samples
    heading = np.cumsum(-0.05 * rudder) * dt_s
    psi = np.radians(heading)
    frame = pd.DataFrame({"time_s": t, "north_m": np.cumsum(7.7 * np.cos(psi)) * dt_s,
                          "east_m": np.cumsum(7.7 * np.sin(psi)) * dt_s, "heading_deg": heading, "rudder_deg": rudder})
    record = records.clean_record(frame, f"steps at {dt_s} s")
    assert np.array_equal(record.data["rudder_deg"].to_numpy(), record.data["raw_rudder_deg"].to_numpy())
    execute = records.detect_execute(record, "zigzag")
    assert execute.how == "mid-level of a rudder step" and abs(execute.t_s - 100.3) <= dt_s / 2


def test_below_the_rate_that_places_the_execute_within_1_s_the_answer_says_so(zigzag_20):
    slow = records.clean_record(_every(zigzag_20[0], 8), "0.25 Hz", max_gap_s=10)
    evaluation = records.evaluate(slow, "zigzag")
    assert evaluation.metrics["execute_uncertainty_s"] == 2.0
    assert ("at this sample rate the execute is placed only within +-2 s (more than 1 s): the times from it carry "
            "that uncertainty") in evaluation.notes
    fast = records.evaluate(records.clean_record(_every(zigzag_20[0], 2), "1 Hz"), "zigzag")
    assert fast.metrics["execute_uncertainty_s"] <= 0.5 and not any("placed only" in n for n in fast.notes)


# --- angles, lengths and other arguments ------------------------------------------------------------------

@pytest.mark.parametrize("angle", [0, -20])
def test_an_angle_of_0_or_below_is_refused(capsys, angle):
    with pytest.raises(InputError) as caught:
        records.evaluate(ZIGZAG_10, "zigzag", angle_deg=angle)
    assert str(caught.value) == (f"angle_deg must be more than 0 and at most 35 deg (the size of the angle; the side "
                                 f"is read from the record), got {angle}")
    with pytest.raises(SystemExit):
        cli.main(["evaluate", str(ZIGZAG_10), "--trial", "zigzag", f"--angle-deg={angle}"])
    assert capsys.readouterr().err.strip().endswith(
        f"error: argument --angle-deg: must be more than 0 and at most 35 deg (the side is read from the record), "
        f"got {float(angle)!r}")


@pytest.mark.parametrize("call, message", [
    (lambda: records.read_record(ZIGZAG_10, smooth_s=0), "smooth_s must be > 0, got 0"),
    (lambda: records.read_record(ZIGZAG_10, smooth_s=-5), "smooth_s must be > 0, got -5"),
    (lambda: records.read_record(ZIGZAG_10, smooth_s=float("nan")), "smooth_s must be a finite number, got nan"),
    (lambda: records.read_record(ZIGZAG_10, smooth_s=3),
     "smooth_s must be between 7 and 378.75 s (7 samples to a quarter of the record), got 3"),
    (lambda: records.evaluate(CIRCLE, "circle", execute_s="120"), "execute_s must be a finite number, got '120'"),
    (lambda: records.to_local_metres([91], [0]), "lat_deg[0] must be between -90 and 90 deg, got 91.0"),
    (lambda: records.to_local_metres([57, 58], [11]), "lat_deg and lon_deg must hold as many fixes, got 2 and 1"),
    (lambda: records.evaluate(CIRCLE, "circle", length_m=-3), "length_m must be between 0.1 and 1000 m, got -3"),
    (lambda: records.evaluate(CIRCLE, "spiral"), "trial must be 'circle' or 'zigzag', got 'spiral'"),
])
def test_record_functions_validate_their_arguments(call, message):
    with pytest.raises(ValueError) as caught:
        call()
    assert str(caught.value) == message


def test_a_given_smoothing_window_is_used_as_given():
    assert records.read_record(ZIGZAG_10, smooth_s=21.0).smooth_s == 21.0  # an odd number of 1 s samples


def test_fit_nomoto_refuses_a_circle_record_with_the_reason():
    circle = records.read_record(CIRCLE)
    message = (f"{CIRCLE}: a Nomoto fit needs a zig-zag, but after the execute the rudder goes from +0.5 to +35.9 deg "
               "and does not reverse (a turning circle?); a held rudder cannot tell K from T")
    for execute in (None, 60.0):
        with pytest.raises(records.RecordError) as caught:
            records.fit_nomoto(circle, execute_s=execute)
        assert str(caught.value) == message


# --- odd paths of a record, through the command line ------------------------------------------------------

def _evaluate_err(capsys, path, *extra):
    code = cli.main(["evaluate", str(path), "--trial", "zigzag", *extra])
    out = capsys.readouterr()
    return code, out.out, out.err.strip()


def _fifo(folder):
    os.mkfifo(folder / "pipe.csv")
    return folder / "pipe.csv"


def _loop(folder):
    (folder / "a.csv").symlink_to(folder / "b.csv")
    (folder / "b.csv").symlink_to(folder / "a.csv")
    return folder / "a.csv"


def _binary(folder):
    (folder / "bin.csv").write_bytes(b"time_s,heading_deg\n\x80\x81\x82")
    return folder / "bin.csv"


@pytest.mark.parametrize("make, problem", [
    (lambda d: d, "is a folder, not a file"),
    (_loop, "is a symlink loop (too many levels of symbolic links)"),
    (_fifo, "is a FIFO (named pipe), not a regular file"),
    (_binary, "is not UTF-8 text (byte 19 is 0x80); expected a CSV trial record (time_s, heading_deg, ...)"),
])
def test_an_odd_record_path_is_one_line(capsys, tmp_path, make, problem):
    path = make(tmp_path)
    code, out, err = _evaluate_err(capsys, path)
    assert code == 2 and out == ""
    assert err == f"python -m maneuverlib evaluate: error: trial record {path}: {problem}"


def test_an_oversized_record_is_refused_before_it_is_read(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(cleaning, "MAX_RECORD_BYTES", 1000)
    code, _, err = _evaluate_err(capsys, ZIGZAG_10)
    assert code == 2 and err == (f"python -m maneuverlib evaluate: error: trial record {ZIGZAG_10}: is "
                                 f"{ZIGZAG_10.stat().st_size:,} bytes, more than the 1,000 that a CSV trial record "
                                 "(time_s, heading_deg, ...) may have")


def test_a_record_with_a_byte_order_mark_reads_as_without(tmp_path):
    path = tmp_path / "bom.csv"
    path.write_bytes(b"\xef\xbb\xbf" + ZIGZAG_10.read_bytes())
    a = records.evaluate(path, "zigzag").metrics
    assert a == records.evaluate(ZIGZAG_10, "zigzag").metrics


def test_plot_in_a_missing_folder_still_prints_the_metrics(capsys, tmp_path):
    target = tmp_path / "missing" / "x.png"
    code, out, err = _evaluate_err(capsys, ZIGZAG_10, "--json", "--plot", str(target))
    assert code == 2 and json.loads(out)["overshoots_deg"][0] == pytest.approx(16.64, abs=0.05)
    assert err == (f"python -m maneuverlib evaluate: error: --plot {target}: the folder {target.parent} does not "
                   "exist (the metrics above are complete; only the figure was not written)")


def test_plot_given_a_folder_is_refused_and_writes_nothing_beside_it(capsys, tmp_path):
    folder = tmp_path / "adir"
    folder.mkdir()
    code, out, err = _evaluate_err(capsys, ZIGZAG_10, "--plot", str(folder))
    assert code == 2 and "overshoots_deg" in out
    assert err == (f"python -m maneuverlib evaluate: error: --plot {folder}: is a folder; give a file name such as "
                   f"{folder / 'record.png'}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir"] and not any(folder.iterdir())
