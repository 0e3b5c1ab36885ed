"""Latency of the explorers as a class sees it, under load: key press to new plot, and a 1 s drag.

With a second process keeping one core busy (a Python busy loop, started by the test), each explorer
(04-08) in the Lab (one notebook showing all five, file browser open) and in the dashboard takes
24 key presses on its main slider in three rounds of 8, and one 1 s mouse drag of that slider. The
bars: median <= 120 ms, 95th percentile <= 250 ms, the first press no slower than the rest, >= 8
frames during the drag and its last frame within 300 ms of the release.

"The first press no slower than the rest" is judged over the ten views together, by a sign test: it
fails when the first press is slower than its view's median in 9 or more of the 10 views (a chance of
11 in 1024 when first presses are no slower at all), or when any first press passes the 250 ms bar. One
press held to its own view's 95th percentile would fail two runs in five by chance alone (1 - 0.95^10),
and would still miss a first press that is always a little slow.

A press is timed in the page, from the key event's time stamp to the ``load`` event of the plot it
brought (the new PNG decoded, ready to paint). The page waits for that event rather than being
polled for the new plot: a poll in every frame is the test's work in the frames it times. The test's
own round trip (Playwright sends the key to Chromium and awaits that event) adds 2-15 ms under load
(December 2026) that no class sees; it is recorded beside (``harness_*``), not held to the bars.

The figures, with the load average at each measurement and the bars each explorer misses, go to
artifacts/browser_latency.json and .txt, which `make bench` prints. It is a measurement, marked
``bench``: `make bench BENCH_ARGS=--browser` runs it (about 2.5 min, a core kept busy all along),
`make test` does not - that every explorer answers presses and a drag and still answers after is
asserted by the Lab's browser tests (tests/test_browser.py). The bars are reported, not
asserted: how fast a press is answered depends on everything else the machine runs (CI's 2 cores
run the suite's other worker beside this test and the busy process), and a suite that passes or
fails with the load would be a timed unit test. What is asserted is that every explorer answered
every press with a new plot, drew frames during the drag and still answers after it.
"""
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time

import pytest
from browser_session import ARTIFACTS
from explorer_pages import EXPLORER_LESSONS, explorer_notebook, image, measure_drag, open_and_run_all, press, to_top

from maneuverlib.teach.explorers import ALL

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.bench]

ROUNDS, PRESSES = 3, 8
# The renderer's main-thread work per press (it shares the free core with the kernel): figure key ->
# (Chromium's counter, scale to ms or count). The harness's own calls (one to arm a press, one to await
# its plot, the locators around them) are in it, alike in the Lab and the dashboard.
RENDERER = {"task_ms": ("TaskDuration", 1e3), "script_ms": ("ScriptDuration", 1e3),
            "layout_ms": ("LayoutDuration", 1e3), "style_ms": ("RecalcStyleDuration", 1e3),
            "layouts": ("LayoutCount", 1), "style_recalcs": ("RecalcStyleCount", 1)}
MEDIAN_MS, P95_MS, DRAG_FRAMES, AFTER_RELEASE_MS = 120.0, 250.0, 8, 300.0
# The main slider's first key of each explorer (away from an end of its range), in ALL's order.
KEYS = {"RunExplorer": ("ArrowRight", "ArrowLeft"), "VariantExplorer": ("ArrowRight", "ArrowLeft"),
        "CircleExplorer": ("ArrowLeft", "ArrowRight"), "ZigzagExplorer": ("ArrowRight", "ArrowLeft"),
        "StabilityExplorer": ("ArrowRight", "ArrowLeft")}
TABS = ["04 fixed rudder", "05 derivatives", "06 turning circle", "07 zig-zag", "08 course stability"]

# Page-side clock of the presses: the key events' time stamps and the time each plot src finished loading.
PRESSES_JS = """(el) => {
    window.__presses = {keys: [], loads: []};
    const img = el.querySelector('img.explorer-plot');
    el.addEventListener('keydown', e => window.__presses.keys.push(e.timeStamp), true);
    img.addEventListener('load', () => window.__presses.loads.push([performance.now(), img.src]));
}"""
# Armed before a press: a promise of the ms from the last key event to the load of the next new plot.
# It waits for the load event itself: a page polled every frame for the new plot would do the test's
# work in the very frames it times.
ARM_JS = """(img) => {
    const old = img.src;
    window.__next = new Promise((resolve, reject) => {
        const timer = setTimeout(() => {
            img.removeEventListener('load', loaded);
            reject(new Error('no new plot within 30 s'));
        }, 30000);
        const loaded = () => {
            if (img.src === old) return;
            img.removeEventListener('load', loaded);
            clearTimeout(timer);
            const p = window.__presses;
            const load = p.loads.filter(l => l[1] === img.src).pop();
            if (load === undefined) return reject(new Error('the page recorded no load of the new plot'));
            const key = p.keys.filter(k => k <= load[0]).pop();
            key === undefined ? reject(new Error('a plot loaded before any key')) : resolve(load[0] - key);
        };
        img.addEventListener('load', loaded);
    });
}"""


