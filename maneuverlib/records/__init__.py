"""Assignment M1: read a measured trial record and evaluate it with the simulator's metrics.

One module per step (docs/model.md §12):

- :mod:`.geodesy`: GNSS fixes to a local plane tangent to WGS-84, and back;
- :mod:`.cleaning`: :class:`Record`, :class:`RecordError`, :func:`read_record`, :func:`clean_record`;
- :mod:`.execute`: :func:`detect_execute`, the start of the rudder movement;
- :mod:`.evaluation`: :func:`evaluate` (circle and zig-zag metrics, checked);
- :mod:`.nomoto`: :func:`fit_nomoto`, K and T of a first-order model;
- :mod:`.synthetic`: the shipped synthetic records, made by the simulator (not imported here).
"""
from .cleaning import Record, RecordError, clean_record, read_record, smoothing_window_s
from .evaluation import (
                         RecordEvaluation,
                         approach_heading_deg,
                         circle_metrics,
                         evaluate,
                         evaluate_circle,
                         evaluate_zigzag,
                         zigzag_metrics,
)
from .execute import Execute, detect_execute
from .geodesy import to_lat_lon, to_local_metres
from .nomoto import NomotoFit, fit_nomoto, nomoto_heading

__all__ = [
    "Execute", "NomotoFit", "Record", "RecordError", "RecordEvaluation", "approach_heading_deg",
    "circle_metrics", "clean_record", "detect_execute", "evaluate", "evaluate_circle", "evaluate_zigzag",
    "fit_nomoto", "nomoto_heading", "read_record", "smoothing_window_s", "to_lat_lon", "to_local_metres",
    "zigzag_metrics",
]
