"""heedful in the robotics tools people already use: MCAP files, a live Foxglove view, ROS 2 messages."""

from __future__ import annotations

import asyncio
import json
import re
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import msgspec
import pytest

from heedful.services.logger.recorder import Recorder
from heedful.shared import messages as m
from heedful.shared import ros2, schemas, topics
from heedful.shared.bus import Bus, free_port
from heedful.shared.sessions import SessionStore

from .conftest import wait_for
from .samples import T0, observation, one_of_each

SESSION = "s-00ec0501"
ROBOT = "marty-1"


def record_every_type(store: SessionStore) -> list[tuple[str, float, dict]]:
    """A finished session with one record of every message type, an error and a key heedful does not know."""
    recorder, encoder = Recorder(store), msgspec.json.Encoder()
    samples = [(t.key(ROBOT), msg) for t, msg in one_of_each().items() if t not in (topics.SESSION_STARTED, topics.SESSION_ENDED)]
    records: list[tuple[str, m.Message | dict]] = [
        (topics.SESSION_STARTED.key(ROBOT), m.SessionStarted(session_id=SESSION, bank="maths-7-14", t=T0)),
        *samples,
        (topics.error_topic("gateway").key(ROBOT), m.ServiceError(service="gateway", kind="backend_down", detail="refused", t=T0 + 7)),
        (f"heedful/{ROBOT}/future/thing", {"message": "future.thing", "x": 1}),
        (topics.SESSION_ENDED.key(ROBOT), m.SessionEnded(session_id=SESSION, reason="finished", t=T0 + 9)),
    ]
    written = []
    for i, (key, msg) in enumerate(records):
        at = T0 + 0.25 * i
        line = encoder.encode({"key": key, "at": at, "msg": msg})
        recorder.record(key, at, line, msg if isinstance(msg, m.Message) else m.TypedAnswer(text="", t=at))
        written.append((key, at, msgspec.json.decode(encoder.encode(msg))))
    assert store.is_final(SESSION)
    return written


class JsonDecoderFactory:
    """Decodes the export's JSON channels for the MCAP reader (the ROS 2 factory does the CDR ones)."""

    def decoder_for(self, message_encoding: str, schema: object) -> object:
        return msgspec.json.decode if message_encoding == "json" else None


