"""Every key on the bus, built in one place: ``heedful/<robot_id>/<service>/<topic>``.

The service segment is the one service that publishes on the key; the table
below also says who consumes it. Only monitors, the logger and the gateway
(which serves every robot) subscribe with a wildcard robot id.

==========================  ================  =====================================
key (after heedful/<id>/)   message           consumed by
==========================  ================  =====================================
sensing/observation         Observation       engagement, logger, monitor
speech_in/energy            SpeechEnergy      sensing
speech_in/transcript        Transcript        quiz, logger
speech_in/voice             VoiceActivity     quiz, logger (an utterance started, or ended with no words)
speech_out/state            SpeechState       engagement, quiz, marty, speech_in, logger
engagement/trigger          Trigger           gateway, quiz, marty, speech_out, logger, monitor
engagement/pending          PendingTrigger    gateway, logger (a timed trigger is coming, or no longer)
engagement/prepare          SpeechPrepare     speech_out, logger (synthesise ahead, do not play)
engagement/say              SayRequest        speech_out, marty, logger
engagement/stop             StopSpeech        speech_out, logger
engagement/settings         EngagementSettings logger (so replay can reproduce a session)
gateway/request             ResponseRequest   gateway (eval and tools ask directly)
gateway/response            LLMResponse       engagement, logger, monitor
gateway/prepared            PreparedReply     engagement, logger (made ahead for a pending trigger)
gateway/status              GatewayStatus     dashboard, logger, monitor (its health and load; the gateway's id in the robot place)
gateway/drain               DrainRequest      gateway (published by `heedful gateway --drain`)
quiz/context                QuizContext       engagement, speech_out, gateway (inside triggers), logger, monitor
quiz/question               QuestionAsked     logger, monitor
quiz/say                    SayRequest        speech_out, marty, logger
quiz/answer                 AnswerHeard       logger, monitor
quiz/result                 AnswerResult      marty, logger, monitor
quiz/level                  LevelChange       marty, logger, monitor
quiz/typed_answer           TypedAnswer       quiz (published by a keyboard, the demo)
quiz/ask                    QuestionRequest   gateway, logger, monitor (the child's own question)
gateway/reply               QuestionReply     quiz, logger, monitor
quiz/pause                  QuizPause         quiz (published by the teacher's dashboard)
quiz/alert                  SafeguardingAlert dashboard, logger, monitor (a child in distress: stays until cleared)
quiz/alert_clear            AlertClear        quiz, logger (published by the teacher's dashboard)
marty/goal                  GestureGoal       marty (published by tools; marty also acts on its own)
marty/cancel                GestureCancel     marty
marty/estop                 EmergencyStop     marty, speech_out, logger (published by tools, the teacher's dashboard)
marty/feedback              GestureFeedback   logger
marty/result                GestureResult     logger
marty/status                RobotStatus       logger, monitor
session/started             SessionStarted    logger, monitor (published by quiz)
session/ended               SessionEnded      logger, monitor (published by quiz)
<service>/error             ServiceError      logger, monitor
<service>/info              ServiceInfo       queryable: ``z_get`` on it answers
<service>/alive             (liveliness)      monitor
==========================  ================  =====================================

Speech-out says what reaches it on ``*/say`` from its own robot: the engagement
service (LLM responses and fallbacks) and the quiz (questions and feedback).

Where each service runs is :data:`RUNS_ON`: a robot's Pi, the GPU host's
gateway or a teacher's laptop. From it and the table, ``heedful access``
derives the router's rules (who may put, hear or ask which key), so a new
topic is one entry here and its rules follow.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Generic, TypeVar

import msgspec

from . import messages as m
from .errors import ConfigError
from .messages._base import ROBOT_ID_PATTERN

ROOT = "heedful"
M = TypeVar("M", bound=m.Message)

_ROBOT_ID = re.compile(ROBOT_ID_PATTERN)


def valid_robot_id(robot_id: str) -> bool:
    """Whether ``robot_id`` is a valid key chunk (see :func:`check_robot_id`)."""
    return bool(_ROBOT_ID.match(robot_id))


def check_robot_id(robot_id: str) -> str:
    """Return ``robot_id`` if it is a valid key chunk, else raise ``ConfigError``.

    Lower-case letters, digits, ``-`` and ``_``: no ``/``, ``*``, ``$`` or ``?``,
    which would make the id a wildcard or a second key level.
    """
    if not valid_robot_id(robot_id):
        raise ConfigError(
            "robot_id",
            f"{robot_id!r} is not a robot id (lower-case letters, digits, '-' and '_', up to 63)",
        )
    return robot_id


@dataclass(frozen=True)
class Topic(Generic[M]):
    """One kind of message on one key, with the codec built once for it."""

    service: str
    name: str
    type: type[M]
    consumers: tuple[str, ...] = ()
    #: Who puts on the key when it is not (only) the service named in it: the
    #: teacher's dashboard, a person's tools.
    published_by: tuple[str, ...] = ()
    #: The consumers answer it as a queryable (``get``), rather than subscribing.
    queried: bool = False
    decoder: msgspec.msgpack.Decoder = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "decoder", msgspec.msgpack.Decoder(self.type))

    @property
    def publishers(self) -> tuple[str, ...]:
        """The services that put on this key (or, when ``queried``, ask it)."""
        return self.published_by or (self.service,)

    def key(self, robot_id: str) -> str:
        """The key for one robot."""
        return f"{ROOT}/{robot_id}/{self.service}/{self.name}"

    def every_robot(self) -> str:
        """The key expression matching this topic for every robot."""
        return f"{ROOT}/*/{self.service}/{self.name}"


OBSERVATION = Topic("sensing", "observation", m.Observation, ("engagement", "logger", "monitor"))
SPEECH_ENERGY = Topic("speech_in", "energy", m.SpeechEnergy, ("sensing",))
TRANSCRIPT = Topic("speech_in", "transcript", m.Transcript, ("quiz", "logger"))
VOICE = Topic("speech_in", "voice", m.VoiceActivity, ("quiz", "logger"))
SPEECH_STATE = Topic("speech_out", "state", m.SpeechState, ("engagement", "quiz", "marty", "speech_in", "logger"))
TRIGGER = Topic("engagement", "trigger", m.Trigger, ("gateway", "quiz", "marty", "speech_out", "logger", "monitor"))
PENDING = Topic("engagement", "pending", m.PendingTrigger, ("gateway", "logger"))
SPEECH_PREPARE = Topic("engagement", "prepare", m.SpeechPrepare, ("speech_out", "logger"))
ENGAGEMENT_SAY = Topic("engagement", "say", m.SayRequest, ("speech_out", "marty", "logger"))
STOP_SPEECH = Topic("engagement", "stop", m.StopSpeech, ("speech_out", "logger"))
ENGAGEMENT_SETTINGS = Topic("engagement", "settings", m.EngagementSettings, ("logger",))
RESPONSE_REQUEST = Topic("gateway", "request", m.ResponseRequest, ("gateway",), published_by=("tools",), queried=True)
#: Every gateway hears the others' responses and replies too: work answered is not taken over when its gateway dies.
RESPONSE = Topic("gateway", "response", m.LLMResponse, ("engagement", "gateway", "logger", "monitor"))
PREPARED = Topic("gateway", "prepared", m.PreparedReply, ("engagement", "logger"))
#: A gateway's health and load (its own id in the robot position, like the gateway's other keys).
GATEWAY_STATUS = Topic("gateway", "status", m.GatewayStatus, ("dashboard", "logger", "monitor"))
GATEWAY_DRAIN = Topic("gateway", "drain", m.DrainRequest, ("gateway",))
QUIZ_CONTEXT = Topic("quiz", "context", m.QuizContext, ("engagement", "speech_out", "logger", "monitor"))
#: speech-in tells its recogniser the question (its words, never its answer: the message has none).
QUESTION = Topic("quiz", "question", m.QuestionAsked, ("speech_in", "logger", "monitor"))
QUIZ_SAY = Topic("quiz", "say", m.SayRequest, ("speech_out", "marty", "logger"))
ANSWER = Topic("quiz", "answer", m.AnswerHeard, ("logger", "monitor"))
RESULT = Topic("quiz", "result", m.AnswerResult, ("marty", "logger", "monitor"))
LEVEL = Topic("quiz", "level", m.LevelChange, ("marty", "logger", "monitor"))
TYPED_ANSWER = Topic("quiz", "typed_answer", m.TypedAnswer, ("quiz",), published_by=("tools",))
QUESTION_REQUEST = Topic("quiz", "ask", m.QuestionRequest, ("gateway", "logger", "monitor"))
QUESTION_REPLY = Topic("gateway", "reply", m.QuestionReply, ("quiz", "gateway", "logger", "monitor"))
QUIZ_PAUSE = Topic("quiz", "pause", m.QuizPause, ("quiz",), published_by=("dashboard", "tools"))
SAFEGUARDING_ALERT = Topic("quiz", "alert", m.SafeguardingAlert, ("dashboard", "logger", "monitor"))
ALERT_CLEAR = Topic("quiz", "alert_clear", m.AlertClear, ("quiz", "logger"), published_by=("dashboard", "tools"))
GESTURE_GOAL = Topic("marty", "goal", m.GestureGoal, ("marty",), published_by=("tools", "marty"))
GESTURE_CANCEL = Topic("marty", "cancel", m.GestureCancel, ("marty",), published_by=("tools", "marty"))
ESTOP = Topic("marty", "estop", m.EmergencyStop, ("marty", "speech_out", "logger"), published_by=("tools", "dashboard"))
GESTURE_FEEDBACK = Topic("marty", "feedback", m.GestureFeedback, ("logger",))
GESTURE_RESULT = Topic("marty", "result", m.GestureResult, ("logger",))
ROBOT_STATUS = Topic("marty", "status", m.RobotStatus, ("logger", "monitor"))
SESSION_STARTED = Topic("session", "started", m.SessionStarted, ("logger", "monitor"), published_by=("quiz",))
SESSION_ENDED = Topic("session", "ended", m.SessionEnded, ("logger", "monitor"), published_by=("quiz",))

#: Every fixed topic, in the order of the table above.
TOPICS: tuple[Topic, ...] = (
    OBSERVATION, SPEECH_ENERGY, TRANSCRIPT, VOICE, SPEECH_STATE, TRIGGER, PENDING, SPEECH_PREPARE, ENGAGEMENT_SAY,
    STOP_SPEECH, ENGAGEMENT_SETTINGS, RESPONSE_REQUEST, RESPONSE, PREPARED, GATEWAY_STATUS, GATEWAY_DRAIN, QUIZ_CONTEXT, QUESTION, QUIZ_SAY,
    ANSWER, RESULT, LEVEL, TYPED_ANSWER, QUIZ_PAUSE, QUESTION_REQUEST, QUESTION_REPLY, GESTURE_GOAL, GESTURE_CANCEL, ESTOP,
    GESTURE_FEEDBACK, GESTURE_RESULT, ROBOT_STATUS, SESSION_STARTED, SESSION_ENDED, SAFEGUARDING_ALERT, ALERT_CLEAR,
)
#: Where each service (a key's service segment, a consumer, a publisher) runs:
#: ``robot`` is a robot's Pi, which uses only keys under its own id; ``gateway`` the
#: GPU host's LLM gateway, which serves every robot; ``laptop`` a teacher's or
#: researcher's machine, which watches every robot (the logger runs there too, as
#: ``logger --all-robots``). ``tools`` are the commands a person runs on a robot.
RUNS_ON: dict[str, tuple[str, ...]] = {
    "sensing": ("robot",), "speech_in": ("robot",), "speech_out": ("robot",), "engagement": ("robot",),
    "quiz": ("robot",), "marty": ("robot",), "tools": ("robot",), "logger": ("robot", "laptop"),
    "gateway": ("gateway",), "monitor": ("laptop",), "dashboard": ("laptop",),
}
MACHINES = ("robot", "gateway", "laptop")


def machines(services: tuple[str, ...]) -> set[str]:
    """Where these services run (``KeyError`` for one not in :data:`RUNS_ON`)."""
    return {machine for service in services for machine in RUNS_ON[service]}


#: Topics every service has: ``<service>/error`` and the reply of ``<service>/info``.
ERROR_NAME = "error"
INFO_NAME = "info"
ALIVE_NAME = "alive"

_ERROR_DECODER = msgspec.msgpack.Decoder(m.ServiceError)
_INFO_DECODER = msgspec.msgpack.Decoder(m.ServiceInfo)
_BY_PATH: dict[tuple[str, str], Topic] = {(t.service, t.name): t for t in TOPICS}


def error_topic(service: str) -> Topic[m.ServiceError]:
    """The topic a service reports its errors on."""
    return Topic(service, ERROR_NAME, m.ServiceError, ("logger", "monitor"))


def info_key(robot_id: str, service: str) -> str:
    """The key of a service's info queryable."""
    return f"{ROOT}/{robot_id}/{service}/{INFO_NAME}"