def percentile(values, q):
    """Return the q-th percentile (0-100) of values, linearly interpolated."""
    ordered = sorted(values)
    k = (len(ordered) - 1) * q / 100
    low = int(k)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (k - low)


def timed_press(page, explorer, key):
    """Press key on the explorer's main slider; return (ms in the page from the key event to the new
    plot loaded, ms of the test's round trip from sending the key to seeing that plot, ms of the
    kernel's update)."""
    plot = image(explorer)
    plot.evaluate(ARM_JS)
    explorer.locator(".widget-slider").first.locator(".noUi-handle").focus()
    started = time.perf_counter()
    page.keyboard.press(key)
    latency = page.evaluate("() => window.__next")
    harness_ms = 1e3 * (time.perf_counter() - started)
    status = explorer.locator(".explorer-status").inner_text()   # "updated in N ms": the kernel's own update
    return latency, harness_ms, float(re.search(r"updated in (\d+) ms", status).group(1))


def renderer_metrics(cdp):
    """Return Chromium's performance counters of the page (seconds and counts since it opened)."""
    return {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}


def measure_presses(page, explorer, keys):
    """Return the latencies (page ms, harness ms, kernel ms) of ROUNDS x PRESSES key presses, the
    explorer's first one first."""
    explorer.evaluate(PRESSES_JS)
    # As a class's instructor does: the slider is clicked (focused; the Lab makes its cell the active one),
    # then keys are pressed - not in the same millisecond.
    explorer.locator(".widget-slider").first.locator(".noUi-handle").focus()
    page.wait_for_timeout(300)
    times = []
    for _ in range(ROUNDS):
        for k in range(PRESSES):
            times.append(timed_press(page, explorer, keys[k % 2]))
        page.wait_for_timeout(300)
    return times


def measure(page, explorer, name, where, keys):
    """Return the figures of one explorer (latencies, first press, drag) with the load average."""
    to_top(page, explorer)
    image(explorer).wait_for()
    load = os.getloadavg()[0]
    cdp = page.context.new_cdp_session(page)   # the renderer's own counters (Chromium's DevTools protocol)
    cdp.send("Performance.enable")
    before = renderer_metrics(cdp)
    pairs = measure_presses(page, explorer, keys)
    after = renderer_metrics(cdp)
    cdp.detach()
    times, harness, kernel = [p[0] for p in pairs], [p[1] for p in pairs], [p[2] for p in pairs]
    frames, after_ms, value = measure_drag(page, explorer)
    final_ms, text = press(page, explorer, 0, keys[0])   # still answering after the drag
    return {"explorer": name, "where": where, "load_average": round(load, 2), "presses": len(times),
            "median_ms": round(statistics.median(times), 1), "p95_ms": round(percentile(times, 95), 1),
            "max_ms": round(max(times), 1), "first_ms": round(times[0], 1),
            "harness_median_ms": round(statistics.median(harness), 1),
            "harness_p95_ms": round(percentile(harness, 95), 1), "harness_first_ms": round(harness[0], 1),
            "kernel_median_ms": statistics.median(kernel), "kernel_first_ms": kernel[0],
            **{f"page_{key}_per_press": round(scale * (after[name] - before[name]) / len(pairs), 1)
               for key, (name, scale) in RENDERER.items()},
            "drag_frames": frames, "last_frame_after_release_ms": round(after_ms, 1),
            "kernel_last_update": explorer.locator(".explorer-status").inner_text(), "final_value": value,
            "metrics_after": text[:80], "after_drag_press_ms": round(1e3 * final_ms, 1)}


def busy_core():
    """Start a process that keeps one core busy; return it."""
    return subprocess.Popen([sys.executable, "-c", "while True: pass"])


def record(figures, note, missed):
    """Write the figures and the bars missed to artifacts/ (JSON for `make bench`, a text table); print them."""
    ARTIFACTS.mkdir(exist_ok=True)
    (ARTIFACTS / "browser_latency.json").write_text(json.dumps({"note": note, "figures": figures, "missed": missed},
                                                               indent=1))
    lines = [note, f"{'where':<10} {'explorer':<18} {'load':>5} {'median':>7} {'p95':>6} {'max':>6} {'first':>6} "
             f"{'frames':>6} {'after release':>13}   harness: {'median':>6} {'p95':>5} {'first':>5}"
             f"   kernel: {'median':>6} {'first':>5}"]
    lines += [f"{f['where']:<10} {f['explorer']:<18} {f['load_average']:5.1f} {f['median_ms']:7.0f} {f['p95_ms']:6.0f} "
              f"{f['max_ms']:6.0f} {f['first_ms']:6.0f} {f['drag_frames']:6d} {f['last_frame_after_release_ms']:13.0f}"
              f"            {f['harness_median_ms']:6.0f} {f['harness_p95_ms']:5.0f} {f['harness_first_ms']:5.0f}"
              f"           {f['kernel_median_ms']:6.0f} {f['kernel_first_ms']:5.0f}"
              for f in figures]
    lines += [first_press_summary(figures), "the page's main thread per press (ms; counts):",
              f"{'where':<10} {'explorer':<18} {'task':>6} {'script':>6} {'layout':>6} {'style':>6} "
              f"{'layouts':>7} {'styles':>6}"]
    lines += [f"{f['where']:<10} {f['explorer']:<18} {f['page_task_ms_per_press']:6.1f} "
              f"{f['page_script_ms_per_press']:6.1f} {f['page_layout_ms_per_press']:6.1f} "
              f"{f['page_style_ms_per_press']:6.1f} {f['page_layouts_per_press']:7.1f} "
              f"{f['page_style_recalcs_per_press']:6.1f}" for f in figures]
    lines += [f"bars missed ({len(missed)}):"] + [f"  {m}" for m in missed]
    (ARTIFACTS / "browser_latency.txt").write_text("\n".join(lines) + "\n")
    print("\n" + "\n".join(lines))


