"""``heedful tap [KEYEXPR]``: print every decoded message on the bus as one JSON line.

From a laptop, through the GPU host's router: ``heedful tap --zenoh-config deploy/zenoh/laptop.json5 'heedful/**'``.
Each line is ``{"key": ..., "at": ..., "msg": {...}}``; a payload that does not
decode as its key's type prints as ``{"key": ..., "error": ...}`` instead, and
``--alive`` adds liveliness changes as ``{"key": ..., "alive": true|false}``.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import time
from collections.abc import Sequence
from typing import TextIO

import msgspec
import zenoh

from heedful.shared import topics
from heedful.shared.bus import Inbox, decode_sample
from heedful.shared.service import common_arguments, open_session, setup_logging, stop_on_signals

log = logging.getLogger(__name__)


class Tap:
    """Turns samples into JSON lines on a stream."""

    def __init__(self, out: TextIO) -> None:
        self._out = out
        self._encoder = msgspec.json.Encoder()
        self.lines = Inbox[bytes]()

    def on_sample(self, sample: zenoh.Sample) -> None:
        """Decode one data sample (runs on a Zenoh thread: no I/O here)."""
        got = decode_sample(sample)
        record: dict[str, object] = {"key": got.key, "at": round(time.time(), 6)}
        if got.msg is not None:
            record["msg"] = got.msg
        else:
            record["error"] = got.error or "not a heedful key"
        self.lines.put(self._encoder.encode(record))

    def on_alive(self, sample: zenoh.Sample) -> None:
        """One liveliness change."""
        alive = sample.kind == zenoh.SampleKind.PUT
        self.lines.put(self._encoder.encode({"key": str(sample.key_expr), "at": round(time.time(), 6), "alive": alive}))

    def drain(self, stop: threading.Event) -> None:
        """Write lines until ``stop`` is set."""
        while not stop.is_set():
            line = self.lines.get(timeout=0.1)
            if line is not None:
                self._out.write(line.decode() + "\n")
                self._out.flush()


def key_pattern_problem(keyexpr: str) -> str:
    """What is wrong with a key pattern, in one line naming a right one; empty when it is fine."""
    try:
        zenoh.KeyExpr(keyexpr)
    except (zenoh.ZError, ValueError) as exc:
        why = str(exc).split(": ", 1)[-1].split(" at /")[0]
        return (f"{keyexpr!r} is not a key pattern ({why}). Keys are heedful/ROBOT/SERVICE/TOPIC, "
                f"with * for one part and ** for any number: e.g. 'heedful/**' or 'heedful/marty-1/engagement/*'")
    return ""


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful tap``."""
    parser = argparse.ArgumentParser(prog="heedful tap", description=__doc__.splitlines()[0])
    parser.add_argument("keyexpr", nargs="?", default=topics.robot_keys(), help="which keys (default: every robot's, heedful/**)")
    parser.add_argument("--alive", action="store_true", help="also print liveliness changes")
    common_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    problem = key_pattern_problem(args.keyexpr)
    if problem:
        print(f"heedful tap: {problem}", file=sys.stderr)
        return 2
    stop = stop_on_signals()
    # Says within seconds when the router cannot be reached, and keeps trying;
    # a HeedfulError is one line and its exit code (services/cli.py).
    session = open_session(args, stop, "heedful tap")
    tap = Tap(sys.stdout)
    with session:
        subscriber = session.declare_subscriber(args.keyexpr, tap.on_sample)
        alive = session.liveliness().declare_subscriber(args.keyexpr, tap.on_alive, history=True) if args.alive else None
        try:
            tap.drain(stop)
        except BrokenPipeError:
            pass
        subscriber.undeclare()
        if alive is not None:
            alive.undeclare()
    return 0
