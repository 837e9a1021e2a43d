"""Batch runner: all records written, resume skips finished trials, errors recorded."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.errors import ConfigError
from ackernav.experiments.batch import run_batch
from ackernav.io import read_jsonl


def square(spec: dict) -> dict:
    if spec.get("fail"):
        raise RuntimeError("boom")
    return {"value": spec["x"] ** 2, "seed": spec["trial_id"]}


def sim_trial(spec: dict) -> dict:
    from shapely.geometry import box

    from ackernav.geometry.se2 import Pose2D
    from ackernav.robot import load_profile
    from ackernav.robot.interface import Twist
    from ackernav.sim import Simulator
    from ackernav.world.model import Obstacle, World

    world = World("w", "", (0.0, 0.0, 10.0, 4.0), (Obstacle("b", "box", box(8, 0, 9, 4)),),
                  start=Pose2D(1.0, 2.0, 0.0))
    sim = Simulator(world, load_profile())
    sim.reset(spec["seed"], perturb_start=True)
    for _ in range(20):
        obs, info = sim.step(Twist(0.5, 0.0), 0.05)
    return {"x_m": info.true_pose.x, "odom_x_m": obs.odom.x}


@pytest.mark.parametrize("workers", [1, 2])
def test_runs_and_resumes(tmp_path, workers: int) -> None:
    specs = [{"trial_id": i, "x": i} for i in range(6)]
    out = run_batch(square, specs[:4], tmp_path, workers=workers, progress=False)
    assert [r["value"] for r in out] == [0, 1, 4, 9]
    calls = []

    def counted(spec: dict) -> dict:
        calls.append(spec["trial_id"])
        return square(spec)

    out = run_batch(counted, specs, tmp_path, workers=1, progress=False)
    assert calls == [4, 5]
    assert [r["trial_id"] for r in out] == list(range(6))
    assert sorted(r["trial_id"] for r in read_jsonl(tmp_path / "results.jsonl")) == list(range(6))


def test_torn_line_and_errors(tmp_path) -> None:
    (tmp_path / "results.jsonl").write_text('{"trial_id": 0, "value": 0, "spec": {"x": 0}}\n'
                                            '{"trial_id": 1, "va')
    out = run_batch(square, [{"trial_id": 0, "x": 0}, {"trial_id": 1, "x": 1},
                             {"trial_id": 2, "x": 2, "fail": True}], tmp_path, workers=1,
                    progress=False)
    assert out[1]["value"] == 1
    assert out[2]["error"] == "RuntimeError: boom"
    with pytest.raises(ConfigError, match="duplicate"):
        run_batch(square, [{"trial_id": 1}, {"trial_id": 1}], tmp_path, progress=False)
    with pytest.raises(ConfigError, match="trial_id"):
        run_batch(square, [{"x": 1}], tmp_path, progress=False)


def test_seeded_sim_trials_are_reproducible(tmp_path) -> None:
    specs = [{"trial_id": f"s{s}", "seed": s} for s in range(4)]
    a = run_batch(sim_trial, specs, tmp_path / "a", workers=2, progress=False)
    b = run_batch(sim_trial, specs, tmp_path / "b", workers=1, progress=False)
    assert a == b
    assert len({r["x_m"] for r in a}) == 4


def test_every_record_names_its_seed_a_failed_trial_too(tmp_path: Path) -> None:
    specs = [{"trial_id": "a", "x": 2, "seed": 11}, {"trial_id": "b", "fail": True, "seed": 12}]
    out = run_batch(square, specs, tmp_path, workers=1, progress=False)
    assert [r["seed"] for r in out] == ["a", 12]  # a trial's own seed wins over the spec's
    lines = read_jsonl(tmp_path / "results.jsonl")
    assert [r["seed"] for r in lines] == ["a", 12] and "error" in lines[1]


def test_a_torn_last_line_is_cut_so_no_record_is_lost(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"trial_id": 0, "value": 0, "spec": {"x": 0}}\n{"trial_id": 1, "va')  # torn
    specs = [{"trial_id": i, "x": i} for i in range(3)]
    run_batch(square, specs, tmp_path, workers=1, progress=False)
    lines = path.read_text().splitlines()
    assert len(lines) == 3 and all(line.startswith('{"') and line.endswith("}")
                                   for line in lines)
    assert sorted(r["trial_id"] for r in read_jsonl(path)) == [0, 1, 2]
    calls: list[int] = []

    def counted(spec: dict) -> dict:
        calls.append(spec["trial_id"])
        return square(spec)

    run_batch(counted, specs, tmp_path, workers=1, progress=False)
    assert calls == []          # nothing lost: the resumed folder has every trial


@pytest.mark.parametrize("workers", [0, -2])
def test_no_workers_is_an_error_and_nothing_is_written(tmp_path: Path, workers: int) -> None:
    with pytest.raises(ConfigError, match="--workers: must be a whole number >= 1"):
        run_batch(square, [{"trial_id": 0, "x": 0}], tmp_path / "out", workers=workers,
                  progress=False)
    assert not (tmp_path / "out").exists()


def test_a_resume_with_other_settings_is_refused_naming_them(tmp_path: Path) -> None:
    specs = [{"trial_id": i, "x": i, "max_time_s": 30.0} for i in range(2)]
    run_batch(square, specs, tmp_path, workers=1, progress=False)
    other = [{**s, "max_time_s": 60.0} for s in specs]
    with pytest.raises(ConfigError, match=r"trial 0 was run with other settings \(and 1 more "
                                          r"trials\): max_time_s: 30.0 -> 60.0; use another -o"):
        run_batch(square, other, tmp_path, workers=1, progress=False)
    unset = [{"trial_id": 0, "x": 0}]
    with pytest.raises(ConfigError, match=r"max_time_s: 30.0 -> '\(unset\)'"):
        run_batch(square, unset, tmp_path, workers=1, progress=False)
    # the same settings resume; new trials beside them are fine
    out = run_batch(square, [*specs, {"trial_id": 2, "x": 2}], tmp_path, workers=1,
                    progress=False)
    assert [r["value"] for r in out] == [0, 1, 4]
    assert out[0]["spec"] == {"x": 0, "max_time_s": 30.0}


def test_a_record_without_settings_is_refused(tmp_path: Path) -> None:
    (tmp_path / "results.jsonl").write_text('{"trial_id": 0, "value": 0}\n')
    with pytest.raises(ConfigError, match="no settings recorded"):
        run_batch(square, [{"trial_id": 0, "x": 0}], tmp_path, workers=1, progress=False)


def test_a_failed_trial_is_retried_once_and_again_on_resume(tmp_path: Path) -> None:
    calls: list[int] = []

    def flaky(spec: dict) -> dict:
        calls.append(spec["trial_id"])
        if spec["trial_id"] == 1 and len(calls) <= 3:
            raise RuntimeError(f"call {len(calls)}")
        return square(spec)

    specs = [{"trial_id": i, "x": i} for i in range(2)]
    out = run_batch(flaky, specs, tmp_path, workers=1, progress=False)
    assert calls == [0, 1, 1] and out[1]["error"] == "RuntimeError: call 3"
    assert out[1]["attempts"] == 2 and out[0]["attempts"] == 1
    out = run_batch(flaky, specs, tmp_path, workers=1, progress=False)   # resume
    assert calls == [0, 1, 1, 1] and out[1]["value"] == 1 and "error" not in out[1]
    lines = read_jsonl(tmp_path / "results.jsonl")
    assert [r["trial_id"] for r in lines] == [0, 1, 1]       # the latest line wins
    run_batch(flaky, specs, tmp_path, workers=1, progress=False)
    assert len(calls) == 4                                     # nothing left to run


def test_a_corrupt_line_is_reported_with_its_number_and_kept(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"trial_id": 0, "value": 0, "spec": {"x": 0}}\nnot json\n')
    out = run_batch(square, [{"trial_id": i, "x": i} for i in range(2)], tmp_path, workers=1,
                    progress=False)
    assert [r["value"] for r in out] == [0, 1]
    assert "results.jsonl line 2: not a JSON record" in capsys.readouterr().err
    assert path.read_text().splitlines()[1] == "not json"      # never lost
    batch = json.loads((tmp_path / "batch.json").read_text())
    assert batch["trial_fn"] == "tests.experiments.test_batch:square"
    assert batch["backend"] == "local"
