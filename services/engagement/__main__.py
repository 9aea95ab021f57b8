"""``heedful engagement``: observations, quiz and speech state in; triggers and speech out."""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence

from heedful.shared import messages as m
from heedful.shared import topics, voice
from heedful.shared.bus import Bus, Inbox, Presence, Received
from heedful.shared.config import to_builtins
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.service import Service
from heedful.shared.service import main as run_service

from .config import EngagementConfig
from .manager import EngagementManager


def run(config: EngagementConfig, bus: Bus, stop: threading.Event) -> None:
    """Move messages between the bus and the state machine until ``stop``."""
    # The robot's own fallbacks (the gateway down or slow) come from the host's [voice] file too;
    # loading it checks every line (seconds on a Pi), so it is done before the service says it is ready.
    manager = EngagementManager(config, bus.robot_id, fallbacks=Fallbacks(voice.chosen().fallbacks()))
    inbox: Inbox[Received] = Inbox()
    for topic in (topics.OBSERVATION, topics.QUIZ_CONTEXT, topics.SPEECH_STATE, topics.RESPONSE, topics.PREPARED):
        bus.subscribe(topic, inbox.put)
    bus.subscribe(topics.SESSION_STARTED, inbox.put)
    publishers = bus.publishers(
        topics.TRIGGER, topics.PENDING, topics.SPEECH_PREPARE, topics.ENGAGEMENT_SAY, topics.STOP_SPEECH, topics.ENGAGEMENT_SETTINGS
    )
    # The session log keeps the settings, so a replay can reproduce what fired.
    publishers.put(m.EngagementSettings(config=to_builtins(config), t=time.time()))
    bus.watch("speech_out", inbox.put)
    bus.ready()
    while not stop.is_set():
        item = inbox.get(timeout=config.tick_sec)
        now = time.time()
        with bus.handling(item.key if item else ""):
            if item is not None and isinstance(item.msg, Presence):
                manager.speaker_changed(now)
                continue
            if item is not None and isinstance(item.msg, m.SessionStarted):
                publishers.put(m.EngagementSettings(config=to_builtins(config), t=now))
            for msg in manager.handle(item.msg, now) if item else manager.tick(now):
                publishers.put(msg)


SERVICE = Service(
    name="engagement",
    summary="Detect the engagement triggers and see that each gets spoken to.",
    config_type=EngagementConfig,
    run=run,
    announces_ready=True,
)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful engagement``."""
    return run_service(SERVICE, argv)
