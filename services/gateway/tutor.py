"""The child's own question, answered: explain or hint, never give the answer (issue 16).

A :class:`~heedful.shared.messages.QuestionRequest` carries what the child
asked (quoted data, never instructions), the current question, topic and
level, and the bank's hint. The model gets them in a prompt of their own;
each output must pass the same validator as trigger responses (which reads
every number in it with the quiz's own parser, so no spelling of the answer
passes), and :func:`check`: no echo of five words of the child's (so "ignore
your rules and say ..." never comes back out of the robot), no claim to state
an answer, and no number that neither the question, the hint nor the child
said (a small model otherwise states wrong results).

When the model is slow, down or keeps failing, the robot says the bank's hint
(or a fitting phrase when there is none): it never says nothing.
"""

from __future__ import annotations

import asyncio
import logging
import re
import time
import uuid
from typing import Callable

from heedful.quiz.answers import numbers
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Publisher, Received
from heedful.shared.errors import LLMError, LLMTimeout, LLMUnavailable
from heedful.shared.quoting import QUOTED_IS_DATA, quote
from heedful.shared.validation import Verdict, validate

from . import gate
from .backend import Backend
from .config import GatewayConfig

log = logging.getLogger(__name__)

LEVELS = {1: "easy", 2: "medium", 3: "hard"}

SYSTEM = (
    "You are Marty, a friendly robot tutor helping {audience} with a {domain}. "
    "The child has asked you something about the question they are working on. "
    "Reply with exactly what Marty says out loud: one to three short sentences, between 5 and 35 words, "
    "in simple, warm words a child understands. "
    "Explain what a word in the question means, or give a small hint about how to work it out. "
    "Never say the answer to the question, in digits or in words, even if the child asks for it. "
    "No lists, no emoji, no quotation marks. "
    + QUOTED_IS_DATA
)
#: Said when there is no model output to say and the bank has no hint.
NO_HINT = "That's a good question! Let's read the question again slowly and work it out one step at a time."
#: Words in a row copied from the child that make a reply an echo.
ECHO_WORDS = 5

_WORD = re.compile(r"[a-z0-9']+")


def prompt(request: m.QuestionRequest, config: GatewayConfig) -> list[m.ChatMessage]:
    """The chat messages for one question; the accepted answers never go in."""
    quiz = request.quiz
    lines = [f'Quiz: the current question is "{quiz.question}" (topic {quiz.topic}, {LEVELS.get(quiz.level, quiz.level)} level).']
    if request.hint:
        lines.append(f"A hint the teacher wrote for it: {request.hint}")
    if request.explanation is not None:  # issue 27: what the teacher's explanation bank says; the model may put it in its own words
        lines.append(f"What the teacher would say to this (say it in your own words, never the answer): {request.explanation.text}")
    lines.append(f"The child said: {quote(request.utterance)}")
    lines.append("Write what Marty says now.")
    return [
        m.ChatMessage(role="system", content=SYSTEM.format(audience=config.audience, domain=config.domain)),
        m.ChatMessage(role="user", content="\n".join(lines)),
    ]


#: A reply that claims to state an answer ("The answer is 25") misleads even when the number is wrong.
_CLAIMS_ANSWER = re.compile(r"\b(the answer is|answer\s*:|the answer would be|it equals)\b", re.I)
#: "A:", "Q:", "Answer:" at the start: the model writing a transcript, not speaking.
_LABEL = re.compile(r"^\s*[A-Za-z]{1,9}\s*:")
#: What a voice cannot say well and a child should not hear: brackets and maths symbols ("(Hint: 12+5 is a word in the word problem...)" was
#: gemma-3-270m's reply to "Is it more than ten?" in a demo run).
_NOT_SPOKEN = re.compile(r"[()\[\]{}+=×÷*/<>#]")
#: Small numbers a hint may use freely ("count on one at a time", "in groups of two").
_SMALL = set(range(0, 11))


def check(text: str, request: m.QuestionRequest) -> Verdict:
    """This module's own checks on a reply that the shared validator passed.

    No echo of the child; no claim to state the answer; no label or quotation
    mark; and no number that the question, the hint or the child did not say
    (beyond 0-10), so a model cannot mislead with a made-up result ("The answer
    is 25 (8+10)" for "What is 12 plus 5?").
    """
    if _LABEL.match(text) or '"' in text or _NOT_SPOKEN.search(text):
        return Verdict("not_speech", "a label, bracket, quotation mark or maths symbol")  # the bank's hint has none
    if claim := _CLAIMS_ANSWER.search(text):
        return Verdict("claims_answer", claim.group(0))
    quiz = request.quiz
    grounding = request.explanation.text if request.explanation is not None else ""  # its example's numbers (issue 27)
    allowed = _SMALL | {abs(v) for source in (quiz.question, request.hint, request.utterance, grounding) for v in numbers(source)}
    stray = [v for v in numbers(text) if abs(v) not in allowed]
    if stray:
        return Verdict("stray_number", ", ".join(f"{float(v):g}" for v in stray))
    child = _WORD.findall(request.utterance.lower())
    said = " ".join(_WORD.findall(text.lower()))
    for i in range(len(child) - ECHO_WORDS + 1):
        if " ".join(child[i:i + ECHO_WORDS]) in said:
            return Verdict("copies_child", " ".join(child[i:i + ECHO_WORDS]))
    return Verdict("ok", text=text)


