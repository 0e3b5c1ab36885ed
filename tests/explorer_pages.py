"""What the browser tests do with an explorer on a page: open a lesson in the Lab and run it, press a
slider's key and time the new plot, drag a slider, and measure the layout (nothing cut, verdicts above the fold,
type sizes) with the page's own geometry."""
import math
import statistics
import time

from browser_session import ARTIFACTS, VIEWPORT

from maneuverlib.teach.controls import FONT_PT, PRESENT_MIN_PX

MOVES = 6   # each answered with a new plot; the latency under load is measured by `make bench`
# The lessons with an explorer, in the order of maneuverlib.teach.explorers.ALL (explorer_notebook's cells).
EXPLORER_LESSONS = ("04_nonlinear_abs_model.ipynb", "05_sideslip_penalty.ipynb", "06_circle_test.ipynb",
                    "07_zigzag_test.ipynb", "08_course_stability.ipynb")
FOLD_PX = VIEWPORT["height"]

# The page's geometry of one explorer (el = its .maneuver-explorer box).
LAYOUT_JS = """(el) => {
    const vw = window.innerWidth;
    const area = el.closest('.jp-OutputArea-output') || el.closest('.widget-tab-contents, .lm-TabPanel-stackedPanel')
                 || el.parentElement;
    const a = area.getBoundingClientRect();
    const left = Math.max(a.left, 0), right = Math.min(a.right, vw);
    const visible = n => { const r = n.getBoundingClientRect(); return r.width > 0 && r.height > 0; };
    const name = n => (n.className && n.className.baseVal === undefined ? n.className : n.tagName) + ' "' +
                      (n.textContent || '').trim().slice(0, 30) + '"';
    const cut = [], scrolling = [], truncated = [];
    const parts = el.querySelectorAll('.widget-slider, .widget-readout, .widget-label, button, .widget-checkbox, ' +
        'img.explorer-plot, .explorer-placeholder, .explorer-metrics, .explorer-verdict, .explorer-table, ' +
        '.explorer-title, .explorer-status, .explorer-aside, .explorer-list');
    for (const n of parts) {
        if (!visible(n)) continue;
        const r = n.getBoundingClientRect();
        if (r.right > right + 1 || r.left < left - 1)
            cut.push(`${name(n)}: ${Math.round(r.left)}-${Math.round(r.right)} px, ` +
                     `area ${Math.round(left)}-${Math.round(right)} px`);
    }
    const wider = n => n.scrollWidth > n.clientWidth + 1;
    const scrolls = n => wider(n) && ['auto', 'scroll'].includes(getComputedStyle(n).overflowX);
    for (let n = el; n && n !== document.documentElement; n = n.parentElement)
        if (scrolls(n)) scrolling.push(`${name(n)}: ${n.scrollWidth} > ${n.clientWidth} px`);
    for (const n of el.querySelectorAll('*'))
        if (visible(n) && scrolls(n)) scrolling.push(`${name(n)}: ${n.scrollWidth} > ${n.clientWidth} px`);
    for (const n of el.querySelectorAll('.widget-label, .widget-toggle-button, button, .widget-readout, ' +
                                        '.widget-checkbox label, .widget-checkbox span'))
        if (visible(n) && wider(n)) truncated.push(`${name(n)}: ${n.scrollWidth} > ${n.clientWidth} px`);
    const bottoms = sel => [...el.querySelectorAll(sel)].filter(visible).map(
        n => [(n.textContent || '').trim().slice(0, 50), Math.round(n.getBoundingClientRect().bottom)]);
    const img = el.querySelector('img.explorer-plot');
    return {cut, scrolling, truncated, verdicts: bottoms('.explorer-verdict'), tables: bottoms('.explorer-table'),
            top: Math.round(el.getBoundingClientRect().top), area: [Math.round(left), Math.round(right)],
            plot_scale: img && img.naturalWidth ? img.getBoundingClientRect().width / img.naturalWidth : 1};
}"""

# The smallest type of every visible text inside the element: [(font px, text)], smallest first.
FONTS_JS = """(el) => {
    const found = [];
    const walker = document.createTreeWalker(el, NodeFilter.SHOW_TEXT);
    for (let t = walker.nextNode(); t; t = walker.nextNode()) {
        const text = t.textContent.trim();
        const parent = t.parentElement;
        if (!text || !parent || parent.closest('style, script')) continue;
        const r = parent.getBoundingClientRect();
        if (r.width === 0 || r.height === 0) continue;
        found.push([parseFloat(getComputedStyle(parent).fontSize), text.slice(0, 40)]);
    }
    return found.sort((a, b) => a[0] - b[0]).slice(0, 12);
}"""


FRAMES_JS = """(el) => {
    window.__frames = [];
    const img = el.querySelector('img.explorer-plot');
    new MutationObserver(() => window.__frames.push(performance.now())).observe(img, {attributes: true,
                                                                                   attributeFilter: ['src']});
}"""


