"""Size guards, checked before anything large is allocated: grid cells and scene obstacles.

A grid or scene beyond a limit is refused with a :class:`SizeLimitError` that names what was
asked for, the limit, and how to raise it: the environment variables
``ACKERNAV_MAX_GRID_CELLS`` / ``ACKERNAV_MAX_OBSTACLES`` or, on the command line,
``ackernav --max-grid-cells N`` / ``--max-obstacles N`` (before the command). The variables
are read at each check, so worker processes inherit a raised limit.

Example::

    check_grid_cells(width, height, "scene.yaml: grid at 0.0005 m over 27 x 9 m")
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterator

from ackernav.errors import ConfigError

__all__ = ["DEFAULT_MAX_GRID_CELLS", "DEFAULT_MAX_OBSTACLES", "GRID_CELLS_ENV", "OBSTACLES_ENV",
           "SizeLimitError", "check_grid_cells", "check_obstacle_count", "max_grid_cells",
           "max_obstacles", "raised_limits"]

#: 50 million cells: a 350 m square at 5 cm. Planning on a grid takes about 115 bytes a cell
#: (grid, inflation, costmap, search tables: measured on ``plan``), so about 6 GB.
DEFAULT_MAX_GRID_CELLS = 50_000_000
#: Obstacles in one scene: a scene this size loads in well under a minute.
DEFAULT_MAX_OBSTACLES = 100_000
GRID_CELLS_ENV = "ACKERNAV_MAX_GRID_CELLS"
OBSTACLES_ENV = "ACKERNAV_MAX_OBSTACLES"


class SizeLimitError(ConfigError):
    """A grid, image or scene is larger than the configured limit (names it and the limit)."""


def _limit(env: str, default: int) -> int:
    text = os.environ.get(env)
    if text is None or text.strip() == "":
        return default
    try:
        value = int(float(text)) if any(c in text for c in ".eE") else int(text)
    except (ValueError, OverflowError):
        raise ConfigError(f"environment variable {env}: expected a whole number >= 1, "
                          f"got {text!r}") from None
    if value < 1:
        raise ConfigError(f"environment variable {env}: must be >= 1, got {text!r}")
    return value


def max_grid_cells() -> int:
    """The grid-cell limit now in force (``ACKERNAV_MAX_GRID_CELLS`` or the default)."""
    return _limit(GRID_CELLS_ENV, DEFAULT_MAX_GRID_CELLS)


def max_obstacles() -> int:
    """The obstacle-count limit now in force (``ACKERNAV_MAX_OBSTACLES`` or the default)."""
    return _limit(OBSTACLES_ENV, DEFAULT_MAX_OBSTACLES)


def _how_to_raise(option: str, env: str) -> str:
    return f"raise the limit with 'ackernav {option} N COMMAND ...' or {env}=N"


def check_grid_cells(width: float, height: float, what: str, advice: str = "") -> None:
    """Refuse a ``width`` x ``height`` grid over the limit; ``what`` names the grid (file,
    key, resolution), ``advice`` the usual fix (a coarser resolution, a smaller box)."""
    limit = max_grid_cells()
    if not (math.isfinite(width) and math.isfinite(height)):
        raise SizeLimitError(f"{what}: the grid size is not finite ({width} x {height} cells)")
    cells = width * height
    if cells > limit:
        fix = f"{advice}, or " if advice else ""
        raise SizeLimitError(
            f"{what}: {width:.0f} x {height:.0f} = {cells:.3g} cells exceeds the limit of "
            f"{limit:.3g} cells; {fix}{_how_to_raise('--max-grid-cells', GRID_CELLS_ENV)}")


def check_obstacle_count(count: int, where: str) -> None:
    """Refuse a scene with more than the limit's obstacles (before any geometry is built)."""
    limit = max_obstacles()
    if count > limit:
        raise SizeLimitError(
            f"{where}: {count} obstacles exceed the limit of {limit}; "
            f"{_how_to_raise('--max-obstacles', OBSTACLES_ENV)}")


@contextlib.contextmanager
def raised_limits(grid_cells: int | None = None, obstacles: int | None = None) -> Iterator[None]:
    """Set the limits (through the environment, so worker processes see them) for the
    ``with`` block; ``None`` leaves a limit as it is."""
    saved = {k: os.environ.get(k) for k in (GRID_CELLS_ENV, OBSTACLES_ENV)}
    try:
        for env, value in ((GRID_CELLS_ENV, grid_cells), (OBSTACLES_ENV, obstacles)):
            if value is not None:
                if value < 1:
                    raise ConfigError(f"{env}: must be >= 1, got {value}")
                os.environ[env] = str(int(value))
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
