"""The report's pictures, drawn by matplotlib (``ackernav[viz]``) and returned as PNG bytes
so the page embeds them (no files beside it)."""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["class_bars", "histograms", "rate_bars"]

#: Pixels per inch of every picture (small pages load fast and stay under a few MB).
DPI = 80
_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
_THESIS_COLOUR = "#7f7f7f"


def _plt() -> Any:
    try:
        import matplotlib
    except ImportError:
        from ackernav.errors import ConfigError

        raise ConfigError("report: matplotlib is not installed; pip install "
                          "'ackernav[viz]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    _plt().close(fig)
    return buf.getvalue()


def class_bars(classes: Sequence[str], groups: Mapping[str, Mapping[str, int]],
               title: str) -> bytes:
    """Share of trials per class, one bar per group (ours per method or run, the thesis's
    grey), with the count written on each bar."""
    plt = _plt()
    n = max(len(groups), 1)
    fig, ax = plt.subplots(figsize=(8.0, 0.5 + 0.45 * len(classes) * max(1.0, n / 2.5)))
    height = 0.8 / n
    for g, (label, counts) in enumerate(groups.items()):
        total = sum(counts.get(c, 0) for c in classes) or 1
        colour = _THESIS_COLOUR if label.startswith("thesis") else _COLOURS[g % len(_COLOURS)]
        ys = [i + g * height for i in range(len(classes))]
        shares = [counts.get(c, 0) / total for c in classes]
        ax.barh(ys, shares, height=height, color=colour, label=f"{label} (n={total})")
        for y, s, c in zip(ys, shares, classes, strict=True):
            if counts.get(c, 0):
                ax.text(s + 0.01, y, str(counts[c]), va="center", fontsize=7)
    ax.set_yticks([i + 0.4 - height / 2 for i in range(len(classes))], list(classes))
    ax.invert_yaxis()
    ax.set_xlim(0, 1.1)
    ax.set_xlabel("share of trials")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="lower right")
    return _png(fig)


def rate_bars(rows: Mapping[str, Mapping[str, Any]], title: str, ylabel: str) -> bytes:
    """Rates with their 95 % intervals as error bars, one bar per row label."""
    plt = _plt()
    labels = list(rows)
    fig, ax = plt.subplots(figsize=(max(4.0, 0.6 * len(labels) + 2.0), 3.0))
    rates = [rows[k]["rate"] or 0.0 for k in labels]
    # Clamped at 0: rounding may put a rate of 1.0 a hair above its interval's top.
    lo = [max(0.0, r - rows[k]["ci95"][0]) for k, r in zip(labels, rates, strict=True)]
    hi = [max(0.0, rows[k]["ci95"][1] - r) for k, r in zip(labels, rates, strict=True)]
    colours = [_COLOURS[i % len(_COLOURS)] for i in range(len(labels))]
    ax.bar(range(len(labels)), rates, yerr=[lo, hi], capsize=4, color=colours)
    ax.set_xticks(range(len(labels)), labels, rotation=30 if len(labels) > 4 else 0,
                  ha="right" if len(labels) > 4 else "center", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return _png(fig)


def histograms(series: Mapping[str, Mapping[str, Sequence[float]]], bins: int = 20) -> bytes:
    """One panel per metric, one outlined histogram per run on it."""
    plt = _plt()
    metrics = [m for m, runs in series.items() if any(len(v) for v in runs.values())]
    cols = min(len(metrics), 2) or 1
    rows = (len(metrics) + cols - 1) // cols or 1
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.6 * rows), squeeze=False)
    for ax in axes.flat[len(metrics):]:
        ax.axis("off")
    for ax, metric in zip(axes.flat, metrics, strict=False):
        for i, (run, values) in enumerate(series[metric].items()):
            if values:
                ax.hist(values, bins=bins, histtype="step", linewidth=1.5,
                        color=_COLOURS[i % len(_COLOURS)], label=f"{run} (n={len(values)})")
        ax.set_title(metric, fontsize=9)
        ax.set_ylabel("trials", fontsize=8)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return _png(fig)
