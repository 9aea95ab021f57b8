"""``heedful marty``: the robot's body. ``--sim`` when there is no robot.

Acts on this robot's triggers, quiz results, level changes and speech
(``behaviour.py``), and on explicit goals, cancels and the emergency stop on
``marty/goal``, ``marty/cancel`` and ``marty/estop``. Publishes feedback,
results and the robot's status.
"""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence

from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.config import override
from heedful.shared.service import Service
from heedful.shared.service import main as run_service

from .actions import GestureServer
from .behaviour import Behaviour
from .config import MartyConfig
from .driver import MartyDriver, SimDriver

log = logging.getLogger(__name__)


def run(config: MartyConfig, bus: Bus, stop: threading.Event) -> None:
    """Move the robot until ``stop``."""
    status = bus.publisher(topics.ROBOT_STATUS)
    if config.method == "sim":
        driver: SimDriver | MartyDriver = SimDriver(status.put)
    else:
        driver = MartyDriver(config.method, config.locator, status.put, reconnect_sec=config.reconnect_sec)
    server = GestureServer(driver, config.gesture_table(), allow_walking=config.allow_walking,
                           feedback=bus.publisher(topics.GESTURE_FEEDBACK).put, result=bus.publisher(topics.GESTURE_RESULT).put)
    behaviour = Behaviour(config.behaviour_table(), config.speech_wait_sec)
    bus.keep_alive(server.thread)
    inbox: Inbox[Received] = Inbox()
    for topic in (topics.TRIGGER, topics.RESULT, topics.LEVEL, topics.ENGAGEMENT_SAY, topics.QUIZ_SAY, topics.SPEECH_STATE):
        bus.subscribe(topic, inbox.put)
    # These only queue or set flags, so they are safe on the Zenoh thread.
    bus.subscribe(topics.GESTURE_GOAL, lambda item: server.submit(item.msg))
    bus.subscribe(topics.GESTURE_CANCEL, lambda item: server.cancel(item.msg))
    bus.subscribe(topics.ESTOP, lambda item: server.emergency_stop(item.msg))
    log.info("marty (%s) ready", config.method)
    try:
        while not stop.is_set():
            item = inbox.get(timeout=0.1)
            now = time.time()
            with bus.handling(item.key if item else ""):
                goals = behaviour.handle(item.msg, now) if item else []
                for goal in goals + behaviour.tick(now):
                    log.info("gesture %s (%s)", goal.gesture, goal.reason)
                    server.submit(goal)
                    bus.count("gestures")
    finally:
        server.close()
        driver.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sim", action="store_true", help="no robot: log what it would do")
    parser.add_argument("--method", choices=["wifi", "usb", "exp"], help="how to reach the robot")
    parser.add_argument("--locator", help="IP address or serial port")


def apply(config: MartyConfig, args: argparse.Namespace) -> MartyConfig:
    return override(config, method=args.method or ("sim" if args.sim else None), locator=args.locator or None)


SERVICE = Service(name="marty", summary="Move Marty in step with what it says.", config_type=MartyConfig,
                  run=run, add_arguments=add_arguments, apply=apply)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful marty``."""
    return run_service(SERVICE, argv)
