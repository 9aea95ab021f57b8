"""A bounded flood on loopback (issue 17, done-when): every service takes
thousands of well-typed, out-of-range and garbage messages on every key it
consumes, and is alive afterwards with its memory bounded.

Everything is put with congestion control BLOCK, so nothing is dropped on the
way: each service's counters must then show every well-typed message of the
topics it consumes (``received.<topic>``) and every bad one refused
(``rejected``), by the topic table's consumers (shared/topics.py).
"""

from __future__ import annotations

import time
import wave
from pathlib import Path

import msgspec
import numpy as np
import pytest
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .conftest import wait_for
from .fault_server import FaultServer
from .samples import context, observation, one_of_each, trigger

pytestmark = pytest.mark.slow

ROBOT = "marty-1"
#: Messages per kind in the flood (each kind goes to the services that consume it).
PER_KIND = 1500
#: Rounds of bad messages, each round one undecodable and one out-of-range payload on every key.
BAD_ROUNDS = 150
#: Keys answered by a queryable, not a subscriber: a put there reaches nobody.
QUERIED = (topics.RESPONSE_REQUEST,)
#: Keys a service hears under its own id only, never the robot's the flood puts on: the gateway's drain request.
OWN_ID_ONLY = {"gateway": (topics.GATEWAY_DRAIN,)}
BLOCK = zenoh.CongestionControl.BLOCK


def rss_mb(pid: int) -> float:
    """The resident memory of a process, from /proc."""
    for row in Path(f"/proc/{pid}/status").read_text().splitlines():
        if row.startswith("VmRSS:"):
            return int(row.split()[1]) / 1024
    return float("nan")


def silence(path: Path, seconds: int) -> Path:
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(16000)
        out.writeframes(np.zeros(16000 * seconds, "<i2").tobytes())
    return path


def typed_round(i: int) -> list[tuple[topics.Topic, m.Message]]:
    """One round of every well-typed kind in the flood, ``i`` making ids unique."""
    now = time.time()
    text = "7" * 400 + " and " + "x" * 1500
    say = m.SayRequest(id=f"say-f{i}", text="Look at me!", priority="engagement", about=f"t-f{i}", t=now)
    state = m.SpeechState(say_id=f"say-f{i}", state="started" if i % 2 else "finished", priority="question", requested_at=now, t=now)
    response = m.LLMResponse(id=f"r-f{i}", trigger_id=f"t-f{i}", robot_id=ROBOT, trigger_type="hand_raised", mode="grounded",
                             text="Well done!", fallback_used=False, backend_id="b", model="m", received_at=now, total_sec=0.1,
                             backend_sec=0.1, t=now)
    return [
        (topics.OBSERVATION, observation(hand_raised=bool(i % 3), window_end=now)),
        (topics.QUIZ_CONTEXT, context(t=now)),
        (topics.SPEECH_STATE, state),
        (topics.RESPONSE, response),
        (topics.TRANSCRIPT, m.Transcript(text=text, confidence=0.5, start=now, end=now, engine="flood", t=now)),
        (topics.VOICE, m.VoiceActivity(state="started" if i % 2 else "dropped", start=now, t=now)),
        (topics.TYPED_ANSWER, m.TypedAnswer(text=text, t=now)),
        (topics.ENGAGEMENT_SAY, say),
        (topics.QUIZ_SAY, say),
        (topics.STOP_SPEECH, m.StopSpeech(reason="flood", t=now)),
        (topics.TRIGGER, trigger("hand_raised", id=f"t-f{i}", t=now)),
        (topics.GESTURE_GOAL, m.GestureGoal(id=f"g-f{i}", gesture="celebrate", t=now)),
        (topics.GESTURE_CANCEL, m.GestureCancel(goal_id=f"g-none-{i}", t=now)),
        (topics.SPEECH_ENERGY, m.SpeechEnergy(energy=0.5, voiced=True, t=now)),
    ]


def bad_payloads() -> dict[topics.Topic, list[bytes]]:
    """For every key: bytes that are not msgpack, and its message with a time out of range (infinite)."""
    samples = one_of_each()
    assert set(samples) == set(topics.TOPICS), "samples.one_of_each() misses a topic"
    for topic, msg in samples.items():
        assert "t" in msg.__struct_fields__ or topic is topics.OBSERVATION, f"{topic.name}: which field is its time?"
    out = {}
    for topic, msg in samples.items():
        stamp = "t" if "t" in msg.__struct_fields__ else "window_end"  # an observation's time is its window's end
        out[topic] = [b"\xc1 not msgpack", msgspec.msgpack.encode(msgspec.to_builtins(msg) | {stamp: float("inf")})]
    return out


