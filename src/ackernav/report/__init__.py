"""``ackernav report``: one static HTML page (plots embedded) over experiment run folders."""

from ackernav.report.html import build_report
from ackernav.report.runs import Run, load_run, load_runs

__all__ = ["Run", "build_report", "load_run", "load_runs"]
