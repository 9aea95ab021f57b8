"""One tutoring session's flow on the bus, as a pure state machine.

ask (say the question) -> waiting (the ``no_answer`` clock runs from when the
question finished being spoken whole) -> an answer -> feedback (said) -> the
next question, until the session's questions are done. Messages and the time
go in; messages to publish come out.

Everything the child says is classified first (:mod:`heedful.quiz.intent`):
only an answer is graded. A question (after a hand raise or at any time)
goes to the gateway as a ``QuestionRequest``; while the child asks and is
answered the quiz is ``conversing`` and the no-answer clock does not run;
after the reply the current question is said again. A question that a stop
cut off mid-sentence is said again too: it counts as asked only once spoken
whole. "Say it again", "a hint" and "slower" are done as asked.

Safeguarding comes first (issue 27, :mod:`.explainer`): words of distress,
harm or abuse pause the quiz, get a caring line that points to a trusted
grown-up and raise an alert that stands until a teacher clears it
(``AlertClear``), whatever the quiz was doing. A question is matched to the
explanation bank; the explanation goes to the gateway with the question
(``QuestionRequest.explanation``) and is said as written if no reply comes.

The teacher can pause a robot's quiz (``QuizPause``): while paused it takes
no answer, asks no next question and publishes no ``spoken_at``, so the
engagement service runs no ``no_answer`` clock; on resume it carries on.
"""

from __future__ import annotations

import logging
import platform
import statistics
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated

from msgspec import Meta

from heedful.quiz.answers import Answer
from heedful.quiz.engine import QuizEngine
from heedful.quiz.patience import Patience, Piece, uncertain
from heedful.shared import messages as m
from heedful.shared.config import Settings
from heedful.shared.tutoring import misleads_child
from heedful.shared.validation import validate
from heedful.shared.voice import builtin as builtin_voice

from .alerts import Alerts
from .asking import read, remark
from .explainer import Explainer, Reply

log = logging.getLogger(__name__)

#: The states with a question open: the child may answer, ask, or raise a hand.
OPEN: frozenset[m.QuizState] = frozenset({"asking", "waiting", "conversing"})
#: The child's pace: the median of the last PACE_ANSWERS answers' times against the median
#: of the answers before them, once there are at least PACE_BEFORE of those.
PACE_ANSWERS, PACE_BEFORE = 2, 3
#: Said when the child's remark has nothing to do with the question, after the voice file's check-in line
#: (:meth:`QuizFlow._remarked`). Neutral, and a trusted grown-up named first: a remark no list knows may be a
#: worry said in words nobody wrote down ("That sounds interesting!" was said to one). On sentences nobody tuning
#: had seen, most disclosures the lists missed got only "let's come back to our question".
BACK_TO_IT = "Let's come back to our question."
#: Said before the question when the child asked to hear it again.
HERE_AGAIN = "Of course, here it is again."
SLOWER = "Of course, I'll say it more slowly."
#: Put in the session record for words that held the child's own details, instead of the words.
PRIVATE = "(the child's own details: not kept)"
#: Said before the question's hint after a word of encouragement.
HINT_LEAD = "Here's a hint:"


