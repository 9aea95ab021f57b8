"""Typed publish and subscribe over a Zenoh session.

A service gets a :class:`Bus` from the runner in :mod:`heedful.shared.service`.
Subscriptions decode with their topic's type inside the Zenoh callback (pure
CPU, no Zenoh calls, no blocking) and hand the message to a queue that the
service's own thread drains: an :class:`Inbox` where nothing may be lost, a
:class:`Latest` where only the newest matters.

A payload that is garbage, another message type, or out of range is logged with
its key and the failing field, counted, reported as a ``ServiceError`` on the
service's error key, and dropped. The subscriber keeps running.
"""

from __future__ import annotations

import collections
import contextlib
import logging
import os
import queue
import socket
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

import msgspec
import zenoh

from . import __version__, topics
from . import messages as m
from .clock import stale
from .config import to_builtins
from .connection import check_endpoint, check_endpoints
from .errors import ConfigError
from .logtext import loggable
from .topics import Topic

log = logging.getLogger(__name__)

M = TypeVar("M", bound=m.Message)
T = TypeVar("T")

#: Error reports published per second at most; beyond that they are only counted.
ERROR_REPORTS_PER_SEC = 10


@dataclass(frozen=True, slots=True)
class Received(Generic[M]):
    """A decoded message with where and when it arrived."""

    key: str
    robot_id: str
    msg: M
    at: float


@dataclass(frozen=True, slots=True)
class Presence:
    """A service of this robot came up (``up``) or went away, from its liveliness token.

    Not a wire message: the bus makes it from the token, so a listener learns
    that a peer restarted or died even when that peer could say nothing.
    """

    service: str
    up: bool


class Inbox(Generic[T]):
    """A FIFO for messages that must not be lost (answers, triggers, responses).

    Bounded only as a guard against a runaway sender: an overflow is logged and counted.
    """

    def __init__(self, maxsize: int = 10_000) -> None:
        self._queue: queue.Queue[T] = queue.Queue(maxsize)
        self.dropped = 0

    def put(self, item: T) -> None:
        """Add an item without blocking (safe inside a Zenoh callback)."""
        try:
            self._queue.put_nowait(item)
        except queue.Full:
            self.dropped += 1
            log.warning("inbox full, dropped %d so far", self.dropped)

    def get(self, timeout: float | None = None) -> T | None:
        """The next item, or ``None`` after ``timeout`` seconds."""
        try:
            return self._queue.get(timeout=timeout)
        except queue.Empty:
            return None


class Latest(Generic[T]):
    """A ring of the newest items; older ones are dropped (frames, energy levels)."""

    def __init__(self, size: int = 1) -> None:
        self._items: collections.deque[T] = collections.deque(maxlen=size)
        self._ready = threading.Condition()
        self.dropped = 0

    def put(self, item: T) -> None:
        """Add an item, dropping the oldest when full."""
        with self._ready:
            if len(self._items) == self._items.maxlen:
                self.dropped += 1
            self._items.append(item)
            self._ready.notify()

    def get(self, timeout: float | None = None) -> T | None:
        """The oldest item kept, or ``None`` after ``timeout`` seconds."""
        with self._ready:
            if not self._items and not self._ready.wait_for(lambda: bool(self._items), timeout):
                return None
            return self._items.popleft()


def wait_event(event: threading.Event, timeout: float, cancel: threading.Event | None = None) -> bool:
    """Wait for ``event`` at most ``timeout`` s, giving up early once ``cancel`` is set."""
    deadline = time.monotonic() + timeout
    while not event.wait(0.05):
        if time.monotonic() >= deadline or (cancel is not None and cancel.is_set()):
            return False
    return True