def expected_counts(service: str, rounds: int) -> tuple[dict[str, int], int]:
    """What ``service``'s counters must show at least: well-typed messages by topic name, and bad ones refused."""
    consumed = [t for t in topics.TOPICS if t not in QUERIED and t not in OWN_ID_ONLY.get(service, ())
                and (service in t.consumers or service == "logger")]
    received: dict[str, int] = {}
    for topic, _ in typed_round(0):
        if topic in consumed and service != "logger":
            received[f"received.{topic.name}"] = received.get(f"received.{topic.name}", 0) + rounds
    return received, 2 * BAD_ROUNDS * len(consumed)


def test_every_service_is_alive_with_bounded_memory_after_a_flood(tmp_path, router, open_peer, spawn) -> None:
    backend = FaultServer("ok")
    frames = tmp_path / "frames"
    frames.mkdir()
    import cv2

    from . import images

    cv2.imwrite(str(frames / "0.png"), images.astronaut()[:, :, ::-1])
    connect = ("--connect", router, "--robot-id", ROBOT)
    services = {
        "logger": spawn("logger", *connect),
        "engagement": spawn("engagement", *connect),
        "quiz": spawn("quiz", *connect, "--questions", "500"),
        "speech_out": spawn("speech-out", *connect, "--wav-dir", str(tmp_path / "voice")),
        "marty": spawn("marty", *connect, "--sim"),
        "sensing": spawn("sensing", *connect, "--images", str(frames), "--loop", "--fps", "2"),
        "speech_in": spawn("speech-in", *connect, "--wav", str(silence(tmp_path / "quiet.wav", 600)), "--engine", "whisper"),
        "gateway": spawn("gateway", "--connect", router, "--robot-id", "gpu-host", "--endpoint", backend.endpoint),
    }
    try:
        watcher = open_peer()
        robot_of = {name: ("gpu-host" if name == "gateway" else ROBOT) for name in services}

        def info(name: str) -> m.ServiceInfo | None:
            for reply in watcher.get(topics.info_key(robot_of[name], name), timeout=2):
                if reply.ok is not None:
                    return msgspec.msgpack.decode(reply.ok.payload.to_bytes(), type=m.ServiceInfo)
            return None

        for name in services:
            wait_for(lambda name=name: info(name), timeout=120, what=f"{name} to answer its info query")
        # Subscribed and loaded (speech-in answers its info query before its recogniser is loaded, the logger
        # before it subscribes).
        services["speech_in"].wait_stderr("listening", timeout=120)
        services["logger"].wait_stderr("recording", timeout=120)
        time.sleep(2)
        before = {name: rss_mb(proc.proc.pid) for name, proc in services.items()}
        bus = Bus(open_peer(), "flood", ROBOT)
        raw = open_peer()
        time.sleep(1)  # the flood's session has joined the router's routes
        encoder = msgspec.msgpack.Encoder()
        bad = bad_payloads()
        started = time.monotonic()
        for i in range(1, PER_KIND + 1):
            for topic, msg in typed_round(i):
                raw.put(topic.key(ROBOT), encoder.encode(msg), congestion_control=BLOCK)
            if i <= BAD_ROUNDS:
                for topic, payloads in bad.items():
                    for payload in payloads:
                        raw.put(topic.key(ROBOT), payload, congestion_control=BLOCK)
        sent = time.monotonic() - started
        time.sleep(5)  # let the queues drain: this is a measurement, not a wait for an event
        contexts: Inbox[Received] = Inbox()
        bus.subscribe(topics.QUIZ_CONTEXT, contexts.put)
        print(f"\nflood: {PER_KIND} rounds of {len(typed_round(0))} messages and {BAD_ROUNDS} rounds of "
              f"{sum(map(len, bad.values()))} bad ones in {sent:.1f} s")
        print(f"{'service':12} {'RSS before':>11} {'RSS after':>10}  counters")
        short: list[str] = []
        for name, proc in services.items():
            assert proc.proc.poll() is None, f"{name} died in the flood: {proc.stderr[-10:]}"
            alive = wait_for(lambda name=name: info(name), timeout=20, what=f"{name} to answer after the flood")
            after = rss_mb(proc.proc.pid)
            keep = {k: v for k, v in alive.counters.items() if k.startswith(("rejected", "handler", "received", "errors"))}
            print(f"{name:12} {before[name]:9.0f} MB {after:8.0f} MB  {keep}")
            assert after - before[name] < 200, f"{name} grew by {after - before[name]:.0f} MB"
            received, rejected = expected_counts(name, PER_KIND)
            short += [f"{name} {counter} {alive.counters.get(counter, 0)} < {least}" for counter, least in received.items()
                      if alive.counters.get(counter, 0) < least]
            if alive.counters.get("rejected", 0) < rejected:
                short.append(f"{name} rejected {alive.counters.get('rejected', 0)} < {rejected}")
        assert not short, "a service did not count what it was sent:\n" + "\n".join(short)
        wait_for(lambda: (item := contexts.get(0.5)) is not None and item.msg.t > time.time() - 3, timeout=10,
                 what="the quiz to keep publishing its context after the flood")
    finally:
        backend.close()
