"""Assemble the report page: one self-contained HTML file (pictures as data URIs, no
scripts, no server) written atomically."""

from __future__ import annotations

import base64
import html
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ackernav.io import atomic_write_text
from ackernav.report import plots
from ackernav.report.runs import Run, classes_of, outcome_of, spec_of
from ackernav.report.stats import class_counts, factor_table, numbers, rate, worst
from ackernav.report.traces import rerun_command, rerun_outcome, trace_folder

__all__ = ["HISTOGRAMS", "build_report"]

#: Per experiment: (record key, label) of the histograms.
HISTOGRAMS: dict[str, tuple[tuple[str, str], ...]] = {
    "parking": (("lateral_offset_m", "final lateral offset (m)"),
                ("longitudinal_offset_m", "final longitudinal offset (m)"),
                ("heading_error_deg", "final heading error (deg)"),
                ("time_s", "manoeuvre time (s)")),
    "avoidance": (("true_final_error_m", "true final error (m)"),
                  ("true_final_yaw_error_deg", "true final yaw error (deg)"),
                  ("time_to_goal_s", "time to goal (s)"),
                  ("min_clearance_m", "min clearance (m)")),
    "localization": (("localization_rms_m", "closed loop: AMCL error RMS (m)"),
                     ("navigation_pose_rms_m", "closed loop: refined pose error RMS (m)"),
                     ("true_final_error_m", "closed loop: true final error (m)")),
}
HISTOGRAMS["parking_sweep"] = HISTOGRAMS["parking"]
HISTOGRAMS["lab"] = HISTOGRAMS["avoidance"]
#: Per experiment: the record key that splits a run into groups of bars.
GROUP_KEY = {"parking": "method", "parking_sweep": "method", "avoidance": "config",
             "lab": "config", "localization": "kind"}

_STYLE = """body{font-family:sans-serif;margin:24px;max-width:1100px;color:#222}
h1{font-size:26px}h2{font-size:20px;border-bottom:1px solid #ccc;padding-top:12px}
table{border-collapse:collapse;margin:8px 0;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#f2f2f2}
td:first-child,th:first-child{text-align:left}.warn{color:#a40000}
.thumbs{display:flex;flex-wrap:wrap;gap:14px}.thumb{width:340px;font-size:12px}
.thumb img{width:340px;border:1px solid #ccc}code{font-size:11px;word-break:break-all}
.row{display:flex;flex-wrap:wrap;gap:16px;align-items:flex-start}"""