def alive_key(robot_id: str = "*", service: str = "*") -> str:
    """The key of a service's liveliness token; with ``*`` for either part, a key expression."""
    return f"{ROOT}/{robot_id}/{service}/{ALIVE_NAME}"


SERVING_NAME = "serving"


def serving_key(gateway_id: str = "*") -> str:
    """The liveliness token of a gateway taking robots' work (``ownership.py``); with ``*``, every gateway's."""
    return f"{ROOT}/{gateway_id}/gateway/{SERVING_NAME}"


def robot_keys(robot_id: str | None = None) -> str:
    """Every key of one robot, or (``None``) of every robot: the logger's and the tools' wildcard."""
    return f"{ROOT}/**" if robot_id is None else f"{ROOT}/{robot_id}/**"


@dataclass(frozen=True)
class KeyParts:
    """A heedful key taken apart."""

    robot_id: str
    service: str
    name: str


def parse_key(key: str) -> KeyParts | None:
    """Split ``heedful/<robot>/<service>/<name>``; ``None`` for any other key."""
    parts = key.split("/")
    if len(parts) != 4 or parts[0] != ROOT:
        return None
    return KeyParts(parts[1], parts[2], parts[3])


def decode(key: str, payload: bytes) -> m.Message | None:
    """Decode whatever a key carries, for tools that watch everything.

    ``None`` for a key that is not a heedful topic; a payload that is not its
    key's message raises ``msgspec.ValidationError`` or ``msgspec.DecodeError``.
    """
    decoder = decoder_for_key(key)
    return None if decoder is None else decoder.decode(payload)


def decoder_for_key(key: str) -> msgspec.msgpack.Decoder | None:
    """The typed decoder for whatever a key carries, for tools that watch everything."""
    parts = parse_key(key)
    if parts is None:
        return None
    if parts.name == ERROR_NAME:
        return _ERROR_DECODER
    if parts.name == INFO_NAME:
        return _INFO_DECODER
    topic = _BY_PATH.get((parts.service, parts.name))
    return topic.decoder if topic else None
