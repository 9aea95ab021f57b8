"""Speech output and input (Sections III-A and III-E).

Only text and derived numbers travel: never audio.
"""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from ._base import Detail, Ident, Message, Name, OptionalIdent, Seconds, Stamp, Text, Unit

#: Which queued utterance goes first: engagement responses, then questions, then feedback.
SayPriority = Literal["engagement", "question", "feedback"]
SPEAK_ORDER: dict[str, int] = {"engagement": 0, "question": 1, "feedback": 2}


class SayRequest(Message, frozen=True, kw_only=True, tag="speech.say"):
    """Something for the robot to say."""

    id: Ident
    text: Text
    priority: SayPriority
    #: Kept so older senders decode; speech-out ends any say on a stop, a hand raise or an
    #: emergency stop, whatever this says (the child's turn and safety come first).
    interruptible: bool = True
    #: What it answers: a trigger id, a question id.
    about: OptionalIdent = ""
    t: Stamp
    #: The say request this one carries on (the rest of a streamed reply):
    #: spoken straight after it, and not at all if that one was cut off.
    continues: OptionalIdent = ""
    #: Why a fallback phrase is said ("deadline", "response_timeout", ...); empty for a model's reply.
    fallback: Name = ""
    #: How much slower than the voice's normal pace (1.5: half as long again), when a child asks "slower".
    pace: Annotated[float, Meta(ge=0.5, le=2.0)] = 1.0


class SpeechPrepare(Message, frozen=True, kw_only=True, tag="speech.prepare"):
    """Synthesise this text now, when idle, and keep the sound: it is likely
    to be said soon (a reply prepared for a pending trigger). Never played on
    its own; a later ``SayRequest`` with the same sentences plays at once."""

    text: Text
    #: The pending trigger it is for.
    about: OptionalIdent = ""
    pace: Annotated[float, Meta(ge=0.5, le=2.0)] = 1.0
    t: Stamp


class StopSpeech(Message, frozen=True, kw_only=True, tag="speech.stop"):
    """Stop talking now (a hand went up). An empty ``say_id`` stops whatever plays."""

    reason: Name
    say_id: OptionalIdent = ""
    t: Stamp


class SpeechState(Message, frozen=True, kw_only=True, tag="speech.state"):
    """The life of one utterance."""

    say_id: Ident
    state: Literal["started", "finished", "interrupted", "failed"]
    priority: SayPriority
    about: OptionalIdent = ""
    requested_at: Stamp
    started_at: Stamp | None = None
    ended_at: Stamp | None = None
    #: From the say request to the first audio sample.
    first_audio_sec: Seconds | None = None
    detail: Detail = ""
    t: Stamp


class Transcript(Message, frozen=True, kw_only=True, tag="speech.transcript"):
    """What speech-in heard."""

    text: Text
    confidence: Unit
    start: Stamp
    end: Stamp
    engine: Name
    #: From the end of speech to this transcript.
    latency_sec: Seconds = 0.0
    t: Stamp


class VoiceActivity(Message, frozen=True, kw_only=True, tag="speech.voice"):
    """The child's voice started an utterance, or one ended with no words: derived, never audio.

    ``started``: speech-in opened an utterance whose voice began at ``start``
    (its transcript, if words come, carries the same ``start``). ``dropped``:
    the utterance that began at ``start`` ended with nothing to transcribe (a
    cough, nothing written, or the robot began talking). The quiz waits on a
    child who started speaking again after words it holds (issue 28).
    """

    state: Literal["started", "dropped"]
    start: Stamp
    t: Stamp


class SpeechEnergy(Message, frozen=True, kw_only=True, tag="speech.energy"):
    """How loud the room is, for the observation's ``speech_energy``."""

    energy: Unit
    voiced: bool
    t: Stamp