def _img(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def _e(value: Any) -> str:
    return html.escape(str(value))


def _pct(r: Mapping[str, Any]) -> str:
    if r["rate"] is None:
        return "-"
    lo, hi = r["ci95"]
    return f"{r['rate']:.2f} [{lo:.2f}, {hi:.2f}]"


def _thesis_counts(run: Run) -> dict[str, int] | None:
    """The thesis's class counts over the experiments / routes this run has."""
    from ackernav.experiments.thesis import avoidance_row, parking_counts

    if run.kind == "parking":
        from ackernav.experiments.parking import EXPERIMENTS
        from ackernav.experiments.thesis import PARKING_REAL, PARKING_VIRTUAL

        names = {str(r.get("experiment")) for r in run.records} & set(EXPERIMENTS)
        total: dict[str, int] = {}
        for name in names:
            e = EXPERIMENTS[name]
            table = PARKING_VIRTUAL if e["group"] == "virtual" else PARKING_REAL
            for k, v in parking_counts(table, (e["thesis"],)).items():
                if k in classes_of("parking"):
                    total[k] = total.get(k, 0) + int(v)
        return total or None
    if run.kind == "avoidance":
        from ackernav.experiments.thesis import AVOIDANCE_RUNS

        routes = {str(r.get("route")) for r in run.records} & set(AVOIDANCE_RUNS)
        total = {}
        for route in routes:
            for k in classes_of("avoidance"):
                total[k] = total.get(k, 0) + int(avoidance_row(route)[k])
        return total or None
    return None


def _groups(runs: Sequence[Run]) -> dict[str, list[Mapping[str, Any]]]:
    """Bars to draw: per run (two runs) or per method / controller (one run)."""
    if len(runs) > 1:
        return {r.name: list(r.records) for r in runs}
    run = runs[0]
    key = GROUP_KEY[run.kind]
    out: dict[str, list[Mapping[str, Any]]] = {}
    for rec in run.records:
        spec = spec_of(rec)
        out.setdefault(str(rec.get(key, spec.get(key, "all"))), []).append(rec)
    return out


def _classes_section(runs: Sequence[Run]) -> list[str]:
    kind = runs[0].kind
    classes = classes_of(kind)
    groups = {g: class_counts(kind, rs) for g, rs in _groups(runs).items()}
    thesis = _thesis_counts(runs[0])
    if thesis is not None:
        groups["thesis"] = {c: thesis.get(c, 0) for c in classes}
    head = "".join(f"<th>{_e(c)}</th>" for c in classes)
    body = "".join(f"<tr><td>{_e(g)}</td>" + "".join(f"<td>{counts.get(c, 0)}</td>"
                                                     for c in classes)
                   + f"<td>{sum(counts.values())}</td></tr>" for g, counts in groups.items())
    note = ("<p>thesis: its tables, over the same experiments" if thesis is not None else
            "<p>the thesis has no table for this experiment") + "</p>"
    return ["<h2>Outcome classes</h2>", '<div class="row">',
            _img(plots.class_bars(classes, groups, "outcome classes"), "outcome classes"),
            f"<div><table><tr><th>group</th>{head}<th>n</th></tr>{body}</table>{note}</div>",
            "</div>"]


def _rates_section(runs: Sequence[Run]) -> list[str]:
    kind = runs[0].kind
    rows = {g: rate(kind, rs) for g, rs in _groups(runs).items()}
    if len(runs) == 1:
        rows["all"] = rate(kind, list(runs[0].records))
    body = "".join(f"<tr><td>{_e(g)}</td><td>{r['successes']}</td><td>{r['trials']}</td>"
                   f"<td>{_pct(r)}</td></tr>" for g, r in rows.items())
    return ["<h2>Success rates with 95 % confidence intervals</h2>", '<div class="row">',
            _img(plots.rate_bars(rows, "success rate (Wilson 95 % interval)", "rate"),
                 "success rates"),
            "<div><table><tr><th>group</th><th>successes</th><th>trials</th>"
            f"<th>rate [95 % CI]</th></tr>{body}</table></div></div>"]


def _factors_section(runs: Sequence[Run]) -> list[str]:
    kind = runs[0].kind
    out = ["<h2>Breakdown by factor</h2>"]
    tables = {r.name: factor_table(kind, list(r.records)) for r in runs}
    factors = sorted({f for t in tables.values() for f in t})
    if not factors:
        return [*out, "<p>every trial has the same factors</p>"]
    for factor in factors:
        values = sorted({v for t in tables.values() for v in t.get(factor, {})})
        head = "".join(f"<th>{_e(r.name)}: rate [95 % CI] (n)</th>" for r in runs)
        body = "".join(
            f"<tr><td>{_e(v)}</td>" + "".join(
                f"<td>{_pct(t[factor][v])} ({t[factor][v]['trials']})</td>"
                if v in t.get(factor, {}) else "<td>-</td>" for t in tables.values())
            + "</tr>" for v in values)
        first = tables[runs[-1].name].get(factor, {})
        pic = _img(plots.rate_bars(first, f"{factor} ({runs[-1].name})", "success rate"),
                   f"breakdown by {factor}") if first else ""
        out += [f"<h3>{_e(factor)}</h3>", '<div class="row">', pic,
                f"<table><tr><th>{_e(factor)}</th>{head}</tr>{body}</table></div>"]
    return out


def _histograms_section(runs: Sequence[Run]) -> list[str]:
    kind = runs[0].kind
    series = {label: {r.name: numbers(r.records, key) for r in runs}
              for key, label in HISTOGRAMS[kind]}
    if not any(v for s in series.values() for v in s.values()):
        return ["<h2>Final errors and manoeuvre times</h2>", "<p>no values recorded</p>"]
    return ["<h2>Final errors and manoeuvre times</h2>",
            _img(plots.histograms(series), "histograms")]


def _thumb(run: Run, rec: Mapping[str, Any], rerun: bool) -> str:
    failed = ""
    try:
        folder = trace_folder(run.path, run.kind, rec, rerun)
    except Exception as exc:  # a trial that cannot be re-run here still gets its entry
        folder, failed = None, f"{type(exc).__name__}: {exc}"
    picture = (f"<p>(no trajectory: the re-run failed: {_e(failed)})</p>" if failed else
               "<p>(no trajectory: not re-run, --no-rerun)</p>" if not rerun else
               "<p>(no trajectory: this experiment draws none, or the record keeps no "
               "settings)</p>")
    again = ""
    if folder is not None:
        from ackernav.report.thumbnail import thumbnail_png

        picture = _img(thumbnail_png(folder / "run.png"), f"trajectory of {rec['trial_id']}")
        re_out = rerun_outcome(folder)
        same = "same" if re_out == rec.get("outcome") else "DIFFERS from the record"
        again = f"<br>re-run outcome: {_e(re_out)} ({same})"
    cmd = rerun_command(run.kind, rec)
    return (f'<div class="thumb">{picture}<b>{_e(rec["trial_id"])}</b><br>seed '
            f'{_e(rec.get("seed"))}, outcome {_e(outcome_of(run.kind, rec))}'
            + (f", error {_e(rec['error'])}" if "error" in rec else "") + again
            + (f"<br>re-run: <code>{_e(cmd)}</code>" if cmd else "") + "</div>")


def _worst_section(runs: Sequence[Run], n: int, rerun: bool) -> list[str]:
    out = ["<h2>Worst trials</h2>"]
    for run in runs:
        picked = worst(run.kind, list(run.records), n)
        out += [f"<h3>{_e(run.name)}</h3>", '<div class="thumbs">',
                *[_thumb(run, rec, rerun) for rec in picked], "</div>"]
    return out


def _comparison_section(runs: Sequence[Run]) -> list[str]:
    before, after = runs[0], runs[-1]
    kind = before.kind
    a, b = rate(kind, list(before.records)), rate(kind, list(after.records))
    old = {r["trial_id"]: outcome_of(kind, r) for r in before.records}
    changed = [(r["trial_id"], old[r["trial_id"]], outcome_of(kind, r)) for r in after.records
               if r["trial_id"] in old and old[r["trial_id"]] != outcome_of(kind, r)]
    rows = "".join(f"<tr><td>{_e(t)}</td><td>{_e(x)}</td><td>{_e(y)}</td></tr>"
                   for t, x, y in changed[:50])
    delta = (b["rate"] - a["rate"]) if a["rate"] is not None and b["rate"] is not None else None
    return ["<h2>Comparison: before and after</h2>",
            f"<p>before <b>{_e(before.name)}</b>: {_pct(a)} (n={a['trials']}); after "
            f"<b>{_e(after.name)}</b>: {_pct(b)} (n={b['trials']}); change "
            f"{'-' if delta is None else f'{delta:+.2f}'}. Trials in both: "
            f"{sum(1 for r in after.records if r['trial_id'] in old)}, of which "
            f"{len(changed)} changed class.</p>",
            "<table><tr><th>trial</th><th>before</th><th>after</th></tr>" + rows + "</table>"
            if changed else ""]


def _runs_section(runs: Sequence[Run]) -> list[str]:
    rows = []
    for r in runs:
        spec = next((spec_of(x) for x in r.records if spec_of(x)), {})
        settings = ", ".join(f"{k} {spec[k]}" for k in ("pose_source", "noise", "max_time_s",
                                                       "profile") if k in spec)
        rows.append(f"<tr><td>{_e(r.path)}</td><td>{_e(r.kind)}</td><td>{len(r.records)}"
                    f"</td><td>{_e(settings)}</td></tr>")
    warn = [f'<p class="warn">{_e(m)}</p>' for r in runs for m in r.skipped]
    return ["<table><tr><th>run folder</th><th>experiment</th><th>trials</th><th>settings"
            "</th></tr>" + "".join(rows) + "</table>", *warn]


def build_report(runs: Sequence[Run], out: str | Path, worst_n: int = 3,
                 rerun: bool = True) -> dict[str, Any]:
    """Write the page for ``runs`` (one, or two to compare) to ``out``; return its figures.
    ``worst_n`` thumbnails per run; ``rerun`` re-runs worst trials that have no cached
    trajectory yet."""
    t0, c0 = time.perf_counter(), time.process_time()
    kind = runs[0].kind
    title = f"ackernav report: {kind}"
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{_e(title)}</title>"
             f"<style>{_STYLE}</style></head><body>", f"<h1>{_e(title)}</h1>",
             *_runs_section(runs), *_classes_section(runs), *_rates_section(runs),
             *_factors_section(runs), *_histograms_section(runs),
             *_worst_section(runs, worst_n, rerun)]
    if len(runs) > 1:
        parts += _comparison_section(runs)
    parts.append("</body></html>")
    text = "\n".join(parts)
    atomic_write_text(out, text)
    return {"report": str(out), "experiment": kind, "runs": [str(r.path) for r in runs],
            "trials": [len(r.records) for r in runs], "html_bytes": len(text.encode()),
            "skipped_lines": [m for r in runs for m in r.skipped],
            "report_s": time.perf_counter() - t0, "report_cpu_s": time.process_time() - c0,
            "worst": worst_n, "rerun": rerun}
