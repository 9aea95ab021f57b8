"""``heedful gateway``: answers every robot's triggers and questions with validated replies.

This module parses options and calls :func:`serve.run`; what runs is in
``scheduler.py`` (the work from the bus, per robot), ``responder.py`` and
``tutor.py`` (a trigger's reply, a question's reply), ``attempts.py`` (the one
loop that asks the model), ``slots.py`` (priorities at the model),
``keepwarm.py``, ``warmup.py``, ``health.py`` (the status on the bus) and
``ownership.py`` (several gateways sharing a classroom). With no endpoint
configured it starts the embedded llama.cpp server.

``heedful gateway --drain --robot-id HOST`` asks the running gateway HOST to
hand its robots to the other gateways, finish its work and stop.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import time
from collections.abc import Sequence

import msgspec
import zenoh

from heedful.shared import config as cfg
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus
from heedful.shared.config import override
from heedful.shared.errors import HeedfulError
from heedful.shared.service import (
    SECTIONS,
    Service,
    common_arguments,
    open_session,
    robot_id_from,
    setup_logging,
)
from heedful.shared.service import main as run_service

from .config import GatewayConfig


def run(config: GatewayConfig, bus: Bus, stop: threading.Event) -> None:
    """The gateway (``serve.run``), imported only to serve: ``--drain`` and ``--help`` need none of it
    (the checker loads its embedding model on import)."""
    from .serve import run as serve

    serve(config, bus, stop)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--endpoint", help="OpenAI-compatible base URL (default: the embedded llama.cpp server)")
    parser.add_argument("--model", help="model name to request")
    parser.add_argument("--ungrounded", action="store_true", help="ungrounded prompts for every robot (experiments)")
    parser.add_argument("--drain", action="store_true",
                        help="ask the running gateway named by --robot-id to hand its robots over, finish and stop; then exit")


def apply(config: GatewayConfig, args: argparse.Namespace) -> GatewayConfig:
    return override(config, endpoint=args.endpoint or None, model=args.model or None,
                    mode="ungrounded" if args.ungrounded else None)


SERVICE = Service(
    name="gateway",
    summary="Answer every robot's engagement triggers with validated, grounded LLM responses.",
    config_type=GatewayConfig,
    run=run,
    add_arguments=add_arguments,
    apply=apply,
    announces_ready=True,
)


log = logging.getLogger(__name__)


def drain(argv: Sequence[str] | None = None, timeout: float = 30.0) -> int:
    """``heedful gateway --drain``: ask the gateway named by ``--robot-id`` to drain, and wait until it has stopped."""
    parser = argparse.ArgumentParser(prog="heedful gateway --drain")
    common_arguments(parser)
    add_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    try:
        robot_id = robot_id_from(args, cfg.read_host_file(args.config, SECTIONS))
        session = open_session(args)
    except HeedfulError as exc:
        log.error("%s", exc)
        return exc.exit_code
    except zenoh.ZError as exc:
        log.error("cannot reach the router (%s): give its endpoint with --connect", exc)
        return 1
    with session:
        alive = topics.alive_key(robot_id, "gateway")
        # A session just opened may not have heard the router's tokens yet: ask again for a few seconds.
        until = time.monotonic() + 6.0
        while not (found := [r for r in session.liveliness().get(alive, timeout=1.0) if r.ok is not None]) and time.monotonic() < until:
            time.sleep(0.2)
        if not found:
            log.error("no gateway %r is running on this router (give the gateway's own --robot-id)", robot_id)
            return 1
        gone = threading.Event()
        watching = session.liveliness().declare_subscriber(alive, lambda s: gone.set() if s.kind == zenoh.SampleKind.DELETE else None)
        session.put(topics.GATEWAY_DRAIN.key(robot_id), msgspec.msgpack.encode(m.DrainRequest(t=time.time())))
        log.info("asked gateway %s to hand its robots over and stop", robot_id)
        drained = gone.wait(timeout)
        watching.undeclare()
    if not drained:
        log.error("gateway %s did not stop within %.0f s", robot_id, timeout)
        return 1
    log.info("gateway %s drained: its robots are served by the others", robot_id)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful gateway``."""
    if "--drain" in (list(argv) if argv is not None else sys.argv[1:]):
        return drain(argv)
    return run_service(SERVICE, argv)
