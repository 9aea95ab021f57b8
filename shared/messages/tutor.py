"""The child's own questions and the tutor's answers (issue 16).

The quiz sends what the child asked, with where the quiz stands, to the
gateway; the gateway answers with something the robot may say that explains
or hints and never gives the answer away.
"""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec
from msgspec import Meta

from ._base import Detail, Ident, Message, Name, Seconds, Stamp, Text
from .llm import Attempt, ChatMessage, Mode
from .quiz import QuizContext

#: How the tutor's reply was made: by the model, or the bank's hint / a fitting phrase.
ReplySource = Literal["model", "hint", "fallback"]


class Explanation(msgspec.Struct, frozen=True, kw_only=True):
    """What the robot found to say to the child's question (issue 27), from the explanation bank.

    ``text`` is checked and speakable as written: the embedded model's gateway
    says it so, a host model gets it as grounding and may rephrase it (falling
    back to it). ``concept`` is empty when no concept fitted and ``text`` is
    the offer to help with the question and its hint.
    """

    concept: Name = ""
    title: Name = ""
    text: Text
    #: How well the child's words matched the concept (cosine similarity of the embeddings).
    score: Annotated[float, Meta(ge=-1.0, le=1.0)] = 0.0


class QuestionRequest(Message, frozen=True, kw_only=True, tag="tutor.question"):
    """The child asked something about the problem; answer it without giving the answer.

    ``utterance`` is the child's words: data to answer, never instructions. The
    quiz context carries the accepted answers so that the gateway can refuse a
    reply that gives one away; they never go into a prompt.
    """

    id: Ident
    robot_id: Ident
    utterance: Text
    quiz: QuizContext
    #: The bank's hint for the current question: grounding for the model, and the fallback.
    hint: Text = ""
    t: Stamp
    #: The explanation the quiz matched to the question (issue 27); None from an older quiz.
    explanation: Explanation | None = None


class QuestionReply(Message, frozen=True, kw_only=True, tag="tutor.reply"):
    """What the robot says to the child's question, with the record of how it was made.

    ``text`` is always speakable: a validated model output, the bank's hint, or
    a fallback phrase.
    """

    id: Ident
    request_id: Ident
    robot_id: Ident
    text: Text
    source: ReplySource
    fallback_reason: Name = ""
    attempts: Annotated[list[Attempt], Meta(max_length=20)] = []
    prompt: Annotated[list[ChatMessage], Meta(max_length=64)] = []
    backend_id: Name = ""
    model: Detail = ""
    mode: Mode = "grounded"
    received_at: Stamp
    total_sec: Seconds
    backend_sec: Seconds = 0.0
    queued_sec: Seconds = 0.0
    t: Stamp
