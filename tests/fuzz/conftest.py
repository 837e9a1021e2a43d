"""Print the fuzz outcomes per input family at the end of the session."""

from __future__ import annotations

from typing import Any

from tests.fuzz._harness import TALLY


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """One line per family: how many cases ended in each outcome."""
    if not TALLY:
        return
    terminalreporter.section("fuzz outcomes")
    total: dict[str, int] = {}
    for family in sorted(TALLY):
        counts = TALLY[family]
        for k, v in counts.items():
            total[k] = total.get(k, 0) + v
        terminalreporter.write_line(
            f"{family}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    terminalreporter.write_line("all: " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())))