def failures(figures):
    """Return the bars each explorer misses."""
    missed = []
    for f in figures:
        name = f"{f['where']} {f['explorer']}"
        if f["median_ms"] > MEDIAN_MS:
            missed.append(f"{name}: median {f['median_ms']} ms > {MEDIAN_MS}")
        if f["p95_ms"] > P95_MS:
            missed.append(f"{name}: p95 {f['p95_ms']} ms > {P95_MS}")
        if f["first_ms"] > P95_MS:
            missed.append(f"{name}: first press {f['first_ms']} ms > {P95_MS}")
        if f["drag_frames"] < DRAG_FRAMES:
            missed.append(f"{name}: {f['drag_frames']} frames in a 1 s drag < {DRAG_FRAMES}")
        if f["last_frame_after_release_ms"] > AFTER_RELEASE_MS:
            missed.append(f"{name}: last frame {f['last_frame_after_release_ms']} ms after release")
    slower = sum(f["first_ms"] > f["median_ms"] for f in figures)
    if len(figures) >= 10 and slower >= len(figures) - 1:
        missed.append(f"first presses: slower than their view's median in {slower} of {len(figures)} views")
    return missed


def first_press_summary(figures):
    """Return a line comparing the first presses with the rest: in how many views slower than the median."""
    firsts, medians = [f["first_ms"] for f in figures], [f["median_ms"] for f in figures]
    slower = sum(a > b for a, b in zip(firsts, medians))
    kernel = sum(f["kernel_first_ms"] > f["kernel_median_ms"] for f in figures)
    return (f"first presses: median {statistics.median(firsts):.0f} ms (range {min(firsts):.0f}-{max(firsts):.0f}), "
            f"slower than their view's median in {slower} of {len(figures)} views (the kernel's update in "
            f"{kernel}); the views' medians: median {statistics.median(medians):.0f} ms")


def test_key_press_and_drag_latency_under_load(lab, dashboard, browser):
    quiet_load = os.getloadavg()[0]
    busy = busy_core()
    figures = []
    page = browser.new_page()
    try:
        time.sleep(2)
        first = open_and_run_all(page, lab, explorer_notebook(lab, *EXPLORER_LESSONS))
        assert first.locator("img.explorer-plot").is_visible()
        page.locator(".maneuver-explorer").nth(len(ALL) - 1).locator("img.explorer-plot").wait_for()
        for k, cls in enumerate(ALL):
            explorer = page.locator(".maneuver-explorer").nth(k)
            figures.append(measure(page, explorer, cls.__name__, "Lab", KEYS[cls.__name__]))
        page.close()
        lab.shutdown_kernels()
        dashboard.wait_until_warm()
        page = browser.new_page()
        page.goto(dashboard.url, timeout=120_000)
        page.locator(".maneuver-explorer img.explorer-plot").first.wait_for(state="visible", timeout=120_000)
        for k, (cls, title) in enumerate(zip(ALL, TABS)):
            page.get_by_role("tab", name=title).click()
            explorer = page.locator(".maneuver-explorer").nth(k)
            explorer.wait_for(state="visible")
            figures.append(measure(page, explorer, cls.__name__, "dashboard", KEYS[cls.__name__]))
    finally:
        busy.kill()
        busy.wait()
        if not page.is_closed():
            page.close()
    cores = os.cpu_count()
    note = (f"key press -> new plot loaded, ms in the page ({ROUNDS}x{PRESSES} presses), and a 1 s drag, with one core "
            f"kept busy by the test; load average before the test {quiet_load:.1f} on {cores} cores, during each "
            f"measurement in the table; harness: the test's round trip (Playwright to Chromium and back), not held "
            f"to the bars")
    missed = failures(figures)
    record(figures, note, missed)
    measured = [(f["where"], f["explorer"]) for f in figures]
    assert measured == [(where, cls.__name__) for where in ("Lab", "dashboard") for cls in ALL]
    for f in figures:   # each press brought its plot (one that does not times out above), the drag drew
        assert f["presses"] == ROUNDS * PRESSES and f["drag_frames"] >= 1, f
        assert math.isfinite(f["last_frame_after_release_ms"]) and math.isfinite(f["after_drag_press_ms"]), f
