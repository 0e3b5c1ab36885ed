"""The instructor explorers without a browser: numbers equal the library's, every slider value runs,
errors replace the plot, the plot keeps its size, and reset / keep / presets do what they say."""
import math

import figure_audit
import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from helpers import png_size
from matplotlib.lines import Line2D
from matplotlib.text import Text

from maneuverlib import circle_test, neutral_rudder, straight_run, zigzag_test
from maneuverlib.abs_model import prepare
from maneuverlib.maneuvers import initial_state
from maneuverlib.rudder import SteeringGear
from maneuverlib.ship import default_ship
from maneuverlib.simulate import Phase, Trajectory, run_phase
from maneuverlib.teach import explorers as widgets
from maneuverlib.units import knots_to_m_s

ALL = [widgets.RunExplorer, widgets.CircleExplorer, widgets.ZigzagExplorer, widgets.VariantExplorer]
DASHBOARD = [*ALL, widgets.StabilityExplorer]


def slider_values(slider, sample=20, coarse=40):
    """Return every value a slider offers, or `sample` evenly spread ones when it offers more than `coarse`."""
    steps = int(round((slider.max - slider.min) / slider.step))
    ks = range(steps + 1) if steps <= coarse else np.unique(np.linspace(0, steps, sample).round().astype(int))
    return [slider.min + k * slider.step for k in ks]


@pytest.fixture(scope="module")
def explorers():
    return {cls: cls() for cls in ALL}


@pytest.mark.parametrize("cls", ALL)
def test_explorer_renders_its_initial_state_without_pyplot_figures(cls):
    before = plt.get_fignums()
    explorer = cls(present=True)
    assert explorer.metrics.value and "Cannot run" not in explorer.metrics.value
    assert explorer.image.value[:8] == b"\x89PNG\r\n\x1a\n"
    assert png_size(explorer.image.value) == explorer.size_px
    assert plt.get_fignums() == before   # the explorer's Figure is not registered with pyplot
    sliders = [c for c in explorer.controls.values() if hasattr(c, "continuous_update")]
    assert sliders and all(c.continuous_update for c in sliders)


@pytest.mark.parametrize("cls", ALL)
def test_every_value_of_every_slider_runs(cls, explorers):
    explorer = explorers[cls]
    failures = []
    for key, control in explorer.controls.items():
        if not hasattr(control, "step"):
            continue
        for value in slider_values(control):
            values = dict(explorer.defaults, **{key: value})
            try:   # the trial and the moving of the artists; rendering is tested elsewhere
                explorer.show(explorer.run(**values), values)
            except widgets.EXPECTED_ERRORS as error:
                failures.append(f"{key} = {value:g}: {error}")
    assert not failures, "\n".join(failures[:5])


@pytest.mark.parametrize("cls", ALL)
def test_updates_reuse_one_figure_and_mostly_keep_the_background(cls, explorers):
    explorer = explorers[cls]
    explorer.reset()
    figure, redraws = explorer.figure, explorer.full_redraws
    key = next(k for k, c in explorer.controls.items() if hasattr(c, "step"))
    slider = explorer.controls[key]
    for k in range(1, 6):
        explorer.set_values(**{key: min(slider.max, slider.value + slider.step)} if k % 2 else explorer.defaults)
    assert explorer.figure is figure
    assert explorer.full_redraws - redraws <= 2


def test_circle_explorer_metrics_follow_the_slider(explorers):
    explorer = explorers[widgets.CircleExplorer]
    explorer.reset()
    explorer.controls["rudder_deg"].value = 20
    m = circle_test(rudder_deg=20, duration_s=explorer.duration_s(15.0, 60.0, 20)).metrics
    assert f"{m['advance_m']:.0f} m" in explorer.metrics.value
    assert f"{m['tactical_diameter_m']:.0f} m" in explorer.metrics.value
    assert "IMO judges the 35° circle" in explorer.metrics.value
    assert not explorer.imo_box.get_visible()


