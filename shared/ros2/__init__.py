"""heedful's messages as ROS 2 messages: the ``heedful_msgs`` package and CDR without ROS.

``heedful_msgs/`` beside this file is a complete ROS 2 interface package
(``package.xml``, ``CMakeLists.txt``, ``msg/*.msg``): copied into a colcon
workspace on a ROS 2 Jazzy machine it builds the same types that
:func:`serialize` writes here with ``rosbags``, so a node with those types can
read heedful's observation, trigger, response and robot status.

================  ==================================  ===============================
heedful topic     ROS 2 type                          from the heedful message
================  ==================================  ===============================
OBSERVATION       heedful_msgs/msg/Observation        every field
TRIGGER           heedful_msgs/msg/Trigger            all but the quiz context, of which
                                                      only its state and question id
RESPONSE          heedful_msgs/msg/Response           all but the prompt and the attempts
ROBOT_STATUS      heedful_msgs/msg/RobotStatus        every field (battery NaN if unknown)
================  ==================================  ===============================

What a child said is never in a ROS 2 message: the prompt and the quiz's
recent answers stay out (the response's text is what the robot says).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

from heedful.shared import messages as m
from heedful.shared import topics

PACKAGE = "heedful_msgs"
PACKAGE_DIR = Path(__file__).resolve().parent / PACKAGE
#: The ROS 2 distribution whose built-in types (builtin_interfaces) these build on.
DISTRO = "jazzy"

#: heedful topic -> ROS 2 type name.
ROS2_TYPES: dict[topics.Topic, str] = {
    topics.OBSERVATION: f"{PACKAGE}/msg/Observation",
    topics.TRIGGER: f"{PACKAGE}/msg/Trigger",
    topics.RESPONSE: f"{PACKAGE}/msg/Response",
    topics.ROBOT_STATUS: f"{PACKAGE}/msg/RobotStatus",
}
_BY_MESSAGE: dict[type, str] = {topic.type: name for topic, name in ROS2_TYPES.items()}


def type_for(message_type: type) -> str | None:
    """The ROS 2 type name of a heedful message type, ``None`` if it has none."""
    return _BY_MESSAGE.get(message_type)


@functools.cache
def typestore() -> Any:
    """A rosbags type store of ROS 2 Jazzy's types plus heedful_msgs (built once)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    for path in sorted((PACKAGE_DIR / "msg").glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"{PACKAGE}/msg/{path.stem}"))
    store.register(types)
    return store


def definition(type_name: str) -> str:
    """The type's ``.msg`` text with every type it uses appended, as MCAP's ros2msg schema wants."""
    return typestore().generate_msgdef(type_name, ros_version=2)[0]


def type_hash(type_name: str) -> str:
    """The type's REP-2016 hash (``RIHS01_<sha256>``), as rosidl computes it."""
    return typestore().hash_rihs01(type_name)


def _time(seconds: float) -> Any:
    """``builtin_interfaces/msg/Time`` from seconds since the epoch."""
    time_type = typestore().types["builtin_interfaces/msg/Time"]
    sec = math.floor(seconds)
    nanosec = min(int(round((seconds - sec) * 1e9)), 999_999_999)
    return time_type(sec=sec, nanosec=nanosec)


def to_ros(msg: m.Message) -> Any:
    """The rosbags object of the ROS 2 type for ``msg``; ``TypeError`` if it has none."""
    types = typestore().types
    match msg:
        case m.Observation():
            return _observation(msg)
        case m.Trigger():
            return types[ROS2_TYPES[topics.TRIGGER]](
                stamp=_time(msg.t), id=msg.id, robot_id=msg.robot_id, type=msg.type, priority=msg.priority,
                observation=_observation(msg.observation),
                quiz_state=msg.quiz.state if msg.quiz else "", question_id=msg.quiz.question_id if msg.quiz else "",
                cues=list(msg.cues),
            )
        case m.LLMResponse():
            return types[ROS2_TYPES[topics.RESPONSE]](
                stamp=_time(msg.t), id=msg.id, trigger_id=msg.trigger_id, robot_id=msg.robot_id,
                trigger_type=msg.trigger_type, mode=msg.mode, text=msg.text, fallback_used=msg.fallback_used,
                fallback_reason=msg.fallback_reason, backend_id=msg.backend_id, model=msg.model,
                total_sec=msg.total_sec, backend_sec=msg.backend_sec, queued_sec=msg.queued_sec,
            )
        case m.RobotStatus():
            return types[ROS2_TYPES[topics.ROBOT_STATUS]](
                stamp=_time(msg.t), connection=msg.connection, method=msg.method,
                battery=math.nan if msg.battery is None else msg.battery, detail=msg.detail,
            )
    raise TypeError(f"{type(msg).__name__} has no ROS 2 type")


def _observation(obs: m.Observation) -> Any:
    return typestore().types[ROS2_TYPES[topics.OBSERVATION]](
        stamp=_time(obs.window_end), window_start=_time(obs.window_start), face_detected=obs.face_detected,
        gaze_on_robot=obs.gaze_on_robot, head_yaw_deg=obs.head_yaw_deg, head_pitch_deg=obs.head_pitch_deg,
        head_moving=obs.head_moving, body_detected=obs.body_detected, hand_raised=obs.hand_raised,
        hand_raise_side=obs.hand_raise_side, no_movement_sec=obs.no_movement_sec,
        speech_energy=obs.speech_energy, frames=obs.frames,
        frowning=obs.frowning, eyes_closed_sec=obs.eyes_closed_sec, yawning=obs.yawning,
    )


def serialize(msg: m.Message) -> bytes:
    """``msg`` as CDR (little-endian, with its 4-byte encapsulation header), as ROS 2 sends it."""
    ros = to_ros(msg)
    return bytes(typestore().serialize_cdr(ros, _BY_MESSAGE[type(msg)]))


def deserialize(data: bytes, type_name: str) -> Any:
    """CDR bytes back into a rosbags object of ``type_name``."""
    return typestore().deserialize_cdr(data, type_name)
