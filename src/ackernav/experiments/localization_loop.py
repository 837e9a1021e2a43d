"""Localisation in the closed loop: the navigation stack drives routes 1-4 on its own pose
(``run_navigation``, pose source ``amcl``), and each trial scores the raw AMCL pose and the
refined pose the navigator follows (scan-matched to the map, ``map -> odom`` smoothed)
against the ground truth. The headline of ``experiments localization``.

``run_navigation`` has no distance limit, so a closed-loop trial drives the whole route (to
the goal or its time budget); per trial it reports the RMS and the largest error of each pose
over every controller tick, which is what these figures aggregate.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from typing import Any

from ackernav.errors import ConfigError
from ackernav.experiments.avoidance import CONTROLLERS, navigation_trial
from ackernav.experiments.localization import EXPERIMENT_AMCL
from ackernav.localization.options import AmclOptions

__all__ = [
    "CLOSED_LOOP_CONFIGS",
    "STACK_MODEL_TYPE",
    "amcl_inputs",
    "closed_loop_block",
    "closed_loop_specs",
    "closed_loop_trial",
    "stack_amcl_options",
]

#: The motion model the navigation stack gives AMCL (``missions.stack`` sets it before the
#: overrides; every other field is an ``AmclOptions`` default).
STACK_MODEL_TYPE = "ackermann"
#: The controller of the closed-loop trials: the stack's default.
_CONTROLLER = "rpp"


#: Closed-loop AMCL configurations by name -> their ``amcl_overrides``: ``stack`` is the
#: navigation stack's own (no overrides), ``tuned`` the open-loop experiment's laser model
#: (180 beams, sigma_hit 0.05, z_hit 0.9, z_rand 0.1, update_min_d 0.1).
CLOSED_LOOP_CONFIGS: dict[str, dict[str, Any]] = {"stack": {}, "tuned": dict(EXPERIMENT_AMCL)}


def stack_amcl_options(overrides: Mapping[str, Any]) -> AmclOptions:
    """The AMCL options the stack runs with ``overrides`` (as ``missions.stack`` builds them)."""
    from ackernav.config import from_mapping

    return from_mapping(AmclOptions, {"robot_model_type": STACK_MODEL_TYPE, **overrides},
                        source="experiment localization", section="amcl_overrides")


def amcl_inputs(opts: AmclOptions, closed_loop: bool, drive_on: str) -> dict[str, Any]:
    """What a figure was measured with: the laser model, the particles, the motion model,
    and whether the robot drove on the estimate (closed loop) or on the truth."""
    return {"closed_loop": closed_loop, "drive_on": drive_on,
            "robot_model_type": opts.robot_model_type,
            "laser_model_type": opts.laser_model_type, "max_beams": opts.max_beams,
            "sigma_hit": opts.sigma_hit, "z_hit": opts.z_hit, "z_rand": opts.z_rand,
            "laser_likelihood_max_dist": opts.laser_likelihood_max_dist,
            "min_particles": opts.min_particles, "max_particles": opts.max_particles,
            "update_min_d": opts.update_min_d, "update_min_a": opts.update_min_a,
            "alpha1_5": [opts.alpha1, opts.alpha2, opts.alpha3, opts.alpha4, opts.alpha5]}


def closed_loop_specs(config: str, routes: Mapping[str, str], seeds: Sequence[int],
                      noise: str, diverge_pos_m: float, max_time_s: float | None = None
                      ) -> list[dict[str, Any]]:
    """One spec per (route, seed) for the named AMCL configuration (``CLOSED_LOOP_CONFIGS``);
    ``max_time_s`` caps each trial's simulated time (default: the navigation budget)."""
    if config not in CLOSED_LOOP_CONFIGS:
        raise ConfigError(f"closed-loop AMCL configuration: unknown {config!r}; one of "
                          f"{', '.join(CLOSED_LOOP_CONFIGS)}")
    overrides = CLOSED_LOOP_CONFIGS[config]
    stack_amcl_options(overrides)  # a bad override fails before any trial runs
    stack = {**CONTROLLERS[_CONTROLLER], "pose_source": "amcl", "noise": noise,
             "amcl_overrides": sorted([k, v] for k, v in overrides.items())}
    # Another filter configuration must not reuse old records.
    key = {"stack": stack, "max_time_s": max_time_s}
    tag = hashlib.sha1(json.dumps(key, sort_keys=True).encode()).hexdigest()[:8]
    return [{"trial_id": f"closed_loop:{config}:{route}:{seed}:a{tag}", "kind": "closed_loop",
             "config": config, "scene": scene, "route": route, "seed": seed, "stack": stack,
             "diverge_pos_m": diverge_pos_m, "max_time_s": max_time_s}
            for route, scene in routes.items() for seed in seeds]


def closed_loop_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """One closed-loop trial (picklable): the navigation record plus ``kind``, ``config``
    and whether the raw (``amcl_diverged``) or refined pose (``refined_diverged``) was ever
    more than ``diverge_pos_m`` off the truth."""
    record = navigation_trial(spec)
    limit = float(spec["diverge_pos_m"])
    record["kind"] = "closed_loop"
    record["config"] = spec["config"]
    record["amcl_diverged"] = _above(record.get("localization_max_m"), limit)
    record["refined_diverged"] = _above(record.get("navigation_pose_max_m"), limit)
    return record


def _above(value: Any, limit: float) -> bool | None:
    return None if value is None else bool(float(value) > limit)


def _mean(values: Sequence[Any]) -> float | None:
    v = [float(x) for x in values if x is not None]
    return sum(v) / len(v) if v else None


def _max(values: Sequence[Any]) -> float | None:
    v = [float(x) for x in values if x is not None]
    return max(v) if v else None


def _figures(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    n = len(records)
    ok = [r for r in records if "error" not in r]
    return {
        "trials": n,
        "errors": n - len(ok),
        "reached_rate": sum(1 for r in ok if r.get("reached")) / n if n else None,
        "failed_count": sum(1 for r in records if "error" in r or r.get("outcome") == "failed"),
        "collision_count": sum(int(r.get("collision_count") or 0) for r in ok),
        "amcl_error_rms_m": _mean([r.get("localization_rms_m") for r in ok]),
        "amcl_error_max_m": _max([r.get("localization_max_m") for r in ok]),
        "amcl_diverged_count": sum(1 for r in ok if r.get("amcl_diverged")),
        "refined_error_rms_m": _mean([r.get("navigation_pose_rms_m") for r in ok]),
        "refined_error_max_m": _max([r.get("navigation_pose_max_m") for r in ok]),
        "refined_diverged_count": sum(1 for r in ok if r.get("refined_diverged")),
        "cross_track_rms_true_m": _mean([r.get("cross_track_rms_true_m") for r in ok]),
        "mean_distance_m": _mean([r.get("path_length_m") for r in ok]),
    }


def closed_loop_block(records: Sequence[Mapping[str, Any]], routes: Sequence[str]
                      ) -> dict[str, Any]:
    """Figures over all trials and per route. ``*_error_rms_m``: the mean over trials of each
    trial's RMS position error against the truth; ``*_error_max_m``: the largest error at
    any tick of any trial; ``*_diverged_count``: trials whose error exceeded the divergence
    threshold at some tick. ``amcl_*``: the raw AMCL pose; ``refined_*``: the navigator's."""
    return {**_figures(records),
            "per_route": {route: _figures([r for r in records if r.get("route") == route])
                          for route in routes}}
