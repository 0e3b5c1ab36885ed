"""Instructor mode in a real browser: the explorers of lessons 04-08 in JupyterLab, in Debian's Chromium
at 1280x720 with the Lab's file browser open (its default layout).

One Lab and one browser serve every browser test of a pytest worker (``browser_session``), and one page
serves the tests of this file: it runs the explorer cells of lessons 04-08 in a notebook of their own
(explorer_pages.explorer_notebook; the lessons run whole as the suite's notebook items, and lesson 01
whole in the Lab in test_workspace.py). Each test moves only its own explorer's main sliders with the
keyboard, checks that the numbers are the library's and that the plot was redrawn, and then checks the
layout: nothing cut or scrolling sideways, no label truncated, no slider handle on a compositor layer
of its own (this page of five explorers had 30 layers, re-layered in every frame of a press), the
verdict lines above the 720 px fold - in the notebook's type and again after the explorer's *projector*
toggle, where no text may be under 16 px, after which the projector is switched off again. It saves a
screenshot of each mode to artifacts/, drags the main slider for a second (new plots drawn, the
explorer answers after) and prints the latencies (key press to new plot; the figures under load are
test_browser_latency.py's, a measurement of `make bench`). Without Chromium the tests skip - except on
CI (CI=true).
"""
import pytest
from explorer_pages import (
    EXPLORER_LESSONS,
    assert_drags,
    assert_fits,
    assert_no_slider_layers,
    assert_shows,
    assert_type_floor,
    explorer_notebook,
    fmt,
    latencies,
    open_and_run_all,
    press,
    report,
    reset,
    screenshot,
    to_top,
)

from maneuverlib import circle_test, knots_to_m_s, modified, steady_turn_curve, straight_run, variants, zigzag_test
from maneuverlib.ship import default_ship, load_ship
from maneuverlib.teach.stability_explorer import loop_height_deg_s

pytestmark = pytest.mark.browser


def _circle_duration(speed_kn):
    return 60.0 + 20 * default_ship().L_m / knots_to_m_s(speed_kn)


def check_layout_in_both_modes(page, explorer, name):
    """Reset the explorer (the defaults show the verdicts), assert the fit in the notebook's type,
    switch the projector on, assert the fit and the 16 px floor."""
    reset(page, explorer)
    assert_fits(page, explorer, f"{name}, Lab with file browser")
    assert_no_slider_layers(page, f"{name}, Lab")
    screenshot(page, f"lab_{name}")
    explorer.locator(".explorer-projector").click()
    page.wait_for_function("el => el.classList.contains('present')", arg=explorer.element_handle())
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=60_000)
    page.wait_for_timeout(500)
    geometry = assert_fits(page, explorer, f"{name}, Lab with file browser, projector")
    assert_type_floor(page, explorer, f"{name}, Lab, projector", plot_scale=geometry["plot_scale"])
    to_top(page, explorer)
    screenshot(page, f"lab_{name}_present")
    # The page is shared by this file's tests: the next explorer's checks see this one in its own type.
    explorer.locator(".explorer-projector").click()
    page.wait_for_function("el => !el.classList.contains('present')", arg=explorer.element_handle())
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=60_000)


@pytest.fixture(scope="module")
def explorers_page(lab, browser):
    """Yield a Lab page that ran the explorer cells of lessons 04-08 in one notebook: one page load and
    one kernel for this file's tests, each of which moves only its own explorer."""
    page = browser.new_page()
    try:
        open_and_run_all(page, lab, explorer_notebook(lab, *EXPLORER_LESSONS))
        page.locator(".maneuver-explorer").nth(len(EXPLORER_LESSONS) - 1).locator("img.explorer-plot").wait_for()
        yield page
    finally:
        page.close()
        lab.shutdown_kernels()


def explorer_of(page, lesson):
    """Return the locator of a lesson's explorer on the explorers page, scrolled to the top of the view."""
    explorer = page.locator(".maneuver-explorer").nth(EXPLORER_LESSONS.index(lesson))
    to_top(page, explorer)
    return explorer


def drive(page, lesson, name, keys, first_expected, speed_index, second_expected):
    """Move a lesson explorer's first slider (six times, then once more) and its speed slider; check the
    numbers after each, then the layout in both modes and a drag."""
    explorer = explorer_of(page, lesson)
    times = latencies(page, explorer, 0, keys)
    _, text = press(page, explorer, 0, keys[0])
    assert_shows(text, first_expected)
    report(f"{name} in the Lab", times, explorer)
    _, text = press(page, explorer, speed_index, "ArrowRight")   # the speed slider: 15 -> 15.5 kn
    assert_shows(text, second_expected)
    check_layout_in_both_modes(page, explorer, name)
    assert_drags(page, explorer, name)


