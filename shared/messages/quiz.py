"""The adaptive quiz (Section III-B): questions, answers, results and the context
that grounds every LLM prompt."""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec
from msgspec import Meta

from ._base import Count, Detail, Ident, Message, Name, OptionalIdent, Seconds, SessionId, Stamp, Text

Level = Annotated[int, Meta(ge=1, le=3)]
#: What the child meant (quiz/intent.py): an answer ("number"), a question, a request
#: (repeat, hint, slower, skip), "I don't know", off topic, or unclear.
AnswerKind = Literal["number", "dont_know", "repeat", "unclear", "question", "hint", "slower", "skip", "off_topic"]
#: Where a session stands: the quiz flow's own state (services/quiz/flow.py), reported as is.
#: "conversing": the child is asking or being answered; the no_answer clock does not run.
#: A new state goes last and old receivers refuse it, so add one only with a reason.
QuizState = Literal["idle", "asking", "waiting", "feedback", "finished", "conversing"]


class PastAnswer(msgspec.Struct, frozen=True, kw_only=True):
    """One of the child's recent answers, as the prompt shows it."""

    question: Text
    given: Text
    correct: bool


class QuizContext(Message, frozen=True, kw_only=True, tag="quiz.context"):
    """Where the quiz stands now; the gateway puts it in every prompt."""

    session_id: SessionId
    state: QuizState
    question_id: OptionalIdent = ""
    question: Text = ""
    topic: Name = ""
    level: Level = 1
    audience: Name = "children aged 7 to 14"
    asked_at: Stamp | None = None
    #: When the question finished being spoken: the ``no_answer`` clock starts here.
    spoken_at: Stamp | None = None
    recent_answers: Annotated[list[PastAnswer], Meta(max_length=20)] = []
    correct: Count = 0
    answered: Count = 0
    t: Stamp
    #: The accepted answers, so the gateway can refuse a response that gives one
    #: away. Never put into a prompt.
    accepted_answers: Annotated[list[Name], Meta(max_length=32)] = []
    #: The teacher paused the quiz: no new question and no ``no_answer`` clock until resumed.
    paused: bool = False
    #: Which question of the session this is (0 before the first), for a viewer that joined late.
    number: Annotated[int, Meta(ge=0, le=100_000)] = 0
    # How the child is doing, for the ``struggling`` trigger (issue 31).
    #: Answers in a row, up to now, that were not right ("I don't know" included).
    wrong_streak: Count = 0
    #: The child's own median time to answer this session (0 before the first answer).
    median_answer_sec: Seconds = 0.0
    #: The last two answers' median time over the median of the answers before them:
    #: above 1, the child is getting slower (0 until there are five answers).
    answer_time_ratio: Annotated[float, Meta(ge=0, le=1000)] = 0.0


class QuestionAsked(Message, frozen=True, kw_only=True, tag="quiz.question"):
    """A question put to the child (speech says it under the same id)."""

    session_id: SessionId
    question_id: Ident
    number: Annotated[int, Meta(ge=1, le=100_000)]
    text: Text
    topic: Name
    level: Level
    t: Stamp


class TypedAnswer(Message, frozen=True, kw_only=True, tag="quiz.typed_answer"):
    """An answer typed on a keyboard (demo, laptop) instead of spoken."""

    text: Text
    t: Stamp


class QuizPause(Message, frozen=True, kw_only=True, tag="quiz.pause"):
    """The teacher pauses (``paused=True``) or resumes the quiz of one robot.

    While paused the quiz asks no new question, takes no answer and runs no
    ``no_answer`` clock; on resume it carries on where it stood.
    """

    paused: bool = True
    reason: Detail = ""
    t: Stamp


class AnswerHeard(Message, frozen=True, kw_only=True, tag="quiz.answer"):
    """What the quiz understood the child to say."""

    session_id: SessionId
    question_id: Ident
    text: Text
    source: Literal["speech", "typed"]
    kind: AnswerKind
    value: Annotated[float, Meta(ge=-1e15, le=1e15)] | None = None
    t: Stamp


class AnswerResult(Message, frozen=True, kw_only=True, tag="quiz.result"):
    """Whether an answer was right, and the sentence the robot says about it."""

    session_id: SessionId
    question_id: Ident
    correct: bool
    given: Text
    expected: Text
    feedback: Text
    response_sec: Seconds
    t: Stamp


class LevelChange(Message, frozen=True, kw_only=True, tag="quiz.level"):
    """The difficulty moved after three answers in a row went the same way."""

    session_id: SessionId
    old: Level
    new: Level
    reason: Literal["three_correct", "three_incorrect"]
    t: Stamp