def export(tmp_path: Path, heedful_env: dict[str, str], *extra: str) -> Path:
    out = tmp_path / f"session{'-'.join(extra)}.mcap"
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path))
    done = subprocess.run([sys.executable, "-m", "heedful.services.cli", "sessions", "export", SESSION, "--mcap", str(out), *extra],
                          env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    return out


def test_session_exports_to_mcap_with_every_record_and_schema(tmp_path: Path, heedful_env: dict[str, str]) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    written = record_every_type(SessionStore(tmp_path / "sessions"))

    # JSON: every record on its key's channel, with the msgspec contract's schema.
    with export(tmp_path, heedful_env).open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        read = [(schema, channel, message) for schema, channel, message in reader.iter_messages(log_time_order=False)]
        metadata = {record.name: record.metadata for record in reader.iter_metadata()}
    assert len(read) == len(written)
    assert summary.statistics.message_count == len(written)
    assert metadata["heedful.session"]["session_id"] == SESSION and metadata["heedful.session"]["robot_id"] == ROBOT
    for (key, at, msg), (schema, channel, message) in zip(written, read, strict=True):
        assert channel.topic == "/" + key and channel.message_encoding == "json"
        assert message.log_time == round(at * 1e9)
        assert message.publish_time == round(msg.get("t", msg.get("window_end", at)) * 1e9)
        decoder = topics.decoder_for_key(key)
        if decoder is None:  # the key heedful does not know: kept, without a schema
            assert schema is None and msgspec.json.decode(message.data) == msg
            continue
        assert schema.encoding == "jsonschema" and schema.name == schemas.schema_name(decoder.type)
        json_schema = msgspec.json.decode(schema.data)
        assert set(msg) <= set(json_schema["properties"]) and set(json_schema["required"]) <= set(msg)
        decoded = msgspec.json.decode(message.data, type=decoder.type)
        assert msgspec.to_builtins(decoded) == msg
    assert len({s.name for s in summary.schemas.values()}) == len(summary.schemas)  # one schema per type
    assert len({c.topic for c in summary.channels.values()}) == len(summary.channels) == len({k for k, _, _ in written})

    # --ros2: the four types heedful_msgs defines in CDR, read back by the ROS 2 decoder.
    with export(tmp_path, heedful_env, "--ros2").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        assert reader.get_header().profile == "ros2"
        everything = list(reader.iter_decoded_messages(log_time_order=False))
    assert [(c.topic, mm.log_time) for _, c, mm, _ in everything] == [("/" + k, round(at * 1e9)) for k, at, _ in written]
    decoded_ros = {channel.topic: (schema, ros) for schema, channel, _, ros in everything if channel.message_encoding == "cdr"}
    samples = one_of_each()
    assert set(decoded_ros) == {"/" + t.key(ROBOT) for t in ros2.ROS2_TYPES}
    for topic, type_name in ros2.ROS2_TYPES.items():
        schema, ros = decoded_ros["/" + topic.key(ROBOT)]
        assert schema.name == type_name and schema.encoding == "ros2msg"
        assert ros.stamp.sec == int(samples[topic].t if hasattr(samples[topic], "t") else samples[topic].window_end)
    obs = decoded_ros["/" + topics.OBSERVATION.key(ROBOT)][1]
    assert (obs.gaze_on_robot, obs.head_yaw_deg, obs.frames, obs.hand_raise_side) == (0.9, 3.5, 150, "none")
    trig = decoded_ros["/" + topics.TRIGGER.key(ROBOT)][1]
    expected = ("head_turned", m.PRIORITY["head_turned"], -48.0, "q-add-1-01")
    assert (trig.type, trig.priority, trig.observation.head_yaw_deg, trig.question_id) == expected
    assert decoded_ros["/" + topics.RESPONSE.key(ROBOT)][1].text == "Hey there, look back at me!"
    assert decoded_ros["/" + topics.ROBOT_STATUS.key(ROBOT)][1].battery == pytest.approx(0.8)


async def foxglove_client(url: str, wanted: set[str], subscribed: threading.Event, timeout: float) -> dict[str, tuple[dict, list[bytes]]]:
    """A Foxglove WebSocket protocol client: subscribe to ``wanted`` topics, return each one's channel and first messages."""
    import websockets

    channels: dict[int, dict] = {}
    by_subscription: dict[int, int] = {}
    received: dict[int, list[bytes]] = {}
    async with asyncio.timeout(timeout), websockets.connect(url, subprotocols=["foxglove.sdk.v1"]) as ws:
        assert ws.subprotocol == "foxglove.sdk.v1"
        while len([c for c in received.values() if c]) < len(wanted):
            frame = await ws.recv()
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "advertise":
                    for channel in op["channels"]:
                        if channel["topic"] in wanted and channel["id"] not in channels:
                            channels[channel["id"]] = channel
                            subscription = len(by_subscription) + 1
                            by_subscription[subscription] = channel["id"]
                            received[channel["id"]] = []
                            await ws.send(
                                json.dumps({"op": "subscribe", "subscriptions": [{"id": subscription, "channelId": channel["id"]}]})
                            )
                    if len(channels) == len(wanted):
                        subscribed.set()
                continue
            opcode, subscription, _log_time = struct.unpack_from("<BIQ", frame)
            assert opcode == 1, f"unexpected binary opcode {opcode}"  # 1: message data
            received[by_subscription[subscription]].append(frame[13:])
    return {channels[cid]["topic"]: (channels[cid], data) for cid, data in received.items()}


def test_foxglove_bridge_streams_a_running_engagement_service(router, open_peer, spawn) -> None:
    engagement = spawn("engagement", "--connect", router, "--robot-id", ROBOT)
    engagement.wait_stderr("engagement ready", timeout=30)
    port = free_port()
    bridge = spawn("foxglove", "--connect", router, "--port", str(port))
    bridge.wait_stderr("foxglove bridge ready on ws://127.0.0.1:", timeout=30)
    sensing = open_peer()
    observations = Bus(sensing, "sensing", ROBOT).publisher(topics.OBSERVATION)
    subscribed, done = threading.Event(), threading.Event()

    def child() -> None:
        # An attentive child until the client has subscribed, then a hand goes up.
        deadline = time.monotonic() + 40
        while not done.is_set() and time.monotonic() < deadline:
            hand = subscribed.is_set()
            sensing.put(topics.OBSERVATION.key(ROBOT), b"\x93not an observation")  # dropped; the bridge goes on
            observations.put(observation(hand_raised=hand, hand_raise_side="left" if hand else "none", window_end=time.time()))
            time.sleep(0.1)

    thread = threading.Thread(target=child, daemon=True)
    thread.start()
    wanted = {schemas.channel_topic(topics.OBSERVATION.key(ROBOT)), schemas.channel_topic(topics.TRIGGER.key(ROBOT))}
    try:
        got = asyncio.run(foxglove_client(f"ws://127.0.0.1:{port}", wanted, subscribed, timeout=40))
    finally:
        done.set()
        thread.join(timeout=5)
    for topic, kind in ((topics.OBSERVATION, m.Observation), (topics.TRIGGER, m.Trigger)):
        channel, data = got[schemas.channel_topic(topic.key(ROBOT))]
        assert channel["encoding"] == "json" and channel["schemaEncoding"] == "jsonschema"
        assert channel["schemaName"] == schemas.schema_name(kind)
        assert json.loads(channel["schema"])["properties"].keys() >= set(kind.__struct_fields__)
        first = msgspec.json.decode(data[0], type=kind)
        if kind is m.Trigger:
            assert first.type == "hand_raised" and first.robot_id == ROBOT and first.observation.hand_raised
    assert engagement.proc.poll() is None and bridge.proc.poll() is None
    assert bridge.stop() == 0
    stopped = bridge.wait_stderr("foxglove bridge stopped after", timeout=10)
    assert int(re.search(r"\((\d+) not decodable\)", stopped).group(1)) >= 1


# ROS 2 ----------------------------------------------------------------------

# The examples of ros2/rmw_zenoh docs/design.md (commit 99a6a2bd), for demo_nodes_cpp's talker and listener.
STRING_HASH = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
DOC_KEYS = {
    "/chatter": "0/chatter/std_msgs::msg::dds_::String_/" + STRING_HASH,
    "/robot1/chatter": "0/robot1/chatter/std_msgs::msg::dds_::String_/" + STRING_HASH,
}
#: rosidl's hash of geometry_msgs/msg/PoseStamped in Jazzy (Header -> Time, Pose -> Point, Quaternion).
POSE_STAMPED_HASH = "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
DOC_NODE_TOKEN = "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener"
DOC_PUBLISHER_TOKEN = ("@ros2_lv/2/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/"
                       f"std_msgs::msg::dds_::String_/{STRING_HASH}/::,7:,:,:,,")


def test_ros2_keys_tokens_and_attachment_follow_rmw_zenohs_documented_format() -> None:
    import zenoh.ext

    from heedful.services.tools.ros2 import rmw_zenoh
    from heedful.services.tools.ros2.bridge import Ros2Bridge
    from heedful.shared.errors import ConfigError

    # rosbags' REP-2016 hash of a Jazzy type is the one rmw_zenoh's documentation shows; and for a type
    # nesting others two levels deep (as Trigger nests Observation and Time), the one rosidl generates.
    assert ros2.typestore().hash_rihs01("std_msgs/msg/String") == STRING_HASH
    assert ros2.typestore().hash_rihs01("geometry_msgs/msg/PoseStamped") == POSE_STAMPED_HASH
    for topic, key in DOC_KEYS.items():
        assert rmw_zenoh.topic_key(0, topic, "std_msgs/msg/String", STRING_HASH) == key
    assert rmw_zenoh.node_token(2, "aac3178e146ba6f1fc6e6a4085e77f21", 0, "/", "listener") == DOC_NODE_TOKEN
    assert rmw_zenoh.publisher_token(2, "8b20917502ee955ac4476e0266340d5c", 0, 10, "/", "talker", "/chatter",
                                     "std_msgs/msg/String", STRING_HASH, qos="::,7:,:,:,,") == DOC_PUBLISHER_TOKEN

    # The attachment: int64 LE sequence number, int64 LE ns timestamp, GID length byte, 16 GID bytes.
    gid = bytes(range(16))
    attached = rmw_zenoh.attachment(7, 1_760_000_000_123_456_789, gid)
    assert attached == struct.pack("<qqB", 7, 1_760_000_000_123_456_789, 16) + gid
    assert zenoh.ext.z_deserialize(tuple[zenoh.ext.Int64, zenoh.ext.Int64, bytes], zenoh.ZBytes(attached)) == (
        7,
        1_760_000_000_123_456_789,
        gid,
    )

    bridge = Ros2Bridge(rmw_zenoh.namespace_for("marty-1"), domain_id=3)
    keys = {topic: ros.key for topic, ros in bridge.topics.items()}
    assert (
        keys[topics.OBSERVATION]
        == f"3/marty_1/heedful/observation/heedful_msgs::msg::dds_::Observation_/{ros2.type_hash('heedful_msgs/msg/Observation')}"
    )
    assert keys[topics.ROBOT_STATUS].startswith("3/marty_1/heedful/robot_status/heedful_msgs::msg::dds_::RobotStatus_/RIHS01_")
    assert all(re.fullmatch(r"3/marty_1/heedful/[a-z_]+/heedful_msgs::msg::dds_::[A-Za-z]+_/RIHS01_[0-9a-f]{64}", k) for k in keys.values())
    tokens = bridge.tokens("aac3178e146ba6f1fc6e6a4085e77f21")
    assert tokens[0] == "@ros2_lv/3/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%marty_1/heedful_bridge"
    assert tokens[1].startswith("@ros2_lv/3/aac3178e146ba6f1fc6e6a4085e77f21/0/1/MP/%/%marty_1/heedful_bridge/"
                                "%marty_1%heedful%observation/heedful_msgs::msg::dds_::Observation_/RIHS01_")
    assert rmw_zenoh.namespace_for("7-up") == "/robot_7_up"
    for bad in ("marty-1", "/marty-1", "/2nd", "/a__b", ""):
        with pytest.raises(ConfigError, match="--namespace"):
            Ros2Bridge(bad)


def test_ros2_messages_round_trip_through_rosbags_and_mcaps_cdr_decoder() -> None:
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    samples = one_of_each()
    unknown_battery = m.RobotStatus(connection="disconnected", method="wifi", battery=None, detail="no reply", t=T0)
    for topic, type_name in ros2.ROS2_TYPES.items():
        for msg in (samples[topic], unknown_battery) if topic is topics.ROBOT_STATUS else (samples[topic],):
            data = ros2.serialize(msg)
            assert data[:4] == b"\x00\x01\x00\x00"  # CDR, little-endian
            by_rosbags = ros2.deserialize(data, type_name)
            assert bytes(ros2.typestore().serialize_cdr(by_rosbags, type_name)) == data
            schema = Schema(id=1, name=type_name, encoding="ros2msg", data=ros2.definition(type_name).encode())
            by_mcap = DecoderFactory().decoder_for("cdr", schema)(data)
            for decoded in (by_rosbags, by_mcap):
                match msg:
                    case m.Observation():
                        assert (decoded.gaze_on_robot, decoded.head_yaw_deg, decoded.hand_raise_side, decoded.frames) == (
                            0.9,
                            3.5,
                            "none",
                            150,
                        )
                        assert decoded.stamp.sec == int(msg.window_end) and decoded.window_start.sec == int(msg.window_start)
                    case m.Trigger():
                        assert (decoded.id, decoded.type, decoded.priority, decoded.quiz_state) == (
                            msg.id,
                            "head_turned",
                            m.PRIORITY["head_turned"],
                            "waiting",
                        )
                        assert decoded.observation.head_yaw_deg == -48.0 and decoded.observation.face_detected is True
                    case m.LLMResponse():
                        assert (decoded.text, decoded.trigger_id, decoded.fallback_used, decoded.total_sec) == (
                            msg.text,
                            "t-0001",
                            False,
                            0.45,
                        )
                        assert decoded.stamp.sec == 1_760_000_000 and abs(decoded.stamp.nanosec - 450_000_000) < 1000
                    case m.RobotStatus(battery=None):
                        assert decoded.battery != decoded.battery and decoded.detail == "no reply"  # NaN
                    case m.RobotStatus():
                        assert (decoded.connection, decoded.battery) == ("simulated", pytest.approx(0.8))
    with pytest.raises(TypeError, match="SpeechState has no ROS 2 type"):
        ros2.serialize(samples[topics.SPEECH_STATE])
    # The package a ROS 2 workspace builds names every definition the bridge uses.
    cmake = (ros2.PACKAGE_DIR / "CMakeLists.txt").read_text()
    assert all(f'"msg/{name.rsplit("/", 1)[1]}.msg"' in cmake for name in ros2.ROS2_TYPES.values())


def test_ros2_bridge_publishes_cdr_on_rmw_zenoh_keys_over_real_zenoh(router, open_peer, spawn) -> None:
    import zenoh
    import zenoh.ext

    bridge = spawn("ros2", "--connect", router, "--ros-connect", router, "--robot-id", ROBOT)
    bridge.wait_stderr("ros2 bridge ready", timeout=30)
    ros_node = open_peer()  # where a ROS 2 node with rmw_zenoh would subscribe: the exact topic keys
    expected = {
        topics.OBSERVATION: ("observation", "Observation"), topics.TRIGGER: ("trigger", "Trigger"),
        topics.RESPONSE: ("response", "Response"), topics.ROBOT_STATUS: ("robot_status", "RobotStatus"),
    }
    got: dict[topics.Topic, list[zenoh.Sample]] = {}
    for topic, (name, kind) in expected.items():
        key = f"0/marty_1/heedful/{name}/heedful_msgs::msg::dds_::{kind}_/{ros2.type_hash('heedful_msgs/msg/' + kind)}"
        got[topic] = []
        ros_node.declare_subscriber(key, got[topic].append)
    samples = one_of_each()
    heedful_side = open_peer()
    publishers = {topic: Bus(heedful_side if topic is topics.TRIGGER else open_peer(), topic.service, ROBOT).publisher(topic)
                  for topic in expected}

    def all_arrived() -> bool:
        heedful_side.put(topics.TRIGGER.key(ROBOT), b"\x93not a trigger")  # dropped; the bridge goes on
        for topic, publisher in publishers.items():
            publisher.put(samples[topic])
        return all(len(s) >= 2 for s in got.values())

    wait_for(all_arrived, timeout=20, what="every topic twice on its rmw_zenoh key")
    bridge.wait_stderr(f"dropped a bad message on {topics.TRIGGER.key(ROBOT)}", timeout=10)
    now_ns = time.time_ns()
    for topic, arrived in got.items():
        for sample in arrived:
            assert ros2.deserialize(sample.payload.to_bytes(), ros2.ROS2_TYPES[topic]) == ros2.to_ros(samples[topic])
        attachments = [zenoh.ext.z_deserialize(tuple[zenoh.ext.Int64, zenoh.ext.Int64, bytes], s.attachment) for s in arrived]
        sequence = [a[0] for a in attachments]
        assert sequence == list(range(sequence[0], sequence[0] + len(sequence))), "one publisher, consecutive numbers"
        assert all(abs(a[1] - now_ns) < 30e9 for a in attachments) and {len(a[2]) for a in attachments} == {16}
        assert len({a[2] for a in attachments}) == 1, "one GID per publisher"
    # ROS 2's graph sees the node and its four publishers (rmw_zenoh's graph cache subscribes like this).
    tokens: list[str] = []
    ros_node.liveliness().declare_subscriber("@ros2_lv/0/**", lambda s: tokens.append(str(s.key_expr)), history=True)
    wait_for(lambda: len(tokens) >= 5, timeout=10, what="the bridge's liveliness tokens")
    assert sum("/NN/%/%marty_1/heedful_bridge" in t for t in tokens) == 1
    assert sorted(t.split("/")[9] for t in tokens if "/MP/" in t) == [
        "%marty_1%heedful%observation", "%marty_1%heedful%response", "%marty_1%heedful%robot_status", "%marty_1%heedful%trigger"]
    assert bridge.stop() == 0
