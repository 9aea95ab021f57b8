"""The teacher's voice file, set once as ``[voice] file``: the gateway's fallbacks and
the robot's own (the gateway down) both come from it."""

from __future__ import annotations

import asyncio
import re
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from heedful.shared import messages as m
from heedful.shared import topics, voice
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.errors import ConfigError

from .conftest import REPO, wait_for
from .samples import observation, trigger

#: A teacher's own fallbacks for a child who looks away (ten, as the file asks).
TEACHER_LINES = [
    "Eyes back on me please, class star.",
    "Hey there, look back at me and we carry on.",
    "Turn around and look at me, please.",
    "Back to our quiz now, please look this way.",
    "I would love your eyes on this one.",
    "Look at me again and let us keep going.",
    "Turn back to me, we are not done yet.",
    "Please look at me while I talk.",
    "Our quiz is over here, look back this way.",
    "Look at me and listen to the next bit.",
]


def teacher_copy(folder: Path) -> Path:
    """The shipped voice file with the head_turned fallbacks replaced, as a teacher would edit a copy."""
    text = (REPO / "quiz" / "voice" / "default.toml").read_text()
    head = text.index("[head_turned]")
    start = text.index("fallbacks = [", head)
    end = text.index("]", start)
    lines = "".join(f'  "{line}",\n' for line in TEACHER_LINES)
    text = text[:start] + "fallbacks = [\n" + lines + text[end:]
    text = re.sub(r'^name = "[^"]*"', 'name = "ms-okafor"', text, count=1, flags=re.M)
    path = folder / "my-voice.toml"
    path.write_text(text)
    return path


@pytest.fixture
def chosen_voice() -> Iterator[None]:
    yield
    voice.choose("")


def test_the_gateway_falls_back_on_the_teachers_lines(tmp_path: Path, chosen_voice) -> None:
    from heedful.services.gateway.backend import Backend
    from heedful.services.gateway.config import GatewayConfig
    from heedful.services.gateway.responder import Responder

    voice.choose(str(teacher_copy(tmp_path)))

    async def go() -> m.LLMResponse:
        backend = Backend("http://127.0.0.1:9/v1")  # nothing listens on the discard port: the model server is down
        try:
            return await Responder(GatewayConfig(deadline_sec=1.0), backend).respond(trigger("head_turned"), "marty-1")
        finally:
            await backend.aclose()

    response = asyncio.run(go())
    assert response.fallback_used and response.text in TEACHER_LINES


def test_a_bad_voice_file_setting_names_voice_file(tmp_path: Path, chosen_voice) -> None:
    voice.choose(str(tmp_path / "missing.toml"))
    with pytest.raises(ConfigError, match=r"voice\.file"):
        voice.chosen()


def test_the_robot_says_the_teachers_fallback_when_no_gateway_answers(tmp_path: Path, router, open_peer, spawn) -> None:
    host = tmp_path / "host.toml"
    host.write_text(f'robot_id = "marty-1"\n[voice]\nfile = "{teacher_copy(tmp_path)}"\n')
    service = spawn("engagement", "--connect", router, "--config", str(host))
    bus = Bus(open_peer(), "tester", "marty-1")
    said: Inbox[Received] = Inbox()
    bus.subscribe(topics.ENGAGEMENT_SAY, said.put)
    observations = bus.publisher(topics.OBSERVATION)
    service.wait_stderr("engagement ready", timeout=30)
    started = time.time()
    # Looking away long enough for a head_turned trigger; no gateway runs, so the robot answers itself.
    got = wait_for(lambda: observations.put(observation(head_yaw_deg=60.0, gaze_on_robot=0.0, window_end=time.time()))
                   or said.get(0.3), timeout=40, what="the robot's own fallback")
    assert got.msg.fallback == "response_timeout" and got.msg.text in TEACHER_LINES, got.msg
    assert time.time() - started < 40
    assert service.stop() == 0
