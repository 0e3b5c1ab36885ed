"""The explorers' widgets and styles: sliders, checkboxes, toggles and buttons in two sizes, the HTML
of the metrics and verdicts, and the CSS that lays an explorer out to the width it is given.

Public, so that a new explorer (or a lesson's own small widget) looks and behaves like the others.
Two sizes: the notebook's (``present=False``) and the projector's (``present=True``), where no text
is smaller than :data:`PRESENT_MIN_PX` = 16 px.

The layout (see :func:`explorer_css`) is a CSS grid inside a size container: where the output area
is wide enough the controls column stands beside the plot (the numbers under the controls); where
it is not, the controls and the numbers stand side by side above the plot, and on a narrower area
all three stack. The plot never gets wider than its area (it scales down by at most 8 % before the
layout changes), so nothing is cut and nothing scrolls sideways.
"""
import html

import ipywidgets as widgets

DPI = 100
# Type sizes in points at DPI = 100 (1 pt = 1.39 px): 12.5 pt is 17.4 px on the projector.
FONT_PT = {False: 10.0, True: 12.5}
FONT_PX = {False: 14, True: 17}        # the HTML: controls, metrics, verdicts
NOTE_PX = {False: 12, True: 16}        # notes, the status line, lists beside the controls
TITLE_PX = {False: 15, True: 19}
PRESENT_MIN_PX = 16
COLUMN_PX = {False: 400, True: 445}    # the controls column
LABEL_PX = {False: 165, True: 210}     # the description of a slider, a toggle
SLIDER_PX = {False: 390, True: 435}
BUTTON_PX = {False: 100, True: 125}    # a toggle's button ("starboard" in full)
GAP_PX = 12
MIN_SCALE = 0.92   # the plot may shrink this far beside the controls before they move above it
PASS_COLOR, FAIL_COLOR = "#1b5e20", "#b00020"


def slider(description, value, low, high, step, unit, fmt=".1f", integer=False):
    """Return a slider that sends its value while it moves (an explorer merges fast changes)."""
    kind = widgets.IntSlider if integer else widgets.FloatSlider
    label = f"{description} [{unit}]" if unit else description
    control = kind(value=value, min=low, max=high, step=step, description=label, continuous_update=True,
                   readout_format="d" if integer else fmt)
    return size(control, False)


def checkbox(description, value=False):
    """Return a checkbox aligned with the sliders' controls."""
    return size(widgets.Checkbox(value=value, description=description, indent=False), False)


def toggle(description, options, value):
    """Return toggle buttons with a label aligned with the sliders'."""
    return size(widgets.ToggleButtons(options=options, value=value, description=description), False)


def button(description, tooltip=""):
    """Return a compact button."""
    return widgets.Button(description=description, tooltip=tooltip or description, layout=widgets.Layout(width="auto"))


def size(control, present):
    """Set a control's label and track widths for the notebook or the projector; return it."""
    label = LABEL_PX[present]
    if isinstance(control, (widgets.FloatSlider, widgets.IntSlider)):
        control.style.description_width = f"{label}px"
        control.layout.width = f"{SLIDER_PX[present]}px"
    elif isinstance(control, widgets.ToggleButtons):
        control.style.description_width = f"{label}px"
        control.style.button_width = f"{BUTTON_PX[present]}px"
        control.layout.width = f"{SLIDER_PX[present] + 40}px"
    elif isinstance(control, widgets.Checkbox) and "explorer-inline" not in control._dom_classes:
        control.layout.width = "auto"
        control.layout.margin = f"2px 0 2px {label + 5}px"
    return control


def number(value, decimals=0):
    """Return a number with a fixed count of decimals and a true minus sign."""
    return f"{value:.{decimals}f}".replace("-", "−")


def error_html(error):
    """Return an HTML line that explains why a setting cannot run."""
    return (f"<div class='explorer-error' style='color:{FAIL_COLOR}'><b>Cannot run this setting:</b> "
            f"{html.escape(str(error))}</div>")


def note_html(text):
    """Return an HTML note (small type in the notebook, 16 px on the projector); text is HTML."""
    return f"<div class='explorer-aside'>{text}</div>"


def table_html(rows, caption, kept_rows=None, headers=("this run", "kept")):
    """Return an HTML table of (name, value) rows; with kept_rows a second column of the kept run."""
    kept = dict(kept_rows or [])
    head = ""
    if kept_rows:
        head = (f"<tr><th></th><th style='text-align:right'>{headers[0]}</th>"
                f"<th style='text-align:right;color:#777'>{headers[1]}</th></tr>")
    body = []
    for name, value in rows:
        cells = f"<td>{html.escape(name)}</td><td style='text-align:right'>{value}</td>"
        if kept_rows:
            cells += f"<td style='text-align:right;color:#777'>{kept.get(name, '')}</td>"
        body.append(f"<tr>{cells}</tr>")
    return (f"<table class='explorer-table'><caption style='text-align:left'><b>{html.escape(caption)}"
            f"</b></caption>{head}{''.join(body)}</table>")


def verdict_html(text):
    """Return one verdict line (the line a class looks for first)."""
    return f"<div class='explorer-verdict'><b>{html.escape(text)}</b></div>"