class QuizConfig(Settings, frozen=True, kw_only=True):
    """The ``[quiz]`` table of a host config file."""

    #: A shipped bank's name, or the path of a bank file.
    bank: str = "maths-7-14"
    questions: Annotated[int, Meta(ge=1, le=500)] = 10
    seed: int | None = None
    start_level: Annotated[int, Meta(ge=1, le=3)] = 1
    #: With no speech state this long after a say request, take it as said (no speaker running).
    speech_wait_sec: Annotated[float, Meta(gt=0, le=60)] = 3.0
    #: A saying that started but has not ended this long after it was asked for is
    #: taken as said (speech-out died mid-sentence and nothing told us).
    speech_max_sec: Annotated[float, Meta(gt=0, le=600)] = 60.0
    #: How many recent answers the context (and so the prompt) carries.
    recent_answers: Annotated[int, Meta(ge=0, le=10)] = 3
    #: Read answers typed in the terminal and show what the robot says.
    typed: bool = False
    #: After a hand raise or a cut-off question, say the question again once the robot has been quiet this long.
    listen_sec: Annotated[float, Meta(gt=0, le=120)] = 8.0
    #: After a hand raise the engagement service invites the question; it takes up to its
    #: ``response_timeout_sec`` (5 s) to do so. Listening starts after the invite, or after this.
    invite_wait_sec: Annotated[float, Meta(ge=0, le=60)] = 6.0
    #: With no reply from the gateway this long after a question, say the bank's hint instead.
    reply_wait_sec: Annotated[float, Meta(gt=0, le=60)] = 6.0
    #: How much slower a question is said when the child asks "slower" (Piper's length scale times this).
    slower_pace: Annotated[float, Meta(ge=1.0, le=2.0)] = 1.4
    #: At start, wait at most this long for speech-out to subscribe before the first question.
    wait_for_speech_sec: Annotated[float, Meta(ge=0, le=120)] = 5.0
    #: An explanation bank file for the question bank (issue 27); empty: the one shipped with the bank.
    explanations: str = ""
    #: Patience (issue 28, :mod:`heedful.quiz.patience`): a wrong answer, "I don't know" or words the quiz cannot
    #: read are held this long after the child's last word, and what the child says next within it is read
    #: with them ("Seven... no, eight"); a right answer, a question or a request is acted on at once. A thinking
    #: pause lasts up to 2 s (issue 28) and speech-in hears the voice again about 0.1 s after it comes back.
    #: 0: act on every piece at once.
    patience_sec: Annotated[float, Meta(ge=0, le=3.0)] = 2.5
    #: Once the child speaks again after held words, their next words are waited for at most this long.
    more_wait_sec: Annotated[float, Meta(gt=0, le=60)] = 20.0


@dataclass
class Saying:
    """Something the quiz asked speech to say, and why."""

    purpose: str  # "question", "feedback", "hint", "reply" (to the child's own question)
    requested_at: float
    started: bool = False


