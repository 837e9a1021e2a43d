"""A small stand-in for rclpy (tests only; injected through ``sys.modules``), kept for what
the ``ros2`` extra's wheels cannot provide: ``tf2_msgs`` (no wheel exists; /tf, /tf_static
and the laser-mount check need it) and synchronous delivery (``FakeNode.push`` hands a
message to the subscriptions of a topic at once, so a lock-step rig can step a simulator
between two commands; real DDS delivers asynchronously). Everything else is tested on the
real rclpy over Fast DDS (``test_dds_*.py``). Nodes record their publishers and
subscriptions; messages are rosbags' ROS 2 Humble classes, serialised to CDR bytes as rclpy
does."""

from __future__ import annotations

import sys
import threading
import types
from dataclasses import dataclass, field
from typing import Any

import pytest

from ackernav.interop.ros2 import messages as m


@dataclass
class FakePublisher:
    topic: str
    cls: Any
    qos: Any
    messages: list[Any] = field(default_factory=list)

    def publish(self, msg: Any) -> None:
        assert isinstance(msg, self.cls), f"{self.topic}: {type(msg)} is not {self.cls}"
        self.messages.append(msg)

    def wait_for_all_acked(self, timeout: Any = None) -> bool:
        return True


@dataclass
class FakeSubscription:
    topic: str
    cls: Any
    callback: Any
    qos: Any


class FakeLogger:
    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []

    def info(self, text: str) -> None:
        self.lines.append(("info", text))

    def error(self, text: str) -> None:
        self.lines.append(("error", text))


class FakeNode:
    def __init__(self, name: str) -> None:
        self.name = name
        self.publishers: list[FakePublisher] = []
        self.subscriptions: list[FakeSubscription] = []
        self.timers: list[Any] = []
        self.logger = FakeLogger()
        self.destroyed = False

    context = None

    def create_publisher(self, cls: Any, topic: str, qos: Any,
                         event_callbacks: Any = None) -> FakePublisher:
        pub = FakePublisher(topic, cls, qos)
        self.publishers.append(pub)
        return pub

    def create_subscription(self, cls: Any, topic: str, callback: Any, qos: Any,
                            event_callbacks: Any = None) -> FakeSubscription:
        sub = FakeSubscription(topic, cls, callback, qos)
        self.subscriptions.append(sub)
        return sub

    def create_timer(self, period_s: float, callback: Any) -> None:
        self.timers.append(callback)

    def get_topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        return []

    def get_logger(self) -> FakeLogger:
        return self.logger

    def destroy_node(self) -> None:
        self.destroyed = True

    # Test side
    def push(self, topic: str, msg: Any) -> int:
        """Deliver ``msg`` to every subscription of ``topic``; returns how many."""
        subs = [s for s in self.subscriptions if s.topic == topic]
        for s in subs:
            assert isinstance(msg, s.cls), f"{topic}: {type(msg)} is not {s.cls}"
            s.callback(msg)
        return len(subs)

    def published(self, topic: str) -> list[Any]:
        return [msg for p in self.publishers if p.topic == topic for msg in p.messages]


class FakeExecutor:
    def __init__(self, context: Any = None) -> None:
        self.nodes: list[FakeNode] = []
        self._stop = threading.Event()

    def add_node(self, node: FakeNode) -> None:
        self.nodes.append(node)

    def spin(self) -> None:
        self._stop.wait()

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        self._stop.set()
        return True


class DurabilityPolicy:
    VOLATILE = "volatile"
    TRANSIENT_LOCAL = "transient_local"


class ReliabilityPolicy:
    RELIABLE = "reliable"
    BEST_EFFORT = "best_effort"


class HistoryPolicy:
    KEEP_LAST = "keep_last"


@dataclass(frozen=True)
class QoSProfile:
    depth: int
    durability: str = DurabilityPolicy.VOLATILE
    reliability: str = ReliabilityPolicy.RELIABLE
    history: str = HistoryPolicy.KEEP_LAST