class Publisher(Generic[M]):
    """Publishes one topic's messages on one key."""

    def __init__(self, bus: Bus, topic: Topic[M], key: str) -> None:
        self.topic = topic
        self.key = key
        self._bus = bus
        self._encoder = msgspec.msgpack.Encoder()
        self._publisher = bus.session.declare_publisher(key)

    def put(self, msg: M) -> None:
        """Encode and publish ``msg``; a message of the wrong type is a programming error."""
        if type(msg) is not self.topic.type:
            raise TypeError(f"{self.key} carries {self.topic.type.__name__}, not {type(msg).__name__}")
        self._publisher.put(self._encoder.encode(msg))
        self._bus.count(f"published.{self.topic.name}")

    def wait_for_subscribers(self, timeout: float, cancel: threading.Event | None = None) -> bool:
        """Block until a subscriber matches the key (Zenoh's matching status), at most
        ``timeout`` s or until ``cancel`` is set. Returns whether one matched.

        Used where a first message must not be lost to a subscriber that is
        still joining (the quiz's first question).
        """
        matched = threading.Event()
        listener = self._publisher.declare_matching_listener(lambda status: status.matching and matched.set())
        try:
            return self._publisher.matching_status.matching or wait_event(matched, timeout, cancel)
        finally:
            listener.undeclare()

    def undeclare(self) -> None:
        """Stop publishing on the key."""
        self._publisher.undeclare()


class Publishers:
    """One publisher per message type: ``put(msg)`` sends a message on its type's topic."""

    def __init__(self, bus: Bus, *topic_list: Topic, robot_id: str | None = None) -> None:
        self._by_type: dict[type, Publisher] = {}
        for topic in topic_list:
            if topic.type in self._by_type:
                raise ValueError(f"{topic.type.__name__} is on two of these topics; publish it with its own Publisher")
            self._by_type[topic.type] = bus.publisher(topic, robot_id)

    def put(self, msg: m.Message) -> None:
        """Publish ``msg`` on the topic of its type."""
        try:
            publisher = self._by_type[type(msg)]
        except KeyError:
            raise TypeError(f"no topic here carries {type(msg).__name__}") from None
        publisher.put(msg)

    def __getitem__(self, type_: type[M]) -> Publisher[M]:
        return self._by_type[type_]


@dataclass(frozen=True, slots=True)
class Decoded:
    """Any sample decoded by its key, for the logger and the tools that watch every key.

    ``msg`` is ``None`` when the key is not a heedful topic (``error`` empty) or
    when the payload is not its key's message (``error`` says why, with the field).
    """

    key: str
    robot_id: str
    msg: m.Message | None
    error: str = ""


def decode_sample(sample: zenoh.Sample) -> Decoded:
    """Decode a sample on any key with that key's type (never raises)."""
    key = str(sample.key_expr)
    parts = topics.parse_key(key)
    robot_id = parts.robot_id if parts else ""
    try:
        return Decoded(key, robot_id, topics.decode(key, sample.payload.to_bytes()))
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        return Decoded(key, robot_id, None, str(exc))
    except Exception as exc:  # noqa: BLE001 - RecursionError (nested too deep) and the like: a bad message too
        return Decoded(key, robot_id, None, f"{type(exc).__name__}: {exc}")