@dataclass
class QuizFlow:
    """Drives a :class:`QuizEngine` through a spoken session."""

    engine: QuizEngine
    config: QuizConfig
    session_id: str = field(default_factory=lambda: f"s-{uuid.uuid4().hex[:12]}")
    #: The robot this quiz runs on: questions to the gateway name it.
    robot_id: str = "robot"
    #: Where the session stands; changed only by :meth:`_enter`, which sets the clocks that go with it.
    state: m.QuizState = "idle"
    asked_at: float | None = None
    #: When the question finished being spoken: the ``no_answer`` clock, set only while ``waiting``.
    spoken_at: float | None = None
    recent: list[m.PastAnswer] = field(default_factory=list)
    #: Seconds each graded answer took, from the end of its question (for the child's own pace).
    answer_times: list[float] = field(default_factory=list)
    sayings: dict[str, Saying] = field(default_factory=dict)
    #: The child's question waiting for the gateway's reply: its id and when it was sent.
    asking: tuple[m.QuestionRequest, float] | None = None
    #: While conversing: say the question again at this time, unless something else happens first.
    resume_at: float | None = None
    #: Utterances by anyone (the engagement service too) that started and have not ended, and when they started.
    speaking: dict[str, float] = field(default_factory=dict)
    paused: bool = False
    #: Feedback ended while paused: the next question (or the end) waits for resume.
    held: bool = False
    #: Safeguarding and the explanation bank (issue 27); None: questions go to the gateway as they are.
    explainer: Explainer | None = None
    #: The safeguarding alerts that stand until a teacher clears them.
    alerts: Alerts | None = None
    #: The quiz was paused by a safeguarding alert (clearing it resumes the quiz).
    alert_paused: bool = False
    #: The question whose worry ("I'm scared of getting it wrong") had its encouragement and hint.
    encouraged: str = ""
    #: The child's spoken words held while they may go on (issue 28); made from the config.
    patience: Patience = field(default_factory=Patience)

    def __post_init__(self) -> None:
        self.patience = Patience(self.config.patience_sec, self.config.more_wait_sec)

    # starting and asking ----------------------------------------------------

    def start(self, now: float) -> list[m.Message]:
        """Begin the session with its first question."""
        where = f"{platform.system()} {platform.machine()}"
        return [m.SessionStarted(session_id=self.session_id, bank=self.engine.bank.name, t=now, platform=where), *self._ask(now)]

    def _enter(self, state: m.QuizState, now: float, *, resume_in: float | None = None) -> None:
        """Move to ``state``: the one place the state changes, with the clocks that go with it.

        ``waiting`` starts the no_answer clock (``spoken_at``, none while paused);
        ``asking`` and ``conversing`` stop it; ``feedback`` and ``finished`` keep
        it, as the time the answer is measured from. ``resume_in``: while
        conversing, say the question again after this long if nothing else
        happens first (every other move cancels that).
        """
        if state == "waiting":
            self.spoken_at = None if self.paused else now
        elif state in ("asking", "conversing"):
            self.spoken_at = None
        self.resume_at = now + resume_in if resume_in is not None and state == "conversing" else None
        if state != self.state:
            log.debug("quiz %s -> %s", self.state, state)
        self.state = state

    def _ask(self, now: float) -> list[m.Message]:
        self.patience.clear()
        question = self.engine.next_question()
        self.asked_at = now
        self._enter("asking", now)
        log.info("question %d (level %d, %s): %s", self.engine.asked, question.level, question.topic, question.id)
        log.debug("asking %s: %s", question.id, question.text)  # the robot's sentences stay out of the journal at INFO
        return [
            m.QuestionAsked(session_id=self.session_id, question_id=question.id, number=self.engine.asked,
                            text=question.text, topic=question.topic, level=question.level, t=now),
            self._say(question.text, "question", now),
            self.context(now),
        ]

    def _say(self, text: str, purpose: str, now: float, pace: float = 1.0) -> m.SayRequest:
        say_id = f"say-{uuid.uuid4().hex[:12]}"
        self.sayings[say_id] = Saying(purpose, now)
        question_id = self.engine.question.id if self.engine.question else ""
        # A reply to the child's own question goes before anything queued, as the engagement service's do.
        priority = {"question": "question", "reply": "engagement"}.get(purpose, "feedback")
        return m.SayRequest(id=say_id, text=text, priority=priority, about=question_id, t=now, pace=pace)  # type: ignore[arg-type]

    def _remarked(self) -> str:
        """What a remark off the question gets before the question again: the check-in line, then :data:`BACK_TO_IT`."""
        check_in = self.explainer.check_in() if self.explainer is not None else builtin_voice().safeguarding.check_in[0]
        return f"{check_in} {BACK_TO_IT}"

    def _ask_again(self, now: float, lead: str = "", pace: float = 1.0) -> list[m.Message]:
        """Say the current question again (after a reply, a cut-off, or because the child asked)."""
        question = self.engine.question
        assert question is not None
        self._enter("asking", now)
        text = f"{lead} {question.text}" if lead else question.text
        return [self._say(text, "question", now, pace), self.context(now)]

    def context(self, now: float) -> m.QuizContext:
        """The quiz context the engagement service and the prompts need."""
        q = self.engine.question
        return m.QuizContext(
            session_id=self.session_id, state=self.state,
            question_id=q.id if q else "", question=q.text if q else "", topic=q.topic if q else "",
            level=self.engine.level, audience=self.engine.bank.audience, asked_at=self.asked_at,
            spoken_at=self.spoken_at, recent_answers=self.recent[-self.config.recent_answers:] if self.config.recent_answers else [],
            correct=self.engine.correct, answered=self.engine.answered, t=now,
            accepted_answers=list(q.answers) if q else [], paused=self.paused, number=self.engine.asked,
            **self._pace(),
        )

    def _pace(self) -> dict[str, float | int]:
        """How the child is doing: wrong answers in a row, and their answers' times against their own median."""
        streak = 0
        for past in reversed(self.recent):
            if past.correct:
                break
            streak += 1
        times = self.answer_times
        ratio = 0.0
        if len(times) >= PACE_ANSWERS + PACE_BEFORE:
            before = statistics.median(times[:-PACE_ANSWERS])
            ratio = statistics.median(times[-PACE_ANSWERS:]) / before if before > 0 else 0.0
        return {"wrong_streak": streak, "median_answer_sec": statistics.median(times) if times else 0.0,
                "answer_time_ratio": min(1000.0, ratio)}

    # inputs -----------------------------------------------------------------

    def handle(self, msg: m.Message, now: float) -> list[m.Message]:
        """One message from the bus."""
        match msg:
            case m.SpeechState(state="started"):
                self.speaking[msg.say_id] = now
                if msg.say_id in self.sayings:
                    self.sayings[msg.say_id].started = True
                return []
            case m.SpeechState():
                self.speaking.pop(msg.say_id, None)
                saying = self.sayings.pop(msg.say_id, None)
                if saying is None:
                    if self.state == "conversing" and self.resume_at is not None:
                        self.resume_at = now + self.config.listen_sec  # the robot just spoke: listen from now
                    return []
                return self._said(saying, msg.state, now)
            case m.Trigger(type="hand_raised"):
                return self._hand_raised(now)
            case m.QuestionReply():
                return self._replied(msg, now)
            case m.Transcript():
                return self._transcript(msg, now)
            case m.VoiceActivity(state="started"):
                self.patience.started(msg.start, now)
                return []
            case m.VoiceActivity():
                self.patience.dropped(msg.start, now)
                return []
            case m.TypedAnswer():
                self.patience.clear()  # typed: whole, and what was held is overtaken by it
                return self._heard(msg.text, "typed", now)
            case m.QuizPause():
                return self._pause(msg.paused, now)
            case m.AlertClear():
                return self._alert_cleared(msg, now)
        return []

    def _pause(self, paused: bool, now: float) -> list[m.Message]:
        if paused == self.paused or self.state in ("idle", "finished"):
            return []
        self.paused = paused
        log.info("quiz %s by the teacher", "paused" if paused else "resumed")
        if paused:
            self.spoken_at = None  # no spoken_at, no no_answer clock
        elif self.held:
            self.held = False
            return self._next(now)
        elif self.state == "waiting":
            self._enter("waiting", now)  # the child gets the whole no_answer time again
        return [self.context(now)]

    def tick(self, now: float) -> list[m.Message]:
        """Take as said what no speaker started in time, or never finished; fall back when the gateway is silent; resume."""
        out: list[m.Message] = []
        # A saying whose end never came (speech-out died) stops counting after speech_max_sec.
        self.speaking = {k: v for k, v in self.speaking.items() if now - v < self.config.speech_max_sec}
        for say_id, saying in list(self.sayings.items()):
            if saying.started:
                if now - saying.requested_at < self.config.speech_max_sec:
                    continue
                log.warning("%s %s started but never ended; taking it as said", saying.purpose, say_id)
            elif self.speaking or now - saying.requested_at < self.config.speech_wait_sec:
                # With the robot talking, speech-out is alive and ours waits in its queue: not "no speaker".
                continue
            del self.sayings[say_id]
            out += self._said(saying, "finished", now)
        if self.asking is not None and now - self.asking[1] >= self.config.reply_wait_sec:
            request, _ = self.asking
            self.asking = None
            log.warning("no reply to the child's question in %.1f s; saying the hint", self.config.reply_wait_sec)
            out.append(self._say(request.explanation.text if request.explanation else _hint_reply(request.hint), "reply", now))
        if (piece := self.patience.due(now)) is not None:
            log.info("the child said nothing more; reading what was held")
            out += self._heard(piece.text, "speech", now)
        if (self.state == "conversing" and self.resume_at is not None and now >= self.resume_at
                and self.asking is None and not self.speaking and not self.sayings and not self.paused):
            log.info("nothing asked after the hand went up; saying the question again")
            out += self._ask_again(now)
        return out

    def speaker_changed(self, up: bool, now: float) -> list[m.Message]:
        """Speech-out died (``up`` false) or (re)started: what it was saying will never
        end, so take it as said; when it died, so is what it had not started yet."""
        out: list[m.Message] = []
        self.speaking.clear()
        for say_id, saying in list(self.sayings.items()):
            if saying.started or not up:
                del self.sayings[say_id]
                out += self._said(saying, "finished", now)
        if out:
            log.warning("speech-out went away or restarted; the quiz goes on")
        return out

    def _hand_raised(self, now: float) -> list[m.Message]:
        if self.state not in OPEN:
            return []
        # The child wants to talk: the no_answer clock stops until the question has been said again.
        self._enter("conversing", now, resume_in=self.config.invite_wait_sec + self.config.listen_sec)
        return [self.context(now)]

    def _said(self, saying: Saying, how: str, now: float) -> list[m.Message]:
        if saying.purpose == "question" and how == "interrupted" and self.state in OPEN:
            # Cut off mid-sentence: not asked yet. It is said again after the child has spoken.
            self._enter("conversing", now, resume_in=self.config.listen_sec)
            return [self.context(now)]
        if saying.purpose in ("question", "hint") and self.state in ("asking", "waiting"):
            # The no_answer clock starts (again) when the robot stops talking.
            self._enter("waiting", now)
            return [self.context(now)]
        if saying.purpose == "care":
            return []  # the quiz stays paused until a teacher clears the alert or resumes it
        if saying.purpose == "reply" and self.state == "conversing":
            return self._ask_again(now)
        if saying.purpose == "feedback" and self.state == "feedback":
            if self.paused:
                self.held = True
                return []
            return self._next(now)
        return []

    def _next(self, now: float) -> list[m.Message]:
        """After the feedback: the next question, or the end of the session."""
        if self.engine.asked >= self.config.questions:
            self._enter("finished", now)
            log.info("session %s finished: %d of %d right", self.session_id, self.engine.correct, self.engine.answered)
            return [self.context(now), m.SessionEnded(session_id=self.session_id, reason="finished", t=now)]
        return self._ask(now)

    def _transcript(self, transcript: m.Transcript, now: float) -> list[m.Message]:
        """Spoken words: read at once, or held while the child may go on (joined to words held before them)."""
        piece = self.patience.take(Piece(transcript.text, transcript.start, transcript.end))
        if self._may_go_on(piece.text) and self.patience.hold(piece, now):
            log.info("holding what the child said: they may go on")
            return []
        return self._heard(piece.text, "speech", now)

    def _may_go_on(self, text: str) -> bool:
        """Whether a patient teacher would wait before answering ``text``: a wrong answer (the child may still put it
        right), not knowing (they may still find it), or nothing the quiz can read yet. Never words safeguarding
        answers, and only with a question open to the child."""
        question = self.engine.question
        if question is None or self.state not in OPEN or self.paused:
            return False
        return may_go_on(text, question.text, self.engine.is_correct) and (self.explainer is None or self.explainer.guard(text) is None)

    def _heard(self, text: str, source: str, now: float) -> list[m.Message]:
        question = self.engine.question
        # Safeguarding first: before the state, the pause or any grading (issue 27).
        guarded = self.explainer.guard(text) if self.explainer is not None and self.state != "idle" else None
        listening = question is not None and self.state in OPEN and not self.paused
        follow_up = None
        if guarded is not None and guarded.kind == "worry" and listening:
            assert self.explainer is not None and question is not None
            follow_up = self.explainer.follow_up(text, question)  # "I still don't get it" after an explanation: a follow-up
        if guarded is not None and follow_up is None:
            return self._guarded(guarded, text, source, now)
        if question is None or not listening:
            return []
        if follow_up is None and self.explainer is not None:
            follow_up = self.explainer.follow_up(text, question)
        # The intent table, except that a question, a request or a count of other things holding a number is no answer.
        intent = read(text, question.text)
        out: list[m.Message] = [m.AnswerHeard(session_id=self.session_id, question_id=question.id, text=text[:2000],
                                              source=source, kind="question" if follow_up else intent.wire_kind,
                                              value=None if follow_up else intent.value, t=now)]  # type: ignore[arg-type]
        log.info("heard (%s): %s", intent.wire_kind, "an answer" if intent.kind == "answer" else "not an answer")
        if follow_up is not None:  # "I still don't get it" after an explanation: the concept's next one
            return out + self._explained(follow_up, text, now)
        match intent.kind:
            case "question" if self.explainer is not None and (reply := self.explainer.answer(text, question)) is not None:
                return out + self._explained(reply, text, now)
            case "question":
                return out + self._ask_gateway(text, now)
            case "request" if intent.request == "repeat":
                return out + self._ask_again(now, HERE_AGAIN)
            case "request" if intent.request == "slower":
                return out + self._ask_again(now, SLOWER, pace=self.config.slower_pace)
            case "request" if intent.request == "hint":
                self.engine.hinted = True
                return out + self._hint(f"Here's a hint: {question.hint}", now)
            case "request":  # skip: as "I don't know" after a hint, the answer is told and the quiz moves on
                self.engine.hinted = True
                return out + self._grade(Answer("dont_know"), text, now)
            case "off_topic":
                return out + self._ask_again(now, self._remarked())
            case "answer":
                return out + self._grade(Answer("number", intent.value), text, now)
            case "dont_know":
                return out + self._grade(Answer("dont_know"), text, now)
        if remark(text):  # "i killed it at football today": a sentence of the child's own, not a misheard number
            return out + self._ask_again(now, self._remarked())
        return out + self._grade(Answer("unclear"), text, now)

    def _hint(self, text: str, now: float) -> list[m.Message]:
        """Say a hint (or "say your answer again"); the no_answer clock waits until it has been said."""
        self._enter("asking", now)
        return [self._say(text, "hint", now), self.context(now)]

    def _ask_gateway(self, text: str, now: float, explanation: m.Explanation | None = None) -> list[m.Message]:
        question = self.engine.question
        assert question is not None
        self._enter("conversing", now)
        request = m.QuestionRequest(id=f"ask-{uuid.uuid4().hex[:12]}", robot_id=self.robot_id, utterance=text[:2000],
                                    quiz=self.context(now), hint=question.hint, t=now, explanation=explanation)
        self.asking = (request, now)
        return [request, self.context(now)]

    def _replied(self, reply: m.QuestionReply, now: float) -> list[m.Message]:
        if self.asking is None or reply.request_id != self.asking[0].id:
            return []  # too late (the hint was said instead) or for another question
        request, _ = self.asking
        self.asking = None
        # The gateway validated it already; a broken or impostor gateway still cannot make the robot say anything unchecked.
        checked = validate(reply.text, None, request.quiz)
        # A model's yes or no about the answer narrows it, with an explanation or without; a claimed answer, a false
        # sum or another problem's method misleads the child (issue 27's red team).
        why = (None if checked.ok else checked.verdict) or misleads_child(reply.text, request)
        if reply.source == "model" and why:
            instead = "explanation" if request.explanation else "hint"
            log.warning("refused the gateway's reply (%s); saying the %s", why, instead)
            text = request.explanation.text if request.explanation else _hint_reply(request.hint)
        else:
            text = checked.text if checked.ok else _hint_reply(request.hint)  # whatever its source claims, it is said only checked
        return [self._say(text, "reply", now)]

    def _grade(self, heard: Answer, text: str, now: float) -> list[m.Message]:
        question = self.engine.question
        assert question is not None
        out: list[m.Message] = []
        outcome = self.engine.answer(heard)
        if outcome.repeat_question:
            return self._ask_again(now)
        if outcome.correct is None and not outcome.next_question:
            return out + self._hint(outcome.feedback, now)
        given = text.strip() if heard.value is None else _show(heard.value)
        took = max(0.0, now - (self.spoken_at or self.asked_at or now))
        out.append(m.AnswerResult(session_id=self.session_id, question_id=question.id, correct=bool(outcome.correct),
                                  given=given[:2000], expected=self.engine.expected(), feedback=outcome.feedback,
                                  response_sec=took, t=now))
        self.answer_times.append(took)
        self.recent.append(m.PastAnswer(question=question.text, given=given[:200], correct=bool(outcome.correct)))
        if outcome.level_change:
            old, new = outcome.level_change
            out.append(m.LevelChange(session_id=self.session_id, old=old, new=new,
                                     reason="three_correct" if new > old else "three_incorrect", t=now))
        self._enter("feedback", now)
        out += [self._say(outcome.feedback, "feedback", now), self.context(now)]
        return out

    # the child's own words (issue 27) ---------------------------------------

    def _explained(self, reply: Reply, text: str, now: float) -> list[m.Message]:
        """An explanation goes to the gateway (a host model may rephrase it); a check on the child's reasoning is said."""
        if (grounding := reply.grounding) is not None:
            return self._ask_gateway(text, now, grounding)
        self._enter("conversing", now)
        return [self._say(reply.text, "reply", now), self.context(now)]

    def _guarded(self, reply: Reply, text: str, source: str, now: float) -> list[m.Message]:
        """Distress, harm or abuse: pause, say the caring line, raise the alert. Anything else the
        safeguarding list knows (the child's own details, a question about the robot, a secret, a
        hurt, a need, a worry): its fixed line, and the quiz goes on or waits as that needs."""
        question = self.engine.question
        out: list[m.Message] = []
        if question is not None:  # in the session record, which delete and purge remove; the alert holds no words
            # The child's own details (an address, a phone number) are not kept anywhere, not even there; words of
            # distress beside one are kept without it, for the safeguarding lead who reads the record.
            heard = PRIVATE if reply.kind == "private" else text[:2000]
            if reply.concern is not None and reply.concern.details:
                assert self.explainer is not None
                rest = self.explainer.safeguard.without_details(text)
                heard = f"{rest[:1900]} {PRIVATE}" if rest else PRIVATE
            out.append(m.AnswerHeard(session_id=self.session_id, question_id=question.id, text=heard, source=source,  # type: ignore[arg-type]
                                     kind="off_topic", t=now))
        if reply.kind == "caring" and reply.concern is not None:
            return out + self._cared(reply, now)
        if self.paused or self.state not in OPEN:
            return out + [self._say(reply.text, "care", now)]
        match reply.kind:
            case "unwell":  # a hurt or ill child: the quiz waits for the teacher, who resumes it
                self.paused, self.spoken_at = True, None
                log.info("quiz paused: the child is hurt or unwell")
                return out + [self._say(reply.text, "care", now), self.context(now)]
            case "need" | "tired":  # the toilet, a drink, a rest: the question is said again once the robot has been quiet a while
                self._enter("conversing", now, resume_in=self.config.listen_sec)
                return out + [self._say(reply.text, "care", now), self.context(now)]
            case "worry" if question is not None and self.encouraged != question.id:  # encouragement, then the hint
                self.encouraged = question.id
                self.engine.hinted = True
                return out + self._hint(f"{reply.text} {HINT_LEAD} {question.hint}", now)
            case "worry":  # still stuck after the encouragement and the hint: as "I don't know", told and moved on
                return out + self._grade(Answer("dont_know"), text, now)
        self._enter("conversing", now)
        return out + [self._say(reply.text, "reply", now), self.context(now)]

    def _cared(self, reply: Reply, now: float) -> list[m.Message]:
        """The caring line and an alert that stands until a teacher clears it; the quiz pauses."""
        assert reply.concern is not None
        question = self.engine.question
        self.alerts = self.alerts or Alerts(self.session_id)
        self.asking = None  # no answer to a question now
        out: list[m.Message] = [self._say(reply.text, "care", now),
                                self.alerts.raise_alert(reply.concern, question.id if question else "", now)]
        if not self.paused:
            self.alert_paused = True
            self.paused, self.spoken_at = True, None
            log.info("quiz paused by a safeguarding alert")
        return out + [self.context(now)]

    def _alert_cleared(self, request: m.AlertClear, now: float) -> list[m.Message]:
        """A teacher cleared the alert: it is said once more, no longer active, and a quiz it paused resumes."""
        out: list[m.Message] = list(self.alerts.clear(request, now)) if self.alerts else []
        if out and self.alert_paused and self.alerts is not None and not self.alerts.standing:
            self.alert_paused = False
            out += self._pause(False, now)
        return out

    def alerts_again(self, now: float) -> list[m.Message]:
        """The standing alerts, every few seconds, for a teacher's page that joined late."""
        return list(self.alerts.again(now)) if self.alerts else []


def may_go_on(text: str, question: str, right: Callable[[float], bool]) -> bool:
    """Whether the child's words so far are uncertain (:func:`heedful.quiz.patience.uncertain`) as the quiz reads
    them for ``question`` (its text): a wrong answer, not knowing, or nothing it can read, except a remark of the
    child's own ("we went to my nan's on Sunday"), which is answered at once as before."""
    intent = read(text, question)
    return uncertain(intent, right) and not (intent.kind == "unclear" and remark(text))


def _hint_reply(hint: str) -> str:
    """What the robot says to a question when the gateway has nothing: the bank's hint."""
    return (
        f"Good question! Here is a hint: {hint}" if hint else "Good question! Let's read the question again and take it one step at a time."
    )


def _show(value: float) -> str:
    return str(int(value)) if value == int(value) else f"{value:g}"
