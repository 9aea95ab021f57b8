"""``heedful logger``: records one robot's sessions (or every robot's, ``--all-robots``).

Subscribes to ``heedful/<robot>/**`` and writes each session to
``<data>/sessions/<session_id>/`` (see ``store.py``). Purges sessions older
than the retention period (30 days by default) at start and every hour.
"""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated

import msgspec
import zenoh
from msgspec import Meta

from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Presence, decode_sample
from heedful.shared.config import Settings, override
from heedful.shared.paths import data_dir
from heedful.shared.service import Service
from heedful.shared.service import main as run_service
from heedful.shared.sessions import SessionStore

from .recorder import Recorder, bounded

log = logging.getLogger(__name__)
PURGE_EVERY_SEC = 3600.0


class LoggerConfig(Settings, frozen=True, kw_only=True):
    """The ``[logger]`` table of a host config file."""

    all_robots: bool = False
    #: Sessions are deleted this many days after they started (parents can ask for sooner).
    retention_days: Annotated[float, Meta(gt=0, le=3650)] = 30.0
    pre_session_sec: Annotated[float, Meta(ge=0, le=120)] = 10.0
    fsync_every_sec: Annotated[float, Meta(gt=0, le=1)] = 1.0
    #: Where speech-out writes the robot's voice, so deleting a session removes it too.
    voice_dir: str = ""


def voice_dir(config: LoggerConfig) -> Path:
    return Path(config.voice_dir) if config.voice_dir else data_dir() / "speech-out"


def run(config: LoggerConfig, bus: Bus, stop: threading.Event) -> None:
    """Record until ``stop``."""
    store = SessionStore()
    recorder = Recorder(store, config.pre_session_sec, config.fsync_every_sec, voice_dir(config))
    gone = store.purge(config.retention_days, voice_dir=voice_dir(config))
    if gone:
        log.info("purged %d sessions older than %g days", len(gone), config.retention_days)
    recorder.resume()
    # Bounded: at most this many records wait to be written (each is at most a record's size).
    inbox: Inbox[tuple[str, float, bytes, object]] = Inbox(20_000)
    encoder = msgspec.json.Encoder()

    def on_sample(sample: zenoh.Sample) -> None:
        got = decode_sample(sample)
        with bus.handling(got.key):
            if got.error:
                bus.reject(got.key, got.error)
            if got.msg is None:
                return
            at = time.time()
            # Bounded here already, so a flood of huge messages cannot fill the inbox's memory.
            line = bounded(encoder.encode({"key": got.key, "at": at, "msg": got.msg}), got.key, at, got.msg, recorder.max_record_bytes)
            inbox.put((got.key, at, line, got.msg))

    def on_quiz_token(sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        with bus.handling(key):
            inbox.put((key, time.time(), b"", Presence("quiz", sample.kind == zenoh.SampleKind.PUT)))

    keyexpr = topics.robot_keys(None if config.all_robots else bus.robot_id)
    subscriber = bus.session.declare_subscriber(keyexpr, on_sample)
    # A quiz that stops mid-session sends no end: its token going is how the session ends.
    tokens = bus.session.liveliness().declare_subscriber(
        topics.alive_key("*" if config.all_robots else bus.robot_id, "quiz"), on_quiz_token
    )
    log.info("recording %s into %s", keyexpr, store.root)
    last_purge = time.monotonic()
    try:
        while not stop.is_set():
            item = inbox.get(timeout=0.1)
            if item is not None:
                with bus.handling(item[0]):
                    file_item(recorder, bus, item)
            with bus.handling(""):
                recorder.tick(time.time())
                if time.monotonic() - last_purge > PURGE_EVERY_SEC:
                    last_purge = time.monotonic()
                    store.purge(config.retention_days, voice_dir=voice_dir(config))
        subscriber.undeclare()
        tokens.undeclare()
        while (item := inbox.get(timeout=0)) is not None:  # what arrived before the stop
            with bus.handling(item[0]):
                file_item(recorder, bus, item)
    finally:
        recorder.close()


def file_item(recorder: Recorder, bus: Bus, item: tuple[str, float, bytes, object]) -> None:
    """One item of the inbox: a record for the recorder, or a quiz's token coming or going."""
    key, at, line, msg = item
    if isinstance(msg, Presence):
        parts = topics.parse_key(key)
        if parts is not None:
            recorder.quiz_presence(parts.robot_id, msg.up, at)
        return
    before = sum(recorder.refused.values())
    recorder.record(key, at, line, msg)  # type: ignore[arg-type]
    bus.count("refused" if sum(recorder.refused.values()) > before else "records")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--all-robots", action="store_true", help="record every robot on the bus")


def apply(config: LoggerConfig, args: argparse.Namespace) -> LoggerConfig:
    return override(config, all_robots=True if args.all_robots else None)


SERVICE = Service(name="logger", summary="Record tutoring sessions, crash-safe.", config_type=LoggerConfig,
                  run=run, add_arguments=add_arguments, apply=apply)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful logger``."""
    return run_service(SERVICE, argv)
