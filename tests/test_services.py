"""Services as real processes over real Zenoh: start, answer, stop cleanly."""

from __future__ import annotations

import time

import pytest
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .conftest import wait_for
from .samples import observation


def image_folder(tmp_path) -> list[str]:
    import cv2

    from . import images

    folder = tmp_path / "frames"
    folder.mkdir()
    cv2.imwrite(str(folder / "0.png"), images.astronaut()[:, :, ::-1])
    return ["--images", str(folder), "--loop"]


#: Each service, with what it needs to start on a machine with no camera.
SERVICES = {
    "engagement": lambda tmp: [],
    "quiz": lambda tmp: [],
    "sensing": image_folder,
    "speech-out": lambda tmp: ["--wav-dir", str(tmp / "voice")],
    "marty": lambda tmp: ["--sim"],
}


@pytest.mark.parametrize("name", SERVICES)
def test_sigterm_exits_zero_within_two_seconds_and_liveliness_goes(name, tmp_path, router, open_peer, spawn) -> None:
    watcher = open_peer()
    alive: Inbox[zenoh.Sample] = Inbox()
    watcher.liveliness().declare_subscriber(topics.alive_key("marty-1", name.replace("-", "_")), alive.put, history=True)
    service = spawn(name, "--connect", router, "--robot-id", "marty-1", *SERVICES[name](tmp_path))
    up = alive.get(20)
    assert up is not None and up.kind == zenoh.SampleKind.PUT, "no liveliness token appeared"
    started = time.monotonic()
    service.proc.terminate()
    code = service.proc.wait(timeout=5)
    assert code == 0, service.stderr[-20:]
    assert time.monotonic() - started < 2.0
    down = alive.get(5)
    assert down is not None and down.kind == zenoh.SampleKind.DELETE
    assert any("stopped" in line for line in service.stderr)


def test_bad_config_value_stops_the_service_naming_the_field(tmp_path, router, spawn) -> None:
    config = tmp_path / "host.toml"
    config.write_text('robot_id = "marty-1"\n[engagement]\nno_answer_sec = -15\n')
    service = spawn("engagement", "--connect", router, "--config", str(config))
    assert service.proc.wait(timeout=20) == 2
    service.wait_stderr("engagement.no_answer_sec", timeout=5)  # the pipe may still be draining after the exit


def test_engagement_process_turns_observations_into_triggers(router, open_peer, spawn) -> None:
    service = spawn("engagement", "--connect", router, "--robot-id", "marty-1")
    bus = Bus(open_peer(), "tester", "marty-1")
    inbox: Inbox[Received] = Inbox()
    bus.subscribe(topics.TRIGGER, inbox.put)
    bus.subscribe(topics.ENGAGEMENT_SAY, inbox.put)
    observations = bus.publisher(topics.OBSERVATION)
    raw = open_peer()

    # Garbage first: the service must shrug it off.
    raw.put(topics.OBSERVATION.key("marty-1"), b"\x00\x01 not msgpack")

    def hand_trigger() -> Received | None:
        observations.put(observation(hand_raised=True, hand_raise_side="right", window_end=time.time()))
        item = inbox.get(0.2)
        return item if item and isinstance(item.msg, m.Trigger) else None

    fired = wait_for(hand_trigger, timeout=20, what="a hand_raised trigger")
    assert fired.msg.type == "hand_raised" and fired.msg.observation.hand_raised
    # No gateway is running: within the response timeout the robot says a fallback itself.
    said = wait_for(
        lambda: (lambda i: i if i and isinstance(i.msg, m.SayRequest) else None)(inbox.get(0.5)), timeout=10, what="a fallback say request"
    )
    assert said.msg.about == fired.msg.id and said.msg.priority == "engagement"
    assert service.proc.poll() is None, "the service died"
    assert service.stop() == 0