def test_run_explorer_in_lab(explorers_page):
    # Rudder 0 -> 0.01 deg (ArrowRight), then speed 15 -> 15.5 kn.
    r1 = straight_run(rudder_deg=0.01).metrics["r_deg_s"]
    r2 = straight_run(rudder_deg=0.01, speed_kn=15.5).metrics["r_deg_s"]
    drive(explorers_page, "04_nonlinear_abs_model.ipynb", "run_explorer",
          ("ArrowRight", "ArrowLeft"), [fmt(r1, 3)], 1, [fmt(r2, 3)])


def test_variant_explorer_in_lab(explorers_page):
    # The Nv slider (the first) starts at 1.0 with steps of 0.02: ArrowRight makes it 1.02; then Nr.
    ship = default_ship()
    nv = variants.trial_metrics(modified(ship, scale={"Nv": 1.02}))
    nv_nr = variants.trial_metrics(modified(ship, scale={"Nv": 1.02, "Nr": 1.02}))
    drive(explorers_page, "05_sideslip_penalty.ipynb", "variant_explorer",
          ("ArrowRight", "ArrowLeft"), [fmt(nv["tactical_diameter_L"], 2), fmt(nv["overshoot_1_deg"], 1)], 1,
          [fmt(nv_nr["tactical_diameter_L"], 2), fmt(nv_nr["overshoot_1_deg"], 1)])


def test_circle_explorer_in_lab(explorers_page):
    # The rudder slider starts at 35 deg (its maximum): ArrowLeft moves it to 34 deg; then 15.5 kn.
    m1 = circle_test(rudder_deg=34, duration_s=_circle_duration(15.0)).metrics
    m2 = circle_test(rudder_deg=34, speed_kn=15.5, duration_s=_circle_duration(15.5)).metrics
    drive(explorers_page, "06_circle_test.ipynb", "circle_explorer", ("ArrowLeft", "ArrowRight"),
          [f"{m1['advance_m']:.0f} m", f"{m1['tactical_diameter_m']:.0f} m"], 1,
          [f"{m2['advance_m']:.0f} m", f"{m2['tactical_diameter_m']:.0f} m"])


def test_zigzag_explorer_in_lab(explorers_page):
    # The rudder slider starts at 10 deg: ArrowRight moves it to 11 deg (an 11/10 zig-zag); then 15.5 kn.
    m1 = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3).metrics
    m2 = zigzag_test(rudder_deg=11, heading_deg=10, reversals=3, speed_kn=15.5).metrics
    drive(explorers_page, "07_zigzag_test.ipynb", "zigzag_explorer", ("ArrowRight", "ArrowLeft"),
          [f"{x:.1f}" for x in m1["overshoots_deg"]], 2, [f"{x:.1f}" for x in m2["overshoots_deg"]])


def _readout(curve):
    """Return the texts the explorer's metrics show for a curve: loop width, loop height and folds."""
    folds = [f"{fmt(f.rudder_deg, 2)}, {fmt(f.yaw_rate_deg_s, 3)}" for f in curve.folds]
    return [f"{curve.loop_width_deg:.2f}", f"{loop_height_deg_s(curve):.3f}", *folds]


def test_stability_explorer_follows_the_nr_slider(explorers_page):
    # The Nr slider (the first) starts at 1.0 with steps of 0.1: ArrowRight makes it 1.1.
    ship = load_ship()
    default, scaled = steady_turn_curve(ship), steady_turn_curve(modified(ship, scale={"Nr": 1.1}))
    assert set(_readout(default)).isdisjoint(_readout(scaled))   # the readout must change
    page = explorers_page
    explorer = explorer_of(page, "08_course_stability.ipynb")
    assert_shows(explorer.locator(".explorer-metrics").inner_text(), _readout(default))
    times = latencies(page, explorer, 0, ("ArrowRight", "ArrowLeft"))   # six moves: back at 1.0
    _, text = press(page, explorer, 0, "ArrowRight")
    assert_shows(text, _readout(scaled) + ["Nr × 1.10"])
    report("08_course_stability.ipynb (stability_explorer) in the Lab", times, explorer)
    check_layout_in_both_modes(page, explorer, "stability_explorer")
    assert_drags(page, explorer, "stability_explorer")
