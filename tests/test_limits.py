"""Size guards: the limit, the message, and the ways to raise it."""

from __future__ import annotations

import os

import pytest

from ackernav.errors import ConfigError
from ackernav.limits import (
    DEFAULT_MAX_GRID_CELLS,
    GRID_CELLS_ENV,
    SizeLimitError,
    check_grid_cells,
    check_obstacle_count,
    max_grid_cells,
    raised_limits,
)
from ackernav.maps.grid import GridGeometry
from ackernav.maps.raster import grid_geometry_for


def test_the_message_names_the_grid_the_limit_and_how_to_raise_it() -> None:
    with pytest.raises(SizeLimitError) as info:
        check_grid_cells(60_000, 20_000, "s.yaml: map", "use a coarser resolution")
    msg = str(info.value)
    assert msg.startswith("s.yaml: map: 60000 x 20000 = 1.2e+09 cells exceeds the limit of "
                          "5e+07 cells; use a coarser resolution, or raise the limit")
    assert "--max-grid-cells" in msg and GRID_CELLS_ENV in msg
    check_grid_cells(5000, 10_000, "ok")  # exactly the default limit passes


def test_raised_limits_apply_inside_the_block_only(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(GRID_CELLS_ENV, raising=False)
    with raised_limits(grid_cells=10):
        assert max_grid_cells() == 10
        with pytest.raises(SizeLimitError):
            GridGeometry(4, 3, 0.1, 0.0, 0.0)
        with pytest.raises(SizeLimitError, match="obstacles exceed"), \
                raised_limits(obstacles=2):
            check_obstacle_count(3, "s.yaml")
    assert GRID_CELLS_ENV not in os.environ
    assert max_grid_cells() == DEFAULT_MAX_GRID_CELLS


@pytest.mark.parametrize("text", ["abc", "0", "-5", "1.5e"])
def test_a_bad_environment_value_is_a_clear_error(monkeypatch: pytest.MonkeyPatch,
                                                  text: str) -> None:
    monkeypatch.setenv(GRID_CELLS_ENV, text)
    with pytest.raises(ConfigError, match=f"environment variable {GRID_CELLS_ENV}"):
        max_grid_cells()


def test_grid_geometry_refuses_non_finite_and_oversized_grids() -> None:
    with pytest.raises(SizeLimitError, match=r"at 0\.0005 m a cell over 100 x 100 m"):
        grid_geometry_for((0, 0, 100, 100), 0.0005)
    with pytest.raises(SizeLimitError, match="exceeds the limit"):
        grid_geometry_for((-1e5, -1e5, 1e5, 1e5), 0.05)
    for bounds, res, msg in [((0, 0, 1, 1), float("nan"), "resolution_m"),
                             ((0, 0, float("inf"), 1), 0.05, "must be finite"),
                             ((0, 0, 1, 1), 1e-320, "grid size is not finite")]:
        with pytest.raises(ConfigError, match=msg):
            grid_geometry_for(bounds, res)
    with pytest.raises(ConfigError, match="origin must be finite"):
        GridGeometry(2, 2, 0.1, float("nan"), 0.0)
