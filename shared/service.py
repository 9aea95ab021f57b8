"""The command-line runner every service's ``__main__`` calls.

It parses the common options, reads and validates the host config, opens the
Zenoh session, builds the service's :class:`~heedful.shared.bus.Bus`, and calls
``run(config, bus, stop)``. SIGTERM and SIGINT set ``stop``; ``run`` returns,
the bus undeclares everything, the session closes and the service logs
"stopped" and exits 0.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

import msgspec
import zenoh

from . import config as cfg
from . import connection, systemd
from .bus import Bus, zenoh_config
from .errors import ConfigError, HeedfulError
from .logtext import OneLineFormatter

log = logging.getLogger(__name__)

C = TypeVar("C", bound=msgspec.Struct)

#: Every section a host config file may have: one per service, and ``[voice]`` (the teacher's voice file).
SECTIONS = {
    "voice",
    "sensing",
    "engagement",
    "quiz",
    "gateway",
    "speech_out",
    "speech_in",
    "marty",
    "logger",
    "monitor",
    "dashboard",
    "student",
    "demo",
    "eval",
}
DEFAULT_ROBOT_ID = "marty-1"


@dataclass
class Service(Generic[C]):
    """What a service tells the runner about itself."""

    name: str
    summary: str
    config_type: type[C]
    run: Callable[[C, Bus, threading.Event], None]
    #: Adds the service's own options; ``apply`` folds them into the config.
    add_arguments: Callable[[argparse.ArgumentParser], None] = lambda parser: None
    apply: Callable[[C, argparse.Namespace], C] = lambda config, args: config
    section: str = ""
    #: The service calls ``bus.ready()`` itself once its slow start-up is done
    #: (a model loaded); until then it is not announced as up.
    announces_ready: bool = False


def common_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every process that joins the bus takes."""
    parser.add_argument("--config", type=Path, help="host config file (TOML; default $HEEDFUL_CONFIG)")
    parser.add_argument("--zenoh-config", type=Path, help="zenoh json5 file (default $HEEDFUL_ZENOH_CONFIG or ./zenoh.json5)")
    parser.add_argument("--robot-id", help=f"this robot's id (default from config, else {DEFAULT_ROBOT_ID})")
    parser.add_argument("--mode", choices=["peer", "client", "router"], help="zenoh session mode")
    parser.add_argument("--connect", action="append", default=[], metavar="ENDPOINT", help="e.g. tcp/192.0.2.10:7447 (repeatable)")
    parser.add_argument("--listen", action="append", default=[], metavar="ENDPOINT", help="e.g. tcp/0.0.0.0:7447 (repeatable)")
    parser.add_argument("--log-level", default=os.environ.get("HEEDFUL_LOG_LEVEL", "INFO"), help="DEBUG, INFO, WARNING")


def setup_logging(level: str) -> None:
    """One line per record on stderr, which journald keeps on the Pi."""
    handler = logging.StreamHandler()
    # Text from the bus (a child's words, a reason) is escaped: one record, one line.
    handler.setFormatter(OneLineFormatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    logging.basicConfig(level=level.upper(), handlers=[handler])


def stop_on_signals() -> threading.Event:
    """An event that SIGTERM and SIGINT set (for tools that run until stopped)."""
    stop = threading.Event()

    def on_signal(signum: int, _frame: object) -> None:
        log.info("%s received, stopping", signal.Signals(signum).name)
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    return stop


def open_session(args: argparse.Namespace, stop: threading.Event | None = None, who: str = "heedful") -> zenoh.Session:
    """Open the Zenoh session the options describe, once it reaches its router.

    Until then ``who`` says every so often that it cannot reach the router
    (:mod:`heedful.shared.connection`) and keeps trying; ``stop`` set first
    raises :class:`~heedful.shared.connection.StoppedWaiting` (exit code 0).
    Afterwards a lost and regained router is logged.
    """
    conf = zenoh_config(args.zenoh_config, mode=args.mode, connect=args.connect, listen=args.listen)
    stop = stop or threading.Event()
    session = connection.open_connected(conf, who, stop)
    if session is None:
        raise connection.StoppedWaiting(f"{who} stopped before it reached the router")
    endpoints = connection.endpoints_of(conf)
    if endpoints:
        connection.watch_connection(session, who, endpoints, stop)
    return session


def robot_id_from(args: argparse.Namespace, host: dict[str, Any]) -> str:
    """The robot id: the flag, else the host file, else ``$HEEDFUL_ROBOT_ID``, else the default."""
    robot_id = args.robot_id or host.get("robot_id") or os.environ.get("HEEDFUL_ROBOT_ID") or DEFAULT_ROBOT_ID
    if not isinstance(robot_id, str):
        raise ConfigError("robot_id", "must be a string")
    return robot_id


def main(service: Service[C], argv: Sequence[str] | None = None) -> int:
    """Run ``service`` as a process; returns the exit code."""
    parser = argparse.ArgumentParser(prog=f"heedful {service.name}", description=service.summary)
    common_arguments(parser)
    service.add_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    try:
        host = cfg.read_host_file(args.config, SECTIONS)
        config = service.apply(cfg.load_section(host, service.section or service.name, service.config_type), args)
        robot_id = robot_id_from(args, host)
        if "voice" in host:  # imported only then: the voice file's checker costs every process a second to import
            from . import voice

            # The host's one voice file, for the gateway's prompts and fallbacks and the robot's own fallbacks.
            voice.choose(cfg.load_section(host, "voice", voice.VoiceSettings).file)
    except HeedfulError as exc:
        log.error("%s", exc)
        return exc.exit_code
    stop = stop_on_signals()
    try:
        # Waits for the router, saying so: "ready" (below) only once connected.
        session = open_session(args, stop, service.name)
    except HeedfulError as exc:
        (log.error if exc.exit_code else log.info)("%s", exc)
        return exc.exit_code

    code = 0
    with session:
        try:
            bus = Bus(session, service.name, robot_id, config=config, alive=False)
        except ConfigError as exc:
            log.error("%s", exc)
            return exc.exit_code

        def announced() -> None:
            log.info("%s ready for robot %s", service.name, robot_id)
            systemd.notify("READY=1")

        bus.on_ready.append(announced)
        log.info("%s started for robot %s", service.name, robot_id)
        if not service.announces_ready:
            bus.ready()
        # Fed only while the session is open and the service's worker threads run.
        systemd.watchdog(bus.healthy, stop)
        try:
            service.run(config, bus, stop)
        except HeedfulError as exc:
            log.error("%s", exc)
            code = exc.exit_code
        finally:
            systemd.notify("STOPPING=1")
            bus.close()
    log.info("%s stopped", service.name)
    return code
