"""The instructor explorers of notebooks 04-08, by the name the lessons import them under.

One module per family: :mod:`.run_explorer` (04), :mod:`.variant_explorer` (05),
:mod:`.trial_explorers` (06 circle, 07 zig-zag), :mod:`.stability_explorer` (08); their base is
:mod:`.explorer_base` and their widgets and styles are :mod:`.controls`. Every explorer has a
*projector* toggle (presentation mode) and lays itself out to the width of the output area.
"""
from .explorer_base import COALESCE_S, EXPECTED_ERRORS, IMO_COLOR, KEPT_COLOR, Explorer
from .run_explorer import RunExplorer
from .stability_explorer import StabilityExplorer
from .trial_explorers import MEANINGFUL_OVERSHOOT_DEG, CircleExplorer, ZigzagExplorer
from .variant_explorer import GROUP_NAMES, VARIANT_METRIC_NAMES, VariantExplorer

ALL = (RunExplorer, VariantExplorer, CircleExplorer, ZigzagExplorer, StabilityExplorer)

__all__ = ["ALL", "COALESCE_S", "EXPECTED_ERRORS", "IMO_COLOR", "KEPT_COLOR", "MEANINGFUL_OVERSHOOT_DEG",
           "GROUP_NAMES", "VARIANT_METRIC_NAMES", "CircleExplorer", "Explorer", "RunExplorer", "StabilityExplorer",
           "VariantExplorer", "ZigzagExplorer"]