class Bus:
    """A service's handle on the bus: typed publishers and subscriptions, its
    liveliness token, its info queryable and its error reports."""

    def __init__(self, session: zenoh.Session, service: str, robot_id: str, *, config: msgspec.Struct | None = None,
                 alive: bool = True) -> None:
        self.session = session
        self.service = service
        self.robot_id = topics.check_robot_id(robot_id)
        self.config = config
        self.started_at = time.time()
        self._counters: collections.Counter[str] = collections.Counter()
        self._lock = threading.Lock()
        self._logged_second, self._logged = 0, 0
        self._declared: list[Any] = []
        self._errors: queue.Queue[m.ServiceError | None] = queue.Queue(1000)
        self._closed = threading.Event()
        self._error_publisher = Publisher(self, topics.error_topic(service), topics.error_topic(service).key(robot_id))
        self._token: zenoh.LivelinessToken | None = None
        #: Threads the service cannot work without; the watchdog is fed only while they run.
        self._workers: list[threading.Thread] = []
        #: Called once, when the service says it is ready (the runner tells systemd).
        self.on_ready: list[Callable[[], None]] = []
        if alive:
            self.ready()
        self._info = session.declare_queryable(topics.info_key(robot_id, service))
        self._threads = [
            threading.Thread(target=self._report_errors, name=f"{service}-errors", daemon=True),
            threading.Thread(target=self._answer_info, name=f"{service}-info", daemon=True),
        ]
        for thread in self._threads:
            thread.start()

    def ready(self) -> None:
        """Say the service is up: declare its liveliness token (once)."""
        if self._token is None:
            self._token = self.session.liveliness().declare_token(topics.alive_key(self.robot_id, self.service))
            for callback in self.on_ready:
                callback()

    def wait_for_service(self, service: str, timeout: float, cancel: threading.Event | None = None) -> bool:
        """Block until this robot's ``service`` holds its liveliness token (it is up and
        subscribed), at most ``timeout`` s or until ``cancel`` is set. Returns whether it is up.

        A publisher's matching status cannot tell one subscriber from another
        (the logger's wildcard matches every key), so a service that must not
        lose its first message to a peer still starting waits for that peer's token.
        """
        up = threading.Event()
        subscriber = self.session.liveliness().declare_subscriber(
            topics.alive_key(self.robot_id, service),
            lambda sample: sample.kind == zenoh.SampleKind.PUT and up.set(),
            history=True,
        )
        try:
            return wait_event(up, timeout, cancel)
        finally:
            subscriber.undeclare()

    # counters ---------------------------------------------------------------

    def count(self, name: str, n: int = 1) -> None:
        """Add to a named counter (shown by the info queryable)."""
        with self._lock:
            self._counters[name] += n

    @property
    def counters(self) -> dict[str, int]:
        """A copy of the counters."""
        with self._lock:
            return dict(self._counters)

    # publish and subscribe --------------------------------------------------

    def publisher(self, topic: Topic[M], robot_id: str | None = None) -> Publisher[M]:
        """A publisher for ``topic`` under this robot's id (or another's, for the gateway)."""
        pub = Publisher(self, topic, topic.key(robot_id or self.robot_id))
        self._declared.append(pub)
        return pub

    def publishers(self, *topic_list: Topic, robot_id: str | None = None) -> Publishers:
        """One publisher per message type of ``topic_list``, under this robot's id."""
        return Publishers(self, *topic_list, robot_id=robot_id)

    def subscribe(
        self,
        topic: Topic[M],
        deliver: Callable[[Received[M]], None],
        *,
        every_robot: bool = False,
        robot_id: str | None = None,
    ) -> None:
        """Decode ``topic`` and hand each message to ``deliver`` (an ``Inbox.put``, say).

        ``deliver`` runs on a Zenoh thread: it must not block or call Zenoh.
        """
        key = topic.every_robot() if every_robot else topic.key(robot_id or self.robot_id)
        decoder = topic.decoder

        def on_sample(sample: zenoh.Sample) -> None:
            sample_key = str(sample.key_expr)
            try:
                msg = decoder.decode(sample.payload.to_bytes())
            except (msgspec.ValidationError, msgspec.DecodeError) as exc:
                self.reject(sample_key, str(exc))
                return
            except Exception as exc:  # noqa: BLE001 - RecursionError (nested too deep), MemoryError: counted like the rest
                self.reject(sample_key, f"{type(exc).__name__}: {exc}")
                return
            now = time.time()
            if (problem := stale(msg, now)) is not None:  # a replayed pause, release or transcript
                self.reject(sample_key, problem)
                return
            parts = topics.parse_key(sample_key)
            self.count(f"received.{topic.name}")
            with self.handling(sample_key):
                deliver(Received(sample_key, parts.robot_id if parts else "", msg, now))

        self._declared.append(self.session.declare_subscriber(key, on_sample))

    def watch(self, service: str, deliver: Callable[[Received[Presence]], None]) -> None:
        """Tell ``deliver`` when this robot's ``service`` comes up or goes away (its liveliness token).

        A service that is killed cannot say so; its token going is how
        listeners learn to drop what they were waiting for from it.
        """
        key = topics.alive_key(self.robot_id, service)

        def on_token(sample: zenoh.Sample) -> None:
            with self.handling(key):
                deliver(Received(key, self.robot_id, Presence(service, sample.kind == zenoh.SampleKind.PUT), time.time()))

        self._declared.append(self.session.liveliness().declare_subscriber(key, on_token))

    @contextlib.contextmanager
    def handling(self, key: str) -> Iterator[None]:
        """Run one message's handling: an exception is logged with the key, counted,
        reported, and swallowed, so the loop around it goes on with the next message."""
        try:
            yield
        except Exception as exc:  # noqa: BLE001 - one bad message must not stop a service
            self.count("handler_errors")
            if self._log_budget():
                log.exception("handling a message on %s failed", loggable(key or "(local)", 200))
            else:  # a flood of bad messages must not flood the journal: counted, and shown at DEBUG
                log.debug(
                    "handling a message on %s failed: %s: %s", loggable(key or "(local)", 200), type(exc).__name__, loggable(exc, 300)
                )
            self.report_error("handler_failed", f"{type(exc).__name__}: {exc}", key=key)

    def _log_budget(self) -> bool:
        """Whether another traceback may be logged this second (at most ``ERROR_REPORTS_PER_SEC``)."""
        second = int(time.monotonic())
        with self._lock:
            if second != self._logged_second:
                self._logged_second, self._logged = second, 0
            self._logged += 1
            return self._logged <= ERROR_REPORTS_PER_SEC

    # health -----------------------------------------------------------------

    def keep_alive(self, *threads: threading.Thread) -> None:
        """Name threads the service needs; :meth:`healthy` is false once one has died."""
        self._workers.extend(threads)

    def healthy(self) -> bool:
        """The session is open and every thread the service needs still runs (feeds the watchdog)."""
        if self.session.is_closed():
            return False
        return all(thread.is_alive() for thread in [*self._threads, *self._workers])

    def reject(self, key: str, problem: str) -> None:
        """Log, count and report a payload that could not be decoded."""
        self.count("rejected")
        if self._log_budget():
            log.warning("dropped a bad message on %s: %s", loggable(key, 200), loggable(problem, 300))
        else:
            log.debug("dropped a bad message on %s: %s", loggable(key, 200), loggable(problem, 300))
        self.report_error("bad_message", problem, key=key)

    def report_error(self, kind: str, detail: str, *, key: str = "") -> None:
        """Publish a ``ServiceError`` (from a worker thread, never the caller's)."""
        try:
            self._errors.put_nowait(m.ServiceError(service=self.service, kind=kind, key=key, detail=detail[:500], t=time.time()))
        except queue.Full:
            self.count("errors_unreported")

    # housekeeping threads ---------------------------------------------------

    def _report_errors(self) -> None:
        sent_in_second, second = 0, int(time.monotonic())
        while True:
            report = self._errors.get()
            if report is None:
                return
            now = int(time.monotonic())
            if now != second:
                sent_in_second, second = 0, now
            if sent_in_second >= ERROR_REPORTS_PER_SEC:
                self.count("errors_unreported")
                continue
            sent_in_second += 1
            try:
                self._error_publisher.put(report)
            except zenoh.ZError:
                return

    def info(self) -> m.ServiceInfo:
        """What the info queryable answers."""
        return m.ServiceInfo(
            service=self.service,
            robot_id=self.robot_id,
            version=__version__,
            pid=os.getpid(),
            started_at=self.started_at,
            config=to_builtins(self.config) if self.config is not None else {},
            counters=self.counters,
            t=time.time(),
        )

    def _answer_info(self) -> None:
        encoder = msgspec.msgpack.Encoder()
        # Reply on the queryable's own key: the query's may hold wildcards.
        key = topics.info_key(self.robot_id, self.service)
        for query in self._info:
            try:
                query.reply(key, encoder.encode(self.info()))
            except zenoh.ZError as exc:
                log.debug("info reply failed: %s", exc)
            finally:
                query.drop()

    def close(self) -> None:
        """Undeclare everything this bus declared; the session stays open."""
        if self._closed.is_set():
            return
        self._closed.set()
        self._errors.put(None)
        self._threads[0].join(timeout=1)
        for item in reversed(self._declared):
            try:
                item.undeclare()
            except zenoh.ZError:
                pass
        self._declared.clear()
        self._error_publisher.undeclare()
        self._info.undeclare()
        if self._token is not None:
            self._token.undeclare()


