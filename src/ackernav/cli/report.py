"""``ackernav report RUN_DIR [RUN_DIR ...] -o report.html``: one static HTML page (plots
embedded) over experiment run folders; two folders are compared (before, after)."""

from __future__ import annotations

import argparse

from ackernav.cli._common import Commands, emit, non_negative_int

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``report``."""
    p = commands.command("report", "one static HTML page over experiment run folders: "
                         "outcome classes beside the thesis, rates with 95 % intervals, "
                         "breakdown by factor, histograms, the worst trials with their "
                         "re-run commands; two folders: before / after")
    p.add_argument("runs", nargs="+", metavar="RUN_DIR",
                   help="run folders of one experiment (results.jsonl inside)")
    p.add_argument("-o", "--output", default="report.html", help="HTML file to write")
    p.add_argument("--worst", type=non_negative_int, default=3, metavar="N",
                   help="trajectory thumbnails of the N worst trials per run (default 3)")
    p.add_argument("--no-rerun", action="store_true",
                   help="draw only trajectories already cached in RUN_DIR/traces (the "
                        "worst trials are otherwise re-run once from their settings)")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_report)


def _report(args: argparse.Namespace) -> int:
    from ackernav.report import build_report, load_runs

    runs = load_runs(args.runs)
    summary = build_report(runs, args.output, worst_n=args.worst, rerun=not args.no_rerun)
    human = (f"report: {summary['report']} ({summary['html_bytes'] / 1e6:.2f} MB, "
             f"{summary['experiment']}, trials {summary['trials']}, "
             f"{summary['report_s']:.1f} s, {summary['report_cpu_s']:.1f} s CPU)")
    for message in summary["skipped_lines"]:
        human += f"\nskipped {message}"
    emit(summary, args.json, human)
    return 0