def criteria_html(found):
    """Return the verdict lines of IMO criteria: value, limit and pass/fail, one line each."""
    lines = []
    for c in found:
        color = PASS_COLOR if c.passed else FAIL_COLOR
        # The value, limit and verdict stay on one line: a narrow column wraps before them.
        lines.append(f"<div class='explorer-verdict' style='color:{color}'>{html.escape(c.name)}: "
                     f"<span style='white-space:nowrap'>{c.value:.2f} {c.unit} (limit {c.limit:.2f}) "
                     f"<b>{'pass' if c.passed else 'FAIL'}</b></span></div>")
    return "".join(lines)


def explorer_css(scope, plot_px, present, metrics_beside_plot=False):
    """Return the CSS of one explorer (its box has the class scope): grid layout and type sizes.

    plot_px: the plot's (width, height). metrics_beside_plot: on a wide area the numbers go under the
    plot instead of under the controls (an explorer with a tall column of controls).
    """
    width, height = plot_px
    column, px, note, title = COLUMN_PX[present], FONT_PX[present], NOTE_PX[present], TITLE_PX[present]
    wide = column + GAP_PX + int(MIN_SCALE * width)   # the narrowest area that keeps the plot beside
    beside = column + GAP_PX + 360                      # ... that keeps the numbers beside the controls
    areas = '"controls plot" "controls metrics"' if metrics_beside_plot else '"controls plot" "metrics plot"'
    s = f".maneuver-explorer.{scope}"
    text = ", ".join(f"{s} {part}" for part in (
        ".widget-label", ".widget-readout", ".widget-toggle-button", ".widget-button", ".widget-toggle-button",
        ".widget-checkbox label", ".widget-checkbox .widget-label-basic", ".explorer-metrics",
        ".explorer-metrics td", ".explorer-metrics th", ".explorer-metrics caption"))
    return (f"<style>"
            f"{s} {{container-type: inline-size; width: 100%; overflow: visible}} "
            f"{s} .explorer-grid {{display: grid; grid-template-columns: {column}px minmax(0, {width}px); "
            f"grid-template-areas: {areas}; column-gap: {GAP_PX}px; row-gap: 4px; align-items: start; "
            f"justify-content: start; overflow: visible}} "
            f"@container (max-width: {wide - 1}px) {{ {s} .explorer-grid {{grid-template-columns: "
            f"{column}px minmax(0, 1fr); grid-template-areas: \"controls metrics\" \"plot plot\"}} }} "
            f"@container (max-width: {beside - 1}px) {{ {s} .explorer-grid {{grid-template-columns: "
            f"minmax(0, 1fr); grid-template-areas: \"controls\" \"metrics\" \"plot\"}} }} "
            f"{s} .explorer-controls {{grid-area: controls; width: {column}px; max-width: 100%; overflow: visible}} "
            f"{s} .explorer-metrics {{grid-area: metrics; min-width: 0; min-height: {8 * px}px}} "
            f"{s} .explorer-plotbox {{grid-area: plot; min-width: 0; overflow: visible}} "
            f"{s} img.explorer-plot {{width: {width}px; max-width: 100%; height: auto; "
            f"aspect-ratio: {width} / {height}; object-fit: contain}} "
            f"{s} .explorer-placeholder {{width: {width}px; max-width: 100%; aspect-ratio: {width} / {height}; "
            f"align-items: center; justify-content: center; border: 1px dashed {FAIL_COLOR}; "
            f"box-sizing: border-box; padding: 24px; font-size: {px + 2}px; color: {FAIL_COLOR}; "
            f"text-align: center}} "
            f"{text} {{font-size: {px}px}} "
            f"{s} .explorer-title {{font-size: {title}px; font-weight: bold; line-height: 1.3}} "
            f"{s} .explorer-aside, {s} .explorer-status, {s} .explorer-list, {s} .explorer-metrics small "
            f"{{font-size: {note}px; line-height: 1.3}} "
            f"{s} .explorer-status {{color: #777}} "
            f"{s} .explorer-verdict {{line-height: 1.35}} "
            f"{s} .explorer-table td, {s} .explorer-table th {{padding: 0 10px 0 0; line-height: 1.3}} "
            f"{s} .explorer-table td + td {{white-space: nowrap}} "
            f"{s} .widget-toggle-button {{padding: 0 10px; min-width: 0}} "
            # ipywidgets gives every slider's handle a compositor layer of its own (will-change,
            # backface-visibility): a page of the five explorers had 30 layers, and each frame of a press
            # re-layered them all. A handle that moves by a key press is repainted just as fast.
            f"{s} .widget-slider .noUi-origin, {s} .widget-slider .noUi-connect {{will-change: auto}} "
            f"{s} .widget-slider .noUi-handle {{backface-visibility: visible}} "
            f"</style>")


def tabs_css(present=True):
    """Return the CSS of a Tab widget of explorers (class ``maneuver-tabs``): its tab titles in the
    explorers' type size, each tab as wide as its title (none cut short)."""
    px = FONT_PX[present]
    # !important: the widgets' own rule gives every tab a fixed width (144 px) that cuts long titles.
    return (f"<style>.maneuver-tabs .lm-TabBar-tab, .maneuver-tabs .p-TabBar-tab {{font-size: {px}px; "
            f"flex: 0 0 auto !important; max-width: none !important; min-width: 0 !important; line-height: 1.6}} "
            f".maneuver-tabs .lm-TabBar-tabLabel, .maneuver-tabs .p-TabBar-tabLabel {{overflow: visible}}</style>")
