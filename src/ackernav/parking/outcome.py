"""The bounds of a correct park (CONVENTIONS), shared by the evaluator (on the truth) and
the parking mission's own estimate of where it stands (on a robot)."""

from __future__ import annotations

from dataclasses import dataclass

from ackernav.config import opt

__all__ = ["OutcomeBounds"]


@dataclass(frozen=True)
class OutcomeBounds:
    """Thresholds of the classes: a ``correct`` parallel park, a ``correct`` park in a
    perpendicular or angled bay (heading along the bay axis, centred across the bay, its
    mouth-side end in line with the mouth), and ``very_close``."""

    correct_heading_deg: float = opt(3.0, gt=0.0, le=90.0)
    correct_lateral_m: float = opt(0.05, gt=0.0, le=1.0)
    correct_longitudinal_m: float = opt(0.10, gt=0.0, le=2.0)
    very_close_m: float = opt(0.03, ge=0.0, le=1.0)
    bay_heading_deg: float = opt(5.0, gt=0.0, le=90.0)
    bay_lateral_m: float = opt(0.10, gt=0.0, le=1.0)
    bay_mouth_m: float = opt(0.10, ge=0.0, le=2.0)
