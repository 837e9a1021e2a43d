"""A simulated run's folder: ``summary.json``, ``trace.npz`` and the pictures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ackernav.io import write_json
from ackernav.sim.trace import Trace
from ackernav.world.model import World

__all__ = ["write_run"]


def write_run(out_dir: Path, summary: dict[str, Any], world: World, trace: Trace,
              gif: bool = False) -> None:
    """Write the summary, the trace and ``run.png`` (and ``run.gif``), each atomically."""
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / "summary.json", summary)
    trace.save(out_dir / "trace.npz")
    from ackernav.viz.run import save_run_gif, save_run_png

    save_run_png(world, trace, out_dir / "run.png")
    if gif:
        save_run_gif(world, trace, out_dir / "run.gif")
