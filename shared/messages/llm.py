"""LLM response requests and responses (Sections III-D and IV)."""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec
from msgspec import Meta

from ._base import Detail, Ident, Message, Name, RobotId, Seconds, Stamp, Text
from .engagement import Trigger, TriggerType

Mode = Literal["grounded", "ungrounded"]


class ChatMessage(msgspec.Struct, frozen=True, kw_only=True):
    """One message of a chat-completions prompt."""

    role: Literal["system", "user", "assistant"]
    #: Prompts carry a system prompt and the quiz context: bounded, but roomy.
    content: Annotated[str, Meta(max_length=16_000)]


class ResponseRequest(Message, frozen=True, kw_only=True, tag="llm.request"):
    """Ask the gateway for a response to a trigger in a given prompt mode."""

    id: Ident
    robot_id: RobotId
    trigger: Trigger
    mode: Mode = "grounded"
    t: Stamp


class Attempt(msgspec.Struct, frozen=True, kw_only=True):
    """One call to the model and what the validator said of its output."""

    number: Annotated[int, Meta(ge=1, le=100)]
    temperature: Annotated[float, Meta(ge=0, le=10)]
    raw: Annotated[str, Meta(max_length=16_000)]
    #: "ok", or the reason the output was refused ("too_short", "field_name", "timeout", ...).
    verdict: Name
    detail: Detail = ""
    first_token_sec: Seconds | None = None
    elapsed_sec: Seconds
    #: The checker's scores of this output (issue 26: every candidate is kept with its scores).
    scores: Annotated[dict[Name, Annotated[float, Meta(ge=-1e6, le=1e6)]], Meta(max_length=16)] = {}
    #: Whether this is the one said, when that is not plain from the record: among several passing
    #: candidates, or when a later candidate was refused.
    chosen: bool = False
    #: How long the reply waited for this output's check once the model had finished it (issue 30: most of the
    #: check is made while the output streams; this is the rest, the gateway's own time on the reply's path).
    check_sec: Seconds = 0.0


class LLMResponse(Message, frozen=True, kw_only=True, tag="llm.response"):
    """What the robot should say for a trigger, with the record of how it was made.

    ``text`` is always speakable: a validated model output or a fallback phrase.
    """

    id: Ident
    trigger_id: Ident
    robot_id: RobotId
    trigger_type: TriggerType
    mode: Mode
    text: Text
    fallback_used: bool
    fallback_reason: Name = ""
    attempts: Annotated[list[Attempt], Meta(max_length=20)] = []
    prompt: Annotated[list[ChatMessage], Meta(max_length=64)] = []
    backend_id: Name
    model: Detail
    received_at: Stamp
    total_sec: Seconds
    backend_sec: Seconds
    t: Stamp
    #: Time spent waiting for a free slot at the backend (a single-stream server queues).
    queued_sec: Seconds = 0.0
    #: The prompt strategy: "chat", "fewshot_chat" or "fewshot_completion".
    strategy: Name = ""
    #: True for the first sentence, sent while the model still writes the rest;
    #: the full response (starting with that sentence) follows with ``partial`` False.
    partial: bool = False
    #: Made ahead for a pending trigger, before it fired; ``prepared_sec`` is how long that took.
    prepared: bool = False
    prepared_sec: Seconds | None = None
    #: Time this trigger first waited for its reply still being made ahead, when that one could not be
    #: said and this one was made afresh: the preparation's time in the model, queued for it, and its checks.
    prepared_wait_sec: Seconds = 0.0


class PreparedReply(Message, frozen=True, kw_only=True, tag="llm.prepared"):
    """A reply the gateway made ahead for a pending timed trigger (issue 15).

    Nothing is said on it: the engagement service checks it against the
    announced snapshot and has speech-out synthesise it, so that the sound is
    ready when the trigger fires. The fired trigger's own response still
    decides what is said.
    """

    pending_id: Ident
    robot_id: RobotId
    type: TriggerType
    text: Text
    #: How long the model took to make it.
    made_sec: Seconds
    t: Stamp


#: A gateway's state: warming up, answering with its model, answering with fallbacks only
#: (its model server is down; it keeps retrying), or handing its robots over before it stops.
GatewayState = Literal["starting", "serving", "degraded", "draining"]


class BackendHealth(msgspec.Struct, frozen=True, kw_only=True):
    """One model server as its gateway sees it (issue 29)."""

    backend_id: Name
    model: Name = ""
    up: bool
    #: Why it is down (the last error), or empty.
    detail: Detail = ""
    #: Since when it has been up or down.
    since: Stamp
    #: Requests it works on at once, in flight now, and waiting in the gateway.
    slots: Annotated[int, Meta(ge=0, le=10_000)] = 1
    busy: Annotated[int, Meta(ge=0, le=10_000)] = 0
    waiting: Annotated[int, Meta(ge=0, le=100_000)] = 0


class GatewayStatus(Message, frozen=True, kw_only=True, tag="llm.gateway_status"):
    """A gateway's health, on ``heedful/<gateway id>/gateway/status``: on every change and every few seconds."""

    gateway_id: RobotId
    state: GatewayState
    backends: Annotated[list[BackendHealth], Meta(max_length=16)] = []
    #: The robots whose work this gateway has taken recently (several gateways share a classroom).
    robots: Annotated[list[RobotId], Meta(max_length=1000)] = []
    #: Work dropped before the model, by kind ("trigger", "question", "prepared", "keep_warm"), since start.
    shed: Annotated[dict[Name, Annotated[int, Meta(ge=0, le=1_000_000_000)]], Meta(max_length=8)] = {}
    t: Stamp


class DrainRequest(Message, frozen=True, kw_only=True, tag="llm.drain"):
    """``heedful gateway --drain``: the gateway named by the key hands its robots over, finishes its work and stops."""

    t: Stamp