class _Callbacks:
    def __init__(self, **kw: Any) -> None:
        self.__dict__.update(kw)


class ExternalShutdownException(Exception):
    pass


class FakeRclpy:
    """What a test sees: the nodes created."""

    def __init__(self) -> None:
        self.nodes: list[FakeNode] = []
        self.initialised = False

    @property
    def node(self) -> FakeNode:
        assert len(self.nodes) == 1
        return self.nodes[0]


def install(monkeypatch: pytest.MonkeyPatch) -> FakeRclpy:
    """Put the fake rclpy and the message packages into ``sys.modules``."""
    state = FakeRclpy()
    ts = m.typestore()
    rclpy = types.ModuleType("rclpy")

    def create_node(name: str) -> FakeNode:
        node = FakeNode(name)
        state.nodes.append(node)
        return node

    def init(signal_handler_options: Any = None) -> None:
        state.initialised = True

    def try_shutdown() -> None:
        state.initialised = False

    rclpy.ok = lambda: state.initialised  # type: ignore[attr-defined]
    rclpy.init = init  # type: ignore[attr-defined]
    rclpy.try_shutdown = try_shutdown  # type: ignore[attr-defined]
    rclpy.create_node = create_node  # type: ignore[attr-defined]
    executors = types.ModuleType("rclpy.executors")
    executors.SingleThreadedExecutor = FakeExecutor  # type: ignore[attr-defined]
    executors.ExternalShutdownException = ExternalShutdownException  # type: ignore[attr-defined]
    events = types.ModuleType("rclpy.event_handler")
    events.PublisherEventCallbacks = _Callbacks  # type: ignore[attr-defined]
    events.SubscriptionEventCallbacks = _Callbacks  # type: ignore[attr-defined]
    signals = types.ModuleType("rclpy.signals")
    signals.SignalHandlerOptions = types.SimpleNamespace(NO="no")  # type: ignore[attr-defined]
    duration = types.ModuleType("rclpy.duration")
    duration.Duration = _Callbacks  # type: ignore[attr-defined]
    serialization = types.ModuleType("rclpy.serialization")
    serialization.serialize_message = (  # type: ignore[attr-defined]
        lambda msg: bytes(ts.serialize_cdr(msg, msg.__msgtype__)))
    serialization.deserialize_message = (  # type: ignore[attr-defined]
        lambda raw, cls: ts.deserialize_cdr(raw, cls.__msgtype__))
    qos = types.ModuleType("rclpy.qos")
    qos.QoSProfile = QoSProfile  # type: ignore[attr-defined]
    qos.DurabilityPolicy = DurabilityPolicy  # type: ignore[attr-defined]
    qos.ReliabilityPolicy = ReliabilityPolicy  # type: ignore[attr-defined]
    qos.HistoryPolicy = HistoryPolicy  # type: ignore[attr-defined]
    qos.qos_profile_sensor_data = QoSProfile(  # type: ignore[attr-defined]
        depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    rclpy.executors = executors  # type: ignore[attr-defined]
    rclpy.serialization = serialization  # type: ignore[attr-defined]
    rclpy.qos = qos  # type: ignore[attr-defined]
    for name, mod in (("rclpy", rclpy), ("rclpy.executors", executors),
                      ("rclpy.serialization", serialization), ("rclpy.qos", qos),
                      ("rclpy.event_handler", events), ("rclpy.signals", signals),
                      ("rclpy.duration", duration)):
        monkeypatch.setitem(sys.modules, name, mod)
    packages: dict[str, types.ModuleType] = {}
    for full, cls in ts.types.items():
        pkg, kind, name = full.split("/")
        if kind != "msg":
            continue
        msgs = packages.get(pkg)
        if msgs is None:
            msgs = packages[pkg] = types.ModuleType(f"{pkg}.msg")
            monkeypatch.setitem(sys.modules, pkg, types.ModuleType(pkg))
            monkeypatch.setitem(sys.modules, f"{pkg}.msg", msgs)
        setattr(msgs, name, cls)
    return state
