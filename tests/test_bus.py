"""The message contract on real Zenoh: every type round-trips, bad payloads are
dropped with the failing field named, and the subscriber keeps running."""

from __future__ import annotations

import time

import msgspec
import pytest
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.clock import CHECKED

from .conftest import wait_for
from .samples import observation, one_of_each


def test_every_message_round_trips_between_two_sessions(open_peer) -> None:
    sender = Bus(open_peer(), "tester", "marty-1")
    receiver = Bus(open_peer(), "listener", "marty-1")
    inbox: Inbox[Received] = Inbox()
    # Stamps that change what happens are checked against the receiver's clock (shared/clock.py): sent now.
    samples = {topic: msgspec.structs.replace(msg, t=time.time()) if isinstance(msg, CHECKED) else msg
               for topic, msg in one_of_each().items()}
    assert set(samples) == set(topics.TOPICS), "a topic has no sample message"
    for topic in samples:
        receiver.subscribe(topic, inbox.put)
    publishers = {topic: sender.publisher(topic) for topic in samples}
    # Declarations propagate through the router asynchronously; wait until the
    # first publisher's messages arrive before sending the set.
    wait_for(lambda: publishers[topics.OBSERVATION].put(samples[topics.OBSERVATION]) or inbox.get(0.05), what="the first message")
    while inbox.get(0.2):
        pass
    for topic, msg in samples.items():
        publishers[topic].put(msg)
    got = {}
    for _ in samples:
        item = inbox.get(5)
        assert item is not None, f"only {len(got)} of {len(samples)} arrived"
        got[item.key] = item.msg
    for topic, msg in samples.items():
        assert got[topic.key("marty-1")] == msg
    sender.close()
    receiver.close()


def test_publisher_refuses_the_wrong_type(open_peer) -> None:
    bus = Bus(open_peer(), "tester", "marty-1")
    with pytest.raises(TypeError, match="carries Observation"):
        bus.publisher(topics.OBSERVATION).put(m.TypedAnswer(text="3", t=1.0))  # type: ignore[arg-type]
    bus.close()


@pytest.mark.parametrize(
    ("payload", "field"),
    [
        (b"\xc1garbage", "MessagePack"),
        (msgspec.msgpack.encode(m.TypedAnswer(text="3", t=1.0)), "$.message"),
        (msgspec.msgpack.encode({**msgspec.to_builtins(observation()), "gaze_on_robot": 1.7}), "$.gaze_on_robot"),
        (msgspec.msgpack.encode({**msgspec.to_builtins(observation()), "frames": "many"}), "$.frames"),
    ],
    ids=["garbage", "wrong-type", "out-of-range", "wrong-field-type"],
)
def test_bad_payload_is_dropped_reported_and_survived(open_peer, payload: bytes, field: str) -> None:
    raw = open_peer()
    receiver = Bus(open_peer(), "engagement", "marty-1")
    inbox: Inbox[Received] = Inbox()
    errors: Inbox[zenoh.Sample] = Inbox()
    receiver.subscribe(topics.OBSERVATION, inbox.put)
    raw.declare_subscriber(topics.error_topic("engagement").key("marty-1"), errors.put)
    key = topics.OBSERVATION.key("marty-1")
    good = msgspec.msgpack.encode(observation())
    wait_for(lambda: raw.put(key, good) or inbox.get(0.05), what="the subscriber")

    raw.put(key, payload)
    report = errors.get(5)
    assert report is not None, "no ServiceError was published"
    error = msgspec.msgpack.decode(report.payload.to_bytes(), type=m.ServiceError)
    assert error.kind == "bad_message" and error.key == key and field in error.detail
    assert receiver.counters["rejected"] == 1

    raw.put(key, good)  # still alive and still delivering
    item = inbox.get(5)
    assert item is not None and item.msg == observation()
    receiver.close()


def test_info_queryable_answers_with_counters(open_peer) -> None:
    service = Bus(open_peer(), "quiz", "marty-2")
    service.count("questions", 3)
    asker = open_peer()

    def ask() -> m.ServiceInfo | None:
        for reply in asker.get(topics.info_key("marty-2", "quiz"), timeout=1.0):
            if reply.ok is not None:
                return msgspec.msgpack.decode(reply.ok.payload.to_bytes(), type=m.ServiceInfo)
        return None

    info = wait_for(ask, what="an info reply")
    assert info.service == "quiz" and info.robot_id == "marty-2" and info.counters["questions"] == 3
    service.close()


def test_robot_id_that_is_a_wildcard_is_refused(open_peer) -> None:
    from heedful.shared.errors import ConfigError

    with pytest.raises(ConfigError, match="robot_id"):
        Bus(open_peer(), "quiz", "marty/*")


def test_tap_prints_what_another_process_publishes(open_peer, router, spawn) -> None:
    tap = spawn("tap", "--connect", router)
    sender = Bus(open_peer(), "tester", "marty-1")
    samples = one_of_each()
    publishers = {topic: sender.publisher(topic) for topic in samples}
    json_decoder = msgspec.json.Decoder()
    first = topics.OBSERVATION

    def tap_sees_first() -> bool:
        publishers[first].put(samples[first])
        try:
            return '"sensing.observation"' in tap.lines.get(timeout=0.2)
        except Exception:
            return False

    wait_for(tap_sees_first, timeout=15, what="tap to print the first message")
    while not tap.lines.empty():
        tap.lines.get()
    for topic, msg in samples.items():
        publishers[topic].put(msg)
    seen: dict[str, object] = {}
    while len(seen) < len(samples):
        record = json_decoder.decode(tap.readline())
        seen[record["key"]] = record
    for topic, msg in samples.items():
        record = seen[topic.key("marty-1")]
        assert "error" not in record
        assert msgspec.convert(record["msg"], topic.type) == msg
    sender.close()
    assert tap.stop() == 0