def test_circle_duration_follows_the_speed_in_ship_lengths(explorers):
    explorer = explorers[widgets.CircleExplorer]
    L = explorer.ship.L_m
    assert explorer.duration_s(4.0, 60.0, 20) - 60.0 == pytest.approx(20 * L / knots_to_m_s(4.0))
    explorer.reset()
    explorer.set_values(speed_kn=4.0, rudder_deg=5.0)   # failed at a fixed 900 s ("increase duration_s")
    assert explorer.result is not None


def test_starboard_toggle_turns_to_starboard(explorers):
    explorer = explorers[widgets.CircleExplorer]
    explorer.reset()
    explorer.controls["side"].value = "starboard"
    m = circle_test(rudder_deg=-35, duration_s=explorer.duration_s(15.0, 60.0, 20)).metrics
    assert f"{m['tactical_diameter_m']:.0f} m" in explorer.metrics.value
    assert explorer.imo_box.get_visible()


def test_impossible_setting_replaces_the_plot_by_a_placeholder_with_the_reason():
    explorer = widgets.VariantExplorer()
    explorer.controls["off_rudder"].value = True
    assert "Cannot run this setting" in explorer.metrics.value
    assert "Traceback" not in explorer.metrics.value
    assert explorer.image.layout.display == "none" and explorer.placeholder.layout.display == "flex"
    assert "cannot run" in explorer.placeholder.value and "check heading" in explorer.placeholder.value
    explorer.keep()   # nothing to keep
    assert explorer.kept is None
    explorer.controls["off_rudder"].value = False
    assert "advance / L" in explorer.metrics.value
    assert explorer.image.layout.display == "" and explorer.placeholder.layout.display == "none"


def test_variant_explorer_scales_the_named_derivatives_and_lists_the_groups(explorers):
    explorer = explorers[widgets.VariantExplorer]
    explorer.reset()
    explorer.set_values(Nd_scale=1.2, Yv_scale=0.9)
    from maneuverlib import modified, variants
    ship = modified(explorer.ship, scale={"Nd": 1.2, "Yv": 0.9})
    m = variants.trial_metrics(ship)
    assert f"{m['tactical_diameter_L']:.2f}" in explorer.metrics.value
    assert "advance_L" not in explorer.metrics.value   # plain names in the table
    texts = " ".join(str(w.value) for row in explorer.rows for w in getattr(row, "children", ()))
    assert "Ys, Ysn, Ns, Nsn" in texts and "Xdd, Xddnn, Yd" in texts


def test_zigzag_explorer_shows_imo_verdict_only_for_standard_tests(explorers):
    explorer = explorers[widgets.ZigzagExplorer]
    explorer.reset()
    assert "10/10 first overshoot" in explorer.metrics.value and "pass" in explorer.metrics.value
    assert all(line.get_visible() for line in explorer.imo_lines)
    explorer.controls["heading_deg"].value = 15
    assert "set for the 10/10 and 20/20" in explorer.metrics.value
    assert not any(line.get_visible() for line in explorer.imo_lines)
    explorer.extra_buttons()[1].click()   # 20/20 preset
    assert explorer.controls["rudder_deg"].value == explorer.controls["heading_deg"].value == 20
    assert "20/20 first overshoot" in explorer.metrics.value


def test_zigzag_explorer_matches_the_library_for_starboard_first_and_instant_rudder(explorers):
    explorer = explorers[widgets.ZigzagExplorer]
    explorer.reset()
    explorer.set_values(first_rudder="starboard", instant=True, reversals=4)
    m = zigzag_test(rudder_deg=10, heading_deg=10, rate_deg_s=None, reversals=4, first_rudder="starboard").metrics
    assert all(f"{x:.1f}" in explorer.metrics.value for x in m["overshoots_deg"])
    # "positive to port": a starboard-first zig-zag starts downwards
    t, to_port = explorer.heading_line.get_data()
    assert to_port[np.searchsorted(t, 100.0)] < 0