def measure_drag(page, explorer):
    """Drag the main slider's handle for 1 s; return (frames, ms from release to the last frame, value)."""
    explorer.evaluate(FRAMES_JS)
    handle = explorer.locator(".widget-slider").first.locator(".noUi-handle")
    track = explorer.locator(".widget-slider").first.locator(".noUi-base, .noUi-target").first
    box, handle_box = track.bounding_box(), handle.bounding_box()
    x0, y = handle_box["x"] + handle_box["width"] / 2, handle_box["y"] + handle_box["height"] / 2
    x1 = box["x"] + (0.25 if x0 > box["x"] + box["width"] / 2 else 0.75) * box["width"]
    page.mouse.move(x0, y)
    page.mouse.down()
    steps, started = 30, time.perf_counter()
    for k in range(1, steps + 1):
        page.mouse.move(x0 + (x1 - x0) * k / steps, y)
        page.wait_for_timeout(max(0.0, 1e3 * (started + k / steps - time.perf_counter())))
    released = page.evaluate("() => performance.now()")
    page.mouse.up()
    page.wait_for_timeout(1500)
    frames = page.evaluate("() => window.__frames")
    value = explorer.locator(".widget-readout").first.inner_text()
    return len(frames), (max(frames) - released) if frames else float("inf"), value


def assert_drags(page, explorer, name):
    """Drag the main slider for 1 s; assert that it drew new plots and that a key press still answers."""
    frames, after_ms, _ = measure_drag(page, explorer)
    assert frames >= 1 and math.isfinite(after_ms), f"{name}: no new plot during a 1 s drag"
    press(page, explorer, 0, "ArrowRight")   # raises (times out) if the explorer no longer answers


def image(explorer):
    """Return the locator of an explorer's plot."""
    return explorer.locator("img.explorer-plot")


def press(page, explorer, index, key, timeout_s=30):
    """Press a key on the index-th slider of an explorer; return (seconds to the new plot, metrics text)."""
    plot, metrics = image(explorer), explorer.locator(".explorer-metrics")
    old_src = plot.get_attribute("src")
    handle = explorer.locator(".widget-slider").nth(index).locator(".noUi-handle")
    handle.focus()
    started = time.perf_counter()
    page.keyboard.press(key)
    page.wait_for_function("([img, old]) => img.src !== old", arg=[plot.element_handle(), old_src],
                           polling="raf", timeout=timeout_s * 1000)
    latency = time.perf_counter() - started
    return latency, metrics.inner_text()


def latencies(page, explorer, index, keys, moves=MOVES):
    """Move a slider moves times (alternating keys); return the latencies in ms."""
    return [1e3 * press(page, explorer, index, keys[k % 2])[0] for k in range(moves)]


def report(name, times, explorer):
    """Print and record (artifacts/browser_latencies.txt) the latencies of a test (not asserted here)."""
    status = explorer.locator(".explorer-status").inner_text()
    line = (f"{name}: browser latency over {len(times)} moves median {statistics.median(times):.0f} ms, "
            f"max {max(times):.0f} ms; kernel, last: {status}")
    print("\n" + line)
    ARTIFACTS.mkdir(exist_ok=True)
    with open(ARTIFACTS / "browser_latencies.txt", "a") as out:
        out.write(line + "\n")


def assert_shows(text, expected):
    """Assert that every expected string is in the explorer's metrics text."""
    for value in expected:
        assert value in text, f"{value!r} not in the explorer's metrics:\n{text}"


def fmt(x, decimals):
    """Return x as the explorers print it (fixed decimals, true minus sign)."""
    return f"{x:.{decimals}f}".replace("-", "−")


def run_all(page):
    """Click Run > Run All Cells in the Lab."""
    page.get_by_role("menuitem", name="Run", exact=True).click()
    page.locator('li[data-command="runmenu:run-all"]').click()


def explorer_notebook(lab, *lessons):
    """Write a notebook of the lessons' explorer cells alone (their assertions on the lesson's own
    results left out), one per cell after a cell that loads the ship as the lessons do; return its Lab path.

    The lessons run whole as the suite's notebook items (tests/executed.py), their explorer cells'
    assertions included; an explorer needs only the ship, and a whole lesson's run in the Lab took 2-10 s
    of each browser test. (No lesson with an explorer runs whole in the Lab: test_workspace.py runs 01.)"""
    import nbformat
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [nbformat.v4.new_code_cell("from IPython.display import display\n"
                                                "from maneuverlib import load_ship\n\nship = load_ship()")]
    for lesson in lessons:
        source = nbformat.read(lab.served / "notebooks" / lesson, as_version=4)
        notebook.metadata = source.metadata
        (cell,) = [c for c in source.cells
                   if c.cell_type == "code" and "display(" in c.source and "Explorer(" in c.source]
        notebook.cells.append(nbformat.v4.new_code_cell("\n".join(
            line for line in cell.source.splitlines() if not line.startswith("assert "))))
    return lab.write("explorers", notebook)


