"""planning layer of ackernav (docs/architecture.md): analytic curves (Reeds-Shepp, Dubins), the
Nav2-style Hybrid-A* global planner, the cusp-keeping smoother and the path record.

Planners are chosen by name::

    planner = make_planner("hybrid_astar", load_profile("hunter2"), {"tolerance": 0.1})
    path = planner.plan(costmap, start, goal)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Protocol, runtime_checkable

from numpy.typing import ArrayLike

from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import Costmap2D
from ackernav.planning.errors import (
    GoalOccupied,
    GoalOutsideMap,
    InvalidPlannerRequest,
    NoValidPathCouldBeFound,
    PlannerError,
    PlannerTimedOut,
    StartOccupied,
    StartOutsideMap,
)
from ackernav.planning.path import Path
from ackernav.robot.profile import RobotProfile

__all__ = [
    "GoalOccupied",
    "GoalOutsideMap",
    "InvalidPlannerRequest",
    "NoValidPathCouldBeFound",
    "Path",
    "Planner",
    "PlannerError",
    "PlannerTimedOut",
    "StartOccupied",
    "StartOutsideMap",
    "make_planner",
    "planner_names",
    "register_planner",
]


@runtime_checkable
class Planner(Protocol):
    """A global planner: a path of base_link poses in the costmap's frame."""

    def plan(self, costmap: Costmap2D, start: Pose2D | ArrayLike, goal: Pose2D | ArrayLike
             ) -> Path:
        """Plan from ``start`` to ``goal``; raises a :class:`PlannerError` on failure."""
        ...


_Factory = Callable[[RobotProfile, "Mapping[str, Any] | None", str], Planner]
_REGISTRY: dict[str, _Factory] = {}


def register_planner(name: str, factory: _Factory) -> None:
    """Add a planner factory ``(profile, overrides, source) -> Planner``; names are unique."""
    if name in _REGISTRY:
        raise ValueError(f"planner '{name}' is already registered")
    _REGISTRY[name] = factory


def planner_names() -> tuple[str, ...]:
    """Registered planner names."""
    return tuple(sorted(_REGISTRY))


def _hybrid(profile: RobotProfile, overrides: Mapping[str, Any] | None, source: str
            ) -> Planner:
    from ackernav.config import from_mapping
    from ackernav.planning.hybrid_astar import HybridAStar, HybridAStarOptions

    return HybridAStar(from_mapping(HybridAStarOptions, overrides, source=source), profile)


register_planner("hybrid_astar", _hybrid)


def make_planner(name: str = "hybrid_astar", profile: RobotProfile | None = None,
                 overrides: Mapping[str, Any] | None = None, *, source: str = "<overrides>"
                 ) -> Planner:
    """The planner ``name`` for ``profile`` (default hunter2), options from ``overrides``."""
    if name not in _REGISTRY:
        raise InvalidPlannerRequest(
            f"unknown planner '{name}'; known: {', '.join(planner_names())}")
    if profile is None:
        from ackernav.robot.profile import load_profile

        profile = load_profile("hunter2")
    return _REGISTRY[name](profile, overrides, source)