def test_zigzag_explorer_flags_a_swing_the_rudder_did_not_check(explorers):
    explorer = explorers[widgets.ZigzagExplorer]
    explorer.reset()
    explorer.set_values(rudder_deg=5.0, heading_deg=30.0, speed_kn=20.0)
    assert max(explorer.result.metrics["overshoots_deg"]) > 90
    assert "Not a zig-zag result" in explorer.metrics.value
    explorer.reset()
    assert "Not a zig-zag result" not in explorer.metrics.value


def test_plot_keeps_its_size_when_verdict_lines_come_and_go(explorers):
    explorer = explorers[widgets.ZigzagExplorer]
    explorer.reset()
    sizes = {png_size(explorer.image.value)}
    explorer.set_values(heading_deg=15.0)
    sizes.add(png_size(explorer.image.value))
    assert sizes == {explorer.size_px}
    assert f"aspect-ratio: {explorer.size_px[0]} / {explorer.size_px[1]}" in explorer.style.value


def test_zigzag_first_rudder_must_be_a_side():
    with pytest.raises(ValueError, match="first_rudder must be 'port' or 'starboard', got 'left'"):
        zigzag_test(first_rudder="left")


def test_run_explorer_neutral_rudder_preset_and_library_numbers(explorers):
    explorer = explorers[widgets.RunExplorer]
    explorer.reset()
    explorer.extra_buttons()[0].click()
    neutral = neutral_rudder(speed_kn=15.0).rudder_deg
    assert explorer.controls["rudder_deg"].value == pytest.approx(round(neutral, 2))
    m = straight_run(rudder_deg=round(neutral, 2)).metrics
    assert f"{m['r_deg_s']:.3f}".replace("-", "−") in explorer.metrics.value


def test_run_explorer_execute_time_continues_the_straight_run():
    ship = default_ship()
    result = straight_run(ship, rudder_deg=10.0, duration_s=800.0, execute_s=100.0, rate_deg_s=2.0)
    model, u_c, gear = prepare(ship), knots_to_m_s(15.0), SteeringGear(2.0)
    trajectory = Trajectory()
    t, state, _ = run_phase(model, trajectory, 0.0, initial_state(u_c), Phase(100.0, u_c, 0.0, gear))
    _, state, _ = run_phase(model, trajectory, t, state, Phase(800.0, u_c, math.radians(10.0), gear))
    m = result.metrics
    np.testing.assert_allclose([m["u_m_s"], m["v_m_s"], math.radians(m["r_deg_s"]), m["x0_m"], m["y0_m"],
                                math.radians(m["heading_deg"])], state[:6], rtol=1e-4, atol=1e-6)
    assert result.series.index[-1] == pytest.approx(800.0)
    assert result.marks["execute"].t_s == 100.0


@pytest.mark.parametrize("cls", ALL)
def test_reset_and_keep_this_run(cls):
    explorer = cls()
    slider = next(c for c in explorer.controls.values() if hasattr(c, "step"))
    explorer.keep()
    assert explorer.kept and "kept" in explorer.metrics.value
    grey = [a for a in explorer.animated if isinstance(a, Line2D) and str(a.get_color()) == widgets.KEPT_COLOR]
    assert grey and all(line.get_visible() and len(line.get_xdata()) for line in grey)
    slider.value = slider.max
    explorer.reset()
    assert explorer.values() == explorer.defaults
    explorer.clear_kept()
    assert explorer.kept is None and "kept" not in explorer.metrics.value


def test_the_plot_png_holds_the_canvas_pixels():
    import io

    import numpy as np
    from PIL import Image

    explorer = widgets.ZigzagExplorer()
    rgba = np.asarray(explorer.canvas.buffer_rgba())
    assert (rgba[:, :, 3] == 255).all()   # opaque: RGB loses nothing
    decoded = np.asarray(Image.open(io.BytesIO(explorer.image.value)).convert("RGB"))
    assert decoded.shape == (*explorer.size_px[::-1], 3) and (decoded == rgba[:, :, :3]).all()


