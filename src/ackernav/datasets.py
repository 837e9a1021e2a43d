"""The public datasets of the tests and benchmarks (CARMEN logs, g2o graphs, a ROS 1 bag, an
OpenStreetMap extract): the repository's ``data/`` folder, or ``$ACKERNAV_DATA``."""

from __future__ import annotations

import os
from pathlib import Path

from ackernav.errors import ConfigError

__all__ = ["ENV_VAR", "data_dir", "dataset"]

#: Environment variable naming another datasets folder (same layout as ``data/``).
ENV_VAR = "ACKERNAV_DATA"


def data_dir() -> Path:
    """``$ACKERNAV_DATA`` when set, else ``data/`` of the checkout this package runs from (a
    clone or an editable install; the wheel ships no datasets)."""
    root = os.environ.get(ENV_VAR)
    if root:
        return Path(root).expanduser()
    return Path(__file__).resolve().parents[2] / "data"


def dataset(relative: str | Path) -> Path:
    """The file ``relative`` under :func:`data_dir`; a ``ConfigError`` naming it when absent."""
    path = data_dir() / relative
    if not path.exists():
        where = f"${ENV_VAR}" if os.environ.get(ENV_VAR) else "the repository's data/"
        raise ConfigError(
            f"dataset file {path} not found: {relative} ships in the repository's data/ "
            f"folder (searched {where}); run from a clone of the repository or set "
            f"{ENV_VAR} to a folder holding {relative}")
    return path
