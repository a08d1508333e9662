"""Kinematic reports on a robot (embedded model or URDF) and derivative sweeps.

Used by the ``screwjet`` command (:mod:`screwjet.cli`); one module per concept, their
public names gathered here:

- :func:`resolve` turns a robot name (:data:`screwjet.models.NAMES`) or a URDF (path or
  XML) with optional base and tip links into a :class:`Target` (:mod:`.report_target`);
- :func:`build_report` computes the report at a configuration: the text and the same
  numbers as a JSON-ready dict (:mod:`.report_text`);
- :func:`write_plots` draws the PNG figures (matplotlib, Agg backend; :mod:`.report_plots`);
- :func:`sweep` evaluates derivative statistics over random configurations and streams
  them into a Parquet, CSV or NPZ file written atomically (:mod:`.report_sweep`), or
  shards them over a Dask cluster (:mod:`.sweep_dask`).
"""

from __future__ import annotations

from .report_plots import fitted_slope, path_motion, taylor_errors, write_plots
from .report_sweep import SAMPLE_BLOCK, sample_configurations, sweep, sweep_columns
from .report_target import Target, resolve
from .report_text import (
    FD_CHECK_BYTES,
    FRAMES,
    Report,
    build_report,
    finite_difference_check,
    sample_motion,
)

__all__ = [
    "FD_CHECK_BYTES",
    "FRAMES",
    "SAMPLE_BLOCK",
    "Report",
    "Target",
    "build_report",
    "finite_difference_check",
    "fitted_slope",
    "path_motion",
    "resolve",
    "sample_configurations",
    "sample_motion",
    "sweep",
    "sweep_columns",
    "taylor_errors",
    "write_plots",
]
