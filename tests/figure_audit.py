"""Figures that hide no data: an audit of every pyplot figure a notebook draws, run inside its kernel.

How. `prelude(path)` is the source of a cell run before the notebook's first cell (it is not added to
the notebook). It registers an IPython ``post_execute`` callback ahead of the inline backend's own
(which shows and closes the figures after each cell), so every open figure is inspected once, fully
laid out, just before it becomes a PNG. The findings go to a JSON file at `path` (a list of
{"cell": execution count, "figure": its titles, "problem": what is wrong}).

What is a problem, in display coordinates (pixels of the drawn figure):
- a legend box that holds a data point: a vertex of a visible line, a point along one of its
  segments (sampled every 3 px), or a scatter point, of any axes of the figure, inside that axes;
- a text label (``ax.text``, ``ax.annotate``) over such a data point, or over another label or a
  legend;
- data outside the axis limits: a line or scatter point in data coordinates beyond xlim / ylim.
A point on a box's edge (within 1 px) does not count. Bars, patches and images are not inspected.
"""
import json
import weakref

import numpy as np

STEP_PX = 3.0
EDGE_PX = 1.0


def _in_axes_points(ax):
    """Return the display coordinates (n x 2) of the data drawn in ax that lie inside its area."""
    from matplotlib.collections import PathCollection
    chunks = []
    for line in ax.get_lines():
        if not line.get_visible() or line.get_alpha() == 0:
            continue
        xy = np.asarray(line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float)))
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) == 0:
            continue
        if line.get_linestyle() not in ("None", "none", "", " ") and len(xy) > 1:
            seg = np.diff(xy, axis=0)
            n = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / STEP_PX)).astype(int)
            n = np.minimum(n, 2000)
            parts = [xy[k] + np.outer(np.arange(n[k]) / n[k], seg[k]) for k in range(len(seg))]
            xy = np.vstack(parts + [xy[-1:]])
        chunks.append(xy)
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_visible() and len(coll.get_offsets()):
            off = coll.get_offset_transform().transform(np.asarray(coll.get_offsets(), dtype=float))
            chunks.append(off[np.isfinite(off).all(axis=1)])
    if not chunks:
        return np.empty((0, 2))
    pts = np.vstack(chunks)
    box = ax.get_window_extent()
    inside = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1))
    return pts[inside]


def _holds(box, pts):
    """Return how many points lie inside box, more than EDGE_PX from its edges."""
    if len(pts) == 0:
        return 0
    return int(((pts[:, 0] > box.x0 + EDGE_PX) & (pts[:, 0] < box.x1 - EDGE_PX)
                & (pts[:, 1] > box.y0 + EDGE_PX) & (pts[:, 1] < box.y1 - EDGE_PX)).sum())


def _overlap(a, b):
    """Return whether two boxes overlap by more than EDGE_PX in both directions."""
    return (min(a.x1, b.x1) - max(a.x0, b.x0) > EDGE_PX) and (min(a.y1, b.y1) - max(a.y0, b.y0) > EDGE_PX)


def _outside_limits(ax):
    """Return a description of the data-coordinate data beyond ax's limits, or None."""
    from matplotlib.collections import PathCollection
    xs, ys = [], []
    for line in ax.get_lines():
        if line.get_visible() and line.get_transform() is ax.transData:
            xy = np.asarray(line.get_xydata(), dtype=float)
            xs.append(xy[:, 0])
            ys.append(xy[:, 1])
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_offset_transform() is ax.transData:
            off = np.asarray(coll.get_offsets(), dtype=float)
            if len(off):
                xs.append(off[:, 0])
                ys.append(off[:, 1])
    problems = []
    for name, values, lim in (("x", xs, ax.get_xlim()), ("y", ys, ax.get_ylim())):
        if not values:
            continue
        v = np.concatenate(values)
        v = v[np.isfinite(v)]
        if len(v) == 0:
            continue
        lo, hi = sorted(lim)
        tol = 1e-9 * max(hi - lo, 1e-300)
        if v.min() < lo - tol or v.max() > hi + tol:
            problems.append(f"{name} data [{v.min():.4g}, {v.max():.4g}] beyond {name}lim ({lo:.4g}, {hi:.4g})")
    return "; ".join(problems) or None


def inspect_figure(fig):
    """Return the problems of a figure: legends or labels over data or each other, data beyond limits."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    axes = [ax for ax in fig.axes if ax.get_visible()]
    points = np.vstack([_in_axes_points(ax) for ax in axes] or [np.empty((0, 2))])
    legends = [(f"legend of '{ax.get_title()}'", ax.get_legend()) for ax in axes if ax.get_legend()]
    legends += [("figure legend", leg) for leg in fig.legends]
    problems = []
    boxes = []
    for name, legend in legends:
        if not legend.get_visible():
            continue
        box = legend.get_window_extent(renderer)
        n = _holds(box, points)
        if n:
            problems.append(f"{name} covers {n} data points")
        boxes.append((name, box))
    for ax in axes:
        for text in ax.texts:
            if not text.get_visible() or not text.get_text().strip():
                continue
            box = text.get_window_extent(renderer)
            label = f"label '{text.get_text()}'"
            n = _holds(box, points)
            if n:
                problems.append(f"{label} covers {n} data points")
            for other_name, other in boxes:
                if _overlap(box, other):
                    problems.append(f"{label} overlaps {other_name}")
            boxes.append((label, box))
        outside = _outside_limits(ax)
        if outside:
            problems.append(f"axes '{ax.get_title()}': {outside}")
    return problems


def install(path):
    """Register the audit on this IPython kernel; findings are written to path as JSON."""
    from IPython import get_ipython
    from matplotlib._pylab_helpers import Gcf
    findings = []
    seen = weakref.WeakSet()
    shell = get_ipython()

    def audit():
        for manager in Gcf.get_all_fig_managers():
            fig = manager.canvas.figure
            if fig in seen:
                continue
            seen.add(fig)
            titles = " | ".join(t for t in [fig.get_suptitle()] + [a.get_title() for a in fig.axes] if t)
            try:
                problems = inspect_figure(fig)
            except Exception as error:  # an audit that cannot run is a finding, not a silent pass
                problems = [f"audit failed: {error!r}"]
            for problem in problems:
                findings.append({"cell": shell.execution_count, "figure": titles, "problem": problem})
        with open(path, "w", encoding="utf-8") as f:
            json.dump(findings, f)

    shell.events.register("post_execute", audit)
    audit()


def prelude(path):
    """Return the source of the cell that installs the audit (run before a notebook's first cell)."""
    from pathlib import Path
    here = str(Path(__file__).resolve().parent)
    return (f"import sys as _s; _s.path.insert(0, {here!r}); import figure_audit as _fa; "
            f"_s.path.remove({here!r}); _fa.install({str(path)!r}); del _s, _fa")