def test_a_drag_keeps_the_background_while_its_data_fit():
    explorer = widgets.RunExplorer()
    slider, redraws = explorer.controls["rudder_deg"], explorer.full_redraws
    for value in (-8.0, -10.0, -12.0, -14.0, -16.0, -17.5):   # updates back to back: a drag
        explorer._holding = True
        slider.value = value
        explorer._holding = False
        explorer.update()
        for ax in explorer.scaled_axes:   # nothing hidden: every frame's data inside the limits
            (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
            bx0, by0, bx1, by1 = ax.dataLim.extents
            assert x0 <= bx0 and bx1 <= x1 and y0 <= by0 and by1 <= y1
    assert explorer.full_redraws - redraws <= 3


def test_changes_inside_a_running_event_loop_are_merged_into_one_update():
    import asyncio

    explorer = widgets.CircleExplorer()
    runs = []
    original = explorer.update
    explorer.update = lambda: runs.append(explorer.values()["rudder_deg"]) or original()

    async def drag():
        for value in (34.0, 33.0, 32.0, 31.0, 30.0):   # a fast drag: five values before the loop turns
            explorer.controls["rudder_deg"].value = value
        await asyncio.sleep(5 * widgets.COALESCE_S)

    asyncio.run(drag())
    assert runs == [30.0]   # one update, with the last value
    assert "30° to port" in explorer.metrics.value


def test_dashboard_notebook_is_committed_clean_and_builds_the_five_explorers():
    from pathlib import Path

    import nbformat
    nb = nbformat.read(Path(__file__).resolve().parent.parent / "demo" / "dashboard.ipynb", as_version=4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert all(cell.outputs == [] and cell.execution_count is None for cell in code)
    source = "\n".join(cell.source for cell in code)
    assert all(f"{cls.__name__}(present=True)" in source for cls in DASHBOARD)


def test_offline_voila_template_drops_the_cdn_links(tmp_path):
    pytest.importorskip("voila")
    from maneuverlib.course import demo
    share = demo.write_offline_template(tmp_path)
    page = (share / "voila" / "templates" / demo.TEMPLATE / "index.html.j2").read_text()
    assert "cdn.jsdelivr" not in page and "fontawesome" not in page
    assert "fontawesome" in demo.lab_template_file().read_text()   # the stock one has them
    argv, env = demo.voila_command("demo/dashboard.ipynb", 8866, tmp_path)
    assert "--Voila.ip=127.0.0.1" in argv and f"--template={demo.TEMPLATE}" in argv
    assert env["JUPYTER_PATH"].startswith(str(share))
    # Warm (a pool of pre-heated kernels), clean (idle kernels culled), quiet (encrypted channels).
    assert "--preheat_kernel=True" in argv and f"--pool_size={demo.POOL_SIZE}" in argv
    assert f"--MappingKernelManager.cull_idle_timeout={demo.CULL_IDLE_S}" in argv
    assert "--KernelManager.transport_encryption=auto" in argv


def test_presentation_toggle_switches_type_sizes_and_keeps_the_numbers():
    explorer = widgets.CircleExplorer()
    before = explorer.metrics.value
    assert not explorer.present and "present" not in explorer.widget._dom_classes
    explorer.projector.value = True   # the toggle on the explorer
    assert explorer.present and "present" in explorer.widget._dom_classes
    assert explorer.rc["font.size"] == 12.5 and explorer.figure.axes
    assert "font-size: 17px" in explorer.style.value and "font-size: 16px" in explorer.style.value
    assert explorer.metrics.value == before and png_size(explorer.image.value) == explorer.size_px
    explorer.set_present(False)
    assert not explorer.projector.value and "present" not in explorer.widget._dom_classes


def _collisions(explorer):
    """Return the tick labels that touch a neighbour and the texts that reach outside the figure."""
    explorer._background = None   # a full draw: the ticks of the current limits
    with matplotlib.rc_context(explorer.rc):
        explorer._render()
    renderer = explorer.canvas.get_renderer()
    found, hidden = [], set()
    for ax in explorer.figure.axes:
        for axis in (ax.xaxis, ax.yaxis):
            def in_view(t, ax=ax, axis=axis):
                x, y = t.get_position()
                low, high = sorted(ax.get_xlim() if axis is ax.xaxis else ax.get_ylim())
                return low <= (x if axis is ax.xaxis else y) <= high
            labels = [t for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
            hidden.update(id(t) for t in labels if not in_view(t))   # not drawn
            boxes = [(t.get_window_extent(renderer), t.get_text()) for t in labels if in_view(t)]
            boxes.sort(key=lambda b: (b[0].x0, b[0].y0))
            for (a, ta), (b, tb) in zip(boxes, boxes[1:]):
                if a.padded(2).overlaps(b):
                    found.append(f"tick labels {ta!r} and {tb!r} collide")
    for ax in explorer.figure.axes:   # a label on the data stays inside its axes: none is cut by a frame
        frame = ax.get_window_extent(renderer)
        for text in ax.texts:
            box = text.get_window_extent(renderer)
            inside = (frame.x0 - 1 <= box.x0 and box.x1 <= frame.x1 + 1
                      and frame.y0 - 1 <= box.y0 and box.y1 <= frame.y1 + 1)
            if text.get_visible() and text.get_text().strip() and not inside:
                found.append(f"label {text.get_text()!r} reaches outside its axes")
    figure_box = explorer.figure.bbox
    for text in explorer.figure.findobj(Text):
        if text.get_visible() and text.get_text().strip() and id(text) not in hidden:
            box = text.get_window_extent(renderer)
            if box.x0 < figure_box.x0 - 1 or box.x1 > figure_box.x1 + 1 or box.y0 < -1 or box.y1 > figure_box.y1 + 1:
                found.append(f"text {text.get_text()!r} reaches outside the figure")
    return found


@pytest.mark.slow   # a full draw per setting: about 2 s per explorer
@pytest.mark.parametrize("cls", DASHBOARD)
def test_no_tick_labels_collide_and_no_text_is_cut_in_presentation_mode(cls):
    explorer = cls(present=True)
    found = []
    for key, control in explorer.controls.items():
        values = slider_values(control, sample=5, coarse=5) if hasattr(control, "step") else [not control.value] \
            if isinstance(control.value, bool) else []
        for value in values:
            explorer.set_values(**dict(explorer.defaults, **{key: value}))
            found += [f"{key} = {value}: {problem}" for problem in _collisions(explorer)]
    assert not found, "\n".join(found[:8])


@pytest.mark.parametrize("present", [False, True], ids=["notebook", "projector"])
@pytest.mark.parametrize("cls", DASHBOARD)
def test_the_default_plot_hides_no_data_behind_a_label_or_the_legend(cls, present):
    explorer = cls(present=present)
    with matplotlib.rc_context(explorer.rc):
        assert figure_audit.inspect_figure(explorer.figure) == []


@pytest.mark.parametrize("cls", ALL)
def test_the_legend_lists_a_kept_run_only_while_one_is_kept(cls):
    explorer = cls()

    def listed():
        return [t.get_text() for legend in explorer.figure.legends for t in legend.get_texts()]
    assert "kept run (grey)" not in listed()
    explorer.keep()
    assert "kept run (grey)" in listed()
    explorer.clear_kept()
    assert "kept run (grey)" not in listed()


def test_the_zigzag_draws_each_imo_limit_over_the_swing_it_judges_only(explorers):
    explorer = explorers[widgets.ZigzagExplorer]
    explorer.reset()
    marks = explorer.result.marks
    first, second = (line for line in explorer.imo_lines if line.get_visible())
    assert list(first.get_xdata()) == [marks["reversal_1"].t_s, marks["reversal_2"].t_s]
    assert list(second.get_xdata()) == [marks["reversal_2"].t_s, marks["reversal_3"].t_s]
