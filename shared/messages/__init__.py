"""Every message that crosses the bus, one module per area.

Which key carries which message, who publishes it and who consumes it is in
:mod:`heedful.shared.topics`.
"""

from ._base import Message
from .engagement import PRIORITY, TRIGGER_TYPES, Cue, EngagementSettings, PendingTrigger, Trigger, TriggerType
from .llm import (
    Attempt,
    BackendHealth,
    ChatMessage,
    DrainRequest,
    GatewayState,
    GatewayStatus,
    LLMResponse,
    Mode,
    PreparedReply,
    ResponseRequest,
)
from .quiz import (
    AnswerHeard,
    AnswerResult,
    LevelChange,
    PastAnswer,
    QuestionAsked,
    QuizContext,
    QuizPause,
    QuizState,
    TypedAnswer,
)
from .robot import (
    EmergencyStop,
    GestureCancel,
    GestureFeedback,
    GestureGoal,
    GestureResult,
    RobotStatus,
)
from .safeguarding import AlertClear, Concern, SafeguardingAlert
from .sensing import SENSOR_FIELDS, Observation
from .session import ServiceError, ServiceInfo, SessionEnded, SessionStarted
from .speech import SPEAK_ORDER, SayRequest, SpeechEnergy, SpeechPrepare, SpeechState, StopSpeech, Transcript, VoiceActivity
from .tutor import Explanation, QuestionReply, QuestionRequest, ReplySource

__all__ = [
    "PRIORITY",
    "SENSOR_FIELDS",
    "SPEAK_ORDER",
    "TRIGGER_TYPES",
    "AnswerHeard",
    "AnswerResult",
    "Attempt",
    "BackendHealth",
    "ChatMessage",
    "Cue",
    "DrainRequest",
    "EmergencyStop",
    "EngagementSettings",
    "GatewayState",
    "GatewayStatus",
    "GestureCancel",
    "GestureFeedback",
    "GestureGoal",
    "GestureResult",
    "LLMResponse",
    "LevelChange",
    "Message",
    "Mode",
    "Observation",
    "PastAnswer",
    "PendingTrigger",
    "PreparedReply",
    "QuestionAsked",
    "QuestionReply",
    "QuestionRequest",
    "QuizContext",
    "QuizPause",
    "QuizState",
    "ReplySource",
    "ResponseRequest",
    "RobotStatus",
    "SayRequest",
    "ServiceError",
    "ServiceInfo",
    "SessionEnded",
    "SessionStarted",
    "SpeechEnergy",
    "SpeechPrepare",
    "SpeechState",
    "StopSpeech",
    "Transcript",
    "VoiceActivity",
    "Trigger",
    "TriggerType",
    "TypedAnswer",
    "AlertClear",
    "Concern",
    "Explanation",
    "SafeguardingAlert",
]