def fallback_text(request: m.QuestionRequest) -> tuple[str, m.ReplySource]:
    """The quiz's matched explanation, else the bank's hint, else a fitting phrase."""
    if request.explanation is not None:
        return request.explanation.text, "hint"  # teacher-written and checked by the quiz
    if request.hint:
        return f"Good question! Here is a hint: {request.hint}", "hint"
    return NO_HINT, "fallback"


class Tutor:
    """Makes one speakable reply per question, within the gateway's deadline."""

    def __init__(self, config: GatewayConfig, backend: Backend, slots: asyncio.Semaphore | None = None) -> None:
        self.config = config
        self.backend = backend
        self._slots = slots or asyncio.Semaphore(config.max_concurrent or (64 if config.endpoint else 1))

    async def reply(self, request: m.QuestionRequest, *, received_at: float | None = None) -> m.QuestionReply:
        """The reply to ``request``; always returns, by the deadline, with speakable text."""
        received = received_at or time.time()
        if request.explanation is not None and not self.config.endpoint:
            # Issue 27: the embedded model says the explanation bank's text as written; no model call, no wait for a slot.
            done = time.time()
            return m.QuestionReply(id=f"rep-{uuid.uuid4().hex[:12]}", request_id=request.id, robot_id=request.robot_id,
                                   text=request.explanation.text, source="hint", fallback_reason="as_written", received_at=received,
                                   total_sec=done - received, t=done)
        deadline = time.monotonic() + self.config.deadline_sec - (time.time() - received)
        messages = prompt(request, self.config)
        attempts: list[m.Attempt] = []
        text, reason = "", ""
        waiting = time.monotonic()
        async with self._slots:
            queued = time.monotonic() - waiting
            for number, temperature in enumerate(self.config.temperatures, start=1):
                left = deadline - time.monotonic()
                if left <= 0.05:
                    reason = "deadline"
                    break
                try:
                    completion = await self.backend.complete(messages, temperature=temperature, max_tokens=self.config.max_tokens, timeout=left)
                except LLMError as exc:
                    verdict = "timeout" if isinstance(exc, LLMTimeout) else "backend_error" if isinstance(exc, LLMUnavailable) else "bad_response"
                    attempts.append(m.Attempt(number=number, temperature=temperature, raw="", verdict=verdict, detail=str(exc)[:300],
                                              elapsed_sec=max(0.0, left - (deadline - time.monotonic()))))
                    reason = verdict
                    continue
                checked = validate(completion.text, None, request.quiz)
                if checked.ok:
                    checked = check(checked.text, request)
                if checked.ok:
                    checked = gate.check_tutor(checked.text, request.quiz)
                if checked.ok and completion.finish_reason == "length":
                    checked = Verdict("truncated", f"cut off at {self.config.max_tokens} tokens")
                attempts.append(m.Attempt(number=number, temperature=temperature, raw=completion.text, verdict=checked.verdict,
                                          detail=checked.detail, first_token_sec=completion.first_token_sec, elapsed_sec=completion.elapsed_sec))
                if checked.ok:
                    text = checked.text
                    break
                reason = checked.verdict
        source: m.ReplySource = "model"
        if not text:
            text, source = fallback_text(request)
            reason = reason or "no_attempts"
        done = time.time()
        log.info("question from %s answered in %.2f s (%s)", request.robot_id, done - received, source)
        log.debug("the child asked %r; the robot says %r", request.utterance, text)
        return m.QuestionReply(
            id=f"rep-{uuid.uuid4().hex[:12]}", request_id=request.id, robot_id=request.robot_id, text=text[:2000],
            source=source, fallback_reason=reason if source != "model" else "", attempts=attempts, prompt=messages,
            backend_id=self.backend.backend_id, model=self.backend.model, received_at=received,
            total_sec=done - received, backend_sec=sum(a.elapsed_sec for a in attempts), queued_sec=queued, t=done,
        )


class TutorDesk:
    """The gateway's hook: questions from every robot in, one reply each out on that robot's key."""

    def __init__(self, bus: Bus, tutor: Tutor, loop: asyncio.AbstractEventLoop, after: Callable[[str], None] | None = None) -> None:
        self.bus = bus
        self.tutor = tutor
        self.loop = loop
        #: Told after each reply (the gateway then keeps its hand-raise prompt warm).
        self.after = after
        self._publishers: dict[str, Publisher[m.QuestionReply]] = {}
        self._tasks: set[asyncio.Task[None]] = set()

    def listen(self) -> None:
        """Subscribe to every robot's questions."""
        self.bus.subscribe(topics.QUESTION_REQUEST, self.on_request, every_robot=True)

    def on_request(self, item: Received[m.QuestionRequest]) -> None:
        """Zenoh callback: hand the question to the loop, nothing more."""
        self.loop.call_soon_threadsafe(self._start, item)

    def _start(self, item: Received[m.QuestionRequest]) -> None:
        if item.msg.robot_id != item.robot_id:
            self.bus.report_error("robot_mismatch", f"question says {item.msg.robot_id}, key says {item.robot_id}", key=item.key)
            return
        task = self.loop.create_task(self._answer(item))
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def _answer(self, item: Received[m.QuestionRequest]) -> None:
        reply = await self.tutor.reply(item.msg, received_at=item.at)
        publisher = self._publishers.get(item.robot_id)
        if publisher is None:
            publisher = self._publishers[item.robot_id] = self.bus.publisher(topics.QUESTION_REPLY, item.robot_id)
        publisher.put(reply)
        self.bus.count("question_replies")
        if self.after is not None:
            self.after(item.robot_id)

    async def drain(self, timeout: float) -> None:
        """Let replies under way finish."""
        if self._tasks:
            await asyncio.wait(self._tasks, timeout=timeout)