def free_port() -> int:
    """A TCP port on loopback that nothing listens on right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def zenoh_config(
    path: Path | None = None,
    *,
    mode: str | None = None,
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
) -> zenoh.Config:
    """A Zenoh config from a json5 file and command-line overrides.

    The file is ``path``, else ``$HEEDFUL_ZENOH_CONFIG``, else ``./zenoh.json5``;
    with none of them, a peer that connects to a router on this machine and
    does no multicast scouting.
    """
    if path is None:
        env = os.environ.get("HEEDFUL_ZENOH_CONFIG")
        path = Path(env) if env else (Path("zenoh.json5") if Path("zenoh.json5").is_file() else None)
    # A missing port reads, in Zenoh's words, as a network problem: name the flag instead.
    for endpoint in connect:
        check_endpoint(endpoint, "--connect")
    for endpoint in listen:
        check_endpoint(endpoint, "--listen", listening=True)
    try:
        if path is not None:
            conf = zenoh.Config.from_file(str(path))
        else:
            conf = zenoh.Config()
            conf.insert_json5("mode", '"peer"')
            conf.insert_json5("connect/endpoints", '["tcp/127.0.0.1:7447"]')
            conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:0"]')
            conf.insert_json5("scouting/multicast/enabled", "false")
        if mode:
            conf.insert_json5("mode", msgspec.json.encode(mode).decode())
        if connect:
            conf.insert_json5("connect/endpoints", msgspec.json.encode(list(connect)).decode())
        if listen:
            conf.insert_json5("listen/endpoints", msgspec.json.encode(list(listen)).decode())
        refuse_placeholders(conf)
        check_endpoints(conf)
    except (zenoh.ZError, OSError) as exc:
        raise ConfigError("zenoh", f"{path or 'built-in defaults'}: {exc}") from exc
    return conf


#: Passwords that are a template's, not a secret: ``heedful access`` writes real ones.
PLACEHOLDERS = ("set-on-", "changeme", "change-me", "password", "placeholder", "secret", "xxx")


def is_placeholder(secret: str) -> bool:
    """Whether ``secret`` is empty or a template's placeholder."""
    lowered = secret.strip().lower()
    return not lowered or any(lowered.startswith(p) for p in PLACEHOLDERS)


def refuse_placeholders(conf: zenoh.Config) -> None:
    """Raise ``ConfigError`` when a profile logs in with a placeholder password, or its
    router's credentials file holds one: a deployment never runs on a template's secret."""
    secret = msgspec.json.decode(conf.get_json("transport/auth/usrpwd/password"))
    if secret is not None and is_placeholder(str(secret)):
        raise ConfigError("zenoh.transport.auth.usrpwd.password",
                          "is a placeholder: write real profiles with `heedful access --out DIR`")
    dictionary = msgspec.json.decode(conf.get_json("transport/auth/usrpwd/dictionary_file"))
    if dictionary:
        try:
            lines = Path(dictionary).read_text().splitlines()
        except OSError as exc:
            raise ConfigError("zenoh.transport.auth.usrpwd.dictionary_file", f"cannot read {dictionary}: {exc}") from exc
        for number, line in enumerate(lines, start=1):
            user, _, secret = line.partition(":")
            if line.strip() and is_placeholder(secret):
                raise ConfigError("zenoh.transport.auth.usrpwd.dictionary_file",
                                  f"{dictionary} line {number} ({user}) has a placeholder password")
