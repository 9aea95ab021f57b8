"""``heedful foxglove``: a live Foxglove view of the bus, from a laptop.

``heedful foxglove --zenoh-config deploy/zenoh/laptop.json5`` starts the
Foxglove SDK's WebSocket server on ``ws://127.0.0.1:8765`` and bridges every
heedful key to one Foxglove channel (``/heedful/marty-1/sensing/observation``),
JSON with the schema generated from the msgspec contract, so Foxglove's plots,
tables and raw-message panels show each field. In Foxglove: Open connection,
Foxglove WebSocket, ``ws://127.0.0.1:8765``.

The server listens on loopback only unless ``--host`` says otherwise: what
the bus carries includes what the children say. Beyond loopback it needs the
dashboard's password rule (``shared/passwords.py``: a file of mode 0600 with
at least 12 characters that are no placeholder) and a TLS certificate, or it
refuses to start; the SDK's server then stays on loopback behind a gate
(``gate.py``) that serves ``wss://HOST:PORT/?password=...``.
"""

from __future__ import annotations

import argparse
import ipaddress
import logging
import ssl
import threading
import time
from collections.abc import Sequence
from typing import Any

import msgspec
import zenoh

from heedful.shared import messages as m
from heedful.shared import schemas, topics
from heedful.shared.bus import Decoded, Inbox, decode_sample
from heedful.shared.errors import ConfigError, HeedfulError
from heedful.shared.passwords import read_password_file
from heedful.shared.service import common_arguments, open_session, setup_logging, stop_on_signals

from .gate import PasswordGate, tls_context

log = logging.getLogger(__name__)

DEFAULT_PORT = 8765


class Bridge:
    """Forwards heedful samples to Foxglove channels, one per key.

    The first message from a robot opens a channel for every topic of the
    table for it, so Foxglove lists them all and a client can subscribe to a
    trigger before the first one fires; an error or info key gets its channel
    with its first message.
    """

    def __init__(self, context: Any) -> None:
        self._context = context
        self._channels: dict[str, Any] = {}
        self._robots: set[str] = set()
        self._encoder = msgspec.json.Encoder()
        self.samples: Inbox[tuple[Decoded, int]] = Inbox()
        self.forwarded = 0
        self.rejected = 0

    def on_sample(self, sample: zenoh.Sample) -> None:
        """Decode and queue one sample (runs on a Zenoh thread: no I/O here)."""
        self.samples.put((decode_sample(sample), time.time_ns()))

    def forward(self, got: Decoded, at_ns: int) -> bool:
        """Log one decoded sample on its key's channel; ``False`` if it was not a heedful message."""
        if got.msg is None:
            if got.error:
                self.rejected += 1
                log.debug("not forwarded, %s: %s", got.key, got.error)
            return False
        self._robot_seen(got.robot_id)
        self._channel(got.key, type(got.msg)).log(self._encoder.encode(got.msg), log_time=at_ns)
        self.forwarded += 1
        return True

    def _robot_seen(self, robot_id: str) -> None:
        if robot_id in self._robots:
            return
        self._robots.add(robot_id)
        try:
            topics.check_robot_id(robot_id)
        except HeedfulError:
            return
        for topic in topics.TOPICS:
            self._channel(topic.key(robot_id), topic.type)

    def _channel(self, key: str, message_type: type[m.Message]) -> Any:
        import foxglove

        channel = self._channels.get(key)
        if channel is None:
            schema = foxglove.Schema(name=schemas.schema_name(message_type), encoding="jsonschema",
                                     data=self._encoder.encode(schemas.json_schema(message_type)))
            channel = foxglove.Channel(schemas.channel_topic(key), schema=schema, message_encoding="json", context=self._context)
            self._channels[key] = channel
            log.info("channel %s (%s)", channel.topic(), schema.name)
        return channel

    def drain(self, stop: threading.Event) -> None:
        """Forward queued samples until ``stop`` is set."""
        while not stop.is_set():
            item = self.samples.get(timeout=0.1)
            if item is not None:
                self.forward(*item)


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def beyond_loopback(args: argparse.Namespace) -> tuple[str, ssl.SSLContext]:
    """The password clients must give and the TLS context, or ``ConfigError`` saying what is missing."""
    if not args.password_file:
        raise ConfigError("foxglove.password_file", f"the bridge would listen on {args.host}, beyond loopback, where anyone "
                          "could watch the children's words: give --password-file FILE (mode 0600, 12 characters or more)")
    password = read_password_file(args.password_file, "foxglove.password_file", strict=True)
    if not (args.tls_cert and args.tls_key):
        raise ConfigError("foxglove.tls_cert", f"the bridge would listen on {args.host} without TLS: the password would "
                          "cross the room in clear; give --tls-cert and --tls-key")
    try:
        return password, tls_context(args.tls_cert, args.tls_key)
    except (OSError, ssl.SSLError) as exc:
        raise ConfigError("foxglove.tls_cert", f"cannot use {args.tls_cert} and {args.tls_key}: {exc}") from exc


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful foxglove``."""
    parser = argparse.ArgumentParser(prog="heedful foxglove", description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", default="*", help="one robot's id (default: every robot)")
    parser.add_argument("--host", default="127.0.0.1", help="address the WebSocket server listens on (default loopback)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"its port (default {DEFAULT_PORT}; 0 picks a free one)")
    parser.add_argument("--password-file", help="file (mode 0600) with the password clients give (required beyond loopback)")
    parser.add_argument("--tls-cert", help="PEM certificate for wss:// (required beyond loopback)")
    parser.add_argument("--tls-key", help="its PEM private key")
    common_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    if args.robot != "*":
        topics.check_robot_id(args.robot)  # a HeedfulError is one line and its exit code (services/cli.py)
    wide = not _is_loopback(args.host)
    password, tls = beyond_loopback(args) if wide else (None, None)
    stop = stop_on_signals()
    session = open_session(args, stop, "heedful foxglove")

    import foxglove

    context = foxglove.Context()
    gate: PasswordGate | None = None
    try:
        # Beyond loopback the SDK's server stays on loopback, behind the password gate.
        server = foxglove.start_server(name="heedful", host="127.0.0.1" if wide else args.host, port=0 if wide else args.port,
                                       context=context)
        if wide:
            assert password is not None and tls is not None
            gate = PasswordGate(args.host, args.port, server.port, password, tls)
            gate.start()
    except (RuntimeError, OSError) as exc:  # the SDK reports a port in use or a bad address as a RuntimeError
        log.error("cannot listen on %s:%s: %s", args.host, args.port, exc)
        session.close()
        return 2
    bridge = Bridge(context)
    with session:
        subscriber = session.declare_subscriber(topics.robot_keys(args.robot), bridge.on_sample)
        if gate is not None:
            log.info("foxglove bridge ready on wss://%s:%d (password required) for %s", args.host, gate.port, topics.robot_keys(args.robot))
        else:
            log.info("foxglove bridge ready on ws://%s:%d for %s", args.host, server.port, topics.robot_keys(args.robot))
        try:
            bridge.drain(stop)
        finally:
            subscriber.undeclare()
            if gate is not None:
                gate.stop()
            server.stop()
    log.info("foxglove bridge stopped after %d messages (%d not decodable)", bridge.forwarded, bridge.rejected)
    return 0
