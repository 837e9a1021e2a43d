"""Where a batch's trials run: ``local`` processes (the default) or a ``ray`` cluster.

A backend maps one picklable function over jobs and yields the results as they finish, in
any order; the batch runner (``batch.py``) writes each to ``results.jsonl`` at once, so the
backend never touches the run folder. The command line picks one with ``--backend`` and
``--address``; :func:`use_backend` makes it the one every ``run_batch`` call inside the
``with`` block uses (a scoped setting, like ``decimal.localcontext``), so the experiment
modules need no backend argument of their own.

Ray is imported lazily (``pip install 'ackernav[cluster]'``). Without ``--address`` a
private local Ray instance with ``workers`` CPUs is started for the batch and shut down
after it; with an address the batch joins that cluster (``ray start --head`` on the head
node, ``ray start --address=HEAD:6379`` on each worker; docs/scale.md).
"""

from __future__ import annotations

import contextlib
import contextvars
import logging
import multiprocessing as mp
import os
import socket
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

from ackernav.errors import ConfigError

__all__ = ["BACKENDS", "Backend", "LocalBackend", "RayBackend", "current_backend",
           "make_backend", "use_backend"]

#: Backend names accepted by ``--backend``.
BACKENDS = ("local", "ray")

Job = Any
Failed = Callable[[Job, BaseException], Any]


class Backend(Protocol):
    """Runs ``fn`` over ``jobs`` on up to ``workers`` CPUs, yielding results as they finish.

    ``failed(job, exc)`` turns a job whose worker died (not one whose function raised:
    ``fn`` records those itself) into a result, after the backend's one retry.
    """

    @property
    def name(self) -> str:
        """``local`` | ``ray``."""
        ...

    def map_unordered(self, fn: Callable[[Job], Any], jobs: list[Job], workers: int,
                      failed: Failed) -> Iterator[Any]:
        """Yield ``fn(job)`` for every job, in completion order."""
        ...

    def describe(self) -> dict[str, Any]:
        """What ran the batch (``batch.json``): name, address, CPUs."""
        ...

    def workers(self, requested: int | None, jobs: int) -> int:
        """How many trials run at once: ``requested`` or the backend's default, at least
        1 and at most ``jobs``."""
        ...


def _this_machine(requested: int | None, jobs: int) -> int:
    n = requested if requested is not None else (os.cpu_count() or 1)
    return max(1, min(n, jobs))


def _context() -> mp.context.BaseContext:
    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else "spawn")


@dataclass(frozen=True)
class LocalBackend:
    """Processes on this machine (``workers`` 1: in this process)."""

    name: str = "local"

    def map_unordered(self, fn: Callable[[Job], Any], jobs: list[Job], workers: int,
                      failed: Failed) -> Iterator[Any]:
        """A process pool's ``imap_unordered`` (in order, in-process, for one worker)."""
        if workers <= 1:
            for job in jobs:
                yield fn(job)
            return
        pool = _context().Pool(workers)
        try:
            yield from pool.imap_unordered(fn, jobs)
            pool.close()
        except BaseException:
            pool.terminate()
            raise
        finally:
            pool.join()

    def describe(self) -> dict[str, Any]:
        """``{"backend": "local"}``."""
        return {"backend": self.name}

    def workers(self, requested: int | None, jobs: int) -> int:
        """``requested``, default this machine's cores."""
        return _this_machine(requested, jobs)


#: Seconds to wait for a TCP answer from ``--address`` before calling it unreachable.
_CONNECT_TIMEOUT_S = 5.0
#: The local instance's object store: records are small, so a small store spares memory.
_LOCAL_OBJECT_STORE_BYTES = 128 * 2**20
#: Tasks in flight per CPU: enough to keep every worker busy between two results.
_IN_FLIGHT_PER_CPU = 2


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ConfigError("--backend ray: Ray is not installed; pip install "
                          "'ackernav[cluster]' (or use --backend local)") from None
    return ray


def _host_port(address: str) -> tuple[str, int] | None:
    """``(host, port)`` of a ``HOST:PORT`` or ``ray://HOST:PORT`` address; None for
    ``auto`` / ``local`` (Ray finds those itself)."""
    text = address.removeprefix("ray://")
    if text in ("auto", "local"):
        return None
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError(f"--address: expected HOST:PORT (e.g. 10.0.0.5:6379), "
                          f"ray://HOST:PORT or auto, got {address!r}")
    return host.strip("[]"), int(port)