def open_and_run_all(page, lab, path):
    """Open the Lab path in a fresh layout (file browser open), run all cells; return the explorer."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    # `reset`: a fresh Lab layout (the default: file browser open), so no earlier test's notebook is
    # restored beside this one and "Run All" can only mean this notebook.
    page.goto(lab.url(f"lab/tree/{path}", reset=True), timeout=60_000)
    page.locator(".jp-NotebookPanel .jp-Cell").first.wait_for(timeout=60_000)
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=60_000)
    explorer = page.locator(".maneuver-explorer").first
    # A click that lands while the Lab is still settling can be lost: ask once more before giving up.
    for attempt in range(2):
        run_all(page)
        try:
            # A lesson runs for minutes on a loaded machine (08 on 2 cores shared by 8 engineers: > 90 s).
            explorer.locator(".explorer-metrics table").wait_for(state="attached", timeout=240_000)
            break
        except PlaywrightTimeout:
            if attempt:
                raise
    page.locator(".jp-StatusBar-Widget", has_text="Idle").first.wait_for(timeout=120_000)
    assert page.locator("#jp-left-stack").is_visible(), "the Lab's file browser should be open (its default)"
    to_top(page, explorer)
    image(explorer).wait_for(timeout=30_000)
    return explorer


def reset(page, explorer):
    """Press the explorer's reset button and wait for the new plot."""
    plot = image(explorer)
    old_src = plot.get_attribute("src")
    explorer.locator("button", has_text="reset").click()
    page.wait_for_function("([img, old]) => img.src !== old", arg=[plot.element_handle(), old_src], timeout=30_000)


def to_top(page, explorer):
    """Scroll the explorer to the top of its view and let the layout settle."""
    explorer.evaluate("el => el.scrollIntoView({block: 'start'})")
    page.wait_for_timeout(300)


def layout(page, explorer):
    """Return the explorer's geometry, scrolled to the top of its view (see LAYOUT_JS)."""
    to_top(page, explorer)
    return explorer.evaluate(LAYOUT_JS)


def assert_fits(page, explorer, where):
    """Assert: nothing of the explorer is cut or scrolls sideways, no label is truncated, and its
    verdict lines (or, without verdicts, its table of numbers) end within the 720 px of the view."""
    geometry = layout(page, explorer)
    assert not geometry["cut"], f"{where}: cut at the side: {geometry['cut']}"
    assert not geometry["scrolling"], f"{where}: scrolls sideways: {geometry['scrolling']}"
    assert not geometry["truncated"], f"{where}: truncated labels: {geometry['truncated']}"
    lines = geometry["verdicts"] or geometry["tables"]
    assert lines, f"{where}: no verdict or table shown"
    low = [(text, bottom) for text, bottom in lines if bottom > FOLD_PX]
    assert not low, f"{where}: below the {FOLD_PX} px fold (explorer top {geometry['top']} px): {low}"
    return geometry


def assert_type_floor(page, root, where, plot_scale=None):
    """Assert that no visible text inside root is smaller than 16 px, nor the plot's type at its scale."""
    smallest = root.evaluate(FONTS_JS)
    small = [(px, text) for px, text in smallest if px < PRESENT_MIN_PX - 0.01]
    assert not small, f"{where}: text under {PRESENT_MIN_PX} px: {small}"
    if plot_scale is not None:
        plot_px = FONT_PT[True] * 100 / 72 * plot_scale
        assert plot_px >= PRESENT_MIN_PX, f"{where}: the plot's type is {plot_px:.1f} px at scale {plot_scale:.2f}"
    return smallest


def compositor_layers(page):
    """Return (class of the element, compositing reasons) of each compositor layer of the page (Chromium's own)."""
    cdp = page.context.new_cdp_session(page)
    trees = []
    try:
        cdp.on("LayerTree.layerTreeDidChange", lambda event: trees.append(event.get("layers") or []))
        cdp.send("DOM.enable")
        cdp.send("LayerTree.enable")   # the current tree comes with the next frame
        deadline = time.monotonic() + 5
        while not any(trees):
            assert time.monotonic() < deadline, "Chromium sent no layer tree within 5 s"
            page.evaluate("() => new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)))")
        found = []
        for layer in next(tree for tree in reversed(trees) if tree):
            reasons = cdp.send("LayerTree.compositingReasons", {"layerId": layer["layerId"]})["compositingReasonIds"]
            cls = ""
            if layer.get("backendNodeId"):
                attributes = cdp.send("DOM.describeNode", {"backendNodeId": layer["backendNodeId"]})["node"].get(
                    "attributes", [])
                cls = dict(zip(attributes[::2], attributes[1::2])).get("class", "")
            found.append((cls, reasons))
        return found
    finally:
        cdp.detach()


def assert_no_slider_layers(page, where):
    """Assert that no slider handle has a compositor layer of its own (each frame re-layers them all)."""
    layers = compositor_layers(page)
    sliders = [(cls, reasons) for cls, reasons in layers if "noUi" in cls]
    assert not sliders, f"{where}: {len(sliders)} of {len(layers)} compositor layers are slider parts: {sliders[:2]}"


def screenshot(page, name):
    """Save a 1280x720 screenshot of the page to artifacts/NAME.png."""
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"))
