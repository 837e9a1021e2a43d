"""``--foxglove`` on commands that run a robot: a WebSocket client sees the channels and
receives messages while ``navigate`` (and ``park``) run."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import pytest

pytest.importorskip("foxglove")

from ackernav.cli import main
from ackernav.interop.foxglove import arguments
from tests.interop.foxglove.conftest import FoxgloveClient

WANT = {"/scan", "/odom", "/tf", "/cmd_vel", "/footprint", "/map"}


def _run_with_client(monkeypatch: pytest.MonkeyPatch, argv: list[str],
                     want: set[str], receive: set[str]) -> tuple[int | None, set[str]]:
    """Run the command in a thread; connect to its live view; return (exit code, topics that
    delivered at least one message)."""
    views: list[Any] = []
    real: Callable[..., Any] = arguments.live_view_from_args

    def capture(args: Any) -> Any:
        view = real(args)
        views.append(view)
        return view

    monkeypatch.setattr(arguments, "live_view_from_args", capture)
    result: dict[str, Any] = {}

    def run() -> None:
        try:
            result["rc"] = main(argv)
        except BaseException as exc:  # reported below
            result["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    end = time.monotonic() + 60.0
    while not views and thread.is_alive() and time.monotonic() < end:
        time.sleep(0.01)
    assert views, f"no live view was started ({result})"
    client = FoxgloveClient("127.0.0.1", views[0].port)
    got: set[str] = set()
    try:
        channels = client.channels(want)
        assert want <= set(channels)
        ids = {i + 1: channels[t]["id"] for i, t in enumerate(sorted(receive))}
        topic_of = {i + 1: t for i, t in enumerate(sorted(receive))}
        client.subscribe(ids)
        while got != receive and time.monotonic() < end:
            try:
                msg = client.next_message()
            except (ConnectionError, OSError):
                break
            if msg is not None:
                got.add(topic_of[msg[0]])
    finally:
        client.close()
        thread.join(120.0)
    if "error" in result:
        raise result["error"]
    return result.get("rc"), got


def test_navigate_serves_the_run_live(monkeypatch: pytest.MonkeyPatch, tmp_path: Any) -> None:
    argv = ["navigate", "public_parking", "--goal", "12,4.3,0", "--noise", "none",
            "--no-perturb", "--no-record", "--max-time-s", "12", "--foxglove",
            "--foxglove-port", "0", "-o", str(tmp_path / "run")]
    rc, got = _run_with_client(monkeypatch, argv, WANT, {"/odom", "/scan", "/cmd_vel"})
    assert rc == 0
    assert got == {"/odom", "/scan", "/cmd_vel"}


def test_park_serves_slots_live(monkeypatch: pytest.MonkeyPatch, tmp_path: Any) -> None:
    argv = ["park", "public_parking", "--side", "right", "--pose-source",
            "odometry", "--noise", "none", "--max-time-s", "25", "--foxglove",
            "--foxglove-port", "0", "-o", str(tmp_path / "park")]
    rc, got = _run_with_client(monkeypatch, argv, WANT | {"/parking/slots"},
                               {"/odom", "/footprint", "/parking/slots"})
    assert rc == 0
    assert got == {"/odom", "/footprint", "/parking/slots"}


def test_park_refuses_a_robot(capsys: pytest.CaptureFixture[str], tmp_path: Any) -> None:
    rc = main(["park", "public_parking", "--side", "right", "--robot", "can:can0", "-o",
               str(tmp_path / "p")])
    assert rc == 2
    assert "parking needs a laser" in capsys.readouterr().err