def _check_reachable(address: str) -> None:
    hp = _host_port(address)
    if hp is None:
        return
    try:
        with socket.create_connection(hp, timeout=_CONNECT_TIMEOUT_S):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"--address {address}: no Ray cluster answers there ({reason}, "
                          f"waited {_CONNECT_TIMEOUT_S:g} s); start one with `ray start "
                          "--head` or leave --address out for a local one") from None


@dataclass(frozen=True)
class RayBackend:
    """Ray tasks, one CPU each; a task whose worker dies is retried once by Ray."""

    address: str | None = None
    name: str = "ray"

    def _init(self, ray: Any, workers: int) -> bool:
        """Connect (or start a local instance); True when this call started Ray."""
        if ray.is_initialized():
            return False
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                  "logging_level": logging.WARNING,
                                  "configure_logging": True}
        if self.address is None:
            kwargs.update(num_cpus=workers, object_store_memory=_LOCAL_OBJECT_STORE_BYTES)
        else:
            _check_reachable(self.address)
            kwargs["address"] = self.address
        try:
            ray.init(**kwargs)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            where = self.address or "a local instance"
            raise ConfigError(f"--address {where}: Ray could not start or connect: "
                              f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                              ) from None
        return True

    def map_unordered(self, fn: Callable[[Job], Any], jobs: list[Job], workers: int,
                      failed: Failed) -> Iterator[Any]:
        """Submit at most ``_IN_FLIGHT_PER_CPU`` tasks per CPU; yield each as it finishes;
        on exit (Ctrl-C included) cancel what is still running."""
        ray = _import_ray()
        started = self._init(ray, workers)
        try:
            cpus = int(ray.cluster_resources().get("CPU", workers)) or 1
            limit = max(1, _IN_FLIGHT_PER_CPU * min(cpus, workers))
            task = ray.remote(num_cpus=1, max_retries=1, retry_exceptions=False)(fn)
            waiting = iter(jobs)
            pending: dict[Any, Job] = {}

            def submit() -> None:
                for job in waiting:
                    pending[task.remote(job)] = job
                    if len(pending) >= limit:
                        return

            submit()
            try:
                while pending:
                    ready, _ = ray.wait(list(pending), num_returns=1)
                    for ref in ready:
                        job = pending.pop(ref)
                        try:
                            result = ray.get(ref)
                        except ray.exceptions.RayError as exc:
                            result = failed(job, exc)
                        yield result
                    submit()
            finally:
                for ref in pending:
                    with contextlib.suppress(Exception):
                        ray.cancel(ref, force=True)
        finally:
            if started:
                ray.shutdown()

    def describe(self) -> dict[str, Any]:
        """``{"backend": "ray", "address": ...}``."""
        return {"backend": self.name, "address": self.address or "local"}

    def workers(self, requested: int | None, jobs: int) -> int:
        """``requested``; default this machine's cores for a local instance, and for a
        cluster as many as there are jobs (the cluster's CPUs then bound it)."""
        if self.address is None:
            return _this_machine(requested, jobs)
        return max(1, min(requested if requested is not None else jobs, jobs))


_CURRENT: contextvars.ContextVar[Backend | None] = contextvars.ContextVar(
    "ackernav_batch_backend", default=None)


def current_backend() -> Backend:
    """The backend of the innermost :func:`use_backend` block (``local`` outside any)."""
    backend = _CURRENT.get()
    return LocalBackend() if backend is None else backend


@contextlib.contextmanager
def use_backend(backend: Backend) -> Iterator[Backend]:
    """Run every batch inside the ``with`` block on ``backend``."""
    token = _CURRENT.set(backend)
    try:
        yield backend
    finally:
        _CURRENT.reset(token)


def make_backend(name: str, address: str | None = None) -> Backend:
    """The backend ``--backend NAME [--address A]`` names; Ray's import is checked here, so
    a missing Ray fails before any trial runs."""
    if name not in BACKENDS:
        raise ConfigError(f"--backend: unknown {name!r}; one of {', '.join(BACKENDS)}")
    if name == "local":
        if address:
            raise ConfigError("--address: only with --backend ray")
        return LocalBackend()
    _import_ray()
    if address:
        _check_reachable(address)
    return RayBackend(address=address or None)
